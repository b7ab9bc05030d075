"""Den Hartog's exact steady state of a friction isolator under harmonic base acceleration.

J. P. Den Hartog (1931), *Forced vibrations with combined Coulomb and
viscous friction*, Trans. ASME APM-53-9, solved the steady state of a mass
on a spring with Coulomb friction ``F`` and viscous damping ``c`` exactly
for continuous ("non-stop") motion: the motion is piecewise linear between
the velocity reversals, and the periodic, half-period antisymmetric solution
follows from the transition matrix of one half-period.  He also gave the
boundary beyond which the mass sticks at the reversals.

Here the mass ``m`` sits on the spring ``k``, damper ``c`` and friction
``F`` over a base moving with acceleration ``A sin(w t)``.  In the relative
coordinate ``u`` (the link's deflection)

    m u'' + c u' + k u + F sgn(u') = -m A sin(w t),

which is Den Hartog's force-excited problem with force amplitude ``P0 = m A``.
Three regimes, decided exactly:

* ``locked``: ``m A <= F``.  Friction holds the link for the whole cycle
  (the force it must supply, ``m A sin(w t)``, never exceeds ``F``); the
  mass moves with the base and the transmissibility is 1 (thesis eq. 4.29).
* ``sliding``: continuous motion.  With ``z = (u, u')`` and ``E = exp(A_s T/2)``
  the transition matrix of the half period ``T/2`` of ``u' > 0``, the
  periodic solution starts from ``z0 = h + (E + I)^-1 (E - I) z_F``, where
  ``h`` is the harmonic particular solution at the reversal and
  ``z_F = (-F/k, 0)`` the friction's static offset; ``u'(0) = 0`` fixes the
  phase of the reversal.  The solution is accepted when ``u' >= 0`` over the
  whole half period, checked on a fine grid (the exact boundary of
  continuous motion).
* ``stick_slip``: ``m A > F`` but no continuous motion exists: the mass
  sticks for part of each cycle.  Den Hartog gives no closed form for this
  regime; its transmissibility is left as NaN (integrate it with
  :class:`~symride.nonlinear.simulate.Simulator`).

The absolute acceleration of the mass is ``-(c u' + k u + F sgn u')/m``; the
result gives its peak and first-harmonic amplitude over ``A``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from ..errors import SymrideError

__all__ = ["ExactFrictionResponse", "den_hartog", "ExactSolutionError"]

#: samples per half period used to check continuous motion and to take the peak and first harmonic
_SAMPLES = 4000


class ExactSolutionError(SymrideError, ValueError):
    """Invalid parameters for the exact solution (non-positive mass or stiffness, negative friction...)."""


@dataclass(frozen=True)
class ExactFrictionResponse:
    """Steady state of the friction isolator at one frequency.

    Attributes
    ----------
    freq_hz, amplitude : excitation frequency (Hz) and base acceleration amplitude (m/s^2)
    regime : ``"locked"``, ``"sliding"`` or ``"stick_slip"``
    U : relative (link deflection) amplitude, m (0 when locked, NaN for stick-slip)
    transmissibility : peak absolute acceleration of the mass over ``amplitude``
    first_harmonic : first-harmonic amplitude of that acceleration over ``amplitude``
    """

    freq_hz: float
    amplitude: float
    regime: str
    U: float
    transmissibility: float
    first_harmonic: float


def _check(m, k, c, F, A, f):
    problems = []
    for name, value, ok in (
        ("m", m, m > 0),
        ("k", k, k > 0),
        ("c", c, c >= 0),
        ("F", F, F >= 0),
        ("A", A, A > 0),
        ("freq_hz", f, f > 0),
    ):
        if not (math.isfinite(value) and ok):
            problems.append(f"{name} = {value!r} out of range (m, k, A, freq_hz > 0; c, F >= 0)")
    if problems:
        raise ExactSolutionError(problems)


def den_hartog(m: float, k: float, c: float, F: float, A: float, freq_hz: float) -> ExactFrictionResponse:
    """Exact steady state of a mass on spring, damper and Coulomb friction under base acceleration.

    Parameters
    ----------
    m, k, c, F : mass (kg), stiffness (N/m), viscous damping (N s/m), friction force (N)
    A : base acceleration amplitude, m/s^2
    freq_hz : excitation frequency, Hz

    Examples
    --------
    Without friction it is the linear transmissibility:

    >>> r = den_hartog(100.0, 4e4, 400.0, 0.0, 1.0, 2.0)
    >>> w = 2 * math.pi * 2.0
    >>> abs(r.first_harmonic - abs((4e4 + 400j * w) / (4e4 - 100 * w**2 + 400j * w))) < 1e-6
    True
    >>> den_hartog(100.0, 4e4, 0.0, 150.0, 1.0, 2.0).regime
    'locked'
    """
    m, k, c, F, A, f = (float(x) for x in (m, k, c, F, A, freq_hz))
    _check(m, k, c, F, A, f)
    if m * A <= F:
        return ExactFrictionResponse(f, A, "locked", 0.0, 1.0, 1.0)
    w = 2 * math.pi * f
    half = math.pi / w
    P0 = m * A
    X = P0 / math.hypot(k - m * w * w, c * w)
    As = np.array([[0.0, 1.0], [-k / m, -c / m]])
    E = la.expm(As * half)
    zF = np.array([-F / k, 0.0])
    g = np.linalg.solve(E + np.eye(2), (E - np.eye(2)) @ zF)
    cos_ = -g[1] / (X * w)
    if abs(cos_) > 1.0:
        return ExactFrictionResponse(f, A, "stick_slip", math.nan, math.nan, math.nan)
    t = np.linspace(0.0, half, _SAMPLES + 1)
    for sin_ in (-math.sqrt(1.0 - cos_ * cos_), math.sqrt(1.0 - cos_ * cos_)):
        U0 = -(X * sin_ + g[0])
        if not U0 > 0:
            continue
        psi = math.atan2(sin_, cos_)  # phi - theta: the reversal's phase
        h0 = np.array([X * sin_, X * w * cos_])
        z0 = np.array([-U0, 0.0])
        # z(t) = exp(As t) (z0 - h0 - zF) + h(t) + zF, evaluated through the eigen-decomposition of As
        lam, V = np.linalg.eig(As)
        coef = np.linalg.solve(V, (z0 - h0 - zF).astype(complex))
        trans = (V[None, :, :] * np.exp(np.outer(t, lam))[:, None, :]) @ coef
        u = trans[:, 0].real + X * np.sin(w * t + psi) + zF[0]
        v = trans[:, 1].real + X * w * np.cos(w * t + psi)
        if np.min(v[1:-1]) < -1e-9 * X * w:
            continue  # the velocity reverses early: the mass sticks
        acc = -(c * v + k * u + F) / m  # absolute acceleration of the mass, u' > 0
        # first harmonic of the half-period antisymmetric signal: (4/T) int_0^{T/2} acc e^{-i w t} dt
        fh = abs(2.0 / half * np.trapezoid(acc * np.exp(-1j * w * t), t))
        return ExactFrictionResponse(f, A, "sliding", float(U0), float(np.max(np.abs(acc))) / A, float(fh) / A)
    return ExactFrictionResponse(f, A, "stick_slip", math.nan, math.nan, math.nan)
