"""Input identification: a known spectrum is recovered from the responses it causes; studies are validated."""

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from conftest import sdof_model_text
from symride.cli import main
from symride.excitation.library import get_excitation
from symride.identify import (
    FLOOR,
    TABLE_5_1,
    TABLE_5_2,
    TABLE_5_3,
    IdentificationError,
    PeakForm,
    ResponseDatum,
    compare_study,
    identify_input,
    mark_holdout,
    read_study,
)
from symride.modelfile.spec import parse_source

STATEMENTS = TABLE_5_3.parent / "thesis_statements.toml"

TRUE = {"x.A1": 3.0, "x.fc1": 1.6, "x.B1": 0.25, "x.floor": 0.02}
FORM = PeakForm("x", ((0.8, 4.0),))


@pytest.fixture(scope="module")
def synthetic():
    """Peak PSDs of the longitudinal seat under a known spectrum, for six isolator variants, computed as the
    fit computes them (its Gaussian linearization on FIT_FREQS), so the test is of the fit's recovery alone."""
    model = symride.load("seat_longitudinal")
    f = symride.identify.FIT_FREQS
    psd = symride.identify._spectrum([FORM], list(TRUE.values()), f)
    output = model.spec.ride["operator"]["longitudinal"]
    data = []
    for kx, cx in [(3000, 80), (4000, 200), (6000, 200), (8000, 400), (10000, 800), (5000, 100), (7000, 300)]:
        num = model.numeric("nominal", Kx=float(kx), Cx=float(cx))
        spectrum = symride.gaussian_linearization(num, psd, [output], f, rtol=symride.identify.FIT_RTOL).psd[output]
        data.append(
            ResponseDatum(
                f"Kx {kx} Cx {cx}",
                "seat_longitudinal",
                "longitudinal",
                symride.identify.peak_value(f, spectrum),
                overrides={"Kx": float(kx), "Cx": float(cx)},
                holdout=kx == 7000,
            )
        )
    return data


@pytest.mark.slow
def test_a_known_spectrum_is_recovered(synthetic):
    result = identify_input(synthetic, [FORM])
    assert result.status == "converged"
    for name, value in TRUE.items():
        assert_allclose(result.parameters[name], value, rtol=0.02, err_msg=name)
    assert result.fit_error < 1e-3 and result.holdout_error < 1e-3  # the held-out variant is predicted too
    assert result.psd().axes == ["x"]


def test_too_few_data_for_the_form(synthetic):
    with pytest.raises(IdentificationError, match="fitted data for 7 parameters"):
        identify_input(synthetic[:3], [PeakForm("x", ((0.8, 2.0), (2.0, 4.0)))])


def test_holdout_is_seeded_and_a_third():
    data = read_study(TABLE_5_1)
    a, b = mark_holdout(data, seed=4), mark_holdout(data, seed=4)
    assert [d.holdout for d in a] == [d.holdout for d in b] and sum(d.holdout for d in a) == round(len(data) / 3)


def test_table_5_1_study_reads_every_row():
    data = read_study(TABLE_5_1)
    assert len(data) == 25
    assert {d.model for d in data} == {"seat_bounce", "seat_longitudinal", "seat_lateral"}
    assert data[0].overrides == {"Kc": 10000.0} and data[0].value == 49.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = 'upward'\nvalue = 1.0\n", "unknown axis"),
        ("[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = 'vertical'\nvalue = -1.0\n", "positive number"),
        ("[[rows]]\nlabel = 'a'\n", "missing model, axis, value"),
        ("[[rows]]\nlabel = 'a'\nmodel = 'm'\naxis = 'vertical'\nvalue = 1.0\ncolour = 1\n", "unknown key"),
        ("rows = 3\n", "needs \\[\\[rows\\]\\]"),
        ("= nope", "not valid TOML"),
    ],
    ids=["axis", "value", "missing", "key", "no-rows", "toml"],
)
def test_malformed_studies(tmp_path, text, message):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(IdentificationError, match=message):
        read_study(path)


def test_bad_forms():
    with pytest.raises(IdentificationError, match="0 < low < high"):
        PeakForm("z", ((3.0, 1.0),))


@pytest.mark.slow
def test_identify_command(capsys, tmp_path, synthetic):
    study = tmp_path / "study.toml"
    study.write_text(
        "".join(
            f"[[rows]]\nlabel = '{d.label}'\nmodel = '{d.model}'\naxis = '{d.axis}'\nvalue = "
            f"{d.value!r}\noverrides = {{ Kx = {d.overrides['Kx']}, Cx = {d.overrides['Cx']} }}\n"
            for d in synthetic
        )
    )
    out = tmp_path / "fit.psd"
    assert main(["identify", str(study), "--form", "x:0.8-4", "--write", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert_allclose(data["parameters"]["x.fc1"], TRUE["x.fc1"], rtol=0.02)
    assert symride.read_psd_file(out).axes == ["x"]
    assert data["trend_agreement"] is None and data["trends"] == []  # every row varies two parameters
    assert main(["identify", str(study), "--form", "x-nope"]) == 2


def test_trends_pair_rows_of_the_same_parameter_and_axis():
    rows = [
        {
            "label": f"{p}{i} {a}",
            "model": "m",
            "axis": a,
            "parameter": p,
            "stated": s,
            "predicted": q,
            "ratio": q / s,
            "holdout": False,
            "kind": "peak",
            "relation": "=",
            "satisfied": None,
        }
        for p, i, a, s, q in [
            ("K", 1, "vertical", 1.0, 1.0),
            ("K", 1, "pitch", 5.0, 5.0),
            ("K", 2, "vertical", 2.0, 3.0),
            ("K", 2, "pitch", 4.0, 6.0),
            ("C", 1, "vertical", 1.0, 1.0),
            ("C", 2, "vertical", 0.5, 0.7),
        ]
    ]
    result = symride.StudyComparison(rows)
    trends = {(t["from"], t["to"]): t["agrees"] for t in result.trends()}
    assert trends == {
        ("K1 vertical", "K2 vertical"): True,
        ("K1 pitch", "K2 pitch"): False,
        ("C1 vertical", "C2 vertical"): True,
    }
    assert result.trend_agreement == pytest.approx(2 / 3)


# ---------------------------------------------------------------- kinds of data, against analytic results
SDOF = sdof_model_text(100.0, 39478.4176, 251.327412)
S0 = 0.5  # white floor bounce PSD, (m/s^2)^2/Hz; the model: fn = 3.162 Hz, zeta = 0.063


def sdof_reference():
    """Peak of |T|^2 S0 for base excitation of a linear SDOF: at r^2 = (sqrt(1 + 8 zeta^2) - 1) / (4 zeta^2)."""
    m, k, c = 100.0, 39478.4176, 251.327412
    wn = math.sqrt(k / m)
    zeta = c / (2 * math.sqrt(k * m))
    r2 = (math.sqrt(1 + 8 * zeta**2) - 1) / (4 * zeta**2)
    r = math.sqrt(r2)
    t2 = (1 + (2 * zeta * r) ** 2) / ((1 - r2) ** 2 + (2 * zeta * r) ** 2)
    return r * wn / (2 * math.pi), t2 * S0


@pytest.fixture()
def sdof_file(tmp_path):
    path = tmp_path / "sdof.toml"
    path.write_text(SDOF)
    return str(path)


def white(level=S0):
    f = np.geomspace(0.1, 30.0, 400)
    return symride.PSD(f, {"z": np.full(f.size, level)}, {"z": "(m/s^2)^2/Hz"}, name="white")


@pytest.mark.parametrize("kind", ["peak", "peak_frequency"], ids=["level", "frequency"])
def test_sdof_peak_against_the_analytic_transmissibility(sdof_file, kind):
    f_peak, s_peak = sdof_reference()
    d = ResponseDatum("sdof", sdof_file, "vertical", 1.0, kind=kind)
    got = compare_study([d], white(), n_freq=600).rows[0]["predicted"]
    assert_allclose(got, f_peak if kind == "peak_frequency" else s_peak, rtol=2e-3)


@pytest.mark.parametrize("at", [0.3, 2.0, 8.0], ids=["below", "near", "above"])
def test_level_reads_the_spectrum_at_a_frequency(sdof_file, at):
    """|T(at)|^2 S0 of the SDOF, interpolated from the analysis grid."""
    r, zeta = at / 3.16227766, 251.327412 / (2 * math.sqrt(39478.4176 * 100.0))
    t2 = (1 + (2 * zeta * r) ** 2) / ((1 - r * r) ** 2 + (2 * zeta * r) ** 2)
    d = ResponseDatum("level", sdof_file, "vertical", 1.0, kind="level", at=at)
    assert_allclose(compare_study([d], white(), n_freq=600).rows[0]["predicted"], t2 * S0, rtol=2e-3)


def test_exposure_residual_vanishes_at_the_predicted_hours():
    """The residual (log of the boundary level over the worst weighted band) is zero when the stated
    exposure is the predicted one, so fitting exposures and reporting hours agree."""
    psd = get_excitation("iso_tractor_class2")
    first = compare_study([ResponseDatum("floor", FLOOR, "vertical", 1.0, kind="exposure")], psd).rows[0]
    hours = first["predicted"]
    assert 1 / 60 < hours < 24
    again = ResponseDatum("floor", FLOOR, "vertical", hours, kind="exposure")
    f = np.geomspace(0.2, 20, 300)
    _, res = symride.identify._Evaluator([again], "auto", f)(psd)
    assert abs(res[0]) < 1e-9


@pytest.mark.parametrize(
    ("relation", "value", "satisfied"),
    [(">", 1.0, True), (">", 100.0, False), ("<", 100.0, True), ("<", 1.0, False)],
    ids=["above-met", "above-missed", "below-met", "below-missed"],
)
def test_bounds_cost_nothing_when_met(relation, value, satisfied):
    psd = get_excitation("iso_tractor_class2")  # peak 5.5 (m/s^2)^2/Hz
    d = ResponseDatum("b", FLOOR, "vertical", value, relation=relation)
    f = np.geomspace(0.2, 20, 300)
    _, res = symride.identify._Evaluator([d], "auto", f)(psd)
    assert (res[0] == 0.0) == satisfied
    row = compare_study([d], psd).rows[0]
    assert row["satisfied"] is satisfied
    assert math.isnan(compare_study([d], psd).fit_error)  # bounds are not errors


def test_a_band_selects_a_second_peak():
    psd = get_excitation("silsoe_approx")  # roll peaks at 1 and 3 Hz
    rows = compare_study(
        [
            ResponseDatum("1", FLOOR, "roll", 1.0, kind="peak_frequency", band=(0.5, 2.0)),
            ResponseDatum("3", FLOOR, "roll", 3.0, kind="peak_frequency", band=(2.0, 4.5)),
        ],
        psd,
    ).rows
    assert_allclose([r["predicted"] for r in rows], [1.0, 3.0], rtol=0.01)


def test_outputs_and_displacements_are_read():
    """A link's displacement PSD is its relative motion: the bounce seat's suspension under the class 2 input."""
    d = ResponseDatum("travel", "seat_bounce", "vertical", 1e-4, output="suspension", quantity="displacement")
    row = compare_study([d], get_excitation("iso_tractor_class2")).rows[0]
    num = symride.load("seat_bounce").numeric()
    f = np.geomspace(0.2, 20, 300)
    direct = symride.gaussian_linearization(
        num, get_excitation("iso_tractor_class2"), ["suspension"], f, quantity="displacement"
    ).psd["suspension"]
    assert_allclose(row["predicted"], symride.identify.peak_value(f, direct), rtol=1e-9)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"kind": "mean"}, "unknown kind"),
        ({"relation": ">="}, "unknown relation"),
        ({"kind": "level"}, "'at' .* required"),
        ({"at": 2.0}, "'at' .* required by kind 'level' and only by it"),
        ({"band": (3.0, 1.0)}, "band must be"),
        ({"kind": "exposure", "axis": "roll"}, "translational axes only"),
        ({"kind": "exposure", "value": 30.0}, "1/60 to 24 hours"),
        ({"weight": 0.0}, "weight"),
        ({"quantity": "jerk"}, "quantity"),
    ],
    ids=["kind", "relation", "level-at", "at-alone", "band", "exposure-roll", "exposure-hours", "weight", "quantity"],
)
def test_malformed_data(fields, message):
    base = {"label": "x", "model": "seat_bounce", "axis": "vertical", "value": 1.0}
    with pytest.raises(IdentificationError, match=message):
        ResponseDatum(**{**base, **fields})


def test_unknown_output_names_the_valid_ones():
    d = ResponseDatum("x", "seat_roll", "roll", 1.0, output="relative_rol")
    with pytest.raises(IdentificationError, match="did you mean relative_roll"):
        compare_study([d], get_excitation("silsoe_approx"))


def test_holdout_takes_table_rows_only():
    data = read_study(TABLE_5_3) + read_study(STATEMENTS)
    held = mark_holdout(data, 0.5, seed=2)
    assert not any(d.holdout for d in held if d.kind != "peak" or d.relation != "=")
    assert sum(d.holdout for d in held) == round(0.5 * sum(d.kind == "peak" and d.relation == "=" for d in data))


@pytest.mark.parametrize("path", [TABLE_5_1, TABLE_5_2, TABLE_5_3, STATEMENTS], ids=["5.1", "5.2", "5.3", "statements"])
def test_thesis_studies_read_and_name_known_models(path):
    data = read_study(path)
    names = set(symride.bundled_models())
    assert {d.model for d in data} <= names | {FLOOR}


@pytest.mark.slow
def test_multistart_is_seeded(synthetic):
    a = identify_input(synthetic[:5], [FORM], starts=2, seed=3, max_nfev=5)
    b = identify_input(synthetic[:5], [FORM], starts=2, seed=3, max_nfev=5)
    assert a.parameters == b.parameters and a.evaluations == b.evaluations
    with pytest.raises(IdentificationError, match="starts must be"):
        identify_input(synthetic, [FORM], starts=0)
    with pytest.raises(IdentificationError, match="initial: unknown parameter"):
        identify_input(synthetic, [FORM], initial={"x.A9": 1.0})


def test_identify_compares_a_given_spectrum(capsys):
    assert main(["identify", "table5.3", "--excitation", "silsoe_approx", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["rows"]) == 44 and len(data["trends"]) == 29
    direct = compare_study(read_study(TABLE_5_3), get_excitation("silsoe_approx"))
    assert data["trend_agreement"] == pytest.approx(direct.trend_agreement)
    assert main(["identify", "statements", "--excitation", "silsoe_approx"]) == 0
    text = capsys.readouterr().out
    assert "bounds met" in text and "(met)" in text and "floor roll: second peak at 3 Hz" in text


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["table5.3", "--excitation", "silsoe_approx", "--starts", "3"], "no --form, --starts or --write"),
        (["table5.3", "--excitation", "no_such_spectrum"], "no_such_spectrum"),
        (["table9.9"], "table9.9"),
    ],
    ids=["fit-options", "unknown-excitation", "unknown-study"],
)
def test_identify_command_errors(capsys, args, message):
    assert main(["identify", *args]) == 2
    assert message in capsys.readouterr().err


# ---------------------------------------------------------------- the shipped fit
RESULTS = (
    json.loads((Path(__file__).resolve().parents[1] / "studies" / "results" / "thesis_fit.json").read_text())
    if (Path(__file__).resolve().parents[1] / "studies" / "results" / "thesis_fit.json").is_file()
    else None
)


@pytest.fixture(scope="module")
def thesis_rows():
    return [
        d
        for key in ("table5.1", "table5.2", "table5.3", "statements")
        for d in read_study(symride.identify.THESIS_STUDIES[key])
    ]


@pytest.fixture(scope="module")
def shipped(thesis_rows):
    return compare_study(thesis_rows, get_excitation("thesis_fit"))


def test_the_shipped_file_reproduces_its_fit(shipped):
    """The data file (241 frequencies) gives the fitted spectrum's trends and errors (docs/thesis-fit.md)."""
    if RESULTS is None:
        pytest.skip("studies/results/thesis_fit.json is not in this tree")
    fit = RESULTS["shipped"]["summary"]["all"]
    t = shipped.trends()
    assert sum(x["agrees"] for x in t) == fit["trends_agreeing"] and len(t) == fit["trends"]
    assert shipped.fit_error == pytest.approx(fit["fit_error"], abs=0.02)
    assert all(r["converged"] for r in shipped.rows)  # every prediction rests on a converged linearization


def test_the_fit_predicts_the_thesis_better_than_the_reconstruction(thesis_rows, shipped):
    approx = compare_study(thesis_rows, get_excitation("silsoe_approx"))
    assert shipped.fit_error < 0.6 * approx.fit_error  # 37 % against 65 %
    assert shipped.bounds_satisfied >= approx.bounds_satisfied
    # (the trends are close, 47 and 53 of 71, and a near-tie pair can flip with numerical noise: not compared)


def test_the_fit_keeps_the_input_the_text_describes():
    p = get_excitation("thesis_fit")
    f = np.geomspace(0.3, 10, 2000)
    s = p.at(f).auto
    assert 2.4 < f[np.argmax(s["z"])] < 3.0  # bounce: class 2 peak near 2.65 Hz
    assert 0.9 < f[np.argmax(s["y"])] < 1.3  # lateral resonance 1.1 Hz
    mask = (f > 2.0) & (f < 4.5)
    assert 2.7 < f[mask][np.argmax(s["phi"][mask])] < 3.3  # the second roll peak at 3 Hz


# ---------------------------------------------------------------- issue 22: study files read strictly
_ROW = "[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = 'vertical'\nvalue = 1.0\n"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("holdout = 'false'\n", "holdout must be true or false \\(a TOML boolean, unquoted\\), got 'false'"),
        ("holdout = 'true'\n", "holdout must be true or false"),
        ("holdout = 0\n", "holdout must be true or false .*got 0"),
        ("holdout = 1\n", "holdout must be true or false .*got 1"),
        ("weight = true\n", "weight must be a finite number"),
        ("weight = nan\n", "weight must be a finite number"),
        ("at = inf\nkind = 'level'\n", "at must be a finite number"),
        ("overrides = { Kz = nan }\n", "overrides must be a table of finite numbers"),
        ("overrides = { Kz = true }\n", "overrides must be a table of finite numbers"),
        ("band = []\n", "band must be \\[low, high\\]"),
        ("band = [nan, 2.0]\n", "band must be \\[low, high\\]"),
        ("set = 3\n", "set must be a non-empty string, got 3"),
        ("kind = ''\n", "kind must be a non-empty string"),
        ("varies = ['Kz']\n", "varies must be a non-empty string"),
    ],
    ids=[
        "holdout-false-string",
        "holdout-true-string",
        "holdout-0",
        "holdout-1",
        "weight-bool",
        "weight-nan",
        "at-inf",
        "override-nan",
        "override-bool",
        "band-empty",
        "band-nan",
        "set-int",
        "kind-empty",
        "varies-list",
    ],
)
def test_study_fields_are_typed_strictly(tmp_path, extra, message):
    path = tmp_path / "s.toml"
    path.write_text(_ROW + extra)
    with pytest.raises(IdentificationError, match=message):
        read_study(path)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("rows = ['a']\n", "row 1: a row must be a table"),
        ("rows = [1, 2]\n", "row 2: a row must be a table"),
        ("rows = []\n", "needs \\[\\[rows\\]\\]"),
        ("[[rows]]\nlabel = 5\nmodel = 'seat_bounce'\naxis = 'vertical'\nvalue = 1.0\n", "label must be a non-empty"),
        ("[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = true\nvalue = 1.0\n", "axis must be a non-empty"),
        ("[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = 'vertical'\nvalue = true\n", "value must be a positive"),
        ("[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = 'vertical'\nvalue = nan\n", "value must be a positive"),
        (_ROW + _ROW, "row 2: label 'a' is also row 1's"),
    ],
    ids=["string-row", "int-rows", "empty-rows", "label-int", "axis-bool", "value-bool", "value-nan", "duplicate"],
)
def test_study_rows_that_are_not_rows(tmp_path, text, message):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(IdentificationError, match=message):
        read_study(path)


def test_every_problem_of_a_study_comes_at_once(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(
        _ROW
        + "holdout = 'false'\n"
        + "[[rows]]\nlabel = 'b'\nmodel = 5\naxis = 'vertical'\nvalue = nan\nweight = true\n"
    )
    with pytest.raises(IdentificationError) as info:
        read_study(path)
    assert len(info.value.problems) == 4  # holdout; model, value, weight of row 2


@pytest.mark.parametrize("holdout", ["false", 0, 1, None], ids=["string", "zero", "one", "none"])
def test_a_datum_takes_a_boolean_holdout(holdout):
    with pytest.raises(IdentificationError, match="holdout must be True or False"):
        ResponseDatum("a", "seat_bounce", "vertical", 1.0, holdout=holdout)


@pytest.mark.parametrize(
    ("forms", "message"),
    [
        ([FORM, PeakForm("phi", ((1.0, 3.0),))], "form 'phi': no fitted datum reads excitation axis 'phi'"),
        ([FORM, PeakForm("z", ((1.0, 3.0),))], "form 'z': no fitted datum reads excitation axis 'z'"),
        ([PeakForm("sideways", ((1.0, 3.0),)), FORM], "form 'sideways': no fitted datum reads"),
        ([PeakForm("y", ((1.0, 3.0),))], "form 'y': .*the fitted data read x"),
    ],
    ids=["roll", "vertical", "unknown-axis", "only-an-unread-axis"],
)
def test_a_form_no_datum_reads_is_refused(synthetic, forms, message):
    with pytest.raises(IdentificationError, match=message) as info:
        identify_input(synthetic, forms)
    assert "unidentifiable" in str(info.value)


def test_a_floor_datum_on_an_axis_without_a_form_is_refused(synthetic):
    floor = ResponseDatum("floor z", FLOOR, "vertical", 0.1, kind="level", at=2.0)
    with pytest.raises(IdentificationError, match="datum 'floor z': reads the floor spectrum's vertical axis"):
        identify_input(synthetic + [floor], [FORM])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"initial": {"x.A1": float("nan")}}, "initial: values must be positive finite numbers"),
        ({"initial": {"x.A1": -1.0}}, "initial: values must be positive finite numbers"),
        ({"starts": True}, "starts must be an integer"),
        ({"seed": -1}, "seed must be an integer from 0 to 4294967295"),
    ],
    ids=["initial-nan", "initial-negative", "starts-bool", "seed-negative"],
)
def test_bad_fit_options(synthetic, kwargs, message):
    with pytest.raises(symride.errors.SymrideError, match=message):
        identify_input(synthetic, [FORM], **kwargs)


@pytest.mark.parametrize(
    ("fraction", "seed"),
    [(float("nan"), 1), (1.0, 1), (-0.1, 1), (0.3, -1), (0.3, 2**32)],
    ids=["nan", "one", "negative", "seed-negative", "seed-2^32"],
)
def test_bad_holdout_marking(fraction, seed):
    with pytest.raises(symride.errors.SymrideError, match="fraction must be in|seed must be an integer"):
        mark_holdout(read_study(TABLE_5_1), fraction, seed)


@pytest.mark.parametrize(
    "name", ["table9.9", "tabel5.1", "Thesis", "table5.1.toml"], ids=["unknown", "typo", "case", "missing-file"]
)
def test_an_unknown_study_lists_the_bundled_ones(capsys, name):
    assert main(["identify", name]) == 2
    err = capsys.readouterr().err
    assert f"unknown study {name!r}" in err and "table5.1, table5.2, table5.3, statements, thesis" in err


def test_a_string_row_is_a_clear_error_in_the_cli(capsys, tmp_path):
    (tmp_path / "s.toml").write_text('rows = ["a"]\n')
    assert main(["identify", str(tmp_path / "s.toml")]) == 2
    err = capsys.readouterr().err
    assert "a row must be a table" in err and "internal error" not in err


def test_unknown_models_sets_and_parameters_are_named_with_their_rows_at_once():
    data = [
        ResponseDatum("no model", "nope_model", "vertical", 1.0),
        ResponseDatum("no set", "seat_bounce", "vertical", 1.0, set="sideways"),
        ResponseDatum("no parameter", "seat_bounce", "vertical", 1.0, overrides={"Qz": 1.0}),
        ResponseDatum("no axis", "seat_bounce", "roll", 1.0),
    ]
    with pytest.raises(IdentificationError) as info:
        compare_study(data, get_excitation("thesis_fit"))
    problems = info.value.problems
    assert len(problems) == 4
    for p, label, hint in zip(
        problems, ["no model", "no set", "no parameter", "no axis"], ["nope_model", "sideways", "Qz", "roll"]
    ):
        assert p.startswith(f"datum {label!r}: ") and hint in p and ("valid" in p or "its axes" in p), p


# ---------------------------------------------------------------- scheme A at App. IV's spacing
TABLES = None


def _tables():
    global TABLES
    if TABLES is None:
        TABLES = read_study(TABLE_5_1) + read_study(TABLE_5_2) + read_study(TABLE_5_3)
    return TABLES


def test_unknown_method_lists_scheme_a():
    with pytest.raises(IdentificationError, match="scheme_a"):
        compare_study(read_study(TABLE_5_1)[:2], get_excitation("silsoe_approx"), method="harmonic")


@pytest.mark.parametrize("rows", [slice(40, 46), slice(60, 66)], ids=["cab5-K1-K4", "cab5-C5"])
def test_scheme_a_leaves_linear_models_alone(rows):
    data = read_study(TABLE_5_3)[rows]
    psd = get_excitation("thesis_fit")
    a = compare_study(data, psd, method="scheme_a")
    b = compare_study(data, psd)
    assert [r["predicted"] for r in a.rows] == [r["predicted"] for r in b.rows]


@pytest.mark.slow
@pytest.mark.parametrize("excitation", ["silsoe_approx"])
def test_scheme_a_scores_do_not_depend_on_the_grid(excitation):
    """The seats' rows (the nonlinear ones), peaks refined off the grid, the upper branch where a harmonic's
    response jumps; exact ties are flat on any grid.  A peak at the end of an upper branch is found within the
    branch search's amplitude sampling (about 2 %).

    Every one-link seat's row, and of the two-link pitch seat's 34 (the general path, about 1 s a row at
    700 frequencies: two thirds of this test's time) the 16 that vary its friction and dampers, the laws
    the linearization acts on."""
    psd = get_excitation(excitation)
    seats = [
        d
        for d in read_study(TABLE_5_1) + read_study(TABLE_5_2)
        if d.model != "seat_pitch" or d.label.startswith(("F_z", "C_z", "C_theta"))
    ]
    assert sum(d.model == "seat_pitch" for d in seats) == 16
    coarse = compare_study(seats, psd, method="scheme_a", n_freq=300)
    fine = compare_study(seats, psd, method="scheme_a", n_freq=700)
    assert coarse.firm_trend_agreement == fine.firm_trend_agreement
    ratio = np.array([r["predicted"] for r in fine.rows]) / np.array([r["predicted"] for r in coarse.rows])
    assert np.max(np.abs(ratio - 1)) < 0.03


@pytest.mark.parametrize(
    "model,overrides",
    [("seat_bounce", {"Fz": 80.0}), ("seat_longitudinal", {"Cx": 800.0})],
    ids=["bounce-Fz80", "longitudinal-Cx800"],
)
def test_scheme_a_is_the_per_harmonic_linearization_at_the_rule_spacing(model, overrides):
    """Independent of the evaluator: the harmonic at f linearized alone at amplitude sqrt(2 S df)."""
    psd = get_excitation("thesis_fit")
    m = symride.load(model)
    axis = next(iter(m.spec.ride["operator"]))
    d = ResponseDatum("row", model, axis, 1.0, overrides=overrides)
    predicted = compare_study([d], psd, method="scheme_a").rows[0]["predicted"]
    num = m.numeric("nominal", **overrides)
    f = np.geomspace(0.2, 20.0, 20000)  # a fine grid: the evaluator refines its peaks
    inp = num.inputs[0]
    ax = inp[:-1]
    dense = np.geomspace(0.2, 20.0, 4000)
    df = symride.excitation.timeseries.rms_half_power_spacing(dense, psd.at(dense).auto[ax])
    S = psd.at(f).auto[ax]
    out = m.spec.ride["operator"][axis]
    lin = symride.harmonic_linearization(num, inp, np.sqrt(2 * S * df), f, [out])
    response = np.abs(lin.H[:, 0]) ** 2 * S
    assert predicted == pytest.approx(response.max(), rel=1e-4)


# ---------------------------------------------------------------- issue 23: the tables' own baselines and units

_TABLE_FILES = {"Table 5.1": TABLE_5_1, "Table 5.2": TABLE_5_2, "Table 5.3": TABLE_5_3}
_COLUMNS = {
    "BOUNCE": "vertical",
    "LONGITUDINAL": "longitudinal",
    "LATERAL": "lateral",
    "PITCH": "pitch",
    "ROLL": "roll",
}
#: (model, set) of every table baseline set the bundled studies use
_TABLE_SETS = sorted(
    {(d.model, d.set) for path in _TABLE_FILES.values() for d in read_study(path) if d.set.startswith("table")}
)
_SOURCED = [(m, s, p) for m, s in _TABLE_SETS for p in symride.load(m).spec.sets[s].sources]


def test_every_table_model_but_one_reads_its_tables_baseline():
    """Every row names a table set, except Model I's seat rows ('K4', 'C4'), which repeat no value."""
    rows = [d for path in _TABLE_FILES.values() for d in read_study(path)]
    assert {d.model for d in rows if not d.set.startswith("table")} == {"cab_seat_bounce"}
    assert ("seat_bounce", "table5_1") in _TABLE_SETS and ("cab5", "table5_3_lateral_isolator") in _TABLE_SETS
    assert all(len({v for v in d.overrides.values()}) == 1 for d in rows)  # one varied value per row


@pytest.mark.parametrize("model, set_name, parameter", _SOURCED, ids=[f"{m}-{s}-{p}" for m, s, p in _SOURCED])
def test_each_baseline_value_is_its_tables_repeated_cell(model, set_name, parameter):
    """The value equals a cited cell's; every cited table cell is a row of the bundled study (same value
    varied, same column, same printed peak), and the table cells cited for one value print the same
    peak within the reading (10 %): the value is where the table repeats itself."""
    value = symride.load(model).spec.sets[set_name].values[parameter]
    cells = [parse_source(c) for c in symride.load(model).spec.sets[set_name].sources[parameter]]
    assert any(math.isclose(c.value, value, rel_tol=1e-9) for c in cells)
    table = [c for c in cells if c.column is not None]
    for c in table:
        rows = [
            d
            for d in read_study(_TABLE_FILES[c.where])
            if d.axis == _COLUMNS[c.column]
            and d.value == c.printed
            and any(math.isclose(v, c.value, rel_tol=1e-9) for v in d.overrides.values())
        ]
        assert rows, f"{c.text}: no row of the {c.where} study"
    by_column = {}
    for c in table:
        by_column.setdefault(c.column, []).append(c.printed)
    for column, printed in by_column.items():
        assert max(printed) / min(printed) <= 1.10, (column, printed)


# the baselines the issue read from the repeated values, each checked against the shipped set
_BASELINES = [
    ("seat_bounce", "table5_1", {"Kc": 30000.0, "Kz": 8500.0, "Fz": 10.0, "Cz": 200.0}),
    ("seat_lateral", "table5_1", {"Ky": 4000.0, "Cy": 200.0, "Fy": 25.0}),
    ("seat_lateral", "table5_1_friction", {"Cy": 2000.0, "Fy": 25.0}),
    ("seat_longitudinal", "table5_1", {"Kx": 6000.0, "Cx": 80.0}),
    ("seat_pitch", "table5_2", {"Cz": 100.0, "Fz": 20.0, "Kth": 3000.0, "Cth": 100.0, "Ke": 10000.0}),
    ("seat_roll", "table5_2", {"Kph": 3000.0, "Ke": 8000.0}),
    ("cab5", "table5_3_mounts", {"K1": 10000.0, "C1": 2000.0, "K5": 8000.0, "C5": 1750.0, "K6": 19000.0, "C6": 1100.0}),
    ("cab5", "table5_3_lateral_isolator", {"K5": 10000.0, "C5": 1780.0, "C1": 1000.0}),
    ("cab_seat_bounce_lateral", "table5_3_seat_lateral", {"K8": 9000.0, "C8": 200.0, "C5": 1750.0}),
]


@pytest.mark.parametrize("model, set_name, expected", _BASELINES, ids=[f"{m}-{s}" for m, s, _ in _BASELINES])
def test_the_shipped_baselines(model, set_name, expected):
    values = symride.load(model).spec.sets[set_name].values
    assert {k: values[k] for k in expected} == expected


_LATERAL = [d for d in read_study(TABLE_5_3) if d.axis == "lateral"]


@pytest.mark.parametrize("datum", _LATERAL, ids=[d.label for d in _LATERAL])
def test_table_5_3_lateral_is_the_cab_floor(datum):
    """Sect. 5.3.3-5.3.4: the 'LATERAL' column is the cab floor's (y2; Fig. 5.36 'at the cab floor', Figs. 5.51,
    5.52), not the operator point's nor the lateral seat mass's.  Under a flat lateral floor spectrum s the
    prediction is s max |H_y2,y0|^2 of the (linear) model, computed here from its frequency response."""
    assert datum.output == "y2"
    f = np.geomspace(0.2, 20.0, 300)
    psd = symride.PSD(f, {"y": np.full(f.size, 2.0)}, {"y": "(m/s^2)^2/Hz"}, name="flat-y")
    fixed = replace(datum, free_scale=False)
    c = compare_study([fixed], psd)
    num = symride.load(datum.model).numeric(datum.set, **datum.overrides)
    H = num.frequency_response(f)[:, num.coordinates.index("y2"), num.inputs.index("y0")]
    assert c.rows[0]["predicted"] == pytest.approx(symride.identify.peak_value(f, 2.0 * np.abs(H) ** 2), rel=1e-9)
    other = "operator_y" if datum.model == "cab5" else "y1"
    moved = compare_study([replace(fixed, output=other)], psd).rows[0]["predicted"]
    assert abs(moved / c.rows[0]["predicted"] - 1) > 0.01  # the reading matters


# ---- units and free scales, on floor data: the prediction is the spectrum itself, known in closed form
def _floor_study(tmp_path, header: str, value: float, axis: str = "vertical", kind: str = "peak") -> Path:
    extra = "at = 2.0\n" if kind == "level" else ""
    path = tmp_path / "s.toml"
    path.write_text(
        header
        + "".join(
            f"[[rows]]\nlabel = 'r{i}'\nmodel = 'floor'\naxis = '{axis}'\nkind = '{kind}'\n{extra}value = {v!r}\n"
            for i, v in enumerate([value, 2 * value])
        )
    )
    return path


def _flat(level: float) -> "symride.PSD":
    f = np.geomspace(0.2, 20.0, 50)
    return symride.PSD(
        f,
        {"z": np.full(f.size, level), "phi": np.full(f.size, level)},
        {"z": "(m/s^2)^2/Hz", "phi": "(rad/s^2)^2/Hz"},
        name="flat",
    )


@pytest.mark.parametrize(
    "unit, axis, kind, factor",
    [
        ("(m/s^2)^2/Hz", "vertical", "peak", 1.0),
        ("g^2/Hz", "vertical", "peak", 9.80665**2),
        ("g^2/Hz", "vertical", "level", 9.80665**2),
        ("g^2/Hz", "roll", "peak", 1.0),
    ],
    ids=["si", "g-peak", "g-level", "g-leaves-rotation-alone"],
)
def test_a_study_unit_converts_its_translational_magnitudes(tmp_path, unit, axis, kind, factor):
    path = _floor_study(tmp_path, f"[study]\nname = 'T'\nunit = '{unit}'\n", 0.5, axis, kind)
    c = compare_study(read_study(path), _flat(3.0))
    assert [r["predicted"] for r in c.rows] == pytest.approx([3.0 / factor] * 2, rel=1e-9)
    assert c.rows[0]["ratio"] == pytest.approx(6.0 / factor, rel=1e-9) and c.scales == {}


@pytest.mark.parametrize("level, stated", [(3.0, 0.5), (0.01, 40.0), (7.0, 7.0)], ids=["above", "below", "equal"])
def test_a_free_scale_is_the_least_squares_factor_of_its_study(tmp_path, level, stated):
    """Rows stated at v and 2 v against a flat spectrum s: log residuals ln(s/v), ln(s/2v); the free
    factor is exp(-mean) = v sqrt(2) / s, and both rows then miss by the same factor sqrt(2) either way."""
    path = _floor_study(tmp_path, "[study]\nname = 'T'\nscale = 'free'\n", stated)
    c = compare_study(read_study(path), _flat(level))
    assert c.scales["T"] == pytest.approx(stated * math.sqrt(2) / level, rel=1e-9)
    assert [r["ratio"] for r in c.rows] == pytest.approx([math.sqrt(2), 1 / math.sqrt(2)], rel=1e-9)
    assert c.by_study()["T"]["fit_error"] == pytest.approx(((math.sqrt(2) - 1) + (1 - 1 / math.sqrt(2))) / 2, rel=1e-9)


def test_free_scales_are_per_study_and_leave_fixed_studies_alone(tmp_path):
    a = read_study(_floor_study(tmp_path, "[study]\nname = 'A'\nscale = 'free'\n", 1.0))
    (tmp_path / "b").mkdir()
    b = read_study(_floor_study(tmp_path / "b", "[study]\nname = 'B'\n", 1.0))
    b = [ResponseDatum(d.label + "b", d.model, d.axis, d.value, kind=d.kind, study=d.study) for d in b]
    c = compare_study(a + b, _flat(4.0))
    assert set(c.scales) == {"A"} and c.scales["A"] == pytest.approx(math.sqrt(2) / 4, rel=1e-9)
    assert [r["ratio"] for r in c.rows[2:]] == pytest.approx([4.0, 2.0], rel=1e-9)
    assert c.by_study()["B"]["scale"] == 1.0


def test_a_free_scale_recovers_a_spectrum_only_up_to_its_level(synthetic):
    """The known-spectrum recovery with every datum printed 7 times too large: from the true spectrum the
    free scale takes up the factor (7, the least-squares mean of the log residuals), the fit stays there, and
    the scale costs one datum of freedom."""
    data = [
        ResponseDatum(
            d.label, d.model, d.axis, 7 * d.value, overrides=d.overrides, holdout=d.holdout, study="T", free_scale=True
        )
        for d in synthetic
    ]
    result = identify_input(data, [FORM], initial=TRUE)
    assert result.scales["T"] == pytest.approx(7.0, rel=1e-3)  # predictions x 7 meet the data
    for name in ("x.fc1", "x.B1"):
        assert result.parameters[name] == pytest.approx(TRUE[name], rel=0.02)
    assert result.fit_error < 1e-3 and result.holdout_error < 1e-3
    with pytest.raises(IdentificationError, match="fitted data for 4 parameters and 1 free study scales"):
        identify_input(data[:4], [FORM])


@pytest.mark.parametrize(
    "header, message",
    [
        ("[study]\nunit = 'g'\n", r"\[study\] unit must be one of \(m/s\^2\)\^2/Hz, g\^2/Hz"),
        ("[study]\nscale = 'loose'\n", r"\[study\] scale must be one of fixed, free"),
        ("[study]\nname = ''\n", r"\[study\] name must be a non-empty string"),
        ("[study]\nunits = 'g^2/Hz'\n", r"\[study\]: unknown key\(s\) 'units' \(valid: name, scale, unit\)"),
        ("study = 'Table 5.1'\n", r"\[study\] must be a table"),
    ],
    ids=["unknown-unit", "unknown-scale", "empty-name", "misspelt-key", "not-a-table"],
)
def test_a_malformed_study_header_is_refused(tmp_path, header, message):
    with pytest.raises(IdentificationError, match=message):
        read_study(_floor_study(tmp_path, header, 1.0))


@pytest.mark.parametrize("path", [TABLE_5_1, TABLE_5_2, TABLE_5_3], ids=["5.1", "5.2", "5.3"])
def test_each_thesis_table_states_its_unit_and_scores_its_own_magnitudes(path):
    rows = read_study(path)
    assert {(d.study, d.unit, d.free_scale) for d in rows} == {
        (f"Table {path.stem[-3:].replace('_', '.')}", "(m/s^2)^2/Hz", True)
    }


def test_held_out_rows_do_not_set_a_free_scale(tmp_path):
    """A study whose '=' rows are all held out gets no scale (1): held-out rows are predicted, never fitted."""
    data = [
        replace(d, holdout=True)
        for d in read_study(_floor_study(tmp_path, "[study]\nname = 'T'\nscale = 'free'\n", 1.0))
    ]
    c = compare_study(data, _flat(4.0))
    assert c.scales == {"T": 1.0} and [r["ratio"] for r in c.rows] == pytest.approx([4.0, 2.0], rel=1e-9)


@pytest.mark.parametrize(
    ("study", "models", "axes"),
    [
        (TABLE_5_1, None, ["z", "x", "y"]),
        (TABLE_5_1, {"seat_bounce"}, ["z"]),
        (TABLE_5_1, {"seat_lateral"}, ["y"]),
        (TABLE_5_3, {"cab5"}, ["z", "x", "y"]),
        (TABLE_5_2, {"seat_pitch"}, ["z"]),
    ],
    ids=["table5.1", "bounce-only", "lateral-only", "cab5-all-five", "pitch-seat-bounce"],
)
def test_default_forms_are_those_of_the_axes_read(study, models, axes):
    from symride.identify import default_forms, read_study

    data = [d for d in read_study(study) if models is None or d.model in models]
    assert [f.axis for f in default_forms(data)] == axes


@pytest.mark.parametrize("models", [{"seat_roll"}], ids=["roll-only"])
def test_default_forms_refuse_a_study_reading_none_of_their_axes(models):
    from symride.identify import default_forms, read_study

    data = [d for d in read_study(TABLE_5_2) if d.model in models]
    with pytest.raises(IdentificationError, match="reads none of the default axes z, x, y"):
        default_forms(data)
