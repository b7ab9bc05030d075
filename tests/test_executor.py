"""The local process pool: its workers' BLAS threads (the executors' numbers are tested in test_sweep.py)."""

import math
import os
import socket
import threading
import time

import pytest
from threadpoolctl import threadpool_info

from symride.cli import main
from symride.design.executor import (
    DASK_TIMEOUT,
    DASK_TIMEOUT_ENV,
    DaskExecutor,
    ExecutorError,
    ProcessExecutor,
    RunReport,
    SerialExecutor,
    _report,
    dask_timeout,
    warm_worker,
)


def _blas_threads(_task) -> list[int]:
    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


@pytest.mark.parametrize("workers", [1, 2], ids=["one-worker", "two-workers"])
def test_workers_run_blas_on_their_share_of_the_cpus(workers):
    with ProcessExecutor(workers=workers) as pool:
        found = pool.map(_blas_threads, list(range(2 * workers)))
    share = max(1, (os.cpu_count() or 1) // workers)
    assert all(found), "no BLAS library found in a worker"
    assert all(n == share for threads in found for n in threads), (found, share)


# ---------------------------------------------------------------- issue 22: the dask scheduler, bounded in time
try:
    import distributed
except ImportError:  # the dask extra is optional: the address and timeout checks run without it
    distributed = None
needs_dask = pytest.mark.skipif(distributed is None, reason="the dask extra is not installed")

_TIMEOUT = 1.0


@pytest.fixture
def responder():
    """Start a TCP server on 127.0.0.1 that accepts and answers every connection with *reply* (None: stays
    silent); yields the starter, closes every server and connection after the test."""
    sockets = []

    def start(reply: bytes | None) -> str:
        server = socket.socket()
        server.bind(("127.0.0.1", 0))
        server.listen(8)
        server.settimeout(10.0)
        sockets.append(server)

        def serve():
            while True:
                try:
                    conn, _ = server.accept()
                except OSError:
                    return
                sockets.append(conn)
                if reply is not None:
                    try:
                        conn.recv(4096)
                        conn.sendall(reply)
                    except OSError:
                        pass

        threading.Thread(target=serve, daemon=True).start()
        return f"tcp://127.0.0.1:{server.getsockname()[1]}"

    yield start
    for s in sockets:
        s.close()


@pytest.mark.slow
@needs_dask
@pytest.mark.parametrize(
    "reply, message",
    [
        (None, "nothing answered the handshake of a dask scheduler within 1 s"),
        (b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n", "answered, but not as a dask scheduler"),
        (b"SSH-2.0-OpenSSH_9.6\r\n", "answered, but not as a dask scheduler"),
        (b"\xff" * 64, "answered, but not as a dask scheduler"),
        (b"\x00" * 8, "answered, but not as a dask scheduler"),
    ],
    ids=["silent", "http", "ssh-banner", "ff-garbage", "zero-garbage"],
)
def test_a_server_that_is_not_a_dask_scheduler_is_refused_in_time(responder, reply, message):
    address = responder(reply)
    t0 = time.perf_counter()
    with pytest.raises(ExecutorError) as info:
        DaskExecutor(address, timeout=_TIMEOUT)
    assert time.perf_counter() - t0 < 8 * _TIMEOUT
    text = str(info.value)
    assert message in text and address in text and "tcp://host:port" in text and DASK_TIMEOUT_ENV in text
    assert "MemoryError" not in text and "EiB" not in text


@needs_dask
def test_a_closed_port_is_refused_in_time(responder):
    with socket.socket() as probe:  # a port nothing listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    t0 = time.perf_counter()
    with pytest.raises(ExecutorError, match=f"scheduler tcp://127.0.0.1:{port}: cannot connect"):
        DaskExecutor(f"127.0.0.1:{port}", timeout=_TIMEOUT)
    assert time.perf_counter() - t0 < 8 * _TIMEOUT


@pytest.mark.parametrize(
    "address, message",
    [
        ("inproc://192.0.2.2/1/1", "inproc:// needs a scheduler inside this process"),
        ("tls://127.0.0.1:8786", "tls:// needs certificates"),
        ("ucx://127.0.0.1:8786", "ucx:// needs the UCX libraries"),
        ("ws://127.0.0.1:8786", "ws:// needs websocket comms"),
        ("http://127.0.0.1:8787", "is not a dask scheduler's tcp://host:port"),
        ("tcp://", "is not a dask scheduler's tcp://host:port"),
        ("tcp://host", "is not a dask scheduler's tcp://host:port"),
        ("tcp://host:0", "is not a dask scheduler's tcp://host:port"),
        ("tcp://host:70000", "is not a dask scheduler's tcp://host:port"),
        ("tcp://ho st:1", "is not a dask scheduler's tcp://host:port"),
        ("", "is not a dask scheduler's tcp://host:port"),
    ],
    ids=["inproc", "tls", "ucx", "ws", "http", "no-host", "no-port", "port-0", "port-70000", "space", "empty"],
)
def test_scheduler_addresses_are_checked_before_connecting(address, message):
    with pytest.raises(ExecutorError, match="schemes: tcp://|schemes tcp://") as info:
        DaskExecutor(address, timeout=_TIMEOUT)
    assert message in str(info.value)


@pytest.mark.parametrize(
    "where, value",
    [
        ("argument", 0.0),
        ("argument", -1.0),
        ("argument", float("nan")),
        ("argument", float("inf")),
        ("argument", 1e9),
        ("argument", True),
        ("env", "soon"),
        ("env", "0"),
        ("env", "nan"),
    ],
    ids=["zero", "negative", "nan", "inf", "huge", "bool", "env-text", "env-zero", "env-nan"],
)
def test_the_timeout_is_checked(monkeypatch, where, value):
    if where == "env":
        monkeypatch.setenv(DASK_TIMEOUT_ENV, value)
    with pytest.raises(ExecutorError, match=r"must be seconds in \(0, 3600\]") as info:
        dask_timeout(value if where == "argument" else None)
    assert (DASK_TIMEOUT_ENV if where == "env" else "timeout") in str(info.value)


def test_the_timeout_comes_from_the_environment(monkeypatch):
    monkeypatch.setenv(DASK_TIMEOUT_ENV, "2.5")
    assert dask_timeout() == 2.5 and dask_timeout(4) == 4.0
    monkeypatch.delenv(DASK_TIMEOUT_ENV)
    assert dask_timeout() == DASK_TIMEOUT


@pytest.fixture(scope="module")
def workerless():
    """A scheduler on tcp://127.0.0.1 with no worker (in this process)."""
    with distributed.LocalCluster(
        n_workers=0, processes=False, protocol="tcp://", host="127.0.0.1", dashboard_address=None
    ) as cluster:
        yield cluster


@pytest.mark.slow
@needs_dask
@pytest.mark.parametrize("how", ["address", "client"])
def test_a_scheduler_without_workers_is_refused_in_time(workerless, how):
    client = distributed.Client(workerless) if how == "client" else None
    t0 = time.perf_counter()
    try:
        with pytest.raises(ExecutorError, match=r"has no worker after 1 s: start one \(dask worker tcp://127"):
            DaskExecutor(workerless.scheduler_address if how == "address" else None, client=client, timeout=_TIMEOUT)
        assert time.perf_counter() - t0 < 8 * _TIMEOUT
    finally:
        if client is not None:
            client.close()


@needs_dask
def test_the_cli_names_the_bad_scheduler(responder, monkeypatch, capsys):
    monkeypatch.setenv(DASK_TIMEOUT_ENV, "1")
    address = responder(b"HTTP/1.1 200 OK\r\n\r\nhello")
    assert (
        main(
            ["sweep", "seat_bounce", "--vary", "Kz=7000,8000", "--excitation", "silsoe_approx", "--scheduler", address]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert err.startswith("symride: error: scheduler ") and "internal error" not in err


# ---------------------------------------------------------------- issue 25: the cluster's start-up, paid once and reported
@pytest.mark.parametrize(
    ("runs", "local", "import_s", "firsts", "median", "startup"),
    [
        # two workers, a slow first task each (the model derived, the kernels loaded), then 10 ms tasks;
        # startup = connect 0.5 + slowest import 2.0 + largest first-task excess (1.2 - 0.01)
        (
            [(0, "a", 1.0), (1, "b", 0.8), (2, "a", 0.01), (3, "b", 0.01), (4, "a", 0.01)],
            0,
            {"a": 2.0, "b": 1.5},
            {"a": 1.0, "b": 0.8},
            0.01,
            0.5 + 2.0 + 0.99,
        ),
        # the first task ran in this process: it is not any worker's first
        (
            [(0, "here", 3.0), (1, "a", 0.3), (2, "a", 0.1), (3, "a", 0.1)],
            1,
            {"a": 0.0},
            {"a": 0.3},
            0.1,
            0.5 + 0.0 + 0.2,
        ),
        # one task per worker: no typical task to compare with, the first tasks count whole
        ([(0, "a", 0.4), (1, "b", 0.6)], 0, {"a": 0.0, "b": 0.0}, {"a": 0.4, "b": 0.6}, math.nan, 0.5 + 0.6),
    ],
    ids=["two-cold-workers", "first-task-here", "one-task-per-worker"],
)
def test_the_report_tells_the_start_up_from_the_tasks(runs, local, import_s, firsts, median, startup):
    r = _report(runs, local, wall=9.0, connect=0.5, import_s=import_s)
    assert r.first_task_s == firsts and r.workers == len(firsts) and r.tasks == len(runs) and r.local_tasks == local
    assert (math.isnan(r.median_task_s) and math.isnan(median)) or r.median_task_s == pytest.approx(median, abs=1e-15)
    assert r.startup_s == pytest.approx(startup, abs=1e-12)
    assert r.compute_s == pytest.approx(sum(s for _, _, s in runs), abs=1e-12)
    assert r.as_dict()["startup_s"] == r.startup_s and f"start-up {startup:.2f} s" in r.describe()


def test_a_warm_worker_imports_nothing_again():
    assert warm_worker("symride.design.executor") == 0.0
    assert warm_worker("json") == 0.0  # imported by the test session already


def _square(x: int) -> int:
    return x * x


@pytest.mark.slow
@needs_dask
def test_a_local_cluster_warms_once_and_reports_it(capsys):
    """Two worker processes: the first map imports on each and times each worker's first task; the second
    finds them warm; the results are in task order and equal to the serial ones; the CLI prints the report."""
    tasks = list(range(12))
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        ex = DaskExecutor(client=client, local_first=True)
        assert ex.map(_square, tasks) == SerialExecutor().map(_square, tasks)
        cold = ex.report
        assert isinstance(cold, RunReport) and cold.tasks == 12 and cold.local_tasks == 1
        assert cold.connect_s > 0 and len(cold.import_s) == 2 and 1 <= cold.workers <= 2
        assert all(v > 0 for v in cold.import_s.values())  # this test module imported in each worker once
        assert ex.map(_square, tasks) == [t * t for t in tasks]
        warm = ex.report
        assert warm.connect_s == 0.0 and all(v == 0.0 for v in warm.import_s.values())
        by_default = DaskExecutor(client=client)  # every task on the workers
        assert by_default.map(_square, tasks) == [t * t for t in tasks] and by_default.report.local_tasks == 0
        assert sum(1 for _ in by_default.report.first_task_s) == by_default.report.workers
        assert (
            main(
                [
                    "sweep",
                    "seat_bounce",
                    "--vary",
                    "Kz=7000,8000",
                    "--excitation",
                    "silsoe_approx",
                    "--json",
                    "--scheduler",
                    cluster.scheduler_address,
                ]
            )
            == 0
        )
        err = capsys.readouterr().err
        assert "symride: note: dask: 3 tasks on" in err and "start-up" in err and "of compute" in err

        def lost(x: int) -> int:
            return x

        lost.__module__ = "symride_not_on_the_workers"  # what a worker without the caller's code meets
        with pytest.raises(ExecutorError, match="cannot import symride_not_on_the_workers .*ModuleNotFoundError"):
            ex.map(lost, tasks)
