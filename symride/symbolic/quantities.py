"""Physical quantities, parameters, coordinates and inputs of a symbolic model.

A :class:`Quantity` names a kind of physical quantity with its SI unit and
the rule its values obey (a mass must be positive, a stiffness non-negative,
a position any real number).  Parameters, coordinates and inputs are typed
by a quantity, so units and value checks come from one table.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field

import sympy as sp

from .._names import MAX_NAME_LENGTH, valid_display, valid_name

__all__ = [
    "Quantity",
    "QUANTITIES",
    "Parameter",
    "Coordinate",
    "valid_name",
    "valid_display",
    "MAX_NAME_LENGTH",
    "MAX_MAGNITUDE",
    "MIN_POSITIVE",
    "plain_number",
]

#: largest magnitude of any parameter value (SI units)
MAX_MAGNITUDE = 1e12
#: smallest value of a positive quantity (mass, inertia, travel; SI units)
MIN_POSITIVE = 1e-6


def plain_number(value) -> bool:
    """Whether *value* can be a parameter value: a real number, not a bool and not text.

    ``True`` is an ``int`` to Python and ``true`` a number to TOML's readers,
    and ``float("85")`` reads a string: none of them is a value.  numpy's
    real scalars are numbers; finiteness and the quantity's rule are checked
    by :meth:`Quantity.check`.

    Examples
    --------
    >>> plain_number(85), plain_number(85.0), plain_number(True), plain_number("85"), plain_number([85.0])
    (True, True, False, False, False)
    """
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


@dataclass(frozen=True)
class Quantity:
    """A kind of physical quantity.

    Parameters
    ----------
    name : str
        Identifier used in model files (``quantity = "stiffness"``).
    unit : str
        SI unit, as printed in tables and reports.
    rule : {"positive", "nonnegative", "real", "fraction"}
        What a value of this quantity must satisfy.
    """

    name: str
    unit: str
    rule: str

    def check(self, value: float) -> str | None:
        """Return a reason why *value* is invalid, or None when it is valid.

        Examples
        --------
        >>> QUANTITIES["mass"].check(0.0)
        'must be > 0 (a mass in kg), got 0.0'
        >>> QUANTITIES["stiffness"].check(10.0) is None
        True
        """
        if value != value or value in (float("inf"), float("-inf")):
            return f"must be a finite number, got {value}"
        what = f"a {self.name.replace('_', ' ')} in {self.unit}"
        if self.rule == "positive" and not value > 0:
            return f"must be > 0 ({what}), got {value}"
        if abs(value) > MAX_MAGNITUDE:
            return (
                f"must have magnitude <= {MAX_MAGNITUDE:g} ({what}), got {value:g}: beyond that the "
                "matrices mix too many orders of magnitude for double precision"
            )
        if self.rule == "positive" and value < MIN_POSITIVE:
            return (
                f"must be >= {MIN_POSITIVE:g} ({what}), got {value:g}: smaller values put the model's "
                "natural frequencies out of numerical reach"
            )
        if self.rule == "nonnegative" and not value >= 0:
            return f"must be >= 0 ({what}), got {value}"
        if self.rule == "fraction" and not 0 <= value <= 1:
            return f"must lie in [0, 1] ({what}), got {value}"
        return None


QUANTITIES: dict[str, Quantity] = {
    q.name: q
    for q in (
        Quantity("mass", "kg", "positive"),
        Quantity("inertia", "kg m^2", "positive"),
        Quantity("stiffness", "N/m", "nonnegative"),
        Quantity("rotational_stiffness", "N m/rad", "nonnegative"),
        Quantity("damping", "N s/m", "nonnegative"),
        Quantity("rotational_damping", "N m s/rad", "nonnegative"),
        Quantity("orifice", "N s^2/m^2", "nonnegative"),
        Quantity("rotational_orifice", "N m s^2/rad^2", "nonnegative"),
        Quantity("cubic_stiffness", "N/m^3", "real"),
        Quantity("rotational_cubic_stiffness", "N m/rad^3", "real"),
        Quantity("pressure", "Pa", "positive"),
        Quantity("area", "m^2", "positive"),
        Quantity("volume", "m^3", "positive"),
        Quantity("force", "N", "nonnegative"),
        Quantity("torque", "N m", "nonnegative"),
        Quantity("length", "m", "real"),
        Quantity("travel", "m", "positive"),
        Quantity("angle", "rad", "real"),
        Quantity("acceleration", "m/s^2", "real"),
        Quantity("fraction", "1", "fraction"),
        Quantity("ratio", "1", "real"),
        Quantity("translation", "m", "real"),
        Quantity("rotation", "rad", "real"),
    )
}


@dataclass(frozen=True)
class Parameter:
    """A named model parameter.

    Parameters
    ----------
    name : str
        Symbol name (the contract name, e.g. ``"K1"``).
    quantity : str
        Key of :data:`QUANTITIES`; fixes the unit and the value rule.
    description : str
        One line for tables and reports.
    display : str, optional
        SymPy-style display name (``"K_s^z"``) for LaTeX and MathML.
    expr : sympy.Expr, optional
        For a derived parameter, its expression in other parameters.
    """

    name: str
    quantity: str
    description: str = ""
    display: str | None = None
    expr: sp.Expr | None = None
    symbol: sp.Symbol = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "symbol", sp.Symbol(self.name, real=True))

    @property
    def unit(self) -> str:
        """SI unit of the parameter, from its quantity."""
        q = QUANTITIES.get(self.quantity)
        return q.unit if q else "?"

    @property
    def derived(self) -> bool:
        """True when the value is computed from other parameters."""
        return self.expr is not None


@dataclass(frozen=True)
class Coordinate:
    """A generalized coordinate or an input (base displacement).

    Parameters
    ----------
    name : str
        Symbol name in contract order (``"z2"``, ``"theta0"``).
    quantity : {"translation", "rotation"}
        Metres or radians.
    description : str
        One line for tables and reports.
    display : str, optional
        SymPy-style display name (``"phi_f"``).
    """

    name: str
    quantity: str = "translation"
    description: str = ""
    display: str | None = None
    symbol: sp.Symbol = field(init=False, repr=False, compare=False)
    rate: sp.Symbol = field(init=False, repr=False, compare=False)
    accel: sp.Symbol = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        # The rate symbols carry a quote in their name, which no parsed
        # expression can produce, so they never collide with user names.
        object.__setattr__(self, "symbol", sp.Symbol(self.name, real=True))
        object.__setattr__(self, "rate", sp.Symbol(self.name + "'", real=True))
        object.__setattr__(self, "accel", sp.Symbol(self.name + "''", real=True))

    @property
    def unit(self) -> str:
        """``"m"`` for a translation, ``"rad"`` for a rotation."""
        return QUANTITIES[self.quantity].unit if self.quantity in QUANTITIES else "?"
