"""Design studies: objective evaluations, one optimum, optimisers against each other, multi-start on processes.

Targets (issue 25, goal 6; issue 9 before it): one bounce-seat objective evaluation (eq. 6.1-6.2, Gaussian
linearization) < 1 ms, so a Hooke-Jeeves optimum (one start) takes well under 0.2 s; the 5-DOF cab with 10
variables (eq. 6.14), one start, < 5 s; Hooke-Jeeves against scipy's Nelder-Mead, COBYQA and differential
evolution on the same problems (evaluations and seconds to their optima); 8 starts on 2 processes >= 1.7x the
serial speed; a 64-design sweep, serial against 2 processes.

Timings are thread CPU time (``time.thread_time``: the machine is shared), medians.  ``--baseline DIR`` also
times the objective evaluation and the Hooke-Jeeves optimum of another checkout of symride (``git worktree add
DIR main``, or ``git archive main | tar -x -C DIR``), each checkout in its own fresh process, the processes
interleaved (this tree, the baseline, this tree, ...), and records both and their ratio, with the objective
values and optima the two give (they must agree).  Each process also times its own general path (the evaluator
with its evaluation plan switched off, ``plan = None``), and the result records how far the plan's numbers are
from the general path's over the Hooke-Jeeves path and 50 seeded random designs.  ``--quick`` runs the bounce
seat alone (no cab, no lateral seat, no processes).

    python benchmarks/bench_design.py [--baseline DIR] [--rounds 3] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import time
from pathlib import Path

#: the bounce seat's designs timed: the thesis' optimum (Table 6.3) and a corner of Table 6.1's box
DESIGNS = {
    "thesis": {"Kc": 12000.0, "Kz": 7167.0, "Fz": 38.0, "Cz": 400.0},
    "corner": {"Kc": 30000.0, "Kz": 12000.0, "Fz": 40.0, "Cz": 500.0},
}


def _thread_median(fn, repeat: int) -> float:
    """Median thread CPU time of *repeat* calls of *fn*, seconds."""
    times = []
    for _ in range(repeat):
        t0 = time.thread_time()
        fn()
        times.append(time.thread_time() - t0)
    return statistics.median(times)


def worker(repeat: int) -> dict:
    """One process' timings of the bounce seat (the symride on ``sys.path``): one evaluation per design,
    a Hooke-Jeeves optimum; with the numbers, so two checkouts can be compared."""
    from symride.design import optimize
    from symride.design.problems import ProblemEvaluator, load_problem

    ev = ProblemEvaluator(load_problem("bounce_seat"))
    general = ProblemEvaluator(load_problem("bounce_seat"))
    general.plan = None  # the general path (a checkout without evaluation plans ignores the attribute)
    out = {}
    for name, x in DESIGNS.items():
        e = ev(x)  # warm: derivation, compiled functions
        general(x)
        out[f"evaluation {name}, ms"] = 1e3 * _thread_median(lambda x=x: ev(x), repeat)
        out[f"evaluation {name}, general path, ms"] = 1e3 * _thread_median(lambda x=x: general(x), repeat // 4)
        out[f"objective {name}"] = e.objective
        out[f"constraints {name}"] = [c["value"] for c in e.constraints]
    optimize("bounce_seat")  # warm
    result = []

    def hj():
        result.append(optimize("bounce_seat"))

    out["hooke-jeeves, s"] = _thread_median(hj, 3)
    r = result[-1]
    out["hooke-jeeves evaluations"] = r.evaluations
    out["hooke-jeeves objective"] = r.objective
    out["hooke-jeeves optimum"] = dict(r.optimum)
    out["hooke-jeeves feasible"] = r.feasible
    out["source"] = str(Path(sys.modules["symride"].__file__).parent.parent)
    return out


def plan_agreement(n_random: int = 50, seed: int = 2025) -> dict:
    """The evaluation plan (symride.design.plan) against the general path it stands in for: the largest relative
    difference of the objective and of the constraints' values over the Hooke-Jeeves path and *n_random* seeded
    random designs in the box, and the optimum with the plan switched off (the same path expected)."""
    from symride.design import optimize, problems
    from symride.design.problems import ProblemEvaluator, load_problem

    p = load_problem("bounce_seat")
    fast, general = ProblemEvaluator(p), ProblemEvaluator(p)
    if getattr(fast, "plan", None) is None:
        return {}
    general.plan = None
    path = []
    call = ProblemEvaluator.__call__

    def recording(self, x):
        path.append(dict(x))
        return call(self, x)

    ProblemEvaluator.__call__ = recording
    try:
        with_plan = optimize("bounce_seat")
    finally:
        ProblemEvaluator.__call__ = call
    plan_for = problems.plan_for
    problems.plan_for = lambda ev: None
    try:
        without = optimize("bounce_seat")
    finally:
        problems.plan_for = plan_for
    rng = random.Random(seed)
    designs = path + [{v: rng.uniform(lo, hi) for v, (lo, hi) in p.variables.items()} for _ in range(n_random)]
    objective = constraint = 0.0
    covered = 0
    for x in designs:
        a, b = fast(x), general(x)
        covered += fast.plan({**fast.fixed, **x}) is not None
        objective = max(objective, abs(a.objective / b.objective - 1))
        for ca, cb in zip(a.constraints, b.constraints):
            constraint = max(constraint, abs(ca["value"] / cb["value"] - 1))
    return {
        "designs compared (Hooke-Jeeves path, then random)": [len(path), n_random],
        "designs the plan evaluated (the others fall back)": covered,
        "max relative difference, objective": objective,
        "max relative difference, constraints": constraint,
        "hooke-jeeves with and without the plan: same optimum": dict(with_plan.optimum) == dict(without.optimum),
        "hooke-jeeves evaluations with and without the plan": [with_plan.evaluations, without.evaluations],
    }


def _run_worker(source: Path, repeat: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(source)}
    cmd = [sys.executable, __file__, "--worker", "--repeat", str(repeat)]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True, cwd=Path(__file__).parent)
    return json.loads(done.stdout.strip().splitlines()[-1])


def before_after(baseline: Path | None, rounds: int, repeat: int) -> dict:
    """This tree's worker timings (and the baseline's, interleaved in fresh processes): medians over rounds."""
    here = Path(__file__).resolve().parent.parent
    runs: dict[str, list] = {"after": [], "before": []}
    for _ in range(rounds):
        runs["after"].append(_run_worker(here, repeat))
        if baseline is not None:
            runs["before"].append(_run_worker(baseline, repeat))
    out = {}
    for which, rs in runs.items():
        if not rs:
            continue
        summary = {k: statistics.median(r[k] for r in rs) if k.endswith((", ms", ", s")) else rs[-1][k] for k in rs[0]}
        summary["rounds"] = len(rs)
        out[which] = summary
    if baseline is not None:
        a, b = out["after"], out["before"]
        out["ratio after / before"] = {k: a[k] / b[k] for k in a if k.endswith((", ms", ", s"))}
        out["objective relative difference"] = {
            name: abs(a[f"objective {name}"] / b[f"objective {name}"] - 1) for name in DESIGNS
        }
    return out


def peers(names) -> dict:
    """Hooke-Jeeves against Nelder-Mead, COBYQA and differential evolution on the same problems (thread time)."""
    from symride.design import optimize

    out = {}
    for name in names:
        row = {}
        optimize(name)  # warm: derivation, compiled functions
        for method in ("hooke-jeeves", "nelder-mead", "cobyqa", "differential-evolution"):
            t0 = time.thread_time()
            r = optimize(name, method)
            row[method] = {
                "objective": r.objective,
                "feasible": r.feasible,
                "evaluations": r.evaluations,
                "seconds": time.thread_time() - t0,
            }
        hj = row["hooke-jeeves"]["seconds"]
        for method in row:
            row[method]["time / hooke-jeeves"] = row[method]["seconds"] / hj
        out[f"{name}: optimisers"] = row
    return out


def heavy() -> dict:
    """The cab's optimum, multi-start on processes, a sweep (wall time: processes)."""
    from symride.design import optimize, sweep
    from symride.design.problems import ProblemEvaluator, load_problem

    out = {}
    p = load_problem("cab5_roll")
    ev = ProblemEvaluator(p)
    x = dict(p.thesis_optimum)
    ev(x)
    out["cab5_roll: one objective evaluation, ms"] = 1e3 * _thread_median(lambda: ev(x), 30)
    optimize("cab5_roll")
    t0 = time.thread_time()
    r = optimize("cab5_roll")
    out["cab5_roll: hooke-jeeves, one start, s"] = time.thread_time() - t0
    out["cab5_roll: hooke-jeeves evaluations"] = r.evaluations
    for executor, opts in (("serial", {}), ("processes", {"workers": 2})):
        t0 = time.perf_counter()
        optimize("bounce_seat", starts=8, seed=1, executor=executor, **opts)
        out[f"bounce_seat: 8 starts, {executor}, wall s"] = time.perf_counter() - t0
    out["bounce_seat: 8 starts, processes speed-up"] = (
        out["bounce_seat: 8 starts, serial, wall s"] / out["bounce_seat: 8 starts, processes, wall s"]
    )
    vary = {"Kz": [5000.0 + 200.0 * i for i in range(32)], "Cz": [50.0 + 15.0 * i for i in range(31)]}
    for executor, opts in (("serial", {}), ("processes", {"workers": 2})):
        t0 = time.perf_counter()
        r = sweep("seat_bounce", "thesis_fit", vary=vary, n_freq=400, executor=executor, **opts)
        out[f"seat_bounce sweep, {len(r.variants)} designs, {executor}, wall s"] = time.perf_counter() - t0
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, help="another checkout of symride, timed the same way")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved process rounds (default 3)")
    parser.add_argument("--repeat", type=int, default=200, help="evaluations timed per design and round")
    parser.add_argument("--quick", action="store_true", help="the bounce seat alone")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(worker(args.repeat)))
        return
    from _common import write_result

    out = {
        "timing": "thread CPU time (time.thread_time), medians; processes: wall time",
        "bounce_seat": before_after(args.baseline.resolve() if args.baseline else None, args.rounds, args.repeat),
        "bounce_seat: evaluation plan against the general path": plan_agreement(),
    }
    out.update(peers(["bounce_seat"] if args.quick else ["bounce_seat", "lateral_seat_2", "cab5_roll"]))
    if not args.quick:
        out.update(heavy())
    print(json.dumps(out, indent=1))
    write_result("design", out)


if __name__ == "__main__":
    main()
