"""Design studies: objective evaluations, one optimum, optimisers against each other, multi-start on processes.

Targets of issue 9 (quoted in its closing note): one bounce-seat objective evaluation < 1 ms; the
bounce-seat optimum (eq. 6.1, Gaussian linearization, Hooke-Jeeves, one start) < 1 s; the 5-DOF cab
with 10 variables (eq. 6.14), one start, < 5 s; Hooke-Jeeves against scipy's Nelder-Mead and
differential evolution on the same problems (evaluations and seconds to their optima); 8 starts on 2
processes >= 1.7x the serial speed.  Also a 64-design sweep, serial against 2 processes.
"""

from __future__ import annotations

import time

from _common import best_of, write_result

from symride.design import optimize, sweep
from symride.design.problems import ProblemEvaluator, load_problem


def main() -> None:
    out = {}
    for name, x in [
        ("bounce_seat", {"Kc": 12000.0, "Kz": 7167.0, "Fz": 38.0, "Cz": 400.0}),
        ("cab5_roll", {k: v for k, v in load_problem("cab5_roll").thesis_optimum.items()}),
    ]:
        ev = ProblemEvaluator(load_problem(name))
        ev(x)
        out[f"{name}: one objective evaluation, ms"] = 1e3 * best_of(lambda: ev(x), repeat=5, number=10)
    for name in ("bounce_seat", "cab5_roll"):
        optimize(name)  # warm: derivation, kernels
        t0 = time.perf_counter()
        r = optimize(name)
        out[f"{name}: hooke-jeeves, one start, s"] = time.perf_counter() - t0
        out[f"{name}: hooke-jeeves evaluations"] = r.evaluations
    for name in ("bounce_seat", "lateral_seat_2", "cab5_roll"):
        row = {}
        for method in ("hooke-jeeves", "nelder-mead", "differential-evolution", "cobyqa"):
            t0 = time.perf_counter()
            r = optimize(name, method)
            row[method] = {
                "objective": r.objective,
                "feasible": r.feasible,
                "evaluations": r.evaluations,
                "seconds": time.perf_counter() - t0,
            }
        out[f"{name}: optimisers"] = row
    for executor, opts in (("serial", {}), ("processes", {"workers": 2})):
        t0 = time.perf_counter()
        optimize("bounce_seat", starts=8, seed=1, executor=executor, **opts)
        out[f"bounce_seat: 8 starts, {executor}, s"] = time.perf_counter() - t0
    out["bounce_seat: 8 starts, processes speed-up"] = (
        out["bounce_seat: 8 starts, serial, s"] / out["bounce_seat: 8 starts, processes, s"]
    )
    vary = {"Kz": [5000.0 + 200.0 * i for i in range(32)], "Cz": [50.0 + 15.0 * i for i in range(31)]}
    for executor, opts in (("serial", {}), ("processes", {"workers": 2})):
        t0 = time.perf_counter()
        r = sweep("seat_bounce", "thesis_fit", vary=vary, n_freq=400, executor=executor, **opts)
        out[f"seat_bounce sweep, {len(r.variants)} designs, {executor}, s"] = time.perf_counter() - t0
    print("\n".join(f"{k}: {v}" for k, v in out.items()))
    write_result("design", out)


if __name__ == "__main__":
    main()
