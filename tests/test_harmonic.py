"""harmonic_transmissibility: the library road of `symride harmonic` (method choice, units, payload)."""

import json
import math

import numpy as np
import pytest

import symride
from conftest import sdof_model_text
from symride.cli import main
from symride.harmonic import HarmonicError, harmonic_transmissibility

M, K, C = 100.0, 40000.0, 400.0


@pytest.fixture(scope="module")
def sdof(tmp_path_factory):
    path = tmp_path_factory.mktemp("harmonic") / "sdof.toml"
    path.write_text(sdof_model_text(M, K, C))
    return symride.load(str(path))


@pytest.mark.parametrize("ratio", [0.1, 0.7, 1.0, 1.3, 5.0], ids=["r0.1", "r0.7", "resonance", "r1.3", "r5"])
def test_linear_transmissibility_is_the_closed_form(sdof, ratio):
    """|T| = |k + i c w| / |k - m w^2 + i c w| of a mass on a spring and a damper."""
    f = ratio * math.sqrt(K / M) / (2 * math.pi)
    w = 2 * math.pi * f
    r = harmonic_transmissibility(sdof, "z0", "z1", [f], 1.0)
    assert r.method == "linear" and r.units["transmissibility_unit"] == "-"
    assert r.transmissibility[0] == pytest.approx(abs(K + 1j * C * w) / abs(K - M * w**2 + 1j * C * w), rel=1e-10)


def test_params_and_a_displacement_amplitude(sdof):
    """params= replaces the set's stiffness (the peak moves to sqrt(k/m)); a displacement X gives X w^2."""
    f = np.geomspace(0.5, 8.0, 40)
    r = harmonic_transmissibility(sdof, "z0", "spring", f, 0.01, params={"k": 4 * K}, amplitude_kind="displacement")
    assert np.allclose(r.acceleration_amplitude, 0.01 * (2 * np.pi * f) ** 2, rtol=1e-12)
    assert r.units == {"input_unit": "m/s^2", "amplitude_unit": "m", "transmissibility_unit": "-"}
    zeta = C / (2 * math.sqrt(4 * K * M))
    assert r.peak["frequency_hz"] == pytest.approx(
        math.sqrt(4 * K / M) / (2 * math.pi) / math.sqrt(1 - 2 * zeta**2), rel=1e-4
    )


@pytest.mark.parametrize(
    ("model", "method", "control", "expected"),
    [
        ("cab5", "auto", None, "linear"),
        ("seat_bounce", "auto", None, "eqlin"),
        ("seat_onoff", "auto", None, "eqlin"),
        ("seat_onoff", "auto", "scheme1", "simulate"),
        ("seat_bounce", "linear", None, "linear"),
        ("cab5", "simulate", None, "simulate"),
    ],
    ids=["linear-model", "friction-seat", "semi-active", "controlled", "linear-asked", "simulate-asked"],
)
def test_the_method_is_chosen_once(model, method, control, expected):
    m = symride.load(model)
    inp, out = ("z0", "z1") if model != "cab5" else ("z0", "z2")
    r = harmonic_transmissibility(m, inp, out, [1.0, 2.0], 1.0, "optimal", method=method, control=control)
    assert r.method == expected
    assert ("ignored_nonlinear" in r.details) == (expected == "linear" and bool(m.numeric("optimal").nonlinear_laws))


@pytest.mark.parametrize(
    ("model", "inp", "out", "unit"),
    [("seat_roll", "phi0", "phi1", "-"), ("cab5", "phi0", "operator_y", "m/rad"), ("cab5", "z0", "z2", "-")],
    ids=["rotation-rotation", "rotation-translation", "translation"],
)
def test_units_follow_the_input_and_output_quantities(model, inp, out, unit):
    r = harmonic_transmissibility(symride.load(model), inp, out, [1.0], 1.0, "optimal", method="linear")
    assert r.units["transmissibility_unit"] == unit


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"amplitude": 0.0}, "amplitude must be"),
        ({"amplitude": float("nan")}, "amplitude must be"),
        ({"amplitude": True}, "amplitude must be"),
        ({"amplitude": 2e4}, "amplitude must be"),
        ({"amplitude": 1.0, "amplitude_kind": "displacement", "freqs_hz": [100.0]}, "base acceleration of"),
        ({"freqs_hz": []}, "frequencies must be"),
        ({"freqs_hz": [-1.0]}, "frequencies must be"),
        ({"freqs_hz": [float("inf")]}, "frequencies must be"),
        ({"input": "q0"}, "no input 'q0' \\(valid: z0\\)"),
        ({"output": "zz"}, "no output 'zz'"),
        ({"control": "scheme1"}, "needs a semi-active damper"),
        ({"model": "seat_onoff", "control": "scheme1", "method": "eqlin"}, "applies to method simulate"),
        (
            {"model": "seat_onoff", "control": "scheme3", "method": "simulate"},
            "valid: passive, skyhook, scheme1, scheme2",
        ),
        ({"method": "exact"}, "unknown method 'exact' \\(valid: auto, linear, eqlin, simulate\\)"),
        ({"amplitude_kind": "velocity"}, "valid: acceleration, displacement"),
        ({"params": {"Kzz": 1.0}}, "Kzz"),
    ],
    ids=[
        "zero",
        "nan",
        "bool",
        "huge",
        "displacement-huge",
        "no-freqs",
        "negative-freq",
        "inf-freq",
        "input",
        "output",
        "control-no-semi",
        "control-eqlin",
        "control-unknown",
        "method",
        "kind",
        "unknown-param",
    ],
)
def test_bad_harmonic_inputs_are_refused(kwargs, message):
    args = {"model": "seat_bounce", "input": "z0", "output": "z1", "freqs_hz": [1.0], "amplitude": 1.0, **kwargs}
    model = symride.load(args.pop("model"))
    with pytest.raises(symride.SymrideError, match=message):
        harmonic_transmissibility(
            model, args.pop("input"), args.pop("output"), args.pop("freqs_hz"), args.pop("amplitude"), "optimal", **args
        )


@pytest.mark.parametrize(
    ("model", "inp", "out", "method", "name", "value"),
    [
        ("cab5", "z0", "z2", "linear", "K1", 9000.0),
        ("seat_longitudinal", "x0", "x1", "eqlin", "Kx", 9000.0),
        ("seat_onoff", "z0", "z1", "simulate", "Cz", 2500.0),
    ],
    ids=["linear", "eqlin", "simulate"],
)
def test_the_command_line_prints_the_library_document(capsys, model, inp, out, method, name, value):
    code = main(
        [
            "harmonic",
            model,
            "--input",
            inp,
            "--output",
            out,
            "--freqs",
            "0.5:3:5",
            "--amplitude",
            "1",
            "--method",
            method,
            "--params",
            "optimal",
            "--set",
            f"{name}={value}",
            "--json",
        ]
    )
    assert code == 0
    cli = json.loads(capsys.readouterr().out)
    lib = harmonic_transmissibility(
        symride.load(model), inp, out, np.geomspace(0.5, 3, 5), 1.0, "optimal", params={name: value}, method=method
    )
    assert cli == json.loads(json.dumps(lib.as_dict())) and cli["method"] == method


def test_harmonic_error_is_a_value_error():
    assert issubclass(HarmonicError, ValueError) and issubclass(HarmonicError, symride.SymrideError)
