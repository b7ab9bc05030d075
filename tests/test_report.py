"""The HTML report: self-contained pages, atomic writes, the model's content."""

import re
import xml.dom.minidom

import pytest

import symride
from symride.report.builder import (MARKER, RecipeError, ReportOutputError, ReportRecipe, page_names, render_report,
                                    write_atomic, write_report)


@pytest.fixture(scope="module")
def pages():
    return render_report([symride.load("cab_seat_bounce"), symride.load("seat_pitch")],
                         ReportRecipe(n_freq=60))


def test_pages_index_and_data_files(pages):
    html = {n for n in pages if n.endswith(".html")}
    assert html == {"index.html", "cab_seat_bounce.html", "seat_pitch.html"}
    assert 'href="cab_seat_bounce.html"' in pages["index.html"]
    for stem in ("cab_seat_bounce", "seat_pitch"):
        expected = {f"{stem}.tex", f"{stem}-parameters.csv", f"{stem}-modes.csv", f"{stem}-transmissibility.csv",
                    f"{stem}-ride.csv"}
        assert expected <= set(pages)
        for name in expected:                              # every data file is linked from its page
            assert f'href="{name}"' in pages[f"{stem}.html"]
    assert {"comparison.csv", "report.json", "comparison-ride-thesis_fit.csv"} <= set(pages)


def test_latex_file_is_the_models_latex(pages):
    assert pages["seat_pitch.tex"] == symride.load("seat_pitch").latex()


def test_self_contained(pages):
    for name, text in pages.items():
        if name.endswith(".html"):
            assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text)
            assert "<link" not in text and "<script src" not in text
            assert ("<script" in text) == (name == "index.html")        # the index's inline sorting only


def test_content(pages):
    page = pages["cab_seat_bounce.html"]
    # transmissibility per set; ride PSD and bands per excitation; the design section's problem: ride at the
    # optimum and convergence
    assert page.count("<svg") == 2 + 2 * 2 + 2
    assert "Optimisation: cab_seat_bounce" in page and "Sensitivity (the thesis' tables)" in page
    assert "Ride: thesis_fit (optimal)" in page and "Ride: iso_tractor_class2 (optimal)" in page
    assert page.count('<math display="block">') >= 6 + 5  # equations + matrices
    assert "Parameter set: optimal" in page and "Parameter set: nominal" in page
    assert "scan fault" in page                           # Appendix II notes
    assert "(a)" in page                                  # assumptions marked
    assert "J_theta" not in pages["seat_pitch.html"] and "Derived parameters" in pages["seat_pitch.html"]


def test_mathml_is_well_formed(pages):
    for block in re.findall(r"<math.*?</math>", pages["seat_pitch.html"], flags=re.S):
        xml.dom.minidom.parseString(block)


def test_the_main_job_covers_every_bundled_model():
    """`symride report` with no model: every bundled model renders, ride sections where they apply."""
    models = [symride.load(n) for n in symride.bundled_models()]
    pages = render_report(models, ReportRecipe(n_freq=40, sets=("optimal",), design=False))   # design: bounce_page
    assert sorted(n for n in pages if n.endswith(".html")) == sorted(["index.html"] + [f"{m.name}.html" for m in models])
    for m in models:
        assert f'href="{m.name}.html"' in pages["index.html"]
    assert "Ride not assessed: iso_tractor_class2 (axes z) drives none of the inputs y0" in pages["seat_lateral.html"]
    assert "Ride: thesis_fit (optimal)" in pages["seat_lateral.html"]


def test_onoff_page_has_the_semi_active_sections():
    page = render_report([symride.load("seat_onoff")], ReportRecipe(n_freq=40, sets=("optimal",),
                                                                    excitations=()))["seat_onoff.html"]
    assert "Semi-active on-off damper (Table 7.1)" in page and "Random bounce input" in page
    assert page.count("<svg") == 1 + 2          # transmissibility; force traces and random PSD


def test_write_atomic_leaves_no_temporary_files(tmp_path):
    write_atomic(tmp_path / "a.html", "x")
    write_atomic(tmp_path / "a.html", "y")
    assert [p.name for p in tmp_path.iterdir()] == ["a.html"] and (tmp_path / "a.html").read_text() == "y"


def test_failed_render_writes_nothing(tmp_path):
    with pytest.raises(ValueError):
        write_report([symride.load("cab5")], tmp_path / "r", ReportRecipe(freq_min=5.0, freq_max=1.0))
    assert not (tmp_path / "r").exists()


# ----------------------------------------------------------------- hardening
SMALL = ReportRecipe(n_freq=40, sets=("optimal",), excitations=())


def test_page_names_are_plain_unique_and_never_the_index():
    b = symride.ModelBuilder("index")
    b.coordinate("x"); b.input("x0")
    b.parameter("m", "mass"); b.parameter("k", "stiffness")
    b.body("mass", mass="m", translation=["x"])
    b.link("mount", "x - x0", spring="k")
    b.parameter_set("optimal", {"m": 1.0, "k": 100.0})
    index_model = symride.Model(b.build())
    names = page_names(["index", "cab5", "cab5", "report", "../../etc/passwd", "Comparison"])
    assert names == ["index-2.html", "cab5.html", "cab5-2.html", "report-2.html", "passwd.html", "Comparison-2.html"]
    pages = render_report([index_model], SMALL)
    assert {n for n in pages if n.endswith(".html")} == {"index.html", "index-2.html"}
    assert 'href="index-2.html"' in pages["index.html"]


def test_source_is_shown_without_machine_paths():
    page = render_report([symride.load("seat_lateral")], SMALL)["seat_lateral.html"]
    assert "bundled model file seat_lateral.toml" in page
    assert str(symride.load("seat_lateral").source) not in page


def test_report_swaps_in_whole_and_keeps_the_old_one_on_failure(tmp_path, monkeypatch):
    out = tmp_path / "report"
    write_report([symride.load("seat_lateral")], out, SMALL)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    calls = []

    def failing(path, text):
        calls.append(path)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        write_atomic(path, text)

    monkeypatch.setattr("symride.report.builder.write_atomic", failing)
    with pytest.raises(ReportOutputError, match="No space left"):
        write_report([symride.load("seat_longitudinal"), symride.load("seat_lateral")], out, SMALL)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before     # old report untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]     # no temporary folder left
    monkeypatch.undo()
    write_report([symride.load("seat_longitudinal")], out, SMALL)
    assert sorted(p.name for p in out.iterdir() if p.suffix == ".html" or p.name == MARKER) == [
        MARKER, "index.html", "seat_longitudinal.html"]


def test_report_refuses_a_folder_of_other_files(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ReportOutputError, match="not a symride report"):
        write_report([symride.load("seat_lateral")], tmp_path, SMALL)
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_recipe_naming_sets_a_model_lacks_is_refused():
    with pytest.raises(RecipeError, match="none of the recipe's parameter sets nope"):
        render_report([symride.load("cab5")], ReportRecipe(sets=("nope",)))


def test_identical_runs_give_identical_bytes():
    recipe = ReportRecipe(n_freq=40, sets=("optimal",), excitations=("silsoe_approx",))
    first = render_report([symride.load("seat_lateral")], recipe, cache=False)
    second = render_report([symride.load("seat_lateral")], recipe, cache=False)
    assert first == second


@pytest.fixture(scope="module")
def bounce_page():
    recipe = ReportRecipe(n_freq=40, sets=("optimal",), excitations=("silsoe_approx",), nonlinear_sets=("optimal",))
    return render_report([symride.load("seat_bounce")], recipe)["seat_bounce.html"]


def test_nonlinear_laws_table_is_filled_and_piecewise_printed(bounce_page):
    table = bounce_page.split("<h3>Nonlinear laws</h3>", 1)[1].split("</table>", 1)[0]
    assert table.count("<tr>") == 1 + 3                      # header + coulomb, orifice, stop
    assert "<mtable" in table and "otherwise" in table       # the stop law as cases
    assert "piecewise" not in bounce_page
    for block in re.findall(r"<math.*?</math>", bounce_page, flags=re.S):
        xml.dom.minidom.parseString(block)


def test_linear_view_of_nonlinear_model_is_marked(bounce_page):
    assert "Linear view of a nonlinear model" in bounce_page
    assert "Parameter set: optimal (linear links only)" in bounce_page
    assert "(linear links only)" not in render_report([symride.load("cab5")], SMALL)["cab5.html"]
    assert "Method: eqlin" in bounce_page                    # the ride sections default to the linearization


def test_page_has_viewport_contents_and_scrolling_blocks(bounce_page):
    assert '<meta name="viewport" content="width=device-width, initial-scale=1">' in bounce_page
    assert '<nav class="toc"' in bounce_page and 'href="#equations"' in bounce_page and 'id="equations"' in bounce_page
    assert 'class="scroll"' in bounce_page and "font-family: \"STIX Two Math\"" in bounce_page


def test_lightly_damped_modes_are_flagged_in_the_report():
    page = render_report([symride.load("seat_roll")], ReportRecipe(n_freq=40, sets=("optimal",),
                                                                   excitations=("silsoe_approx",)))["seat_roll.html"]
    assert '<p class="warn">Warning: lightly damped mode' in page


def test_ride_over_speed_section_and_its_data():
    recipe = ReportRecipe(n_freq=40, sets=("nominal",), ride_set="nominal", excitations=("terrain_iso8608_d",),
                          speeds=(1.0, 2.0, 4.0), analyses=("modes", "ride", "speed"))
    pages = render_report([symride.load("tractor_class2")], recipe)
    page = pages["tractor_class2.html"]
    assert "Ride over speed: terrain_iso8608_d" in page and 'href="#speed-1"' in page
    rows = pages["tractor_class2-speed.csv"].strip().splitlines()
    assert rows[0].startswith("excitation,set,speed_m_s,axis") and len(rows) == 1 + 3 * 1
    sweep = symride.ride_over_speed(symride.load("tractor_class2"), "terrain_iso8608_d", [1.0, 2.0, 4.0])
    last = rows[-1].split(",")
    assert float(last[2]) == 4.0 and abs(float(last[5]) / sweep.weighted_rms("vertical")[-1] - 1) < 1e-9
    # speed-independent excitations and models they do not drive get no section
    plain = render_report([symride.load("seat_bounce")], ReportRecipe(
        n_freq=40, sets=("optimal",), excitations=("thesis_fit",), speeds=(1.0,), analyses=("ride", "speed")))
    assert "Ride over speed" not in plain["seat_bounce.html"]


# =============================================================================================================
# issue 22 (report hardening, round 2): the ride set a model lacks; names from files drawn and printed as typed
# =============================================================================================================
import json
from pathlib import Path

ONE_DOF_NOMINAL = """
name = "one_dof"
title = "Seat on a spring and damper, 1 DOF"
description = "A mass on a linear spring and damper."

[[coordinates]]
name = "z1"
description = "seat bounce"

[[inputs]]
name = "z0"
description = "floor bounce"

[parameters]
M = { quantity = "mass", description = "seat mass" }
K = { quantity = "stiffness", description = "spring" }
C = { quantity = "damping", description = "damper" }

[[bodies]]
name = "seat"
mass = "M"
translation = ["z1"]

[[links]]
name = "suspension"
deflection = "z1 - z0"
spring = "K"
damper = "C"

[sets.nominal]
values = { M = 100.0, K = 15791.367, C = 400.0 }

[ride]
operator = { vertical = "z1" }
floor = { vertical = "z0" }
suspension = ["suspension"]
"""


@pytest.mark.parametrize("ride_set, note", [("optimal", True), ("nominal", False)],
                         ids=["default-ride-set-missing", "ride-set-both-have"])
def test_a_model_without_the_ride_set_is_in_the_ride_table_and_said_so(tmp_path, ride_set, note):
    """It used to be left out of the ride tables without a word."""
    path = tmp_path / "one_dof.toml"
    path.write_text(ONE_DOF_NOMINAL)
    recipe = ReportRecipe(n_freq=30, excitations=("thesis_fit",), ride_set=ride_set, design=False,
                          analyses=("modes", "ride"))
    files = render_report([symride.load("seat_lateral"), symride.load(str(path))], recipe, cache=False)
    rides = {v["label"]: v["rides"] for v in json.loads(files["report.json"])["variants"]}
    assert [r["parameter_set"] for r in rides["one_dof"]] == ["nominal"]
    assert [r["parameter_set"] for r in rides["seat_lateral"]] == [ride_set]
    ride_csv = files["comparison-ride-thesis_fit.csv"]
    assert {line.split(",")[0] for line in ride_csv.splitlines()[1:]} == {"seat_lateral", "one_dof"}
    index = files["index.html"]
    assert ("Not in the ride set: one_dof: no parameter set &#39;optimal&#39;" in index) == note
    assert ('data-col="2">set</th>' in index) == note        # the ride table says which set each row used
    assert ("Not in the ride set" in files["one_dof.html"]) == note


PSD_NAMES = {
    "mathtext": ("a$x^2_{1}$", None),
    "bad-command": (r"d$\bad{x}^^$", None),
    "backslash-underscore": (r"b\c_d", None),
    "caret-brace": ("e^f{g", None),
    "markup-in-header": ("floor", "<script>alert(1)</script> $\\frac{$"),
}


@pytest.mark.parametrize("case", PSD_NAMES, ids=list(PSD_NAMES))
def test_a_psd_file_named_with_math_or_markup_is_reported_as_typed(tmp_path, case):
    """A PSD file whose name held `$...$` aborted the report in matplotlib's math-text parser."""
    stem, header = PSD_NAMES[case]
    text = (Path(__file__).resolve().parents[1] / "examples" / "my_floor.psd").read_text()
    lines = text.splitlines(keepends=True)
    lines = [l for l in lines if not l.startswith("# name:")]
    if header is not None:
        lines.insert(1, f"# name: {header}\n")
    path = tmp_path / f"{stem}.psd"
    path.write_text("".join(lines))
    name = header if header is not None else stem
    recipe = ReportRecipe(n_freq=30, sets=("optimal",), excitations=(str(path),), design=False,
                          analyses=("ride",))
    files = render_report([symride.load("seat_bounce")], recipe, cache=False)
    page, index = files["seat_bounce.html"], files["index.html"]
    escaped = name.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    assert f"Ride: {escaped} (optimal)" in page
    assert f"under {escaped}</text>" in page               # the figure's title, as typed
    assert "<script>alert" not in page and "<script>alert" not in index
