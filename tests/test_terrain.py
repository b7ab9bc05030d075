"""Terrain to wheel inputs: ISO 8608 profiles, axle delay, isotropic track coherence, against closed forms."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import integrate

from symride.excitation.library import EXCITATIONS, get_excitation
from symride.excitation.spectrum import ExcitationError
from symride.excitation.terrain import (
    COHERENCE_MODELS,
    MAX_SPEED,
    MIN_SPEED,
    IsotropicCoherence,
    TerrainProfile,
    Wheel,
    check_speed,
    parse_terrain_text,
    read_terrain_file,
    wheel_inputs,
)
from symride.excitation.timeseries import sine_series, welch

L, B, V = 2.59, 1.7, 3.0
WHEELS = [Wheel("zfl", 0.0, -B / 2), Wheel("zfr", 0.0, B / 2), Wheel("zrl", -L, -B / 2), Wheel("zrr", -L, B / 2)]


def _isotropic_by_quadrature(n, sep, w):
    """rho(n, B) from the 2-D isotropic spectrum ~ kappa^-(w+1), integrated numerically (independent of kv)."""

    def g2(m):
        return (n * n + m * m) ** (-(w + 1) / 2)

    auto = integrate.quad(g2, 0, np.inf, limit=400)[0]
    if sep == 0:
        return 1.0
    cross = integrate.quad(g2, 0, np.inf, weight="cos", wvar=2 * math.pi * sep, limlst=200)[0]
    return cross / auto


@pytest.mark.parametrize("w", [1.5, 2.0, 2.5, 3.0], ids=lambda w: f"w{w}")
@pytest.mark.parametrize("n", [0.02, 0.1, 0.3, 1.0], ids=lambda n: f"n{n}")
def test_isotropic_coherence_equals_the_two_dimensional_spectrum(w, n):
    profile = TerrainProfile.iso8608("C", waviness=w)
    got = IsotropicCoherence().ratio(np.array([n]), B, profile)[0]
    assert_allclose(got, _isotropic_by_quadrature(n, B, w), rtol=2e-5, atol=1e-9)


def test_isotropic_coherence_limits():
    profile = TerrainProfile.iso8608("C")
    n = np.geomspace(1e-4, 10.0, 200)
    rho = IsotropicCoherence().ratio(n, B, profile)
    assert_allclose(rho[0], 1.0, atol=1e-3)  # long waves: both tracks alike
    assert rho[-1] < 1e-20 and np.all(np.diff(rho) < 1e-15)  # short waves: independent, monotonic
    x = 2 * math.pi * n * B
    from scipy.special import k1

    assert_allclose(rho, x * k1(x), rtol=1e-12)  # w = 2: x K1(x)
    assert_allclose(IsotropicCoherence().ratio(n, 0.0, profile), 1.0)


@pytest.mark.parametrize("name, expected", [("none", 0.0), ("full", 1.0)], ids=["none", "full"])
def test_simple_coherence_models(name, expected):
    rho = COHERENCE_MODELS[name]().ratio(np.array([0.1, 1.0]), B, TerrainProfile.iso8608("C"))
    assert_allclose(rho, expected)


def test_iso8608_profile_is_the_class_formula():
    p = TerrainProfile.iso8608("D")
    n = np.array([0.02, 0.1, 1.0, 2.5])
    assert_allclose(p.elevation(n), 1024e-6 * (n / 0.1) ** -2, rtol=1e-10)
    assert_allclose(p.elevation(np.array([0.005, 3.0])), 0.0)
    f = np.array([0.5, 2.0])
    assert_allclose(p.temporal(f, V), 1024e-6 * (f / V / 0.1) ** -2 / V, rtol=1e-10)


F = np.geomspace(0.1, 8.0, 60)
PSD_D = wheel_inputs(TerrainProfile.iso8608("D"), WHEELS, V, F, quantity="displacement")


@pytest.mark.parametrize(
    "a, b, dx, dy",
    [
        ("zfl", "zfr", 0.0, B),
        ("zfl", "zrl", L, 0.0),
        ("zfl", "zrr", L, B),
        ("zfr", "zrl", L, B),
        ("zfr", "zrr", L, 0.0),
        ("zrl", "zrr", 0.0, B),
    ],
    ids=lambda x: x if isinstance(x, str) else None,
)
def test_wheel_cross_spectra_are_delay_times_coherence(a, b, dx, dy):
    G = 1024e-6 * (F / V / 0.1) ** -2 / V
    x = 2 * math.pi * (F / V) * dy
    from scipy.special import k1

    rho = np.where(x > 0, x * k1(np.maximum(x, 1e-300)), 1.0)
    expected = rho * G * np.exp(2j * math.pi * F * dx / V)  # a ahead of b by dx
    assert_allclose(PSD_D.cross_spectrum(a, b), expected, rtol=1e-10)
    assert_allclose(PSD_D.cross_spectrum(b, a), np.conj(expected), rtol=1e-10)


def test_wheel_auto_spectra_and_acceleration():
    acc = wheel_inputs(TerrainProfile.iso8608("D"), WHEELS, V, F)
    for axis in ("zfl", "zfr", "zrl", "zrr"):
        assert_allclose(acc.auto[axis], PSD_D.auto[axis] * (2 * math.pi * F) ** 4, rtol=1e-12)
    S = acc.input_matrix(["zfl0", "zfr0", "zrl0", "zrr0"])
    assert_allclose(S, np.conj(np.swapaxes(S, 1, 2)), atol=0)
    eig = np.linalg.eigvalsh(S)
    assert np.all(eig >= -1e-9 * eig.max(axis=1, keepdims=True))
    # two independent tracks: rank 2 (each rear wheel is its front wheel delayed)
    assert np.all(eig[:, :2] <= 1e-9 * eig.max(axis=1, keepdims=True))


@pytest.mark.slow
def test_sine_series_reproduces_the_delay_and_the_spectra():
    df = 0.005
    harmonics = 0.3 + (np.arange(int(round(4.7 / df))) + 0.5) * df  # the series' own frequencies
    psd = wheel_inputs(TerrainProfile.iso8608("D"), WHEELS, V, harmonics, quantity="displacement")
    series = sine_series(psd, f_min=0.3, f_max=5.0, df=df, seed=7)
    t = np.arange(0, 200.0, 1 / 32)
    now = series.evaluate(t)
    earlier = series.evaluate(t - L / V)
    # a rear wheel sees exactly what its front wheel saw L/v earlier
    scale = np.std(now["zfl"])
    assert_allclose(now["zrl"], earlier["zfl"], atol=1e-6 * scale)
    assert_allclose(now["zrr"], earlier["zfr"], atol=1e-6 * scale)
    est = welch(series.sample(32.0, 200.0), nperseg=32 * 50)
    band = (est.freqs_hz > 0.5) & (est.freqs_hz < 4.5)
    fb = est.freqs_hz[band]
    ref = psd.at(fb)
    for axis in ("zfl", "zrr"):
        ratio = np.trapezoid(est.auto[axis][band], fb) / np.trapezoid(ref.auto[axis], fb)
        assert_allclose(ratio, 1.0, rtol=0.06)
    # left-right cross-spectrum (real, the isotropic coherence) and front-rear phase (the delay)
    # (one realisation: its error is a few per cent of the auto-spectrum, whatever the coherence)
    lr = np.trapezoid(est.cross_spectrum("zfl", "zfr")[band].real, fb)
    total = np.trapezoid(ref.auto["zfl"], fb)
    assert_allclose(lr, np.trapezoid(ref.cross_spectrum("zfl", "zfr").real, fb), atol=0.03 * total)
    assert lr > 0.1 * total
    fr = est.cross_spectrum("zfl", "zrl")[band]
    phase = np.angle(fr * np.exp(-2j * math.pi * fb * L / V))
    weights = np.abs(fr)
    assert abs(np.average(phase, weights=weights)) < 0.05


def test_excitation_source_defaults_and_options():
    src = EXCITATIONS["terrain_iso8608_c"]
    assert src.axes == ("zfl", "zfr", "zrl", "zrr")
    p = get_excitation("terrain_iso8608_c", F, speed=V, coherence="none", wheelbase=2.0)
    assert_allclose(p.cross_spectrum("zfl", "zfr"), 0.0)
    assert_allclose(
        np.angle(p.cross_spectrum("zfl", "zrl")[:5]), np.angle(np.exp(2j * math.pi * F[:5] * 2.0 / V)), atol=1e-12
    )


@pytest.mark.parametrize(
    "options, message",
    [
        ({"speed": 0.0}, "speed must be a finite number from 0.1 to 30 m/s"),
        ({"speed": 1e4}, "speed must be a finite number from 0.1 to 30 m/s"),
        ({"track": -1.0}, "track must be"),
        ({"coherence": "partial"}, "unknown coherence 'partial' (valid: isotropic, none, full)"),
    ],
    ids=["zero-speed", "huge-speed", "negative-track", "unknown-coherence"],
)
def test_bad_terrain_options(options, message):
    with pytest.raises(ExcitationError, match=message.replace("(", r"\(").replace(")", r"\)")):
        get_excitation("terrain_iso8608_c", F, **options)


def test_unknown_option_is_a_type_error():
    with pytest.raises(TypeError, match="takes options"):
        get_excitation("terrain_iso8608_c", F, sped=3.0)


GOOD_FILE = """# symride-terrain 1
# name: test field
# units: cycle/m, m^3
n, Gd
0.05, 4e-2
0.1, 1e-2
1.0, 1e-4
"""


def test_terrain_file_in_elevation_and_slope_units(tmp_path):
    path = tmp_path / "field.terrain"
    path.write_text(GOOD_FILE)
    p = read_terrain_file(path)
    assert p.name == "test field"
    assert_allclose(p.waviness, 2.0, rtol=1e-9)
    rows = [(0.05, 4e-2), (0.1, 1e-2), (1.0, 1e-4)]
    slope = "# units: cycle/m, 1/(cycle/m)\nn, Gs\n" + "".join(
        f"{n}, {gd * (2 * math.pi * n) ** 2!r}\n" for n, gd in rows
    )
    q = parse_terrain_text(slope)
    assert_allclose(q.elevation(np.array([0.1, 1.0])), [1e-2, 1e-4], rtol=1e-9)
    psd = get_excitation("terrain_iso8608_a", F, profile=str(path), speed=V)
    assert_allclose(
        psd.auto["zfl"][F / V <= 1.0], (p.temporal(F, V) * (2 * math.pi * F) ** 4)[F / V <= 1.0], rtol=1e-10
    )


@pytest.mark.parametrize(
    "text, message",
    [
        (GOOD_FILE.replace("m^3", "m^2"), "units:"),
        (GOOD_FILE.replace("n, Gd", "f, Gd"), ":4: the column line"),
        (GOOD_FILE.replace("0.1, 1e-2", "0.1, x"), ":6: not a number"),
        (GOOD_FILE.replace("0.1, 1e-2", "0.1, 1e-2, 3"), ":6: expected 2 numbers"),
        (GOOD_FILE.replace("0.1, 1e-2", "0.04, 1e-2"), "increase strictly"),
        (GOOD_FILE.replace("0.1, 1e-2", "0.1, -1e-2"), "negative Gd"),
    ],
    ids=["unit", "columns", "number", "cells", "order", "negative"],
)
def test_bad_terrain_files_name_the_line(text, message):
    with pytest.raises(ExcitationError, match=message):
        parse_terrain_text(text, "field.terrain")


# ---------------------------------------------------------------- issue 22: one bound on the vehicle speed
_BAD_SPEEDS = [0.0, -1.0, 0.05, 30.5, 1e9, 1e-300, float("nan"), float("inf"), -float("inf"), True, "3"]
_BAD_IDS = ["zero", "negative", "below-min", "above-max", "huge", "tiny", "nan", "inf", "-inf", "bool", "string"]


@pytest.mark.parametrize("speed", _BAD_SPEEDS, ids=_BAD_IDS)
def test_check_speed_refuses_what_no_vehicle_drives(speed):
    with pytest.raises(ExcitationError, match=r"speed must be a finite number from 0.1 to 30 m/s \(0.36 to 108 km/h"):
        check_speed(speed)


@pytest.mark.parametrize(
    "speed", [MIN_SPEED, 12 / 3.6, MAX_SPEED, np.float64(5.0)], ids=["min", "12kmh", "max", "numpy"]
)
def test_check_speed_takes_the_range_inclusive(speed):
    assert check_speed(speed) == float(speed)


@pytest.mark.parametrize("excitation", ["iso8608_c", "terrain_iso8608_c"], ids=["road", "terrain"])
@pytest.mark.parametrize("speed", [0.0, 31.0, float("nan"), float("inf")], ids=["zero", "fast", "nan", "inf"])
def test_road_and_terrain_excitations_share_the_speed_bound(excitation, speed):
    with pytest.raises(ExcitationError, match=f"{excitation}: speed must be a finite number from 0.1 to 30 m/s"):
        get_excitation(excitation, F, speed=speed)


@pytest.mark.parametrize("speed", [0.0, 31.0, float("nan")], ids=["zero", "fast", "nan"])
def test_wheel_inputs_check_the_speed(speed):
    with pytest.raises(ExcitationError, match="speed must be a finite number from 0.1 to 30 m/s"):
        wheel_inputs(TerrainProfile.iso8608("C"), [Wheel("zf", 0.0, 0.0)], speed, F)


@pytest.mark.parametrize("v", [MIN_SPEED, 1.0, MAX_SPEED], ids=["min", "1m/s", "max"])
def test_the_road_spectrum_up_to_the_speed_bounds_is_the_closed_form(v):
    """ISO 8608 class C (Gd(0.1) = 256e-6 m^3), waviness 2: (2 pi f)^4 Gd(n0) (n/n0)^-2 / v with n = f / v,
    zero outside the class's 0.011-2.83 cycles/m."""
    f = np.array([0.2, 0.5, 2.0, 8.0, 40.0])
    n = f / v
    expected = np.where((n >= 0.011) & (n <= 2.83), (2 * math.pi * f) ** 4 * 256e-6 * (n / 0.1) ** -2 / v, 0.0)
    assert_allclose(get_excitation("iso8608_c", f, speed=v).auto["z"], expected, rtol=1e-12)


# ------------------------------------- issue 22: terrain files with extreme values, checked as read
TERRAIN_HEADER = "# units: cycle/m, m^3\nn, Gd\n"
EXTREME_TERRAIN = [
    ("0.1, 1e300\n0.2, 1e-3\n", r"t.terrain:3: field Gd/Gs: '1e300' is out of range \(valid: 0, or 1e-30 to 1e\+06"),
    ("0.1, inf\n0.2, 1e-3\n", r"t.terrain:3: field Gd/Gs: 'inf' is out of range"),
    ("0.1, nan\n0.2, 1e-3\n", r"t.terrain:3: field Gd/Gs: 'nan' is out of range"),
    ("0.1, 1e-320\n0.2, 1e-3\n", r"t.terrain:3: field Gd/Gs: '1e-320' is out of range"),
    ("0.1, -1e-3\n0.2, 1e-3\n", r"t.terrain:3: field Gd/Gs: negative Gd/Gs '-1e-3'"),
    ("1e300, 1e-3\n1e301, 1e-3\n", r"t.terrain:3: field n: '1e300' cycles/m is outside 0.0001 to 1000 cycles/m"),
    ("1e-9, 1e-3\n0.2, 1e-3\n", r"t.terrain:3: field n: '1e-9' cycles/m is outside"),
    ("-inf, 1e-3\n0.2, 1e-3\n", r"t.terrain:3: field n: '-inf' cycles/m is outside"),
    ("0, 1e-3\n0.2, 1e-3\n", r"t.terrain:3: field n: '0' cycles/m is outside"),
    ("0.2, 1e-3\n0.2, 1e-3\n", r"t.terrain:4: field n: 0.2 after 0.2: spatial frequencies must increase strictly"),
    ("0.1, 1e-3\n", r"t.terrain: 1 data row \(valid: at least 2\)"),
    ("", r"t.terrain: 0 data rows \(valid: at least 2\)"),
]


@pytest.mark.parametrize(
    ("rows", "message"),
    EXTREME_TERRAIN,
    ids=[
        "gd-1e300",
        "gd-inf",
        "gd-nan",
        "gd-denormal",
        "gd-negative",
        "n-1e300",
        "n-tiny",
        "n-minus-inf",
        "n-zero",
        "n-duplicate",
        "one-row",
        "no-rows",
    ],
)
def test_extreme_terrain_values_name_file_line_field_and_range(rows, message):
    with pytest.raises(ExcitationError, match=message):
        parse_terrain_text(TERRAIN_HEADER + rows, "t.terrain")


def test_every_bad_terrain_row_is_reported_at_once():
    with pytest.raises(ExcitationError) as info:
        parse_terrain_text(TERRAIN_HEADER + "1e300, 1e-3\n0.2, inf\n0.3, 1e-3\n", "t.terrain")
    assert sorted({p.split(": field")[0] for p in info.value.problems}) == ["t.terrain:3", "t.terrain:4"]


def test_a_terrain_file_with_too_many_rows_is_refused_at_the_row(tmp_path):
    import symride.excitation.terrain as terrain

    rows = "".join(f"{n:.9g}, 1e-3\n" for n in np.geomspace(1e-3, 1e2, terrain.TERRAIN_MAX_ROWS + 1))
    with pytest.raises(
        ExcitationError,
        match=rf"t.terrain:{terrain.TERRAIN_MAX_ROWS + 3}: more than "
        rf"{terrain.TERRAIN_MAX_ROWS} data rows",
    ):
        parse_terrain_text(TERRAIN_HEADER + rows, "t.terrain")


@pytest.mark.slow
def test_a_ride_on_an_extreme_terrain_file_is_a_clear_cli_error(tmp_path):
    import subprocess
    import sys

    p = tmp_path / "bad.terrain"
    p.write_text(TERRAIN_HEADER + "0.05, 1e308\n2.0, 1e-5\n")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "symride",
            "ride",
            "tractor_cab_seat",
            "--excitation",
            "terrain_iso8608_d",
            "--option",
            f"profile={p}",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2, proc.stderr
    assert f"{p}:3: field Gd/Gs: '1e308' is out of range" in proc.stderr and "internal error" not in proc.stderr
