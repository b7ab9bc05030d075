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
"""

from __future__ import annotations

import os
import shutil
import warnings
from pathlib import Path

import numba
from numba.core.caching import CompileResultCacheImpl, FunctionCache, UserProvidedCacheLocator
from platformdirs import user_cache_dir

__all__ = ["njit", "cache_dir", "clear_jit_cache"]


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


def clear_jit_cache() -> None:
    """Delete every cached compiled kernel (the next use compiles again)."""
    shutil.rmtree(cache_dir(), ignore_errors=True)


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

    def _discard(self, exc: BaseException) -> None:
        base = self._impl.filename_base
        folder = Path(self.cache_path)
        for path in [folder / f"{base}.nbi", *folder.glob(f"{base}.*.nbc")]:
            try:
                path.unlink()
            except OSError:
                pass
        warnings.warn(f"symride: discarded a corrupted compiled-code cache entry for {self._name} in {folder} "
                      f"({type(exc).__name__}: {exc}); compiling again", RuntimeWarning, stacklevel=3)

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:  # unpickling garbage raises anything: recover from all of it
            self._discard(exc)
            return None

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


def njit(*, cache: bool = True, **options):
    """``numba.njit(**options)`` with symride's per-user disk cache (see the module notes).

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
        if cache:
            try:
                dispatcher._cache = _SafeFunctionCache(dispatcher.py_func)
            except RuntimeError:
                pass  # no writable cache folder: compile in memory, as numba does without cache=True
        return dispatcher

    return decorate
