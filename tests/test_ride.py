"""Ride assessment: consistency with the linear response, the criteria and the model's [ride] section."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
import symride.cli
import symride.modelfile.loader
from symride.criteria import iso2631_1985 as iso85
from symride.criteria import iso2631_1997 as iso97
from symride.excitation.library import get_excitation
from symride.ride import RideError, assess_ride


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


def test_seat_value_is_the_ratio_of_weighted_rms(model_i):
    r = assess_ride(model_i, "silsoe_approx", "optimal")
    v = r.axes["vertical"]
    num = model_i.numeric("optimal")
    S_in = get_excitation("silsoe_approx").input_matrix(num.inputs, v.freqs_hz)
    floor = num.output_psd(v.freqs_hz, S_in, ["seat_floor_z"]).psd("seat_floor_z")
    expected = iso97.weighted_rms_from_psd("Wk", v.freqs_hz, v.psd) / iso97.weighted_rms_from_psd("Wk", v.freqs_hz, floor)
    assert v.seat_value == pytest.approx(expected, rel=1e-12)
    assert 0 < v.seat_value < 1                              # the suspension seat isolates at Silsoe frequencies


def test_exposure_and_health_are_consistent(model_i):
    r = assess_ride(model_i, "silsoe_approx", "optimal", hours=4.0)
    for axis in ("vertical", "longitudinal", "lateral"):
        a = r.axes[axis]
        crit = "vertical" if axis == "vertical" else "horizontal"
        assert a.exposure.status == "within"
        assert np.nanmax(a.weighted_band_rms) == pytest.approx(iso85.flat_level(crit, a.exposure.hours), rel=1e-9)
    expected = math.sqrt((1.4 * r.axes["longitudinal"].weighted_rms) ** 2 + (1.4 * r.axes["lateral"].weighted_rms) ** 2
                         + r.axes["vertical"].weighted_rms ** 2)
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
    assert unit == "m^2/Hz" and rms == pytest.approx(math.sqrt(np.trapezoid(d, f)))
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


@pytest.mark.parametrize("call, error, message", [
    (lambda m: assess_ride(symride.load("seat_roll"), "iso_tractor_class2"), RideError, "drives none of the inputs"),
    (lambda m: assess_ride(m, "silsoe_approx", hours=0.0), ValueError, "positive number of hours"),
    (lambda m: assess_ride(m, "silsoe_approx", hours=48.0), ValueError, "10 min to 24 h"),
    (lambda m: assess_ride(m, "nope"), ValueError, "unknown excitation"),
    (lambda m: assess_ride(m, "silsoe_approx", "best"), ValueError, "no parameter set 'best'"),
], ids=["no-matching-axis", "zero-hours", "long-exposure", "unknown-excitation", "unknown-set"])
def test_bad_input(model_i, call, error, message):
    with pytest.raises(error, match=message):
        call(model_i)


def test_model_without_ride_section():
    b = symride.ModelBuilder("bare")
    b.coordinate("x"); b.input("x0"); b.parameter("m", "mass"); b.parameter("k", "stiffness")
    b.body("b", mass="m", translation=["x"]); b.link("l", "x - x0", spring="k")
    b.parameter_set("nominal", {"m": 1.0, "k": 1.0})
    with pytest.raises(RideError, match="no \\[ride\\] section"):
        assess_ride(symride.Model(b.build()), "iso_tractor_class2")


def test_ride_section_is_validated():
    text = open(symride.load("seat_onoff").source).read().replace('operator = { vertical = "z1" }',
                                                                   'operator = { upward = "zz" }')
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


@pytest.mark.parametrize(("name", "expected"), [("seat_bounce", "eqlin"), ("seat_onoff", "eqlin"),
                                                ("cab5", "linear"), ("seat_lateral", "eqlin"),
                                                ("cab_seat_bounce", "linear")])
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
    assert_allclose(r.axes["vertical"].rms, lin.axes["vertical"].rms, rtol=0.25)   # Gaussian linearization vs integration


@pytest.mark.parametrize(("option", "value", "message"), [
    ("duration", 1e9, "duration must lie"), ("fs", 1e7, "fs must lie"), ("seed", -1, "seed must be"),
    ("n_freq", 10**8, "n_freq must be"), ("method", "fast", "unknown method"),
], ids=["duration", "fs", "seed", "n_freq", "method"])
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
    assert symride.cli.main(["ride", "seat_roll", "--excitation", "silsoe_approx", "--params", "optimal",
                             "--json"]) == 0
    assert "symride: warning: seat_roll: lightly damped mode" in capsys.readouterr().err
    well_damped = assess_ride(symride.load("cab_seat_bounce"), "silsoe_approx", "optimal", n_freq=200)
    assert well_damped.warnings == []
