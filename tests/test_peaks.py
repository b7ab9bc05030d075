"""The maximum of a response over a band (symride.analysis.peaks) against closed forms."""

import math

import numpy as np
import pytest

from symride.analysis.peaks import NEAR_UNDAMPED, band_maximum


def _h2(fn, zeta):
    """|H|^2 of a 1-DOF base-excited oscillator (absolute acceleration over base acceleration)."""
    def h2(f):
        r = np.asarray(f) / fn
        return (1 + (2 * zeta * r) ** 2) / ((1 - r**2) ** 2 + (2 * zeta * r) ** 2)
    return h2


def _h2_peak(zeta):
    """The closed-form maximum of :func:`_h2`: at r^2 = (sqrt(1 + 8 zeta^2) - 1) / (4 zeta^2), written
    2 / (sqrt(1 + 8 zeta^2) + 1) so it does not cancel at small zeta."""
    r2 = 2 / (math.sqrt(1 + 8 * zeta**2) + 1)
    return r2, (1 + 4 * zeta**2 * r2) / ((1 - r2) ** 2 + 4 * zeta**2 * r2)


@pytest.mark.parametrize("zeta", [0.3, 0.05, 3e-3, 2e-4, 1e-6], ids=["0.3", "0.05", "3e-3", "2e-4", "1e-6"])
@pytest.mark.parametrize("n", [40, 240, 20000], ids=["40pts", "240pts", "20000pts"])
def test_transmissibility_peak_is_the_closed_form_on_any_grid(zeta, n):
    fn = 1.3
    h2 = _h2(fn, zeta)
    g = np.geomspace(0.1, 20.0, n)
    peak = band_maximum(h2, (0.1, 20.0), grid=g, values=h2(g), modes=[(fn, zeta)])
    r2, value = _h2_peak(zeta)
    assert peak.value == pytest.approx(value, rel=1e-7)
    assert peak.frequency == pytest.approx(fn * math.sqrt(r2), rel=1e-5)  # a flat top: the value is what is sharp
    assert peak.sampled <= peak.value * (1 + 1e-12)
    assert peak.unbounded == (zeta < NEAR_UNDAMPED)
    assert ("near-undamped" in peak.warning) == (zeta < NEAR_UNDAMPED)


@pytest.mark.parametrize("zeta", [0.05, 1e-3], ids=["0.05", "1e-3"])
def test_without_a_grid_the_seeds_are_its_own(zeta):
    h2 = _h2(2.0, zeta)
    peak = band_maximum(h2, (0.5, 5.0), modes=[(2.0, zeta)])
    assert peak.value == pytest.approx(_h2_peak(zeta)[1], rel=1e-7)


@pytest.mark.parametrize("band, where", [((0.1, 1.0), 1.0), ((2.0, 10.0), 2.0)], ids=["rising-to-high-edge",
                                                                                     "falling-from-low-edge"])
def test_a_maximum_on_the_band_edge(band, where):
    h2 = _h2(1.5, 0.1)
    peak = band_maximum(h2, band, modes=[(1.5, 0.1)])
    assert peak.frequency == pytest.approx(where, rel=1e-9)
    assert peak.value == pytest.approx(float(h2(where)), rel=1e-12)


def test_two_modes_the_larger_peak_wins():
    a, b = _h2(1.0, 0.2), _h2(3.0, 0.01)
    resp = lambda f: a(f) + 0.01 * b(f)                       # noqa: E731
    g = np.geomspace(0.1, 10, 60)
    peak = band_maximum(resp, (0.1, 10), grid=g, values=resp(g), modes=[(1.0, 0.2), (3.0, 0.01)])
    fine = np.geomspace(2.9, 3.1, 400001)
    assert peak.value == pytest.approx(float(np.max(resp(fine))), rel=1e-6)
    assert peak.frequency == pytest.approx(float(fine[np.argmax(resp(fine))]), rel=1e-5)


def test_a_breakpoint_peak_of_the_input_is_found():
    resp = lambda f: np.exp(-np.abs(np.log(np.asarray(f) / 2.65)) * 40)   # noqa: E731  a kink at 2.65 Hz
    g = np.geomspace(0.1, 20, 50)
    assert band_maximum(resp, (0.1, 20), grid=g, values=resp(g), breakpoints=[2.65]).value == pytest.approx(1.0)
    assert band_maximum(resp, (0.1, 20), grid=g, values=resp(g)).value < 1.0          # without it: a sample


@pytest.mark.parametrize("band", [(0.0, 1.0), (2.0, 1.0), (1.0, math.inf)], ids=["zero-low", "reversed", "inf"])
def test_bad_band_refused(band):
    with pytest.raises(ValueError, match="band"):
        band_maximum(lambda f: f, band)
