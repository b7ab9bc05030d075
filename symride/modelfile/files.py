"""Model files as TOML data: the bundled folder, bounded reading, ``extends`` chains merged.

Nothing here builds or derives a model (no SymPy), so listing models is fast;
:mod:`symride.modelfile.loader` validates and builds from the data.
"""

from __future__ import annotations

import importlib.util
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path

from .._io import excerpt, read_user_file
from .._names import did_you_mean, valid_name
from ..errors import ModelFileError

__all__ = [
    "bundled_dir",
    "bundled_folders",
    "read_model_data",
    "read_with_bases",
    "resolve_model_ref",
    "MAX_EXTENDS_DEPTH",
    "NAMED_ARRAYS",
    "BUNDLED_SUBFOLDERS",
]

NAMED_ARRAYS = ("coordinates", "inputs", "bodies", "links", "outputs", "submodels")
#: folders of bundled models beside the bundled ten, loadable by name: reading variants, parts for
#: composition, composed chains
BUNDLED_SUBFOLDERS = ("readings", "parts", "chains")
#: how deep ``extends`` chains may go
MAX_EXTENDS_DEPTH = 8


def bundled_dir() -> Path:
    """Folder of the bundled model files.

    Installed, they are the package data of ``symride.bundled`` (the
    repository's ``models/`` folder); in a source tree that was not
    installed, that folder itself.
    """
    spec = importlib.util.find_spec("symride.bundled")
    if spec is not None and spec.submodule_search_locations:
        return Path(next(iter(spec.submodule_search_locations)))
    return Path(__file__).resolve().parents[2] / "models"


def bundled_folders() -> list[Path]:
    """The bundled model folders, searched in this order for a model named without a path."""
    root = bundled_dir()
    return [root] + [root / sub for sub in BUNDLED_SUBFOLDERS]


def _bundled_names() -> list[str]:
    return sorted({p.stem for folder in bundled_folders() for p in folder.glob("*.toml")})


def check_keys(table: Mapping, allowed, loc: tuple, problems: list) -> None:
    """Add a problem ``(location, "unknown key 'x'; did you mean ...? (valid: ...)")`` for each key of
    *table* not in *allowed*: every table of a model file is checked this way."""
    for key in table:
        if key not in allowed:
            problems.append(
                (
                    loc + (str(key),),
                    f"unknown key {excerpt(str(key), 30)}"
                    f"{did_you_mean(key, allowed)} (valid: {', '.join(sorted(allowed))})",
                )
            )


def resolve_model_ref(ref: str, child_source: str, key: str = "extends") -> Path:
    """The file a model file's ``extends = ref`` (or sub-model ``model = ref``) names.

    A bundled model name (the bundled ten, reading variants, parts, chains),
    or a path relative to the child's folder.  Absolute paths and relative
    paths that leave the child's folder (``..``) are refused, as are paths in
    a model given as text (no folder).
    """
    if not (ref.endswith(".toml") or "/" in ref or "\\" in ref):
        if not valid_name(ref):
            raise ModelFileError(
                f"{child_source}: {key} {excerpt(ref)}: not a bundled model name "
                f"(valid: {', '.join(_bundled_names())}) nor a .toml path"
            )
        for folder in bundled_folders():
            base = folder / f"{ref}.toml"
            if base.is_file():
                return base
        raise ModelFileError(
            f"{child_source}: {key} {ref!r}: no bundled model of that name"
            f"{did_you_mean(ref, _bundled_names())} (valid: {', '.join(_bundled_names())})"
        )
    rel = Path(ref.replace("\\", "/"))
    if rel.is_absolute() or ".." in rel.parts:
        raise ModelFileError(
            f"{child_source}: {key} {excerpt(ref)}: must be a bundled model name or a path "
            "relative to the model file's folder, without '..' or a leading '/'"
        )
    if child_source.startswith("<"):
        raise ModelFileError(
            f"{child_source}: {key} {excerpt(ref)}: a model given as text can only name a bundled model"
        )
    folder = Path(child_source).parent.resolve()
    base = (folder / rel).resolve()
    if not base.is_relative_to(folder):
        raise ModelFileError(
            f"{child_source}: {key} {excerpt(ref)}: resolves to {base}, outside the model file's folder {folder}"
        )
    return base


def _merge(base: Mapping, child: Mapping) -> dict:
    """Child entries replace base entries of the same name; tables merge key by key."""
    out = {k: v for k, v in base.items() if k not in ("notes", "report", "thesis", "ride")}
    out.update({k: v for k, v in child.items() if k not in NAMED_ARRAYS + ("parameters", "sets", "extends")})
    for key in NAMED_ARRAYS:
        merged = list(base.get(key, []))
        for entry in child.get(key, []):
            names = [e.get("name") for e in merged]
            if isinstance(entry, Mapping) and entry.get("name") in names:
                merged[names.index(entry["name"])] = entry
            else:
                merged.append(entry)
        out[key] = merged
    out["parameters"] = {**base.get("parameters", {}), **child.get("parameters", {})}
    sets = {name: dict(entry) for name, entry in base.get("sets", {}).items()}
    for name, entry in child.get("sets", {}).items():
        if name in sets and isinstance(entry, Mapping):
            merged_set = {**sets[name], **{k: v for k, v in entry.items() if k not in ("values", "assumed", "sources")}}
            merged_set["values"] = {**sets[name].get("values", {}), **entry.get("values", {})}
            merged_set["assumed"] = {**sets[name].get("assumed", {}), **entry.get("assumed", {})}
            base_sources, own_sources = sets[name].get("sources", {}), entry.get("sources", {})
            if isinstance(base_sources, Mapping) and isinstance(own_sources, Mapping):
                if base_sources or own_sources:
                    merged_set["sources"] = {**base_sources, **own_sources}
            else:  # a wrong type is reported where it is written
                merged_set["sources"] = own_sources if "sources" in entry else base_sources
            sets[name] = merged_set
        else:
            sets[name] = entry
    out["sets"] = sets
    return out


def read_model_data(text: str, source: str = "<string>") -> dict:
    """The TOML data of a model file with its ``extends`` chain merged, not validated or derived."""
    return read_with_bases(text, source)[0]


def read_with_bases(text: str, source: str, chain: tuple = ()) -> tuple[dict, bytes]:
    """TOML data of *text* with its ``extends`` chain merged in, and the bytes it came from."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        match = re.search(r"line (\d+)", str(exc))
        line = f"{match.group(1)}:" if match else ""
        raise ModelFileError(f"{source}:{line} not valid TOML: {exc}") from None
    ref = data.get("extends")
    if ref is None:
        return data, text.encode()
    if not isinstance(ref, str):
        raise ModelFileError(f"{source}: extends must name a bundled model or a .toml path, got {ref!r}")
    base_path = resolve_model_ref(ref, source)
    if str(base_path.resolve()) in chain or len(chain) >= MAX_EXTENDS_DEPTH:
        raise ModelFileError(
            f"{source}: extends {ref!r} makes a cycle or a chain deeper than {MAX_EXTENDS_DEPTH}: {' -> '.join(chain)}"
        )
    base_text = read_user_file(base_path, f"model file (extended by {source})", ModelFileError)
    base_data, base_bytes = read_with_bases(base_text, str(base_path), chain + (str(base_path.resolve()),))
    return _merge(base_data, data), base_bytes + b"\0" + text.encode()
