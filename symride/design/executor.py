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

Connecting to a scheduler is bounded in time: the address must be
``tcp://host:port`` (or ``host:port``; the other schemes of distributed need
what a command line cannot give: ``inproc://`` a scheduler in this process,
``tls://`` certificates, ``ucx://`` UCX; pass ``client=`` for those), the
handshake must answer as a dask scheduler within *timeout* seconds (a
server that accepts and stays silent, or answers another protocol, is
refused with what was expected), and the scheduler must have a worker
within *timeout* seconds.  The timeout defaults to :data:`DASK_TIMEOUT`
seconds, or to ``SYMRIDE_DASK_TIMEOUT`` when that is set.

New executors subclass :class:`Executor` and go into :data:`EXECUTORS`.

Start-up on Dask
----------------
A worker process pays, before its first task, for importing symride and
its dependencies (SymPy, numba, scipy: 0.6 s on 2 CPUs, 2-5 s when they
are loaded), deriving and compiling the model (0.2 s) and, at its first
task, numba's first dispatch and loading the kernels from the per-user
cache (0.5 s), or compiling them when the cache is empty (10-12 s for the
integrator's with two workers compiling them at once); a design then takes
15-60 ms (benchmarks/bench_cluster.py).  The dask executor pays these once and says how long they
took:

* the workers import the task function's module once, all at the same time
  (:func:`warm_worker`, run on every worker; a worker that has it already
  answers at once, so a worker stays warm across sweeps and commands as
  long as it lives);
* with ``local_first=True`` this process runs the first task itself
  meanwhile (its result is kept), loading or compiling the kernels into the
  per-user cache, which the workers on this machine then load instead of
  each compiling them again.  That saves CPU time, not wall time: the
  workers wait for it (measured on 2 CPUs, an empty cache: the workers'
  first tasks 26-28 s -> 6-7 s, the first sweep no shorter), so it is off
  by default;
* every task is timed where it runs, and :attr:`DaskExecutor.report` (a
  :class:`RunReport`, also logged on the ``symride.design.executor`` logger
  at INFO, which the command line prints) tells the start-up (connecting,
  the workers' imports, each worker's first task over the median task)
  from the tasks' own time.

Keep a client (or an :class:`Executor` instance) across calls so that its
workers stay warm: ``ex = get_executor("dask", client=client)`` and
``sweep(..., executor=ex)`` does not close it, and finds its workers warm the next time.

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

import asyncio
import importlib
import inspect
import logging
import math
import os
import re
import socket
import statistics
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor, as_completed
from concurrent.futures import TimeoutError as FutureTimeout
from dataclasses import dataclass, field

from .._blas import blas_libraries, limit_blas_threads
from ..errors import SymrideError

__all__ = [
    "Executor",
    "SerialExecutor",
    "ProcessExecutor",
    "DaskExecutor",
    "EXECUTORS",
    "get_executor",
    "ExecutorError",
    "dask_timeout",
    "scheduler_address",
    "DASK_TIMEOUT",
    "DASK_TIMEOUT_ENV",
    "DASK_SCHEMES",
    "RunReport",
    "warm_worker",
]

#: where the dask executor logs its :class:`RunReport` (INFO)
log = logging.getLogger(__name__)

#: the most worker processes a local pool starts
MAX_WORKERS = 64
#: seconds the dask executor waits for the scheduler's handshake and again for a worker (default)
DASK_TIMEOUT = 30.0
#: the environment variable that replaces :data:`DASK_TIMEOUT`
DASK_TIMEOUT_ENV = "SYMRIDE_DASK_TIMEOUT"
#: the longest timeout accepted, seconds
MAX_DASK_TIMEOUT = 3600.0
#: address schemes a scheduler address may use
DASK_SCHEMES = ("tcp",)
_ADDRESS = re.compile(
    r"^(?:(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+)"
    r":(?P<port>[0-9]{1,5})$"
)
_OTHER_SCHEMES = {
    "inproc": "a scheduler inside this process: pass client=Client(LocalCluster(processes=False))",
    "tls": "certificates, which a bare address cannot carry: pass client=Client(address, "
    "security=distributed.Security(...))",
    "ucx": "the UCX libraries: pass client=Client(address) where they are installed",
    "ws": "websocket comms: pass client=Client(address)",
    "wss": "websocket comms over TLS: pass client=Client(address, security=...)",
}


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
            blas_libraries()  # found here, once: forked workers inherit them (15 ms each otherwise)
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers, initializer=limit_blas_threads, initargs=(threads,)
            )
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


def dask_timeout(timeout: float | None = None) -> float:
    """The dask executor's timeout: *timeout*, else ``SYMRIDE_DASK_TIMEOUT``, else :data:`DASK_TIMEOUT` seconds.

    Raises
    ------
    ExecutorError
        Not a number in (0, :data:`MAX_DASK_TIMEOUT`] seconds (naming where it came from).

    Examples
    --------
    >>> dask_timeout(2.5)
    2.5
    """
    where = "timeout"
    if timeout is None:
        text = os.environ.get(DASK_TIMEOUT_ENV)
        if text is None or not text.strip():
            return DASK_TIMEOUT
        where = DASK_TIMEOUT_ENV
        try:
            timeout = float(text)
        except ValueError:
            timeout = text
    if (
        isinstance(timeout, bool)
        or not isinstance(timeout, (int, float))
        or not math.isfinite(timeout)
        or not 0 < timeout <= MAX_DASK_TIMEOUT
    ):
        raise ExecutorError(
            f"{where} of the dask executor must be seconds in (0, {MAX_DASK_TIMEOUT:g}], got {str(timeout)[:40]!r}"
        )
    return float(timeout)


def scheduler_address(address: str) -> str:
    """The ``tcp://host:port`` of a scheduler address (``host:port`` gets ``tcp://``).

    Raises
    ------
    ExecutorError
        Not ``[tcp://]host:port`` with a port from 1 to 65535, or a scheme that needs more than an address.

    Examples
    --------
    >>> scheduler_address("127.0.0.1:8786")
    'tcp://127.0.0.1:8786'
    """
    expected = "a dask scheduler's tcp://host:port (for example tcp://127.0.0.1:8786)"
    if not isinstance(address, str):
        raise ExecutorError(f"the scheduler address must be {expected}, got {type(address).__name__}")
    scheme = address.split("://", 1)[0].lower() if "://" in address else "tcp"
    if scheme in _OTHER_SCHEMES:
        raise ExecutorError(
            f"scheduler {address[:80]!r}: {scheme}:// needs {_OTHER_SCHEMES[scheme]}; a "
            f"scheduler address takes the schemes {', '.join(s + '://' for s in DASK_SCHEMES)}"
        )
    m = _ADDRESS.match(address)
    if m is None or scheme not in DASK_SCHEMES or not 1 <= int(m["port"]) <= 65535:
        raise ExecutorError(
            f"scheduler {address[:80]!r} is not {expected} (schemes: {', '.join(s + '://' for s in DASK_SCHEMES)})"
        )
    return f"tcp://{m['host']}:{int(m['port'])}"


def _identity(distributed, address: str, timeout: float) -> dict:
    """The scheduler's identity reply: the connection (with distributed's own handshake) and the identity
    exchange each bounded by *timeout*, so the whole within about twice it; in a thread of its own, so that a
    caller's running event loop, a notebook's, is left alone.  *distributed* is the module."""

    async def exchange():
        # distributed's connect retries a refused connection until its timeout (then OSError); the outer
        # bound only catches a connect that hangs past it, so a refused port is told from a silent server
        comm = await asyncio.wait_for(distributed.comm.connect(address, timeout=timeout), 2 * timeout)
        try:
            await asyncio.wait_for(comm.write({"op": "identity"}), timeout)
            return await asyncio.wait_for(comm.read(), timeout)
        finally:
            comm.abort()

    with ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, exchange()).result(3 * timeout + 5.0)


@dataclass(frozen=True)
class RunReport:
    """How long a run of tasks on a cluster took: its start-up against the tasks themselves (seconds).

    Attributes
    ----------
    tasks : int
        Tasks run (``local_tasks`` of them in this process).
    workers : int
        Workers that ran tasks.
    wall_s : float
        The whole :meth:`Executor.map`, connecting included when it was the executor's first.
    connect_s : float
        Connecting to the scheduler and waiting for a worker (0 after the executor's first run).
    import_s : dict of str to float
        Per worker, importing the task function's module (0 for a worker that had it: warm).
    first_task_s : dict of str to float
        Per worker, its first task (it derives the model and loads the kernels).
    median_task_s : float
        The median of the other tasks (NaN with one task per worker).
    compute_s : float
        Every task's own time, summed.
    local_tasks : int
        Tasks run in this process (the first, with ``local_first``).
    """

    tasks: int
    workers: int
    wall_s: float
    connect_s: float
    import_s: dict = field(default_factory=dict)
    first_task_s: dict = field(default_factory=dict)
    median_task_s: float = math.nan
    compute_s: float = 0.0
    local_tasks: int = 0

    @property
    def startup_s(self) -> float:
        """Connecting, the slowest worker's import and its first task's excess over the median task."""
        typical = 0.0 if math.isnan(self.median_task_s) else self.median_task_s
        excess = max((t - typical for t in self.first_task_s.values()), default=0.0)
        return self.connect_s + max(self.import_s.values(), default=0.0) + max(excess, 0.0)

    def describe(self) -> str:
        """One line: the start-up and its parts against the tasks."""
        imports = max(self.import_s.values(), default=0.0)
        firsts = sorted(self.first_task_s.values())
        first = f"{firsts[0]:.2f}-{firsts[-1]:.2f} s" if len(firsts) > 1 else (f"{firsts[0]:.2f} s" if firsts else "-")
        median = "-" if math.isnan(self.median_task_s) else f"{self.median_task_s * 1000:.0f} ms"
        warm = "warm workers" if imports == 0.0 else f"importing symride on the workers {imports:.2f} s"
        return (
            f"{self.tasks} tasks on {self.workers} worker(s) in {self.wall_s:.2f} s: start-up "
            f"{self.startup_s:.2f} s (connecting {self.connect_s:.2f} s, {warm}, each worker's first task "
            f"{first} against the median {median}), tasks {self.compute_s:.2f} s of compute"
            + (f", {self.local_tasks} of them in this process" if self.local_tasks else "")
        )

    def as_dict(self) -> dict:
        """The report as JSON-ready numbers (``startup_s`` included)."""
        return {
            "tasks": self.tasks,
            "workers": self.workers,
            "wall_s": self.wall_s,
            "connect_s": self.connect_s,
            "import_s": dict(self.import_s),
            "first_task_s": dict(self.first_task_s),
            "median_task_s": None if math.isnan(self.median_task_s) else self.median_task_s,
            "compute_s": self.compute_s,
            "local_tasks": self.local_tasks,
            "startup_s": self.startup_s,
        }


def warm_worker(module: str) -> float:
    """Import *module* in this (worker) process: the seconds it took, 0.0 when it was imported already.

    Parameters
    ----------
    module : str
        A module's dotted name (a task function's ``__module__``).

    Returns
    -------
    float
        Seconds spent importing it here; 0.0 for a warm process.

    Examples
    --------
    >>> warm_worker("symride.design.executor")
    0.0
    """
    if module in sys.modules:
        return 0.0
    start = time.perf_counter()
    importlib.import_module(module)
    return time.perf_counter() - start


def _warm(module: str) -> tuple[str, float]:
    """:func:`warm_worker` on a worker, with where it ran (the key of :class:`RunReport`'s dictionaries)."""
    return _where(), warm_worker(module)


def _where() -> str:
    """This process, as ``host:pid`` (the worker a timed task ran on)."""
    return f"{socket.gethostname()}:{os.getpid()}"


@dataclass(frozen=True)
class _Timed:
    """*fn* timed where it runs: ``(result, where, seconds)``."""

    fn: Callable

    def __call__(self, task):
        start = time.perf_counter()
        result = self.fn(task)
        return result, _where(), time.perf_counter() - start


class DaskExecutor(Executor):
    """Tasks on a ``dask.distributed`` cluster: a scheduler address or an existing ``Client``.

    Parameters
    ----------
    scheduler : str, optional
        ``tcp://host:port`` of a running scheduler (see the module notes).
    client : distributed.Client, optional
        A client of the caller's (any scheme); exactly one of *scheduler* and *client*.
    timeout : float, optional
        Seconds for the handshake and again for a worker to be there (default ``SYMRIDE_DASK_TIMEOUT`` or
        :data:`DASK_TIMEOUT`).
    local_first : bool
        Run the first task of each :meth:`map` in this process while the workers import (default False; see
        the module notes): its kernels are then compiled once on this machine, while the workers wait.

    Raises
    ------
    ExecutorError
        A bad address, no dask scheduler answering there in time (silent, refused, or another protocol), or
        no worker in time; the message names the address, what was expected and the timeout.
    """

    name = "dask"

    def __init__(
        self, scheduler: str | None = None, client=None, timeout: float | None = None, local_first: bool = False
    ):
        started = time.perf_counter()
        #: the :class:`RunReport` of the last :meth:`map` (None before the first)
        self.report: RunReport | None = None
        self.local_first = bool(local_first)
        if (scheduler is None) == (client is None):
            raise ExecutorError("the dask executor takes a scheduler address or a client (exactly one)")
        wait = dask_timeout(timeout)
        address = scheduler_address(scheduler) if scheduler is not None else None
        try:
            import distributed  # optional and heavy: loaded when a dask executor is made
        except ImportError:
            raise ExecutorError("the dask executor needs dask.distributed: pip install 'symride[dask]'") from None
        hint = f"(timeout {wait:g} s: set {DASK_TIMEOUT_ENV}=SECONDS or --scheduler-timeout to change it)"
        self._own = client is None
        if client is None:
            self._check_scheduler(distributed, address, wait, hint)
            try:
                client = distributed.Client(address, timeout=wait)
            except (OSError, TimeoutError, FutureTimeout, MemoryError, ValueError, TypeError) as exc:
                raise ExecutorError(
                    f"scheduler {address}: the connection failed ({type(exc).__name__}: {str(exc)[:120]}) {hint}"
                ) from None
        self.client = client
        try:
            client.wait_for_workers(1, timeout=wait)
        except (OSError, TimeoutError, FutureTimeout):
            where = address or getattr(getattr(client, "scheduler", None), "address", "the client's scheduler")
            if self._own:
                self.close()
            raise ExecutorError(
                f"scheduler {where} has no worker after {wait:g} s: start one (dask worker {where}) {hint}"
            ) from None
        self._connect_s = time.perf_counter() - started  # reported by the first map

    @staticmethod
    def _check_scheduler(distributed, address: str, wait: float, hint: str) -> None:
        expected = "a dask scheduler"
        try:
            reply = _identity(distributed, address, wait)
        except (TimeoutError, FutureTimeout):
            raise ExecutorError(
                f"scheduler {address}: nothing answered the handshake of {expected} within "
                f"{wait:g} s: is it a dask scheduler's tcp://host:port? {hint}"
            ) from None
        except MemoryError:
            raise ExecutorError(
                f"scheduler {address} answered, but not as {expected} (another protocol, HTTP "
                f"or garbage): give a dask scheduler's tcp://host:port {hint}"
            ) from None
        except OSError as exc:
            raise ExecutorError(
                f"scheduler {address}: cannot connect ({type(exc).__name__}: {str(exc)[:120]}): "
                f"is {expected} running there? {hint}"
            ) from None
        except Exception as exc:  # whatever a garbled reply makes the deserialiser raise
            raise ExecutorError(
                f"scheduler {address} answered, but not as {expected} ({type(exc).__name__} "
                f"reading its reply): give a dask scheduler's tcp://host:port {hint}"
            ) from None
        if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
            what = reply.get("type") if isinstance(reply, dict) else type(reply).__name__
            raise ExecutorError(
                f"scheduler {address} answered as {str(what)[:40]!r}, not as {expected}: give "
                f"the scheduler's tcp://host:port {hint}"
            )

    def map(self, fn, tasks, progress=None):
        """Run ``fn(task)`` for every task; the results in task order; :attr:`report` says where the time went.

        Parameters
        ----------
        fn : callable
            A picklable function of one task (a module's function: its module is what the workers import).
        tasks : sequence
            Picklable tasks.
        progress : callable, optional
            Called with ``(done, total)`` after each finished task.

        Raises
        ------
        ExecutorError
            A worker cannot import *fn*'s module (symride missing there).
        """
        import distributed  # already imported by __init__

        tasks = list(tasks)
        started = time.perf_counter()
        connect, self._connect_s = self._connect_s, 0.0
        local = 1 if self.local_first and len(tasks) > 1 else 0
        timed = _Timed(fn)
        module = getattr(fn, "__module__", None)  # None: a callable object of no module (nothing to import)
        with ThreadPoolExecutor(1) as pool:  # the workers import while this process runs the first task
            imports = pool.submit(self.client.run, _warm, module) if module else None
            first = [timed(t) for t in tasks[:local]]
            try:
                import_s = dict(imports.result().values()) if imports else {}
            except Exception as exc:  # distributed re-raises what the worker raised (an ImportError...)
                raise ExecutorError(
                    f"a worker of the dask cluster cannot import {module} ({type(exc).__name__}: "
                    f"{str(exc)[:160]}): every worker needs symride installed, at this version"
                ) from None
        if progress and local:
            progress(1, len(tasks))
        futures = self.client.map(timed, tasks[local:], pure=False)
        if progress:
            for i, _ in enumerate(distributed.as_completed(futures), local + 1):
                progress(i, len(tasks))
        runs = first + self.client.gather(futures)
        self.report = _report(runs, local, connect + time.perf_counter() - started, connect, import_s)
        log.info("dask: %s", self.report.describe())
        return [r for r, _, _ in runs]

    def close(self):
        if self._own:
            self.client.close()


def _report(runs: list, local: int, wall: float, connect: float, import_s: dict) -> RunReport:
    """The :class:`RunReport` of timed *runs* ``(result, where, seconds)``, the first *local* in this process."""
    firsts: dict = {}
    others = []
    for _, where, seconds in runs[local:]:
        if where in firsts:
            others.append(seconds)
        else:
            firsts[where] = seconds
    return RunReport(
        len(runs),
        len(firsts),
        wall,
        connect,
        {str(k): float(v) for k, v in import_s.items()},
        firsts,
        statistics.median(others) if others else math.nan,
        sum(s for _, _, s in runs),
        local,
    )


#: executor name -> class; extend with your own :class:`Executor` subclass
EXECUTORS: dict[str, type[Executor]] = {"serial": SerialExecutor, "processes": ProcessExecutor, "dask": DaskExecutor}


def get_executor(executor: str | Executor | None = None, **options) -> Executor:
    """An executor from its name (``serial``, ``processes``, ``dask``) and options, or the one given.

    Parameters
    ----------
    executor : str, Executor or None
        A name of :data:`EXECUTORS`, an executor (returned as it is), or None for ``serial``.
    **options
        Options of the named executor (its class's parameters, e.g. the number of workers)."""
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
        raise TypeError(
            f"unknown option(s) {', '.join(unknown)} of the {executor} executor (valid: {', '.join(valid) or 'none'})"
        )
    return cls(**options)
