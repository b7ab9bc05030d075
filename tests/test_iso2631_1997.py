"""ISO 2631-1:1997 weightings and evaluation values.

The tabulated weightings are ISO 2631-1:1997 Table 3 (Wk, Wd, Wf) and
Table 4 (Wc, We), values x 1000 at one-third-octave centres.  A public
transcription we compared with prints Wd(10 Hz) = 212, which breaks Wd's 2/f
fall above 2 Hz (253 at 8 Hz, 161 at 12.5 Hz); the standard's 202 is used.
"""

import math

import numpy as np
import pytest
import scipy.signal as sig
from numpy.testing import assert_allclose

from symride.criteria import iso2631_1997 as w97
from symride.criteria.iso2631_1985 import CriterionError

TABLES = {
    "Wk": {
        0.1: 31.2,
        0.125: 48.6,
        0.16: 79.0,
        0.2: 121,
        0.25: 182,
        0.315: 263,
        0.4: 352,
        0.5: 418,
        0.63: 459,
        0.8: 477,
        1.0: 482,
        1.25: 484,
        1.6: 494,
        2.0: 531,
        2.5: 631,
        3.15: 804,
        4.0: 967,
        5.0: 1039,
        6.3: 1054,
        8.0: 1036,
        10.0: 988,
        12.5: 902,
        16.0: 768,
        20.0: 636,
        25.0: 513,
        31.5: 405,
        40.0: 314,
        50.0: 246,
        63.0: 186,
        80.0: 132,
    },
    "Wd": {
        0.1: 62.4,
        0.125: 97.3,
        0.16: 158,
        0.2: 243,
        0.25: 365,
        0.315: 530,
        0.4: 713,
        0.5: 853,
        0.63: 944,
        0.8: 992,
        1.0: 1011,
        1.25: 1008,
        1.6: 968,
        2.0: 890,
        2.5: 776,
        3.15: 642,
        4.0: 512,
        5.0: 409,
        6.3: 323,
        8.0: 253,
        10.0: 202,
        12.5: 161,
        16.0: 125,
        20.0: 100,
        25.0: 80.0,
        31.5: 63.2,
        40.0: 49.4,
        50.0: 38.8,
        63.0: 29.5,
        80.0: 21.1,
    },
    "Wf": {
        0.02: 24.2,
        0.025: 37.7,
        0.0315: 59.7,
        0.04: 97.1,
        0.05: 157,
        0.063: 267,
        0.08: 461,
        0.1: 695,
        0.125: 895,
        0.16: 1006,
        0.2: 992,
        0.25: 854,
        0.315: 619,
        0.4: 384,
        0.5: 224,
        0.63: 116,
        0.8: 53.0,
        1.0: 23.5,
        1.25: 9.98,
        1.6: 3.77,
        2.0: 1.55,
        2.5: 0.64,
        3.15: 0.25,
        4.0: 0.097,
    },
    "Wc": {
        0.1: 62.4,
        0.125: 97.2,
        0.16: 158,
        0.2: 243,
        0.25: 364,
        0.315: 527,
        0.4: 708,
        0.5: 843,
        0.63: 929,
        0.8: 972,
        1.0: 991,
        1.25: 1000,
        1.6: 1007,
        2.0: 1012,
        2.5: 1017,
        3.15: 1022,
        4.0: 1024,
        5.0: 1013,
        6.3: 974,
        8.0: 891,
        10.0: 776,
        12.5: 647,
        16.0: 512,
        20.0: 409,
        25.0: 325,
        31.5: 256,
        40.0: 199,
        50.0: 156,
        63.0: 118,
        80.0: 84.4,
    },
    "We": {
        0.1: 62.5,
        0.125: 97.5,
        0.16: 159,
        0.2: 245,
        0.25: 368,
        0.315: 536,
        0.4: 723,
        0.5: 862,
        0.63: 939,
        0.8: 941,
        1.0: 880,
        1.25: 772,
        1.6: 632,
        2.0: 512,
        2.5: 409,
        3.15: 323,
        4.0: 253,
        5.0: 202,
        6.3: 160,
        8.0: 125,
        10.0: 100,
        12.5: 80.1,
        16.0: 62.5,
        20.0: 50.0,
        25.0: 39.9,
        31.5: 31.6,
        40.0: 24.7,
        50.0: 19.4,
        63.0: 14.8,
        80.0: 10.5,
    },
}


@pytest.mark.parametrize("name", list(TABLES))
def test_weightings_match_the_standards_tables_within_1_percent(name):
    f = np.array(list(TABLES[name]))
    expected = np.array(list(TABLES[name].values())) / 1000
    # tabulated values are rounded to 3 significant figures; the smallest Wf entries carry 2
    tol = np.maximum(0.01, 0.5 / np.array(list(TABLES[name].values())))
    assert np.all(np.abs(np.abs(w97.weighting_response(name, f)) / expected - 1) <= tol)


def test_wk_at_1_hz():
    assert abs(w97.weighting_response("Wk", [1.0])[0]) == pytest.approx(0.482, abs=5e-4)


@pytest.mark.parametrize("name", ["Wk", "Wd", "We", "Wc"])
def test_digital_filter_matches_analog_below_fs_over_20(name):
    fs = 512.0
    f = np.geomspace(0.2, fs / 20, 40)
    _, h = sig.sosfreqz(w97.digital_filter(name, fs), worN=f, fs=fs)
    assert_allclose(np.abs(h), np.abs(w97.weighting_response(name, f)), rtol=0.01)


@pytest.mark.parametrize("f0", [1.0, 4.0, 8.0], ids=lambda f: f"{f}Hz")
def test_weighted_rms_of_a_sine_in_time_and_frequency(f0):
    fs, T, A = 512.0, 60.0, 2.0
    t = np.arange(int(fs * T)) / fs
    x = A * np.sin(2 * np.pi * f0 * t)
    y = w97.weight_time_history("Wk", x, fs)[int(10 * fs) :]  # transient discarded
    expected = abs(w97.weighting_response("Wk", [f0])[0]) * A / math.sqrt(2)
    assert w97.rms(y) == pytest.approx(expected, rel=0.01)
    # the same from the PSD of the sine: a narrow band holding A^2/2
    f = np.linspace(f0 - 0.01, f0 + 0.01, 201)
    psd = np.full(f.size, A**2 / 2 / 0.02)
    assert w97.weighted_rms_from_psd("Wk", f, psd) == pytest.approx(expected, rel=1e-3)


def test_vdv_mtvv_crest_of_a_sine():
    fs, T, A = 256.0, 100.0, 1.5
    x = A * np.sin(2 * np.pi * 2.0 * np.arange(int(fs * T)) / fs)
    assert w97.vdv(x, fs) == pytest.approx((3 / 8 * A**4 * T) ** 0.25, rel=1e-3)
    assert w97.mtvv(x, fs) == pytest.approx(A / math.sqrt(2), rel=1e-3)
    assert w97.crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-3)
    assert w97.estimated_vdv(1.0, 16.0) == pytest.approx(2.8)


def test_mtvv_sees_a_shock():
    fs = 100.0
    x = np.zeros(6000)
    x[3000:3100] = 5.0  # 1 s at 5 m/s^2
    assert w97.mtvv(x, fs) == pytest.approx(5.0)
    assert w97.rms(x) == pytest.approx(5.0 / math.sqrt(60))


def test_vector_sum_and_health_zone():
    assert w97.vector_sum({"x": 0.3, "y": 0.4, "z": 0.5}) == pytest.approx(math.sqrt(0.42**2 + 0.56**2 + 0.5**2))
    lo, hi = w97.health_caution_zone(8.0)
    assert (lo, hi) == (0.43, 0.87)
    lo10, hi10 = w97.health_caution_zone(1 / 6)
    assert lo10 == pytest.approx(2.98, abs=0.01) and hi10 == pytest.approx(6.03, abs=0.01)
    assert [w97.health_assessment(a, 8.0) for a in (0.3, 0.6, 1.0)] == ["below", "within", "above"]


def test_seat_value_and_k_factor():
    assert w97.seat_value(0.5, 1.0) == 0.5
    f, a = 4.0, 1.0  # a harmonic: eq. 1.1-1.3 agree
    v_mm = a / (2 * math.pi * f) * 1000
    x_mm = a / (2 * math.pi * f) ** 2 * 1000
    ka = w97.k_factor(a, f)
    assert w97.k_factor(v_mm, f, "velocity") == pytest.approx(ka, rel=0.01)
    assert w97.k_factor(x_mm, f, "displacement") == pytest.approx(ka, rel=0.01)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: w97.weighting("Wz"), "valid: Wk, Wd, Wc, We, Wf"),
        (lambda: w97.digital_filter("Wk", 100.0), "too low"),
        (lambda: w97.health_caution_zone(0.0), "positive number of hours"),
        (lambda: w97.health_caution_zone(30.0), "10 min to 24 h"),
        (lambda: w97.vector_sum({"q": 1.0}), "valid: x, y, z"),
        (lambda: w97.seat_value(1.0, 0.0), "floor weighted rms"),
        (lambda: w97.k_factor(1.0, 1.0, "jerk"), "valid: acceleration"),
        (lambda: w97.mtvv(np.ones(10), 100.0), "shorter than"),
    ],
    ids=["weighting", "fs", "hours", "hours-long", "axis", "seat", "k-quantity", "mtvv-short"],
)
def test_bad_input(call, message):
    with pytest.raises(CriterionError, match=message):
        call()
