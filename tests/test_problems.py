"""Design problems whose numbers do not depend on the frequency grid (issue 23 A), posed as the thesis posed
them (issue 23 B): symride.design.problems, symride.design.response."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate as si

import symride
from symride.cli import main
from symride.design import bundled_problems, catalog, load_problem, optimize
from symride.design.problems import ProblemError, ProblemEvaluator, problem_from_data
from symride.design.response import DesignResponse
from symride.excitation.library import excitation_spectrum
from symride.excitation.spectrum import PSD
from tests.conftest import one_dof_model_text

PROBLEMS = bundled_problems()


def _shipped(p, which):
    """The shipped optimum (the model's parameter set) or the thesis' design, and the values the problem holds
    from other problems (the shipped set's)."""
    values = symride.load(p.model).values(p.set)
    equal = {k: values[k] for k, v in p.equal.items() if isinstance(v, dict)}
    x = {k: values[k] for k in p.variables}
    if which == "thesis":
        x.update({k: v for k, v in p.thesis_optimum.items() if k in p.variables})
    return x, equal


def _numbers(e):
    return [e.objective] + [c["value"] for c in e.constraints]


# ------------------------------------------------------------------ A: grid independence, closed forms
@pytest.mark.slow
@pytest.mark.parametrize("which", ["shipped", "thesis"], ids=["shipped-optimum", "thesis-design"])
@pytest.mark.parametrize("name", PROBLEMS, ids=PROBLEMS)
def test_objective_and_constraints_do_not_move_with_the_grid(name, which):
    p = load_problem(name)
    x, equal = _shipped(p, which)
    coarse = ProblemEvaluator(p, equal, n_freq=240)(x)
    fine = ProblemEvaluator(p, equal, n_freq=20000)(x)
    assert coarse.converged and fine.converged
    np.testing.assert_allclose(_numbers(coarse), _numbers(fine), rtol=5e-3)
    assert coarse.unbounded == fine.unbounded


@pytest.mark.slow
@pytest.mark.parametrize("name", PROBLEMS, ids=PROBLEMS)
def test_the_optimum_found_on_the_default_grid_holds_on_the_fine_grid(name):
    p = load_problem(name)
    r = optimize(name, starts=1, seed=3, options={"max_evaluations": 40, "random_points": 4})
    equal = {k: r.values[k] for k, v in p.equal.items() if isinstance(v, dict)}
    fine = ProblemEvaluator(p, equal, n_freq=20000)(r.optimum)
    assert fine.objective == pytest.approx(r.objective, rel=0.02)


def _one_dof(tmp_path, zeta, fn=1.5, m=80.0):
    k = m * (2 * math.pi * fn) ** 2
    c = 2 * zeta * math.sqrt(k * m)
    path = tmp_path / "one_dof.toml"
    path.write_text(one_dof_model_text({"nominal": {"M": m, "K": k, "C": c}}))
    return symride.load(str(path)).numeric("nominal")


S0 = 0.3  # (m/s^2)^2/Hz, flat from 0.05 to 80 Hz
FLAT = PSD([0.05, 80.0], {"z": [S0, S0]}, {"z": "(m/s^2)^2/Hz"}, name="flat")


@pytest.mark.parametrize("n", [40, 240, 20000], ids=["40pts", "240pts", "20000pts"])
@pytest.mark.parametrize("zeta", [0.3, 0.02, 2e-4], ids=["zeta0.3", "zeta0.02", "zeta2e-4"])
def test_a_1dof_peak_psd_is_the_closed_form_on_any_grid(tmp_path, zeta, n):
    num, fn = _one_dof(tmp_path, zeta), 1.5
    resp = DesignResponse(num, excitation_spectrum(FLAT), np.geomspace(0.1, 20.0, n))
    acc = resp.maximum("z1", (0.1, 20.0))
    r2 = 2 / (math.sqrt(1 + 8 * zeta**2) + 1)  # absolute transmissibility's maximum
    assert acc.value == pytest.approx(S0 * (1 + 4 * zeta**2 * r2) / ((1 - r2) ** 2 + 4 * zeta**2 * r2), rel=1e-6)
    travel = resp.maximum("suspension", (0.1, 20.0), "displacement")
    wn = 2 * math.pi * fn  # relative displacement: at r^2 = 1 - 2 zeta^2
    assert travel.value == pytest.approx(S0 / (wn**4 * 4 * zeta**2 * (1 - zeta**2)), rel=1e-6)
    assert acc.unbounded == travel.unbounded == (zeta < 1e-3)


@pytest.mark.parametrize("zeta", [0.3, 0.02, 2e-4], ids=["zeta0.3", "zeta0.02", "zeta2e-4"])
def test_a_1dof_mean_square_travel_is_the_closed_form(tmp_path, zeta):
    num, fn = _one_dof(tmp_path, zeta), 1.5
    resp = DesignResponse(num, excitation_spectrum(FLAT), np.geomspace(0.1, 20.0, 50))
    values, q = resp.integrals([("displacement", "suspension", None)], 0.1, 20.0)
    wn = 2 * math.pi * fn

    def h2(f):
        r = f / fn
        return S0 / (wn**4 * ((1 - r * r) ** 2 + (2 * zeta * r) ** 2))

    # the closed-form integrand, integrated on either side of its peak (scipy's adaptive QUADPACK)
    fd = fn * math.sqrt(1 - 2 * zeta**2)
    ref = sum(si.quad(h2, a, b, limit=500, epsabs=0, epsrel=1e-11)[0] for a, b in ((0.1, fd), (fd, 20.0)))
    assert q.converged and values[0] == pytest.approx(ref, rel=1e-6)


def test_the_roll_isolators_near_undamped_mode_is_flagged_and_named():
    p = load_problem("roll_isolator")
    x, _ = _shipped(p, "shipped")
    e = ProblemEvaluator(p)(x)
    assert e.unbounded and any("near-undamped mode" in w and "Hz" in w for w in e.warnings)
    assert any(c.get("unbounded") for c in e.constraints) or "objective" in e.warnings[0]


def test_a_well_damped_design_is_not_flagged():
    p = load_problem("bounce_seat")
    e = ProblemEvaluator(p)(_shipped(p, "shipped")[0])
    assert not e.unbounded and e.warnings == ()


# ------------------------------------------------------------------ B: the thesis' problems as posed
SEAT_TRAVEL = {"seat_bounce": "dz", "seat_lateral": "dy", "seat_longitudinal": "dx"}


@pytest.mark.parametrize("name", PROBLEMS, ids=PROBLEMS)
def test_thesis_problems_bound_the_travel_psd_at_every_frequency_by_the_stroke_rule(name):
    p = load_problem(name)
    kinds = [c.kind for c in p.constraints]
    assert "rms_travel" not in kinds and "peak_travel_psd" in kinds
    values = symride.load(p.model).values(p.set)
    d = values.get(SEAT_TRAVEL.get(symride.load(p.model).name, ""), 0.1)  # the seats' 100 mm elsewhere
    for c in p.constraints:
        if c.kind != "peak_travel_psd":
            continue
        stroke = d / values["h0"] if name == "roll_isolator" else d
        assert c.max == pytest.approx((stroke / 6) ** 2 / 1.0, rel=1e-4)
        assert c.band == (0.1, 20.0)


@pytest.mark.parametrize("name", PROBLEMS, ids=PROBLEMS)
def test_no_limit_is_set_from_an_optimum(name):
    p = load_problem(name)
    text = " ".join(p.notes)
    assert "10 %" not in text and "above the thesis' optimum" not in text
    assert all(c.max_floor_ratio in (None, 1.0) for c in p.constraints)


@pytest.mark.parametrize("name", PROBLEMS, ids=PROBLEMS)
def test_thesis_problems_use_the_fixed_penalty_of_eq_6_25(name):
    assert load_problem(name).penalty == "fixed"


@pytest.mark.parametrize("name", ["cab5_roll", "cab5_lateral"], ids=["roll", "lateral"])
def test_the_cab_caps_read_the_cabs_own_outputs_as_printed(name):
    p = load_problem(name)
    caps = {c.target: c.floor_axis for c in p.constraints if c.kind == "peak_psd"}
    assert "operator_y" not in caps and all(t in ("y2", "z2", "theta2", "phi2") for t in caps)
    if name == "cab5_roll":
        assert caps["y2"] == "lateral"  # eq. 6.15's S_y2: the cab floor's lateral


def test_a_floor_cap_on_an_output_is_the_excitations_own_peak():
    p = load_problem("cab5_roll")
    ev = ProblemEvaluator(p, n_freq=240)
    fine = ProblemEvaluator(p, n_freq=20000)
    i = next(i for i, c in enumerate(p.constraints) if c.target == "y2")
    assert ev.limits[i] == pytest.approx(fine.limits[i], rel=1e-9)
    g = np.geomspace(0.1, 3.0, 200001)
    floor = excitation_spectrum(p.excitation).at(g).input_matrix(["y0"])[:, 0, 0].real
    assert ev.limits[i] >= float(np.max(floor)) * (1 - 1e-9)


def _data(**change):
    base = {
        "name": "p",
        "model": "seat_lateral",
        "set": "optimal",
        "excitation": "thesis_fit",
        "variables": {"Ky": [1200.0, 10000.0]},
        "objective": {"kind": "peak_psd", "axis": "lateral", "band": [0.1, 2.0]},
    }
    base.update(change)
    return base


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"penalty": "soft"}, "penalty must be one of fixed, rising"),
        ({"penalty": 3}, "penalty must be one of"),
        ({"constraints": [{"kind": "peak_psd", "output": "y1", "floor": "lateral", "max": 1.0}]}, "without max_floor"),
        (
            {"constraints": [{"kind": "peak_psd", "output": "y1", "floor": "roll", "max_floor_ratio": 1.0}]},
            "floor axes: lateral",
        ),
        ({"constraints": [{"kind": "peak_psd", "output": "y1", "max_floor_ratio": 1.0}]}, "with floor = AXIS"),
    ],
    ids=["unknown-penalty", "penalty-number", "floor-without-ratio", "unknown-floor-axis", "output-ratio-no-floor"],
)
def test_bad_penalty_and_floor_keys_are_refused(change, message):
    with pytest.raises(ProblemError, match=message):
        problem_from_data(_data(**change))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("options", "penalty"), [({}, "fixed"), ({"penalty": "rising"}, "rising")], ids=["problem-default", "caller-option"]
)
def test_the_penalty_used_is_recorded_in_the_result(options, penalty):
    r = optimize("longitudinal_seat", starts=1, options={"max_evaluations": 20, "random_points": 0, **options})
    d = r.as_dict()
    assert r.penalty == d["penalty"] == penalty and "eq. 6.2" in d["penalty_description"]
    assert d["unbounded"] is False and d["warnings"] == []


def test_an_optimiser_with_real_constraints_says_so():
    r = optimize("longitudinal_seat", "cobyqa", starts=1, options={"max_evaluations": 15})
    assert r.penalty == "constraints"


@pytest.mark.parametrize(
    "kind",
    ["weighted_rms", "vdv", "seat", "rss_iso", "peak_psd"],
    ids=["weighted_rms", "vdv", "seat", "rss_iso", "peak_psd"],
)
def test_every_objective_kind_and_the_rms_travel_do_not_move_with_the_grid(kind):
    data = {
        "name": "p",
        "model": "seat_bounce",
        "set": "optimal",
        "excitation": "iso_tractor_class2",
        "variables": {"Kz": [5000.0, 12000.0]},
        "objective": {"kind": kind, "axis": "vertical", "band": [1.0, 3.0]},
        "constraints": [
            {"kind": "rms_travel", "link": "suspension", "max": 0.0167},
            {"kind": "peak_travel_psd", "link": "suspension", "max": 1e-3},
        ],
    }
    p = problem_from_data(data)
    values = [_numbers(ProblemEvaluator(p, n_freq=n)({"Kz": 7167.0})) for n in (40, 240, 20000)]
    np.testing.assert_allclose(values[0], values[2], rtol=1e-5)
    np.testing.assert_allclose(values[1], values[2], rtol=1e-5)


def test_an_undamped_design_is_an_infinite_flagged_maximum_not_an_exception():
    e = ProblemEvaluator(load_problem("lateral_seat_2"))({"Fy": 0.0, "Cy": 0.0, "Ky": 1200.0})
    assert not e.feasible and e.unbounded
    bad = [c for c in e.constraints if c.get("unbounded")]
    assert bad and all(math.isinf(c["value"]) and c["g"] == -math.inf for c in bad)
    assert any("damping ratio 0" in w for w in e.warnings)


@pytest.mark.parametrize(
    "band, infinite", [((0.1, 20.0), True), ((2.0, 20.0), False)], ids=["mode-in-band", "mode-outside-band"]
)
def test_a_1dof_without_damping(tmp_path, band, infinite):
    num = _one_dof(tmp_path, 0.0)
    m = DesignResponse(num, excitation_spectrum(FLAT), np.geomspace(0.1, 20.0, 240)).maximum("z1", band)
    assert math.isinf(m.value) == infinite and m.unbounded == infinite
    if not infinite:  # above the 1.5 Hz mode the response falls from the band edge
        r2 = (2.0 / 1.5) ** 2
        assert m.value == pytest.approx(S0 / (1 - r2) ** 2, rel=1e-9) and m.frequency == pytest.approx(2.0)


def _light_problem(tmp_path, c):
    (tmp_path / "light.toml").write_text(
        one_dof_model_text({"nominal": {"M": 80.0, "K": 12600.0, "C": c}}, name="light")
    )
    (tmp_path / "p.toml").write_text(
        'name = "light_peak"\nmodel = "light.toml"\nset = "nominal"\nexcitation = "iso_tractor_class2"\n'
        'penalty = "fixed"\n[variables]\nK = [11000.0, 14000.0]\n'
        '[objective]\nkind = "peak_psd"\naxis = "vertical"\nband = [0.5, 8.0]\n'
    )
    return str(tmp_path / "p.toml")


@pytest.mark.parametrize(
    "c, flagged", [(0.6 * math.sqrt(12600.0 * 80.0), False), (0.4, True)], ids=["zeta0.3", "zeta2e-4"]
)
def test_the_cli_warns_of_a_peak_on_a_near_undamped_mode(tmp_path, capsys, c, flagged):
    path = _light_problem(tmp_path, c)
    assert main(["optimize", "--problem", path, "--max-evaluations", "10"]) == 0
    out, err = capsys.readouterr()
    assert "penalty fixed" in out.splitlines()[0]
    assert ("symride: warning:" in err and "near-undamped mode" in err) == flagged
    assert main(["optimize", "--problem", path, "--max-evaluations", "10", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["unbounded"] is flagged and data["penalty"] == "fixed" and len(data["warnings"]) == int(flagged)


# --- one road: a problem's weighted rms, VDV, SEAT and rms travel are the ride assessment's ---


@pytest.fixture(scope="module")
def design_band_case(tmp_path_factory):
    """A linear SDOF (floor z0, operator z1, link spring) and a coloured bounce spectrum on exactly the design
    range (0.1-20 Hz), so that the ride assessment integrates over the range the problem does."""
    from conftest import sdof_model_text
    from symride.analysis.ranges import DESIGN_RANGE
    from symride.excitation.datafile import write_psd_file

    folder = tmp_path_factory.mktemp("oneroad")
    model = folder / "sdof.toml"
    model.write_text(sdof_model_text(90.0, 8000.0, 500.0))
    f = np.geomspace(*DESIGN_RANGE, 40)
    psd = PSD(f, {"z": 0.2 * (1 + (f / 2.5) ** 2) ** -1}, {"z": "(m/s^2)^2/Hz"}, name="coloured")
    path = write_psd_file(psd, folder / "coloured.psd")
    return str(model), str(path)


@pytest.mark.parametrize(
    ("kind", "x"),
    [("weighted_rms", 6000.0), ("vdv", 12000.0), ("seat", 9000.0), ("weighted_rms", 30000.0)],
    ids=["weighted_rms-soft", "vdv", "seat", "weighted_rms-stiff"],
)
def test_problem_objectives_are_the_ride_assessments(design_band_case, kind, x):
    model, excitation = design_band_case
    p = problem_from_data(
        {
            "name": "one_road",
            "model": model,
            "excitation": excitation,
            "hours": 4.0,
            "variables": {"k": [1000.0, 50000.0]},
            "objective": {"kind": kind, "axis": "vertical"},
            "constraints": [{"kind": "rms_travel", "link": "spring", "max": 1.0}],
        },
        str(Path(model).with_name("one_road.toml")),
    )
    e = ProblemEvaluator(p)({"k": x})
    r = symride.assess_ride(symride.load(model), excitation, params={"k": x}, hours=4.0, n_freq=64)
    v = r.axes["vertical"]
    expected = {"weighted_rms": v.weighted_rms, "vdv": r.vdv_estimate, "seat": v.seat_value}[kind]
    assert e.objective == pytest.approx(expected, rel=2e-6)
    assert e.constraints[0]["value"] == pytest.approx(r.relative_displacement["spring"][2], rel=2e-6)


# ------------------------------------------------------------------ issue 25: the fast objective evaluation
#: the bounce seat's objective (eq. 6.1) and travel-PSD peak (eq. 6.2) at designs across Table 6.1's box, as the
#: implementation before issue 25 (commit 3caaab2: a NumericModel spectrum interpolated on all five axes at every
#: node, the base deflections by batched solves) computed them
BEFORE_ISSUE_25 = {
    "thesis": ({"Kc": 12000.0, "Kz": 7167.0, "Fz": 38.0, "Cz": 400.0}, 7.293372528710699, 0.0007764579542177839),
    "low-corner": ({"Kc": 10000.0, "Kz": 5000.0, "Fz": 0.0, "Cz": 0.0}, 65.65563796233782, 0.006878489305049554),
    "high-corner": ({"Kc": 30000.0, "Kz": 12000.0, "Fz": 40.0, "Cz": 500.0}, 9.065337919822857, 0.0002231082607448708),
    "friction-only": ({"Kc": 20000.0, "Kz": 8000.0, "Fz": 25.0, "Cz": 0.0}, 48.03441813504847, 0.003241085830884089),
    "viscous-only": ({"Kc": 15000.0, "Kz": 6000.0, "Fz": 0.0, "Cz": 250.0}, 42.19298489214338, 0.0038630314017630858),
    "light": ({"Kc": 25000.0, "Kz": 5500.0, "Fz": 5.0, "Cz": 30.0}, 117.70634621292784, 0.010094365549084649),
}


@pytest.fixture(scope="module")
def bounce_evaluator():
    return ProblemEvaluator(load_problem("bounce_seat"))


@pytest.mark.parametrize("design", list(BEFORE_ISSUE_25), ids=list(BEFORE_ISSUE_25))
def test_the_fast_evaluation_gives_the_numbers_it_gave_before(bounce_evaluator, design):
    x, objective, peak = BEFORE_ISSUE_25[design]
    e = bounce_evaluator(x)
    assert e.converged
    # the linearization is converged to 1e-6 and its integrals to 1e-6: far inside that, the same numbers
    assert e.objective == pytest.approx(objective, rel=1e-9)
    assert e.constraints[0]["value"] == pytest.approx(peak, rel=1e-9)


def _reference_evaluation(p, x):
    """The bounce seat's objective and travel peak composed from the public functions alone, on the full
    five-axis excitation (no InputSpectrum, no kept grids, the peak through DesignResponse.psd)."""
    ev = ProblemEvaluator(p)
    num = symride.load(p.model).numeric(p.set, **x)
    spectrum = excitation_spectrum(p.excitation)
    lin, g = symride.gaussian_linearized_model(num, symride.get_excitation(p.excitation), ev.f, spectrum=spectrum)
    resp = DesignResponse(lin, spectrum, ev.f)
    s = resp.psd("z1", ev.rss_f)
    from symride.criteria import iso2631_1985 as iso85

    rss = math.sqrt(float(np.sum((s - iso85.boundary_psd("vertical", 4.0, ev.rss_f)) ** 2)))
    from symride.analysis.peaks import band_maximum

    peak = band_maximum(
        lambda f: resp.psd("suspension", f, "displacement"),
        (0.1, 20.0),
        grid=ev.f,
        values=resp.psd("suspension", ev.f, "displacement"),
        modes=resp.modes,
        breakpoints=spectrum.breakpoints,
    )
    return rss, peak.value, bool(g.converged.all())


@pytest.mark.parametrize("design", ["thesis", "friction-only", "light"], ids=["thesis", "friction-only", "light"])
def test_the_fast_evaluation_equals_the_plain_composition_of_public_functions(bounce_evaluator, design):
    x = BEFORE_ISSUE_25[design][0]
    p = load_problem("bounce_seat")
    assert p.model == "seat_bounce" and symride.load(p.model).spec.ride["operator"]["vertical"] == "z1"
    rss, peak, converged = _reference_evaluation(p, x)
    e = bounce_evaluator(x)
    assert converged and e.converged
    assert e.objective == pytest.approx(rss, rel=1e-9)
    assert e.constraints[0]["value"] == pytest.approx(peak, rel=1e-9)


ORDERS = {"forward": [0, 1, 2, 3], "reverse": [3, 2, 1, 0], "shuffled": [2, 0, 3, 1]}


@pytest.mark.parametrize("order", list(ORDERS), ids=list(ORDERS))
def test_a_designs_numbers_do_not_depend_on_the_designs_evaluated_before(order):
    """The kept grids and node values are functions of frequency alone: bit for bit the same numbers in any order."""
    designs = [BEFORE_ISSUE_25[k][0] for k in ("thesis", "low-corner", "light", "friction-only")]
    fresh = [_numbers(ProblemEvaluator(load_problem("bounce_seat"))(x)) for x in designs]
    ev = ProblemEvaluator(load_problem("bounce_seat"))
    seen = {i: _numbers(ev(designs[i])) for i in ORDERS[order]}
    assert [seen[i] for i in range(len(designs))] == fresh


def _spectra():
    from symride.design.response import InputSpectrum

    spectrum = excitation_spectrum("thesis_fit")
    kept = np.geomspace(0.1, 20.0, 50)
    return spectrum, InputSpectrum(spectrum, ["z0"], kept), kept


@pytest.mark.parametrize(
    "which",
    ["kept", "not-kept", "mixed", "below-the-data", "one-frequency"],
    ids=["kept", "not-kept", "mixed", "below-the-data", "one-frequency"],
)
def test_the_input_spectrum_is_the_excitations_at_every_frequency(which):
    spectrum, isp, kept = _spectra()
    rng = np.random.default_rng(7)
    f = {
        "kept": kept[5:20],
        "not-kept": np.sort(rng.uniform(0.3, 19.0, 40)),
        "mixed": np.sort(np.concatenate([kept[::3], rng.uniform(0.3, 19.0, 17)])),
        "below-the-data": np.array([0.11, 0.15, 0.19, 0.25]),  # the data start at 0.2 Hz: zero below
        "one-frequency": np.array([1.234]),
    }[which]
    expected = spectrum.at(f).input_matrix(["z0"])
    got = isp.input_matrix(["z0"], f)
    assert got.shape == expected.shape == (f.size, 1, 1)
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(isp.matrix(f, keep=True), expected)
    if which == "below-the-data":
        assert np.all(got[:3] == 0) and got[3, 0, 0].real > 0


def test_an_input_spectrum_of_several_axes_keeps_their_cross_spectra():
    from symride.design.response import InputSpectrum, input_axes_psd

    f = np.array([0.5, 1.0, 2.0, 4.0])
    psd = PSD(
        f,
        {"z": [1.0, 2.0, 3.0, 4.0], "x": [2.0, 2.0, 2.0, 2.0], "y": [5.0, 5.0, 5.0, 5.0]},
        {a: "(m/s^2)^2/Hz" for a in "zxy"},
        {("z", "x"): [0.5 + 0.1j, 0.5, 0.5, 0.5j]},
    )
    spectrum = excitation_spectrum(psd)
    g = np.array([0.7, 1.5, 3.0])
    isp = InputSpectrum(spectrum, ["x0", "z0"], f)
    np.testing.assert_array_equal(isp.input_matrix(["x0", "z0"], g), spectrum.at(g).input_matrix(["x0", "z0"]))
    assert input_axes_psd(psd, ["x0", "z0"]).axes == ["z", "x"]
    assert input_axes_psd(psd, ["q0"]) is psd  # none of its axes: itself (the input matrix is zero)


def test_kept_input_matrices_are_read_only_and_per_grid():
    from symride.design.response import MemoInputs

    memo = MemoInputs(symride.get_excitation("thesis_fit"), ["z0"])
    a, b = memo.input_matrix(["z0"], [1.0, 2.0]), memo.input_matrix(["z0"], [1.0, 3.0])
    assert memo.input_matrix(["z0"], [1.0, 2.0]) is a and a[1, 0, 0] != b[1, 0, 0]
    with pytest.raises(ValueError):
        a[0, 0, 0] = 1.0
    np.testing.assert_array_equal(a, symride.get_excitation("thesis_fit").input_matrix(["z0"], [1.0, 2.0]))


@pytest.mark.parametrize("receptance", ["modal", "direct"], ids=["modal", "direct"])
@pytest.mark.parametrize("zeta", [0.3, 0.02, 0.0], ids=["zeta0.3", "zeta0.02", "undamped"])
def test_the_links_base_deflections_are_the_closed_form(tmp_path, zeta, receptance):
    """A 1-DOF seat, friction F across its spring: the link's receptance is ``1 / Z0`` and its deflection per unit
    base acceleration ``M / Z0`` in size, ``Z0 = K - w^2 M + i w C`` (the modal expansion, or the direct solve
    for the undamped seat, whose expansion does not hold)."""
    from symride.nonlinear import eqlin

    m, fn = 80.0, 1.5
    k = m * (2 * math.pi * fn) ** 2
    c = 2 * zeta * math.sqrt(k * m)
    path = tmp_path / "one_dof.toml"
    path.write_text(one_dof_model_text({"nominal": {"M": m, "K": k, "C": c, "F": 20.0}}, friction=True))
    num = symride.load(str(path)).numeric("nominal")
    nl = eqlin.nonlinear_links(num)
    w = 2 * np.pi * np.geomspace(0.1, 20.0, 301)
    A, D0 = eqlin._base_deflections(num, nl.G, nl.G0, w, receptance)
    Z0 = k - w**2 * m + 1j * w * c
    np.testing.assert_allclose(A[:, 0, 0], 1 / Z0, rtol=1e-9)
    np.testing.assert_allclose(np.abs(D0[:, 0, 0]), m / np.abs(Z0), rtol=1e-9)
    basis = eqlin.BASE_BASES.get(num, lambda: None, key=nl.G.tobytes())
    if receptance == "modal":
        assert basis is not None and basis.finite == (zeta > 0)  # the undamped seat took the direct solve
    else:
        assert basis is None  # no expansion built


def test_an_unknown_receptance_is_refused():
    num = symride.load("seat_bounce").numeric("optimal")
    with pytest.raises(symride.errors.LinearizationError, match="receptance must be 'direct' or 'modal'"):
        symride.gaussian_linearized_model(
            num, symride.get_excitation("thesis_fit"), np.geomspace(0.1, 20, 50), receptance="lu"
        )


@pytest.mark.parametrize("name", PROBLEMS, ids=PROBLEMS)
def test_a_listing_shows_what_the_loaded_problem_holds(name):
    # symride problems lists from the files (catalog), the loader validates against the model: the same fields
    summary = {s.name: s for s in catalog.bundled_problem_summaries()}[name]
    p = load_problem(name)
    assert summary == catalog.ProblemSummary(
        p.name, p.model, p.title, p.thesis, {k: list(v) for k, v in p.variables.items()}, p.objective.kind,
        [c.label for c in p.constraints], p.depends_on, dict(p.thesis_optimum),
    )  # fmt: skip
