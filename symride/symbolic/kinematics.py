"""Nonlinear kinematics: named points, distance links and smooth expressions of the coordinates.

A real seat mechanism (a scissor or parallelogram linkage, a spring behind a
lever, a damper mounted at an angle) moves its bodies and deflects its links
through smooth but nonlinear functions of the coordinates: ``z = L sin(theta)``,
the length ``sqrt((x_b - x_a)^2 + (z_b - z_a)^2)`` of a strut between two
mounting points.  This module holds the pieces that describe such kinematics;
:class:`~symride.symbolic.mechanics.MechanicalModel` validates them against a
model's symbols and derives the nonlinear equations of motion.

* A :class:`Point` is a named position: one expression per axis (a length),
  in coordinates, inputs and parameters.
* A :class:`DistanceLink` is a link between two points.  Its deflection is the
  change of the distance between them,

      d = |to - from| - L_ref,

  where ``L_ref`` is, by default, the distance at the *reference
  configuration* (every coordinate and input at its reference value, zero
  unless the model states another): the link is then unstressed there, as
  every linear link is at ``q = 0``.  With a stated ``free_length`` ``L_free``
  the deflection is ``|to - from| - L_free`` instead, and a spring on the link
  carries the explicit preload ``k (L_ref - L_free)`` at the reference
  configuration: a preload is always visible in the model, never implied.
  The deflection is an extension (positive when the points move apart); the
  force laws act along it, so a spring pulls the points together when
  stretched.

Everything here is SymPy; nothing is evaluated from text (the model-file
reader builds these objects from parsed expressions).

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import sympy as sp

from .elements import Link, _as_expr
from .laws import ForceLaw

__all__ = ["Point", "DistanceLink", "NONSMOOTH", "nonsmooth_parts", "distance", "jacobian", "rate_of"]

#: functions a kinematic expression may not contain: their derivatives jump or vanish
#: nowhere smoothly, so a Lagrange derivation (which differentiates twice) would be wrong
NONSMOOTH = (sp.Abs, sp.sign, sp.Piecewise, sp.Heaviside, sp.Max, sp.Min, sp.floor, sp.ceiling)


def nonsmooth_parts(expr: sp.Expr) -> list[sp.Expr]:
    """The sub-expressions of *expr* that are not smooth (``Abs``, ``sign``, ``Piecewise``, ...).

    Examples
    --------
    >>> x = sp.Symbol("x", real=True)
    >>> nonsmooth_parts(sp.sin(x) + sp.Abs(x))
    [Abs(x)]
    >>> nonsmooth_parts(sp.sqrt(1 + x**2))
    []
    """
    return sorted(expr.atoms(*NONSMOOTH), key=str)


@dataclass(frozen=True)
class Point:
    """A named point of a mechanism: its position, one length per axis.

    Parameters
    ----------
    name : str
        Point name, unique within the model.
    position : sequence of sympy.Expr
        Coordinates of the point along the model's axes (all points of a model
        use the same axes, so they have the same number of components), each a
        smooth expression in coordinates, inputs and parameters: a pivot fixed
        to the cab floor ``(a, z0)``, the end of an arm ``(L cos(theta), L sin(theta))``.
    description : str
        One line for reports.

    Examples
    --------
    >>> L, th = sp.symbols("L theta", real=True)
    >>> Point("tip", (L * sp.cos(th), L * sp.sin(th))).position
    (L*cos(theta), L*sin(theta))
    """

    name: str
    position: Sequence[sp.Expr]
    description: str = ""

    def __post_init__(self):
        if isinstance(self.position, (str, bytes)) or not isinstance(self.position, Iterable):
            raise TypeError(f"point {self.name!r}: position must be a sequence of expressions, got {self.position!r}")
        object.__setattr__(self, "position", tuple(_as_expr(e, f"point {self.name!r} position") for e in self.position))
        if not self.position:
            raise TypeError(f"point {self.name!r}: position has no components")


def distance(a: Point, b: Point) -> sp.Expr:
    """The distance ``|b - a|`` between two points (a square root of a sum of squares).

    Raises
    ------
    ValueError
        The points have different numbers of components.

    Examples
    --------
    >>> x = sp.Symbol("x", real=True)
    >>> distance(Point("a", (0, 0)), Point("b", (3 + x, 4)))
    sqrt((x + 3)**2 + 16)
    """
    if len(a.position) != len(b.position):
        raise ValueError(
            f"points {a.name!r} ({len(a.position)} components) and {b.name!r} "
            f"({len(b.position)} components) are not in the same space"
        )
    return sp.sqrt(sp.Add(*[(pb - pa) ** 2 for pa, pb in zip(a.position, b.position)]))


@dataclass(frozen=True)
class DistanceLink:
    """A link between two points: its deflection is the change of their distance.

    Parameters
    ----------
    name : str
        Link name, unique among the model's links (also an output name).
    start, end : Point
        The mounting points (``from`` and ``to`` in a model file).
    laws : sequence of ForceLaw
        Force laws acting in parallel along the line of the points.
    free_length : sympy.Expr, optional
        The distance at which the laws are unstressed (a length in
        parameters).  Left out, it is the distance at the reference
        configuration (no preload there); given, a spring carries the preload
        ``k (L_ref - free_length)`` at the reference configuration.
    description : str
        One line for reports.
    """

    name: str
    start: Point
    end: Point
    laws: Sequence[ForceLaw] = field(default_factory=tuple)
    free_length: sp.Expr | None = None
    description: str = ""

    def __post_init__(self):
        for which in ("start", "end"):
            if not isinstance(getattr(self, which), Point):
                raise TypeError(f"link {self.name!r}: {which} must be a Point, got {getattr(self, which)!r}")
        if self.free_length is not None:
            object.__setattr__(self, "free_length", _as_expr(self.free_length, f"link {self.name!r} free length"))
        object.__setattr__(self, "laws", tuple(self.laws))

    @property
    def length(self) -> sp.Expr:
        """The current distance between the points, ``|end - start|``."""
        return distance(self.start, self.end)

    def resolved(self, reference: Mapping[sp.Symbol, sp.Expr]) -> Link:
        """The plain :class:`~symride.symbolic.elements.Link` of this link.

        Its deflection is ``length - free_length`` or, without a free length,
        ``length - length(reference)`` with *reference* mapping each
        coordinate and input to its reference value.
        """
        length = self.length
        ref = self.free_length if self.free_length is not None else length.xreplace(dict(reference))
        return Link(self.name, length - ref, self.laws, self.description)


def jacobian(exprs: Sequence[sp.Expr], symbols: Sequence[sp.Symbol]) -> sp.ImmutableMatrix:
    """``d exprs / d symbols``: one row per expression, one column per symbol (zero columns allowed)."""
    return sp.ImmutableMatrix(len(exprs), len(symbols), [sp.diff(e, s) for e in exprs for s in symbols])


def rate_of(expr: sp.Expr, rates: Mapping[sp.Symbol, sp.Symbol]) -> sp.Expr:
    """Time derivative of *expr* with each symbol of *rates* a function of time (chain rule).

    Examples
    --------
    >>> th, w = sp.symbols("theta w", real=True)
    >>> rate_of(sp.sin(th), {th: w})
    w*cos(theta)
    """
    return sp.Add(*[sp.diff(expr, s) * r for s, r in rates.items() if expr.has(s)])
