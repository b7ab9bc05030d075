"""Input identification: a known spectrum is recovered from the responses it causes; studies are validated."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from conftest import sdof_model_text
from symride.cli import main
from symride.excitation.library import get_excitation
from symride.identify import (FLOOR, TABLE_5_1, TABLE_5_2, TABLE_5_3, IdentificationError, PeakForm, ResponseDatum,
                              compare_study, identify_input, mark_holdout, read_study)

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
        data.append(ResponseDatum(f"Kx {kx} Cx {cx}", "seat_longitudinal", "longitudinal",
                                  symride.identify.peak_value(f, spectrum), overrides={"Kx": float(kx), "Cx": float(cx)},
                                  holdout=kx == 7000))
    return data


def test_a_known_spectrum_is_recovered(synthetic):
    result = identify_input(synthetic, [FORM])
    assert result.status == "converged"
    for name, value in TRUE.items():
        assert_allclose(result.parameters[name], value, rtol=0.02, err_msg=name)
    assert result.fit_error < 1e-3 and result.holdout_error < 1e-3        # the held-out variant is predicted too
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


@pytest.mark.parametrize(("text", "message"), [
    ("[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = 'upward'\nvalue = 1.0\n", "unknown axis"),
    ("[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = 'vertical'\nvalue = -1.0\n", "positive number"),
    ("[[rows]]\nlabel = 'a'\n", "missing model, axis, value"),
    ("[[rows]]\nlabel = 'a'\nmodel = 'm'\naxis = 'vertical'\nvalue = 1.0\ncolour = 1\n", "unknown key"),
    ("rows = 3\n", "needs \\[\\[rows\\]\\]"),
    ("= nope", "not valid TOML"),
], ids=["axis", "value", "missing", "key", "no-rows", "toml"])
def test_malformed_studies(tmp_path, text, message):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(IdentificationError, match=message):
        read_study(path)


def test_bad_forms():
    with pytest.raises(IdentificationError, match="0 < low < high"):
        PeakForm("z", ((3.0, 1.0),))


def test_identify_command(capsys, tmp_path, synthetic):
    study = tmp_path / "study.toml"
    study.write_text("".join(f"[[rows]]\nlabel = '{d.label}'\nmodel = '{d.model}'\naxis = '{d.axis}'\nvalue = "
                             f"{d.value!r}\noverrides = {{ Kx = {d.overrides['Kx']}, Cx = {d.overrides['Cx']} }}\n"
                             for d in synthetic))
    out = tmp_path / "fit.psd"
    assert main(["identify", str(study), "--form", "x:0.8-4", "--write", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert_allclose(data["parameters"]["x.fc1"], TRUE["x.fc1"], rtol=0.02)
    assert symride.read_psd_file(out).axes == ["x"]
    assert data["trend_agreement"] is None and data["trends"] == []     # every row varies two parameters
    assert main(["identify", str(study), "--form", "x-nope"]) == 2


def test_trends_pair_rows_of_the_same_parameter_and_axis():
    rows = [{"label": f"{p}{i} {a}", "model": "m", "axis": a, "parameter": p, "stated": s, "predicted": q,
             "ratio": q / s, "holdout": False, "kind": "peak", "relation": "=", "satisfied": None}
            for p, i, a, s, q in [("K", 1, "vertical", 1.0, 1.0), ("K", 1, "pitch", 5.0, 5.0),
                                  ("K", 2, "vertical", 2.0, 3.0), ("K", 2, "pitch", 4.0, 6.0),
                                  ("C", 1, "vertical", 1.0, 1.0), ("C", 2, "vertical", 0.5, 0.7)]]
    result = symride.StudyComparison(rows)
    trends = {(t["from"], t["to"]): t["agrees"] for t in result.trends()}
    assert trends == {("K1 vertical", "K2 vertical"): True, ("K1 pitch", "K2 pitch"): False,
                      ("C1 vertical", "C2 vertical"): True}
    assert result.trend_agreement == pytest.approx(2 / 3)


# ---------------------------------------------------------------- kinds of data, against analytic results
SDOF = sdof_model_text(100.0, 39478.4176, 251.327412)
S0 = 0.5            # white floor bounce PSD, (m/s^2)^2/Hz; the model: fn = 3.162 Hz, zeta = 0.063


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


@pytest.mark.parametrize(("relation", "value", "satisfied"), [(">", 1.0, True), (">", 100.0, False),
                                                                ("<", 100.0, True), ("<", 1.0, False)],
                         ids=["above-met", "above-missed", "below-met", "below-missed"])
def test_bounds_cost_nothing_when_met(relation, value, satisfied):
    psd = get_excitation("iso_tractor_class2")         # peak 5.5 (m/s^2)^2/Hz
    d = ResponseDatum("b", FLOOR, "vertical", value, relation=relation)
    f = np.geomspace(0.2, 20, 300)
    _, res = symride.identify._Evaluator([d], "auto", f)(psd)
    assert (res[0] == 0.0) == satisfied
    row = compare_study([d], psd).rows[0]
    assert row["satisfied"] is satisfied
    assert math.isnan(compare_study([d], psd).fit_error)      # bounds are not errors


def test_a_band_selects_a_second_peak():
    psd = get_excitation("silsoe_approx")              # roll peaks at 1 and 3 Hz
    rows = compare_study([ResponseDatum("1", FLOOR, "roll", 1.0, kind="peak_frequency", band=(0.5, 2.0)),
                          ResponseDatum("3", FLOOR, "roll", 3.0, kind="peak_frequency", band=(2.0, 4.5))], psd).rows
    assert_allclose([r["predicted"] for r in rows], [1.0, 3.0], rtol=0.01)


def test_outputs_and_displacements_are_read():
    """A link's displacement PSD is its relative motion: the bounce seat's suspension under the class 2 input."""
    d = ResponseDatum("travel", "seat_bounce", "vertical", 1e-4, output="suspension", quantity="displacement")
    row = compare_study([d], get_excitation("iso_tractor_class2")).rows[0]
    num = symride.load("seat_bounce").numeric()
    f = np.geomspace(0.2, 20, 300)
    direct = symride.gaussian_linearization(num, get_excitation("iso_tractor_class2"), ["suspension"], f,
                                            quantity="displacement").psd["suspension"]
    assert_allclose(row["predicted"], symride.identify.peak_value(f, direct), rtol=1e-9)


@pytest.mark.parametrize(("fields", "message"), [
    ({"kind": "mean"}, "unknown kind"),
    ({"relation": ">="}, "unknown relation"),
    ({"kind": "level"}, "'at' .* required"),
    ({"at": 2.0}, "'at' .* required by kind 'level' and only by it"),
    ({"band": (3.0, 1.0)}, "band must be"),
    ({"kind": "exposure", "axis": "roll"}, "translational axes only"),
    ({"kind": "exposure", "value": 30.0}, "1/60 to 24 hours"),
    ({"weight": 0.0}, "weight"),
    ({"quantity": "jerk"}, "quantity"),
], ids=["kind", "relation", "level-at", "at-alone", "band", "exposure-roll", "exposure-hours", "weight", "quantity"])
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


@pytest.mark.parametrize("path", [TABLE_5_1, TABLE_5_2, TABLE_5_3, STATEMENTS],
                         ids=["5.1", "5.2", "5.3", "statements"])
def test_thesis_studies_read_and_name_known_models(path):
    data = read_study(path)
    names = set(symride.bundled_models())
    assert {d.model for d in data} <= names | {FLOOR}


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


@pytest.mark.parametrize(("args", "message"), [
    (["table5.3", "--excitation", "silsoe_approx", "--starts", "3"], "no --form, --starts or --write"),
    (["table5.3", "--excitation", "no_such_spectrum"], "no_such_spectrum"),
    (["table9.9"], "table9.9"),
], ids=["fit-options", "unknown-excitation", "unknown-study"])
def test_identify_command_errors(capsys, args, message):
    assert main(["identify", *args]) == 2
    assert message in capsys.readouterr().err


# ---------------------------------------------------------------- the shipped fit
RESULTS = json.loads((Path(__file__).resolve().parents[1] / "scripts" / "results" / "thesis_fit.json").read_text()) \
    if (Path(__file__).resolve().parents[1] / "scripts" / "results" / "thesis_fit.json").is_file() else None


@pytest.fixture(scope="module")
def thesis_rows():
    return [d for key in ("table5.1", "table5.2", "table5.3", "statements")
            for d in read_study(symride.identify.THESIS_STUDIES[key])]


@pytest.fixture(scope="module")
def shipped(thesis_rows):
    return compare_study(thesis_rows, get_excitation("thesis_fit"))


def test_the_shipped_file_reproduces_its_fit(shipped):
    """The data file (241 frequencies) gives the fitted spectrum's trends and errors (docs/thesis-fit.md)."""
    if RESULTS is None:
        pytest.skip("scripts/results/thesis_fit.json is not in this tree")
    fit = RESULTS["shipped"]["summary"]["all"]
    t = shipped.trends()
    assert sum(x["agrees"] for x in t) == fit["trends_agreeing"] and len(t) == fit["trends"]
    assert shipped.fit_error == pytest.approx(fit["fit_error"], abs=0.02)
    assert all(r["converged"] for r in shipped.rows)        # every prediction rests on a converged linearization


def test_the_fit_predicts_the_thesis_better_than_the_reconstruction(thesis_rows, shipped):
    approx = compare_study(thesis_rows, get_excitation("silsoe_approx"))
    assert shipped.fit_error < 0.6 * approx.fit_error                      # 42 % against 85 %
    assert shipped.bounds_satisfied >= approx.bounds_satisfied
    # (the trends nearly tie, 49 and 50 of 71, and a near-tie pair can flip with numerical noise: not compared)


def test_the_fit_keeps_the_input_the_text_describes():
    p = get_excitation("thesis_fit")
    f = np.geomspace(0.3, 10, 2000)
    s = p.at(f).auto
    assert 2.4 < f[np.argmax(s["z"])] < 3.0                                # bounce: class 2 peak near 2.65 Hz
    assert 0.9 < f[np.argmax(s["y"])] < 1.3                                # lateral resonance 1.1 Hz
    mask = (f > 2.0) & (f < 4.5)
    assert 2.7 < f[mask][np.argmax(s["phi"][mask])] < 3.3                  # the second roll peak at 3 Hz


# ---------------------------------------------------------------- issue 22: study files read strictly
_ROW = "[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = 'vertical'\nvalue = 1.0\n"


@pytest.mark.parametrize(("extra", "message"), [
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
], ids=["holdout-false-string", "holdout-true-string", "holdout-0", "holdout-1", "weight-bool", "weight-nan",
        "at-inf", "override-nan", "override-bool", "band-empty", "band-nan", "set-int", "kind-empty", "varies-list"])
def test_study_fields_are_typed_strictly(tmp_path, extra, message):
    path = tmp_path / "s.toml"
    path.write_text(_ROW + extra)
    with pytest.raises(IdentificationError, match=message):
        read_study(path)


@pytest.mark.parametrize(("text", "message"), [
    ("rows = ['a']\n", "row 1: a row must be a table"),
    ("rows = [1, 2]\n", "row 2: a row must be a table"),
    ("rows = []\n", "needs \\[\\[rows\\]\\]"),
    ("[[rows]]\nlabel = 5\nmodel = 'seat_bounce'\naxis = 'vertical'\nvalue = 1.0\n", "label must be a non-empty"),
    ("[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = true\nvalue = 1.0\n", "axis must be a non-empty"),
    ("[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = 'vertical'\nvalue = true\n", "value must be a positive"),
    ("[[rows]]\nlabel = 'a'\nmodel = 'seat_bounce'\naxis = 'vertical'\nvalue = nan\n", "value must be a positive"),
    (_ROW + _ROW, "row 2: label 'a' is also row 1's"),
], ids=["string-row", "int-rows", "empty-rows", "label-int", "axis-bool", "value-bool", "value-nan", "duplicate"])
def test_study_rows_that_are_not_rows(tmp_path, text, message):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(IdentificationError, match=message):
        read_study(path)


def test_every_problem_of_a_study_comes_at_once(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(_ROW + "holdout = 'false'\n"
                    + "[[rows]]\nlabel = 'b'\nmodel = 5\naxis = 'vertical'\nvalue = nan\nweight = true\n")
    with pytest.raises(IdentificationError) as info:
        read_study(path)
    assert len(info.value.problems) == 4            # holdout; model, value, weight of row 2


@pytest.mark.parametrize("holdout", ["false", 0, 1, None], ids=["string", "zero", "one", "none"])
def test_a_datum_takes_a_boolean_holdout(holdout):
    with pytest.raises(IdentificationError, match="holdout must be True or False"):
        ResponseDatum("a", "seat_bounce", "vertical", 1.0, holdout=holdout)


@pytest.mark.parametrize(("forms", "message"), [
    ([FORM, PeakForm("phi", ((1.0, 3.0),))], "form 'phi': no fitted datum reads excitation axis 'phi'"),
    ([FORM, PeakForm("z", ((1.0, 3.0),))], "form 'z': no fitted datum reads excitation axis 'z'"),
    ([PeakForm("sideways", ((1.0, 3.0),)), FORM], "form 'sideways': no fitted datum reads"),
    ([PeakForm("y", ((1.0, 3.0),))], "form 'y': .*the fitted data read x"),
], ids=["roll", "vertical", "unknown-axis", "only-an-unread-axis"])
def test_a_form_no_datum_reads_is_refused(synthetic, forms, message):
    with pytest.raises(IdentificationError, match=message) as info:
        identify_input(synthetic, forms)
    assert "unidentifiable" in str(info.value)


def test_a_floor_datum_on_an_axis_without_a_form_is_refused(synthetic):
    floor = ResponseDatum("floor z", FLOOR, "vertical", 0.1, kind="level", at=2.0)
    with pytest.raises(IdentificationError, match="datum 'floor z': reads the floor spectrum's vertical axis"):
        identify_input(synthetic + [floor], [FORM])


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"initial": {"x.A1": float("nan")}}, "initial: values must be positive finite numbers"),
    ({"initial": {"x.A1": -1.0}}, "initial: values must be positive finite numbers"),
    ({"starts": True}, "starts must be an integer"),
    ({"seed": -1}, "seed must be an integer from 0 to 4294967295"),
], ids=["initial-nan", "initial-negative", "starts-bool", "seed-negative"])
def test_bad_fit_options(synthetic, kwargs, message):
    with pytest.raises(symride.errors.SymrideError, match=message):
        identify_input(synthetic, [FORM], **kwargs)


@pytest.mark.parametrize(("fraction", "seed"), [(float("nan"), 1), (1.0, 1), (-0.1, 1), (0.3, -1), (0.3, 2 ** 32)],
                         ids=["nan", "one", "negative", "seed-negative", "seed-2^32"])
def test_bad_holdout_marking(fraction, seed):
    with pytest.raises(symride.errors.SymrideError, match="fraction must be in|seed must be an integer"):
        mark_holdout(read_study(TABLE_5_1), fraction, seed)


@pytest.mark.parametrize("name", ["table9.9", "tabel5.1", "Thesis", "table5.1.toml"],
                         ids=["unknown", "typo", "case", "missing-file"])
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
    data = [ResponseDatum("no model", "nope_model", "vertical", 1.0),
            ResponseDatum("no set", "seat_bounce", "vertical", 1.0, set="sideways"),
            ResponseDatum("no parameter", "seat_bounce", "vertical", 1.0, overrides={"Qz": 1.0}),
            ResponseDatum("no axis", "seat_bounce", "roll", 1.0)]
    with pytest.raises(IdentificationError) as info:
        compare_study(data, get_excitation("thesis_fit"))
    problems = info.value.problems
    assert len(problems) == 4
    for p, label, hint in zip(problems, ["no model", "no set", "no parameter", "no axis"],
                              ["nope_model", "sideways", "Qz", "roll"]):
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


@pytest.mark.parametrize("excitation", ["silsoe_approx"])
def test_scheme_a_scores_do_not_depend_on_the_grid(excitation):
    """The seats' rows (the nonlinear ones), peaks refined off the grid; exact ties are flat on any grid."""
    psd = get_excitation(excitation)
    seats = read_study(TABLE_5_1) + read_study(TABLE_5_2)
    coarse = compare_study(seats, psd, method="scheme_a", n_freq=300)
    fine = compare_study(seats, psd, method="scheme_a", n_freq=700)
    assert coarse.firm_trend_agreement == fine.firm_trend_agreement
    ratio = np.array([r["predicted"] for r in fine.rows]) / np.array([r["predicted"] for r in coarse.rows])
    assert np.max(np.abs(ratio - 1)) < 1e-3


@pytest.mark.parametrize("model,overrides", [("seat_bounce", {"Fz": 80.0}), ("seat_longitudinal", {"Cx": 800.0})],
                         ids=["bounce-Fz80", "longitudinal-Cx800"])
def test_scheme_a_is_the_per_harmonic_linearization_at_the_rule_spacing(model, overrides):
    """Independent of the evaluator: the harmonic at f linearized alone at amplitude sqrt(2 S df)."""
    psd = get_excitation("thesis_fit")
    m = symride.load(model)
    axis = next(iter(m.spec.ride["operator"]))
    d = ResponseDatum("row", model, axis, 1.0, overrides=overrides)
    predicted = compare_study([d], psd, method="scheme_a").rows[0]["predicted"]
    num = m.numeric("nominal", **overrides)
    f = np.geomspace(0.2, 20.0, 20000)                    # a fine grid: the evaluator refines its peaks
    inp = num.inputs[0]
    ax = inp[:-1]
    dense = np.geomspace(0.2, 20.0, 4000)
    df = symride.excitation.timeseries.rms_half_power_spacing(dense, psd.at(dense).auto[ax])
    S = psd.at(f).auto[ax]
    out = m.spec.ride["operator"][axis]
    lin = symride.harmonic_linearization(num, inp, np.sqrt(2 * S * df), f, [out])
    response = np.abs(lin.H[:, 0]) ** 2 * S
    assert predicted == pytest.approx(response.max(), rel=1e-4)
