"""The trade-off itself: the Pareto front of ride against suspension travel (epsilon-constraint).

A designer wants the curve, not one point.  :func:`pareto_front` solves a
problem again for a sequence of limits on one of its constraints (the
epsilon-constraint method: each point is the best objective whose
constraint value stays within that limit), on the same optimisers and
executors as :func:`~symride.design.optimize.optimize`, and places the
thesis' optimum and the problem's parameter set (the bundled ``optimal``
set) on the same axes.  The method is simple and exact for a two-objective
front where each point is solved to optimality; a multi-objective
evolutionary library (pymoo's NSGA-II) would give the whole front in one
run but approximately, and would add a heavy dependency for what nine
single-objective solves do here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from .. import plotting
from .._io import json_safe
from .optimize import optimize
from .problems import Problem, ProblemError, ProblemEvaluator, load_problem

__all__ = ["ParetoFront", "pareto_front", "MAX_POINTS"]

#: the most points of one front
MAX_POINTS = 64


@dataclass(frozen=True)
class ParetoFront:
    """Points of the front, each the optimum under one limit on the traded constraint.

    Attributes
    ----------
    problem, constraint : str (the traded constraint's label, with its limit replaced at each point)
    objective_kind : str
    points : list of dict: limit, value (the constraint's value at the optimum), objective, feasible,
        optimum, status
    references : dict name -> {"value", "objective", "feasible", "values"}: the thesis' optimum and the
        problem's parameter set, evaluated
    """

    problem: str
    constraint: str
    objective_kind: str
    points: list
    references: dict

    def as_dict(self) -> dict:
        return json_safe(
            {
                "problem": self.problem,
                "constraint": self.constraint,
                "objective_kind": self.objective_kind,
                "points": self.points,
                "references": self.references,
            }
        )

    def plot(self, ax=None):
        """Objective against the traded constraint's value, the references marked; returns the figure."""
        pts = [(p["value"], p["objective"]) for p in self.points if p["feasible"]]
        refs = {k: (v["value"], v["objective"]) for k, v in self.references.items()}
        return plotting.plot_pareto(
            pts,
            refs,
            f"{self.problem}: {self.objective_kind} against {self.constraint}",
            self.constraint,
            self.objective_kind,
            ax=ax,
        )


def pareto_front(
    problem: str | Problem,
    constraint: int | str = 0,
    limits: Sequence[float] | None = None,
    *,
    points: int = 8,
    objective: str | None = None,
    method: str = "hooke-jeeves",
    starts: int = 1,
    seed: int = 0,
    executor=None,
    options=None,
    **executor_options,
) -> ParetoFront:
    """The front of the problem's objective against one of its constraints.

    Parameters
    ----------
    problem : str, pathlib.Path or Problem
        A bundled problem's name, a problem file's path, or a problem.
    constraint : int or str
        Index or label prefix (``"rms_travel(suspension)"``) of a constraint with a ``max``.
    limits : sequence of float, optional
        The limits to solve under (default: *points* from 0.6 to 1 times the constraint's value at the
        optimum without it, where the front bends; limits below what the bounds allow give infeasible
        points, reported as such).
    points : int
        Number of default limits.
    objective : str, optional
        Replace the objective's kind (``"weighted_rms"``, ``"vdv"``, ...), same axis.
    method, starts, seed, executor, options
        As in :func:`~symride.design.optimize.optimize`, for every point of the front.
    **executor_options
        Options of the executor (:func:`~symride.design.executor.get_executor`).
    """
    p = problem if isinstance(problem, Problem) else load_problem(problem)
    if isinstance(constraint, bool) or not isinstance(constraint, (int, str)):
        raise ProblemError(
            f"constraint must be an index or a label prefix of problem {p.name!r}'s constraints "
            f"({', '.join(c.label for c in p.constraints)}), got {constraint!r}"
        )
    if isinstance(constraint, int):
        if not 0 <= constraint < len(p.constraints):
            raise ProblemError(f"problem {p.name!r} has {len(p.constraints)} constraints; got index {constraint}")
        k = constraint
    else:
        matches = [i for i, c in enumerate(p.constraints) if c.label.startswith(constraint)]
        if len(matches) != 1:
            raise ProblemError(
                f"constraint {constraint!r} matches {len(matches)} of problem {p.name!r}'s "
                f"(valid: {', '.join(c.label for c in p.constraints)})"
            )
        k = matches[0]
    traded = p.constraints[k]
    if traded.max is None:
        raise ProblemError(f"the front trades a constraint with a max; {traded.label} has none")
    if objective is not None:
        try:
            p = replace(p, objective=replace(p.objective, kind=objective))
        except ProblemError as exc:
            raise ProblemError(
                f"objective (--objective) of the front of {p.name!r}: {'; '.join(exc.problems)}"
            ) from None
    solved: dict = {}
    if limits is None:
        if not (isinstance(points, int) and 2 <= points <= MAX_POINTS):
            raise ProblemError(f"points must be an integer from 2 to {MAX_POINTS}, got {points!r}")
        loose = list(p.constraints)
        loose[k] = replace(traded, max=math.inf)
        free = optimize(
            replace(p, constraints=tuple(loose)),
            method,
            starts=starts,
            seed=seed,
            executor=executor,
            options=options,
            solved=solved,
            **executor_options,
        )
        solved.update(free.dependencies)
        limits = (np.linspace(0.6, 1.0, points) * free.constraints[k]["value"]).tolist()
    limits = [float(x) for x in limits]
    if not limits or len(limits) > MAX_POINTS or not all(x > 0 and math.isfinite(x) for x in limits):
        raise ProblemError(f"limits must be 1 to {MAX_POINTS} positive numbers, got {limits!r}")
    out = []
    for limit in limits:
        cons = list(p.constraints)
        cons[k] = replace(traded, max=limit)
        r = optimize(
            replace(p, constraints=tuple(cons)),
            method,
            starts=starts,
            seed=seed,
            executor=executor,
            options=options,
            solved=solved,
            **executor_options,
        )
        solved.update(r.dependencies)
        out.append(
            {
                "limit": limit,
                "value": r.constraints[k]["value"],
                "objective": r.objective,
                "feasible": r.feasible,
                "optimum": r.optimum,
                "status": r.status,
            }
        )
    equal = {n: d.values[n] for d in solved.values() for n in p.equal if n in d.values}
    ev = ProblemEvaluator(p, equal)
    refs = {}
    set_values = ev.model.values(p.set)
    for label, values in (
        ("thesis optimum", {n: p.thesis_optimum[n] for n in p.variables if n in p.thesis_optimum}),
        (f"set {p.set!r}", {n: set_values[n] for n in p.variables}),
    ):
        if len(values) == len(p.variables):
            e = ev(values)
            refs[label] = {
                "value": e.constraints[k]["value"],
                "objective": e.objective,
                "feasible": e.feasible,
                "values": values,
            }
    return ParetoFront(p.name, traded.label.split(" <=")[0], p.objective.kind, out, refs)
