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
``<user cache>/symride`` part), are written atomically, and an unreadable,
corrupted or implausible entry is recomputed and replaced, never fatal.
The folder is pruned to :data:`MAX_CACHE_BYTES`, oldest entries first.

The cache only uses a folder symride made: a real folder (not a link)
holding symride's :data:`CACHE_MARKER` file (written when symride makes the
folder, or adopts an existing one that holds nothing but cache entries).
An entry is ``XX/KEY.json`` (``KEY`` 64 hex digits, ``XX`` its first two)
in a real sub-folder, read only when it is a regular file (never through a
link, never a FIFO or device) of at most :data:`MAX_ENTRY_BYTES`, whose
content digest, key, page name and data-file names check.  Pruning and
:meth:`ReportCache.clear` delete nothing else.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import re
import stat
import time
from pathlib import Path

from platformdirs import user_cache_dir

from .._io import open_regular, read_user_file, write_text_atomic
from .._version import __version__
from ..criteria.table import CRITERIA
from .page import PageResult
from .recipe import ReportRecipe, ReportVariant

__all__ = [
    "ReportCache",
    "cache_root",
    "page_key",
    "MAX_CACHE_BYTES",
    "MAX_ENTRY_BYTES",
    "CACHE_FORMAT",
    "CACHE_MARKER",
]

#: the cache folder is pruned to this size, oldest entries first
MAX_CACHE_BYTES = 1 << 30
#: the largest entry stored or read (bytes); a larger page is not cached
MAX_ENTRY_BYTES = 64 << 20
#: version of the entry layout; entries of another layout are recomputed
CACHE_FORMAT = 2
#: the file that marks a folder as symride's report cache
CACHE_MARKER = ".symride-cache"
_MARKER_TEXT = "symride report cache\n"
_SUB = re.compile(r"[0-9a-f]{2}")
_KEY = re.compile(r"[0-9a-f]{64}")
_ENTRY = re.compile(r"([0-9a-f]{64})\.json")
#: what an interrupted write leaves (symride._io's temporary file beside an entry)
_TEMPORARY = re.compile(r"\.[0-9a-f]{64}\.json\.[a-z0-9_]{8}\.tmp")
_MARKER_TEMPORARY = re.compile(r"\." + re.escape(CACHE_MARKER) + r"\.[a-z0-9_]{8}\.tmp")
#: temporaries older than this (seconds) are an interrupted write's and pruned
_STALE_SECONDS = 3600
#: how every entry symride wrote begins (any format): JSON of a dict whose first keys are format and key
_HEAD = re.compile(rb'\{"format": [0-9]{1,6}, "key": "([0-9a-f]{64})"')
#: the summary fields the comparison index reads, and their types
_SUMMARY_TYPES = {
    "label": str,
    "model": str,
    "dof": int,
    "overrides": dict,
    "sets": dict,
    "rides": list,
    "page": str,
    "files": list,
}
#: recipe fields that shape a page (title and the variant lists only shape the index)
_PAGE_FIELDS = (
    "sets",
    "freq_min",
    "freq_max",
    "n_freq",
    "excitations",
    "ride_set",
    "hours",
    "ride_method",
    "nonlinear_amplitude",
    "nonlinear_sets",
    "design",
    "analyses",
    "criteria",
)


def cache_root() -> Path:
    """symride's per-user cache folder (``SYMRIDE_CACHE_DIR`` if set); it may not exist yet."""
    user = os.environ.get("SYMRIDE_CACHE_DIR")
    return Path(user).expanduser() if user else Path(user_cache_dir("symride", appauthor=False))


@functools.lru_cache(maxsize=1)
def _code_digest() -> str:
    """SHA-256 of symride's own source, templates and data files (what a page can depend on)."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256(__version__.encode())
    for path in sorted(
        p
        for p in root.rglob("*")
        if p.is_file() and p.suffix in (".py", ".html", ".css", ".toml", ".psd", ".csv", ".json")
    ):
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
        "format": CACHE_FORMAT,
        "code": _code_digest(),
        "model": variant.model.spec.digest or repr(variant.model.symbolic.M),
        "name": variant.model.name,
        "source": variant.model.spec.source
        if variant.model.spec.source.startswith("<")
        else Path(variant.model.spec.source).name,
        "overrides": sorted(variant.overrides.items()),
        "label": variant.label,
        "page": page,
        "values": {name: sorted(s.values.items()) for name, s in variant.model.parameter_sets.items()},
        "recipe": {k: fields[k] for k in _PAGE_FIELDS},
        "excitations": [_excitation_identity(e) for e in recipe.excitations],
        # the criteria table (one registered at run time changes the rides)
        "criteria_table": [(n, type(c).__module__, type(c).__qualname__) for n, c in CRITERIA.items()],
    }
    return hashlib.sha256(json.dumps(content, sort_keys=True, default=str).encode()).hexdigest()


class _BadEntry(Exception):
    """A cache entry that cannot be used (it is recomputed)."""


def _digest(result: dict) -> str:
    """SHA-256 of a stored page's data (canonical JSON): what an entry's ``digest`` must be."""
    return hashlib.sha256(json.dumps(result, sort_keys=True, allow_nan=False).encode()).hexdigest()


def _plain_name(name) -> bool:
    """*name* is one plain file name: no folder, no link to a parent, not hidden, no control characters."""
    return (
        isinstance(name, str)
        and 0 < len(name) <= 255
        and not name.startswith(".")
        and not any(c in name for c in "/\\:")
        and all(c.isprintable() for c in name)
    )


def _valid_result(r, page: str | None) -> bool:
    """*r* has the shape of a :meth:`PageResult.as_dict` for the page *page*: names that stay the page's own."""
    if not isinstance(r, dict) or set(r) != {"page", "html", "files", "summary", "curves"}:
        return False
    name, files, summary = r["page"], r["files"], r["summary"]
    if not (
        _plain_name(name)
        and name.endswith(".html")
        and name != "index.html"
        and (page is None or name == page)
        and isinstance(r["html"], str)
        and isinstance(r["curves"], dict)
        and isinstance(files, dict)
        and isinstance(summary, dict)
    ):
        return False
    stem = name.removesuffix(".html")
    if not all(
        _plain_name(f)
        and isinstance(t, str)
        and f.startswith((f"{stem}.", f"{stem}-"))
        and f.endswith((".csv", ".tex"))
        for f, t in files.items()
    ):
        return False
    return (
        all(isinstance(summary.get(k), t) for k, t in _SUMMARY_TYPES.items())
        and isinstance(summary.get("main_set"), (str, type(None)))
        and summary["page"] == name
        and summary["files"] == sorted(files)
    )


def _entry_head(path: Path) -> str | None:
    """The key an entry file symride wrote declares, or None (not a regular file, not symride's)."""
    try:
        fd, _ = open_regular(path, follow_symlinks=False)
    except OSError:
        return None
    try:
        match = _HEAD.match(os.read(fd, 128))
        return match.group(1).decode() if match else None
    except OSError:
        return None
    finally:
        os.close(fd)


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

    def _real_folder(self, path: Path) -> bool:
        try:
            return stat.S_ISDIR(os.lstat(path).st_mode)
        except OSError:
            return False

    def _marked(self) -> bool:
        """The folder is symride's cache: a real folder holding the marker file (a regular file)."""
        if not self._real_folder(self.folder):
            return False
        try:
            return (
                read_user_file(
                    self.folder / CACHE_MARKER, "cache marker", _BadEntry, max_bytes=4096, follow_symlinks=False
                )
                == _MARKER_TEXT
            )
        except _BadEntry:
            return False

    def _only_entries(self) -> bool:
        """The unmarked folder holds nothing but cache entries (an earlier symride's cache): it may be adopted."""
        with os.scandir(self.folder) as subs:
            for sub in subs:
                if _MARKER_TEMPORARY.fullmatch(sub.name) and sub.is_file(follow_symlinks=False):
                    continue  # an interrupted write of the marker itself
                if not (_SUB.fullmatch(sub.name) and sub.is_dir(follow_symlinks=False)):
                    return False
                with os.scandir(sub.path) as files:
                    for f in files:
                        m = _ENTRY.fullmatch(f.name)
                        if not (
                            (m and m.group(1).startswith(sub.name) and _entry_head(Path(f.path)) == m.group(1))
                            or (_TEMPORARY.fullmatch(f.name) and f.is_file(follow_symlinks=False))
                        ):
                            return False
        return True

    def _prepare(self) -> bool:
        """Make the cache folder (or adopt an unmarked one holding only entries); False: not symride's."""
        if not os.path.lexists(self.folder):
            self.folder.parent.mkdir(parents=True, exist_ok=True)
            with contextlib.suppress(FileExistsError):
                os.mkdir(self.folder)
        if self._marked():
            return True
        if not self._real_folder(self.folder) or not self._only_entries():
            return False
        write_text_atomic(self.folder / CACHE_MARKER, _MARKER_TEXT, replace_special=True)
        return True

    def get(self, key: str, page: str | None = None) -> PageResult | None:
        """The cached page of *key* (named *page*, when given), or None when absent or unusable.

        Unusable (the page is then recomputed and the entry replaced): not in
        a marked cache folder, not a regular file (a link, FIFO, device...),
        larger than :data:`MAX_ENTRY_BYTES`, not JSON (or nested too deep),
        another format or key, a content digest that does not match, or a
        page or data-file name that is not the page's own.
        """
        if (
            not isinstance(key, str)
            or not _KEY.fullmatch(key)
            or not self._marked()
            or not self._real_folder(self.folder / key[:2])
        ):
            return None
        path = self._path(key)
        try:
            data = json.loads(
                read_user_file(path, "report cache entry", _BadEntry, max_bytes=MAX_ENTRY_BYTES, follow_symlinks=False)
            )
            if not isinstance(data, dict) or data.get("format") != CACHE_FORMAT or data.get("key") != key:
                return None
            r = data.get("result")
            if not _valid_result(r, page) or data.get("digest") != _digest(r):
                return None
            with contextlib.suppress(OSError, NotImplementedError):
                os.utime(path, follow_symlinks=False)  # most recently used survives pruning
            return PageResult(r["page"], r["html"], r["files"], r["summary"], r["curves"])
        except (_BadEntry, ValueError, RecursionError, TypeError, MemoryError):
            return None

    def put(self, key: str, result: PageResult) -> None:
        """Store *result* under *key* (atomically); a cache that cannot be written is skipped silently."""
        if not isinstance(key, str) or not _KEY.fullmatch(key):
            return
        try:
            if not self._prepare():
                return
            sub = self.folder / key[:2]
            with contextlib.suppress(FileExistsError):
                os.mkdir(sub)
            if not self._real_folder(sub):
                return
            payload = result.as_dict()
            text = json.dumps(
                {"format": CACHE_FORMAT, "key": key, "digest": _digest(payload), "result": payload}, allow_nan=False
            )
            if len(text.encode()) > MAX_ENTRY_BYTES:
                return
            write_text_atomic(self._path(key), text, replace_special=True)
            self.prune()
        except (OSError, ValueError, RecursionError):
            pass

    def _entries(self) -> list[tuple[float, int, Path]]:
        """(mtime, size, path) of every entry file by name in a real sub-folder; interrupted writes removed."""
        entries = []
        try:
            with os.scandir(self.folder) as subs:
                folders = [s.path for s in subs if _SUB.fullmatch(s.name) and s.is_dir(follow_symlinks=False)]
            for folder in folders:
                with os.scandir(folder) as files:
                    for f in files:
                        m = _ENTRY.fullmatch(f.name)
                        if m and m.group(1).startswith(Path(folder).name) and f.is_file(follow_symlinks=False):
                            st = f.stat(follow_symlinks=False)
                            entries.append((st.st_mtime, st.st_size, Path(f.path)))
                        elif (
                            _TEMPORARY.fullmatch(f.name)
                            and f.is_file(follow_symlinks=False)
                            and f.stat(follow_symlinks=False).st_mtime < time.time() - _STALE_SECONDS
                        ):
                            with contextlib.suppress(OSError):
                                os.unlink(f.path)
        except OSError:
            pass
        return entries

    def _delete(self, path: Path) -> bool:
        """Delete the entry *path* if it is one symride wrote (its content declares its own key)."""
        if _entry_head(path) != path.stem:
            return False
        try:
            os.unlink(path)
            return True
        except OSError:
            return False

    def prune(self, max_bytes: int = MAX_CACHE_BYTES) -> None:
        """Delete the least recently used entries until the folder holds at most *max_bytes* of them.

        Only in a marked cache folder, and only entry files symride wrote
        (see the module's description): nothing else is deleted, no link
        followed.
        """
        if not self._marked():
            return
        entries = self._entries()
        total = sum(size for _, size, _ in entries)
        for _, size, path in sorted(entries, key=lambda e: e[0]):
            if total <= max_bytes:
                break
            if self._delete(path):
                total -= size

    def clear(self) -> None:
        """Delete every entry (only in a marked cache folder; only entries symride wrote)."""
        if not self._marked():
            return
        for _, _, path in self._entries():
            self._delete(path)
        with contextlib.suppress(OSError), os.scandir(self.folder) as subs:
            for sub in subs:
                if _SUB.fullmatch(sub.name) and sub.is_dir(follow_symlinks=False):
                    with contextlib.suppress(OSError):
                        os.rmdir(sub.path)  # only an emptied one goes
