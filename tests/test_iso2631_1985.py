"""ISO 2631 (1985) FDP boundaries: thesis Table III.1, the standard's durations, exposure time."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from symride.criteria import iso2631_1985 as iso
from symride.criteria.bands import BAND_WIDTH_FACTOR, third_octave_bands

CENTRES = third_octave_bands(1, 80)["nominal"]


#: Table III.1 misprint: horizontal 4 h, segment 2, PSD intercept printed -0.8533; 2 b - log 0.23 = -0.8633
MISPRINT = ("horizontal", 4.0, 1)


@pytest.mark.parametrize("axis, hours", sorted(iso.TABLE_III_1), ids=lambda x: str(x))
def test_table_iii_1_rms_and_psd_forms_agree(axis, hours):
    """The PSD-equivalent columns are (2m - 1, 2b - log 0.23) of the rms columns (eq. III.6),
    except one misprinted intercept; the PSD boundary follows the rms column."""
    for k, (lo, hi, m, b, ps, pi) in enumerate(iso.TABLE_III_1[(axis, hours)]):
        assert ps == pytest.approx(2 * m - 1)
        f = np.geomspace(lo, hi, 5)
        if (axis, hours, k) == MISPRINT:
            assert pi - (2 * b - math.log10(0.23)) == pytest.approx(0.01, abs=1e-4)
            assert_allclose(iso.boundary_psd(axis, hours, f), 10 ** (ps * np.log10(f) + pi - 0.01), rtol=5e-3)
            continue
        assert pi == pytest.approx(2 * b - math.log10(0.23), abs=6e-4)
        assert_allclose(iso.boundary_psd(axis, hours, f), 10 ** (ps * np.log10(f) + pi), rtol=5e-3)


@pytest.mark.parametrize("axis, hours", sorted(iso.TABLE_III_1), ids=lambda x: str(x))
def test_table_iii_1_matches_the_boundary_shape_and_flat_levels(axis, hours):
    """Table III.1's segments are the standard's shape through the cited flat level."""
    shape_through_flat = iso.flat_level(axis, hours) / iso.old_weighting(axis, CENTRES)
    assert_allclose(iso.boundary_rms(axis, hours, CENTRES), shape_through_flat, rtol=2e-3)


@pytest.mark.parametrize(
    "hours, vertical, horizontal",
    [
        (24, 0.14, 0.10),
        (16, 0.212, 0.15),
        (2.5, 0.71, 0.50),
        (25 / 60, 1.8, 1.25),
        (16 / 60, 2.12, 1.5),
        (1 / 60, 2.8, 2.0),
    ],
    ids=["24h", "16h", "2.5h", "25min", "16min", "1min"],
)
def test_other_durations_use_the_cited_flat_levels(hours, vertical, horizontal):
    assert iso.boundary_rms("vertical", hours, [5.0])[0] == pytest.approx(vertical)
    assert iso.boundary_rms("horizontal", hours, [1.5])[0] == pytest.approx(horizontal)
    assert iso.boundary_rms("vertical", hours, [16.0])[0] == pytest.approx(2 * vertical)
    assert iso.boundary_rms("horizontal", hours, [8.0])[0] == pytest.approx(4 * horizontal)
    assert iso.boundary_rms("vertical", hours, [1.0])[0] == pytest.approx(2 * vertical)


def test_interpolation_is_log_linear_and_monotone():
    h = np.geomspace(1 / 60, 24, 200)
    levels = np.array([iso.flat_level("vertical", x) for x in h])
    assert np.all(np.diff(levels) < 0)
    # halfway in log time between 4 h and 8 h: the geometric mean of the levels
    assert iso.flat_level("vertical", math.sqrt(32)) == pytest.approx(math.sqrt(0.53 * 0.315), rel=1e-12)


def test_exposure_limit_and_reduced_comfort():
    fdp = iso.boundary_rms("vertical", 8.0, CENTRES)
    assert_allclose(iso.boundary_rms("vertical", 8.0, CENTRES, "exposure"), 2 * fdp)
    assert_allclose(iso.boundary_rms("vertical", 8.0, CENTRES, "comfort"), fdp / 3.15)


def test_psd_equivalent_and_band_width():
    assert BAND_WIDTH_FACTOR == pytest.approx(0.2308, abs=1e-4)
    assert iso.boundary_psd("horizontal", 1.0, [1.0])[0] == pytest.approx(0.85**2 / 0.23, rel=1e-3)


def test_band_rms_of_a_flat_spectrum():
    f = np.linspace(0.5, 100, 20001)
    centres, rms = iso.band_rms(f, np.full(f.size, 2.0))
    exact = third_octave_bands(1, 80)["exact"]
    assert_allclose(rms, np.sqrt(2.0 * BAND_WIDTH_FACTOR * exact), rtol=1e-6)
    _, partial = iso.band_rms(np.linspace(2.0, 10, 100), np.ones(100))
    assert np.isnan(partial[0]) and np.isfinite(partial[5])


@pytest.mark.parametrize("hours", [0.5, 1.0, 2.5, 4.0, 8.0, 16.0], ids=lambda h: f"{h}h")
def test_allowable_exposure_inverts_the_boundary(hours):
    """A spectrum whose worst band sits exactly on the T-hour boundary is allowed T hours."""
    band = iso.boundary_rms("vertical", hours, CENTRES) * 0.5
    band[7] = iso.boundary_rms("vertical", hours, CENTRES)[7]  # 5 Hz band on the boundary
    result = iso.allowable_exposure(CENTRES, band, "vertical")
    assert result.status == "within" and result.limiting_band_hz == 5.0
    # Table III.1 (used at 1, 4, 8 h) rounds the flat levels to 4 decimals of log10
    assert result.hours == pytest.approx(hours, rel=2e-3)


def test_allowable_exposure_extremes():
    assert iso.allowable_exposure(CENTRES, np.full(20, 10.0), "horizontal").status == "exceeds_1min_boundary"
    below = iso.allowable_exposure(CENTRES, np.full(20, 1e-3), "horizontal")
    assert below.status == "below_24h_boundary" and below.hours == math.inf


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: iso.flat_level("sideways", 4), "valid: vertical, horizontal"),
        (lambda: iso.flat_level("vertical", 0), "positive number of hours"),
        (lambda: iso.flat_level("vertical", -2), "positive number of hours"),
        (lambda: iso.flat_level("vertical", 30), "outside ISO 2631"),
        (lambda: iso.flat_level("vertical", 4, "pain"), "valid: fdp, exposure, comfort"),
        (lambda: iso.boundary_rms("vertical", 4, [0.5]), "1 to 80 Hz"),
        (lambda: iso.allowable_exposure(CENTRES, np.full(20, np.nan), "vertical"), "no one-third-octave band"),
    ],
    ids=["axis", "zero-hours", "negative-hours", "too-long", "boundary", "frequency", "no-band"],
)
def test_bad_input(call, message):
    with pytest.raises(iso.CriterionError, match=message):
        call()
