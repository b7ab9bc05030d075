"""Sweeps: designs from a set, metrics against analytic results, sensitivities, export, executors."""

import csv
import io
import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from conftest import deflection_peak, sdof_model_text, transmissibility_peak
from symride.cli import main
from symride.design import SweepError, full_grid, sweep
from symride.design.executor import ExecutorError, ProcessExecutor, SerialExecutor, get_executor
from symride.errors import SymrideError

SDOF = sdof_model_text(100.0, 40000.0, 400.0)
S0 = 0.5


@pytest.fixture(scope="module")
def sdof(tmp_path_factory):
    path = tmp_path_factory.mktemp("sdof") / "sdof.toml"
    path.write_text(SDOF)
    return str(path)


def white():
    f = np.geomspace(0.05, 80.0, 600)
    return symride.PSD(f, {"z": np.full(f.size, S0)}, {"z": "(m/s^2)^2/Hz"}, name="white")


@pytest.fixture(scope="module")
def k_sweep(sdof):
    return sweep(sdof, white(), vary={"k": [20000.0, 80000.0], "c": [200.0, 800.0]}, n_freq=2000)


def test_designs_start_from_the_set(k_sweep):
    assert [v.label for v in k_sweep.variants] == ["base", "k = 20000", "k = 80000", "c = 200", "c = 800"]
    assert k_sweep.base == {"c": 400.0, "k": 40000.0}


@pytest.mark.parametrize("row", range(5), ids=["base", "k20k", "k80k", "c200", "c800"])
def test_mode_and_travel_against_the_sdof(k_sweep, row):
    """fn = sqrt(k/m)/2pi, zeta = c/(2 sqrt(km)); under white base acceleration S0 the relative
    displacement variance is S0 / (8 zeta wn^3) (one-sided per Hz: int_0^inf |H|^2 dw / 2 pi)."""
    v = k_sweep.variants[row]
    k, c, m = v.overrides.get("k", 40000.0), v.overrides.get("c", 400.0), 100.0
    wn, zeta = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
    metrics = k_sweep.metrics[row]
    assert_allclose(metrics["mode.z1.hz"], wn / (2 * math.pi), rtol=1e-9)
    assert_allclose(metrics["mode.z1.zeta"], zeta, rtol=1e-9)
    assert_allclose(metrics["spring.rms_travel"], math.sqrt(S0 / (8 * zeta * wn**3)), rtol=0.01)


def test_sensitivity_of_a_power_law_is_its_exponent(k_sweep):
    """fn ~ k^0.5 and zeta ~ k^-0.5 c^1: the central log differences are exact."""
    s = k_sweep.sensitivities(["mode.z1.hz", "mode.z1.zeta"])
    assert_allclose(
        [s["k"]["mode.z1.hz"], s["k"]["mode.z1.zeta"], s["c"]["mode.z1.hz"], s["c"]["mode.z1.zeta"]],
        [0.5, -0.5, 0.0, 1.0],
        atol=1e-9,
    )


def test_peak_moves_up_with_stiffness(k_sweep):
    f = k_sweep.column("vertical.peak_hz")
    assert f[1] < f[0] < f[2]


SWEEP_ZETAS = [0.1, 0.01, 1e-4]


@pytest.mark.parametrize("n_freq", [50, 5000], ids=["50pts", "5000pts"])
@pytest.mark.parametrize("zeta", SWEEP_ZETAS, ids=[f"zeta{z:g}" for z in SWEEP_ZETAS])
def test_peak_columns_are_the_curves_maxima(sdof, zeta, n_freq):
    """Under white base acceleration S0: peak_psd = S0 |T|^2 at the transmissibility's maximum, peak_travel_psd
    = S0 / (w_n^2 2 zeta sqrt(1 - zeta^2))^2, on any grid, in the table and its CSV; a near-undamped mode
    warns.  (The grid reads were -71 % at zeta 1e-4 on 400 points.)"""
    k, m = 40000.0, 100.0
    wn = math.sqrt(k / m)
    r = sweep(sdof, white(), variants={"d": {"c": 2 * zeta * math.sqrt(k * m)}}, n_freq=n_freq)
    metrics = r.metrics[0]
    ra, ta = transmissibility_peak(zeta)
    assert metrics["vertical.peak_psd"] == pytest.approx(S0 * ta**2, rel=1e-6)
    assert metrics["vertical.peak_hz"] == pytest.approx(ra * wn / (2 * math.pi), rel=1e-4)
    assert metrics["spring.peak_travel_psd"] == pytest.approx(S0 * (deflection_peak(zeta)[1] / wn**2) ** 2, rel=1e-6)
    (row,) = csv.DictReader(io.StringIO(r.to_csv()))
    assert float(row["vertical.peak_psd"]) == pytest.approx(metrics["vertical.peak_psd"], rel=1e-12)
    assert any("near-undamped" in w for w in r.warnings[0]) == (zeta < 1e-3)


@pytest.mark.parametrize("n_freq", [50, 5000], ids=["50pts", "5000pts"])
def test_the_plotted_spectra_reach_the_tabulated_peaks(sdof, n_freq):
    """Each design's curve in the PSD family includes its (peak_hz, peak_psd): the drawn peak is the number."""
    r = sweep(sdof, white(), vary={"c": [4.0, 40.0]}, n_freq=n_freq)
    lines = r.plot("vertical").axes[0].get_lines()
    assert [float(np.nanmax(line.get_ydata())) for line in lines] == pytest.approx(
        list(r.column("vertical.peak_psd")), rel=1e-12
    )


def test_csv_and_json_carry_every_metric(k_sweep, tmp_path):
    path = tmp_path / "s.csv"
    text = k_sweep.to_csv(path)
    assert path.read_text() == text
    rows = list(csv.DictReader(io.StringIO(text)))
    assert [r["label"] for r in rows] == [v.label for v in k_sweep.variants]
    assert_allclose([float(r["vertical.weighted_rms"]) for r in rows], k_sweep.column("vertical.weighted_rms"))
    data = json.loads(k_sweep.to_json())
    assert data["metric_names"] == k_sweep.metric_names and len(data["rows"]) == 5
    assert data["sensitivities"]["k"]["mode.z1.hz"] == pytest.approx(0.5)


def test_plots_have_titles_and_labels(k_sweep):
    fig = k_sweep.plot("vertical")
    ax = fig.axes[0]
    assert ax.get_title() and "Hz" in ax.get_xlabel() and "PSD" in ax.get_ylabel() and len(ax.lines) == 5
    fig = k_sweep.plot_tornado("vertical.weighted_rms")
    assert fig.axes[0].get_title() and fig.axes[0].get_xlabel()


def test_grid_and_variants():
    assert len(full_grid({"a": [1, 2, 3], "b": [4, 5]})) == 6
    r = sweep(
        "seat_bounce",
        "iso_tractor_class2",
        vary={"Kz": [7000.0, 10000.0], "Cz": [200.0, 800.0]},
        grid=True,
        variants={"soft": {"Kz": 5000.0}},
        n_freq=200,
    )
    assert [v.label for v in r.variants][-1] == "soft" and len(r.variants) == 5
    assert r.sensitivities() == {}  # no base design in a grid


def test_stop_probability_falls_with_travel():
    r = sweep("seat_bounce", "iso_tractor_class2", vary={"dz": [0.05, 0.10, 0.20]}, n_freq=200)
    p = r.column("suspension.p_stops")[1:]
    assert np.all(np.diff(p) < 0) and 0 <= p[-1] < p[0] <= 1


@pytest.fixture(scope="module")
def fz_sweep():
    """The issue's reproduction: ``symride sweep seat_bounce --params optimal --vary Fz=10:60:6 --excitation
    thesis_fit`` (the optimal set's 100 mm travel: stops at +-50 mm)."""
    return sweep("seat_bounce", "thesis_fit", "optimal", vary={"Fz": list(np.geomspace(10.0, 60.0, 6))}, n_freq=200)


@pytest.mark.parametrize("row", range(7), ids=["base"] + [f"Fz{f:.3g}" for f in np.geomspace(10.0, 60.0, 6)])
def test_stop_probability_is_the_gaussian_exceedance_of_half_the_travel(fz_sweep, row):
    """P(|x| > a) = erfc(a / (sigma sqrt 2)) with a = dz / 2 (scipy's normal survival function, twice), for
    the rms travel sigma of each design; the base design's 16.3 mm rms gives 0.0022, not 0.126."""
    from scipy.stats import norm

    half = symride.load("seat_bounce").values("optimal")["dz"] / 2
    sigma = fz_sweep.column("suspension.rms_travel")[row]
    assert fz_sweep.column("suspension.p_stops")[row] == pytest.approx(2 * norm.sf(half / sigma), rel=1e-9)
    if row == 0:
        assert sigma == pytest.approx(0.0163, abs=5e-5)
        assert fz_sweep.column("suspension.p_stops")[0] == pytest.approx(0.0022, abs=5e-5)


@pytest.mark.parametrize(
    ("a", "sigma", "expected"),
    [
        (0.05, 0.0163, 0.00215868538),
        (1.0, 1.0, 0.31731050786),
        (2.0, 1.0, 0.04550026389),
        (3.0, 1.0, 0.00269979606),
        (0.0, 1.0, 1.0),
        (1.0, 0.0, 0.0),
        (0.0, 0.0, 1.0),
        (40.0, 1.0, 0.0),
        (1e-12, 1.0, 1.0),
    ],
    ids=["issue", "1sigma", "2sigma", "3sigma", "stops-at-rest", "still", "still-at-rest", "far", "near-zero"],
)
def test_gaussian_exceedance_against_the_normal_table(a, sigma, expected):
    from symride.design.sweep import gaussian_exceedance

    assert gaussian_exceedance(a, sigma) == pytest.approx(expected, rel=2e-5, abs=1e-300)


def test_params_apply_to_every_design_even_named_as_keywords(tmp_path):
    """A model whose stiffness is named ``hours`` and damping ``n_freq``: params= sets them for every design,
    the varied mass on top (the natural frequency sqrt(k/m)/(2 pi) of each row)."""
    path = tmp_path / "kw.toml"
    path.write_text(sdof_model_text(100.0, 40000.0, 400.0, ("m", "hours", "n_freq")))
    r = sweep(str(path), white(), params={"hours": 90000.0, "n_freq": 300.0}, vary={"m": [50.0, 200.0]}, n_freq=64)
    assert_allclose(
        r.column("mode.z1.hz"), [math.sqrt(9e4 / m) / (2 * math.pi) for m in (100.0, 50.0, 200.0)], rtol=1e-9
    )
    assert r.base == {"m": 100.0}
    with pytest.raises(SweepError, match="params must be a mapping"):
        sweep(str(path), white(), params=[("hours", 1.0)])
    with pytest.raises(SweepError, match="hours: values must be numbers"):
        sweep(str(path), white(), params={"hours": "stiff"})


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"vary": {"Kzz": [1.0]}}, SweepError, "Kzz"),
        ({"vary": {"Kz": [float("nan")]}}, SweepError, "finite"),
        ({"vary": {"Kz": []}}, SweepError, "1 to 1000 values"),
        ({"vary": {"Kz": [-5.0]}}, SweepError, "Kz"),
        ({"grid": True}, SweepError, "grid=True needs vary"),
        ({"vary": {"Kz": [1.0] * 101, "Cz": [1.0] * 101}, "grid": True}, SweepError, "at most 10000"),
        ({"variants": {"base": {"Kz": 7000.0}}, "vary": {"Kz": [6000.0]}}, SweepError, "unique"),
        ({"executor": "cloud"}, ExecutorError, "valid: serial, processes, dask"),
        ({"executor": "processes", "workers": 0}, ExecutorError, "workers must be"),
        ({"colour": "red"}, TypeError, "colour"),
        ({"vary": {"Kz": [True, 8000.0]}}, SweepError, "Kz: values must be numbers"),
        ({"vary": {"Kz": ["7000"]}}, SweepError, "Kz: values must be numbers"),
        ({"vary": {"Kz": "7000"}}, SweepError, "Kz: values must be numbers"),
        ({"vary": {"Kz": 7000.0}}, SweepError, "Kz: values must be numbers"),
        ({"variants": {"soft": {"Kz": True}}}, SymrideError, "Kz"),
    ],
    ids=[
        "unknown-parameter",
        "nan",
        "empty",
        "negative-stiffness",
        "grid-alone",
        "too-many",
        "duplicate-label",
        "unknown-executor",
        "workers",
        "unknown-keyword",
        "bool-value",
        "text-value",
        "text-list",
        "scalar",
        "bool-override",
    ],
)
def test_bad_sweeps_raise_before_computing(kwargs, error, message):
    with pytest.raises(error, match=message):
        sweep("seat_bounce", "iso_tractor_class2", **kwargs)


def test_unknown_parameter_names_the_valid_ones():
    with pytest.raises(SweepError) as info:
        sweep("seat_bounce", "iso_tractor_class2", vary={"Kzz": [1.0]})
    assert "Kz" in str(info.value) and "did you mean" in str(info.value)


def test_a_model_built_in_python_runs_serially_only():
    builder = symride.load("seat_longitudinal")
    model = symride.Model(builder.spec.__class__(**{**builder.spec.__dict__, "source": "<python>"}))
    with pytest.raises(SweepError, match="serial executor"):
        sweep(model, "iso_tractor_class2", vary={"Kx": [5000.0]}, executor="processes", workers=1)


def test_executor_instances_take_no_options():
    with pytest.raises(TypeError, match="executor options"):
        get_executor(SerialExecutor(), workers=2)
    assert isinstance(get_executor("processes", workers=1), ProcessExecutor)


VARY = {"Kz": [7000.0, 10000.0], "Fz": [10.0, 80.0]}


@pytest.fixture(scope="module")
def serial_result():
    return sweep("seat_bounce", "silsoe_approx", vary=VARY, n_freq=200)


def test_processes_give_the_serial_numbers(serial_result):
    r = sweep("seat_bounce", "silsoe_approx", vary=VARY, n_freq=200, executor="processes", workers=2)
    assert r.metrics == serial_result.metrics


@pytest.mark.slow
def test_dask_local_cluster_gives_the_serial_numbers(serial_result):
    distributed = pytest.importorskip("distributed", reason="the dask extra is not installed")
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        r = sweep("seat_bounce", "silsoe_approx", vary=VARY, n_freq=200, executor="dask", client=client)
    assert r.metrics == serial_result.metrics


def test_progress_reports_every_design():
    seen = []
    sweep(
        "seat_longitudinal",
        "silsoe_approx",
        vary={"Kx": [5000.0, 7000.0]},
        n_freq=100,
        progress=lambda done, total: seen.append((done, total)),
    )
    assert seen == [(1, 3), (2, 3), (3, 3)]


def test_sweep_command(capsys, tmp_path):
    out = tmp_path / "k.csv"
    assert (
        main(["sweep", "seat_bounce", "--vary", "Kz=7000,10000", "--excitation", "silsoe_approx", "--csv", str(out)])
        == 0
    )
    text = capsys.readouterr().out
    assert "3 designs" in text and "sensitivities" in text and out.read_text().startswith("label,")
    assert main(["sweep", "seat_bounce", "--vary", "Kz=6000:12000:4", "--excitation", "silsoe_approx", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["rows"]) == 5 and data["rows"][4]["value"] == pytest.approx(12000.0)


def test_a_parameter_varied_only_at_its_base_value_has_no_sensitivity(sdof):
    """It raised 'cannot unpack non-iterable NoneType object' (the CLI printed it as an input error)."""
    r = sweep(sdof, white(), vary={"k": [40000.0], "c": [800.0]}, n_freq=50)
    assert set(r.sensitivities()) == {"c"}
    assert r.as_dict()["sensitivities"].keys() == {"c"}


@pytest.mark.parametrize("json_flag", [[], ["--json"]], ids=["text", "json"])
def test_sweep_command_warns_of_an_unbounded_peak(capsys, json_flag):
    """seat_roll's roll mode (damping ratio 0.00037 under thesis_fit) carries its peak roll PSD: each design
    it does so in is named on stderr, in either output; the peak itself is the curve's, 10.0536."""
    assert (
        main(
            [
                "sweep",
                "seat_roll",
                "--vary",
                "Kph=3000",
                "--excitation",
                "thesis_fit",
                "--params",
                "nominal",
                *json_flag,
            ]
        )
        == 0
    )
    out, err = capsys.readouterr()
    assert "symride: warning: design 'base': peak roll acceleration PSD (phi1)" in err
    assert "sits on a near-undamped mode (0.5459 Hz" in err
    if json_flag:
        assert json.loads(out)["rows"][0]["roll.peak_psd"] == pytest.approx(10.0536, abs=1e-4)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--vary", "Kz"], "--vary must be"),
        (["--vary", "Kz=1:2:1"], "--vary must be"),
        (["--vary", "Kz=1,2", "--vary", "Kz=3"], "twice"),
        (["--vary", "Kz=1,2", "--workers", "2"], "--workers is an option"),
        (["--vary", "Kzz=1,2"], "Kzz"),
    ],
    ids=["no-values", "one-point", "twice", "workers-serial", "unknown"],
)
def test_sweep_command_errors(capsys, args, message):
    assert main(["sweep", "seat_bounce", "--excitation", "silsoe_approx", *args]) == 2
    assert message in capsys.readouterr().err


# ---------------------------------------------------------------- issue 22: names looked up are checked
@pytest.mark.parametrize(
    "call, message",
    [
        (lambda r: r.sensitivities(["mode.z1.hertz"]), "unknown metric(s) 'mode.z1.hertz' (valid: "),
        (lambda r: r.sensitivities(["vertical.peak_hz", "sideways.rms"]), "unknown metric(s) 'sideways.rms'"),
        (lambda r: r.column("sideways.rms"), "unknown metric 'sideways.rms' (valid: "),
        (lambda r: r.plot("sideways"), "unknown axis 'sideways' (valid: vertical)"),
        (lambda r: r.plot_tornado("nope"), "unknown metric 'nope'"),
    ],
    ids=["sensitivity-metric", "one-of-two-metrics", "column", "plot-axis", "tornado"],
)
def test_unknown_names_are_refused_with_the_valid_ones(k_sweep, call, message):
    with pytest.raises(SweepError) as info:
        call(k_sweep)
    assert message in str(info.value)


@pytest.mark.parametrize("dz", [0.04, 0.08], ids=["dz40mm", "dz80mm"])
def test_sweep_command_set_applies_to_every_design(capsys, dz):
    """`--set dz=...` is every design's travel: each row's p_stops is erfc(dz/2 / (sigma sqrt 2)) of its rms."""
    from scipy.special import erfc

    assert (
        main(
            [
                "sweep",
                "seat_bounce",
                "--params",
                "optimal",
                "--set",
                f"dz={dz}",
                "--vary",
                "Fz=10,60",
                "--excitation",
                "thesis_fit",
                "--json",
            ]
        )
        == 0
    )
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert len(rows) == 3
    for r in rows:
        sigma = r["suspension.rms_travel"]
        assert r["suspension.p_stops"] == pytest.approx(float(erfc(dz / 2 / (sigma * math.sqrt(2)))), rel=1e-9)
