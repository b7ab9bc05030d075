"""Static equilibrium of a mechanism: Newton on the symbolic residual.

:meth:`symride.symbolic.mechanics.MechanicalModel.equilibrium` gives the
static residual (the generalized forces at rest: gravity, the operator's
weight, the springs' preloads) and its Jacobian in the unknowns; this module
compiles both and solves ``residual = 0`` by Newton's method with a
backtracking line search, for the coordinates at rest or, with a target
(the seat at mid-travel), for the adjusted parameters (a spring's free
length, a lever position).

A numerical failure is a result, not an exception: :class:`Equilibrium`
says ``status = "converged"``, ``"no-equilibrium"`` (Newton found no root
within the travel: the load is more than the mechanism can carry there, or
the start is too far) or ``"singular"`` (the Jacobian lost rank: a dead
point of the mechanism), with a message naming the coordinates and bounds.
Invalid input (unknown or missing parameter names, bounds of another
coordinate) raises :class:`~symride.errors.ParameterError`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ._names import did_you_mean
from .errors import ParameterError
from .symbolic.mechanics import MechanicalModel

__all__ = ["Equilibrium", "solve_equilibrium"]


@dataclass(frozen=True)
class Equilibrium:
    """The result of :func:`solve_equilibrium`.

    Attributes
    ----------
    status : {"converged", "no-equilibrium", "singular"}
    message : str
        One sentence: where it converged, or why not.
    coordinates : dict
        Coordinate name -> value at the end (the targets included).
    adjusted : dict
        Adjusted parameter name -> value at the end.
    residual : float
        Largest absolute static generalized force left (N or N m).
    iterations : int
        Newton iterations taken.
    """

    status: str
    message: str
    coordinates: dict
    adjusted: dict
    residual: float
    iterations: int

    @property
    def converged(self) -> bool:
        """True when an equilibrium was found within the bounds."""
        return self.status == "converged"


def _parameter_values(model: MechanicalModel, values: Mapping[str, float], adjust: Sequence[str]) -> dict:
    primary = [p for p in model.parameters if not p.derived]
    names = [p.name for p in primary]
    problems = []
    for key in values:
        if key not in names:
            problems.append(f"unknown parameter {key!r}{did_you_mean(str(key), names)} (valid: {', '.join(names)})")
    for p in primary:
        if p.name not in values:
            problems.append(
                f"parameter {p.name!r} has no value"
                + (" (an adjusted one needs its start)" if p.name in adjust else "")
            )
        elif (
            not isinstance(values[p.name], (int, float))
            or isinstance(values[p.name], bool)
            or not np.isfinite(values[p.name])
        ):
            problems.append(f"parameter {p.name!r} must be a finite number, got {values[p.name]!r}")
    if problems:
        raise ParameterError([f"model {model.name!r}: equilibrium: {p}" for p in problems])
    return {p.symbol: float(values[p.name]) for p in primary}


def solve_equilibrium(
    model: MechanicalModel,
    values: Mapping[str, float],
    *,
    target: Mapping[str, float] | None = None,
    adjust: Sequence[str] = (),
    bounds: Mapping[str, tuple[float, float]] | None = None,
    guess: Mapping[str, float] | None = None,
    tol: float = 1e-12,
    max_iter: int = 60,
) -> Equilibrium:
    """Solve the static equilibrium of *model* by Newton's method.

    Parameters
    ----------
    model : MechanicalModel
    values : mapping of str to float
        Every primary parameter's value (an adjusted parameter's value is
        Newton's start for it).
    target : mapping of str to float, optional
        Coordinate name -> its value at equilibrium (see
        :meth:`MechanicalModel.equilibrium`); as many as *adjust*.
    adjust : sequence of str
        Parameters found instead of the targeted coordinates.
    bounds : mapping of str to (float, float), optional
        Coordinate name -> its travel ``(low, high)``: an equilibrium outside
        is ``"no-equilibrium"``.
    guess : mapping of str to float, optional
        Starting coordinates (default: the reference configuration).
    tol : float
        Converged when the largest residual is below ``tol`` times the
        largest residual at the start (and at least ``tol``), or when a full
        Newton step moves no unknown by more than ``1e-13 (1 + |x|)`` (the
        residual is then at the rounding level of the forces in it).
    max_iter : int
        Newton iterations at most.

    Returns
    -------
    Equilibrium
    """
    problem = model.equilibrium(target, adjust)
    pvals = _parameter_values(model, values, adjust)
    coords = {c.name: c.symbol for c in model.coordinates}
    bounds = dict(bounds or {})
    bad = [k for k in list(bounds) + list(guess or {}) if k not in coords]
    if bad:
        raise ParameterError(
            f"model {model.name!r}: equilibrium: {bad[0]!r} is not a coordinate{did_you_mean(str(bad[0]), coords)} "
            f"(valid: {', '.join(coords)})"
        )
    params = [s for s in pvals if s not in problem.unknowns]
    args = (list(problem.unknowns), params)
    residual = sp.lambdify(args, list(problem.residual), "numpy")
    jac = sp.lambdify(args, problem.jacobian.tolist(), "numpy")
    p = np.array([pvals[s] for s in params], dtype=float)
    name_of = {c.symbol: c.name for c in model.coordinates} | {pr.symbol: pr.name for pr in model.parameters}
    start = {}
    for s in problem.unknowns:
        if s in pvals:
            start[s] = pvals[s]
        elif guess and name_of[s] in guess:
            start[s] = float(guess[name_of[s]])
        else:
            start[s] = float(problem.guess[s].xreplace(model.derived_substitution).xreplace(pvals))
    x = np.array([start[s] for s in problem.unknowns], dtype=float)

    def r_of(x):
        return np.asarray(residual(x, p), dtype=float).reshape(-1)

    r = r_of(x)
    scale = max(1.0, float(np.max(np.abs(r))) if r.size else 1.0)
    status, it = "no-equilibrium", 0
    fixed = {
        name_of[s]: float(sp.sympify(v).xreplace(model.derived_substitution).xreplace(pvals))
        for s, v in problem.fixed.items()
    }
    for it in range(1, max_iter + 1):
        if not np.all(np.isfinite(r)):
            break
        if np.max(np.abs(r)) <= tol * scale:
            status = "converged"
            it -= 1
            break
        J = np.asarray(jac(x, p), dtype=float).reshape(len(x), len(x))
        try:
            step = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            status = "singular"
            break
        if not np.all(np.isfinite(step)) or np.linalg.cond(J) > 1e14:
            status = "singular"
            break
        if np.all(np.abs(step) <= 1e-13 * (1.0 + np.abs(x))):
            # the Newton step is at rounding level: the residual is as small as the forces' rounding allows
            x = x + step
            r = r_of(x)
            status = "converged"
            break
        norm, t = np.linalg.norm(r), 1.0
        while t > 1e-6:
            trial = r_of(x + t * step)
            if np.all(np.isfinite(trial)) and np.linalg.norm(trial) < norm:
                break
            t /= 2
        x = x + t * step
        r = r_of(x)
    else:
        if np.all(np.isfinite(r)) and np.max(np.abs(r)) <= tol * scale:
            status = "converged"
    values_at = {name_of[s]: float(v) for s, v in zip(problem.unknowns, x)}
    coordinates = {c.name: values_at.get(c.name, fixed.get(c.name)) for c in model.coordinates}
    adjusted = {k: values_at[k] for k in adjust}
    res = float(np.max(np.abs(r))) if r.size and np.all(np.isfinite(r)) else float("inf")
    outside = [
        f"{k} = {coordinates[k]:.6g} outside [{lo:.6g}, {hi:.6g}]"
        for k, (lo, hi) in bounds.items()
        if not lo <= coordinates[k] <= hi
    ]
    where = ", ".join(f"{k} = {v:.6g}" for k, v in coordinates.items())
    travel = ", ".join(f"{k} in [{lo:.6g}, {hi:.6g}]" for k, (lo, hi) in bounds.items()) or "the coordinates' range"
    if status == "converged" and outside:
        status = "no-equilibrium"
        message = f"model {model.name!r}: no static equilibrium within the travel ({travel}): the root is at {', '.join(outside)}"
    elif status == "converged":
        message = f"model {model.name!r}: static equilibrium at {where} after {it} Newton iteration(s)"
    elif status == "singular":
        message = (
            f"model {model.name!r}: the equilibrium Jacobian is singular at {where}: a dead point of the "
            "mechanism (or an adjusted parameter that does not move the equilibrium)"
        )
    else:
        message = (
            f"model {model.name!r}: no static equilibrium found within {travel}: Newton stopped at {where} "
            f"with a residual force of {res:.3g} after {it} iteration(s) (the load may exceed what the "
            "mechanism carries, or the start is too far)"
        )
    return Equilibrium(status, message, coordinates, adjusted, res, it)
