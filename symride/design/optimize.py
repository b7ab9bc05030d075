"""Solve an optimisation problem: multi-start, any optimiser, any executor.

:func:`optimize` solves the problems a problem depends on first (``[equal]
NAME = { problem = ... }``), then runs the optimiser from *starts* seeded
starting points (the first the parameter set's values, clipped into the
bounds; the others a seeded Latin hypercube over the bounds) on the
executor, keeps the best feasible optimum and says whether the starts
agree.  The result reports the optimum, its objective, every constraint's
value and margin, the variables on their bounds, iterations, evaluations,
seconds, status and message, the convergence history (``.plot()``) and,
where the problem gives it, the thesis' optimum evaluated on the same
model and input.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import qmc

from .. import plotting
from .._io import json_safe
from .._random import check_seed
from .executor import Executor, get_executor
from .optimizers import PENALTIES, Optimizer, get_optimizer
from .problems import Problem, ProblemError, ProblemEvaluator, load_problem, problem_key

__all__ = ["OptimizationResult", "optimize", "MAX_STARTS", "MAX_DEPENDENCY_DEPTH"]

#: the most starting points of one optimisation
MAX_STARTS = 256
#: the longest chain of problems taking values from one another (``[equal] X = { problem = ... }``)
MAX_DEPENDENCY_DEPTH = 8
#: optima of different starts closer than this (scaled units, max norm) count as the same
SAME_OPTIMUM = 0.02


@dataclass(frozen=True)
class OptimizationResult:
    """The optimum of a problem and how it was found.

    Attributes
    ----------
    problem, method : str
    optimum : dict variable -> value (SI); values : every parameter the design sets (with equalities)
    objective : float; constraints : list of dict (label, value, max, min, g, margin)
    feasible : bool; active_bounds : dict variable -> "low" / "high"
    iterations, evaluations : int (summed over the starts); seconds : float
    status : ``converged``, ``max_evaluations`` or ``infeasible``; message : str
    history : (evaluation, best feasible objective) of the best start
    starts : per start: start values, optimum, objective, feasible, status
    distinct_optima : number of different points among the starts that reached the best objective (1: they
        agree on the optimum; more: a flat or multi-modal objective)
    starts_at_best : number of starts that reached the best objective (within 0.1 %); the others stopped at
        local optima or infeasible points
    thesis : the thesis' optimum evaluated here (``values``, ``objective``, ``feasible``), or None
    dependencies : results of the problems this one took values from
    penalty : how the optimiser treated the constraints: ``fixed`` (eq. 6.25), ``rising`` (eq. 6.23) or
        ``constraints`` (the optimiser's own constraint handling: SLSQP, COBYQA, differential evolution)
    unbounded : the optimum's objective or a constraint is a maximum that sits on a near-undamped mode
    warnings : one sentence per such maximum, naming the mode
    """

    problem: str
    method: str
    optimum: dict
    values: dict
    objective: float
    constraints: list
    feasible: bool
    active_bounds: dict
    iterations: int
    evaluations: int
    seconds: float
    status: str
    message: str
    history: list
    starts: list
    distinct_optima: int
    starts_at_best: int = 1
    thesis: dict | None = None
    dependencies: dict = field(default_factory=dict)
    objective_unit: str = "-"
    penalty: str = "rising"
    warnings: tuple = ()

    @property
    def unbounded(self) -> bool:
        """The optimum's objective or a constraint sits on a near-undamped mode (see :attr:`warnings`)."""
        return bool(self.warnings)

    def as_dict(self) -> dict:
        return json_safe(
            {
                "problem": self.problem,
                "method": self.method,
                "optimum": self.optimum,
                "values": self.values,
                "objective": self.objective,
                "constraints": self.constraints,
                "feasible": self.feasible,
                "active_bounds": self.active_bounds,
                "iterations": self.iterations,
                "evaluations": self.evaluations,
                "seconds": self.seconds,
                "status": self.status,
                "message": self.message,
                "starts": self.starts,
                "distinct_optima": self.distinct_optima,
                "starts_at_best": self.starts_at_best,
                "thesis": self.thesis,
                "objective_unit": self.objective_unit,
                "penalty": self.penalty,
                "penalty_description": PENALTIES.get(self.penalty, "the optimiser's own constraint handling"),
                "unbounded": self.unbounded,
                "warnings": list(self.warnings),
                "dependencies": {k: v.as_dict() for k, v in self.dependencies.items()},
            }
        )

    def plot(self, ax=None):
        """Best feasible objective against evaluations (convergence); returns the figure."""
        return plotting.plot_convergence(
            self.history, f"{self.problem}: {self.method}", f"best feasible objective ({self.objective_unit})", ax=ax
        )


@dataclass(frozen=True)
class _StartTask:
    problem: object  # Problem (picklable dataclass)
    equal_values: dict
    method: str
    options: dict
    u0: tuple
    seed: int
    n_freq: int


def _scaled(problem: Problem):
    names = list(problem.variables)
    lo = np.array([problem.variables[n][0] for n in names])
    hi = np.array([problem.variables[n][1] for n in names])
    return names, lo, hi


def _run_start(task: _StartTask) -> dict:
    """One start of the optimiser (runs on any executor)."""
    problem = task.problem
    ev = ProblemEvaluator(problem, task.equal_values, n_freq=task.n_freq)
    names, lo, hi = _scaled(problem)

    def evaluate(u):
        e = ev(dict(zip(names, lo + u * (hi - lo))))
        return e.objective, np.array([c["g"] for c in e.constraints]) if e.constraints else np.zeros(0)

    t0 = time.perf_counter()
    raw = get_optimizer(task.method, **task.options).minimize(evaluate, np.array(task.u0), seed=task.seed)
    x = lo + raw.u * (hi - lo)
    final = ev(dict(zip(names, x)))
    return {
        "u0": list(task.u0),
        "u": raw.u.tolist(),
        "x": dict(zip(names, x.tolist())),
        "objective": final.objective,
        "feasible": final.feasible,
        "converged": final.converged,
        "status": raw.status,
        "message": raw.message,
        "iterations": raw.iterations,
        "evaluations": raw.evaluations,
        "history": raw.history,
        "seconds": time.perf_counter() - t0,
        "constraints": final.constraints,
        "values": final.values,
        "warnings": list(final.warnings),
    }


def optimize(
    problem: str | Problem,
    method: str | Optimizer = "hooke-jeeves",
    *,
    starts: int = 1,
    seed: int = 0,
    executor: str | Executor | None = None,
    n_freq: int = 240,
    options: Mapping | None = None,
    solved: dict | None = None,
    progress=None,
    _chain: tuple = (),
    **executor_options,
) -> OptimizationResult:
    """Solve *problem* (a bundled name, a file, or a :class:`Problem`).

    A problem with no feasible point gives a result with status ``infeasible`` and a message naming the
    most violated constraint; invalid input raises, among it problems that take values from each other
    in a cycle (found by their files' resolved paths; the message gives the chain) or in a chain longer
    than :data:`MAX_DEPENDENCY_DEPTH`.  ``_chain`` is internal: the problems being solved around this one.

    Parameters
    ----------
    problem : str, pathlib.Path or Problem
        A bundled problem's name, a problem file's path, or a problem.
    method : str or Optimizer
        Optimiser name (:data:`~symride.design.optimizers.OPTIMIZERS`) or instance.
    starts : int
        Number of starting points (1 to :data:`MAX_STARTS`), seeded by *seed*.
    seed : int
        Seed of the first start; start ``i`` uses ``seed + i``.
    executor : str, Executor or None
        Where the starts run (``serial``, ``processes``, ``dask`` or an Executor).
    n_freq : int
        Frequency points of the problem's spectra.
    options : mapping, optional
        Options of the optimiser (``max_evaluations``, ``step``, ...).
    solved : dict, optional
        Name -> OptimizationResult of problems already solved (reused for ``[equal]`` dependencies).
    progress : callable, optional
        Called with ``(done, total)`` as starts finish.
    **executor_options
        Options of the executor (:func:`~symride.design.executor.get_executor`).
    """
    p = problem if isinstance(problem, Problem) else load_problem(problem)
    chain = _chain + ((problem_key(p), p.name),)
    keys = [k for k, _ in _chain]
    if chain[-1][0] in keys:
        loop = chain[keys.index(chain[-1][0]) :]
        raise ProblemError(
            f"problems take [equal] values from each other in a cycle: {' -> '.join(f'{n} ({k})' for k, n in loop)}"
        )
    if len(chain) > MAX_DEPENDENCY_DEPTH:
        raise ProblemError(
            f"problems take [equal] values from a chain of more than {MAX_DEPENDENCY_DEPTH}: "
            f"{' -> '.join(n for _, n in chain)}"
        )
    if isinstance(starts, bool) or not isinstance(starts, int) or not 1 <= starts <= MAX_STARTS:
        raise ProblemError(f"starts must be an integer from 1 to {MAX_STARTS}, got {starts!r}")
    check_seed(seed)
    check_seed(seed + starts - 1, f"seed + starts - 1 (the last start's seed; seed {seed}, starts {starts})")
    if isinstance(method, Optimizer):
        raise ProblemError("pass the optimiser by name (its options in options=) so every start builds its own")
    user_options = dict(options or {})  # passed on to the problems this one depends on
    options = dict(user_options)
    if method == "hooke-jeeves" and "penalty" not in options:
        options["penalty"] = p.penalty  # the problem's (the thesis problems: eq. 6.25)
    penalty = (
        options.get("penalty", "rising")
        if method == "hooke-jeeves"
        else ("rising" if method in ("nelder-mead", "powell") else "constraints")
    )
    get_optimizer(method, **options)  # validates the name and options before any work
    solved = dict(solved or {})
    dependencies = {}
    equal_values = {}
    for par, v in p.equal.items():
        if isinstance(v, Mapping):
            name = v["problem"]
            if name not in solved:
                solved[name] = optimize(
                    name,
                    method,
                    starts=starts,
                    seed=seed,
                    executor=executor,
                    n_freq=n_freq,
                    options=user_options,
                    solved=solved,
                    progress=None,
                    _chain=chain,
                    **executor_options,
                )
            dep = solved[name]
            if par not in dep.values:
                raise ProblemError(f"problem {p.name!r}: {par} is not set by problem {name!r}")
            equal_values[par] = dep.values[par]
            dependencies[name] = dep
    names, lo, hi = _scaled(p)
    base = ProblemEvaluator(p, equal_values, n_freq=n_freq)
    set_values = base.model.values(p.set)
    u_first = np.clip((np.array([set_values[n] for n in names]) - lo) / (hi - lo), 0.0, 1.0)
    u0s = [u_first]
    if starts > 1:
        u0s += list(qmc.LatinHypercube(d=len(names), seed=seed).random(starts - 1))
    tasks = [
        _StartTask(p, equal_values, method, dict(options or {}), tuple(float(x) for x in u), seed + i, n_freq)
        for i, u in enumerate(u0s)
    ]
    ex = get_executor(executor, **executor_options)
    t0 = time.perf_counter()
    try:
        runs = ex.map(_run_start, tasks, progress)
    finally:
        if not isinstance(executor, Executor):
            ex.close()
    seconds = time.perf_counter() - t0
    feasible = [r for r in runs if r["feasible"]]
    if feasible:
        best = min(feasible, key=lambda r: r["objective"])
    else:  # the least violating start
        best = max(runs, key=lambda r: min((c["g"] for c in r["constraints"]), default=0.0))
    at_best = [r for r in feasible if r["objective"] <= best["objective"] * (1 + 1e-3) + 1e-12]
    distinct = _distinct(at_best)
    status = best["status"] if best["feasible"] else "infeasible"
    message = best["message"] if best["feasible"] else _infeasible_message(best)
    active = {}
    for n, x, a, b in zip(names, best["x"].values(), lo, hi):
        if abs(x - a) <= 1e-6 * (b - a):
            active[n] = "low"
        elif abs(x - b) <= 1e-6 * (b - a):
            active[n] = "high"
    cons = [{**c, "margin": c["g"]} for c in best["constraints"]]
    thesis = None
    if p.thesis_optimum:
        x_t = {n: p.thesis_optimum[n] for n in names if n in p.thesis_optimum}
        if x_t:
            e = base({**{n: v for n, v in best["x"].items()}, **x_t})
            thesis = {
                "values": x_t,
                "objective": e.objective,
                "feasible": e.feasible,
                "constraints": e.constraints,
                "unbounded": e.unbounded,
                "warnings": list(e.warnings),
            }
    return OptimizationResult(
        p.name,
        method,
        dict(best["x"]),
        dict(best["values"]),
        float(best["objective"]),
        cons,
        bool(best["feasible"]),
        active,
        sum(r["iterations"] for r in runs),
        sum(r["evaluations"] for r in runs),
        seconds,
        status,
        message,
        best["history"],
        [
            {
                "start": dict(zip(names, (lo + np.array(r["u0"]) * (hi - lo)).tolist())),
                "optimum": r["x"],
                "objective": r["objective"],
                "feasible": r["feasible"],
                "status": r["status"],
                "evaluations": r["evaluations"],
            }
            for r in runs
        ],
        distinct,
        len(at_best),
        thesis,
        dependencies,
        p.objective.unit,
        penalty,
        tuple(best.get("warnings", ())),
    )


def _distinct(runs) -> int:
    groups: list = []
    for r in runs:
        u = np.array(r["u"])
        if not any(np.max(np.abs(u - g)) <= SAME_OPTIMUM for g in groups):
            groups.append(u)
    return len(groups)


def _infeasible_message(run) -> str:
    if not run["converged"]:
        return (
            "no feasible point found: the Gaussian linearization of the nonlinear laws did not converge at "
            f"the best point {', '.join(f'{k}={v:.4g}' for k, v in run['x'].items())}"
        )
    worst = min(run["constraints"], key=lambda c: c["g"])
    return (
        f"no feasible point found: {worst['label']} is violated most (value {worst['value']:.4g}, "
        f"g = {worst['g']:.3g}; g >= 0 is feasible)"
    )
