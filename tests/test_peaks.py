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


@pytest.mark.parametrize(
    "band, where", [((0.1, 1.0), 1.0), ((2.0, 10.0), 2.0)], ids=["rising-to-high-edge", "falling-from-low-edge"]
)
def test_a_maximum_on_the_band_edge(band, where):
    h2 = _h2(1.5, 0.1)
    peak = band_maximum(h2, band, modes=[(1.5, 0.1)])
    assert peak.frequency == pytest.approx(where, rel=1e-9)
    assert peak.value == pytest.approx(float(h2(where)), rel=1e-12)


def test_two_modes_the_larger_peak_wins():
    a, b = _h2(1.0, 0.2), _h2(3.0, 0.01)
    resp = lambda f: a(f) + 0.01 * b(f)  # noqa: E731
    g = np.geomspace(0.1, 10, 60)
    peak = band_maximum(resp, (0.1, 10), grid=g, values=resp(g), modes=[(1.0, 0.2), (3.0, 0.01)])
    fine = np.geomspace(2.9, 3.1, 400001)
    assert peak.value == pytest.approx(float(np.max(resp(fine))), rel=1e-6)
    assert peak.frequency == pytest.approx(float(fine[np.argmax(resp(fine))]), rel=1e-5)


def test_a_breakpoint_peak_of_the_input_is_found():
    resp = lambda f: np.exp(-np.abs(np.log(np.asarray(f) / 2.65)) * 40)  # noqa: E731  a kink at 2.65 Hz
    g = np.geomspace(0.1, 20, 50)
    assert band_maximum(resp, (0.1, 20), grid=g, values=resp(g), breakpoints=[2.65]).value == pytest.approx(1.0)
    assert band_maximum(resp, (0.1, 20), grid=g, values=resp(g)).value < 1.0  # without it: a sample


@pytest.mark.parametrize("band", [(0.0, 1.0), (2.0, 1.0), (1.0, math.inf)], ids=["zero-low", "reversed", "inf"])
def test_bad_band_refused(band):
    with pytest.raises(ValueError, match="band"):
        band_maximum(lambda f: f, band)


@pytest.mark.parametrize("seed", range(24), ids=[f"seed{s}" for s in range(24)])
def test_a_peak_anywhere_on_any_grid_is_found_to_its_closed_form(seed):
    """A Lorentzian in log frequency, ``1 / (log(f / f0)^2 + w^2)`` (maximum 1 / w^2 at f0), at a random
    place, of a random width, on a random grid, seeded with a slightly wrong mode: every bracket the
    refinement makes must keep the maximum (a seed and a trial point that round apart once made a
    bracket that excluded it: the value came out 1e-6 low)."""
    rng = np.random.default_rng(seed)
    f0, w = float(np.exp(rng.uniform(np.log(0.3), np.log(15.0)))), float(np.exp(rng.uniform(np.log(1e-4), np.log(0.3))))
    lorentz = lambda f: 1.0 / (np.log(np.asarray(f) / f0) ** 2 + w * w)  # noqa: E731
    g = np.sort(np.exp(rng.uniform(np.log(0.1), np.log(20.0), int(rng.integers(15, 400)))))
    mode = (f0 * (1 + rng.uniform(-0.5, 0.5) * w), w)
    peak = band_maximum(lorentz, (0.1, 20.0), grid=g, values=lorentz(g), modes=[mode])
    assert peak.value == pytest.approx(1 / w**2, rel=1e-9)
    assert peak.frequency == pytest.approx(f0, rel=max(1e-5 * w, 1e-9) * 10)


@pytest.mark.parametrize("fraction", [4 / 9, 5 / 9, 1 / 9, 8 / 9], ids=["4/9", "5/9", "1/9", "8/9"])
def test_a_seed_where_the_refinement_also_samples_is_not_its_own_neighbour(fraction):
    """A seed at j / 9 of its bracket, where the refinement's first round samples too (rounding apart): the
    maximum, just beside it, must stay in the bracket."""
    a, b = math.log(0.5), math.log(2.0)
    x_seed = a + (b - a) * fraction
    x0 = x_seed + 0.04 * (b - a) / 9  # the peak, between the seed and the next trial point
    w = 0.02
    lorentz = lambda f: 1.0 / ((np.log(np.asarray(f)) - x0) ** 2 + w * w)  # noqa: E731
    g = np.exp(np.array([a - 0.5, a, x_seed, b, b + 0.5]))
    peak = band_maximum(lorentz, (float(g[0]), float(g[-1])), grid=g, values=lorentz(g))
    assert peak.value == pytest.approx(1 / w**2, rel=1e-10)
