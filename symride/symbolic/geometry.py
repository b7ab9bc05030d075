"""Singular geometry of a mechanism: coincident mounting points, dead points, lost inertia.

A mechanism can be singular where its kinematics are: two mounting points of
a distance link meet (the line of action has no direction), a link's
deflection stops changing with the coordinates (a dead point: the links'
Jacobian loses rank, so some motion meets no stiffness), a square root or an
inverse sine reaches the edge of its domain (infinite derivatives), or no
inertia moves with some coordinate.  :func:`reference_geometry_problems`
checks the reference configuration in symbols (it runs when a
:class:`~symride.symbolic.mechanics.MechanicalModel` is built);
:func:`geometry_problems` checks any configuration for given parameter
values, in SymPy floats.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import sympy as sp

from ..errors import ModelError
from .kinematics import DistanceLink

if TYPE_CHECKING:
    from .mechanics import MechanicalModel

__all__ = ["geometry_problems", "reference_geometry_problems"]


def _is_zero(expr: sp.Expr) -> bool:
    """Whether *expr* is identically zero in its symbols.

    A value clearly away from zero at one of two fixed sample points (every
    symbol at a number in (0.3, 1.3)) settles it as nonzero at once; only
    otherwise is the expression expanded and, with trigonometric functions,
    simplified (which is slow: seconds for a linkage's mass matrix).
    """
    if expr == 0:
        return True
    symbols = sorted(expr.free_symbols, key=str)
    for shift in (0.0, 0.5):
        point = {s: sp.Float(0.3 + (0.618034 * (i + 1) + shift) % 1.0) for i, s in enumerate(symbols)}
        value = sp.N(expr.xreplace(point))
        if value.is_number and value.is_real and abs(value) > 1e-8:
            return False
    e = sp.expand(expr)
    return (sp.trigsimp(e) if e != 0 and e.has(sp.sin, sp.cos, sp.tan) else e) == 0


def reference_geometry_problems(model: MechanicalModel) -> list[tuple[tuple, str]]:
    """Singular geometry at the reference configuration, in symbols (for every parameter value).

    ``(location, message)`` pairs: a distance link whose points coincide there, a link whose
    deflection has a zero gradient there (a dead point), a coordinate without inertia there.
    """
    out = []
    add = out.append
    ref = model.reference
    for declared, link in zip(model.declared_links, model.links):
        if isinstance(declared, DistanceLink):
            squared = sp.expand(declared.length.xreplace(ref) ** 2)
            if squared == 0:
                add(
                    (
                        ("links", link.name),
                        f"its points {declared.start.name!r} and {declared.end.name!r} "
                        "coincide at the reference configuration: a distance of zero has no direction",
                    )
                )
                continue
        moving = [s for s in model.q + model.q0 if link.deflection.has(s)]
        if moving and all(_is_zero(sp.diff(link.deflection, s).xreplace(ref)) for s in moving):
            add(
                (
                    ("links", link.name),
                    "dead point: the deflection does not change to first order at the "
                    "reference configuration (its gradient in the coordinates and inputs is zero)",
                )
            )
    diag = model.mass_matrix.xreplace(ref).diagonal()
    for c, m in zip(model.coordinates, diag):
        if _is_zero(m):
            add(
                (
                    ("coordinates", c.name),
                    "has no inertia at the reference configuration: no body moves with it "
                    "there (a dead point of the mechanism), so the mass matrix is singular",
                )
            )
    return out


def geometry_problems(
    model: MechanicalModel, values: Mapping[str, float], at: Mapping[str, float] | None = None, *, tol: float = 1e-9
) -> list[str]:
    """Singular geometry at one configuration, for given parameter values (SymPy floats, no numpy).

    Parameters
    ----------
    model : MechanicalModel
    values : mapping of str to float
        Primary parameter values by name (derived ones are computed).
    at : mapping of str to float, optional
        Coordinate name -> value (the reference configuration for those left out).
    tol : float
        Relative tolerance of "zero" (against the scale of the motion).

    Returns
    -------
    list of str
        One sentence per problem (empty when the geometry is regular):
        a distance link whose points coincide, kinematics with an infinite
        or undefined derivative, a link whose deflection does not change to
        first order, link deflections whose Jacobian has lost rank (a coordinate direction no link resists: a dead point), a
        singular mass matrix.
    """
    subs = {p.symbol: sp.Float(values[p.name]) for p in model.parameters if not p.derived and p.name in values}
    missing = [p.name for p in model.parameters if not p.derived and p.name not in values]
    if missing:
        raise ModelError(f"model {model.name!r}: geometry: parameter(s) without a value: {', '.join(missing)}")
    for sym, expr in model.derived_substitution.items():
        subs[sym] = expr.xreplace(subs)
    config = {s: v.xreplace(subs) for s, v in model.reference.items()}
    names = {c.name: c.symbol for c in model.coordinates}
    for key, value in (at or {}).items():
        if key not in names:
            raise ModelError(f"model {model.name!r}: geometry: {key!r} is not a coordinate (valid: {', '.join(names)})")
        config[names[key]] = sp.Float(value)
    point = {**subs, **config, **{s: sp.Integer(0) for s in model.qd + model.q0d}}
    where = ", ".join(f"{c.name} = {float(config[c.symbol]):.6g}" for c in model.coordinates)
    out = []

    def number(expr):
        v = sp.N(expr.xreplace(point))
        return complex(v) if v.is_number and v.is_finite is not False else None

    for declared in model.declared_links:
        if isinstance(declared, DistanceLink):
            lengths = [number(x) for x in declared.start.position + declared.end.position]
            length = number(declared.length)
            scale = max((abs(v) for v in lengths if v is not None), default=1.0) or 1.0
            if length is not None and abs(length) <= tol * scale:
                out.append(
                    f"link {declared.name!r}: its points coincide at {where}: a distance of zero has no direction"
                )
    J = [[number(e) for e in row] for row in model.link_jacobian.tolist()]
    flat = [v for row in J for v in row]
    if any(v is None or v.imag != 0 for v in flat):
        out.append(
            f"the link deflections have an infinite or undefined derivative at {where}: the mechanism "
            "is at the edge of its geometry (a square root or an inverse sine at its limit)"
        )
    elif model.links:
        # "zero" against the scale of the motion: the gradients of every point and body position
        moving = [x for pt in model.points for x in pt.position] + [x for _, x in model.kinematic_terms]
        motion = [number(sp.diff(x, s)) for x in moving for s in model.q]
        scale = max((abs(v) for v in flat + motion if v is not None), default=0.0) or 1.0
        for link, row in zip(model.links, J):
            if link.deflection.free_symbols & set(model.q) and all(abs(v) <= tol * scale for v in row):
                out.append(
                    f"link {link.name!r}: dead point at {where}: its deflection does not change to first "
                    "order there (its force does no work on a small motion)"
                )
        rank = sp.Matrix([[v.real for v in row] for row in J]).rank(iszerofunc=lambda v: abs(v) <= tol * scale)
        if rank < model.dof:
            out.append(
                f"dead point at {where}: the link deflections' Jacobian has rank {rank} < {model.dof} "
                "DOF, so some motion of the coordinates deflects no link to first order"
            )
    M = [number(e) for e in model.mass_matrix]
    if any(v is None or v.imag != 0 for v in M):
        out.append(f"the mass matrix is infinite or undefined at {where}")
    else:
        Mm = sp.Matrix(model.dof, model.dof, [v.real for v in M])
        scale = max(abs(v) for v in Mm) or 1.0
        if Mm.rank(iszerofunc=lambda v: abs(v) <= tol * scale) < model.dof:
            out.append(f"the mass matrix is singular at {where}: some motion moves no inertia (a dead point)")
    return out
