"""A sweep by integration: 64 parameter sets of the bounce seat, each 300 s integrated (ride method simulate).

Against one single run of the same assessment: the sweep's cost per design on one process (goal: no
more than 1.2x a single run's), and the speed-up on 2 processes (goal >= 1.8x).  Every design is the
same work as ``symride ride seat_bounce --excitation thesis_fit --method simulate``.

Run: python benchmarks/bench_simulate_sweep.py
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from _common import best_of, write_result

import symride
from symride.design import sweep

ROUNDS = 5
VALUES = {"Kz": list(np.linspace(6000.0, 10000.0, 8)), "Cz": list(np.linspace(200.0, 800.0, 8))}


def main():
    model = symride.load("seat_bounce")
    symride.assess_ride(model, "thesis_fit", "optimal", method="simulate")  # compile / load kernels
    single = best_of(lambda: symride.assess_ride(model, "thesis_fit", "optimal", method="simulate"), repeat=3)
    serial_s, parallel_s = [], []
    for _ in range(ROUNDS):  # interleaved: this machine's speed drifts within minutes
        start = time.perf_counter()
        serial = sweep("seat_bounce", "thesis_fit", "optimal", vary=VALUES, grid=True, method="simulate")
        serial_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        parallel = sweep(
            "seat_bounce",
            "thesis_fit",
            "optimal",
            vary=VALUES,
            grid=True,
            method="simulate",
            executor="processes",
            workers=2,
        )
        parallel_s.append(time.perf_counter() - start)
        a, b = serial.column("vertical.weighted_rms"), parallel.column("vertical.weighted_rms")
        assert np.array_equal(a, b), "serial and parallel sweeps differ"
    t_serial, t_parallel = statistics.median(serial_s), statistics.median(parallel_s)
    ratios = [s_ / p_ for s_, p_ in zip(serial_s, parallel_s)]
    per_design = t_serial / len(a)
    data = {
        "designs": len(a),
        "single_run_s": single,
        "serial_s": t_serial,
        "per_design_s": per_design,
        "per_design_over_single": per_design / single,
        "processes_2_s": t_parallel,
        "speedup_2_processes": statistics.median(ratios),
        "speedup_2_processes_rounds": ratios,
        "serial_rounds_s": serial_s,
        "processes_2_rounds_s": parallel_s,
        "goals": {"per_design_over_single": 1.2, "speedup_2_processes": 1.8},
    }
    print(
        f"{len(a)} designs by integration (300 s each): single run {single * 1e3:.0f} ms; serial sweep "
        f"{t_serial:.2f} s = {per_design * 1e3:.0f} ms a design ({per_design / single:.2f}x a single run; goal "
        f"<= 1.2x); 2 processes {t_parallel:.2f} s: {statistics.median(ratios):.2f}x, rounds "
        f"{min(ratios):.2f}-{max(ratios):.2f}x (goal >= 1.8x); equal results (medians of {ROUNDS} interleaved rounds)"
    )
    print(f"written {write_result('simulate_sweep', data)}")


if __name__ == "__main__":
    main()
