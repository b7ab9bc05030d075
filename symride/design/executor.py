"""Where the independent evaluations of a design study run: one seam, three executors.

Sweeps and multi-start optimisations evaluate many designs that do not depend
on one another.  An :class:`Executor` maps a picklable function over a list
of picklable tasks and returns the results in task order, so a study gives
identical numbers whichever executor runs it (every task carries its own
seed; nothing depends on the order tasks finish in).

=============  ==============================================================
``serial``     in this process, one task after another (the default)
``processes``  a local pool of worker processes (``concurrent.futures``); each
               worker derives a model once and keeps it (the registry cache)
               and runs BLAS on its share of the CPUs (see below)
``dask``       a ``dask.distributed`` cluster: ``scheduler="tcp://host:8786"``
               connects to a running scheduler, ``client=`` takes a ``Client``
               (for example one on a ``LocalCluster``); needs the ``dask``
               extra (``pip install symride[dask]``)
=============  ==============================================================

New executors subclass :class:`Executor` and go into :data:`EXECUTORS`.

A worker process limits its BLAS libraries to ``cpu_count // workers``
threads (at least one), the rule loky applies to joblib's workers: numpy
calls BLAS and LAPACK on small matrices inside every design (the
simulator's inverse and eigenvalues, the ride's modes), and with each
worker's BLAS keeping threads for every CPU, those threads spin on the
CPUs the other workers compute on.  Measured on 2 CPUs, a sweep of 64
designs of the bounce seat by integration: the workers' busy time went from
1.65-2.3 s each to 1.49-1.58 s (the serial sweep 2.9-3.0 s).  The parent
finds the BLAS libraries (:func:`symride._blas.blas_libraries`) before it
forks, so the workers do not search again (15 ms each).
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

from .._blas import blas_libraries, limit_blas_threads
from ..errors import SymrideError

__all__ = ["Executor", "SerialExecutor", "ProcessExecutor", "DaskExecutor", "EXECUTORS", "get_executor",
           "ExecutorError"]

#: the most worker processes a local pool starts
MAX_WORKERS = 64


class ExecutorError(SymrideError, ValueError):
    """An unknown executor or invalid executor options."""


class Executor:
    """Maps a function over tasks; results come back in task order.

    Subclasses implement :meth:`map`.  *progress*, when given, is called with
    ``(done, total)`` after each finished task (in the order they finish).
    """

    name = "base"

    def map(self, fn: Callable, tasks: Sequence, progress: Callable | None = None) -> list:
        raise NotImplementedError

    def imap(self, fn: Callable, tasks: Sequence) -> Iterator[tuple[int, object]]:
        """Yield ``(index, result)`` for each task as it finishes (in any order).

        The default runs :meth:`map` and yields in task order; executors that
        can report tasks one at a time override it.
        """
        yield from enumerate(self.map(fn, tasks))

    def close(self) -> None:
        """Release workers or connections (a no-op for the serial executor)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class SerialExecutor(Executor):
    """Every task in this process, in order."""

    name = "serial"

    def map(self, fn, tasks, progress=None):
        out = []
        for i, task in enumerate(tasks, 1):
            out.append(fn(task))
            if progress:
                progress(i, len(tasks))
        return out

    def imap(self, fn, tasks):
        for i, task in enumerate(tasks):
            yield i, fn(task)


class ProcessExecutor(Executor):
    """A local pool of *workers* processes (default: the number of CPUs, at most :data:`MAX_WORKERS`)."""

    name = "processes"

    def __init__(self, workers: int | None = None):
        n = workers if workers is not None else (os.cpu_count() or 1)
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_WORKERS:
            raise ExecutorError(f"workers must be an integer from 1 to {MAX_WORKERS}, got {workers!r}")
        self.workers = n
        self._pool: ProcessPoolExecutor | None = None

    def _started(self) -> ProcessPoolExecutor:
        if self._pool is None:
            threads = max(1, (os.cpu_count() or 1) // self.workers)
            blas_libraries()             # found here, once: forked workers inherit them (15 ms each otherwise)
            self._pool = ProcessPoolExecutor(max_workers=self.workers, initializer=limit_blas_threads,
                                             initargs=(threads,))
        return self._pool

    def map(self, fn, tasks, progress=None):
        pool = self._started()
        futures = [pool.submit(fn, t) for t in tasks]
        if progress:
            for i, fut in enumerate(as_completed(futures), 1):
                progress(i, len(futures))
        return [f.result() for f in futures]

    def imap(self, fn, tasks):
        pool = self._started()
        futures = {pool.submit(fn, t): i for i, t in enumerate(tasks)}
        try:
            for fut in as_completed(futures):
                yield futures[fut], fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    def close(self):
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


class DaskExecutor(Executor):
    """Tasks on a ``dask.distributed`` cluster: a scheduler address or an existing ``Client``."""

    name = "dask"

    def __init__(self, scheduler: str | None = None, client=None):
        if (scheduler is None) == (client is None):
            raise ExecutorError("the dask executor takes a scheduler address or a client (exactly one)")
        try:
            import distributed                      # optional and heavy: loaded when a dask executor is made
        except ImportError:
            raise ExecutorError("the dask executor needs dask.distributed: pip install 'symride[dask]'") from None
        self._own = client is None
        self.client = distributed.Client(scheduler) if client is None else client

    def map(self, fn, tasks, progress=None):
        futures = self.client.map(fn, list(tasks), pure=False)
        if progress:
            import distributed                      # already imported by __init__
            for i, _ in enumerate(distributed.as_completed(futures), 1):
                progress(i, len(futures))
        return self.client.gather(futures)

    def close(self):
        if self._own:
            self.client.close()


#: executor name -> class; extend with your own :class:`Executor` subclass
EXECUTORS: dict[str, type[Executor]] = {"serial": SerialExecutor, "processes": ProcessExecutor,
                                        "dask": DaskExecutor}


def get_executor(executor: str | Executor | None = None, **options) -> Executor:
    """An executor from its name (``serial``, ``processes``, ``dask``) and options, or the one given."""
    if executor is None:
        executor = "serial"
    if isinstance(executor, Executor):
        if options:
            raise TypeError(f"executor options {sorted(options)} given with an Executor instance")
        return executor
    cls = EXECUTORS.get(executor)
    if cls is None:
        raise ExecutorError(f"unknown executor {executor!r} (valid: {', '.join(EXECUTORS)})")
    valid = [n for n in inspect.signature(cls).parameters if n != "self"]
    unknown = sorted(set(options) - set(valid))
    if unknown:
        raise TypeError(f"unknown option(s) {', '.join(unknown)} of the {executor} executor "
                        f"(valid: {', '.join(valid) or 'none'})")
    return cls(**options)
