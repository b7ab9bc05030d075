"""An air spring (polytropic gas law), added to the law table in this one module.

A gas volume ``V`` of effective area ``A`` at absolute pressure ``p`` changes
state polytropically, ``p V^n = const`` (``n = 1`` isothermal, slow motion;
``n = 1.4`` adiabatic for air, fast motion; measured springs lie between,
about 1.3 at ride frequencies).  The law is written about the static
equilibrium the models are linearized about (they carry no gravity): at zero
deflection the gas has volume ``V0`` and absolute pressure ``p0``; a deflection
``d`` (positive: the spring extends) changes the volume to ``V0 + A d``, and the
force along the link (opposing the deflection, zero at rest) is

    f(d) = A (p0 - p0 (V0 / (V0 + A d))^n),

whose slope at rest is the linear stiffness ``k = n p0 A^2 / V0`` (the standard
air-spring rate with constant effective area; e.g. Harris' Shock and
Vibration Handbook, ch. 33).  The law holds while ``V0 + A d > 0`` (the spring
does not bottom; a bump stop is a :class:`~symride.symbolic.laws.LimitStop`).

Static equilibrium: :func:`static_state` gives, for a spring charged to absolute
pressure ``p_ref`` at volume ``V_ref``, the deflection at which it carries a
load ``W`` (``(p - p_atm) A = W``: ``p = p_atm + W / A``,
``V = V_ref (p_ref / p)^(1/n)``) and the pressure and volume there: the
``p0``, ``V0`` of the law.

* Harmonic: the numerical first harmonic (the force is analytic for
  ``|A U| < V0``: the periodic trapezoidal rule converges spectrally).
* Gaussian: the numerical expectation, over the deflections where the law
  holds (``V0 + A d > 0.05 V0``; a deflection rms near ``V0 / A`` is outside
  the law, and flagged by the coefficient growing without bound).
* Compiled force: generated from the symbolic force.

Model file: ``air_spring = { p0 = "p0", A = "Aeff", V0 = "V0", n = "n" }``
(quantities ``pressure`` Pa, ``area`` m^2, ``volume`` m^3, ``ratio``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..errors import ForceLawError
from ..symbolic.laws import ForceLaw
from .physics import GeneratedPhysics, gaussian_expectation
from .table import register_law

__all__ = ["AirSpring", "AirSpringPhysics", "StaticState", "static_state", "P_ATM"]

#: standard atmospheric pressure, Pa
P_ATM = 101_325.0


class AirSpring(ForceLaw):
    """Polytropic air spring ``f = A (p0 - p0 (V0 / (V0 + A d))^n)`` (module notes).

    Examples
    --------
    >>> import sympy as sp
    >>> d, v = sp.symbols("d v")
    >>> law = AirSpring(p0=sp.Symbol("p0"), A=sp.Symbol("A"), V0=sp.Symbol("V0"), n=sp.Symbol("n"))
    >>> sp.simplify(sp.diff(law.force(d, v), d).subs(d, 0))
    A**2*n*p0/V0
    """

    kind = "air_spring"
    coefficients = {
        "p0": ("pressure", "pressure"),
        "A": ("area", "area"),
        "V0": ("volume", "volume"),
        "n": ("ratio", "ratio"),
    }

    def force(self, d, v):
        return self.A * (self.p0 - self.p0 * (self.V0 / (self.V0 + self.A * d)) ** self.n)


class StaticState(NamedTuple):
    """An air spring's static equilibrium under a load (:func:`static_state`)."""

    deflection: float  #: from the charged state, m (negative: compressed)
    pressure: float  #: absolute, Pa (the law's p0)
    volume: float  #: m^3 (the law's V0)
    stiffness: float  #: n p A^2 / V, N/m


def static_state(load: float, p_ref: float, V_ref: float, A: float, n: float, p_atm: float = P_ATM) -> StaticState:
    """The deflection at which an air spring charged to absolute pressure *p_ref* at volume *V_ref* carries
    *load* (N), and its pressure, volume and stiffness there (module notes).

    Examples
    --------
    >>> s = static_state(800.0, 3e5, 1e-3, 0.01, 1.0)      # 800 N on 0.01 m^2: 80 kPa over atmosphere
    >>> round(s.pressure), round(s.volume * 1e3, 4), round(s.deflection * 1e3, 3)
    (181325, 1.6545, 65.45)
    """
    problems = [
        f"{name} must be a finite number > 0, got {value}"
        for name, value in (("p_ref", p_ref), ("V_ref", V_ref), ("A", A), ("n", n), ("p_atm", p_atm))
        if not (math.isfinite(value) and value > 0)
    ]
    if not math.isfinite(load):
        problems.append(f"load must be finite, got {load}")
    elif not problems and not p_atm + load / A > 0:
        problems.append(f"a load of {load} N on {A} m^2 needs an absolute pressure <= 0")
    if problems:
        raise ForceLawError([f"air spring static state: {p}" for p in problems])
    p = p_atm + load / A
    V = V_ref * (p_ref / p) ** (1.0 / n)
    return StaticState((V - V_ref) / A, p, V, n * p * A * A / V)


class AirSpringPhysics(GeneratedPhysics):
    """The air spring's numbers: checks, its stiffness at rest, the Gaussian over where the law holds."""

    def check(self):
        return [
            f"{name} must be > 0, got {self.values[name]}"
            for name in ("p0", "A", "V0", "n")
            if not self.values[name] > 0
        ]

    @property
    def rest_stiffness(self) -> float:
        """``n p0 A^2 / V0``, N/m."""
        v = self.values
        return v["n"] * v["p0"] * v["A"] ** 2 / v["V0"]

    @property
    def stiffness_scale(self):
        return self.rest_stiffness

    @property
    def stiffness_bound(self):
        return self.rest_stiffness

    def gaussian(self, sigma_d, sigma_v):
        lowest = -0.95 * self.values["V0"] / self.values["A"]
        return gaussian_expectation(lambda d, v: self.force(np.maximum(d, lowest), v), sigma_d, sigma_v)


register_law(AirSpring, AirSpringPhysics)
