"""A cubic (Duffing) spring ``f = k d + k3 d^3``, added to the law table in this one module.

Hardening for ``k3 > 0``, softening for ``k3 < 0`` (a softening spring's
force has a maximum at ``d^2 = k / (3 |k3|)``: beyond it the law is not a
spring any more, and the numbers are only as good as the model).

* Harmonic (describing function, exact for the cubic): ``k_eq = k + (3/4) k3 U^2``,
  ``c_eq = 0``: the first harmonic of ``k3 U^3 sin^3`` is ``(3/4) k3 U^3``.
  The harmonic balance of a mass on it is Duffing's backbone
  ``w^2 = (k + (3/4) k3 U^2) / m``.
* Gaussian: ``k_eq = E[f d] / sigma_d^2 = k + 3 k3 sigma_d^2`` (``E[d^4] = 3 sigma^4``).
* Compiled force: generated from the symbolic force (smooth).

Model file: ``cubic = { k = "K1", k3 = "K3" }`` in a ``[[links]]`` entry, ``k3`` of
quantity ``cubic_stiffness`` (N/m^3; ``rotational_cubic_stiffness``, N m/rad^3, on a
rotational link).
"""

from __future__ import annotations

import numpy as np

from ..symbolic.laws import ForceLaw
from .physics import GeneratedPhysics
from .table import register_law

__all__ = ["CubicSpring", "CubicPhysics"]


class CubicSpring(ForceLaw):
    """Cubic (Duffing) spring ``f = k d + k3 d^3``.

    Examples
    --------
    >>> import sympy as sp
    >>> d, v = sp.symbols("d v")
    >>> CubicSpring(k=2, k3=5).force(d, v)
    5*d**3 + 2*d
    """

    kind = "cubic"
    coefficients = {"k": ("stiffness", "rotational_stiffness"), "k3": ("cubic_stiffness", "rotational_cubic_stiffness")}

    def force(self, d, v):
        return self.k * d + self.k3 * d**3


class CubicPhysics(GeneratedPhysics):
    """The closed forms of the cubic spring (module notes); its compiled force is generated."""

    def harmonic(self, w, U):
        U = np.asarray(U, dtype=float) + 0.0 * np.asarray(w, dtype=float)
        return np.zeros(U.shape), self.values["k"] + 0.75 * self.values["k3"] * U**2

    def gaussian(self, sigma_d, sigma_v):
        return 0.0, self.values["k"] + 3.0 * self.values["k3"] * sigma_d**2

    @property
    def stiffness_scale(self):
        return abs(self.values["k"])

    @property
    def stiffness_bound(self):
        return abs(self.values["k"])


register_law(CubicSpring, CubicPhysics)
