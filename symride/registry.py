"""Finding and loading models: bundled names, model files, Python model files.

:func:`load` accepts a bundled model name or the path of a TOML model file
and caches the result by content (SHA-256), so loading the same model twice
in a process costs nothing and the derivation runs once.

Python model files are the user's own code: :func:`load_python` runs one,
and only when called explicitly; :func:`load` never executes anything.
"""

from __future__ import annotations

import hashlib
import runpy
from pathlib import Path
from typing import TYPE_CHECKING

from ._io import excerpt, read_user_file
from ._names import did_you_mean
from .errors import ModelError, ModelFileError, ModelNotFoundError
from .modelfile.files import bundled_dir, bundled_folders, read_model_data, resolve_model_ref

if TYPE_CHECKING:  # pragma: no cover
    from .model import Model

__all__ = [
    "load",
    "load_python",
    "bundled_models",
    "reading_models",
    "part_models",
    "chain_models",
    "bundled_summaries",
    "clear_cache",
]

_CACHE: dict = {}


#: kinds of bundled model and the folder of the bundled models each lives in
_KINDS = {"bundled": "", "reading": "readings", "part": "parts", "composed": "chains"}


def bundled_models() -> list[str]:
    """Names of the bundled models, sorted.

    Examples
    --------
    >>> "cab5" in bundled_models()
    True
    """
    return _names_in("bundled")


def _names_in(kind: str) -> list[str]:
    """Sorted names of the bundled model files of one kind (its folder in :data:`_KINDS`)."""
    return sorted(p.stem for p in (bundled_dir() / _KINDS[kind]).glob("*.toml"))


def reading_models() -> list[str]:
    """Names of the bundled reading variants, sorted.

    A reading variant ``extends`` a bundled model to implement another reading
    of the thesis (the evidence for the adopted one is in the base model's
    notes).  They load by name like bundled models but are not part of the
    bundled report.

    Examples
    --------
    >>> "seat_roll_eq217" in reading_models()
    True
    """
    return _names_in("reading")


def part_models() -> list[str]:
    """Names of the bundled parts: sub-models written to be composed (``[[submodels]]``), sorted.

    Examples
    --------
    >>> "bounce_seat_rigid_operator" in part_models()
    True
    """
    return _names_in("part")


def chain_models() -> list[str]:
    """Names of the bundled composed models (chains of parts and bundled models), sorted.

    Examples
    --------
    >>> "cab5_bounce_seat" in chain_models()
    True
    """
    return _names_in("composed")


def _dof_of_data(data: dict, source: str, depth: int = 0) -> int:
    """DOF of a model file's data: its coordinates plus, for a composed model, its sub-models'."""
    dof = len(data.get("coordinates", []))
    for sub in data.get("submodels", []) if depth < 6 else []:
        path = resolve_model_ref(str(sub.get("model", "")), source, "model")
        sub_data = read_model_data(read_user_file(path, "model file", ModelFileError), str(path))
        dof += _dof_of_data(sub_data, str(path), depth + 1)
    return dof


def bundled_summaries(kinds: tuple[str, ...] = ("bundled",)) -> list[dict]:
    """Name, DOF and title of each bundled model, read from the files without deriving anything.

    Parameters
    ----------
    kinds : tuple of str
        Which bundled models: ``"bundled"`` (the report's models),
        ``"reading"`` (reading variants), ``"part"`` (parts for composition),
        ``"composed"`` (composed chains).  With more than the first, each
        entry also has its ``kind``.

    Examples
    --------
    >>> next(s for s in bundled_summaries() if s["name"] == "cab5")["dof"]
    5
    >>> next(s for s in bundled_summaries(("composed",)) if s["name"] == "cab5_bounce_seat")["dof"]
    6
    """
    unknown = sorted(set(kinds) - set(_KINDS))
    if unknown:
        raise ValueError(f"unknown model kind(s) {unknown} (valid: {', '.join(_KINDS)})")
    out = []
    for kind in kinds:
        for path in sorted((bundled_dir() / _KINDS[kind]).glob("*.toml")):
            data = read_model_data(read_user_file(path, "model file", ModelFileError), str(path))
            entry = {"name": data["name"], "dof": _dof_of_data(data, str(path)), "title": data.get("title", "")}
            if kinds != ("bundled",):
                entry["kind"] = kind
            out.append(entry)
    return out


def clear_cache() -> None:
    """Forget every loaded model (the next :func:`load` derives again)."""
    _CACHE.clear()


def _resolve(name_or_path: str | Path) -> Path:
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == ".toml" or path.exists() or "/" in text or "\\" in text:
        if path.suffix == ".py":
            raise ModelNotFoundError(
                f"{path} is a Python model file: it is code, so load it explicitly with symride.load_python(path)"
            )
        if not path.exists():
            raise ModelNotFoundError(f"no model file {path}")
        return path
    for folder in bundled_folders():
        candidate = folder / f"{text}.toml"
        if candidate.is_file():
            return candidate
    others = reading_models() + part_models() + chain_models()
    raise ModelNotFoundError(
        f"unknown model {excerpt(text)}: not a bundled model (valid: {', '.join(bundled_models())}; "
        f"reading variants: {', '.join(reading_models())}; parts: {', '.join(part_models())}; "
        f"composed: {', '.join(chain_models())}) nor a model file path"
        f"{did_you_mean(text, bundled_models() + others)}"
    )


def load(name_or_path: str | Path) -> Model:
    """Load a bundled model by name or a TOML model file by path.

    Parameters
    ----------
    name_or_path : str or Path
        ``"cab5"``, or ``"my_models/seat.toml"``.

    Raises
    ------
    ModelNotFoundError
        Neither a bundled name nor an existing file (the bundled names are listed).
    ModelFileError
        The file is malformed or describes an invalid model (file, line, reason).

    Examples
    --------
    >>> load("seat_bounce").dof
    2
    >>> load("cab5") is load("cab5")
    True
    """
    path = _resolve(name_or_path)
    text = read_user_file(path, "model file", ModelFileError)
    key = (str(path.resolve()), hashlib.sha256(text.encode()).hexdigest())
    model = _CACHE.get(key)
    if model is None:
        from .model import Model  # SymPy and numpy: when a model is built, not to list names
        from .modelfile.loader import parse_model_text

        model = Model(parse_model_text(text, str(path)))
        _CACHE[key] = model
    return model


def load_python(path: str | Path) -> Model:
    """Run a Python model file and return the model it builds.

    The file is the user's own code and runs with full Python rights.  It
    must define ``build()`` returning a :class:`~symride.ModelBuilder`, a
    :class:`~symride.modelfile.spec.ModelSpec` or a :class:`~symride.Model`.

    Parameters
    ----------
    path : str or pathlib.Path
        The Python file.

    Raises
    ------
    ModelNotFoundError
        No such file.
    ModelError
        The file defines no ``build()`` or it returns something else.
    """
    from .model import Model
    from .modelfile.builder import ModelBuilder
    from .modelfile.spec import ModelSpec

    path = Path(path)
    if not path.is_file():
        raise ModelNotFoundError(f"no Python model file {path}")
    namespace = runpy.run_path(str(path))
    build = namespace.get("build")
    if not callable(build):
        raise ModelError(f"{path}: a Python model file must define build() returning a ModelBuilder")
    made = build()
    if isinstance(made, ModelBuilder):
        made = made.build()
    if isinstance(made, ModelSpec):
        return Model(made)
    if isinstance(made, Model):
        return made
    raise ModelError(f"{path}: build() returned {type(made).__name__}; expected ModelBuilder, ModelSpec or Model")
