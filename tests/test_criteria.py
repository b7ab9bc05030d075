"""The criteria table: its contract, the criteria added through it (ISO 2631-1 Annex C comfort, MSDV, the
time-history VDV, MTVV and crest factor) against closed forms, a criterion registered from outside the
package working in every layer, and an unknown criterion refused in every layer."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.stats
from test_iso2631_1997 import TABLES

import symride
import symride.cli
from symride.criteria import iso2631_1997 as iso97
from symride.criteria.comfort import COMFORT_FACTORS, comfort_reactions
from symride.criteria.iso2631_1985 import CriterionError
from symride.criteria.table import (
    CRITERIA,
    Criterion,
    RideQuantities,
    check_criteria,
    get_criterion,
    register_criterion,
    unregister_criterion,
)
from symride.design.problems import (
    Constraint,
    Objective,
    ProblemError,
    ProblemEvaluator,
    load_problem,
    problem_from_data,
)
from symride.design.sweep import sweep
from symride.report.builder import ReportRecipe, write_report
from symride.report.recipe import RecipeError, load_recipe
from symride.ride import RideError, assess_ride

AXES_OF = {
    "vertical": ("Wk", "z"),
    "longitudinal": ("Wd", "x"),
    "lateral": ("Wd", "y"),
    "pitch": ("We", None),
    "roll": ("We", None),
}


def quantities(hours=8.0, weighted=None, floor=None, extra=None, histories=None, fs=None) -> RideQuantities:
    """Ride quantities of the axes of *weighted* (or of *histories*), as the ride builds them."""
    axes = list(weighted or histories)
    return RideQuantities(
        hours,
        {a: AXES_OF[a][0] for a in axes},
        {a: AXES_OF[a][1] for a in axes},
        {a: "rad/s^2" if AXES_OF[a][1] is None else "m/s^2" for a in axes},
        dict(weighted or {a: 0.0 for a in axes}),
        dict(floor or {}),
        dict(extra or {}),
        histories,
        fs,
    )


def sine(f0, amplitude, seconds, fs):
    t = np.arange(int(round(seconds * fs))) / fs
    return amplitude * np.sin(2 * np.pi * f0 * t)


# ---------------------------------------------------------------- the table and its contract


def test_every_bundled_criterion_states_its_contract():
    for c in CRITERIA.values():
        d = c.describe()
        assert d["title"] and d["source"] and d["unit"]
        assert c.scope in ("axis", "ride") and set(c.needs) <= {"psd", "history"}
    assert list(CRITERIA)[:6] == ["weighted_rms", "seat", "vdv", "vector_sum", "health", "vdv_estimate"]
    assert {"comfort", "comfort_reactions", "msdv", "vdv_history", "mtvv", "crest_factor"} <= set(CRITERIA)


class _Good(Criterion):
    name = "good_one"
    unit = "m/s^2"

    def compute(self, q, axis):
        return 1.0


def _variant(**attrs):
    return type("Variant", (_Good,), attrs)


@pytest.mark.parametrize(
    "criterion, message",
    [
        (object(), "instance (or subclass) of"),
        (_variant(name="1bad"), "must be an identifier"),
        (_variant(name="good_one; rm -rf"), "must be an identifier"),
        (_variant(scope="everywhere"), "scope must be one of axis, ride"),
        (_variant(needs=frozenset({"video"})), "needs must be a non-empty subset"),
        (_variant(needs=frozenset()), "needs must be a non-empty subset"),
        (_variant(unit="{speed}"), "may hold only {acc} and {len}"),
        (_variant(axes=["vertical"]), "axes must be None or a tuple"),
        (_variant(name="weighted_rms"), "already in the table"),
        (_variant(json_key="seat_value"), "JSON key 'seat_value' is criterion 'seat'"),
    ],
    ids=[
        "not-a-criterion",
        "name-digit",
        "name-injection",
        "scope",
        "needs-unknown",
        "needs-empty",
        "unit-field",
        "axes-list",
        "duplicate",
        "json-key-clash",
    ],
)
def test_register_refuses_a_bad_definition(criterion, message):
    before = dict(CRITERIA)
    with pytest.raises(
        CriterionError, match=message.replace("(", r"\(").replace(")", r"\)").replace("{", r"\{").replace("}", r"\}")
    ):
        register_criterion(criterion)
    assert CRITERIA == before  # nothing half-registered


def test_abstract_base_needs_compute():
    class NoCompute(Criterion):
        name = "no_compute"

    with pytest.raises(TypeError):
        NoCompute()


@pytest.mark.parametrize(
    "value, numeric, message",
    [
        ("a string", True, None),
        (float("nan"), True, None),
        ([1, 2], True, "not a number"),
        (True, True, "not a number"),
        ({"a": 1}, False, "give text or a list of text"),
        (3.0, False, "give text"),
    ],
    ids=["text-ok", "nan-ok", "list-for-number", "bool-for-number", "dict-verdict", "number-verdict"],
)
def test_evaluate_checks_what_compute_returns(value, numeric, message):
    c = _variant(compute=lambda self, q, axis: value, numeric=numeric)()
    q = quantities(weighted={"vertical": 1.0})
    if message is None:
        out = c.evaluate(q, "vertical")
        assert out == value or (out != out and value != value)
    else:
        with pytest.raises(CriterionError, match=message):
            c.evaluate(q, "vertical")


@pytest.mark.parametrize(
    "error",
    [ZeroDivisionError("division by zero"), KeyError("lateral"), ValueError("math domain error")],
    ids=["zero-division", "key", "value"],
)
def test_a_failing_compute_is_an_error_naming_the_criterion(error):
    def compute(self, q, axis):
        raise error

    c = _variant(compute=compute)()
    with pytest.raises(CriterionError, match=f"criterion 'good_one' failed on axis 'vertical': {type(error).__name__}"):
        c.evaluate(quantities(weighted={"vertical": 1.0}), "vertical")


# ---------------------------------------------------------------- frequency-domain weighting of time histories


@pytest.mark.parametrize("name", list(TABLES))
def test_frequency_domain_weighting_matches_the_standards_tables(name):
    """A sine at each one-third-octave centre (on a bin of a 2000 s record at 256 Hz) keeps its amplitude
    times the tabulated weighting factor, to the tables' rounding (1 %; the smallest Wf entries carry two
    figures): the analog response itself, bin by bin, with no warping."""
    fs, seconds = 256.0, 2000.0
    for f0, value in TABLES[name].items():
        y = iso97.weight_in_frequency_domain(name, sine(f0, 1.0, seconds, fs), fs)
        amplitude = math.sqrt(2) * iso97.rms(y)
        assert amplitude == pytest.approx(value / 1000, rel=max(0.01, 0.5 / value)), f"{name} at {f0} Hz"


@pytest.mark.parametrize(
    "x, fs, message",
    [
        (np.ones((3, 3)), 64.0, "1-D array"),
        (np.ones(1), 64.0, "at least 2"),
        (np.array([1.0, np.nan, 2.0]), 64.0, "non-finite"),
        (np.ones(10), 0.0, "sampling rate"),
        (np.ones(10), float("inf"), "sampling rate"),
    ],
    ids=["2d", "one-sample", "nan", "fs-zero", "fs-inf"],
)
def test_frequency_domain_weighting_refuses_bad_records(x, fs, message):
    with pytest.raises(CriterionError, match=message):
        iso97.weight_in_frequency_domain("Wk", x, fs)


# ---------------------------------------------------------------- MSDV (Wf)


def test_wf_peaks_near_0_16_hz_at_about_one():
    f = np.geomspace(0.05, 1.0, 20001)
    w = np.abs(iso97.weighting_response("Wf", f))
    assert 0.15 < f[np.argmax(w)] < 0.18 and w.max() == pytest.approx(1.01, abs=0.01)


@pytest.mark.parametrize("hours", [0.5, 2.0, 8.0], ids=["30min", "2h", "8h"])
def test_msdv_of_a_sinusoid_at_the_wf_peak(hours):
    """MSDV = |Wf(f0)| a sqrt(T/2) for a sinusoid of amplitude a over T seconds: from its PSD (a narrow band
    holding a^2/2, as the ride integrates) and from the weighted time history."""
    a, f0 = 1.5, 0.16  # Table 3: Wf(0.16 Hz) = 1.006
    T = hours * 3600
    expected = 1.006 * a * math.sqrt(T / 2)
    f = np.linspace(f0 - 1e-4, f0 + 1e-4, 201)
    wf_rms = iso97.weighted_rms_from_psd("Wf", f, np.full(f.size, a**2 / 2 / 2e-4))
    q = quantities(hours, {"vertical": 0.0}, extra={("vertical", "Wf"): wf_rms})
    assert get_criterion("msdv").evaluate(q, "vertical") == pytest.approx(expected, rel=0.01)
    fs = 8.0
    y = iso97.weight_in_frequency_domain("Wf", sine(f0, a, T, fs), fs)
    assert math.sqrt(np.sum(y**2) / fs) == pytest.approx(expected, rel=0.01)


def test_msdv_applies_to_the_vertical_axis_only():
    c = get_criterion("msdv")
    assert [a for a in AXES_OF if c.applies(a)] == ["vertical"] and c.weightings("vertical") == ("Wf",)
    with pytest.raises(CriterionError, match="must list it in its weightings"):
        quantities(weighted={"vertical": 1.0}).weighted("vertical", "Wf")


# ---------------------------------------------------------------- VDV, MTVV, crest factor of time histories


@pytest.mark.parametrize(
    "f0, axis",
    [(4.0, "vertical"), (1.0, "longitudinal"), (8.0, "vertical"), (0.5, "roll")],
    ids=["4Hz-z", "1Hz-x", "8Hz-z", "0.5Hz-roll"],
)
def test_vdv_of_a_sinusoid(f0, axis):
    """VDV = b (3T/8)^(1/4) for a weighted sinusoid of amplitude b = |W(f0)| a over the exposure T."""
    fs, seconds, a = 128.0, 100.0, 2.0
    wname = AXES_OF[axis][0]
    b = abs(iso97.weighting_response(wname, [f0])[0]) * a
    q = quantities(seconds / 3600, histories={axis: sine(f0, a, seconds, fs)}, fs=fs)
    assert get_criterion("vdv_history").evaluate(q, axis) == pytest.approx(b * (3 * seconds / 8) ** 0.25, rel=1e-6)
    day = replace(q, hours=8.0)  # the day: T / T_sim repetitions of the record
    assert get_criterion("vdv_history").evaluate(day, axis) == pytest.approx(b * (3 * 28800 / 8) ** 0.25, rel=1e-6)
    assert get_criterion("crest_factor").evaluate(q, axis) == pytest.approx(math.sqrt(2), rel=2e-3)
    assert get_criterion("mtvv").evaluate(q, axis) == pytest.approx(b / math.sqrt(2), rel=1e-3)


@pytest.mark.parametrize("burst_s", [0.25, 0.5, 1.0, 2.0, 5.0], ids=lambda s: f"{s}s")
def test_mtvv_of_a_rectangular_burst(burst_s):
    """A burst of constant level c lasting tau in silence: the 1 s running rms peaks at c sqrt(min(tau, 1))."""
    fs, c = 200.0, 3.0
    x = np.zeros(int(60 * fs))
    x[int(20 * fs) : int((20 + burst_s) * fs)] = c
    assert iso97.mtvv(x, fs) == pytest.approx(c * math.sqrt(min(burst_s, 1.0)), rel=1e-9)


@pytest.mark.parametrize("burst_s", [1.0, 2.0, 4.0], ids=lambda s: f"{s}s")
def test_mtvv_of_a_weighted_sine_burst(burst_s):
    """A burst of an 8 Hz sine (amplitude a, whole cycles) in 60 s of silence: the weighted MTVV is
    |Wk(8 Hz)| a / sqrt(2), the overall weighted rms that times sqrt(burst / 60 s)."""
    fs, a = 256.0, 2.0
    x = np.zeros(int(60 * fs))
    n0, n = int(20 * fs), int(burst_s * fs)
    x[n0 : n0 + n] = sine(8.0, a, burst_s, fs)
    q = quantities(1.0, histories={"vertical": x}, fs=fs)
    b = abs(iso97.weighting_response("Wk", [8.0])[0]) * a
    assert get_criterion("mtvv").evaluate(q, "vertical") == pytest.approx(b / math.sqrt(2), rel=0.02)
    assert iso97.rms(q.weighted_history("vertical")) == pytest.approx(
        b / math.sqrt(2) * math.sqrt(burst_s / 60), rel=0.02
    )


@pytest.mark.parametrize("seed", [1, 2, 3], ids=lambda s: f"seed{s}")
def test_crest_factor_of_gaussian_noise(seed):
    """The largest of n independent |N(0, 1)| samples lies below c with probability (2 Phi(c) - 1)^n: the
    crest factor of 2000 samples is between that law's 0.1 % and 99.9 % points (2.92 and 5.03)."""
    n = 2000
    x = np.random.default_rng(seed).standard_normal(n)
    lo, hi = (scipy.stats.norm.ppf((1 + p ** (1 / n)) / 2) for p in (0.001, 0.999))
    assert 2.9 < lo < 2.95 and 5.0 < hi < 5.05
    assert lo < iso97.crest_factor(x) < hi


def test_time_history_criteria_are_none_without_a_history():
    q = quantities(weighted={"vertical": 1.0})
    assert [get_criterion(n).evaluate(q, "vertical") for n in ("vdv_history", "mtvv", "crest_factor")] == [None] * 3
    with pytest.raises(CriterionError, match="method='simulate'"):
        q.weighted_history("vertical")


# ---------------------------------------------------------------- ISO 2631-1 Annex C comfort


@pytest.mark.parametrize(
    "a_v, expected",
    [
        (0.0, ["not uncomfortable"]),
        (0.3149, ["not uncomfortable"]),
        (0.315, ["a little uncomfortable"]),
        (0.4999, ["a little uncomfortable"]),
        (0.5, ["a little uncomfortable", "fairly uncomfortable"]),
        (0.63, ["a little uncomfortable", "fairly uncomfortable"]),
        (0.6301, ["fairly uncomfortable"]),
        (0.8, ["fairly uncomfortable", "uncomfortable"]),
        (1.0, ["fairly uncomfortable", "uncomfortable"]),
        (1.0001, ["uncomfortable"]),
        (1.25, ["uncomfortable", "very uncomfortable"]),
        (1.6, ["uncomfortable", "very uncomfortable"]),
        (1.6001, ["very uncomfortable"]),
        (2.0, ["very uncomfortable"]),
        (2.0001, ["very uncomfortable", "extremely uncomfortable"]),
        (2.5, ["very uncomfortable", "extremely uncomfortable"]),
        (2.5001, ["extremely uncomfortable"]),
        (40.0, ["extremely uncomfortable"]),
    ],
    ids=lambda v: f"{v}" if isinstance(v, float) else "",
)
def test_annex_c_reactions_at_the_band_edges(a_v, expected):
    assert comfort_reactions(a_v) == expected


@pytest.mark.parametrize(
    "value",
    [-0.1, float("nan"), float("inf"), "1.0", True, None],
    ids=["negative", "nan", "inf", "text", "bool", "none"],
)
def test_annex_c_refuses_a_non_value(value):
    with pytest.raises(CriterionError, match="finite number >= 0"):
        comfort_reactions(value)


def test_comfort_total_value_uses_the_comfort_factors_not_the_health_ones():
    w = {"vertical": 0.3, "longitudinal": 0.4, "lateral": 0.2, "roll": 1.0, "pitch": 0.5}
    q = quantities(weighted=w)
    expected = math.sqrt(0.3**2 + 0.4**2 + 0.2**2 + (0.63 * 1.0) ** 2 + (0.40 * 0.5) ** 2)
    assert get_criterion("comfort").evaluate(q) == pytest.approx(expected, rel=1e-12)
    assert get_criterion("vector_sum").evaluate(q) == pytest.approx(math.sqrt(0.09 + 0.56**2 + 0.28**2), rel=1e-12)
    assert get_criterion("comfort_reactions").evaluate(q) == comfort_reactions(expected)
    assert COMFORT_FACTORS["longitudinal"] == 1.0 != iso97.HEALTH_FACTORS["x"]


# ---------------------------------------------------------------- a criterion registered from outside the package


class A8ActionRatio(Criterion):
    """Daily exposure A(8) = k a_w sqrt(T / 8 h) over the EU exposure action value 0.5 m/s^2 (Directive
    2002/44/EC art. 3; k = 1.4 horizontal, 1 vertical): defined here, in the test, as a user would."""

    name = "a8_action_ratio"
    title = "A(8) over the EU daily exposure action value 0.5 m/s^2"
    source = "Directive 2002/44/EC, art. 3"
    unit = "-"
    axes = ("vertical", "longitudinal", "lateral")

    def compute(self, q, axis):
        k = iso97.HEALTH_FACTORS[q.directions[axis]]
        return k * q.weighted(axis) * math.sqrt(q.hours / 8.0) / 0.5


@pytest.fixture
def outside():
    c = register_criterion(A8ActionRatio)
    yield c
    unregister_criterion(c.name)


@pytest.fixture(scope="module")
def seat():
    return symride.load("seat_bounce")


def test_outside_criterion_through_assess_ride(outside, seat):
    r = assess_ride(seat, "thesis_fit", "nominal", hours=4.0, criteria=["a8_action_ratio", "weighted_rms"])
    v = r.axes["vertical"]
    assert v.criteria["a8_action_ratio"] == pytest.approx(v.weighted_rms * math.sqrt(0.5) / 0.5, rel=1e-12)
    d = r.as_dict()
    assert d["axes"]["vertical"]["a8_action_ratio"] == v.criteria["a8_action_ratio"]
    assert d["criteria"]["a8_action_ratio"]["values"] == {"vertical": v.criteria["a8_action_ratio"]}
    assert r.criterion("a8_action_ratio") == {"vertical": v.criteria["a8_action_ratio"]}


def test_outside_criterion_through_a_sweep(outside):
    s = sweep(
        "seat_bounce",
        "thesis_fit",
        vary={"Kz": [7000.0, 10000.0]},
        n_freq=100,
        criteria=["a8_action_ratio", "weighted_rms"],
    )
    assert np.allclose(s.column("vertical.a8_action_ratio"), 2 * s.column("vertical.weighted_rms"), rtol=1e-12)
    assert "vertical.a8_action_ratio" in s.to_csv().splitlines()[0]


def test_outside_criterion_as_a_problem_objective_and_constraint(outside):
    p = load_problem("bounce_seat")
    x = {k: (lo + hi) / 2 for k, (lo, hi) in p.variables.items()}
    mine = replace(
        p,
        objective=Objective("a8_action_ratio", "vertical"),
        constraints=(Constraint("a8_action_ratio", "vertical", max=10.0),),
    )
    reference = replace(p, objective=Objective("weighted_rms", "vertical"), constraints=())
    e, ref = ProblemEvaluator(mine)(x), ProblemEvaluator(reference)(x)
    assert e.objective == pytest.approx(2 * ref.objective, rel=1e-12)  # hours 8: A(8) = a_w
    assert e.constraints[0]["value"] == e.objective and e.constraints[0]["g"] == pytest.approx(1 - e.objective / 10)
    assert mine.objective.unit == "-"


class HostileText(Criterion):
    """A verdict whose text and description would run as HTML or as a spreadsheet formula if not neutralised."""

    name = "hostile_text"
    title = "<script>alert('title')</script>"
    source = '=HYPERLINK("http://x")'
    unit = "-"
    scope = "ride"
    numeric = False

    def compute(self, q, axis):
        return ["=cmd|' /C calc'!A0", "<img src=x onerror=alert(1)>"]


@pytest.fixture
def hostile():
    c = register_criterion(HostileText)
    yield c
    unregister_criterion(c.name)


def test_outside_criterion_in_the_report(outside, hostile, seat, tmp_path):
    """The registered criteria reach report.json, the page's criteria table and the criteria CSV; what a
    criterion supplies is escaped in the HTML and neutralised in the CSV."""
    recipe = ReportRecipe(n_freq=60, excitations=("thesis_fit",), analyses=("ride",), design=False)
    write_report([seat], tmp_path / "r", recipe, cache=False)
    data = json.loads((tmp_path / "r" / "report.json").read_text())
    ride = data["variants"][0]["rides"][0]
    assert ride["axes"]["vertical"]["a8_action_ratio"] == pytest.approx(
        2 * ride["axes"]["vertical"]["weighted_rms_1997"], rel=1e-12
    )
    html = (tmp_path / "r" / "seat_bounce.html").read_text()
    csv = (tmp_path / "r" / "seat_bounce-criteria.csv").read_text()
    assert "a8_action_ratio" in html and "a8_action_ratio,vertical," in csv
    assert "<script>alert" not in html and "<img src=x" not in html and "&lt;script&gt;" in html
    assert "\n=" not in csv and ",=" not in csv and "'=HYPERLINK" in csv


def test_outside_criterion_in_the_cli_json(outside, capsys):
    assert (
        symride.cli.main(
            [
                "ride",
                "seat_bounce",
                "--excitation",
                "thesis_fit",
                "--json",
                "--criteria",
                "a8_action_ratio,weighted_rms",
            ]
        )
        == 0
    )
    d = json.loads(capsys.readouterr().out)
    assert d["axes"]["vertical"]["a8_action_ratio"] == pytest.approx(2 * d["axes"]["vertical"]["weighted_rms_1997"])
    assert list(d["criteria"]) == ["a8_action_ratio", "weighted_rms"]  # in the order asked
    assert symride.cli.main(["criteria", "--json"]) == 0
    assert "a8_action_ratio" in [c["name"] for c in json.loads(capsys.readouterr().out)["criteria"]]


# ---------------------------------------------------------------- an unknown criterion refused in every layer


def _problem_data(kind_objective="weighted_rms", constraint=None):
    data = {
        "name": "p",
        "model": "seat_bounce",
        "variables": {"Kz": [5000.0, 9000.0]},
        "objective": {"kind": kind_objective, "axis": "vertical"},
    }
    if constraint:
        data["constraints"] = [constraint]
    return data


def _recipe_file(tmp_path):
    path = tmp_path / "recipe.toml"
    path.write_text('criteria = ["msdv", "no_such_criterion"]\n')
    return load_recipe(path)


LAYERS = {
    "table": lambda tmp: get_criterion("no_such_criterion"),
    "check": lambda tmp: check_criteria(["msdv", "no_such_criterion"]),
    "assess_ride": lambda tmp: assess_ride(symride.load("seat_bounce"), "thesis_fit", criteria=["no_such_criterion"]),
    "result": lambda tmp: assess_ride(symride.load("seat_bounce"), "thesis_fit", criteria=["msdv"]).criterion(
        "no_such_criterion"
    ),
    "sweep": lambda tmp: sweep("seat_bounce", "thesis_fit", vary={"Kz": [7000.0]}, criteria=["no_such_criterion"]),
    "objective": lambda tmp: Objective("no_such_criterion", "vertical"),
    "problem-file-objective": lambda tmp: problem_from_data(_problem_data("no_such_criterion")),
    "problem-file-constraint": lambda tmp: problem_from_data(
        _problem_data(constraint={"kind": "no_such_criterion", "axis": "vertical", "max": 1.0})
    ),
    "constraint": lambda tmp: Constraint("no_such_criterion", "vertical", max=1.0),
    "recipe": lambda tmp: ReportRecipe(criteria=("no_such_criterion",)),
    "recipe-file": _recipe_file,
}


@pytest.mark.parametrize("layer", list(LAYERS))
def test_unknown_criterion_refused(layer, tmp_path):
    with pytest.raises((CriterionError, ProblemError, RecipeError, RideError)) as info:
        LAYERS[layer](tmp_path)
    message = str(info.value)
    assert "no_such_criterion" in message and "msdv" in message and "weighted_rms" in message


@pytest.mark.parametrize(
    "argv, message",
    [
        (["ride", "seat_bounce", "--excitation", "thesis_fit", "--criteria", "no_such_criterion"], "no_such_criterion"),
        (["ride", "seat_bounce", "--excitation", "thesis_fit", "--criteria", " , "], "--criteria takes names"),
        (["ride", "seat_bounce", "--excitation", "iso8608_c", "--speeds", "1,2", "--criteria", "msdv"], "not --speeds"),
    ],
    ids=["unknown", "empty", "with-speeds"],
)
def test_cli_refuses_bad_criteria(argv, message, capsys):
    assert symride.cli.main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and message in captured.err and captured.err.startswith("symride: error:")


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: sweep("seat_bounce", "thesis_fit", vary={"Kz": [7000.0]}, criteria=["health"]), "a verdict"),
        (lambda: sweep("seat_bounce", "thesis_fit", vary={"Kz": [7000.0]}, criteria=["mtvv"]), "needs a time history"),
        (lambda: Objective("mtvv", "vertical"), "needs a time history"),
        (lambda: Objective("comfort_reactions"), "is a verdict"),
        (lambda: Objective("msdv", "roll"), "applies to the vertical axis"),
        (lambda: Objective("comfort", "vertical"), "value of the whole ride"),
        (lambda: Objective("seat"), "reads an operator axis"),
        (
            lambda: problem_from_data({**_problem_data(), "objective": {"kind": "comfort", "axis": "vertical"}}),
            "value of the whole ride",
        ),
        (
            lambda: problem_from_data(
                _problem_data(constraint={"kind": "msdv", "link": "suspension", "axis": "vertical", "max": 1.0})
            ),
            "not a link",
        ),
        (
            lambda: ProblemEvaluator(
                replace(load_problem("pitch_bounce_isolator"), constraints=(Constraint("msdv", "pitch", max=1.0),)),
                {"Ke": 5e4},
            ),
            "unknown target 'pitch' .valid: vertical",
        ),
        (
            lambda: problem_from_data(_problem_data(constraint={"kind": "msdv", "axis": "lateral", "max": 1.0})),
            "applies to the vertical axis",
        ),
    ],
    ids=[
        "sweep-verdict",
        "sweep-history",
        "objective-history",
        "objective-verdict",
        "objective-wrong-axis",
        "objective-ride-with-axis",
        "objective-axis-missing",
        "file-ride-with-axis",
        "constraint-on-a-link",
        "python-constraint-wrong-axis",
        "file-constraint-wrong-axis",
    ],
)
def test_a_criterion_where_it_cannot_be_used_is_refused(call, message):
    with pytest.raises((CriterionError, ProblemError), match=message):
        call()
