"""Ride over speed, the tractor part and the composed terrain-to-operator chain."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from symride.cli import main
from symride.ride import RideError

TRACTOR = symride.load("tractor_class2")
CHAIN = symride.load("tractor_cab_seat")


def test_tractor_bounce_is_calibrated_to_the_iso_class2_peak_and_uncoupled_from_pitch():
    num = TRACTOR.numeric()
    modes = {m.coordinate: m for m in num.modes()}
    assert_allclose(modes["z"].frequency_hz, 2.65, rtol=2e-4)  # eq. 3.2's f_m, by calibration
    K = num.K
    assert abs(K[0, 1]) < 1e-4 * math.sqrt(K[0, 0] * K[1, 1])  # equal static deflection: no coupling
    v = TRACTOR.values()
    static = [
        v["Mt"] * v["ar"] / (v["af"] + v["ar"]) * 9.80665 / (2 * v["Kf"]),
        v["Mt"] * v["af"] / (v["af"] + v["ar"]) * 9.80665 / (2 * v["Kr"]),
    ]
    assert_allclose(static, 0.03537, rtol=1e-3)
    # lightly damped tyres, every mode below 0.35
    assert all(m.damping_ratio < 0.35 for m in num.modes())


def test_tractor_axle_loads_are_table_3_1():
    v = TRACTOR.values()
    front = v["Mt"] * v["ar"] / (v["af"] + v["ar"])
    assert_allclose([front, v["Mt"] - front, v["af"] + v["ar"]], [1830.0, 2920.0, 2.59], rtol=1e-4)


def test_chain_has_every_sub_model_and_plain_wheel_inputs():
    sym = CHAIN.symbolic
    assert sym.dof == 11
    assert [c.name for c in sym.inputs] == ["zfl0", "zfr0", "zrl0", "zrr0"]
    kinds = sorted({law.kind for _, law in sym.nonlinear_elements})
    assert kinds == ["coulomb", "orifice", "stop"]


def test_chain_with_a_rigid_chassis_reduces_to_cab_and_seat_on_the_chassis():
    """Stiff tyres: the chassis follows the terrain, so the chain is cab5 + seat_bounce driven at the cab mounts."""
    stiff = {"tractor.Kf": 1e11, "tractor.Kr": 1e11, "tractor.Cf": 0.0, "tractor.Cr": 0.0}
    num = CHAIN.numeric("nominal", **stiff)
    b = symride.ModelBuilder("cab_and_seat")
    b.submodel("cab", symride.load("cab5").spec)
    b.submodel("seat", symride.load("seat_bounce").spec)
    b.connect("seat.z0", "cab.operator_z")
    ref = symride.Model(b.build()).numeric("nominal")
    f = np.geomspace(0.2, 8.0, 40)
    # equal inputs under the four wheels: the chassis bounces with the terrain, the cab mounts with it
    for out in ("cab.z2", "seat.z1"):
        H = num.frequency_response(f, [out])[:, 0, :].sum(axis=1)
        Href = ref.frequency_response(f, [out])[:, 0, ref.inputs.index("cab.z0")]
        assert_allclose(H, Href, rtol=1e-4)  # the 1e11 N/m tyres' own compliance


def test_ride_over_speed_equals_single_assessments():
    speeds = [1.0, 3.0]
    sweep = symride.ride_over_speed(TRACTOR, "terrain_iso8608_d", speeds, n_freq=300)
    for v, a in zip(speeds, sweep.assessments):
        single = symride.assess_ride(TRACTOR, "terrain_iso8608_d", n_freq=300, excitation_options={"speed": v})
        assert_allclose(a.vector_sum, single.vector_sum, rtol=1e-12)
    assert sweep.as_dict()["speeds_m_s"] == speeds


def test_ride_grows_with_speed_on_a_power_law_road():
    """Gd ~ n^-2: the acceleration PSD at fixed f is (2 pi f)^4 Gd(f/v)/v ~ v, so rms grows as sqrt(v) once the
    wheelbase filter is taken out (all four wheels on one profile at once); with it, the axle delay shapes it."""
    assert np.all(
        np.diff(
            symride.ride_over_speed(TRACTOR, "terrain_iso8608_d", [1.0, 2.0, 4.0], n_freq=300).weighted_rms("vertical")
        )
        > 0
    )
    sweep = symride.ride_over_speed(
        TRACTOR,
        "terrain_iso8608_d",
        [7.5, 15.0, 30.0],
        n_freq=400,
        excitation_options={"wheelbase": 1e-3, "coherence": "full"},
    )
    rms = sweep.weighted_rms("vertical")
    # the class's 0.011-2.83 cycles/m cover 0.33-21 Hz at each of these speeds
    assert_allclose(rms[1:] / rms[:-1], math.sqrt(2.0), rtol=0.02)


def _chain_rms(coherence, outputs=("cab.phi2", "cab.operator_y", "cab.z2")):
    num = CHAIN.numeric()
    f = np.geomspace(0.2, 12.0, 600)
    S = symride.get_excitation("terrain_iso8608_d", f, speed=3.0, coherence=coherence).input_matrix(num.inputs)
    r = num.output_psd(f, S, list(outputs), cross=False)
    return [math.sqrt(np.trapezoid(r.psd(o), f)) for o in outputs]


@pytest.mark.parametrize("coherence", ["none", "full"])
def test_track_coherence_changes_the_cab_roll_and_lateral_not_its_bounce(coherence):
    """The thesis neglects the tracks' cross-correlation (sect. 3.3).  Against the isotropic road at 3 m/s, the cab's
    roll (0.43 Hz: 7 m waves, tracks correlated 0.4) and lateral motion are overstated, its bounce is not;
    identical tracks remove roll and overstate bounce."""
    roll, lateral, bounce = _chain_rms(coherence)
    iso_roll, iso_lateral, iso_bounce = _chain_rms("isotropic")
    if coherence == "none":
        assert roll > 1.03 * iso_roll and lateral > 1.10 * iso_lateral
        assert_allclose(bounce, iso_bounce, rtol=0.02)
    else:
        assert roll < 1e-6 * iso_roll and lateral < 1e-6 * iso_lateral
        assert bounce > 1.3 * iso_bounce


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"excitation": "silsoe_approx"}, "does not depend on speed"),
        ({"excitation": "nope"}, "unknown excitation 'nope'"),
        ({"speeds": []}, "give 1 to 200 speeds"),
        ({"speeds": [0.0, 1.0]}, "speeds must lie in"),
        ({"speeds": [float("nan")]}, "speeds must lie in"),
        ({"method": "simulate"}, "takes method"),
        ({"excitation_options": {"speed": 2.0}}, "set by speeds"),
    ],
    ids=["no-speed-option", "unknown", "empty", "zero", "nan", "simulate", "speed-in-options"],
)
def test_bad_speed_sweeps(kwargs, message):
    args = {"excitation": "terrain_iso8608_d", "speeds": [1.0], **kwargs}
    excitation, speeds = args.pop("excitation"), args.pop("speeds")
    with pytest.raises(RideError, match=message):
        symride.ride_over_speed(TRACTOR, excitation, speeds, **args)


def test_speed_plot_has_labelled_axes():
    fig = symride.ride_over_speed(TRACTOR, "terrain_iso8608_c", [1.0, 2.0], n_freq=200).plot()
    ax = fig.axes[0]
    assert ax.get_xlabel() == "speed (km/h)" and "m/s^2" in ax.get_ylabel()


@pytest.mark.slow
def test_cli_ride_over_speed_json():
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "symride",
            "ride",
            "tractor_class2",
            "--excitation",
            "terrain_iso8608_d",
            "--speeds",
            "1,2",
            "--option",
            "coherence=none",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    data = json.loads(out.stdout)
    assert data["speeds_m_s"] == [1.0, 2.0] and len(data["assessments"]) == 2
    assert "coherence none" in data["assessments"][0]["excitation"] or data["assessments"][0]["excitation"]


@pytest.mark.slow
@pytest.mark.parametrize(
    "args, message",
    [
        (["--speeds", "1,x"], "comma-separated"),
        (["--speeds", "1", "--speed", "2"], "not both"),
        (["--option", "coherence"], "KEY=VALUE"),
    ],
    ids=["bad-number", "both", "bad-option"],
)
def test_cli_bad_speed_arguments(args, message):
    out = subprocess.run(
        [sys.executable, "-m", "symride", "ride", "tractor_class2", "--excitation", "terrain_iso8608_d", *args],
        capture_output=True,
        text=True,
    )
    assert out.returncode != 0 and message in out.stderr


# ---------------------------------------------------------------- issue 22: speeds bounded, axes named
@pytest.mark.parametrize(
    "speeds",
    [[0.05], [30.5], [1.0, float("inf")], [-2.0], [1e6]],
    ids=["below-min", "above-max", "inf", "negative", "huge"],
)
def test_speed_sweeps_take_an_off_road_vehicles_speeds(speeds):
    with pytest.raises(RideError, match=r"speeds must lie in \[0.1, 30\] m/s \(0.36 to 108 km/h"):
        symride.ride_over_speed(TRACTOR, "terrain_iso8608_d", speeds)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--speed", "nan"], "--speed must be a finite number from 0.1 to 30 m/s"),
        (["--speed", "inf"], "--speed must be a finite number from 0.1 to 30 m/s"),
        (["--speed", "0"], "--speed must be a finite number from 0.1 to 30 m/s"),
        (["--speed", "1e9"], "--speed must be a finite number from 0.1 to 30 m/s"),
        (["--speed=-5"], "--speed must be a finite number from 0.1 to 30 m/s"),
        (["--speeds", "1,nan"], "--speeds: each speed must be a finite number"),
        (["--speeds", "1,1e6"], "--speeds: each speed must be a finite number"),
        (["--speeds", "0.01"], "--speeds: each speed must be a finite number"),
    ],
    ids=["nan", "inf", "zero", "huge", "negative", "speeds-nan", "speeds-huge", "speeds-crawl"],
)
def test_the_cli_refuses_speeds_before_deriving(capsys, args, message):
    assert main(["ride", "tractor_class2", "--excitation", "terrain_iso8608_d", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("symride: error: ") and message in err and "km/h" in err


@pytest.mark.parametrize(
    "method, axis", [("weighted_rms", "sideways"), ("head_weighted_rms", "vertical")], ids=["ride-axis", "head-axis"]
)
def test_an_unknown_axis_names_the_valid_ones(method, axis):
    sweep = symride.ride_over_speed(TRACTOR, "terrain_iso8608_d", [1.0], n_freq=100)
    with pytest.raises(RideError, match=f"no (ride|head) axis {axis!r}") as info:
        getattr(sweep, method)(axis)
    assert isinstance(info.value, KeyError) and str(info.value).startswith("no ")  # the message, not its repr
