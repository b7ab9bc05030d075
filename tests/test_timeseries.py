"""Sine series from spectra and Welch estimates back: Parseval and statistical agreement."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from symride.excitation.library import get_excitation
from symride.excitation.spectrum import PSD, ExcitationError
from symride.excitation.timeseries import (
    TimeHistory,
    half_power_spacing,
    rms_half_power_spacing,
    rms_spectrum,
    sine_series,
    welch,
)


@pytest.fixture(scope="module")
def silsoe():
    return get_excitation("silsoe_approx")


def test_series_mean_square_is_the_midpoint_integral(silsoe):
    s = sine_series(silsoe, f_min=0.1, f_max=20.0, df=0.05, seed=3)
    f = s.freqs_hz
    for a in silsoe.axes:
        assert s.mean_square()[a] == pytest.approx(float(np.sum(silsoe.at(f).auto[a]) * 0.05), rel=1e-12)
        assert s.mean_square()[a] == pytest.approx(silsoe.mean_square(a, 0.1, 20.0), rel=0.01)


def test_parseval_over_one_period(silsoe):
    """Over the series' period 2/df the sampled mean square equals sum A^2/2 exactly."""
    s = sine_series(silsoe, f_min=0.1, f_max=20.0, df=0.05, seed=4, axes=["z", "y"])
    fs = 128.0
    t = np.arange(int(fs * 2 / 0.05)) / fs
    x = s.evaluate(t)
    for a in ("z", "y"):
        assert np.mean(x[a] ** 2) == pytest.approx(s.mean_square()[a], rel=1e-10)


def test_seeded_and_reproducible(silsoe):
    a = sine_series(silsoe, seed=7, axes=["z"]).evaluate(np.linspace(0, 5, 50))["z"]
    b = sine_series(silsoe, seed=7, axes=["z"]).evaluate(np.linspace(0, 5, 50))["z"]
    c = sine_series(silsoe, seed=8, axes=["z"]).evaluate(np.linspace(0, 5, 50))["z"]
    assert_allclose(a, b, rtol=0, atol=0)
    assert not np.allclose(a, c)


def test_integration_of_the_series_is_exact():
    p = PSD([1.0, 3.0], {"z": [1.0, 1.0]}, {"z": "(m/s^2)^2/Hz"})
    s = sine_series(p, n_sines=3, seed=1)
    t = np.linspace(0, 2, 4001)
    acc, vel, disp = (s.evaluate(t, k)["z"] for k in (0, -1, -2))
    assert_allclose(np.gradient(vel, t), acc, atol=0.02 * np.abs(acc).max())
    assert_allclose(np.gradient(disp, t), vel, atol=0.02 * np.abs(vel).max())


@pytest.fixture(scope="module")
def record(silsoe):
    """10 min at 256 Hz of the z and y axes."""
    s = sine_series(silsoe, f_min=0.1, f_max=20.0, df=0.01, seed=11, axes=["z", "y"])
    return s.sample(256.0, 600.0)


def test_fft_sampling_equals_the_direct_sum(silsoe):
    s = sine_series(silsoe, f_min=0.1, f_max=20.0, df=0.05, seed=5, axes=["z", "phi"])
    fast = s.sample(64.0, 90.0)  # 2.25 periods of 40 s, tiled
    t = np.arange(int(64 * 90)) / 64
    slow = s.evaluate(t)
    for a in ("z", "phi"):
        assert_allclose(fast.signals[a], slow[a], atol=1e-9 * np.abs(slow[a]).max())
    vel = s.sample(64.0, 10.0, derivative=-1)
    assert vel.quantity == "velocity"
    assert_allclose(vel.signals["z"], s.evaluate(t[:640], -1)["z"], atol=1e-9)


def test_parseval_for_the_periodogram(record):
    """Rectangular window, one segment: the integral of the estimate is the record's variance."""
    est = welch(record, nperseg=record.signals["z"].size, window="boxcar")
    for a in ("z", "y"):
        assert np.sum(est.auto[a]) * (est.freqs_hz[1] - est.freqs_hz[0]) == pytest.approx(
            np.var(record.signals[a]), rel=1e-9
        )


@pytest.mark.parametrize(
    "axis, lo, hi", [("z", 2.0, 3.2), ("y", 0.8, 1.4), ("z", 0.1, 20.0)], ids=["z-peak", "y-peak", "z-all"]
)
def test_welch_reproduces_the_target_within_its_statistical_tolerance(silsoe, record, axis, lo, hi):
    """Hann, 20 s segments (59 averages): a band of width B over T = 600 s is estimated to about
    1/sqrt(B T); three times that is the tolerance."""
    est = welch(record, nperseg=int(20 * record.fs))
    tol = 3 / math.sqrt((hi - lo) * record.duration)
    assert est.mean_square(axis, lo, hi) == pytest.approx(silsoe.mean_square(axis, lo, hi), rel=tol)


def test_coherent_axes_reproduce_their_cross_spectrum():
    f = np.linspace(0.5, 5, 50)
    S = 1.0
    p = PSD(
        f,
        {"z": np.full(50, S), "x": np.full(50, S)},
        {"z": "(m/s^2)^2/Hz", "x": "(m/s^2)^2/Hz"},
        cross={("z", "x"): np.full(50, 0.8 * np.exp(0.5j))},
    )
    s = sine_series(p, f_min=0.5, f_max=5.0, df=0.005, seed=2)
    est = welch(s.sample(64.0, 400.0), nperseg=640)
    band = (est.freqs_hz > 1.0) & (est.freqs_hz < 4.5)
    cross = est.cross[("z", "x")][band].mean()
    assert abs(cross) == pytest.approx(0.8, rel=0.05)
    assert np.angle(cross) == pytest.approx(0.5, abs=0.05)


def test_half_power_spacing_and_bad_input(silsoe):
    assert half_power_spacing(2.0, 0.1) == pytest.approx(0.2)
    with pytest.raises(ExcitationError):
        half_power_spacing(0.0, 0.1)
    with pytest.raises(ExcitationError, match="no axes"):
        sine_series(silsoe, axes=["w"])
    with pytest.raises(ExcitationError, match="df must be > 0"):
        sine_series(silsoe, df=-1.0)
    with pytest.raises(ExcitationError, match="nperseg"):
        welch(TimeHistory(10.0, {"z": np.zeros(100)}), nperseg=1000)
    assert math.isfinite(sine_series(silsoe, n_sines=10).freqs_hz.sum())


# ---------------------------------------------------------------- App. IV's spacing rule on the rms spectrum
R6 = 2 ** (1 / 6)


def _boxes(f, *boxes):
    return sum(((f >= lo) & (f <= hi)).astype(float) * h for lo, hi, h in boxes)


def _hand_narrow_box(lo, hi):
    """A box PSD (1 on lo-hi, hi / lo > 2^(1/3)): the band mean square peaks at f = hi / r with
    hi (1 - 1/r^2); it falls to half on the right where hi - f / r = half, on the left where the band
    straddles lo (f r - lo = half) when half <= lo (r^2 - 1), else inside it (f (r - 1/r) = half)."""
    half = hi * (1 - R6**-2) / 2
    f2 = R6 * (hi - half)
    f1 = (lo + half) / R6 if half <= lo * (R6**2 - 1) else half / (R6 - 1 / R6)
    return (f2 - f1) / 2


def _hand_short_box(lo, hi):
    """A box shorter than a band (hi / lo < 2^(1/3)): a plateau of (hi - lo); half of it where the band
    holds half the box: f r - lo = (hi - lo) / 2 and hi - f / r = (hi - lo) / 2."""
    half = (hi - lo) / 2
    return (R6 * (hi - half) - (lo + half) / R6) / 2


SPACING_CASES = [
    ("box-2-3", [(2.0, 3.0, 1.0)], _hand_narrow_box(2.0, 3.0)),
    ("box-1-4", [(1.0, 4.0, 1.0)], _hand_narrow_box(1.0, 4.0)),
    ("box-1-4-scaled", [(1.0, 4.0, 7.5)], _hand_narrow_box(1.0, 4.0)),
    ("short-box-6-7", [(6.0, 7.0, 1.0)], _hand_short_box(6.0, 7.0)),
    (
        "two-boxes-narrowest-wins",
        [(2.0, 3.0, 1.0), (6.0, 7.0, 1.0)],
        min(_hand_narrow_box(2.0, 3.0), _hand_short_box(6.0, 7.0)),
    ),
]


@pytest.mark.parametrize("boxes,expected", [(b, x) for _, b, x in SPACING_CASES], ids=[c[0] for c in SPACING_CASES])
def test_rms_half_power_spacing_matches_a_hand_computation(boxes, expected):
    f = np.linspace(0.3, 12.0, 400001)
    assert rms_half_power_spacing(f, _boxes(f, *boxes)) == pytest.approx(expected, rel=2e-4)


def test_hand_values_are_what_the_docstring_says():
    assert _hand_narrow_box(2.0, 3.0) == pytest.approx(0.4812, abs=1e-4)
    assert _hand_short_box(6.0, 7.0) == pytest.approx(0.7526, abs=1e-4)  # (6.5 r - 6.5 / r) / 2


def test_rms_spectrum_is_the_band_integral():
    f = np.linspace(0.5, 10.0, 20001)
    fc, a2 = rms_spectrum(f, 3.0 * np.ones_like(f))  # white: 3 (r - 1/r) fc
    assert_allclose(a2, 3.0 * (R6 - 1 / R6) * fc, rtol=1e-6)


@pytest.mark.parametrize("n", [2000, 8000], ids=["2000-samples", "8000-samples"])
def test_spacing_of_a_smooth_spectrum_does_not_depend_on_the_samples(n):
    psd = get_excitation("silsoe_approx")
    ref_f = np.geomspace(0.2, 20.0, 32000)
    ref = rms_half_power_spacing(ref_f, psd.at(ref_f).auto["z"])
    f = np.geomspace(0.2, 20.0, n)
    assert rms_half_power_spacing(f, psd.at(f).auto["z"]) == pytest.approx(ref, rel=2e-3)


BAD_SPACING = [
    ("no-peak-white", np.linspace(1, 10, 500), lambda f: np.ones_like(f), "no peak with both half-power points"),
    ("no-peak-rising", np.linspace(1, 10, 500), lambda f: f**3, "no peak with both half-power points"),
    ("peak-beyond-range", np.linspace(1, 10, 500), lambda f: np.exp(-((f - 11.0) ** 2)), "no peak with both"),
    ("negative-density", np.linspace(1, 10, 500), lambda f: np.sin(f), "finite and >= 0"),
    ("nan-density", np.linspace(1, 10, 500), lambda f: np.where(f > 5, np.nan, 1.0), "finite and >= 0"),
    ("decreasing-frequencies", np.linspace(10, 1, 500), lambda f: np.ones_like(f), "increasing"),
    ("too-narrow", np.linspace(1, 1.2, 50), lambda f: np.ones_like(f), "too narrow for third-octave"),
    ("two-samples", np.array([1.0, 2.0]), lambda f: np.ones_like(f), "at least 3 frequencies"),
]


@pytest.mark.parametrize(
    "f,density,expected", [(f, d, x) for _, f, d, x in BAD_SPACING], ids=[b[0] for b in BAD_SPACING]
)
def test_rms_half_power_spacing_refuses_what_has_no_spacing(f, density, expected):
    with pytest.raises(ExcitationError, match=expected):
        rms_half_power_spacing(f, density(f))
