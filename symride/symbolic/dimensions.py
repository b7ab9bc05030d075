"""Physical dimensions of model expressions, as exponents of the SI base dimensions.

Every quantity of :data:`~symride.symbolic.quantities.QUANTITIES` has a
dimension over mass, length and time (angles are dimensionless, as the
radian is in SI, so that a lever arm times an angle is a length and
``Ke*beta**2`` is a rotational stiffness), written as a mapping of base
dimension to exponent (``{"mass": 1, "time": -2}`` for a stiffness; a force
is ``mass length / time^2``).  :func:`dimension_of` walks an expression
(sums must add like dimensions; products and numeric powers combine them;
trigonometric and other elementary functions take and give pure numbers or
angles, ``atan2`` two like quantities),
so the validation can say "``Kx*0.05`` is a stiffness (N/m) where a damping
(N s/m) is expected".  The exponents are SymPy numbers, so fractional
powers stay exact.  (SymPy's own ``sympy.physics.units`` gave the same
tables, but importing it cost 0.33 s of every command that loads a model.)

Pure numbers take the dimension they are used with (``damper = "300"`` is
300 N s/m), so only expressions with symbols are checked.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp

__all__ = ["DimensionError", "QUANTITY_DIMENSIONS", "dimension_of", "dimension_of_quantity", "describe"]


class DimensionError(ValueError):
    """Terms of different dimensions are added, or a dimensioned quantity is raised to a symbolic power."""


Dims = dict  # base dimension name -> exponent (sympy Rational)


def _dims(mass: int = 0, length: int = 0, time: int = 0) -> Dims:
    return {k: sp.Integer(v) for k, v in (("mass", mass), ("length", length), ("time", time)) if v}


#: quantity name -> its dimension, base dimension -> exponent (angles dimensionless)
QUANTITY_DIMENSIONS = {
    "mass": _dims(mass=1),
    "inertia": _dims(mass=1, length=2),
    "stiffness": _dims(mass=1, time=-2),  # force / length
    "rotational_stiffness": _dims(mass=1, length=2, time=-2),  # force length
    "damping": _dims(mass=1, time=-1),  # force time / length
    "rotational_damping": _dims(mass=1, length=2, time=-1),
    "orifice": _dims(mass=1, length=-1),  # force time^2 / length^2
    "rotational_orifice": _dims(mass=1, length=2),  # force length time^2
    "cubic_stiffness": _dims(mass=1, length=-2, time=-2),  # force / length^3
    "rotational_cubic_stiffness": _dims(mass=1, length=2, time=-2),
    "pressure": _dims(mass=1, length=-1, time=-2),  # force / length^2
    "area": _dims(length=2),
    "volume": _dims(length=3),
    "force": _dims(mass=1, length=1, time=-2),
    "torque": _dims(mass=1, length=2, time=-2),
    "length": _dims(length=1),
    "travel": _dims(length=1),
    "angle": {},
    "acceleration": _dims(length=1, time=-2),  # gravity
    "fraction": {},
    "ratio": {},
    "translation": _dims(length=1),
    "rotation": {},
}


def dimension_of_quantity(quantity: str) -> Dims:
    """Dimension of a quantity as ``{"mass": 1, "time": -2}`` (empty: dimensionless).

    Examples
    --------
    >>> dimension_of_quantity("stiffness")
    {'mass': 1, 'time': -2}
    """
    return dict(QUANTITY_DIMENSIONS[quantity])


def _combine(a: Dims, b: Dims, sign: int = 1) -> Dims:
    out = dict(a)
    for k, v in b.items():
        out[k] = out.get(k, 0) + sign * v
        if out[k] == 0:
            del out[k]
    return out


def dimension_of(expr: sp.Expr, symbols: Mapping[sp.Symbol, Dims]) -> Dims:
    """Dimension of *expr* given the dimension of each of its symbols.

    Raises
    ------
    DimensionError
        A sum of unlike dimensions, or a power whose exponent is not a
        number applied to a dimensioned base.

    Examples
    --------
    >>> k, c = sp.symbols("k c")
    >>> dims = {k: dimension_of_quantity("stiffness"), c: dimension_of_quantity("damping")}
    >>> describe(dimension_of(k * 0.05, dims))
    'kg/s^2'
    >>> dimension_of(k + c, dims)
    Traceback (most recent call last):
    ...
    symride.symbolic.dimensions.DimensionError: adds kg/s (c) to kg/s^2 (k)
    """
    if expr.is_number:
        return {}
    if isinstance(expr, sp.Symbol):
        if expr not in symbols:
            raise DimensionError(f"no dimension known for {expr}")
        return dict(symbols[expr])
    if isinstance(expr, sp.Add):
        terms = [t for t in expr.args if not t.is_number]
        if not terms:
            return {}
        first = dimension_of(terms[0], symbols)
        for term in terms[1:]:
            other = dimension_of(term, symbols)
            if other != first:
                raise DimensionError(f"adds {describe(first)} ({terms[0]}) to {describe(other)} ({term})")
        if len(terms) < len(expr.args) and first:
            const = next(t for t in expr.args if t.is_number)
            raise DimensionError(f"adds the pure number {const} to {describe(first)} ({terms[0]})")
        return first
    if isinstance(expr, sp.Mul):
        out: Dims = {}
        for factor in expr.args:
            out = _combine(out, dimension_of(factor, symbols))
        return out
    if isinstance(expr, sp.Pow):
        base = dimension_of(expr.base, symbols)
        if not base:
            if not expr.exp.is_number and dimension_of(expr.exp, symbols):
                raise DimensionError(f"raises to a dimensioned power: {expr}")
            return {}
        if not expr.exp.is_number:
            raise DimensionError(f"raises {describe(base)} to the symbolic power {expr.exp}")
        exp = sp.nsimplify(expr.exp)
        return {k: v * exp for k, v in base.items() if v * exp != 0}
    if isinstance(expr, (sp.Abs, sp.sign)):
        return dimension_of(expr.args[0], symbols) if isinstance(expr, sp.Abs) else {}
    if isinstance(expr, _DIMENSIONLESS_FUNCTIONS):
        arg = dimension_of(expr.args[0], symbols)
        if arg:
            raise DimensionError(
                f"takes {type(expr).__name__} of {describe(arg)} ({expr.args[0]}): its argument must be a pure number or an angle"
            )
        return {}
    if isinstance(expr, sp.atan2):
        y, x = (dimension_of(a, symbols) for a in expr.args)
        if y != x:
            raise DimensionError(f"takes atan2 of {describe(y)} ({expr.args[0]}) over {describe(x)} ({expr.args[1]})")
        return {}
    raise DimensionError(f"cannot tell the dimension of {expr}")


#: functions of a dimensionless argument (an angle or a ratio) with a dimensionless value (kinematics)
_DIMENSIONLESS_FUNCTIONS = (
    sp.sin,
    sp.cos,
    sp.tan,
    sp.asin,
    sp.acos,
    sp.atan,
    sp.exp,
    sp.log,
    sp.sinh,
    sp.cosh,
    sp.tanh,
)

_UNIT = {"mass": "kg", "length": "m", "time": "s"}


def describe(dims: Dims) -> str:
    """SI units of a dimension, as in the tables (``kg m^2``, ``kg/s^2``; ``1`` for none).

    Examples
    --------
    >>> describe({"mass": 1, "length": 2}), describe({}), describe({"time": -1})
    ('kg m^2', '1', '1/s')
    """
    if not dims:
        return "1"

    def part(items):
        return " ".join(f"{_UNIT.get(k, k)}" + (f"^{v}" if v != 1 else "") for k, v in items)

    order = ["mass", "length", "time"]
    items = sorted(dims.items(), key=lambda kv: order.index(kv[0]) if kv[0] in order else 9)
    num = [(k, v) for k, v in items if v > 0]
    den = [(k, -v) for k, v in items if v < 0]
    text = part(num) if num else "1"
    if den:
        text += "/" + (part(den) if len(den) == 1 else f"({part(den)})")
    return text
