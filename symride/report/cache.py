"""The report cache: rendered variant pages on disk, so a re-run recomputes only what changed.

An entry is one :class:`~symride.report.page.PageResult` as JSON (text and
numbers only: reading an entry never runs code), filed under a SHA-256 key of
everything the page depends on: the model's content (its file bytes, with
the files it extends), the values of every parameter set, the variant's
overrides and label, the recipe's
analysis settings, the content of excitation files, the symride version and
the digest of symride's own code and data (so an edited installation never
serves a stale page).  Entries live in ``<user cache>/symride/report``
(:func:`platformdirs.user_cache_dir`; ``SYMRIDE_CACHE_DIR`` replaces the
``<user cache>/symride`` part), are written atomically, and an unreadable or
corrupted entry is recomputed and replaced, never fatal.  The folder is
pruned to :data:`MAX_CACHE_BYTES`, oldest entries first.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path

from platformdirs import user_cache_dir

from .._io import write_text_atomic
from .._version import __version__
from .page import PageResult
from .recipe import ReportRecipe, ReportVariant

__all__ = ["ReportCache", "cache_root", "page_key", "MAX_CACHE_BYTES", "CACHE_FORMAT"]

#: the cache folder is pruned to this size, oldest entries first
MAX_CACHE_BYTES = 1 << 30
#: version of the entry layout; entries of another layout are recomputed
CACHE_FORMAT = 1
#: recipe fields that shape a page (title and the variant lists only shape the index)
_PAGE_FIELDS = ("sets", "freq_min", "freq_max", "n_freq", "excitations", "ride_set", "hours", "ride_method",
                "nonlinear_amplitude", "nonlinear_sets", "design", "analyses")


def cache_root() -> Path:
    """symride's per-user cache folder (``SYMRIDE_CACHE_DIR`` if set); it may not exist yet."""
    user = os.environ.get("SYMRIDE_CACHE_DIR")
    return Path(user).expanduser() if user else Path(user_cache_dir("symride", appauthor=False))


@functools.lru_cache(maxsize=1)
def _code_digest() -> str:
    """SHA-256 of symride's own source, templates and data files (what a page can depend on)."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256(__version__.encode())
    for path in sorted(p for p in root.rglob("*") if p.is_file() and p.suffix in
                       (".py", ".html", ".css", ".toml", ".psd", ".csv", ".json")):
        digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def _excitation_identity(name: str) -> str:
    path = Path(name)
    if path.is_file():
        return f"file:{hashlib.sha256(path.read_bytes()).hexdigest()}"
    return f"name:{name}"


def page_key(variant: ReportVariant, recipe: ReportRecipe, page: str) -> str:
    """The cache key of one variant page: hex SHA-256 of everything the page depends on."""
    fields = recipe.fields()
    content = {
        "format": CACHE_FORMAT, "code": _code_digest(),
        "model": variant.model.spec.digest or repr(variant.model.symbolic.M), "name": variant.model.name,
        "source": variant.model.spec.source if variant.model.spec.source.startswith("<") else
        Path(variant.model.spec.source).name,
        "overrides": sorted(variant.overrides.items()), "label": variant.label, "page": page,
        "values": {name: sorted(s.values.items()) for name, s in variant.model.parameter_sets.items()},
        "recipe": {k: fields[k] for k in _PAGE_FIELDS},
        "excitations": [_excitation_identity(e) for e in recipe.excitations],
    }
    return hashlib.sha256(json.dumps(content, sort_keys=True, default=str).encode()).hexdigest()


class ReportCache:
    """Rendered pages on disk under *folder* (default ``cache_root() / "report"``).

    Examples
    --------
    >>> import tempfile
    >>> cache = ReportCache(tempfile.mkdtemp())
    >>> cache.get("0" * 64) is None
    True
    """

    def __init__(self, folder: str | Path | None = None):
        self.folder = Path(folder) if folder is not None else cache_root() / "report"

    def _path(self, key: str) -> Path:
        return self.folder / key[:2] / f"{key}.json"

    def get(self, key: str) -> PageResult | None:
        """The cached page of *key*, or None when absent, unreadable or corrupted (it is then recomputed)."""
        path = self._path(key)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            if data.get("format") != CACHE_FORMAT or data.get("key") != key:
                return None
            r = data["result"]
            if not (isinstance(r["page"], str) and isinstance(r["html"], str) and isinstance(r["files"], dict)
                    and all(isinstance(k, str) and isinstance(v, str) for k, v in r["files"].items())
                    and isinstance(r["summary"], dict) and isinstance(r["curves"], dict)):
                return None
            os.utime(path)                          # most recently used survives pruning
            return PageResult(r["page"], r["html"], r["files"], r["summary"], r["curves"])
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            return None

    def put(self, key: str, result: PageResult) -> None:
        """Store *result* under *key* (atomically); a cache that cannot be written is skipped silently."""
        try:
            write_text_atomic(self._path(key), json.dumps({"format": CACHE_FORMAT, "key": key,
                                                           "result": result.as_dict()}, allow_nan=False))
            self.prune()
        except (OSError, ValueError):
            pass

    def prune(self, max_bytes: int = MAX_CACHE_BYTES) -> None:
        """Delete the least recently used entries until the folder holds at most *max_bytes*."""
        entries = []
        for path in self.folder.glob("*/*.json"):
            try:
                st = path.stat()
            except OSError:
                continue
            entries.append((st.st_mtime, st.st_size, path))
        total = sum(size for _, size, _ in entries)
        for _, size, path in sorted(entries, key=lambda e: e[0]):
            if total <= max_bytes:
                break
            try:
                path.unlink()
                total -= size
            except OSError:
                pass

    def clear(self) -> None:
        """Delete every entry."""
        for path in self.folder.glob("*/*.json"):
            try:
                path.unlink()
            except OSError:
                pass
