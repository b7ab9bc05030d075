"""Ride assessment: consistency with the linear response, the criteria and the model's [ride] section."""

import math

import numpy as np
import pytest
import scipy.linalg as la
from numpy.testing import assert_allclose

import symride
import symride._io
import symride.analysis.frequency
import symride.analysis.peaks
import symride.analysis.quadrature
import symride.cli
import symride.modelfile.loader
from conftest import deflection_peak, sdof_model_text, transmissibility_peak, two_dof_chain
from symride.criteria import iso2631_1985 as iso85
from symride.criteria import iso2631_1997 as iso97
from symride.criteria.bands import third_octave_bands
from symride.criteria.comfort import comfort_reactions
from symride.excitation.library import excitation_spectrum, get_excitation
from symride.excitation.spectrum import PSD
from symride.ride import RideError, assess_ride


def reference_mean_square(num, psd, output, lo, hi, weighting=None, quantity="acceleration", n=200_001):
    """An independent mean square: the trapezoidal rule on a dense grid (*n* log-spaced points, 5e-5
    apart in log f over 0.05-80 Hz, and the excitation's breakpoints), the model's response there.  Its
    error, about (spacing / half-power width)^2 / 12, is below 1e-8 for the bundled models' damping.
    *psd*: an excitation name or a PSD."""
    spectrum = excitation_spectrum(psd)
    f = np.unique(
        np.concatenate(
            [np.geomspace(lo, hi, n), spectrum.breakpoints[(spectrum.breakpoints > lo) & (spectrum.breakpoints < hi)]]
        )
    )
    S = spectrum.at(f).input_matrix(num.inputs)
    s = num.output_psd(f, S, [output], quantity=quantity, cross=False).psd(output)
    if weighting:
        s = s * np.abs(iso97.weighting_response(weighting, f)) ** 2
    return float(np.trapezoid(s, f))


@pytest.fixture(scope="module")
def model_i():
    return symride.load("cab_seat_bounce")


def test_vertical_psd_is_the_linear_response_to_class_2(model_i):
    r = assess_ride(model_i, "iso_tractor_class2", "optimal")
    v = r.axes["vertical"]
    num = model_i.numeric("optimal")
    H = num.frequency_response(v.freqs_hz, ["z1"])[:, 0, 0]
    S = get_excitation("iso_tractor_class2", v.freqs_hz).auto["z"]
    assert_allclose(v.psd, np.abs(H) ** 2 * S, rtol=1e-10, atol=1e-300)
    # a symmetric cab with the seat over the centre: bounce input excites no roll, pitch or lateral motion
    assert r.axes["roll"].rms == pytest.approx(0.0, abs=1e-12)
    assert r.axes["lateral"].rms == pytest.approx(0.0, abs=1e-12)


@pytest.mark.slow
def test_seat_value_is_the_ratio_of_weighted_rms(model_i):
    r = assess_ride(model_i, "silsoe_approx", "optimal")
    v = r.axes["vertical"]
    num = model_i.numeric("optimal")
    floor = reference_mean_square(num, "silsoe_approx", "seat_floor_z", 0.1, 20.0, "Wk")
    seat = reference_mean_square(num, "silsoe_approx", "z1", 0.1, 20.0, "Wk")
    assert v.weighted_rms == pytest.approx(math.sqrt(seat), rel=1e-6)
    assert v.seat_value == pytest.approx(math.sqrt(seat / floor), rel=1e-6)
    assert 0 < v.seat_value < 1  # the suspension seat isolates at Silsoe frequencies


def test_exposure_and_health_are_consistent(model_i):
    r = assess_ride(model_i, "silsoe_approx", "optimal", hours=4.0)
    for axis in ("vertical", "longitudinal", "lateral"):
        a = r.axes[axis]
        crit = "vertical" if axis == "vertical" else "horizontal"
        assert a.exposure.status == "within"
        assert np.nanmax(a.weighted_band_rms) == pytest.approx(iso85.flat_level(crit, a.exposure.hours), rel=1e-9)
    expected = math.sqrt(
        (1.4 * r.axes["longitudinal"].weighted_rms) ** 2
        + (1.4 * r.axes["lateral"].weighted_rms) ** 2
        + r.axes["vertical"].weighted_rms ** 2
    )
    assert r.vector_sum == pytest.approx(expected, rel=1e-12)
    assert r.health == iso97.health_assessment(expected, 4.0)
    assert r.vdv_estimate == pytest.approx(1.4 * expected * (4 * 3600) ** 0.25)


def test_relative_displacement_of_a_seat():
    model = symride.load("seat_bounce")
    r = assess_ride(model, "iso_tractor_class2", "optimal", method="linear")
    f, d, rms, unit = r.relative_displacement["suspension"]
    num = model.numeric("optimal")
    H = num.frequency_response(f, ["suspension"])[:, 0, 0]
    S = get_excitation("iso_tractor_class2", f).auto["z"]
    assert_allclose(d, np.abs(H) ** 2 * S / (2 * np.pi * f) ** 4, rtol=1e-10)
    ref = reference_mean_square(num, "iso_tractor_class2", "suspension", 0.05, 50.0, quantity="displacement")
    assert unit == "m^2/Hz" and rms == pytest.approx(math.sqrt(ref), rel=1e-6)
    entry = r.as_dict()["relative_displacement"]["suspension"]
    assert {k: entry[k] for k in ("rms", "rms_unit", "unit")} == {"rms": rms, "rms_unit": "m", "unit": "m^2/Hz"}
    assert entry["peak_psd"]["unit"] == "m^2/Hz" and entry["peak_psd"]["value"] >= float(np.max(d))
    assert r.ignored_nonlinear == ["suspension.coulomb", "suspension.orifice", "suspension.stop"]


def test_rotational_axes_are_unweighted_in_1985_and_we_in_1997():
    r = assess_ride(symride.load("seat_roll"), "silsoe_approx", "optimal")
    roll = r.axes["roll"]
    assert roll.exposure is None and roll.weighting == "We" and roll.rms_unit == "rad/s^2"
    assert_allclose(roll.weighted_band_rms, roll.band_rms)
    assert r.vector_sum is None


def test_json_document(model_i):
    d = assess_ride(model_i, "silsoe_approx", "optimal").as_dict()
    assert d["axes"]["vertical"]["exposure_status"] == "within"
    assert set(d["relative_displacement"]) == {"seat", "mount1", "lateral", "longitudinal"}


@pytest.mark.parametrize(
    "call, error, message",
    [
        (
            lambda m: assess_ride(symride.load("seat_roll"), "iso_tractor_class2"),
            RideError,
            "drives none of the inputs",
        ),
        (lambda m: assess_ride(m, "silsoe_approx", hours=0.0), ValueError, "positive number of hours"),
        (lambda m: assess_ride(m, "silsoe_approx", hours=48.0), ValueError, "10 min to 24 h"),
        (lambda m: assess_ride(m, "nope"), ValueError, "unknown excitation"),
        (lambda m: assess_ride(m, "silsoe_approx", "best"), ValueError, "no parameter set 'best'"),
    ],
    ids=["no-matching-axis", "zero-hours", "long-exposure", "unknown-excitation", "unknown-set"],
)
def test_bad_input(model_i, call, error, message):
    with pytest.raises(error, match=message):
        call(model_i)


def test_model_without_ride_section():
    b = symride.ModelBuilder("bare")
    b.coordinate("x")
    b.input("x0")
    b.parameter("m", "mass")
    b.parameter("k", "stiffness")
    b.body("b", mass="m", translation=["x"])
    b.link("l", "x - x0", spring="k")
    b.parameter_set("nominal", {"m": 1.0, "k": 1.0})
    with pytest.raises(RideError, match="no \\[ride\\] section"):
        assess_ride(symride.Model(b.build()), "iso_tractor_class2")


def test_ride_section_is_validated():
    text = (
        open(symride.load("seat_onoff").source)
        .read()
        .replace('operator = { vertical = "z1" }', 'operator = { upward = "zz" }')
    )
    with pytest.raises(symride.ModelFileError, match="unknown axis 'upward'.*\\n.*unknown output 'zz'"):
        symride.modelfile.loader.parse_model_text(text, "x.toml")


def test_eqlin_and_simulated_ride_agree_for_the_bounce_seat():
    """Gaussian linearization against time integration (scheme A vs B) in the ride assessment."""
    model = symride.load("seat_bounce")
    a = assess_ride(model, "silsoe_approx", "optimal", method="eqlin")
    b = assess_ride(model, "silsoe_approx", "optimal", method="simulate", duration=200.0)
    assert a.ignored_nonlinear == [] and b.ignored_nonlinear == []
    assert a.axes["vertical"].weighted_rms == pytest.approx(b.axes["vertical"].weighted_rms, rel=0.06)
    assert a.axes["vertical"].seat_value == pytest.approx(b.axes["vertical"].seat_value, rel=0.06)


def test_unknown_ride_method():
    with pytest.raises(RideError, match="valid: auto, linear, eqlin, simulate"):
        assess_ride(symride.load("seat_bounce"), "silsoe_approx", method="fast")


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("seat_bounce", "eqlin"),
        ("seat_onoff", "eqlin"),
        ("cab5", "linear"),
        ("seat_lateral", "eqlin"),
        ("cab_seat_bounce", "linear"),
    ],
)
def test_auto_method_linearizes_nonlinear_models(name, expected):
    r = assess_ride(symride.load(name), "silsoe_approx", "optimal", n_freq=200)
    assert r.method == expected and r.ignored_nonlinear == []


def test_linear_view_of_nonlinear_model_lists_what_it_ignored():
    r = assess_ride(symride.load("seat_onoff"), "silsoe_approx", "optimal", method="linear", n_freq=200)
    assert r.method == "linear" and r.ignored_nonlinear == ["suspension.semiactive"]


def test_simulation_chooses_its_step_from_the_model():
    """The README's simulate example (stops engaged: the step must resolve their frequency)."""
    model = symride.load("seat_bounce")
    r = assess_ride(model, "silsoe_approx", "nominal", method="simulate", duration=60.0, seed=3, n_freq=200)
    lin = assess_ride(model, "silsoe_approx", "nominal", method="eqlin", n_freq=200)
    assert r.method == "simulate"
    assert_allclose(
        r.axes["vertical"].rms, lin.axes["vertical"].rms, rtol=0.25
    )  # Gaussian linearization vs integration


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("duration", 1e9, "duration must lie"),
        ("fs", 1e7, "fs must lie"),
        ("seed", -1, "seed must be"),
        ("n_freq", 10**8, "n_freq must be"),
        ("method", "fast", "unknown method"),
        ("seed", 2**32, r"seed must be an integer from 0 to 4294967295"),
        ("seed", 10**30, "seed must be"),
        ("seed", 1.0, "seed must be"),
        ("seed", True, "seed must be"),
    ],
    ids=["duration", "fs", "seed", "n_freq", "method", "seed-2**32", "seed-huge", "seed-float", "seed-bool"],
)
def test_ride_options_are_bounded(option, value, message):
    with pytest.raises(RideError, match=message):
        assess_ride(symride.load("seat_bounce"), "silsoe_approx", **{option: value})


def test_lightly_damped_modes_are_warned_about(capsys):
    """The literal roll isolator (eq. 2.16-2.17) has a roll mode damped at about 0.0005: say so everywhere."""
    r = assess_ride(symride.load("seat_roll"), "silsoe_approx", "optimal", n_freq=200)
    assert any("lightly damped mode" in w and "(phi1)" in w for w in r.warnings)
    assert r.as_dict()["warnings"] == r.warnings
    assert symride.cli.main(["ride", "seat_roll", "--excitation", "silsoe_approx", "--params", "optimal"]) == 0
    assert "WARNING: lightly damped mode" in capsys.readouterr().out
    assert (
        symride.cli.main(["ride", "seat_roll", "--excitation", "silsoe_approx", "--params", "optimal", "--json"]) == 0
    )
    assert "symride: warning: seat_roll: lightly damped mode" in capsys.readouterr().err
    well_damped = assess_ride(symride.load("cab_seat_bounce"), "silsoe_approx", "optimal", n_freq=200)
    assert well_damped.warnings == []


# ------------------------------------------------ issue 22: ride integrals converge whatever the grid
# Convention: one-sided PSDs per Hz, as symride uses.  Under white base acceleration S_a a 1-DOF seat
# (natural frequency w_n rad/s, damping ratio zeta) has, over 0 < f < inf,
#   absolute acceleration variance  S_a w_n (1 + 4 zeta^2) / (8 zeta),
#   relative displacement variance  S_a / (8 zeta w_n^3)
# (from integral_0^inf |H(w)|^2 dw = pi w_n (1 + 4 zeta^2) / (4 zeta) and pi / (4 zeta w_n^3), df = dw / 2 pi);
# a ride assessment integrates over 0.05-80 Hz, so the tails outside are subtracted (scipy quad, smooth).
LO, HI = 0.05, 80.0
SDOF_ZETAS = [0.001, 0.003, 0.01, 0.1, 0.5]


def sdof_seat(zeta, fn=2.0, m=80.0):
    b = symride.ModelBuilder("sdof_seat")
    b.coordinate("x")
    b.input("z0")
    b.parameter("m", "mass")
    b.parameter("k", "stiffness")
    b.parameter("c", "damping")
    b.body("seat", mass="m", translation=["x"])
    b.link("mount", "x - z0", spring="k", damper="c")
    k = m * (2 * math.pi * fn) ** 2
    b.parameter_set("nominal", {"m": m, "k": k, "c": 2 * zeta * math.sqrt(k * m)})
    b.ride_outputs({"vertical": "x"}, {"vertical": "z0"}, ["mount"])
    return symride.Model(b.build())


def band_limited(total, h2):
    """*total* (the 0-inf integral of h2(f) df) less the tails below LO and above HI."""
    from scipy.integrate import quad

    return total - quad(h2, 0.0, LO, epsabs=0, epsrel=1e-12)[0] - quad(h2, HI, np.inf, epsabs=0, epsrel=1e-12)[0]


def flat(S0=0.3, unit="(m/s^2)^2/Hz"):
    return PSD([LO, HI], {"z": [S0, S0]}, {"z": unit}, name="white")


@pytest.mark.parametrize("n_freq", [50, 5000], ids=["grid50", "grid5000"])
@pytest.mark.parametrize("zeta", SDOF_ZETAS, ids=[f"zeta{z:g}" for z in SDOF_ZETAS])
def test_sdof_ride_rms_against_the_closed_form_on_any_grid(zeta, n_freq):
    S0, wn = 0.3, 4 * math.pi
    r = assess_ride(sdof_seat(zeta), flat(S0), n_freq=n_freq)

    def t2(f):
        w = 2 * math.pi * f
        return S0 * (wn**4 + (2 * zeta * wn * w) ** 2) / ((wn**2 - w**2) ** 2 + (2 * zeta * wn * w) ** 2)

    def d2(f):
        w = 2 * math.pi * f
        return S0 / ((wn**2 - w**2) ** 2 + (2 * zeta * wn * w) ** 2)

    acc = band_limited(S0 * wn * (1 + 4 * zeta**2) / (8 * zeta), t2)
    rel = band_limited(S0 / (8 * zeta * wn**3), d2)
    v = r.axes["vertical"]
    assert v.rms == pytest.approx(math.sqrt(acc), rel=1e-6)
    assert r.relative_displacement["mount"][2] == pytest.approx(math.sqrt(rel), rel=1e-6)
    assert r.integration["converged"] and 0 <= v.rms_error < 1e-6
    assert r.as_dict()["axes"]["vertical"]["rms_relative_error"] == v.rms_error


PEAK_ZETAS = [0.3, 0.02, 1.5e-3, 1e-4]


@pytest.mark.parametrize("n_freq", [50, 5000], ids=["grid50", "grid5000"])
@pytest.mark.parametrize("zeta", PEAK_ZETAS, ids=[f"zeta{z:g}" for z in PEAK_ZETAS])
def test_sdof_ride_peaks_against_the_closed_form_on_any_grid(zeta, n_freq):
    """Under a white acceleration S0 the seat's acceleration PSD peaks at S0 |T|^2 (the absolute
    transmissibility's maximum) and its deflection PSD at S0 / (w_n^2 2 zeta sqrt(1 - zeta^2))^2 (at
    r^2 = 1 - 2 zeta^2): the curves' maxima, in the result and its JSON, with the near-undamped warning."""
    S0, wn = 0.3, 4 * math.pi
    r = assess_ride(sdof_seat(zeta), flat(S0), n_freq=n_freq)
    ra, ta = transmissibility_peak(zeta)
    rd, td = deflection_peak(zeta)
    acc, rel = r.axes["vertical"].peak, r.relative_displacement_peaks["mount"]
    assert acc.value == pytest.approx(S0 * ta**2, rel=1e-6)
    assert acc.frequency == pytest.approx(2.0 * ra, rel=1e-4)
    assert rel.value == pytest.approx(S0 * (td / wn**2) ** 2, rel=1e-6)
    assert rel.frequency == pytest.approx(2.0 * math.sqrt(1 - 2 * zeta**2), rel=1e-4)
    d = r.as_dict()
    assert d["axes"]["vertical"]["peak_psd"]["value"] == acc.value
    assert d["axes"]["vertical"]["peak_psd"]["unit"] == "(m/s^2)^2/Hz"
    assert d["relative_displacement"]["mount"]["peak_psd"]["value"] == rel.value
    near = zeta < symride.analysis.peaks.NEAR_UNDAMPED
    assert d["axes"]["vertical"]["peak_psd"]["unbounded"] == near
    assert sum("sits on a near-undamped mode" in w for w in r.warnings) == (2 if near else 0)


@pytest.mark.parametrize("n_freq, grid_sample", [(300, 3.3157), (3000, 8.1457)], ids=["300pts", "3000pts"])
def test_seat_roll_peak_roll_psd_as_docs_ride_md_states(n_freq, grid_sample):
    """docs/ride.md: seat_roll's peak roll PSD (nominal, thesis_fit) read 3.32 on 300 points and 8.15 on 3000; it
    is 10.0536 (rad/s^2)^2/Hz at 0.54588 Hz on both, flagged unbounded (the roll mode's damping ratio 0.00037)."""
    r = assess_ride(symride.load("seat_roll"), "thesis_fit", "nominal", n_freq=n_freq)
    roll = r.axes["roll"]
    assert float(np.max(roll.psd)) == pytest.approx(grid_sample, abs=1e-4)
    assert roll.peak.value == pytest.approx(10.0536, abs=1e-4)
    assert roll.peak.frequency == pytest.approx(0.54588, abs=1e-5)
    assert roll.peak.unbounded and roll.peak.dominant_mode[1] == pytest.approx(0.00037, abs=5e-6)


@pytest.mark.parametrize("n_freq", [50, 5000], ids=["grid50", "grid5000"])
def test_an_undamped_seat_has_an_infinite_flagged_peak(n_freq):
    """No damping: the spectra have a pole at 2 Hz; the peak is infinite there (null in JSON), flagged, warned."""
    r = assess_ride(sdof_seat(0.0), flat(), n_freq=n_freq)
    peak = r.axes["vertical"].peak
    assert peak.value == math.inf and peak.unbounded and peak.frequency == pytest.approx(2.0, rel=1e-12)
    assert symride._io.json_safe(r.as_dict())["axes"]["vertical"]["peak_psd"]["value"] is None
    assert any(w.startswith("peak vertical acceleration PSD (x)") and "(inf at 2 Hz)" in w for w in r.warnings)


@pytest.mark.parametrize("zeta", [0.02, 1e-4], ids=["zeta0.02", "zeta1e-4"])
def test_the_plotted_spectrum_reaches_the_peak(zeta):
    """The ride PSD plot draws the grid with the refined peak in it (50 points miss a light resonance)."""
    r = assess_ride(sdof_seat(zeta), flat(), n_freq=50)
    line = r.plot().axes[0].get_lines()[0]
    assert float(np.nanmax(line.get_ydata())) == r.axes["vertical"].peak.value
    assert float(np.max(r.axes["vertical"].psd)) < r.axes["vertical"].peak.value


@pytest.mark.parametrize("n_freq", [50, 5000], ids=["grid50", "grid5000"])
def test_a_peak_of_the_input_is_found_between_grid_points(n_freq):
    """A stiff seat (resonance at 20 Hz) under a triangle-shaped input peaking at 3 Hz: below the resonance
    the response is nearly 1, so the output PSD's maximum is the input's kink, the breakpoint at 3 Hz."""
    psd = PSD([LO, 3.0, HI], {"z": [1e-3, 2.0, 1e-3]}, {"z": "(m/s^2)^2/Hz"}, name="triangle")
    r = assess_ride(sdof_seat(0.2, fn=20.0), psd, n_freq=n_freq)
    peak = r.axes["vertical"].peak
    h = symride.analysis.frequency.receptance(
        [[80.0]],
        [[0.4 * 80 * 40 * math.pi]],
        [[80.0 * (40 * math.pi) ** 2]],
        [[0.4 * 80 * 40 * math.pi]],
        [[80.0 * (40 * math.pi) ** 2]],
        [3.0],
    )
    assert peak.frequency == pytest.approx(3.0, rel=1e-9)
    assert peak.value == pytest.approx(2.0 * abs(h[0, 0, 0]) ** 2, rel=1e-9)


@pytest.mark.parametrize("zeta", SDOF_ZETAS, ids=[f"zeta{z:g}" for z in SDOF_ZETAS])
def test_ride_numbers_do_not_depend_on_the_analysis_grid(zeta):
    """Every integral (rms, weighted rms, bands, exposure, SEAT, relative displacement) is the same on 50 and
    5000 grid points, and on a grid that misses the peak."""
    a = assess_ride(sdof_seat(zeta), flat(), n_freq=50).as_dict()
    b = assess_ride(sdof_seat(zeta), flat(), n_freq=5000).as_dict()
    for key in ("rms", "weighted_rms_1997", "seat_value", "k_factor", "allowable_exposure_hours"):
        if b["axes"]["vertical"][key] is None:  # exceeds even the 1 min boundary
            assert a["axes"]["vertical"][key] is None
        else:
            assert a["axes"]["vertical"][key] == pytest.approx(b["axes"]["vertical"][key], rel=1e-6), key
    assert_allclose(a["axes"]["vertical"]["band_rms"], b["axes"]["vertical"]["band_rms"], rtol=1e-6)
    assert a["relative_displacement"]["mount"]["rms"] == pytest.approx(
        b["relative_displacement"]["mount"]["rms"], rel=1e-6
    )


@pytest.mark.parametrize("zeta", [0.003, 0.1], ids=["light", "moderate"])
def test_a_white_displacement_input_is_its_acceleration_f4_spectrum(zeta):
    """A base displacement PSD S_d is the acceleration PSD S_d (2 pi f)^4 (a power law: its two-point
    log-log table is exact); the relative displacement variance is integral S_d w^4 |H|^2 df."""
    from scipy.integrate import quad

    Sd, wn = 1e-6, 4 * math.pi
    d = assess_ride(sdof_seat(zeta), flat(Sd, "m^2/Hz"))
    a = assess_ride(
        sdof_seat(zeta),
        PSD([LO, HI], {"z": [Sd * (2 * math.pi * LO) ** 4, Sd * (2 * math.pi * HI) ** 4]}, {"z": "(m/s^2)^2/Hz"}),
    )
    assert d.axes["vertical"].rms == pytest.approx(a.axes["vertical"].rms, rel=1e-9)

    def d2(f):
        w = 2 * math.pi * f
        return Sd * w**4 / ((wn**2 - w**2) ** 2 + (2 * zeta * wn * w) ** 2)

    fd = 2.0 * math.sqrt(1 - zeta**2)
    ref = (
        quad(d2, LO, fd, epsabs=0, epsrel=1e-12, limit=500)[0] + quad(d2, fd, HI, epsabs=0, epsrel=1e-12, limit=500)[0]
    )
    assert d.relative_displacement["mount"][2] == pytest.approx(math.sqrt(ref), rel=1e-6)


@pytest.mark.parametrize(
    ("zeta1", "zeta2"), [(0.002, 0.004), (0.05, 0.001), (0.2, 0.3)], ids=["both-light", "seat-light", "moderate"]
)
def test_two_dof_ride_rms_against_the_lyapunov_variance(zeta1, zeta2):
    """White base acceleration (intensity q = S_a / 2, two-sided) on the relative-coordinate state space:
    A P + P A^T + B q B^T = 0 gives the exact 0-inf variances; the tails outside 0.05-80 Hz come from the
    same state space's transfer function (scipy quad), symride's code not involved."""
    model, (m1, m2, k1, k2, c1, c2) = two_dof_chain(zeta1, zeta2)
    S0 = 0.5
    M = np.diag([m1, m2])
    K = np.array([[k1 + k2, -k2], [-k2, k2]])
    C = np.array([[c1 + c2, -c2], [-c2, c2]])
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ K, -Mi @ C]])
    B = np.array([[0.0], [0.0], [-1.0], [-1.0]])
    P = la.solve_continuous_lyapunov(A, -(S0 / 2) * B @ B.T)
    acc_row = np.hstack([-Mi @ K, -Mi @ C])[1]  # absolute seat acceleration = -(M^-1 (K y + C y'))_2
    rel_row = np.array([-1.0, 1.0, 0.0, 0.0])  # y2 - y1

    def h2(row):
        def g(f):
            H = row @ np.linalg.solve(2j * math.pi * f * np.eye(4) - A, B[:, 0])
            return S0 * abs(H) ** 2

        return g

    acc = band_limited(acc_row @ P @ acc_row, h2(acc_row))
    rel = band_limited(rel_row @ P @ rel_row, h2(rel_row))
    r = assess_ride(model, flat(S0), n_freq=64)
    assert r.axes["vertical"].rms == pytest.approx(math.sqrt(acc), rel=1e-6)
    assert r.relative_displacement["upper"][2] == pytest.approx(math.sqrt(rel), rel=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("zeta", [0.001, 0.05], ids=["light", "moderate"])
def test_weighted_and_band_rms_against_a_dense_reference(zeta):
    """ISO 2631-1 weighted rms: |W|^2 multiplies the PSD; the one-third-octave bands keep their limits."""
    model = sdof_seat(zeta)
    num = model.numeric()
    r = assess_ride(model, "iso_tractor_class2", n_freq=60)
    v = r.axes["vertical"]
    n = 2_000_001 if zeta < 0.01 else 200_001
    assert v.weighted_rms == pytest.approx(
        math.sqrt(reference_mean_square(num, "iso_tractor_class2", "x", LO, 50.0, "Wk", n=n)), rel=1e-5
    )
    b = third_octave_bands(1.0, 80.0)
    i = int(np.argmin(np.abs(b["nominal"] - 2.0)))
    ref = reference_mean_square(num, "iso_tractor_class2", "x", b["lower"][i], b["upper"][i], n=n // 4)
    assert v.band_rms[i] == pytest.approx(math.sqrt(ref), rel=1e-5)


def test_an_integration_out_of_budget_is_a_status_and_a_warning(monkeypatch):
    """When the evaluation budget runs out the result says so (converged False, a warning), never silently."""
    monkeypatch.setattr(symride.analysis.quadrature, "MAX_NODES", 300)

    def no_clusters(lo, hi, modes, breaks):  # the breakpoints kept, the resonance left unresolved
        return np.unique(np.concatenate([[lo, hi], breaks[(breaks > lo) & (breaks < hi)]]))

    monkeypatch.setattr(symride.analysis.quadrature, "resonance_edges", no_clusters)
    r = assess_ride(sdof_seat(0.001), flat())
    assert r.integration["converged"] is False
    assert any("did not converge" in w for w in r.warnings)
    assert r.as_dict()["integration"]["converged"] is False


def test_an_undamped_mode_in_range_is_an_unbounded_integral_not_a_number():
    """seat_onoff under method linear keeps its spring alone: undamped at 1.42 Hz, infinite mean square.
    The integration says it did not converge and why; no finite rms passes as converged."""
    r = assess_ride(symride.load("seat_onoff"), "iso_tractor_class2", "optimal", method="linear")
    assert r.integration["converged"] is False
    assert any("undamped mode at 1.42 Hz (z1)" in w and "unbounded" in w for w in r.warnings)


# ---------------------------------------------------------------- the criteria table in the ride


@pytest.mark.parametrize(
    ("zeta", "fn", "n"),
    [(0.05, 0.3, 200_001), (0.3, 2.0, 200_001), (0.002, 0.2, 2_000_001)],
    ids=["0.3Hz", "2Hz", "light-0.2Hz"],
)
def test_msdv_is_the_wf_weighted_vertical_acceleration_over_the_exposure(zeta, fn, n):
    """MSDV = a_w(Wf) T^(1/2): the Wf-weighted mean square integrated as every ride integral is (a dense
    independent reference here), times the daily exposure."""
    model = sdof_seat(zeta, fn=fn)
    r = assess_ride(model, flat(), hours=2.0, n_freq=60)
    ref = reference_mean_square(model.numeric(), flat(), "x", LO, HI, "Wf", n=n)
    assert r.axes["vertical"].criteria["msdv"] == pytest.approx(math.sqrt(ref * 7200.0), rel=1e-5)
    assert r.as_dict()["axes"]["vertical"]["msdv"] == r.axes["vertical"].criteria["msdv"]


def test_msdv_of_a_cab_reads_the_vertical_output_with_its_pitch_and_roll():
    """cab5's vertical axis is the floor point at the seat, z2 - a3 theta2 + b3 phi2: its MSDV is that
    output's Wf-weighted mean square, so the cab's pitch and roll are in it."""
    model = symride.load("cab5")
    r = assess_ride(model, "thesis_fit", "optimal", n_freq=60)
    spectrum = excitation_spectrum("thesis_fit")
    lo, hi = max(spectrum.f_min, 0.05), min(spectrum.f_max, 80.0)
    ref = reference_mean_square(model.numeric("optimal"), "thesis_fit", "operator_z", lo, hi, "Wf")
    assert r.axes["vertical"].output == "operator_z"
    assert r.axes["vertical"].criteria["msdv"] == pytest.approx(math.sqrt(ref * 8 * 3600.0), rel=1e-5)
    assert "msdv" not in r.axes["pitch"].criteria and "msdv" not in r.axes["roll"].criteria


def test_the_long_standing_fields_are_the_tables_values(model_i):
    r = assess_ride(model_i, "silsoe_approx", "optimal", n_freq=60)
    assert (r.vector_sum, r.health, r.vdv_estimate) == tuple(
        r.criteria[n] for n in ("vector_sum", "health", "vdv_estimate")
    )
    for axis, a in r.axes.items():
        assert a.criteria["weighted_rms"] == a.weighted_rms and a.criteria["seat"] == a.seat_value
        assert a.criteria["vdv"] == pytest.approx(1.4 * a.weighted_rms * (8 * 3600) ** 0.25, rel=1e-12)
        assert a.criteria["mtvv"] is None  # no time history under eqlin/linear
    d = r.as_dict()
    assert d["vector_sum_1997"] == d["criteria"]["vector_sum"]["value"]
    assert d["health"] == d["health_caution_zone"]["assessment"]
    assert d["comfort_reactions"] == comfort_reactions(d["comfort_total_value"])
    chosen = assess_ride(model_i, "silsoe_approx", "optimal", n_freq=60, criteria=["msdv"])
    assert chosen.criteria_names == ("msdv",) and chosen.criteria == {}
    assert chosen.as_dict()["axes"]["vertical"]["weighted_rms_1997"] == r.axes["vertical"].weighted_rms
    with pytest.raises(RideError, match="was not computed .computed: msdv"):
        chosen.criterion("comfort")


def test_simulated_criteria_of_a_linear_seat_are_those_of_gaussian_motion():
    """Under a broadband random input a linear seat's weighted acceleration is close to Gaussian: the true
    VDV is (E a^4)^(1/4) T^(1/4) = 3^(1/4) a_w T^(1/4) (the estimate's 1.4 is 6 % above), the MTVV (the
    largest of 300 one-second rms values) above a_w, the crest factor 3 to 5 over 300 s.  The ride's a_w comes from the Welch spectra and the
    weighting applied to them: the criteria weight the time history in the frequency domain instead."""
    r = assess_ride(sdof_seat(0.3, fn=2.0), flat(), method="simulate", duration=300.0, seed=2, n_freq=200, hours=8.0)
    v = r.axes["vertical"]
    day = 8 * 3600.0
    assert v.criteria["vdv_history"] == pytest.approx(3**0.25 * v.weighted_rms * day**0.25, rel=0.05)
    assert v.criteria["vdv"] / v.criteria["vdv_history"] == pytest.approx(1.4 / 3**0.25, rel=0.05)
    assert 1.2 < v.criteria["mtvv"] / v.weighted_rms < 2.2  # the largest of 300 one-second rms (seeds 1-3: 1.58-1.76)
    assert 3.0 < v.criteria["crest_factor"] < 5.5
    d = r.as_dict()["axes"]["vertical"]
    assert (d["vdv_history"], d["mtvv"], d["crest_factor"]) == (
        v.criteria["vdv_history"],
        v.criteria["mtvv"],
        v.criteria["crest_factor"],
    )


# --- parameter values as a mapping (params=): a model parameter named as a keyword is still a parameter ---


def _keyword_named_sdof(tmp_path, names):
    path = tmp_path / "kw.toml"
    path.write_text(sdof_model_text(100.0, 40000.0, 400.0, names))
    return symride.load(str(path))


def _white(level=0.5):
    f = np.geomspace(0.05, 80.0, 400)
    return PSD(f, {"z": np.full(f.size, level)}, {"z": "(m/s^2)^2/Hz"}, name="white")


@pytest.mark.parametrize(
    "names",
    [("m", "hours", "fs"), ("method", "seed", "n_freq"), ("duration", "k", "params")],
    ids=["hours-fs", "method-seed-n_freq", "duration-params"],
)
def test_a_parameter_named_as_a_keyword_is_set_through_params(tmp_path, names):
    """Mass, stiffness and damping set through params= (the set's 100 kg, 40 kN/m, 400 Ns/m replaced): the
    natural frequency is sqrt(k/m)/(2 pi), the damping ratio c/(2 sqrt(k m)), and the ride is that of the same
    SDOF with plain names; the keywords keep their meaning (the daily exposure is 2 h)."""
    kw = _keyword_named_sdof(tmp_path, names)
    plain = symride.load(str(_write(tmp_path / "plain.toml", sdof_model_text(100.0, 40000.0, 400.0))))
    values = dict(zip(names, (80.0, 1e5, 900.0)))
    r = assess_ride(kw, _white(), params=values, hours=2.0, n_freq=64)
    ref = assess_ride(plain, _white(), params={"m": 80.0, "k": 1e5, "c": 900.0}, hours=2.0, n_freq=64)
    wn = math.sqrt(1e5 / 80.0)
    zeta = 900.0 / (2 * math.sqrt(1e5 * 80.0))
    assert r.hours == 2.0 and r.modes[0].frequency_hz == pytest.approx(wn / (2 * math.pi), rel=1e-9)
    assert r.modes[0].damping_ratio == pytest.approx(zeta, rel=1e-9)
    assert r.axes["vertical"].weighted_rms == pytest.approx(ref.axes["vertical"].weighted_rms, rel=1e-12)
    assert r.relative_displacement["spring"][2] == pytest.approx(ref.relative_displacement["spring"][2], rel=1e-12)
    assert r.vdv_estimate == pytest.approx(ref.vdv_estimate, rel=1e-12)


def _write(path, text):
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda kw: assess_ride(kw, _white(), hours=2.0, m=90.0), "parameter\\(s\\) fs, hours named as keyword"),
        (lambda kw: assess_ride(kw, _white(), params={"m": 90.0}, m=95.0), "m given both in params= and as keywords"),
        (lambda kw: assess_ride(kw, _white(), params=[("m", 90.0)]), "params must be a mapping"),
        (lambda kw: assess_ride(kw, _white(), params={"hourz": 1.0}), "hourz"),
        (lambda kw: symride.ride_over_speed(kw, "terrain_iso8608_d", [1.0], m=90.0), "named as keyword"),
        (lambda kw: symride.ride_over_speed(kw, "terrain_iso8608_d", [1.0], params=3.0), "params must be a mapping"),
    ],
    ids=[
        "keyword-path-on-a-shadowed-model",
        "both-ways",
        "not-a-mapping",
        "unknown-name",
        "speed-keyword-path",
        "speed-not-a-mapping",
    ],
)
def test_parameter_value_collisions_are_refused(tmp_path, call, message):
    kw = _keyword_named_sdof(tmp_path, ("m", "hours", "fs"))
    with pytest.raises(symride.SymrideError, match=message):
        call(kw)


def test_parameter_keywords_are_deprecated_and_give_the_params_numbers():
    model = symride.load("seat_longitudinal")
    with pytest.warns(DeprecationWarning, match="params="):
        old = assess_ride(model, "silsoe_approx", "optimal", n_freq=64, Kx=9000.0)
    new = assess_ride(model, "silsoe_approx", "optimal", n_freq=64, params={"Kx": 9000.0})
    assert old.axes["longitudinal"].weighted_rms == new.axes["longitudinal"].weighted_rms
    assert (
        new.axes["longitudinal"].weighted_rms
        != assess_ride(model, "silsoe_approx", "optimal", n_freq=64).axes["longitudinal"].weighted_rms
    )
