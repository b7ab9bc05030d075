"""numba compilation with a per-user disk cache that never writes into the package.

numba's own ``cache=True`` stores compiled code beside the source file
(``__pycache__`` inside ``site-packages``) when that folder is writable.
Files pip does not know about then outlive the installation: after a plain
install followed by an editable one, the leftover ``site-packages/symride``
folder shadows the editable package.  And when no location is writable,
numba refuses to decorate the function at all ("cannot cache function ...
no locator available"), so ``import symride`` fails.

:func:`njit` is ``numba.njit`` with a cache of symride's own:

* compiled code goes to ``$NUMBA_CACHE_DIR/symride`` when the user sets
  ``NUMBA_CACHE_DIR`` (numba's documented variable), otherwise to the
  per-user cache folder that :func:`platformdirs.user_cache_dir` names
  (``~/.cache/symride/numba`` on Linux, respecting ``XDG_CACHE_HOME``);
* when that folder cannot be created or written, functions compile in memory
  (every process compiles again) instead of failing;
* a corrupted cache entry (truncated or garbage index or data files) is
  deleted and the function compiled again, with a :class:`RuntimeWarning`.

:func:`cache_dir` tells where the cache is; :func:`clear_jit_cache` empties it.

Shipped kernels
---------------
A wheel of the package carries its kernels already compiled (``symride/_kernelcache``,
read-only, never written at run time), so the first use of a command in a
fresh environment loads code instead of spending seconds compiling it.  They
are built when the wheel is built (``setup.py`` runs ``tools/kernel_cache.py``
into the build folder; they are not in the repository, and an editable
install has none unless a developer builds them), numba's own cache files, compiled for a
CPU level rather than for the machine that built them (numba's
``NUMBA_CPU_NAME``, its documented way to make cached code portable):
:data:`SHIPPED_CPU`, x86-64-v3 (AVX2 and FMA: Intel since 2013, AMD since
2015), and are used only on a CPU that has all of :data:`SHIPPED_FEATURES`
(LLVM's view of this one).  A kernel is looked up in the per-user cache
first, then among the shipped kernels, and is compiled (and cached per user)
only when neither has it.  numba accepts a
shipped entry only for the numba version, Python version and platform it was
built with and for the bytecode of the function it was built from; on top of
that every entry is stamped with :func:`kernel_source_stamp`, a hash of all
the modules that hold compiled code (a kernel's callees live in other
modules, so one file's hash, numba's own stamp, would not see them change).
Anything else (another numba, a changed kernel module, an older CPU or
another architecture) compiles as before, into the per-user cache
(:func:`shipped_kernels_unusable` says why).  ``SYMRIDE_SHIPPED_KERNELS`` set to
``0``, ``false``, ``no`` or ``off`` (any case) ignores the shipped kernels;
``1``, ``true``, ``yes``, ``on``, empty or unset uses them; any other value
is warned about (:class:`RuntimeWarning`, naming the accepted values) and
read as the default, on (:func:`shipped_kernels_enabled`).  A cache entry
that cannot be read, or that holds another function's code (two files
swapped or renamed: every entry is checked for the function, module and
argument types it was compiled for before its code is loaded), is skipped
with a :class:`RuntimeWarning` and the function compiled; in the per-user
cache such an entry is deleted.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import platform
import re
import sys
import sysconfig
import warnings
from pathlib import Path

import numba
from numba.core.caching import CompileResultCacheImpl, FunctionCache, UserProvidedCacheLocator, _CacheLocator
from numba.core.funcdesc import FunctionDescriptor
from numba.core.typing.templates import Signature
from platformdirs import user_cache_dir

__all__ = [
    "njit",
    "cache_dir",
    "clear_jit_cache",
    "kernel_source_stamp",
    "runs_shipped_kernels",
    "shipped_kernels_enabled",
    "shipped_kernels_unusable",
    "environment",
    "SHIPPED_DIR",
    "SHIPPED_MANIFEST",
    "SHIPPED_CPU",
    "SHIPPED_FEATURES",
    "KERNEL_SOURCES",
    "SWITCH_OFF",
    "SWITCH_ON",
]

_PACKAGE = Path(__file__).resolve().parent
#: the kernels shipped with the package (numba's cache files for SHIPPED_CPU; tools/kernel_cache.py builds them
#: when the wheel is built), and their manifest (what they were built for and from)
SHIPPED_DIR = _PACKAGE / "_kernelcache"
SHIPPED_MANIFEST = "manifest.json"
#: the CPU level the shipped kernels are compiled for (LLVM's name), and the features it requires of a CPU:
#: x86-64-v3 of the x86-64 psABI (the generic x86-64 level ran the harmonic linearization's root scan 6 % slower)
SHIPPED_CPU = "x86-64-v3"
SHIPPED_FEATURES = frozenset(
    {
        "cx16",
        "sahf",
        "popcnt",
        "sse3",
        "sse4.1",
        "sse4.2",
        "ssse3",  # v2
        "avx",
        "avx2",
        "bmi",
        "bmi2",
        "f16c",
        "fma",
        "lzcnt",
        "movbe",
        "xsave",
    }
)  # v3
#: the modules holding compiled code, relative to the package: together they stamp the shipped kernels
KERNEL_SOURCES = (
    "analysis/kernels.py",
    "design/kernels.py",
    "nonlinear/control.py",
    "nonlinear/events.py",
    "nonlinear/kernels.py",
    "nonlinear/single_link.py",
)
#: set by tools/kernel_cache.py only: the folder the shipped kernels are being built in
_BUILD_ENV = "_SYMRIDE_KERNEL_CACHE_BUILD"
#: "0", "false", "no", "off" ignore the shipped kernels (documented in docs/cli.md)
_SHIPPED_ENV = "SYMRIDE_SHIPPED_KERNELS"
#: the values of SYMRIDE_SHIPPED_KERNELS that switch the shipped kernels off, and on (any case; unset is on)
SWITCH_OFF = ("0", "false", "no", "off")
SWITCH_ON = ("1", "true", "yes", "on", "")


class _ForeignEntry(Exception):
    """A cache entry holding the code of another function or signature (files swapped or renamed)."""


def _foreign(payload, py_func, sig) -> str | None:
    """Why the cached *payload* is not *py_func*'s code for the argument types *sig*, or None.

    Read from the pickled function descriptor and signature, before any of its code is loaded.
    """
    items = payload if isinstance(payload, tuple) else ()
    fndesc = next((x for x in items if isinstance(x, FunctionDescriptor)), None)
    signature = next((x for x in items if isinstance(x, Signature)), None)
    if fndesc is None or signature is None:
        return "not a compiled function"
    if (fndesc.modname, fndesc.qualname) != (py_func.__module__, py_func.__qualname__):
        return f"it holds the code of {fndesc.modname}.{fndesc.qualname}"
    args = tuple(sig.args) if isinstance(sig, Signature) else tuple(sig)  # an explicit signature, or the types
    if tuple(signature.args) != args:
        return f"it holds the code for argument types {signature.args}, not {args}"
    return None


def _load_checked(cache: FunctionCache, sig, target_context):
    """numba's ``Cache._load_overload``, refusing an entry of another function before rebuilding its code."""
    if not cache._enabled:
        return None
    key = cache._index_key(sig, target_context.codegen())
    payload = cache._cache_file.load(key)
    if payload is None:
        return None
    reason = _foreign(payload, cache._py_func, sig)
    if reason:
        raise _ForeignEntry(reason)
    return cache._impl.rebuild(target_context, payload)


@functools.cache
def shipped_kernels_enabled() -> bool:
    """Whether ``SYMRIDE_SHIPPED_KERNELS`` lets the shipped kernels be used (module notes); read once.

    Examples
    --------
    >>> isinstance(shipped_kernels_enabled(), bool)
    True
    """
    value = os.environ.get(_SHIPPED_ENV, "").strip().lower()
    if value in SWITCH_OFF:
        return False
    if value not in SWITCH_ON:
        warnings.warn(
            f"symride: {_SHIPPED_ENV}={os.environ[_SHIPPED_ENV][:40]!r} is not a switch: "
            f"{', '.join(SWITCH_OFF)} turn the shipped kernels off, {', '.join(SWITCH_ON[:-1])} or empty "
            "turn them on; using them (the default)",
            RuntimeWarning,
            stacklevel=2,
        )
    return True


def cache_dir() -> Path:
    """The folder symride's compiled kernels are cached in (it may not exist yet).

    Examples
    --------
    >>> cache_dir().name
    'numba'
    """
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        return Path(user).expanduser() / "symride" / "numba"
    return Path(user_cache_dir("symride", appauthor=False)) / "numba"


#: a sub-folder of :func:`cache_dir` that numba's locator makes (a source folder's name and its sha1)
_CACHE_SUBDIR = re.compile(r"[A-Za-z0-9_.-]{1,100}_[0-9a-f]{40}")
#: the files numba writes there: an index and the compiled code of each entry
_RHS_FILE = re.compile(r"rhs_[0-9a-f]{32}\.py")
_CACHE_FILE = re.compile(r"[A-Za-z0-9_.<>-]{1,200}\.(nbi|nbc)")


def clear_jit_cache() -> None:
    """Delete every cached compiled kernel in the per-user cache (the shipped kernels are not touched).

    Only what symride's numba locator writes is deleted: ``*.nbi`` and ``*.nbc`` files in the real
    (not linked) sub-folders named ``<source folder>_<sha1>``, and the generated right-hand sides'
    modules ``rhs/rhs_<hash>.py``, then those sub-folders and the cache folder itself when they are left
    empty.  A link, or any other file or folder a user put there,
    is left alone (``NUMBA_CACHE_DIR`` may point at a folder of the user's own).
    """
    root = cache_dir()
    try:
        subdirs = list(os.scandir(root)) if not root.is_symlink() else []
    except OSError:
        return
    for sub in subdirs:
        if not (_CACHE_SUBDIR.fullmatch(sub.name) and sub.is_dir(follow_symlinks=False)):
            continue
        try:
            entries = list(os.scandir(sub.path))
        except OSError:
            continue
        for entry in entries:
            if _CACHE_FILE.fullmatch(entry.name) and entry.is_file(follow_symlinks=False):
                with contextlib.suppress(OSError):
                    os.unlink(entry.path)
        with contextlib.suppress(OSError):
            os.rmdir(sub.path)  # only when empty
    # the generated right-hand sides' modules (symride.nonlinear.kernels.model_rhs): rhs/rhs_<hash>.py
    rhs = root / "rhs"
    if rhs.is_dir() and not rhs.is_symlink():
        for entry in list(os.scandir(rhs)):
            if _RHS_FILE.fullmatch(entry.name) and entry.is_file(follow_symlinks=False):
                with contextlib.suppress(OSError):
                    os.unlink(entry.path)
        with contextlib.suppress(OSError):
            os.rmdir(rhs)
    with contextlib.suppress(OSError):
        os.rmdir(root)


@functools.cache
def kernel_source_stamp() -> str:
    """sha256 of the modules that hold compiled code (:data:`KERNEL_SOURCES`): the shipped kernels' stamp.

    Examples
    --------
    >>> len(kernel_source_stamp())
    64
    """
    digest = hashlib.sha256()
    for rel in KERNEL_SOURCES:
        digest.update(rel.encode() + b"\0" + (_PACKAGE / rel).read_bytes() + b"\0")
    return digest.hexdigest()


class _UserCacheLocator(UserProvidedCacheLocator):
    """numba locator pointing into :func:`cache_dir`, keyed by the source folder."""

    def __init__(self, py_func, py_file):
        super().__init__(py_func, py_file)
        self._cache_path = os.path.join(str(cache_dir()), self.get_suitable_cache_subpath(py_file))

    @classmethod
    def from_function(cls, py_func, py_file):
        if not os.path.exists(py_file):
            return None
        locator = cls(py_func, py_file)
        try:
            locator.ensure_cache_path()
        except OSError:
            return None
        return locator


class _UserCacheImpl(CompileResultCacheImpl):
    _locator_classes = [_UserCacheLocator]


class _SafeFunctionCache(FunctionCache):
    """A function cache whose unreadable entries are discarded, not fatal."""

    _impl_class = _UserCacheImpl

    def __init__(self, py_func, shipped: FunctionCache | None = None):
        super().__init__(py_func)
        self._shipped = shipped

    def _discard(self, exc: BaseException) -> None:
        base = self._impl.filename_base
        folder = Path(self.cache_path)
        for path in [folder / f"{base}.nbi", *folder.glob(f"{base}.*.nbc")]:
            try:
                path.unlink()
            except OSError:
                pass
        warnings.warn(
            f"symride: discarded a corrupted compiled-code cache entry for {self._name} in {folder} "
            f"({type(exc).__name__}: {exc}); compiling again",
            RuntimeWarning,
            stacklevel=3,
        )

    def _load_overload(self, sig, target_context):
        return _load_checked(self, sig, target_context)

    def load_overload(self, sig, target_context):
        try:
            data = super().load_overload(sig, target_context)
        except Exception as exc:  # unpickling garbage raises anything, and another function's code is refused
            self._discard(exc)
            data = None
        if data is None and self._shipped is not None:
            data = self._shipped.load_overload(sig, target_context)
        return data

    def save_overload(self, sig, data):
        try:
            super().save_overload(sig, data)
        except OSError:
            self.disable()  # the folder went away or became read-only: keep the code in memory
        except Exception as exc:  # an unreadable index met while saving
            self._discard(exc)
            try:
                super().save_overload(sig, data)
            except Exception:
                self.disable()


def _shipped_root() -> Path:
    return Path(os.environ[_BUILD_ENV]) if os.environ.get(_BUILD_ENV) else SHIPPED_DIR


class _ShippedLocator(_CacheLocator):
    """A package function's place among the shipped kernels: one folder per subpackage (``nonlinear``...),
    stamped with :func:`kernel_source_stamp`; functions outside the package have none."""

    def __init__(self, py_func, py_file):
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(_shipped_root() / Path(py_file).resolve().parent.relative_to(_PACKAGE))

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return kernel_source_stamp()

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        if not Path(py_file).resolve().is_relative_to(_PACKAGE):
            return None
        return cls(py_func, py_file)


class _ShippedCacheImpl(CompileResultCacheImpl):
    _locator_classes = [_ShippedLocator]


class _ShippedFunctionCache(FunctionCache):
    """The shipped kernels of one function: read at run time; written only by tools/kernel_cache.py,
    in a process compiling for :data:`SHIPPED_CPU`.  Keyed by that CPU level whatever this machine's name
    is (:func:`_shipped_cache` has checked that it runs the code)."""

    _impl_class = _ShippedCacheImpl

    def __init__(self, py_func, building: bool = False):
        super().__init__(py_func)
        self._building = building

    def _index_key(self, sig, codegen):
        sig, magic, hashes = super()._index_key(sig, codegen)
        return sig, (magic[0], SHIPPED_CPU, ""), hashes

    def _load_overload(self, sig, target_context):
        return _load_checked(self, sig, target_context)

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:  # unpickling garbage raises anything, another function's code is refused;
            # the package folder is not ours to mend
            self.disable()
            warnings.warn(
                f"symride: skipped the shipped compiled kernel {self._name} in {self.cache_path} "
                f"({type(exc).__name__}: {exc}); compiling it",
                RuntimeWarning,
                stacklevel=3,
            )
            return None

    def save_overload(self, sig, data):
        if self._building:  # never at run time: the package folder is read-only data
            super().save_overload(sig, data)


@functools.cache
def runs_shipped_kernels() -> bool:
    """Whether this machine's CPU has every feature the shipped kernels' code uses (:data:`SHIPPED_FEATURES`).

    Examples
    --------
    >>> isinstance(runs_shipped_kernels(), bool)
    True
    """
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return False
    host = numba.core.codegen.get_host_cpu_features()  # "+avx2,-avx512f,..." (LLVM's, with the OS's support)
    return SHIPPED_FEATURES <= {f[1:] for f in host.split(",") if f.startswith("+")}


def environment() -> dict:
    """What numba checks a cached entry against: numba and Python versions, platform, machine.

    Examples
    --------
    >>> sorted(environment())
    ['machine', 'numba', 'platform', 'python']
    """
    return {
        "numba": numba.__version__,
        "python": f"{sys.version_info[0]}.{sys.version_info[1]}",
        "platform": sysconfig.get_platform(),
        "machine": platform.machine(),
    }


def shipped_kernels_unusable(folder: Path | None = None) -> str | None:
    """Why the shipped kernels in *folder* (default :data:`SHIPPED_DIR`) are not used here; None when they are.

    Read from their manifest (``manifest.json``, written by ``tools/kernel_cache.py``): none built (an
    editable install, a wheel built without them), built for another numba, Python or platform, from
    other kernel modules (:func:`kernel_source_stamp`), switched off, or a CPU without their features.
    Whatever the reason, the kernels compile into the per-user cache on first use instead.

    Parameters
    ----------
    folder : pathlib.Path, optional
        The folder of shipped kernels to check.

    Examples
    --------
    >>> shipped_kernels_unusable(Path("/nonexistent")).startswith("no shipped kernels")
    True
    """
    folder = SHIPPED_DIR if folder is None else folder
    try:
        found = json.loads((folder / SHIPPED_MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return f"no shipped kernels in {folder}"
    if not isinstance(found, dict):
        return f"no shipped kernels in {folder} (an unreadable {SHIPPED_MANIFEST})"
    wrong = [f"{k} {found.get(k)} (here {v})" for k, v in environment().items() if found.get(k) != v]
    if wrong:
        return f"the shipped kernels were built for {', '.join(wrong)}"
    if found.get("sources") != kernel_source_stamp():
        return f"the shipped kernels were built from other kernel modules ({', '.join(KERNEL_SOURCES)})"
    if not shipped_kernels_enabled():
        return f"{_SHIPPED_ENV} switches them off"
    return None if runs_shipped_kernels() else f"this CPU lacks features of {SHIPPED_CPU}"


def _shipped_cache(py_func) -> _ShippedFunctionCache | None:
    """The shipped kernels of *py_func* (None: switched off, none shipped, a CPU without their features, or
    not a package function)."""
    if not shipped_kernels_enabled() or not SHIPPED_DIR.is_dir() or not runs_shipped_kernels():
        return None
    try:
        return _ShippedFunctionCache(py_func)
    except RuntimeError:  # no locator: the function is not in the package
        return None


def _building_cache(py_func) -> _ShippedFunctionCache | None:
    """The cache tools/kernel_cache.py builds (package functions only), compiled for :data:`SHIPPED_CPU`."""
    if (numba.config.CPU_NAME, numba.config.CPU_FEATURES) != (SHIPPED_CPU, ""):
        raise RuntimeError(
            f"{_BUILD_ENV} is set but NUMBA_CPU_NAME, NUMBA_CPU_FEATURES are "
            f"{numba.config.CPU_NAME!r}, {numba.config.CPU_FEATURES!r}, not {SHIPPED_CPU!r}, '': the "
            "shipped kernels must not use this machine's features (build them with "
            "tools/kernel_cache.py)"
        )
    try:
        return _ShippedFunctionCache(py_func, building=True)
    except RuntimeError:
        return None


def njit(*, cache: bool = True, **options):
    """``numba.njit(**options)`` with symride's per-user disk cache, after the shipped kernels (module notes).

    Parameters
    ----------
    cache : bool
        Cache the compiled code on disk (in :func:`cache_dir`).
    **options
        Passed to :func:`numba.njit` (``nogil``, ``error_model``...).

    Examples
    --------
    >>> @njit(nogil=True)
    ... def twice(x):
    ...     return 2.0 * x
    >>> twice(1.5)
    3.0
    """

    def decorate(func):
        dispatcher = numba.njit(cache=False, **options)(func)
        if cache and os.environ.get(_BUILD_ENV):
            dispatcher._cache = _building_cache(dispatcher.py_func) or dispatcher._cache
        elif cache:
            shipped = _shipped_cache(dispatcher.py_func)
            try:
                dispatcher._cache = _SafeFunctionCache(dispatcher.py_func, shipped)
            except RuntimeError:  # no writable cache folder: compile in memory (as numba does without
                if shipped is not None:  # cache=True), after a look among the shipped kernels
                    dispatcher._cache = shipped
        return dispatcher

    return decorate
