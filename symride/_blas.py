"""Run small dense linear algebra on one BLAS thread.

symride's matrices are small (a few to a few tens of DOF).  On such sizes a
multi-threaded BLAS spends more time waking and synchronising its threads
than computing, and on a 2-core machine its spinning workers also slow the
numpy work in between (measured: the 7-DOF FRF at 2000 frequencies takes
0.86 ms with OpenBLAS' default threads, 0.54 ms on one).  The kernels wrap
their BLAS calls in :func:`single_thread`, which costs about 5 us (it sets
the thread count of each BLAS library threadpoolctl found directly, not
through ``ThreadpoolController.limit``, which queries every library's
information on each entry: 18 us); the library discovery behind it runs
once, on first use.
"""

from __future__ import annotations

import contextlib
from functools import cache

from threadpoolctl import ThreadpoolController

__all__ = ["single_thread", "limit_blas_threads", "blas_libraries"]


@cache
def blas_libraries() -> tuple:
    """threadpoolctl's controllers of the BLAS libraries loaded at first use (``lib_controllers``; a forked
    process inherits them, found once)."""
    return tuple(ThreadpoolController().select(user_api="blas").lib_controllers)


def limit_blas_threads(threads: int) -> None:
    """At most *threads* threads in every BLAS library from now on (a worker process's setting).

    Examples
    --------
    >>> before = [lib.num_threads for lib in blas_libraries()]
    >>> limit_blas_threads(1)
    >>> all(lib.num_threads == 1 for lib in blas_libraries())
    True
    >>> for lib, n in zip(blas_libraries(), before):
    ...     _ = lib.set_num_threads(n)
    """
    for lib in blas_libraries():
        if lib.num_threads > threads:
            lib.set_num_threads(threads)


class _SingleThread(contextlib.AbstractContextManager):
    """Sets every BLAS library above one thread to one on entry; restores those on exit."""

    def __enter__(self):
        saved = []
        for lib in blas_libraries():
            n = lib.num_threads
            if n != 1:
                lib.set_num_threads(1)
                saved.append((lib, n))
        self._saved = saved
        return self

    def __exit__(self, *exc):
        for lib, n in self._saved:
            lib.set_num_threads(n)
        return False


def single_thread() -> contextlib.AbstractContextManager:
    """Context manager limiting the BLAS libraries to one thread (restored on exit).

    Examples
    --------
    >>> import numpy as np
    >>> with single_thread():
    ...     float(np.ones((2, 2)) @ np.ones(2) @ np.ones(2))
    4.0
    """
    return _SingleThread()
