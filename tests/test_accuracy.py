"""Accuracy of symride's Dormand-Prince integrator against a closed form (issue 25, goal 4).

The bounce seat with its friction, shock absorber and stops set to zero is linear; under a harmonic base
acceleration, started on its steady state, its response is the steady state itself, in closed form from
the 2 x 2 dynamic stiffness written out by hand here.  Dormand-Prince 5(4) with error control per step
and its 4th-order dense output should then give an rms error of the seat acceleration proportional to
the tolerance (slope 1 in rtol), the steps growing as rtol^(-1/5) (error ~ steps^-5: the method's order).
"""

from __future__ import annotations

import numpy as np
import pytest

import symride
from symride.nonlinear.simulate import DormandPrince, Simulator

FS = 256.0
DURATION = 4.0
RTOLS = (1e-5, 1e-6, 1e-7, 1e-8)


@pytest.fixture(scope="module")
def linear_seat():
    num = symride.load("seat_bounce").numeric("optimal", Fz=0.0, Cz=0.0, Ksz=0.0)
    return num, Simulator(num)


def closed_form(values, freqs_hz, amplitudes, t):
    """(w, ca, y0, z1'') of the linear bounce seat driven by base accelerations sum A_k sin(w_k t): the steady
    state of M0 z1'' = -Kc (z1 - zs) - Cc (z1' - zs'), Ms zs'' = Kc (z1 - zs) + Cc (z1' - zs') - Kz (zs - z0)."""
    M0, Ms, Kc, Cc, Kz = (values[k] for k in ("M0", "Ms", "Kc", "Cc", "Kz"))
    w = 2 * np.pi * np.asarray(freqs_hz, dtype=float)
    ca = -1j * np.asarray(amplitudes, dtype=complex)  # a0 = Re ca e^{iwt} = A sin(w t)
    X = -ca / w**2  # base displacement phasor
    c = Kc + 1j * w * Cc
    z11, z12, z22 = c - w**2 * M0, -c, c + Kz - w**2 * Ms
    det = z11 * z22 - z12 * z12
    Q1, Q2 = -z12 * Kz * X / det, z11 * Kz * X / det
    E = np.exp(1j * np.outer(t, w))
    acc = (E * (-(w**2) * Q1)).sum(axis=1).real
    y0 = np.array([Q1.real.sum(), Q2.real.sum(), (1j * w * Q1).real.sum(), (1j * w * Q2).real.sum()])
    return w, ca[:, None], y0, acc


CASES = [
    pytest.param([1.42], [1.0], id="first-mode-1.42Hz"),
    pytest.param([10.4], [1.0], id="suspension-mass-mode-10.4Hz"),
    pytest.param([0.3], [2.0], id="slow-0.3Hz"),
    pytest.param([1.4, 7.0], [1.0, 0.5], id="two-tones"),
]


def _errors(linear_seat, freqs, amps):
    num, sim = linear_seat
    t = np.arange(int(DURATION * FS) + 1) / FS
    w, ca, y0, acc = closed_form(num.values, freqs, amps, t)
    errs, steps = [], []
    for rtol in RTOLS:
        r = sim.run(t, w, ca, y0, DormandPrince(rtol=rtol, atol=rtol * 1e-3))
        errs.append(np.sqrt(np.mean((r.qdd[:, 0] - acc) ** 2)) / np.sqrt(np.mean(acc**2)))
        steps.append(r.steps)
    return np.array(errs), np.array(steps)


@pytest.mark.parametrize("freqs, amps", CASES)
def test_dopri_error_proportional_to_rtol(linear_seat, freqs, amps):
    errs, steps = _errors(linear_seat, freqs, amps)
    slope_rtol = np.polyfit(np.log(RTOLS), np.log(errs), 1)[0]
    slope_steps = np.polyfit(np.log(steps), np.log(errs), 1)[0]
    assert 0.9 <= slope_rtol <= 1.1, (errs, slope_rtol)  # tolerance proportionality
    assert -5.6 <= slope_steps <= -4.4, (errs, steps, slope_steps)  # fifth order in the step
    # what docs/performance.md tells users: the rms error of a smooth response is within 2 rtol
    assert np.all(errs <= 2 * np.array(RTOLS)), errs


def test_closed_form_is_the_linear_models_frf(linear_seat):
    """The hand-written closed form agrees with symride's frequency response of the same linear model."""
    num, _ = linear_seat
    for fk, Hk in zip((0.3, 1.42, 7.0, 10.4), num.frequency_response([0.3, 1.42, 7.0, 10.4], ["z1"])[:, 0, 0]):
        t = np.array([0.0, 0.1, 0.25 / fk])
        w, ca, _, acc = closed_form(num.values, [fk], [1.0], t)
        want = (Hk * ca[0, 0] * np.exp(1j * w[0] * t)).real  # acceleration per unit base acceleration
        np.testing.assert_allclose(acc, want, rtol=0, atol=1e-12 * np.abs(Hk))
