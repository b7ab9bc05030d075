"""The HTML report: self-contained pages, atomic writes, the model's content."""

import csv
import dataclasses
import io
import json
import math
import os
import re
import subprocess
import sys
import xml.dom.minidom
from pathlib import Path

import numpy as np
import pytest

import symride
from conftest import PEAK_SEAT_FN, deflection_peak, one_dof_model_text, peak_seat, transmissibility_peak
from symride.cli import main
from symride.excitation.datafile import write_psd_file
from symride.excitation.library import get_excitation
from symride.report.builder import (
    MARKER,
    RecipeError,
    ReportOutputError,
    ReportRecipe,
    page_names,
    render_report,
    write_atomic,
    write_report,
)


@pytest.fixture(scope="module")
def pages():
    """Two models' report without the design section (its pages, index and data files)."""
    return render_report(
        [symride.load("cab_seat_bounce"), symride.load("seat_pitch")], ReportRecipe(n_freq=60, design=False)
    )


@pytest.fixture(scope="module")
def design_page():
    """The cab-seat model's page with the design section (the optimisation and the thesis' sensitivity rows);
    every bundled model's design section renders in the session's bundled report (conftest)."""
    return render_report([symride.load("cab_seat_bounce")], ReportRecipe(n_freq=60))["cab_seat_bounce.html"]


@pytest.mark.slow
def test_pages_index_and_data_files(pages):
    html = {n for n in pages if n.endswith(".html")}
    assert html == {"index.html", "cab_seat_bounce.html", "seat_pitch.html"}
    assert 'href="cab_seat_bounce.html"' in pages["index.html"]
    for stem in ("cab_seat_bounce", "seat_pitch"):
        expected = {
            f"{stem}.tex",
            f"{stem}-parameters.csv",
            f"{stem}-modes.csv",
            f"{stem}-transmissibility.csv",
            f"{stem}-ride.csv",
        }
        assert expected <= set(pages)
        for name in expected:  # every data file is linked from its page
            assert f'href="{name}"' in pages[f"{stem}.html"]
    assert {"comparison.csv", "report.json", "comparison-ride-thesis_fit.csv"} <= set(pages)


def test_latex_file_is_the_models_latex(pages):
    assert pages["seat_pitch.tex"] == symride.load("seat_pitch").latex()


def test_self_contained(pages):
    for name, text in pages.items():
        if name.endswith(".html"):
            assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text)
            assert "<link" not in text and "<script src" not in text
            assert ("<script" in text) == (name == "index.html")  # the index's inline sorting only


@pytest.mark.slow
def test_content(pages, design_page):
    page = design_page
    # transmissibility per set; ride PSD and bands per excitation; the design section's problem: ride at the
    # optimum and convergence
    assert page.count("<svg") == 2 + 2 * 2 + 2
    assert pages["cab_seat_bounce.html"].count("<svg") == 2 + 2 * 2  # without the design section
    assert "Optimisation: cab_seat_bounce" in page and "Sensitivity (the thesis' tables)" in page
    assert "Optimisation: cab_seat_bounce" not in pages["cab_seat_bounce.html"]
    assert "Ride: thesis_fit (optimal)" in page and "Ride: iso_tractor_class2 (optimal)" in page
    assert page.count('<math display="block">') >= 6 + 5  # equations + matrices
    assert "Parameter set: optimal" in page and "Parameter set: nominal" in page
    assert "scan fault" in page  # Appendix II notes
    assert "(a)" in page  # assumptions marked
    assert "J_theta" not in pages["seat_pitch.html"] and "Derived parameters" in pages["seat_pitch.html"]


def test_mathml_is_well_formed(pages):
    for block in re.findall(r"<math.*?</math>", pages["seat_pitch.html"], flags=re.S):
        xml.dom.minidom.parseString(block)


@pytest.mark.slow
def test_the_main_job_covers_every_bundled_model():
    """`symride report` with no model: every bundled model renders, ride sections where they apply."""
    models = [symride.load(n) for n in symride.bundled_models()]
    pages = render_report(models, ReportRecipe(n_freq=40, sets=("optimal",), design=False))  # design: design_page
    assert sorted(n for n in pages if n.endswith(".html")) == sorted(
        ["index.html"] + [f"{m.name}.html" for m in models]
    )
    for m in models:
        assert f'href="{m.name}.html"' in pages["index.html"]
    assert "Ride not assessed: iso_tractor_class2 (axes z) drives none of the inputs y0" in pages["seat_lateral.html"]
    assert "Ride: thesis_fit (optimal)" in pages["seat_lateral.html"]


def test_onoff_page_has_the_semi_active_sections():
    page = render_report([symride.load("seat_onoff")], ReportRecipe(n_freq=40, sets=("optimal",), excitations=()))[
        "seat_onoff.html"
    ]
    assert "Semi-active on-off damper (Table 7.1)" in page and "Random bounce input" in page
    assert page.count("<svg") == 1 + 2  # transmissibility; force traces and random PSD


def test_write_atomic_leaves_no_temporary_files(tmp_path):
    write_atomic(tmp_path / "a.html", "x")
    write_atomic(tmp_path / "a.html", "y")
    assert [p.name for p in tmp_path.iterdir()] == ["a.html"] and (tmp_path / "a.html").read_text() == "y"


def test_failed_render_writes_nothing(tmp_path):
    with pytest.raises(ValueError):
        write_report([symride.load("cab5")], tmp_path / "r", ReportRecipe(freq_min=5.0, freq_max=1.0))
    assert not (tmp_path / "r").exists()


# ----------------------------------------------------------------- hardening
SMALL = ReportRecipe(n_freq=40, sets=("optimal",), excitations=(), design=False)  # the design section: design_page


def test_page_names_are_plain_unique_and_never_the_index():
    b = symride.ModelBuilder("index")
    b.coordinate("x")
    b.input("x0")
    b.parameter("m", "mass")
    b.parameter("k", "stiffness")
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
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # old report untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # no temporary folder left
    monkeypatch.undo()
    write_report([symride.load("seat_longitudinal")], out, SMALL)
    assert sorted(p.name for p in out.iterdir() if p.suffix == ".html" or p.name == MARKER) == [
        MARKER,
        "index.html",
        "seat_longitudinal.html",
    ]


def test_report_refuses_a_folder_of_other_files(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ReportOutputError, match="not a symride report"):
        write_report([symride.load("seat_lateral")], tmp_path, SMALL)
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_recipe_naming_sets_a_model_lacks_is_refused():
    with pytest.raises(RecipeError, match="none of the recipe's parameter sets nope"):
        render_report([symride.load("cab5")], ReportRecipe(sets=("nope",)))


@pytest.mark.slow
def test_identical_runs_give_identical_bytes():
    recipe = ReportRecipe(n_freq=40, sets=("optimal",), excitations=("silsoe_approx",))
    first = render_report([symride.load("seat_lateral")], recipe, cache=False)
    second = render_report([symride.load("seat_lateral")], recipe, cache=False)
    assert first == second


@pytest.fixture(scope="module")
def bounce_page():
    recipe = ReportRecipe(
        n_freq=40, sets=("optimal",), excitations=("silsoe_approx",), nonlinear_sets=("optimal",), design=False
    )  # the design section: design_page, and every model's in the bundled report
    return render_report([symride.load("seat_bounce")], recipe)["seat_bounce.html"]


def test_nonlinear_laws_table_is_filled_and_piecewise_printed(bounce_page):
    table = bounce_page.split("<h3>Nonlinear laws</h3>", 1)[1].split("</table>", 1)[0]
    assert table.count("<tr>") == 1 + 3  # header + coulomb, orifice, stop
    assert "<mtable" in table and "otherwise" in table  # the stop law as cases
    assert "piecewise" not in bounce_page
    for block in re.findall(r"<math.*?</math>", bounce_page, flags=re.S):
        xml.dom.minidom.parseString(block)


def test_linear_view_of_nonlinear_model_is_marked(bounce_page):
    assert "Linear view of a nonlinear model" in bounce_page
    assert "Parameter set: optimal (linear links only)" in bounce_page
    assert "(linear links only)" not in render_report([symride.load("cab5")], SMALL)["cab5.html"]
    assert "Method: eqlin" in bounce_page  # the ride sections default to the linearization


def test_page_has_viewport_contents_and_scrolling_blocks(bounce_page):
    assert '<meta name="viewport" content="width=device-width, initial-scale=1">' in bounce_page
    assert '<nav class="toc"' in bounce_page and 'href="#equations"' in bounce_page and 'id="equations"' in bounce_page
    assert 'class="scroll"' in bounce_page and 'font-family: "STIX Two Math"' in bounce_page


@pytest.mark.slow
def test_lightly_damped_modes_are_flagged_in_the_report():
    page = render_report(
        [symride.load("seat_roll")], ReportRecipe(n_freq=40, sets=("optimal",), excitations=("silsoe_approx",))
    )["seat_roll.html"]
    assert '<p class="warn">Warning: lightly damped mode' in page


@pytest.mark.slow
def test_ride_over_speed_section_and_its_data():
    recipe = ReportRecipe(
        n_freq=40,
        sets=("nominal",),
        ride_set="nominal",
        excitations=("terrain_iso8608_d",),
        speeds=(1.0, 2.0, 4.0),
        analyses=("modes", "ride", "speed"),
    )
    pages = render_report([symride.load("tractor_class2")], recipe)
    page = pages["tractor_class2.html"]
    assert "Ride over speed: terrain_iso8608_d" in page and 'href="#speed-1"' in page
    rows = pages["tractor_class2-speed.csv"].strip().splitlines()
    assert rows[0].startswith("excitation,set,speed_m_s,axis") and len(rows) == 1 + 3 * 1
    sweep = symride.ride_over_speed(symride.load("tractor_class2"), "terrain_iso8608_d", [1.0, 2.0, 4.0])
    last = rows[-1].split(",")
    assert float(last[2]) == 4.0 and abs(float(last[5]) / sweep.weighted_rms("vertical")[-1] - 1) < 1e-9
    # speed-independent excitations and models they do not drive get no section
    plain = render_report(
        [symride.load("seat_bounce")],
        ReportRecipe(
            n_freq=40, sets=("optimal",), excitations=("thesis_fit",), speeds=(1.0,), analyses=("ride", "speed")
        ),
    )
    assert "Ride over speed" not in plain["seat_bounce.html"]


# ------------------------------------------------------------------------------------------------------------
# issue 22 (security and output folders): --out replaces only a marked, renamable folder, checked before any
# work; every CSV cell a spreadsheet would evaluate is neutralised; a killed report is cleaned by the next run


TINY_REPORT = ReportRecipe(n_freq=20, sets=("optimal",), excitations=(), analyses=("modes",), design=False)


def _never(label, done, count, how):
    raise AssertionError("a page was computed before the output folder was checked")


def _snapshot(folder):
    return {
        str(p.relative_to(folder)): (
            os.lstat(p).st_mode,
            p.read_bytes() if p.is_file() and not p.is_symlink() else None,
        )
        for p in folder.rglob("*")
    }


def _marked(folder):
    folder.mkdir(parents=True)
    (folder / MARKER).write_text("symride report\n")
    (folder / "index.html").write_text("<p>an earlier report</p>")
    return folder


@pytest.mark.parametrize(
    "case, expected",
    [
        ("lookalike-index-and-csv", "not a symride report"),
        ("lookalike-report-copy", "not a symride report"),
        ("marker-is-a-folder", "not a symride report"),
        ("marker-is-a-link", "not a symride report"),
        ("only-a-hidden-file", "not a symride report"),
        ("link-to-a-report", "is a symbolic link"),
        ("dot", "not '.', '..' or '/'"),
        ("empty-string", "no folder named"),
        ("dotdot", "not '.', '..' or '/'"),
        ("trailing-dotdot", "not '.', '..' or '/'"),
        ("root", "not '.', '..' or '/'"),
        ("current-folder", "is the current folder or holds it"),
        ("parent-of-current-folder", "is the current folder or holds it"),
        ("current-folder-through-a-link", "is the current folder or holds it"),
        ("mount-point", "is a mount point"),
        ("a-file", "exists and is not a folder"),
        ("marker-is-empty", "not a symride report"),
        ("marker-of-someone-else", "not a symride report"),
    ],
)
def test_out_is_refused_before_any_work_and_left_as_it_was(tmp_path, monkeypatch, case, expected):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    out = tmp_path / "out"
    if case == "lookalike-index-and-csv":
        out.mkdir()
        (out / "index.html").write_text("my notes")
        (out / "budget.csv").write_text("1,2")
    elif case == "lookalike-report-copy":  # a whole report copied without its marker
        write_report([symride.load("seat_lateral")], out, TINY_REPORT, cache=False)
        (out / MARKER).unlink()
    elif case in ("marker-is-empty", "marker-of-someone-else"):  # a marker symride did not write
        out.mkdir()
        (out / MARKER).write_text("" if case == "marker-is-empty" else "my project's marker\n")
        (out / "precious.txt").write_text("mine")
    elif case == "marker-is-a-folder":
        out.mkdir()
        (out / MARKER).mkdir()
        (out / "index.html").write_text("mine")
    elif case == "marker-is-a-link":
        _marked(tmp_path / "report")
        out.mkdir()
        (out / MARKER).symlink_to(tmp_path / "report" / MARKER)
        (out / "thesis.tex").write_text("mine")
    elif case == "only-a-hidden-file":
        out.mkdir()
        (out / ".git").write_text("mine")
    elif case == "link-to-a-report":
        _marked(tmp_path / "report")
        out.symlink_to(tmp_path / "report")
    elif case in (
        "dot",
        "dotdot",
        "trailing-dotdot",
        "current-folder",
        "parent-of-current-folder",
        "current-folder-through-a-link",
    ):
        here = _marked(tmp_path / "a") / "b"
        _marked(here)
        monkeypatch.chdir(here)
        (tmp_path / "alias").symlink_to(tmp_path / "a")
        out = {
            "dot": ".",
            "dotdot": "..",
            "trailing-dotdot": "b/..",
            "current-folder": str(here),
            "parent-of-current-folder": str(tmp_path / "a"),
            "current-folder-through-a-link": str(tmp_path / "alias" / "b"),
        }[case]
    elif case == "empty-string":
        out = ""
    elif case == "root":
        out = "/"
    elif case == "mount-point":
        _marked(out)  # a report folder someone mounted a file system on
        monkeypatch.setattr("symride.report.builder.is_mount_point", lambda p: os.path.abspath(p) == str(out))
    else:
        out.write_text("mine")
    before = _snapshot(tmp_path)
    with pytest.raises(ReportOutputError, match=re.escape(expected)) as err:
        write_report([symride.load("seat_lateral")], out, TINY_REPORT, cache=False, progress=_never)
    assert f"--out {out}" in str(err.value)
    assert _snapshot(tmp_path) == before


@pytest.mark.parametrize("case", ["new", "new-nested", "empty", "marked"])
def test_out_accepts_a_new_an_empty_or_a_marked_folder(tmp_path, case):
    out = tmp_path / ("deep/er/out" if case == "new-nested" else "out")
    if case == "empty":
        out.mkdir()
    elif case == "marked":
        _marked(out)
        (out / "old-page.html").write_text("gone after")
    index = write_report([symride.load("seat_lateral")], out, TINY_REPORT, cache=False)
    assert index == out / "index.html" and (out / MARKER).is_file() and not (out / "old-page.html").exists()
    assert sorted(p.name for p in out.parent.iterdir()) == ["out"]  # no temporaries beside it


def _cells(pages):
    """Every (file, cell) of the report's CSV files."""
    return [
        (name, cell)
        for name, text in pages.items()
        if name.endswith(".csv")
        for row in csv.reader(io.StringIO(text, newline=""))
        for cell in row
    ]


def _runs_in_a_spreadsheet(cell):
    stripped = cell.lstrip()
    return bool(cell) and (
        cell[0] in "\t\r\n"
        or (
            stripped[:1] in ("=", "+", "-", "@", "\uff1d")
            and not re.fullmatch(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]", stripped)
        )
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    "payload",
    [
        "=cmd|' /C calc'!A0",
        "@SUM(1+9)*cmd|' /C calc'!A0",
        "+1+cmd|' /C calc'!A0",
        "-2+3+cmd|' /C calc'!A0",
        "\t=1+1",
        ' =HYPERLINK("http://x")',
    ],
    ids=["equals", "at", "plus", "minus", "tab", "blank-equals"],
)
def test_a_spectrum_name_from_a_file_reaches_every_csv_neutralised(tmp_path, payload):
    psd_file = tmp_path / "@field.psd"
    write_psd_file(dataclasses.replace(get_excitation("thesis_fit"), name=payload), psd_file)
    pages = render_report(
        [symride.load("seat_lateral")],
        dataclasses.replace(TINY_REPORT, excitations=(str(psd_file),), analyses=("modes", "ride")),
        cache=False,
    )
    cells = _cells(pages)
    assert ("seat_lateral-ride.csv", "'" + payload.strip()) in cells  # it got there (as the file reads), neutralised
    assert [c for c in cells if _runs_in_a_spreadsheet(c[1])] == []


def test_a_set_name_reaches_the_csvs_neutralised_or_is_refused():
    b = symride.ModelBuilder("sdof")
    b.coordinate("z")
    b.input("z0")
    b.parameter("m", "mass")
    b.parameter("k", "stiffness")
    b.parameter("c", "damping")
    b.body("mass", mass="m", translation=["z"])
    b.link("mount", "z - z0", spring="k", damper="c")
    name = "=cmd|' /C calc'!A0"
    try:
        b.parameter_set(name, {"m": 1.0, "k": 100.0, "c": 3.0})
        model = symride.Model(b.build())
    except symride.SymrideError as exc:  # validated like every identifier
        assert "cmd" in str(exc)
        return
    pages = render_report(
        [model], dataclasses.replace(TINY_REPORT, sets=(name,), ride_set=name, nonlinear_sets=(name,)), cache=False
    )
    cells = _cells(pages)
    assert ("comparison.csv", "'" + name) in cells and ("sdof-parameters.csv", "'" + name) in cells
    assert [c for c in cells if _runs_in_a_spreadsheet(c[1])] == []


_KILLED_REPORT = """
import os, signal, sys
import symride
from symride.report import builder
from symride.report.recipe import ReportRecipe
out, stage = sys.argv[1], sys.argv[2]
real_write, real_rename, calls = builder.write_atomic, os.rename, []
def write(path, text):
    calls.append(path)
    real_write(path, text)
    if stage == "while-writing" and len(calls) == 3:
        os.kill(os.getpid(), signal.SIGKILL)
def rename(a, b):
    real_rename(a, b)
    if stage == "between-renames" and str(b).endswith(".old"):
        os.kill(os.getpid(), signal.SIGKILL)
builder.write_atomic, os.rename = write, rename
builder.write_report([symride.load("seat_longitudinal")], out, ReportRecipe(n_freq=20, sets=("optimal",),
                     excitations=(), analyses=("modes",), design=False), cache=False)
"""


@pytest.mark.slow
@pytest.mark.parametrize("stage", ["while-writing", "between-renames"])
def test_a_killed_report_leaves_the_previous_one_and_the_next_run_cleans_up(tmp_path, stage):
    out = tmp_path / "report"
    write_report([symride.load("seat_lateral")], out, TINY_REPORT, cache=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    run = subprocess.run([sys.executable, "-c", _KILLED_REPORT, str(out), stage], capture_output=True)
    assert run.returncode == -9, run.stderr.decode()
    assert len(list(tmp_path.iterdir())) > 1  # the temporaries it left
    assert not out.exists() or {p.name: p.read_bytes() for p in out.iterdir()} == before
    with pytest.raises(ValueError, match="jobs"):  # a run that fails cleans up too, the old report back
        write_report([symride.load("seat_lateral")], out, TINY_REPORT, cache=False, jobs=0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    write_report([symride.load("seat_longitudinal")], out, TINY_REPORT, cache=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"] and (out / "seat_longitudinal.html").is_file()


@pytest.mark.parametrize("case", ["dot", "empty", "lookalike", "link"])
def test_the_report_command_says_what_to_do_about_out_before_computing(tmp_path, monkeypatch, capsys, case):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "index.html").write_text("mine")
    (tmp_path / "link").symlink_to(tmp_path / "notes")
    monkeypatch.setattr("symride.report.builder.render_report", lambda *a, **k: pytest.fail("computed"))
    out = {"dot": ".", "empty": "", "lookalike": "notes", "link": "link"}[case]
    assert main(["report", "seat_lateral", "--out", out]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"symride: error: --out {out}") and ("choose" in err or "name" in err), err
    assert sorted(os.listdir(tmp_path)) == ["link", "notes"] and os.listdir(tmp_path / "notes") == ["index.html"]


# =============================================================================================================
# issue 22 (report hardening, round 2): the ride set a model lacks; names from files drawn and printed as typed
# =============================================================================================================


ONE_DOF_NOMINAL = one_dof_model_text({"nominal": {"M": 100.0, "K": 15791.367, "C": 400.0}})


@pytest.mark.slow
@pytest.mark.parametrize(
    "ride_set, note", [("optimal", True), ("nominal", False)], ids=["default-ride-set-missing", "ride-set-both-have"]
)
def test_a_model_without_the_ride_set_is_in_the_ride_table_and_said_so(tmp_path, ride_set, note):
    """It used to be left out of the ride tables without a word."""
    path = tmp_path / "one_dof.toml"
    path.write_text(ONE_DOF_NOMINAL)
    recipe = ReportRecipe(
        n_freq=30, excitations=("thesis_fit",), ride_set=ride_set, design=False, analyses=("modes", "ride")
    )
    files = render_report([symride.load("seat_lateral"), symride.load(str(path))], recipe, cache=False)
    rides = {v["label"]: v["rides"] for v in json.loads(files["report.json"])["variants"]}
    assert [r["parameter_set"] for r in rides["one_dof"]] == ["nominal"]
    assert [r["parameter_set"] for r in rides["seat_lateral"]] == [ride_set]
    ride_csv = files["comparison-ride-thesis_fit.csv"]
    assert {line.split(",")[0] for line in ride_csv.splitlines()[1:]} == {"seat_lateral", "one_dof"}
    index = files["index.html"]
    assert ("Not in the ride set: one_dof: no parameter set &#39;optimal&#39;" in index) == note
    assert ('data-col="2">set</th>' in index) == note  # the ride table says which set each row used
    assert ("Not in the ride set" in files["one_dof.html"]) == note


PSD_NAMES = {
    "mathtext": ("a$x^2_{1}$", None),
    "bad-command": (r"d$\bad{x}^^$", None),
    "backslash-underscore": (r"b\c_d", None),
    "caret-brace": ("e^f{g", None),
    "markup-in-header": ("floor", "<script>alert(1)</script> $\\frac{$"),
}


@pytest.mark.slow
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
    recipe = ReportRecipe(n_freq=30, sets=("optimal",), excitations=(str(path),), design=False, analyses=("ride",))
    files = render_report([symride.load("seat_bounce")], recipe, cache=False)
    page, index = files["seat_bounce.html"], files["index.html"]
    escaped = name.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    assert f"Ride: {escaped} (optimal)" in page
    assert f"under {escaped}</text>" in page  # the figure's title, as typed
    assert "<script>alert" not in page and "<script>alert" not in index


@pytest.mark.slow
def test_a_page_lists_where_each_baseline_value_comes_from(pages):
    """Issue 23: a table set's values cite their cells on the model page (escaped like all text)."""
    page = pages["seat_pitch.html"]
    assert "<b>table5_2</b>" in page
    assert "Fz from Table 5.2, F_z = 20 N: BOUNCE 12.5; Table 5.2, C_z = 100 Ns^2/m^2: BOUNCE 12.5" in page
    assert "<b>optimal</b>" in page and "Cz from" not in page.split("<b>table5_2</b>")[0]


# =============================================================================================================
# issue 23: every peak the report prints is the continuous curve's maximum, not a sample of its grid
# =============================================================================================================
REPORT_ZETAS = {"light": 0.02, "low": 1.5e-3, "near_undamped": 1e-4}


@pytest.fixture(scope="module")
def peak_reports(tmp_path_factory):
    """``report(n_freq)``: the 1-DOF peak seats' report on *n_freq* points (rendered once per grid)."""
    model = peak_seat(tmp_path_factory.mktemp("peak_report") / "peak_seat.toml", REPORT_ZETAS, name="peak_seat")
    path = Path(model.source)
    path.write_text(path.read_text() + '\n[report]\ntransmissibility = [["z0", "z1"], ["z0", "suspension"]]\n')
    model = symride.load(str(path))
    done = {}

    def report(n_freq):
        if n_freq not in done:
            recipe = ReportRecipe(
                n_freq=n_freq,
                freq_min=0.1,
                freq_max=20.0,
                sets=tuple(REPORT_ZETAS),
                excitations=(),
                analyses=("modes", "transmissibility"),
                design=False,
            )
            done[n_freq] = render_report([model], recipe, cache=False)
        return done[n_freq]

    return report


@pytest.mark.slow
@pytest.mark.parametrize("n_freq", [50, 5000], ids=["50pts", "5000pts"])
@pytest.mark.parametrize("set_name", list(REPORT_ZETAS), ids=list(REPORT_ZETAS))
@pytest.mark.parametrize(
    "output, closed",
    [("z1", transmissibility_peak), ("suspension", deflection_peak)],
    ids=["absolute", "relative-displacement"],
)
def test_transmissibility_peaks_are_the_closed_form_on_any_grid(peak_reports, set_name, output, closed, n_freq):
    """The transmissibility CSV's and report.json's peaks: |z1/z0| at its maximum and the deflection's
    1 / (2 zeta sqrt(1 - zeta^2)), with the grid's own largest sample beside them and the near-undamped flag
    (the page says so).  Before, the CSV held the grid sample (e.g. 9.26 against 25.0 at zeta 0.02 on 50
    points)."""
    files = peak_reports(n_freq)
    (row,) = [
        r
        for r in csv.DictReader(io.StringIO(files["peak_seat-transmissibility.csv"]))
        if r["set"] == set_name and r["output"] == output
    ]
    zeta = REPORT_ZETAS[set_name]
    r, value = closed(zeta)
    assert float(row["peak"]) == pytest.approx(value, rel=1e-6)
    assert float(row["peak_frequency_hz"]) == pytest.approx(r * PEAK_SEAT_FN, rel=1e-4)
    assert float(row["grid_peak"]) <= float(row["peak"]) * (1 + 1e-12)
    assert row["unbounded"] == str(zeta < 1e-3)
    (peak,) = [
        p for p in json.loads(files["report.json"])["variants"][0]["sets"][set_name]["peaks"] if p["output"] == output
    ]
    assert (peak["h"], peak["grid_h"], peak["unbounded"]) == (float(row["peak"]), float(row["grid_peak"]), zeta < 1e-3)
    warning = f"{output} / z0: the maximum over 0.1-20 Hz ({float(row['peak']):.4g} at"
    assert (warning in files["peak_seat.html"]) == (zeta < 1e-3)


@pytest.mark.parametrize("n_freq", [50, 5000], ids=["50pts", "5000pts"])
def test_the_index_curve_of_a_linear_model_reaches_its_peak(tmp_path, n_freq):
    """The main pair's curve (overlaid in the index) is the grid with the refined peak in it."""
    from symride.report.page import render_variant
    from symride.report.recipe import plan_variants

    model = peak_seat(tmp_path / "peak_seat.toml", {"light": 0.02}, name="peak_seat")
    recipe = ReportRecipe(
        n_freq=n_freq,
        freq_min=0.1,
        freq_max=20.0,
        sets=("light",),
        excitations=(),
        analyses=("modes", "transmissibility"),
        design=False,
    )
    (variant,) = plan_variants(recipe, [model])
    result = render_variant(variant, recipe, "peak_seat.html")
    curve, headline = result.curves["transmissibility"], result.summary["sets"]["light"]["headline"]
    assert max(curve["h"]) == headline["h"] == pytest.approx(transmissibility_peak(0.02)[1], rel=1e-6)
    assert curve["f"][curve["h"].index(headline["h"])] == headline["f"]


#: the bounce seat's headline (optimal set, eqlin at 2 m/s^2): the curve rises to a jump at 1.36672 Hz (the
#: stops engaging) and falls from 6.2737 to 2.19 there; a dense scan of the linearization locates it
SEAT_BOUNCE_SCAN = (1.3667, 1.36674, 40001)


@pytest.fixture(scope="module")
def seat_bounce_scan():
    from symride.nonlinear.eqlin import harmonic_linearization

    num = symride.load("seat_bounce").numeric("optimal")
    f = np.linspace(*SEAT_BOUNCE_SCAN)
    lin = harmonic_linearization(num, "z0", 2.0, f, ["z1"])
    return float(np.max(np.where(lin.converged, lin.transmissibility("z1"), -np.inf)))


@pytest.fixture(scope="module")
def seat_bounce_upper_branch():
    """The largest stable root of the bounce seat's amplitude equation on a scan 1e-5 Hz apart (1.40-1.43 Hz)."""
    from symride.nonlinear.eqlin import harmonic_linearization

    num = symride.load("seat_bounce").numeric("optimal")
    lin = harmonic_linearization(num, "z0", 2.0, np.linspace(1.40, 1.43, 3001), ["z1"])
    return max(b.transmissibility["z1"] for b in lin.branches if b.stable)


@pytest.mark.parametrize("n_freq", [60, 400], ids=["60pts", "400pts"])
def test_seat_bounce_headline_does_not_depend_on_the_grid(seat_bounce_scan, seat_bounce_upper_branch, n_freq):
    """The headline was the grid's sample (6.0990 on 60 points, 6.0728 on 400); now the linearization is
    solved again between the grid's points: the scan's maximum (spacing 1e-9 Hz) to 1e-6, on either grid, and
    the index's curve holds that point."""
    from symride.report.page import render_variant
    from symride.report.recipe import plan_variants

    model = symride.load("seat_bounce")
    recipe = ReportRecipe(
        n_freq=n_freq,
        freq_min=0.1,
        freq_max=20.0,
        sets=("optimal",),
        excitations=(),
        analyses=("modes", "transmissibility"),
        design=False,
        nonlinear_amplitude=2.0,
    )
    (variant,) = plan_variants(recipe, [model])
    result = render_variant(variant, recipe, "seat_bounce.html")
    headline = result.summary["sets"]["optimal"]["headline"]
    assert headline["h"] == pytest.approx(seat_bounce_scan, rel=1e-6)
    assert headline["h"] >= seat_bounce_scan * (1 - 1e-7)  # the scan samples the curve: not above its maximum
    assert headline["f"] == pytest.approx(1.366718, abs=2e-6)
    assert headline["grid_h"] == pytest.approx({60: 6.0990, 400: 6.0728}[n_freq], abs=1e-4)
    curve = result.curves["transmissibility"]
    assert curve["h"][curve["f"].index(headline["f"])] == headline["h"]
    assert len(curve["f"]) == n_freq + 1
    # above the jump the amplitude equation has three roots; the upper stable one peaks above the curve
    assert headline["upper_branch_h"] == pytest.approx(seat_bounce_upper_branch, rel=1e-6)
    assert headline["upper_branch_f"] == pytest.approx(1.41662, abs=1e-4)
    assert "its upper stable branch, which an upward sweep follows, reaches |H| 6.658 at 1.417 Hz" in result.html


# --- the on-off comparison reads its natural frequency, amplitude and set from what is reported ---

CAB_SEAT_ONOFF = """
name = "cab_seat_onoff"
[[coordinates]]
name = "z1"
[[coordinates]]
name = "z2"
[[inputs]]
name = "z0"
[parameters]
Mc = { quantity = "mass" }
Kc = { quantity = "stiffness" }
Ms = { quantity = "mass" }
Kz = { quantity = "stiffness" }
Cz = { quantity = "orifice" }
off_fraction = { quantity = "fraction" }
[[bodies]]
name = "cab"
mass = "Mc"
translation = ["z1"]
[[bodies]]
name = "seat"
mass = "Ms"
translation = ["z2"]
[[links]]
name = "mount"
deflection = "z1 - z0"
spring = "Kc"
[[links]]
name = "suspension"
deflection = "z2 - z1"
spring = "Kz"
semiactive = { c_on = "Cz", off_fraction = "off_fraction", form = "orifice" }
[sets.stiff]
values = { Mc = 500.0, Kc = 200000.0, Ms = 90.0, Kz = 7000.0, Cz = 3000.0, off_fraction = 0.05 }
[report]
transmissibility = [["z0", "z2"]]
"""


def _two_dof_lower_frequency(m1, k1, m2, k2):
    """The lower natural frequency (Hz) of masses m1 (on k1 from the ground) and m2 (on k2 from m1): the smaller
    root of m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 0."""
    a, b, c = m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2
    w2 = (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
    return math.sqrt(w2) / (2 * math.pi)


@pytest.fixture(scope="module")
def cab_seat_onoff(tmp_path_factory):
    path = tmp_path_factory.mktemp("onoff") / "cab_seat_onoff.toml"
    path.write_text(CAB_SEAT_ONOFF)
    return symride.load(str(path))


@pytest.mark.parametrize(
    "case",
    ["seat_onoff", "seat_onoff_variant", "cab_seat"],
    ids=["seat_onoff-optimal", "seat_onoff-heavier-stiffer", "cab-under-seat"],
)
def test_onoff_comparison_is_of_the_reported_model_and_set(cab_seat_onoff, case):
    """f_n: sqrt(Kz/M1)/(2 pi) of the seat, the variant's values, and for a seat on a cab the lower root of the
    two-mass frequency equation (not sqrt(K[0,0]/M[0,0]), the cab's 3.2 Hz); the amplitude: the model's [report]
    onoff_amplitude (seat_onoff's 4.94 m/s^2), else the recipe's."""
    from symride.report.nonlinear import nonlinear_context

    if case == "cab_seat":
        ctx = nonlinear_context(cab_seat_onoff, 3.0, ["stiff"])
        fn, amplitude, coordinate, set_name = _two_dof_lower_frequency(500.0, 2e5, 90.0, 7e3), 3.0, "z2", "stiff"
        assert math.sqrt(2.07e5 / 500.0) / (2 * math.pi) > 1.5 * fn  # the old K[0,0]/M[0,0] reading
    else:
        m1, kz = (89.5, 7167.0) if case == "seat_onoff" else (120.0, 9000.0)
        model = symride.load("seat_onoff")
        model = model if case == "seat_onoff" else model.variant(M1=m1, Kz=kz)
        ctx = nonlinear_context(model, 3.0, ["optimal"])
        fn, amplitude, coordinate, set_name = math.sqrt(kz / m1) / (2 * math.pi), 4.94, "z1", "optimal"
    assert ctx["kind"] == "onoff" and ctx["fn"] == pytest.approx(fn, rel=1e-9)
    assert ctx["fn_coordinate"] == coordinate and ctx["amplitude"] == amplitude
    assert ctx["set"].startswith(set_name) and ctx["improvement"] is not None
    passive = next(r for r in ctx["rows"] if r["law"] == "passive")
    assert all(math.isfinite(v) and v > 0 for v in passive["on"])


@pytest.mark.parametrize(
    "value", ["0.0", "-1.0", "true", '"4.94"', "2000.0"], ids=["zero", "negative", "bool", "text", "huge"]
)
def test_a_bad_onoff_amplitude_is_refused(tmp_path, value):
    path = tmp_path / "bad.toml"
    path.write_text(
        CAB_SEAT_ONOFF.replace(
            'transmissibility = [["z0", "z2"]]', f'transmissibility = [["z0", "z2"]]\nonoff_amplitude = {value}'
        )
    )
    with pytest.raises(symride.ModelFileError, match="onoff_amplitude"):
        symride.load(str(path))
