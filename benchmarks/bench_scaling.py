"""Time-domain cost against model size: a banded chain of N masses, 5 to 80.

The chain is the one of ``bench_psd.py`` (N masses of 10 kg in a row on 4e5 N/m springs and 400 N s/m
dampers, the ends on two base inputs), with a Coulomb friction link and an end stop on each end link, so
the laws' code is part of the cost.  Both inputs carry the same 200-sine base acceleration (0.1-10 Hz,
the bounce seat benchmark's, the second 0.15 s later).  For each N:

* the cost of one right-hand-side evaluation: the samples' acceleration pass (one evaluation per sample,
  15 361 of them) divided by the samples, median of interleaved rounds, thread CPU time;
* 60 s of Dormand-Prince at rtol 1e-4 (atol 1e-7), sampled at 256 Hz: the whole ``Simulator.run``.

The exponents of both against N (least squares on log-log, N = 20 to 80) say how the cost grows: the goal
is O(nnz) per evaluation (exponent 1; the chain has 3N - 2 non-zero couplings) and the 80-DOF run under
150 ms.  With ``--label NAME`` the results go under that name in ``results/scaling.json`` (other labels'
kept), so the same script run on an older checkout records the "before" beside the "after"::

    python benchmarks/bench_scaling.py --label after
    (cd OLD_CHECKOUT && python /path/to/bench_scaling.py --label before)
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
from _common import RESULTS, chain, write_result

import symride
from symride.excitation.timeseries import sine_series
from symride.nonlinear import kernels
from symride.nonlinear.simulate import DormandPrince, Simulator

SIZES = (5, 10, 20, 40, 80)
FS = 256.0
T_END = 60.0


def excitation():
    series = sine_series(
        symride.get_excitation("silsoe_approx"), f_min=0.1, f_max=10.0, n_sines=200, seed=1, axes=["z"]
    )
    w = 2 * math.pi * series.freqs_hz
    a = np.sum(series.amplitudes[:, 0, :] * np.exp(1j * series.phases[:, 0, :]), axis=1)
    return w, np.stack([a, a * np.exp(-1j * w * 0.15)], axis=1)


def thread_median(fn, rounds: int) -> float:
    times = []
    for _ in range(rounds):
        start = time.thread_time()
        fn()
        times.append(time.thread_time() - start)
    return float(np.median(times))


def slope(sizes, values) -> float:
    x, y = np.log(np.asarray(sizes, float)), np.log(np.asarray(values, float))
    return float(np.polyfit(x, y, 1)[0])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--label", default="after")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args(argv)
    w, ca = excitation()
    t = np.arange(int(T_END * FS) + 1) / FS
    sims = {n: Simulator(chain(n, laws=True).numeric()) for n in SIZES}
    y0 = {n: np.zeros(2 * n) for n in SIZES}
    integrator = DormandPrince(rtol=1e-4, atol=1e-7)
    runs = {}
    compile_s = {}
    for n, sim in sims.items():  # compile (or load) first, timed apart
        start = time.perf_counter()
        runs[n] = sim.run(t, w, ca, y0[n], integrator)
        compile_s[n] = time.perf_counter() - start
    eval_s = {n: [] for n in SIZES}
    run_s = {n: [] for n in SIZES}
    for _ in range(args.rounds):  # interleaved: every size in each round
        for n, sim in sims.items():
            ys = np.hstack([runs[n].q, runs[n].qd])
            table = sim.base_table(t[0], t[-1], w, ca)
            eval_s[n].append(thread_median(lambda: kernels.accelerations(t, ys, *sim._args(w, ca, table)), 3) / t.size)
            run_s[n].append(thread_median(lambda: sim.run(t, w, ca, y0[n], integrator), 1))
    rows = {
        n: {
            "dof": n,
            "evaluation_us": float(np.median(eval_s[n])) * 1e6,
            "run_60s_ms": float(np.median(run_s[n])) * 1e3,
            "steps": int(runs[n].steps),
            "first_run_s": compile_s[n],
            "generated_terms": sims[n].rhs_source().terms if hasattr(sims[n], "rhs_source") else None,
        }
        for n in SIZES
    }
    fit = [n for n in SIZES if n >= 20]
    result = {
        "sizes": rows,
        "evaluation_exponent": slope(fit, [rows[n]["evaluation_us"] for n in fit]),
        "run_exponent": slope(fit, [rows[n]["run_60s_ms"] for n in fit]),
        "settings": "Dormand-Prince rtol 1e-4 atol 1e-7, 60 s at 256 Hz, 200 sines on both inputs; thread CPU time, "
        f"medians of {args.rounds} interleaved rounds",
    }
    for n, r in rows.items():
        print(
            f"N={n:3d}: {r['evaluation_us']:.3f} us an evaluation, 60 s in {r['run_60s_ms']:.1f} ms "
            f"({r['steps']} steps), first run {r['first_run_s']:.2f} s"
        )
    print(f"exponents (N 20-80): evaluation {result['evaluation_exponent']:.2f}, run {result['run_exponent']:.2f}")
    path = RESULTS / "scaling.json"
    previous = json.loads(path.read_text()) if path.exists() else {}
    labels = {k: v for k, v in previous.get("labels", {}).items() if k != args.label}
    labels[args.label] = result
    write_result("scaling", {"labels": labels, "goals": {"evaluation_exponent": 1.0, "run_80_dof_ms": 150.0}})


if __name__ == "__main__":
    main()
