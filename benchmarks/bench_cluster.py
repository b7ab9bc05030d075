"""A sweep on a Dask cluster against the same sweep serially: cold cluster, warm cluster, results equal.

Every scenario runs in a fresh process, as a user's script would: the
serial sweep (twice: the first pays for deriving the model and loading the
kernels in this process), and a ``LocalCluster`` of 2 worker processes (1
thread each) on this machine, started, then the same sweep twice on it (the
first on cold workers, the second on the same, now warm, workers).  Both
with the per-user kernel cache as it is (warm) and with an empty one
(``NUMBA_CACHE_DIR`` a fresh folder, for this process and the workers: the
kernels compile), and the dask executor as it is by default (every task on
the workers: each compiles its own kernels from an empty cache) and with
``local_first=True`` (this process runs the first task while the workers
import, so the kernels compile once on this machine).  Rounds are interleaved; medians.  The executor's own
report (:class:`symride.design.executor.RunReport`) of each dask sweep is
kept: the start-up against the tasks.

Two sweeps of the bounce seat, 64 designs each (an 8 x 8 grid of Kz and Cz
from the optimal set): by the Gaussian linearization (``eqlin``, about 20
ms a design) and by integration (``simulate``, 300 s each, about 50 ms a
design).  The metrics of every scenario must be identical (a SHA-256 of
their JSON).

``python benchmarks/bench_cluster.py [--rounds N] [--sweeps eqlin,simulate]``
"""

from __future__ import annotations

import argparse
import hashlib
import inspect
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from _common import write_result

GRID = {"Kz": [6000.0 + 6000.0 * i / 7 for i in range(8)], "Cz": [500.0 + 1000.0 * i / 7 for i in range(8)]}
SWEEPS = {"eqlin": {"method": "auto", "n_freq": 400}, "simulate": {"method": "simulate", "n_freq": 400}}
#: the scenarios of one round: (name, executor, local_first)
SCENARIOS = (("serial", "serial", None), ("dask", "dask", False), ("dask_local_first", "dask", True))


def _digest(result) -> str:
    return hashlib.sha256(json.dumps(result.metrics, sort_keys=True).encode()).hexdigest()


def scenario(sweep_name: str, executor: str, local_first: bool | None) -> dict:
    """One scenario in this (fresh) process: the times, the executor's reports and the metrics' digest."""
    start = time.perf_counter()
    from symride.design.executor import DaskExecutor
    from symride.design.sweep import sweep

    out: dict = {"import_s": time.perf_counter() - start}
    kw = dict(vary=GRID, grid=True, **SWEEPS[sweep_name])

    def run(**options) -> float:
        t = time.perf_counter()
        r = sweep("seat_bounce", "thesis_fit", "optimal", **kw, **options)
        out.setdefault("digests", []).append(_digest(r))
        out.setdefault("designs", len(r.variants))
        return time.perf_counter() - t

    if executor == "serial":
        out["first_s"], out["second_s"] = run(), run()
        return out
    import distributed

    t = time.perf_counter()
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = distributed.Client(cluster)
    out["cluster_start_s"] = time.perf_counter() - t
    try:
        options = {"client": client}
        if "local_first" in inspect.signature(DaskExecutor).parameters:  # an older executor has no such option
            options["local_first"] = local_first
        ex = DaskExecutor(**options)
        out["first_s"] = run(executor=ex)
        out["first_report"] = ex.report.as_dict() if getattr(ex, "report", None) else None
        out["second_s"] = run(executor=ex)
        out["second_report"] = ex.report.as_dict() if getattr(ex, "report", None) else None
    finally:
        client.close()
        cluster.close()
    return out


def _fresh(sweep_name: str, name: str, executor: str, local_first, cache: str | None) -> dict:
    env = dict(os.environ, **({"NUMBA_CACHE_DIR": cache} if cache else {}))
    args = [sys.executable, __file__, "--scenario", sweep_name, executor, str(local_first)]
    proc = subprocess.run(args, capture_output=True, text=True, env=env, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"{sweep_name} {name}: {proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(rounds: int = 3, sweeps=tuple(SWEEPS)) -> dict:
    samples: dict = {}
    for _ in range(rounds):  # interleaved
        for sweep_name in sweeps:
            for cache_kind in ("warm_cache", "empty_cache"):
                for name, executor, local_first in SCENARIOS:
                    if cache_kind == "empty_cache":
                        with tempfile.TemporaryDirectory() as cache:
                            run = _fresh(sweep_name, name, executor, local_first, cache)
                    else:
                        run = _fresh(sweep_name, name, executor, local_first, None)
                    samples.setdefault(sweep_name, {}).setdefault(cache_kind, {}).setdefault(name, []).append(run)
    data: dict = {"workers": 2, "threads_per_worker": 1, "rounds": rounds, "designs": 64, "sweeps": {}}
    for sweep_name, by_cache in samples.items():
        digests = {d for runs in by_cache.values() for rs in runs.values() for r in rs for d in r["digests"]}
        summary: dict = {"results_equal": len(digests) == 1}
        for cache_kind, by_name in by_cache.items():
            summary[cache_kind] = {}
            for name, runs in by_name.items():
                med = {
                    k: statistics.median(r[k] for r in runs)
                    for k in ("import_s", "cluster_start_s", "first_s", "second_s")
                    if k in runs[0]
                }
                if "cluster_start_s" in med:
                    med["first_with_cluster_start_s"] = statistics.median(
                        r["cluster_start_s"] + r["first_s"] for r in runs
                    )
                    for which in ("first", "second"):
                        reps = [r[f"{which}_report"] for r in runs if r.get(f"{which}_report")]
                        if reps:
                            med[f"{which}_startup_s"] = statistics.median(x["startup_s"] for x in reps)
                            med[f"{which}_compute_s"] = statistics.median(x["compute_s"] for x in reps)
                            med[f"{which}_report"] = reps[len(reps) // 2]
                summary[cache_kind][name] = med
        data["sweeps"][sweep_name] = summary
    path = write_result("cluster", data)
    for sweep_name, summary in data["sweeps"].items():
        print(f"{sweep_name}: 64 designs, results equal: {summary['results_equal']}")
        for cache_kind in ("warm_cache", "empty_cache"):
            for name, med in summary[cache_kind].items():
                extra = ""
                if "cluster_start_s" in med:
                    extra = (
                        f"  cluster start {med['cluster_start_s']:.2f} s; executor's start-up first "
                        f"{med.get('first_startup_s', float('nan')):.2f} s, second "
                        f"{med.get('second_startup_s', float('nan')):.2f} s"
                    )
                print(
                    f"  {cache_kind:<12} {name:<20} first sweep {med['first_s']:6.2f} s, second "
                    f"{med['second_s']:6.2f} s{extra}"
                )
    print(f"-> {path}")
    return data


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--scenario":
        _, _, sweep_name, executor, local_first = sys.argv
        print(json.dumps(scenario(sweep_name, executor, None if local_first == "None" else local_first == "True")))
    else:
        cli = argparse.ArgumentParser(description=__doc__.splitlines()[0])
        cli.add_argument("--rounds", type=int, default=3, help="interleaved rounds (default 3)")
        cli.add_argument("--sweeps", default=",".join(SWEEPS), help="eqlin, simulate or both (default)")
        opts = cli.parse_args()
        main(opts.rounds, tuple(s for s in opts.sweeps.split(",") if s))
