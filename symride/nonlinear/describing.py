"""Equivalent linear coefficients of the nonlinear force laws (energy balance, describing functions).

For a harmonic relative motion ``d = U sin(w t)`` across an element:

* Coulomb friction ``F sgn(d')`` dissipates ``4 F U`` per cycle (thesis eq.
  4.11), the same as a viscous damper ``c = 4 F / (pi w U)`` (eq. 4.13);
* an orifice damper ``Cv |d'| d'`` dissipates ``(8/3) Cv w^2 U^3`` (eq. 4.12),
  ``c = 8 Cv w U / (3 pi)`` (eq. 4.14);
* elastic limit stops ``Ks (d - delta sgn d)`` beyond ``delta = travel/2``
  are replaced by the describing function of a dead zone (first harmonic of
  the force over U): ``k = Ks [1 - (2/pi)(asin(r) + r sqrt(1 - r^2))]`` with
  ``r = delta/U`` for ``U > delta``, and 0 otherwise.  This is chosen over
  the thesis' eq. 4.31 (stop force at the peak), which overstates the stop
  stiffness: the describing function keeps the first-harmonic force, the
  quantity the linearized model carries.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["coulomb_c_eq", "orifice_c_eq", "stop_k_eq", "coulomb_energy", "orifice_energy", "C_EQ_MAX"]

#: the equivalent damping of a locked friction link (rigid for practical purposes), N s/m
C_EQ_MAX = 1e9


def coulomb_c_eq(F, w, U):
    """``4 F / (pi w U)``, capped at :data:`C_EQ_MAX` (U -> 0 locks the link).

    Examples
    --------
    >>> round(float(coulomb_c_eq(10.0, 2.0, 0.01)), 6)
    636.619772
    """
    with np.errstate(divide="ignore"):
        return np.minimum(4.0 * F / (math.pi * w * np.maximum(U, 0.0)), C_EQ_MAX)


def orifice_c_eq(Cv, w, U):
    """``8 Cv w U / (3 pi)``."""
    return 8.0 * Cv * w * U / (3.0 * math.pi)


def stop_k_eq(Ks, travel, U):
    """Dead-zone describing function of limit stops with total free travel *travel*."""
    U = np.asarray(U, dtype=float)
    delta = travel / 2.0
    if not np.any(U > delta):  # inside the free travel everywhere: no stop contact
        return np.zeros(U.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(U > delta, delta / np.where(U > 0, U, 1.0), 1.0)
        k = Ks * (1.0 - (2.0 / math.pi) * (np.arcsin(r) + r * np.sqrt(np.maximum(1.0 - r * r, 0.0))))
    return np.where(U > delta, k, 0.0)


def coulomb_energy(F, U):
    """Energy dissipated per cycle by Coulomb friction, ``4 F U`` (eq. 4.11)."""
    return 4.0 * F * U


def orifice_energy(Cv, w, U):
    """Energy dissipated per cycle by an orifice damper, ``(8/3) Cv w^2 U^3`` (eq. 4.12)."""
    return 8.0 / 3.0 * Cv * w**2 * U**3
