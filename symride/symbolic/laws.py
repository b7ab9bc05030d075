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

This module is the symbolic half of the law table: :data:`FORCE_LAWS` maps a
kind to its :class:`ForceLaw` class, read-only.  A law is added to the table
with :func:`symride.laws.register_law`, which registers its symbolic class
here and its numeric physics (harmonic and Gaussian equivalent coefficients,
compiled force) in :mod:`symride.laws` together, and refuses a kind taken
already: a kind that only one half knows would be a law some layer drops
(docs/force-laws.md).

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

import abc
from collections.abc import Mapping
from types import MappingProxyType

import sympy as sp

from .._io import clip
from ..errors import ForceLawError
from .quantities import QUANTITIES, valid_name

__all__ = [
    "ForceLaw",
    "Spring",
    "ViscousDamper",
    "CoulombFriction",
    "OrificeDamper",
    "LimitStop",
    "SemiActiveDamper",
    "FORCE_LAWS",
    "force_law_class",
    "check_law_class",
]


def _expr(value) -> sp.Expr:
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, (int, float)):
        return sp.Float(value) if isinstance(value, float) else sp.Integer(value)
    raise TypeError(f"a force-law coefficient must be a SymPy expression or number, got {value!r}")


class ForceLaw(abc.ABC):
    """Base class of the force laws (the symbolic half of a law; its numeric half is
    :class:`symride.laws.LawPhysics`).

    A subclass must

    * set ``kind``, the law's name in the law table and its key in a model
      file's ``[[links]]`` entry (a valid identifier, not taken by another law);
    * set ``coefficients``: name -> (quantity for a translational link, for a
      rotational link), the quantities of :data:`symride.symbolic.quantities.QUANTITIES`;
      the constructor takes one SymPy expression or number per name;
    * implement :meth:`force`, the force along the link as a SymPy expression
      of the deflection *d* and its rate *v* (SymPy only; a law whose force is
      data, such as a measured table, returns a documented opaque function of
      *d* or *v*);
    * set ``linear = True`` and ``energy_kind`` and implement :meth:`energy`
      only if the force is linear in *d* or in *v* (it then enters ``V`` or
      ``D`` and no nonlinear method sees it).

    It may set ``options``: the names of the entries of a model-file table
    that are not coefficients (a form, a file name), passed to the constructor
    after :meth:`model_file_options` has read them, and kept in
    :attr:`options_values` so that a renamed copy (:meth:`replaced`) keeps them.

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
    #: model-file keys of the law's table that are not coefficients (see :meth:`model_file_options`)
    options: tuple[str, ...] = ()

    def __init__(self, **coefficients):
        unknown = sorted(set(coefficients) - set(self.coefficients))
        missing = sorted(set(self.coefficients) - set(coefficients))
        if unknown or missing:
            raise TypeError(
                f"{type(self).__name__} takes coefficients {sorted(self.coefficients)}; "
                f"unknown {unknown}, missing {missing}"
            )
        self.params: dict[str, sp.Expr] = {k: _expr(v) for k, v in coefficients.items()}
        #: the constructor's non-coefficient arguments (the options), for :meth:`replaced`
        self.options_values: dict = {}

    @classmethod
    def model_file_options(cls, options: Mapping, *, link: str, source: str) -> dict:
        """Constructor arguments from the non-coefficient entries *options* of a model-file table.

        *link* is the link's name and *source* the model file's path (``"<...>"`` for text
        without a file).  The default passes the options on unchanged; a law reading a file
        resolves it against *source*'s folder here.  Raise ``ValueError`` naming the problem.
        """
        return dict(options)

    def replaced(self, mapping: Mapping, **options) -> ForceLaw:
        """A copy with *mapping* substituted in the coefficients and *options* replacing options."""
        coefficients = {k: v.xreplace(mapping) for k, v in self.params.items()}
        return type(self)(**{**self.options_values, **options}, **coefficients)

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

    @abc.abstractmethod
    def force(self, d: sp.Expr, v: sp.Expr) -> sp.Expr:
        """Force along the link for deflection *d* and deflection rate *v* (a SymPy expression)."""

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
    options = ("form",)
    coefficients = {"c_on": ("orifice", "rotational_orifice"), "off_fraction": ("fraction", "fraction")}

    def __init__(self, form: str = "orifice", control: str = "u", **coefficients):
        if form not in ("orifice", "viscous"):
            raise ValueError(f"semi-active damper form must be 'orifice' or 'viscous', got {clip(repr(form), 60)}")
        if not valid_name(control):
            raise ValueError(f"semi-active damper control variable must be a valid name, got {clip(repr(control), 60)}")
        super().__init__(**coefficients)
        self.form = form
        if form == "viscous":
            self.coefficients = {"c_on": ("damping", "rotational_damping"), "off_fraction": ("fraction", "fraction")}
        #: the control variable: 1 while on, off_fraction while off
        self.control_symbol = sp.Symbol(control, real=True)
        self.options_values = {"form": form, "control": control}

    @classmethod
    def model_file_options(cls, options, *, link, source):
        """The form (``"orifice"`` by default) and the control variable, named after the link (``u_<link>``)."""
        return {"form": options.get("form", "orifice"), "control": f"u_{link}"}

    def force(self, d, v):
        rate = sp.Abs(v) * v if self.form == "orifice" else v
        return self.c_on * self.control_symbol * rate


_FORCE_LAWS: dict[str, type[ForceLaw]] = {}
#: kind -> class, read-only: model files name laws by these keys; :func:`symride.laws.register_law` adds to it.
FORCE_LAWS: Mapping[str, type[ForceLaw]] = MappingProxyType(_FORCE_LAWS)


def _register_symbolic(cls: type[ForceLaw]) -> None:
    """Add *cls* to :data:`FORCE_LAWS` (called by :func:`symride.laws.register_law`, which checks it)."""
    _FORCE_LAWS[cls.kind] = cls


def check_law_class(cls) -> list[str]:
    """What makes *cls* unusable as a force law of the table (empty when it is usable)."""
    if not (isinstance(cls, type) and issubclass(cls, ForceLaw)):
        return [f"a force law must be a ForceLaw subclass, got {clip(repr(cls), 60)}"]
    problems = []
    if not (isinstance(cls.kind, str) and cls.kind.isidentifier()):
        problems.append(f"{cls.__name__}.kind must be an identifier, got {clip(repr(cls.kind), 60)}")
    elif cls.kind in _FORCE_LAWS and _FORCE_LAWS[cls.kind] is not cls:
        problems.append(f"force-law kind {cls.kind!r} is taken by {_FORCE_LAWS[cls.kind].__name__}")
    if getattr(cls, "__abstractmethods__", None):
        problems.append(f"{cls.__name__} does not implement {', '.join(sorted(cls.__abstractmethods__))}")
    if cls.linear and cls.energy_kind not in ("potential", "dissipation"):
        problems.append(f"{cls.__name__} is linear: its energy_kind must be 'potential' or 'dissipation'")
    coefficients = cls.coefficients if isinstance(cls.coefficients, Mapping) else {}
    for name, kinds in coefficients.items():
        unknown = [q for q in (kinds if isinstance(kinds, tuple) else (kinds,)) if q not in QUANTITIES]
        if unknown:  # refused now, not when a model is first built with the law
            problems.append(
                f"{cls.__name__} coefficient {clip(repr(name), 40)}: unknown quantity "
                f"{clip(repr(unknown[0]), 40)} (valid: {', '.join(sorted(QUANTITIES))})"
            )
    return problems


def force_law_class(kind: str, where: str = "") -> type[ForceLaw]:
    """The class of force-law *kind*; an unknown kind raises :class:`~symride.errors.ForceLawError` naming
    *where* it was asked for and the valid kinds."""
    cls = _FORCE_LAWS.get(kind)
    if cls is None:
        at = f"{where}: " if where else ""
        raise ForceLawError(
            f"{at}unknown force-law kind {clip(repr(kind), 60)} (valid: {', '.join(sorted(_FORCE_LAWS))})"
        )
    return cls


for _cls in (Spring, ViscousDamper, CoulombFriction, OrificeDamper, LimitStop, SemiActiveDamper):
    _register_symbolic(_cls)
