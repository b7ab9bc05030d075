"""The command-line contract of SPEC section 7 (in process, plus one real subprocess)."""

import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import (
    BUNDLED,
    BUNDLED_REPORT_GROUP,
    CAB_MODELS,
    PEAK_SEAT_FN,
    deflection_peak,
    peak_seat,
    transmissibility_peak,
)
from symride.cli import main
from symride.cli_studies import SWEEP_NOISE, _print_sweep
from symride.design.sweep import SweepResult, one_at_a_time


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def jrun(capsys, *args):
    code, out, err = run(capsys, *args, "--json")
    assert code == 0, err
    return json.loads(out)


def test_models(capsys):
    data = jrun(capsys, "models")
    assert [m["name"] for m in data["models"]] == sorted(BUNDLED)
    assert {m["name"]: m["dof"] for m in data["models"]}["cab_seat_bounce_roll"] == 7


@pytest.mark.parametrize("name", BUNDLED)
def test_show_json_shapes(capsys, name):
    d = jrun(capsys, "show", name)
    n, m = len(d["coordinates"]), len(d["inputs"])
    for key in ("M", "C", "K"):
        assert len(d[key]) == n and all(len(r) == n for r in d[key])
    for key in ("Cf", "Kf"):
        assert len(d[key]) == n and all(len(r) == m for r in d[key])
    assert {"nominal", "optimal"} <= set(d["parameter_sets"])
    assert all(set(x) >= {"name", "kind", "deflection"} for x in d["nonlinear"])


def test_show_nonlinear_entries(capsys):
    d = jrun(capsys, "show", "seat_bounce")
    assert [(x["name"], x["kind"]) for x in d["nonlinear"]] == [
        ("suspension", "coulomb"),
        ("suspension", "orifice"),
        ("suspension", "stop"),
    ]
    assert d["nonlinear"][0]["deflection"] == "-z0 + zs"


def test_show_latex(capsys):
    code, out, _ = run(capsys, "show", "cab5", "--latex")
    assert code == 0 and "\\ddot{z}_{2}" in out and "\\begin{align*}" in out


@pytest.mark.parametrize("name", CAB_MODELS)
def test_matrices_symmetric(capsys, name):
    d = jrun(capsys, "matrices", name, "--params", "optimal")
    for key in ("M", "K", "C"):
        mat = d[key]
        assert all(
            abs(mat[i][j] - mat[j][i]) <= 1e-9 * (1 + abs(mat[i][j])) for i in range(len(mat)) for j in range(len(mat))
        )


def test_matrices_set_override(capsys):
    d = jrun(capsys, "matrices", "cab5", "--params", "optimal", "--set", "K1=9000", "--set", "K2=1000")
    assert d["K"][0][0] == pytest.approx(9000 + 1000 + 2 * 8000)


def test_modes(capsys):
    d = jrun(capsys, "modes", "cab5", "--params", "optimal")
    fs = [m["frequency_hz"] for m in d["modes"]]
    assert len(fs) == 5 and fs == sorted(fs)
    assert all(m["damping_ratio"] > 0 for m in d["modes"])
    assert [m["coordinate"] for m in d["modes"]] == ["phi2", "theta2", "y2", "z2", "x2"]


def test_harmonic_linear_low_frequency(capsys):
    d = jrun(
        capsys,
        "harmonic",
        "cab5",
        "--input",
        "z0",
        "--output",
        "z2",
        "--freqs",
        "0.01,0.02",
        "--amplitude",
        "1",
        "--method",
        "linear",
        "--params",
        "optimal",
    )
    assert all(abs(x - 1) < 0.02 for x in d["transmissibility"])
    assert d["frequency_hz"] == [0.01, 0.02]


def test_harmonic_frequency_range_syntax(capsys):
    d = jrun(
        capsys,
        "harmonic",
        "cab_seat_bounce",
        "--input",
        "z0",
        "--output",
        "seat",
        "--freqs",
        "0.5:5:10",
        "--amplitude",
        "2",
    )
    assert len(d["frequency_hz"]) == 10 and d["frequency_hz"][0] == pytest.approx(0.5)


def test_harmonic_linear_notes_ignored_nonlinear_laws(capsys):
    code, out, err = run(
        capsys,
        "harmonic",
        "seat_bounce",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        "1,2",
        "--amplitude",
        "1",
        "--method",
        "linear",
        "--json",
    )
    assert code == 0 and "ignores the nonlinear laws" in err
    assert {x["kind"] for x in json.loads(out)["ignored_nonlinear"]} == {"coulomb", "orifice", "stop"}


@pytest.mark.parametrize(
    "args, message",
    [
        (["modes", "cab5", "--set", "NoSuchParam=1"], "valid: Mc, Ithc, Iphc, h2, a1, a2, b1, b2, K1"),
        (["modes", "no_such_model"], "valid: cab5, cab_seat_bounce"),
        (["modes", "cab5", "--set", "K1=nan"], "must be finite"),
        (["modes", "cab5", "--set", "K1"], "NAME=VALUE"),
        (["modes", "cab5", "--set", "K1=1e3x"], "plain number"),
        (["modes", "cab5", "--set", "Mc=0"], "Mc must be > 0"),
        (["modes", "cab5", "--params", "best"], "no parameter set 'best'"),
        (["harmonic", "cab5", "--input", "q0", "--output", "z2", "--freqs", "1", "--amplitude", "1"], "valid: z0"),
        (["harmonic", "cab5", "--input", "z0", "--output", "zz", "--freqs", "1", "--amplitude", "1"], "valid: z2"),
        (
            ["harmonic", "cab5", "--input", "z0", "--output", "z2", "--freqs", "-1", "--amplitude", "1"],
            "> 0 and <= 10000 Hz",
        ),
        (["harmonic", "cab5", "--input", "z0", "--output", "z2", "--freqs", "1", "--amplitude", "0"], "amplitude"),
        (
            [
                "harmonic",
                "seat_onoff",
                "--input",
                "z0",
                "--output",
                "z1",
                "--freqs",
                "1",
                "--amplitude",
                "5",
                "--method",
                "simulate",
                "--control",
                "scheme3",
            ],
            "valid: passive, skyhook, scheme1, scheme2",
        ),
        (
            [
                "harmonic",
                "seat_bounce",
                "--input",
                "z0",
                "--output",
                "z1",
                "--freqs",
                "1",
                "--amplitude",
                "5",
                "--method",
                "simulate",
                "--control",
                "scheme1",
            ],
            "needs a semi-active damper",
        ),
        (
            [
                "harmonic",
                "seat_onoff",
                "--input",
                "z0",
                "--output",
                "z1",
                "--freqs",
                "0",
                "--amplitude",
                "5",
                "--method",
                "eqlin",
            ],
            "> 0 and <= 10000 Hz",
        ),
        (["limits", "--axis", "sideways", "--hours", "4"], "valid: vertical, horizontal"),
        (["limits", "--axis", "vertical", "--hours", "0"], "positive number of hours"),
        (["limits", "--axis", "vertical", "--hours", "30"], "outside ISO 2631 (1985)"),
        (["limits", "--standard", "iso2631-1974", "--hours", "4"], "valid: iso2631-1985"),
        (["limits", "--boundary", "pain", "--hours", "4"], "valid: fdp, exposure, comfort"),
        (["ride", "cab5", "--excitation", "nope"], "unknown excitation 'nope'"),
        (["ride", "cab5", "--excitation", "silsoe_approx", "--hours", "-1"], "positive number of hours"),
        (["ride", "cab5", "--excitation", "silsoe_approx", "--method", "fast"], "valid: auto, linear, eqlin, simulate"),
        (
            ["ride", "cab5", "--excitation", "iso8608_c", "--speed", "-3"],
            "speed must be a finite number from 0.1 to 30 m/s",
        ),
    ],
    ids=[
        "unknown-param",
        "unknown-model",
        "nan",
        "no-equals",
        "not-a-number",
        "zero-mass",
        "unknown-set",
        "unknown-input",
        "unknown-output",
        "negative-freq",
        "zero-amplitude",
        "control-law",
        "control-no-semi",
        "eqlin-zero-freq",
        "limits-axis",
        "limits-hours-zero",
        "limits-hours-long",
        "limits-standard",
        "limits-boundary",
        "ride-excitation",
        "ride-hours",
        "ride-method",
        "ride-speed",
    ],
)
def test_errors_go_to_stderr_with_nonzero_exit(capsys, args, message):
    code, out, err = run(capsys, *args, "--json")
    assert code != 0 and out == ""
    assert message in err and err.startswith("symride: error:")


def test_harmonic_simulate_semi_active_contract(capsys):
    d = jrun(
        capsys,
        "harmonic",
        "seat_onoff",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        "1.5,3.0",
        "--amplitude",
        "5",
        "--method",
        "simulate",
        "--control",
        "scheme2",
        "--params",
        "optimal",
    )
    for key in ("transmissibility", "peak_on", "peak_off"):
        assert len(d[key]) == 2 and all(math.isfinite(x) and x > 0 for x in d[key])
    assert all(d["converged"])
    assert d["transmissibility"] == [max(a, b) for a, b in zip(d["peak_on"], d["peak_off"])]


@pytest.mark.parametrize("amplitude, locked", [(0.1, True), (1.0, False)], ids=["below-friction", "above"])
def test_harmonic_eqlin_lockup(capsys, amplitude, locked):
    """Friction in parallel with the spring holds the seat while M A < F (89.5 kg x A vs 20 N)."""
    d = jrun(
        capsys,
        "harmonic",
        "seat_longitudinal",
        "--input",
        "x0",
        "--output",
        "x1",
        "--freqs",
        "0.2,1.46",
        "--amplitude",
        str(amplitude),
        "--method",
        "eqlin",
        "--params",
        "optimal",
    )
    assert d["locked"] == [locked, locked] and d["status"] == "converged"
    if locked:
        assert d["transmissibility"] == pytest.approx([1.0, 1.0], abs=1e-6)  # moves with the floor


HARMONIC_ZETAS = {"light": 0.02, "low": 1.5e-3, "near_undamped": 1e-4}


@pytest.fixture(scope="module")
def harmonic_seat(tmp_path_factory):
    """The 1-DOF peak seat, linear, and with a friction slide of 1e-6 N (equivalent linearization)."""
    folder = tmp_path_factory.mktemp("harmonic")
    linear = peak_seat(folder / "peak_seat.toml", HARMONIC_ZETAS)
    friction = peak_seat(folder / "friction_peak_seat.toml", HARMONIC_ZETAS, F=1e-6, name="friction_peak_seat")
    return {"linear": linear.source, "eqlin": friction.source}


@pytest.mark.parametrize("n", [50, 5000], ids=["50pts", "5000pts"])
@pytest.mark.parametrize("method", ["linear", "eqlin"], ids=["linear", "eqlin"])
@pytest.mark.parametrize("set_name", list(HARMONIC_ZETAS), ids=list(HARMONIC_ZETAS))
@pytest.mark.parametrize(
    "output, closed",
    [("z1", transmissibility_peak), ("suspension", deflection_peak)],
    ids=["absolute", "relative-displacement"],
)
def test_harmonic_peak_is_the_closed_form(capsys, harmonic_seat, set_name, method, output, closed, n):
    """`harmonic --json` adds "peak": the continuous curve's maximum over the listed band (the linearization
    solved again between the listed frequencies), with the largest listed value beside it; a near-undamped
    mode flags it and warns on stderr."""
    zeta = HARMONIC_ZETAS[set_name]
    code, out, err = run(
        capsys,
        "harmonic",
        harmonic_seat[method],
        "--input",
        "z0",
        "--output",
        output,
        "--freqs",
        f"0.1:20:{n}",
        "--amplitude",
        "2",
        "--method",
        method,
        "--params",
        set_name,
        "--json",
    )
    assert code == 0, err
    peak = json.loads(out)["peak"]
    r, value = closed(zeta)
    assert peak["value"] == pytest.approx(value, rel=1e-6)
    assert peak["frequency_hz"] == pytest.approx(r * PEAK_SEAT_FN, rel=1e-4)
    assert peak["refined"] and peak["largest_listed"] <= peak["value"] * (1 + 1e-12)
    assert peak["unbounded"] == (zeta < 1e-3) == ("near-undamped" in err)


@pytest.mark.parametrize("freqs", ["0.1:20:60", "0.1:20:400", "1.3:1.5:7"], ids=["60pts", "400pts", "7pts-near"])
def test_harmonic_eqlin_peak_and_upper_branch_of_the_bounce_seat(capsys, freqs):
    """The bounce seat at 2 m/s^2: the solver's curve ends in a jump at 1.36672 Hz (6.27368); the upper stable
    branch beyond it peaks at 6.65831 (1.41662 Hz); both the same on any grid (a scan: 6.6583071)."""
    d = jrun(
        capsys,
        "harmonic",
        "seat_bounce",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        freqs,
        "--amplitude",
        "2",
        "--params",
        "optimal",
    )
    assert d["peak"]["value"] == pytest.approx(6.2736794, rel=1e-7)
    assert d["peak"]["upper_branch"]["value"] == pytest.approx(6.6583071, rel=1e-7)
    assert d["peak"]["upper_branch"]["frequency_hz"] == pytest.approx(1.41662, abs=1e-4)


@pytest.mark.parametrize("method", ["linear", "eqlin"], ids=["linear", "eqlin"])
@pytest.mark.parametrize("freqs", ["3,0.5,1.2,2.6,1.9", "0.5:3:4000"], ids=["unsorted-list", "range-4000"])
def test_harmonic_peak_under_a_displacement_amplitude(capsys, harmonic_seat, method, freqs):
    """A constant displacement amplitude (the linearization solved again at that displacement) on a list in
    any order: the closed-form deflection peak over the band the frequencies span."""
    d = jrun(
        capsys,
        "harmonic",
        harmonic_seat[method],
        "--input",
        "z0",
        "--output",
        "suspension",
        "--freqs",
        freqs,
        "--amplitude",
        "0.01",
        "--amplitude-kind",
        "displacement",
        "--method",
        method,
        "--params",
        "light",
    )
    r, value = deflection_peak(HARMONIC_ZETAS["light"])
    assert d["peak"]["value"] == pytest.approx(value, rel=1e-6)
    assert d["peak"]["frequency_hz"] == pytest.approx(r * PEAK_SEAT_FN, rel=1e-4)
    assert d["peak"]["largest_listed"] == max(d["transmissibility"])


def test_harmonic_peak_text_and_a_simulated_sample(capsys):
    """The text output states the refined peak and the largest listed value; an integration's peak is a
    sample of the listed frequencies, said so, with its neighbours."""
    code, out, err = run(
        capsys,
        "harmonic",
        "seat_bounce",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        "0.1:20:60",
        "--amplitude",
        "2",
        "--params",
        "optimal",
    )
    assert code == 0, err
    assert re.search(
        r"peak \|T\| 6\.2736\d at 1\.3667\d Hz: the maximum of the continuous curve over 0\.1-20 Hz "
        r"\(largest listed 6\.09899",
        out,
    ), out
    assert "upper stable branch (a jump; an upward sweep follows it): |T| 6.65831 at 1.41662 Hz" in out
    d = jrun(
        capsys,
        "harmonic",
        "seat_onoff",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        "3.0,1.5,2.0",
        "--amplitude",
        "5",
        "--method",
        "simulate",
        "--params",
        "optimal",
    )
    i = int(np.argmax(d["transmissibility"]))
    assert d["peak"]["refined"] is False and d["peak"]["value"] == d["transmissibility"][i]
    assert d["peak"]["frequency_hz"] == d["frequency_hz"][i]
    assert d["peak"]["bracket_hz"] == {1.5: [1.5, 2.0], 2.0: [1.5, 3.0], 3.0: [2.0, 3.0]}[d["frequency_hz"][i]]


def test_limits_contract(capsys):
    d = jrun(capsys, "limits", "--standard", "iso2631-1985", "--axis", "vertical", "--hours", "4")
    pairs = dict(zip(d["center_hz"], d["rms_limit"]))
    assert d["center_hz"][0] == 1.0 and d["center_hz"][-1] == 80.0 and len(d["center_hz"]) == 20
    assert pairs[5.0] == pytest.approx(0.53, abs=1e-3)
    assert d["psd_limit"][6] == pytest.approx(0.53**2 / (0.23 * 4.0), rel=1e-3)


def test_excitations_list(capsys):
    names = {x["name"]: x for x in jrun(capsys, "excitations")["excitations"]}
    assert {"silsoe_approx", "iso_tractor_class2", "em1", "ag3", "iso8608_c"} <= set(names)
    assert names["silsoe_approx"]["axes"] == ["z", "x", "y", "theta", "phi"]
    assert names["iso8608_c"]["options"]["speed"] == pytest.approx(12 / 3.6)


def test_ride_json(capsys):
    d = jrun(capsys, "ride", "cab_seat_bounce", "--excitation", "silsoe_approx", "--params", "optimal")
    assert set(d["axes"]) == {"vertical", "longitudinal", "lateral", "pitch", "roll"}
    v = d["axes"]["vertical"]
    assert v["output"] == "z1" and v["weighting_1997"] == "Wk" and 0 < v["seat_value"] < 1
    assert v["allowable_exposure_hours"] > 0 and len(v["band_center_hz"]) == 20
    assert d["health_caution_zone"]["assessment"] in ("below", "within", "above")


def test_ride_with_a_psd_file(capsys, tmp_path):
    path = tmp_path / "floor.psd"
    path.write_text("# units: Hz, (m/s^2)^2/Hz\nf, z\n0.5, 0.1\n2.0, 1.0\n10.0, 0.05\n")
    d = jrun(capsys, "ride", "seat_bounce", "--excitation", str(path))
    assert d["excitation"] == "floor" and d["axes"]["vertical"]["rms"] > 0


@pytest.mark.slow
@pytest.mark.xdist_group(BUNDLED_REPORT_GROUP)
def test_report_writes_pages(capsys, tmp_path, bundled_report_cache):
    """Models on the command line: their pages and the index; after the bundled report (the README's quick
    start), from the report cache."""
    code, out, err = run(capsys, "report", "seat_onoff", "cab5", "--out", str(tmp_path / "r"), "--json")
    assert code == 0, err
    assert json.loads(out)["pages_cached"] == 2
    names = {p.name for p in (tmp_path / "r").iterdir()}
    assert sorted(n for n in names if n.endswith(".html")) == ["cab5.html", "index.html", "seat_onoff.html"]
    assert {".symride-report", "report.json", "comparison.csv", "cab5.tex", "cab5-modes.csv"} <= names


RECIPE = """title = "lateral seat"
models = ["seat_lateral"]
sets = ["optimal"]
n_freq = 20
excitations = ["thesis_fit"]
analyses = ["modes", "ride"]
vary = { My = [70, 90] }
"""


@pytest.mark.slow
def test_report_runs_a_recipe_given_as_argument_then_from_the_cache(capsys, tmp_path):
    recipe = tmp_path / "study.toml"
    recipe.write_text(
        RECIPE.replace("vary = { My = [70, 90] }", "").replace('["seat_lateral"]', '["seat_lateral", "seat_bounce"]')
    )
    out = str(tmp_path / "r")
    first = jrun(capsys, "report", str(recipe), "--out", out, "--jobs", "1")
    assert first["variants"] == ["seat_lateral", "seat_bounce"] and first["pages_computed"] == 2
    second = jrun(capsys, "report", str(recipe), "--out", out)
    assert second["pages_cached"] == 2 and second["pages_computed"] == 0
    third = jrun(capsys, "report", str(recipe), "seat_lateral", "--out", out, "--no-cache", "--set", "My=80")
    assert third["pages_computed"] == 1
    data = json.loads((tmp_path / "r" / "report.json").read_text())
    assert data["recipe"]["overrides"] == {"My": 80.0}
    assert [v["overrides"] for v in data["variants"]] == [{"My": 80.0}]


@pytest.mark.slow
def test_report_models_on_the_command_line_replace_the_recipes(capsys, tmp_path):
    recipe = tmp_path / "study.toml"
    recipe.write_text(RECIPE)
    d = jrun(capsys, "report", str(recipe), "--out", str(tmp_path / "r"), "--jobs", "1")
    assert d["variants"] == ["seat_lateral (My=70)", "seat_lateral (My=90)"]
    recipe.write_text(RECIPE.replace("vary = { My = [70, 90] }", ""))
    d = jrun(capsys, "report", str(recipe), "seat_bounce", "--out", str(tmp_path / "r"), "--jobs", "1")
    assert d["variants"] == ["seat_bounce"]


@pytest.mark.parametrize(
    "extra, match",
    [
        (["--jobs", "-1"], "--jobs must be from 0"),
        (["--set", "Kq=1"], "--set 'Kq': not a parameter of model 'seat_lateral'"),
        (["SECOND"], "one recipe per report, got 2"),
    ],
    ids=["jobs", "set", "two-recipes"],
)
def test_report_bad_arguments_write_nothing(capsys, tmp_path, extra, match):
    recipe = tmp_path / "study.toml"
    recipe.write_text(RECIPE)
    (tmp_path / "second.toml").write_text(RECIPE)
    extra = [str(tmp_path / "second.toml") if e == "SECOND" else e for e in extra]
    code, _, err = run(capsys, "report", str(recipe), *extra, "--out", str(tmp_path / "r"))
    assert code == 2 and re.search(match, err), err
    assert not (tmp_path / "r").exists()


def test_report_unknown_model_writes_nothing(capsys, tmp_path):
    code, _, err = run(capsys, "report", "cab5", "nope", "--out", str(tmp_path / "r"))
    assert code != 0 and "unknown model 'nope'" in err
    assert not (tmp_path / "r").exists()


@pytest.mark.slow
def test_console_script_runs_as_a_process():
    proc = subprocess.run(
        [sys.executable, "-m", "symride", "modes", "seat_onoff", "--params", "optimal", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    mode = json.loads(proc.stdout)["modes"][0]
    assert mode["frequency_hz"] == pytest.approx(math.sqrt(7167 / 89.5) / (2 * math.pi), rel=1e-12)
    assert mode["damping_ratio"] == 0.0


HEAVY = (
    "sympy",
    "control",
    "scipy.signal",
    "scipy.optimize",
    "scipy.stats",
    "scipy.linalg",
    "matplotlib",
    "numba",
    "distributed",
)
#: every subcommand: its --help imports none of the heavy libraries
SUBCOMMANDS = (
    "models",
    "show",
    "matrices",
    "modes",
    "harmonic",
    "limits",
    "excitations",
    "ride",
    "criteria",
    "sweep",
    "identify",
    "problems",
    "optimize",
    "report",
)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("command", "allowed"),
    [
        (["models"], ()),
        (["models", "--all"], ()),
        (["excitations"], ()),
        (["criteria"], ()),
        (["limits", "--hours", "4"], ()),
        (["--version"], ()),
        (["--help"], ()),
        # the problems listed from their files (symride.design.catalog): no model derived
        (["problems"], ()),
        (["show", "cab5", "--json"], ("sympy",)),
        (["modes", "cab5"], ("sympy",)),
        (
            ["harmonic", "cab5", "--input", "z0", "--output", "z2", "--freqs", "0.5:8:50", "--amplitude", "1"],
            ("sympy",),
        ),
        *((([c, "--help"], ())) for c in SUBCOMMANDS),
    ],
    ids=[
        "models",
        "models-all",
        "excitations",
        "criteria",
        "limits",
        "version",
        "help",
        "problems",
        "show",
        "modes",
        "harmonic-linear",
        *(f"{c}-help" for c in SUBCOMMANDS),
    ],
)
def test_commands_import_only_what_they_use(command, allowed):
    """Start-up: a command loads only the heavy libraries it needs (timed in benchmarks/bench_startup.py)."""
    code = (
        "import sys\nfrom symride.cli import main\n"
        f"try:\n    main({command!r})\nexcept SystemExit:\n    pass\n"
        f"real = [m for m in {HEAVY!r} if m in sys.modules and type(sys.modules[m]).__name__ != '_LazyModule']\n"
        "print('LOADED:' + ','.join(real))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    line = next(l for l in result.stdout.splitlines() if l.startswith("LOADED:"))
    loaded = [m for m in line[len("LOADED:") :].split(",") if m]
    assert set(loaded) <= set(allowed), f"{command} imported {loaded}"


def test_help_has_examples_and_json_help(capsys):
    for command in ("models", "show", "matrices", "modes", "harmonic", "limits", "excitations", "ride", "report"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        out = capsys.readouterr().out
        assert "examples:" in out and f"symride {command}" in out, command
        assert "--json" in out and "print the result as JSON" in out, command


def test_harmonic_text_has_headers_and_the_right_units(capsys):
    code, out, err = run(
        capsys, "harmonic", "cab5", "--input", "phi0", "--output", "operator_y", "--freqs", "1,2", "--amplitude", "1"
    )
    assert code == 0, err
    assert "rad/s^2" in out.splitlines()[0] and "|T| (m/rad)" in out and "f (Hz)" in out


def test_modes_text_calls_undamped_modes_undamped(capsys, tmp_path):
    path = tmp_path / "u.toml"
    path.write_text(
        'name = "u"\n[[coordinates]]\nname = "x"\n[[inputs]]\nname = "x0"\n'
        '[parameters]\nm = { quantity = "mass" }\nk = { quantity = "stiffness" }\n'
        '[[bodies]]\nname = "b"\nmass = "m"\ntranslation = ["x"]\n'
        '[[links]]\nname = "l"\ndeflection = "x - x0"\nspring = "k"\n'
        "[sets.nominal]\nvalues = { m = 1.0, k = 39.47841760435743 }\n"
    )
    code, out, err = run(capsys, "modes", str(path))
    assert code == 0, err
    assert "undamped" in out and "underdamped" not in out and "1.0000" in out


# ---------------------------------------------------------------- issue 22: --set takes plain numbers only
@pytest.mark.parametrize(
    "value, message",
    [
        ("True", "plain number"),
        ("true", "plain number"),
        ("False", "plain number"),
        ("yes", "plain number"),
        ("1_000", "plain number"),
        ("0x10", "plain number"),
        ("85kg", "plain number"),
        ("", "plain number"),
        ("\u0668\u0665", "plain number"),
        ("inf", "must be finite"),
        ("-Infinity", "must be finite"),
        ("nan", "must be finite"),
        ("1e999", "must be finite"),
        ("[85]", "plain number"),
    ],
    ids=[
        "True",
        "true",
        "False",
        "yes",
        "underscore",
        "hex",
        "unit",
        "empty",
        "arabic-digits",
        "inf",
        "-infinity",
        "nan",
        "overflow",
        "list",
    ],
)
def test_set_refuses_what_is_not_a_plain_number(capsys, value, message):
    code, out, err = run(capsys, "modes", "seat_bounce", "--params", "optimal", "--set", f"M0={value}")
    assert code == 2 and out == ""
    assert err.startswith("symride: error: --set M0: value must be") and message in err


@pytest.mark.parametrize(
    "value, expected",
    [("85", 85.0), ("0.5e2", 50.0), (" 85. ", 85.0), (".5e3", 500.0), ("+90", 90.0)],
    ids=["integer", "exponent", "spaces-and-point", "leading-point", "plus"],
)
def test_set_reads_plain_numbers(capsys, value, expected):
    data = jrun(capsys, "matrices", "seat_bounce", "--params", "optimal", "--set", f"M0={value}")
    assert data["M"][0][0] == expected  # the operator mass M0 is the first diagonal entry


# ---------------------------------------------------------------- issue 22: sweep text shows what changes, whole


def _sweep_result(metrics_by_label: dict, method: str = "linear", vary=None) -> SweepResult:
    variants = one_at_a_time(vary or {"K": [1.0, 4.0]})
    metrics = [metrics_by_label[v.label] for v in variants]
    return SweepResult(
        "m",
        "nominal",
        "e",
        method,
        variants,
        metrics,
        np.empty(0),
        [{}] * len(variants),
        [[]] * len(variants),
        {"K": 2.0, **{k: 2.0 for k in (vary or {})}},
    )


def _sensitivity_cells(text: str) -> dict:
    """{(parameter, metric): cell} of the sensitivity blocks of the sweep text."""
    cells, header = {}, None
    lines = text.splitlines()
    start = next(i for i, l in enumerate(lines) if "sensitivities" in l)
    for line in lines[start + 1 :]:
        parts = line.split()
        if not parts or line.startswith("  (") or line.startswith("  unchanged"):
            break
        if parts[0] == "parameter":
            header = parts[1:]
        else:
            cells.update({(parts[0], m): c for m, c in zip(header, parts[1:])})
    return cells


LONG = "suspension_of_the_operator_seat_with_a_very_long_name.peak_travel_psd"


@pytest.mark.parametrize(
    "metrics, method, changed, zero",
    [
        (
            {
                "base": {"a.rms": 1.0, "b.rms": 2.0},
                "K = 1": {"a.rms": 0.5, "b.rms": 2.0},
                "K = 4": {"a.rms": 2.0, "b.rms": 2.0},
            },
            "linear",
            ["a.rms"],
            ["b.rms"],
        ),
        (
            {
                "base": {"a.rms": 1.0, "b.rms": 2.0},
                "K = 1": {"a.rms": 0.5, "b.rms": 2.0 * (1 - 9.9e-15)},
                "K = 4": {"a.rms": 2.0, "b.rms": 2.0 * (1 + 3e-15)},
            },
            "linear",
            ["a.rms"],
            ["b.rms"],
        ),
        (
            {
                "base": {"a.rms": 1.0, "b.rms": 2.0},
                "K = 1": {"a.rms": 0.5, "b.rms": 2.0 * (1 - 1e-7)},
                "K = 4": {"a.rms": 2.0, "b.rms": 2.0 * (1 + 1e-7)},
            },
            "linear",
            ["a.rms", "b.rms"],
            [],
        ),
        (
            {
                "base": {"a.rms": 1.0, "b.rms": 2.0},
                "K = 1": {"a.rms": 0.5, "b.rms": 2.0 * (1 - 1e-7)},
                "K = 4": {"a.rms": 2.0, "b.rms": 2.0 * (1 + 1e-7)},
            },
            "eqlin",
            ["a.rms"],
            ["b.rms"],
        ),
        (
            {
                "base": {"a.rms": 1.0, "c.hours": math.nan},
                "K = 1": {"a.rms": 0.5, "c.hours": math.nan},
                "K = 4": {"a.rms": 2.0, "c.hours": 3.0},
            },
            "linear",
            ["a.rms"],
            ["c.hours"],
        ),
        (
            {"base": {LONG: 1.0, "b": 0.0}, "K = 1": {LONG: 0.5, "b": 0.0}, "K = 4": {LONG: 2.0, "b": 0.0}},
            "linear",
            [LONG],
            ["b"],
        ),
    ],
    ids=["constant", "rounding-noise", "small-real-change", "eqlin-noise", "nan-in-some", "long-name"],
)
def test_sweep_text_shows_the_metrics_that_change(capsys, monkeypatch, metrics, method, changed, zero):
    _print_sweep(_sweep_result(metrics, method), 60)
    out = capsys.readouterr().out
    headers = {
        t
        for line in out.split("sensitivities")[0].splitlines()
        if line.startswith("  design")
        for t in line.split()[1:]
    }
    assert headers == set(changed)  # the whole names, and only of what changes
    for name in zero:
        assert name in out.splitlines()[-2]  # listed as unchanged
    assert all(len(line) <= max(60, 2 + 10 + 1 + len(LONG)) for line in out.splitlines()[:-2])
    cells = _sensitivity_cells(out)
    assert set(m for _, m in cells) == set(changed)
    assert not re.search(r"e-1[0-9]", out)  # no rounding noise printed as a sensitivity


def test_sweep_text_prints_zero_for_a_parameter_that_leaves_a_metric_alone(capsys):
    labels = {
        "base": {"a": 1.0, "b": 1.0},
        "K = 1": {"a": 0.5, "b": 1.0 + 1e-15},
        "K = 4": {"a": 2.0, "b": 1.0},
        "C = 1": {"a": 1.0 - 2e-16, "b": 0.25},
        "C = 4": {"a": 1.0, "b": 4.0},
    }
    _print_sweep(_sweep_result(labels, vary={"K": [1.0, 4.0], "C": [1.0, 4.0]}), 100)
    cells = _sensitivity_cells(capsys.readouterr().out)
    assert cells[("K", "b")] == "0" and cells[("C", "a")] == "0"
    assert float(cells[("K", "a")]) == pytest.approx(1.0, rel=1e-3)  # a = K / 2: d ln a / d ln K = 1
    assert float(cells[("C", "b")]) == pytest.approx(2.0, rel=1e-3)  # b = (C / 2)^2: 2


def test_sweep_text_says_when_nothing_changes(capsys):
    labels = {"base": {"a": 1.0}, "K = 1": {"a": 1.0}, "K = 4": {"a": 1.0 + 1e-13}}
    _print_sweep(_sweep_result(labels), 100)
    out = capsys.readouterr().out
    assert "no metric changes over these designs" in out and " a" in out and "0" in _sensitivity_cells(out).values()


@pytest.mark.slow
def test_sweep_command_shows_the_lateral_metrics_of_a_lateral_parameter(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "100")
    code, out, err = run(
        capsys, "sweep", "cab_seat_bounce_lateral", "--vary", "K8=1000,3000", "--excitation", "thesis_fit"
    )
    assert code == 0, err
    table = out.split("sensitivities")[0]
    assert " lateral.weighted_rms " in table and " seat_lateral.rms_travel " in table
    assert "vertical.rms" not in table and "vertical.rms" in out.splitlines()[-2]
    assert all(len(line) <= 100 for line in out.splitlines()[:-2])
    assert not re.search(r"e-1[0-9]", out)
    assert SWEEP_NOISE["linear"] < SWEEP_NOISE["eqlin"]
