"""Bodies, links and outputs: the building blocks of a symbolic model.

* A :class:`Body` contributes kinetic energy.  Its mass moves with one or
  more translational kinematic expressions and its inertias with rotational
  ones, each linear in the coordinates:
  ``T = 1/2 m sum(dot(x_k)^2) + 1/2 sum(I_r dot(a_r)^2)``.
* A :class:`Link` is the single modelling element for everything that pushes
  back: a scalar deflection ``d = g.q - g0.q0`` (linear in coordinates and
  inputs) and the force laws acting in parallel along it.
* An :class:`Output` is a named quantity linear in coordinates and inputs
  (the operator's lateral position at the seat, a relative displacement).

Validation of the expressions against a model's symbols happens in
:class:`~symride.symbolic.system.SymbolicModel`, which sees them all.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import sympy as sp

from .laws import ForceLaw

__all__ = ["Body", "Link", "Output"]


def _as_expr(value, what: str) -> sp.Expr:
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, (int, float)):
        return sp.sympify(value)
    raise TypeError(f"{what} must be a SymPy expression, got {type(value).__name__} {value!r}")


@dataclass(frozen=True)
class Body:
    """A rigid body (or part of one) and how it moves.

    Parameters
    ----------
    name : str
        Body name, unique within the model.
    mass : sympy.Expr or None
        Mass; it moves with every expression in *translation*.
    translation : sequence of sympy.Expr
        Displacement components of the mass centre along orthogonal axes,
        each linear in the coordinates.
    rotation : sequence of (inertia, angle) pairs
        Moments of inertia about the mass centre and the rotation angle each
        goes with (linear in the coordinates).
    description : str
        One line for reports.

    Examples
    --------
    >>> z, m = sp.symbols("z m")
    >>> body = Body("mass", mass=m, translation=[z])
    >>> body.kinetic_energy({z: sp.Symbol("v")})
    m*v**2/2
    """

    name: str
    mass: sp.Expr | None = None
    translation: Sequence[sp.Expr] = ()
    rotation: Sequence[tuple[sp.Expr, sp.Expr]] = ()
    description: str = ""

    def __post_init__(self):
        if self.mass is not None:
            object.__setattr__(self, "mass", _as_expr(self.mass, f"body {self.name!r} mass"))
        object.__setattr__(
            self, "translation", tuple(_as_expr(e, f"body {self.name!r} translation") for e in self.translation)
        )
        rot = []
        for pair in self.rotation:
            if not isinstance(pair, (tuple, list)) or len(pair) != 2:
                raise TypeError(f"body {self.name!r}: each rotation entry is (inertia, angle), got {pair!r}")
            rot.append(
                (
                    _as_expr(pair[0], f"body {self.name!r} inertia"),
                    _as_expr(pair[1], f"body {self.name!r} rotation angle"),
                )
            )
        object.__setattr__(self, "rotation", tuple(rot))

    def kinematic_terms(self) -> list[tuple[sp.Expr, sp.Expr]]:
        """``(inertia, displacement)`` pairs whose rates make up the kinetic energy."""
        terms = [(self.mass, x) for x in self.translation] if self.mass is not None else []
        return terms + list(self.rotation)

    def kinetic_energy(self, rates: dict) -> sp.Expr:
        """Kinetic energy with coordinate rates substituted by *rates* (coordinate -> rate).

        The kinematics are linear with constant coefficients, so the rate of
        a displacement is the displacement with each coordinate replaced by
        its rate.
        """
        return sum(
            (inertia * sp.expand(x.xreplace(rates)) ** 2 / 2 for inertia, x in self.kinematic_terms()), sp.Integer(0)
        )


@dataclass(frozen=True)
class Link:
    """A deflection and the force laws acting along it.

    Parameters
    ----------
    name : str
        Link name, unique within the model (also an output name: its
        deflection).
    deflection : sympy.Expr
        ``d = g.q - g0.q0``, linear and homogeneous in coordinates and inputs.
    laws : sequence of ForceLaw
        Elements acting in parallel (spring, damper, Coulomb, orifice, stops,
        semi-active damper).
    description : str
        One line for reports.
    """

    name: str
    deflection: sp.Expr
    laws: Sequence[ForceLaw] = field(default_factory=tuple)
    description: str = ""

    def __post_init__(self):
        object.__setattr__(self, "deflection", _as_expr(self.deflection, f"link {self.name!r} deflection"))
        laws = tuple(self.laws)
        for law in laws:
            if not isinstance(law, ForceLaw):
                raise TypeError(f"link {self.name!r}: laws must be ForceLaw objects, got {law!r}")
        object.__setattr__(self, "laws", laws)

    @property
    def linear_laws(self) -> tuple[ForceLaw, ...]:
        """Springs and viscous dampers."""
        return tuple(law for law in self.laws if law.linear)

    @property
    def nonlinear_laws(self) -> tuple[ForceLaw, ...]:
        """Coulomb friction, orifice dampers, stops, semi-active dampers."""
        return tuple(law for law in self.laws if not law.linear)

    def force(self, d: sp.Expr, v: sp.Expr, *, nonlinear_only: bool = False) -> sp.Expr:
        """Total force of the laws for deflection *d* and rate *v*."""
        laws = self.nonlinear_laws if nonlinear_only else self.laws
        return sum((law.force(d, v) for law in laws), sp.Integer(0))


@dataclass(frozen=True)
class Output:
    """A named quantity linear in coordinates and inputs.

    Parameters
    ----------
    name : str
        Output name, unique among coordinates, links and outputs.
    expr : sympy.Expr
        The displacement (or angle) as a linear function.
    quantity : {"translation", "rotation"}
        Metres or radians.
    description : str
        One line for reports.
    """

    name: str
    expr: sp.Expr
    quantity: str = "translation"
    description: str = ""

    def __post_init__(self):
        object.__setattr__(self, "expr", _as_expr(self.expr, f"output {self.name!r}"))
