"""Force laws: what a link does along its deflection.

A link (see :mod:`symride.symbolic.elements`) owns a scalar deflection ``d``
and one or more force laws acting in parallel along it.  Each law is a small
object that knows its parameters and its force ``f(d, d')``; the force
opposes the deflection, so the generalized force on the coordinates is
``Q = -G^T f`` with ``G = dd/dq``.

Linear laws (spring, viscous damper) also give their potential or
dissipation energy and so enter ``V`` and ``D``; the others are nonlinear and
enter the equations of motion as generalized forces.  Later layers
(equivalent linearization, time integration) read the same law objects.

New laws are added by subclassing :class:`ForceLaw` and registering the class
in :data:`FORCE_LAWS` under its ``kind``.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp

from .._io import clip
from .quantities import valid_name

__all__ = [
    "ForceLaw",
    "Spring",
    "ViscousDamper",
    "CoulombFriction",
    "OrificeDamper",
    "LimitStop",
    "SemiActiveDamper",
    "FORCE_LAWS",
]


def _expr(value) -> sp.Expr:
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, (int, float)):
        return sp.Float(value) if isinstance(value, float) else sp.Integer(value)
    raise TypeError(f"a force-law coefficient must be a SymPy expression or number, got {value!r}")


class ForceLaw:
    """Base class of the force laws.

    Subclasses set ``kind`` (the model-file key), ``linear``, the names of
    their coefficients in ``coefficients`` with the quantity each coefficient
    has for a translational and a rotational deflection, and implement
    :meth:`force`.  Linear laws also implement :meth:`energy`.

    Parameters
    ----------
    **coefficients : sympy.Expr or float
        One expression per name in ``coefficients``.
    """

    kind: str = ""
    linear: bool = False
    #: name -> (quantity for a translational link, for a rotational link)
    coefficients: Mapping[str, tuple[str, str]] = {}
    #: "potential" (enters V) or "dissipation" (enters D), linear laws only
    energy_kind: str | None = None

    def __init__(self, **coefficients):
        unknown = sorted(set(coefficients) - set(self.coefficients))
        missing = sorted(set(self.coefficients) - set(coefficients))
        if unknown or missing:
            raise TypeError(
                f"{type(self).__name__} takes coefficients {sorted(self.coefficients)}; "
                f"unknown {unknown}, missing {missing}"
            )
        self.params: dict[str, sp.Expr] = {k: _expr(v) for k, v in coefficients.items()}

    def __getattr__(self, name):
        params = self.__dict__.get("params", {})
        if name in params:
            return params[name]
        raise AttributeError(name)

    def __repr__(self):
        args = ", ".join(f"{k}={v}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"

    def __eq__(self, other):
        return type(self) is type(other) and self.params == other.params

    def __hash__(self):
        return hash((type(self).__name__, tuple(sorted(self.params.items(), key=str))))

    def force(self, d: sp.Expr, v: sp.Expr) -> sp.Expr:
        """Force along the link for deflection *d* and deflection rate *v*."""
        raise NotImplementedError

    def energy(self, d: sp.Expr, v: sp.Expr) -> sp.Expr:
        """Potential (springs) or dissipation (dampers) energy; linear laws only."""
        raise TypeError(f"{self.kind} is nonlinear: it has no quadratic energy function")


class Spring(ForceLaw):
    """Linear spring ``f = k d``; enters ``V = k d^2 / 2``.

    Examples
    --------
    >>> d, v, k = sp.symbols("d v k")
    >>> Spring(k=k).force(d, v)
    d*k
    """

    kind = "spring"
    linear = True
    energy_kind = "potential"
    coefficients = {"k": ("stiffness", "rotational_stiffness")}

    def force(self, d, v):
        return self.k * d

    def energy(self, d, v):
        return self.k * d**2 / 2


class ViscousDamper(ForceLaw):
    """Linear viscous damper ``f = c d'``; enters ``D = c d'^2 / 2``."""

    kind = "damper"
    linear = True
    energy_kind = "dissipation"
    coefficients = {"c": ("damping", "rotational_damping")}

    def force(self, d, v):
        return self.c * v

    def energy(self, d, v):
        return self.c * v**2 / 2


class CoulombFriction(ForceLaw):
    """Coulomb friction ``f = F sgn(d')`` (thesis eq. 2.6)."""

    kind = "coulomb"
    coefficients = {"F": ("force", "torque")}

    def force(self, d, v):
        return self.F * sp.sign(v)


class OrificeDamper(ForceLaw):
    """Velocity-squared (orifice) damper ``f = Cv |d'| d'`` (thesis eq. 2.8)."""

    kind = "orifice"
    coefficients = {"Cv": ("orifice", "rotational_orifice")}

    def force(self, d, v):
        return self.Cv * sp.Abs(v) * v


class LimitStop(ForceLaw):
    """Elastic limit stops ``f = Ks S (d - travel/2 sgn d)``, ``S = 1`` beyond ``travel/2``.

    ``travel`` is the total free travel between the stops (thesis eq. 2.9-2.10).
    """

    kind = "stop"
    coefficients = {"Ks": ("stiffness", "rotational_stiffness"), "travel": ("travel", "angle")}

    def force(self, d, v):
        half = self.travel / 2
        return sp.Piecewise((self.Ks * (d - half * sp.sign(d)), sp.Abs(d) > half), (0, True))


class SemiActiveDamper(ForceLaw):
    """On-off damper whose coefficient a control law switches (thesis ch. 7).

    ``f = c_on u |d'| d'`` for the orifice form (``c_on u d'`` for the viscous
    form), where the control variable ``u`` is 1 while the damper is on and
    ``off_fraction`` while it is off.  The control law itself belongs to the
    time-domain layer; symbolically ``u`` is the symbol :attr:`control_symbol`.
    """

    kind = "semiactive"
    coefficients = {
        "c_on": ("orifice", "rotational_orifice"),
        "off_fraction": ("fraction", "fraction"),
    }

    def __init__(self, form: str = "orifice", control: str = "u", **coefficients):
        if form not in ("orifice", "viscous"):
            raise ValueError(f"semi-active damper form must be 'orifice' or 'viscous', got {clip(repr(form), 60)}")
        if not valid_name(control):
            raise ValueError(f"semi-active damper control variable must be a valid name, got {clip(repr(control), 60)}")
        super().__init__(**coefficients)
        self.form = form
        if form == "viscous":
            self.coefficients = {"c_on": ("damping", "rotational_damping"),
                                 "off_fraction": ("fraction", "fraction")}
        #: the control variable: 1 while on, off_fraction while off
        self.control_symbol = sp.Symbol(control, real=True)

    def force(self, d, v):
        rate = sp.Abs(v) * v if self.form == "orifice" else v
        return self.c_on * self.control_symbol * rate


#: kind -> class; model files name laws by these keys.
FORCE_LAWS: dict[str, type[ForceLaw]] = {
    cls.kind: cls
    for cls in (Spring, ViscousDamper, CoulombFriction, OrificeDamper, LimitStop, SemiActiveDamper)
}
