"""The local process pool: its workers' BLAS threads (the executors' numbers are tested in test_sweep.py)."""

import os

import pytest
from threadpoolctl import threadpool_info

from symride.design.executor import ProcessExecutor


def _blas_threads(_task) -> list[int]:
    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


@pytest.mark.parametrize("workers", [1, 2], ids=["one-worker", "two-workers"])
def test_workers_run_blas_on_their_share_of_the_cpus(workers):
    with ProcessExecutor(workers=workers) as pool:
        found = pool.map(_blas_threads, list(range(2 * workers)))
    share = max(1, (os.cpu_count() or 1) // workers)
    assert all(found), "no BLAS library found in a worker"
    assert all(n == share for threads in found for n in threads), (found, share)
