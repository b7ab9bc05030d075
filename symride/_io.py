"""File reading and writing shared by the loaders, the report, the cache and the data files.

Reading: :func:`read_user_file` opens only regular files (never devices,
FIFOs or folders, which can block forever or never end; and, asked to,
never through a symbolic link), refuses files larger than a stated limit
before reading them, and decodes UTF-8 with or without a byte-order mark
(what spreadsheets write).

Writing: :func:`write_text_atomic` writes one output file through a
temporary file renamed into place, and writes what is not a regular file
the way a user means it (``-`` and the process's own stdout or stderr are
streamed, a FIFO is written into, ``/dev/null`` discards; other devices
and sockets are refused; a symbolic link is never renamed over, its
regular-file target is replaced instead).  :func:`atomic_folder` builds a
multi-file output in a temporary sibling folder and swaps it in whole; the
temporaries of a run that was killed are recognised and cleaned by the
next run (:func:`clean_stale_temporaries`).

CSV: :func:`csv_text` writes every CSV symride produces, each cell through
:func:`csv_cell`, which neutralises text a spreadsheet would evaluate as a
formula.
"""

from __future__ import annotations

import contextlib
import csv
import errno
import io
import math
import numbers
import os
import re
import secrets
import shutil
import stat
import sys
import tempfile
import time
import tomllib
from collections.abc import Iterable, Iterator
from pathlib import Path

from .errors import OutputFileError

try:  # POSIX: a killed run's lock is released by the kernel
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None

__all__ = [
    "json_safe",
    "write_text_atomic",
    "check_output_file",
    "read_user_file",
    "read_toml_file",
    "toml_entries",
    "open_regular",
    "NotRegularFileError",
    "atomic_folder",
    "clean_stale_temporaries",
    "csv_cell",
    "csv_text",
    "is_mount_point",
    "excerpt",
    "clip",
    "MAX_FILE_BYTES",
    "PARTIAL_MARKER",
]

#: the largest model, data or recipe file read (bytes): far above any real one
MAX_FILE_BYTES = 8 * 1024 * 1024
#: the file symride writes first into each temporary folder of :func:`atomic_folder`
PARTIAL_MARKER = ".symride-partial"
#: the first line of that marker and of the lock file beside the temporary folder
_TEMP_HEADER = "symride temporary folder\n"

_O_NONBLOCK = getattr(os, "O_NONBLOCK", 0)
_O_NOCTTY = getattr(os, "O_NOCTTY", 0)
_O_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_O_CLOEXEC = getattr(os, "O_CLOEXEC", 0)


def excerpt(text: str, limit: int = 60) -> str:
    """*text* cut to *limit* characters for an error message (``repr`` with an ellipsis).

    Examples
    --------
    >>> excerpt("K" * 100, 10)
    "'KKKKKKKKKK...' (100 characters)"
    >>> excerpt("K1 + K2")
    "'K1 + K2'"
    """
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit]!r}"[:-1] + f"...' ({len(text)} characters)"


def clip(text: str, limit: int = 30) -> str:
    """*text* cut to *limit* characters (unquoted) for an error message.

    Examples
    --------
    >>> clip("z"), clip("x" * 40, 5)
    ('z', 'xxxxx... (40 characters)')
    """
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def _kind(mode: int) -> str:
    """What a file of *mode* is, for an error message."""
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


class NotRegularFileError(OSError):
    """:func:`open_regular` found no regular file at the path; ``kind`` says what is there."""

    def __init__(self, kind: str):
        super().__init__(errno.EINVAL, kind)
        self.kind = kind


def open_regular(path: str | Path, *, follow_symlinks: bool = True) -> tuple[int, os.stat_result]:
    """A read-only descriptor of the regular file *path* and its stat, never blocking on what is not one.

    The path is checked first (a device, FIFO, socket or folder is never
    opened; with *follow_symlinks* False neither is a link), then opened
    without blocking and checked again, so a file swapped in between is
    refused too.

    Raises
    ------
    NotRegularFileError
        Not a regular file: ``kind`` says what it is (``"a folder"``,
        ``"a symbolic link"``, ``"not a regular file (a FIFO)"``...).
    OSError
        The path cannot be opened (missing, no permission...).
    """
    info = os.stat(path, follow_symlinks=follow_symlinks)
    if not stat.S_ISREG(info.st_mode):
        kind = _kind(info.st_mode)
        raise NotRegularFileError(kind if kind in ("a folder", "a symbolic link") else f"not a regular file ({kind})")
    fd = os.open(path, os.O_RDONLY | _O_NONBLOCK | _O_NOCTTY | _O_CLOEXEC | (0 if follow_symlinks else _O_NOFOLLOW))
    again = os.fstat(fd)
    if not stat.S_ISREG(again.st_mode) or (again.st_dev, again.st_ino) != (info.st_dev, info.st_ino):
        os.close(fd)
        raise NotRegularFileError("it changed while being opened")
    return fd, again


def read_user_file(
    path: str | Path,
    what: str,
    error: type[Exception],
    *,
    max_bytes: int = MAX_FILE_BYTES,
    follow_symlinks: bool = True,
) -> str:
    """The text of the regular file *path*, for a *what* (``"model file"``), or raise *error*.

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is, for the messages.
    error : exception class
        Raised (with the path and the reason) when the path does not exist,
        is not a regular file, is larger than *max_bytes*, cannot be read or
        is not UTF-8.
    max_bytes : int
        The largest file read.
    follow_symlinks : bool
        ``False``: a symbolic link is refused (files symride owns, such as
        the report cache, are never read through a link).

    Returns
    -------
    str
        The text, a leading byte-order mark dropped.

    Notes
    -----
    Opened by :func:`open_regular`: a device, FIFO or socket is never opened.
    """
    path = Path(path)
    try:
        fd, info = open_regular(path, follow_symlinks=follow_symlinks)
    except NotRegularFileError as exc:
        raise error(f"{path}: cannot read {what}: {exc.kind}") from None
    except OSError as exc:
        raise error(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    with open(fd, "rb", closefd=True) as fh:
        if info.st_size > max_bytes:
            raise error(f"{path}: {what} too large: {info.st_size} bytes (limit {max_bytes})")
        try:
            raw = fh.read(max_bytes + 1)
        except OSError as exc:
            raise error(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    if len(raw) > max_bytes:
        raise error(f"{path}: {what} too large: more than {max_bytes} bytes")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: {what} is not UTF-8 text ({exc.reason} at byte {exc.start})") from None


# ---------------------------------------------------------------------------------------------------- CSV

#: a text cell a spreadsheet evaluates: one that starts (after any blanks) with = + - @ (or their full-width
#: forms), or with a tab, carriage return or line feed (OWASP's CSV injection rule)
_FORMULA = re.compile(r"\s*[=+\-@\uff1d\uff0b\uff0d\uff20]|[\t\r\n]")
#: a plain decimal number written as text (a spreadsheet reads it as that number, not as a formula), or a
#: lone sign (``-``: the unit of a ratio)
_PLAIN_NUMBER = re.compile(r"\s*([+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-])\s*")


def read_toml_file(path: str | Path, what: str, error: type[Exception], *, max_bytes: int = MAX_FILE_BYTES) -> dict:
    """The TOML data of the regular file *path* (:func:`read_user_file`), or raise *error* naming the file
    and the parse error.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.toml"; _ = p.write_text("a = 1")
    >>> read_toml_file(p, "test file", ValueError)
    {'a': 1}
    """
    text = read_user_file(path, what, error, max_bytes=max_bytes)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from None


def toml_entries(
    data: dict,
    key: str,
    path: str | Path,
    error: type[Exception],
    *,
    fields: str,
    what: str,
    holds: str,
    limit: int = 2000,
) -> list:
    """The non-empty array of tables ``[[key]]`` of a file's TOML *data*, at most *limit* long, or raise *error*
    naming the file (*fields*: what an entry holds, for the message; *what*: an entry's name, plural; *holds*:
    the file's kind, e.g. ``"a study"``).

    Examples
    --------
    >>> toml_entries({"rows": [{"a": 1}]}, "rows", "s.toml", ValueError, fields="a", what="rows", holds="a study")
    [{'a': 1}]
    """
    entries = data.get(key)
    if not isinstance(entries, list) or not entries:
        raise error(f"{path}: needs [[{key}]] entries ({fields})")
    if len(entries) > limit:
        raise error(f"{path}: {len(entries)} {what}; {holds} holds at most {limit}")
    return entries


def csv_cell(value) -> str:
    """*value* as the text of one CSV cell: numbers exact, text a spreadsheet would evaluate neutralised.

    ``None`` is empty, an integer its digits, a real number its ``repr``
    (exact), any other value its text; text starting (after blanks) with
    ``=``, ``+``, ``-``, ``@``, a tab, a carriage return or a line feed is
    prefixed with ``'`` (so a spreadsheet shows it instead of running it),
    unless it is a plain decimal number or a lone sign (``-``).

    Examples
    --------
    >>> csv_cell("=cmd|' /C calc'!A0"), csv_cell(" @SUM(A1)"), csv_cell("-1.5e3"), csv_cell(-0.25)
    ("'=cmd|' /C calc'!A0", "' @SUM(A1)", '-1.5e3', '-0.25')
    >>> csv_cell(None), csv_cell(3), csv_cell("K1 = 5000")
    ('', '3', 'K1 = 5000')
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    text = str(value)
    if _FORMULA.match(text) and not _PLAIN_NUMBER.fullmatch(text):
        return "'" + text
    return text


def csv_text(header: Iterable, rows: Iterable[Iterable]) -> str:
    """A CSV table (``\\n`` line ends), every cell, the header's too, through :func:`csv_cell`.

    Examples
    --------
    >>> print(csv_text(["variant", "peak"], [["=1+1", 2.5], [None, 3]]), end="")
    variant,peak
    '=1+1,2.5
    ,3
    """
    buf = io.StringIO()
    # "\r\n" as the writer's line end makes it quote a cell holding either character (a lone "\r" would end
    # the row in a reader); each row then ends in "\n"
    writer = csv.writer(buf, lineterminator="\r\n")
    lines = []
    for row in [header, *rows]:
        buf.seek(0)
        buf.truncate()
        writer.writerow([csv_cell(v) for v in row])
        lines.append(buf.getvalue()[:-2] + "\n")
    return "".join(lines)


# --------------------------------------------------------------------------------------------- one file


def _euid() -> int:
    """This process's effective user id (0 where there is none: Windows)."""
    return os.geteuid() if hasattr(os, "geteuid") else 0


def _same_file(info: os.stat_result, fd: int) -> bool:
    """*info* is the file open on descriptor *fd* (False when *fd* is closed)."""
    try:
        other = os.fstat(fd)
    except OSError:
        return False
    return (info.st_dev, info.st_ino) == (other.st_dev, other.st_ino)


def _may_follow(link: Path, info: os.stat_result) -> bool:
    """The link *link* may be followed for writing: Linux's ``protected_symlinks`` rule.

    A link in a sticky world-writable folder (``/tmp``) is followed only when
    its owner is this user or the folder's owner, so a link planted there by
    someone else never redirects a write.
    """
    try:
        folder = os.stat(link.parent)
    except OSError:
        return False
    shared = folder.st_mode & stat.S_ISVTX and folder.st_mode & stat.S_IWOTH
    return not shared or info.st_uid in (_euid(), folder.st_uid)


def _write_stream(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def _write_fifo(path: Path, info: os.stat_result, data: bytes) -> None:
    """Write *data* into the FIFO *path* (a pipeline's reader); refused when no process reads it."""
    try:
        fd = os.open(path, os.O_WRONLY | _O_NONBLOCK | _O_NOCTTY | _O_CLOEXEC)
    except OSError as exc:
        if exc.errno == errno.ENXIO:  # opened without waiting: no process reads it
            raise OutputFileError(
                f"{path}: is a FIFO that no process is reading (start the reader first, or name a regular file)"
            ) from None
        raise OutputFileError(f"{path}: cannot write: {exc.strerror or exc}") from None
    try:
        if not _same_file(info, fd):
            raise OutputFileError(f"{path}: changed while being opened; not written")
        if fcntl is not None:
            fcntl.fcntl(fd, fcntl.F_SETFL, fcntl.fcntl(fd, fcntl.F_GETFL) & ~_O_NONBLOCK)
        _write_stream(fd, data)
    finally:
        os.close(fd)


def _replace_file(path: Path, data: bytes, mode: int, owner: tuple[int, int] | None = None) -> None:
    """Write *data* to a temporary file beside *path* and rename it over *path* (never leaves the temporary)."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        try:
            _write_stream(fd, data)
        finally:
            os.close(fd)
        os.chmod(tmp, mode)  # mkstemp makes 0600
        if owner is not None and _euid() == 0:
            os.chown(tmp, *owner)  # root replacing a user's file keeps it theirs
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_text_atomic(path: str | Path, text: str | bytes, *, replace_special: bool = False) -> Path:
    """Write *text* (or bytes) to the output *path* as a user means it; returns *path*.

    Parameters
    ----------
    path : str or Path
        The output.  What is there decides how it is written:

        * nothing, or a regular file: through a temporary file beside it
          renamed into place (mode 0644, an existing file's mode kept), so a
          reader sees the old file or the new one, never a part; missing
          parent folders are made;
        * ``-``, or the file this process's stdout or stderr is open on
          (``/dev/stdout``, ``/dev/stderr``): streamed to it;
        * a FIFO (``>(command)`` of a shell): written into, when a process
          reads it (refused otherwise, never waiting);
        * ``/dev/null``: nothing is written;
        * a symbolic link: never renamed over; a link to a regular file
          replaces that file (as above; a link in a sticky world-writable
          folder such as ``/tmp`` only when it belongs to this user or the
          folder's owner), a link to one of the special files above is
          written like that file, a dangling link is refused;
        * a folder, another device or a socket: refused.
    text : str or bytes
        str is written as UTF-8.
    replace_special : bool
        For files inside folders symride made itself (the report cache, a
        report's temporary folder): whatever is at *path* is replaced
        (renamed over, never followed or written into).

    Raises
    ------
    OutputFileError
        *path* is refused (the message says why and what to do).
    OSError
        The file cannot be written (no space, no permission...); no
        temporary file is left behind.
    """
    data = text.encode("utf-8") if isinstance(text, str) else bytes(text)
    if replace_special:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        _replace_file(path, data, 0o644)
        return path
    how, target, info = _destination(path)
    if how == "stdout":
        sys.stdout.flush()
        if isinstance(text, str):
            sys.stdout.write(text)
        else:
            sys.stdout.buffer.write(data)
        sys.stdout.flush()
    elif how in ("fd1", "fd2"):
        (sys.stdout if how == "fd1" else sys.stderr).flush()
        _write_stream(int(how[2]), data)
    elif how == "fifo":
        _write_fifo(target, info, data)
    elif how == "replace":
        if info is None:
            target.parent.mkdir(parents=True, exist_ok=True)
            _replace_file(target, data, 0o644)
        else:
            _replace_file(target, data, stat.S_IMODE(info.st_mode), (info.st_uid, info.st_gid))
    return Path(path)


def check_output_file(path: str | Path) -> None:
    """Raise :class:`OutputFileError` now if :func:`write_text_atomic` would refuse *path* (before any work).

    Examples
    --------
    >>> check_output_file("-")
    >>> check_output_file("/")
    Traceback (most recent call last):
    ...
    symride.errors.OutputFileError: /: is a folder; ...
    """
    _destination(path)


def _destination(path: str | Path) -> tuple[str, Path | None, os.stat_result | None]:
    """How the output *path* is written: ``(how, file, its stat)``, or raise :class:`OutputFileError`.

    *how* is ``"stdout"`` (``-``), ``"fd1"`` / ``"fd2"`` (the file this
    process's stdout / stderr is open on), ``"fifo"``, ``"discard"``
    (``/dev/null``) or ``"replace"`` (*file* is the regular file replaced:
    *path*, or the target of the link *path*; its stat None when new).
    """
    if not str(path):
        raise OutputFileError("an empty file name: name the file to write (or '-' for stdout)")
    if str(path) == "-":
        return "stdout", None, None
    path = Path(path)
    try:
        here = os.lstat(path)
    except FileNotFoundError:
        if not path.name or path.name in (".", ".."):
            raise OutputFileError(f"{path}: not a file name (name the file to write)") from None
        return "replace", path, None
    except OSError as exc:
        raise OutputFileError(f"{path}: cannot write: {exc.strerror or exc}") from None
    info = here
    if stat.S_ISLNK(here.st_mode):
        try:
            info = os.stat(path)
        except OSError:
            raise OutputFileError(
                f"{path}: is a symbolic link to nothing ({os.readlink(path)}); symride does not "
                "create files through links: remove it or name another file"
            ) from None
    if not stat.S_ISDIR(info.st_mode):
        for fd in (1, 2):
            if _same_file(info, fd):
                return f"fd{fd}", path, info
    if stat.S_ISREG(info.st_mode):
        target = path
        if stat.S_ISLNK(here.st_mode):
            if not _may_follow(path, here):
                raise OutputFileError(
                    f"{path}: is a symbolic link owned by another user in a shared folder; "
                    "not followed (name the file it points to, if that is meant)"
                )
            target = Path(os.path.realpath(path))
        if not os.access(target, os.W_OK):
            raise OutputFileError(f"{path}: is read-only (not replaced)")
        return "replace", target, info
    if stat.S_ISFIFO(info.st_mode):
        return "fifo", path, info
    if stat.S_ISCHR(info.st_mode) and info.st_rdev == os.stat(os.devnull).st_rdev:
        return "discard", path, info
    what = "a folder" if stat.S_ISDIR(info.st_mode) else _kind(info.st_mode)
    raise OutputFileError(
        f"{path}: is {what}; symride writes a regular file (new or replaced), '-' for "
        "stdout, a FIFO or /dev/null, never into a folder, a device or a socket"
    )


# ----------------------------------------------------------------------------------------- whole folders


def _mount_points() -> set[str]:
    """The mount points listed by ``/proc/self/mountinfo`` (empty where there is none)."""
    try:
        with open("/proc/self/mountinfo", encoding="utf-8", errors="replace") as fh:
            lines = fh.read(4 << 20).splitlines()
    except OSError:
        return set()
    points = set()
    for line in lines:
        fields = line.split(" ")
        if len(fields) > 4:
            points.add(re.sub(r"\\([0-7]{3})", lambda m: chr(int(m.group(1), 8)), fields[4]))
    return points


def is_mount_point(path: str | Path) -> bool:
    """*path* is where a file system (or a bind mount) is mounted: it cannot be renamed or replaced.

    Examples
    --------
    >>> is_mount_point("/"), is_mount_point("/no/such/folder")
    (True, False)
    """
    absolute = os.path.abspath(path)
    return os.path.ismount(absolute) or (os.path.isdir(absolute) and absolute in _mount_points())


def _temp_stems(target: Path) -> Iterator[str]:
    """The stems ``.NAME.<16 hex>`` of the lock files of :func:`atomic_folder` temporaries beside *target*."""
    pattern = re.compile(rf"(\.{re.escape(target.name)}\.[0-9a-f]{{16}})\.lock")
    try:
        names = os.listdir(target.parent)
    except OSError:
        return
    for name in sorted(names):
        match = pattern.fullmatch(name)
        if match:
            yield match.group(1)


def _own_folder(path: Path, marker: bool) -> bool:
    """*path* is a real folder (not a link) of this user, holding symride's partial marker if *marker*."""
    try:
        info = os.lstat(path)
        if not stat.S_ISDIR(info.st_mode) or info.st_uid != _euid():
            return False
        if not marker:
            return True
        return read_user_file(
            path / PARTIAL_MARKER, "marker", OSError, max_bytes=4096, follow_symlinks=False
        ).startswith(_TEMP_HEADER)
    except (OSError, ValueError):
        return False


def _remove_tree(path: Path) -> None:
    """Delete the folder *path* (links inside are removed, never followed)."""
    shutil.rmtree(path, ignore_errors=True)


def clean_stale_temporaries(target: str | Path) -> list[Path]:
    """Clean up after :func:`atomic_folder` runs on *target* that were killed; returns what was cleaned.

    Only symride's own temporaries are touched: for each lock file
    ``.NAME.<16 hex>.lock`` beside *target* that is a regular file of this
    user, starts with symride's header and is not locked (its run is
    over: the kernel releases the lock of a killed process), the folder
    ``.NAME.<hex>.new`` is deleted when it is a real folder of this user
    holding symride's marker, and ``.NAME.<hex>.old`` (the previous
    content, renamed aside) is moved back to *target* when the run was
    killed before its new content was in place, deleted otherwise; the lock
    file goes last.  Anything else is left alone.  Without ``fcntl``
    (Windows) nothing is cleaned.
    """
    target = Path(target)
    cleaned = []
    if fcntl is None:  # pragma: no cover - Windows
        return cleaned
    for stem in _temp_stems(target):
        lock = target.parent / f"{stem}.lock"
        try:
            fd, info = open_regular(lock, follow_symlinks=False)
        except OSError:
            continue
        try:
            if info.st_uid != _euid() or info.st_size > 4096:
                continue
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                continue  # its run is still going
            if not _same_file(os.lstat(lock), fd) or not os.pread(fd, 4096, 0).decode("utf-8", "replace").startswith(
                _TEMP_HEADER
            ):
                continue
            new, old = target.parent / f"{stem}.new", target.parent / f"{stem}.old"
            if _own_folder(new, marker=True):
                _remove_tree(new)
                cleaned.append(new)
            if _own_folder(old, marker=False):
                if os.path.lexists(target):
                    _remove_tree(old)
                else:
                    os.rename(old, target)  # killed between the two renames: the old content back
                cleaned.append(old)
            os.unlink(lock)
            cleaned.append(lock)
        except OSError:
            continue
        finally:
            os.close(fd)
    return cleaned


def _new_lock(parent: Path, name: str) -> tuple[int, str]:
    """A new locked lock file ``.NAME.<16 hex>.lock`` in *parent*: its descriptor and the stem."""
    for _ in range(100):
        stem = f".{name}.{secrets.token_hex(8)}"
        try:
            fd = os.open(parent / f"{stem}.lock", os.O_RDWR | os.O_CREAT | os.O_EXCL | _O_NOFOLLOW | _O_CLOEXEC, 0o600)
        except FileExistsError:
            continue
        try:
            if fcntl is not None:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            _write_stream(fd, f"{_TEMP_HEADER}pid {os.getpid()}\nstarted {time.time():.0f}\n".encode())
        except BaseException:
            os.close(fd)
            with contextlib.suppress(OSError):
                os.unlink(parent / f"{stem}.lock")
            raise
        return fd, stem
    raise OutputFileError(f"{parent}: cannot make a temporary folder for {name} (names taken)")


@contextlib.contextmanager
def atomic_folder(target: str | Path) -> Iterator[Path]:
    """Build a folder's new content in a temporary sibling and swap it in whole.

    Yields the temporary folder to write into.  On success the old *target*
    (if any) is renamed aside, the new one renamed into place and the old
    one deleted; on failure (or an interrupt) the temporary folder is
    removed and *target* is untouched.  *target* must be a folder (not a
    link) or not exist.

    Beside *target* the run keeps a lock file ``.NAME.<hex>.lock``
    (locked while the run lasts) and the folders ``.NAME.<hex>.new`` (the
    new content, holding a :data:`PARTIAL_MARKER` file written first) and
    ``.NAME.<hex>.old``; a run that is killed leaves them, and the next run
    on *target* cleans them up first (:func:`clean_stale_temporaries`).
    """
    target = Path(target)
    if os.path.islink(target) or (os.path.lexists(target) and not os.path.isdir(target)):
        raise OutputFileError(
            f"{target}: is {'a symbolic link' if os.path.islink(target) else 'not a folder'}; "
            "a folder is replaced only when it is a real folder"
        )
    parent = target.parent
    parent.mkdir(parents=True, exist_ok=True)
    clean_stale_temporaries(target)
    fd, stem = _new_lock(parent, target.name)
    lock, tmp, old = (parent / f"{stem}{suffix}" for suffix in (".lock", ".new", ".old"))
    try:
        os.mkdir(tmp, 0o700)
        _replace_file(tmp / PARTIAL_MARKER, f"{_TEMP_HEADER}pid {os.getpid()}\n".encode(), 0o644)
        os.chmod(tmp, 0o755)
        yield tmp
        moved = False
        if os.path.lexists(target):
            os.rename(target, old)
            moved = True
        try:
            os.rename(tmp, target)
        except BaseException:
            if moved:
                with contextlib.suppress(OSError):
                    os.rename(old, target)
            raise
        with contextlib.suppress(OSError):
            os.unlink(target / PARTIAL_MARKER)
        if moved:
            _remove_tree(old)
    finally:
        if os.path.isdir(tmp) and not os.path.islink(tmp):
            _remove_tree(tmp)
        with contextlib.suppress(OSError):
            os.unlink(lock)
        os.close(fd)


def json_safe(value):
    """*value* with NaN and infinities replaced by None, through dicts, lists, tuples and numpy arrays (JSON
    has no NaN).

    Examples
    --------
    >>> json_safe({"a": [1.0, float("nan")], "b": float("inf")})
    {'a': [1.0, None], 'b': None}
    """
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if hasattr(value, "tolist"):  # numpy arrays and scalars, without importing numpy here
        return json_safe(value.tolist())
    return value
