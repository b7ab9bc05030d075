"""The comparison index: a 3 x 3 grid equals nine separate runs; best marks, CSV, report.json, sorting."""

import csv
import html.parser
import io
import json
import math
import re

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from conftest import one_dof_model_text
from symride.report.builder import render_report
from symride.report.index import header_rows
from symride.report.recipe import ReportRecipe

FAST = ReportRecipe(
    title="grid",
    n_freq=30,
    sets=("optimal",),
    excitations=("thesis_fit",),
    analyses=("modes", "transmissibility", "ride"),
    design=False,
)
K7 = (6000.0, 8000.0, 10000.0)
C7 = (100.0, 200.0, 400.0)


def _rows(text):
    return list(csv.DictReader(io.StringIO(text)))


@pytest.fixture(scope="module")
def grid():
    import dataclasses

    recipe = dataclasses.replace(FAST, vary={"K7": K7, "C7": C7})
    return render_report([symride.load("cab_seat_bounce")], recipe, cache=False, jobs=2)


@pytest.mark.slow
def test_grid_gives_nine_pages(grid):
    pages = sorted(n for n in grid if n.endswith(".html") and n != "index.html")
    assert len(pages) == 9 and "cab_seat_bounce_K7-8000_C7-200.html" in pages
    for name in pages:
        assert f'href="{name}"' in grid["index.html"]


@pytest.mark.slow
@pytest.mark.parametrize("k7", K7, ids=lambda v: f"K7={v:g}")
@pytest.mark.parametrize("c7", C7, ids=lambda v: f"C7={v:g}")
def test_grid_numbers_equal_a_separate_run(grid, k7, c7):
    import dataclasses

    alone = render_report(
        [symride.load("cab_seat_bounce")], dataclasses.replace(FAST, overrides={"K7": k7, "C7": c7}), cache=False
    )
    label = f"cab_seat_bounce (K7={k7:g}, C7={c7:g})"
    for name in ("comparison.csv", "comparison-ride-thesis_fit.csv"):
        row = next(r for r in _rows(grid[name]) if r["variant"] == label)
        (single,) = _rows(alone[name])
        assert {k: v for k, v in row.items() if k != "variant"} == {k: v for k, v in single.items() if k != "variant"}
    # and the numbers are those of the analyses themselves
    model = symride.load("cab_seat_bounce")
    ride = symride.assess_ride(model, "thesis_fit", "optimal", params={"K7": k7, "C7": c7})
    row = next(r for r in _rows(grid["comparison-ride-thesis_fit.csv"]) if r["variant"] == label)
    assert_allclose(float(row["vertical:wrms"]), ride.axes["vertical"].weighted_rms, rtol=1e-12)
    assert_allclose(float(row["vector_sum"]), ride.vector_sum, rtol=1e-12)
    freqs = [m.frequency_hz for m in model.numeric("optimal", K7=k7, C7=c7).modes()]
    modes_row = next(r for r in _rows(grid["comparison.csv"]) if r["variant"] == label)
    assert_allclose([float(x) for x in modes_row["modes"].split()], freqs, rtol=1e-12)


def _marked(html: str, section: str) -> list[float]:
    """The values of the cells marked best in one section of the index."""
    part = html.split(f'id="{section}"', 1)[1].split("<h2", 1)[0]
    return [float(v) for v in re.findall(r'<td class="[^"]*\bbest\b[^"]*" data-v="([^"]+)"', part)]


def test_best_marks_are_the_column_extremes(grid):
    rows = _rows(grid["comparison-ride-thesis_fit.csv"])
    marked = _marked(grid["index.html"], "ride-thesis_fit")
    assert min(float(r["vertical:wrms"]) for r in rows) in marked
    assert max(float(r["vertical:exposure"]) for r in rows) in marked
    assert max(float(r["vertical:wrms"]) for r in rows) not in marked


def test_stiffer_seat_spring_raises_the_seat_mode(grid):
    """Physics through the index: the seat mode (dominated by z1) rises with K7 at fixed C7."""
    rows = {r["variant"]: r for r in _rows(grid["comparison.csv"])}
    seat = []
    for k7 in K7:
        freqs = [float(x) for x in rows[f"cab_seat_bounce (K7={k7:g}, C7=200)"]["modes"].split()]
        seat.append(max(freqs))
    assert np.all(np.diff(seat) > 0)


def test_report_json_holds_every_variant_and_parses_strictly(grid):
    data = json.loads(grid["report.json"], parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    assert data["recipe"]["vary"] == {"K7": list(K7), "C7": list(C7)}
    assert len(data["variants"]) == 9
    v = data["variants"][0]
    assert v["overrides"] == {"K7": 6000.0, "C7": 100.0} and v["page"] == "cab_seat_bounce_K7-6000_C7-100.html"
    ride = v["rides"][0]
    assert ride["excitation"] == "thesis_fit" and math.isfinite(ride["axes"]["vertical"]["weighted_rms_1997"])
    assert set(data["files"]) == {"comparison.csv", "comparison-ride-thesis_fit.csv", "report.json"}


def test_index_is_sortable_and_self_contained(grid):
    html = grid["index.html"]
    assert html.count('<table class="sortable">') == 2 and "addEventListener" in html
    assert "<script src" not in html and "http" not in html.split("<script>", 1)[1]
    assert html.count("<svg") == 2  # overlays: transmissibility, ride PSD


def test_a_column_where_every_variant_ties_marks_none(grid):
    """The seat's K7 and C7 do not change the cab's lateral ride: that column has no best."""
    rows = _rows(grid["comparison-ride-thesis_fit.csv"])
    lateral = [float(r["lateral:wrms"]) for r in rows]
    assert max(lateral) - min(lateral) <= 1e-6 * max(lateral)
    marked = _marked(grid["index.html"], "ride-thesis_fit")
    assert not any(v in marked for v in lateral)
    assert ">10000<" in grid["index.html"]  # parameter values as numbers, not 1e+04


# ---------------------------------------------------------------- issue 22: headings, headline, ride set


class _Tables(html.parser.HTMLParser):
    """Every table of a page: its heading cells (text, colspan) per heading row and its body rows' cell counts."""

    def __init__(self):
        super().__init__()
        self.tables, self._cell, self._part = [], None, None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "table":
            self.tables.append({"head": [], "body": []})
        elif tag in ("thead", "tbody"):
            self._part = tag
        elif tag == "tr" and self.tables:
            (self.tables[-1]["head"] if self._part == "thead" else self.tables[-1]["body"]).append([])
        elif tag in ("th", "td") and self.tables:
            self._cell = {"text": "", "colspan": int(attrs.get("colspan", 1))}
            rows = self.tables[-1]["head"] if self._part == "thead" else self.tables[-1]["body"]
            rows[-1].append(self._cell)

    def handle_endtag(self, tag):
        if tag in ("th", "td"):
            self._cell = None
        elif tag in ("thead", "tbody"):
            self._part = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell["text"] += data


def _index_tables(html_text):
    parser = _Tables()
    parser.feed(html_text)
    return parser.tables


HEADING_CASES = {
    "default-analyses": (["seat_lateral"], {}),
    "grid": (["cab_seat_bounce"], {"vary": {"K7": (6000.0, 9000.0)}}),
    "rotational-axes": (["seat_pitch", "cab_seat_bounce_roll"], {}),
    "two-excitations": (["cab_seat_bounce", "seat_roll"], {"excitations": ("thesis_fit", "iso_tractor_class2")}),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", HEADING_CASES, ids=list(HEADING_CASES))
def test_every_index_column_has_a_heading(case):
    """The vector-sum, health, VDV and travel headings were blank on every report: every heading is filled,
    and the headings cover exactly the columns of every row."""
    import dataclasses

    names, changes = HEADING_CASES[case]
    recipe = dataclasses.replace(FAST, **changes)
    index = render_report([symride.load(n) for n in names], recipe, cache=False)["index.html"]
    tables = _index_tables(index)
    assert len(tables) == 1 + len(recipe.excitations)
    for table in tables:
        cells = [c for row in table["head"] for c in row]
        assert cells and all(c["text"].strip() for c in cells), [c["text"] for c in cells]
        width = sum(c["colspan"] for c in table["head"][0])
        assert table["body"] and all(sum(c["colspan"] for c in row) == width for row in table["body"])
    ride = tables[1]
    headings = " | ".join(c["text"] for row in ride["head"] for c in row)
    for title in ("health vector sum", "health caution zone", "estimated VDV", "largest rms travel"):
        assert title in headings


HEADER_CASES = {
    "no-groups": (["a", "b"], {}, [["A", "B"]], [[1, 1]]),
    "one-group": (
        ["a", "x:1", "x:2"],
        {"x:1": ("x", "one"), "x:2": ("x", "two")},
        [["A", "x"], ["one", "two"]],
        [[1, 2], [1, 1]],
    ),
    "two-groups": (
        ["a", "x:1", "y:1", "y:2"],
        {"x:1": ("x", "one"), "y:1": ("y", "one"), "y:2": ("y", "two")},
        [["A", "x", "y"], ["one", "one", "two"]],
        [[1, 1, 2], [1, 1, 1]],
    ),
    "group-split-by-a-plain-column": (
        ["x:1", "b", "x:2"],
        {"x:1": ("x", "one"), "x:2": ("x", "two")},
        [["x", "B", "x"], ["one", "two"]],
        [[1, 1, 1], [1, 1]],
    ),
}


@pytest.mark.parametrize("case", HEADER_CASES, ids=list(HEADER_CASES))
def test_header_rows_span_every_column_once(case):
    columns, groups, texts, spans = HEADER_CASES[case]
    titles = {c: c.upper() if ":" not in c else f"whole {c}" for c in columns}
    rows = header_rows(columns, titles, groups)
    assert [[c["text"] for c in r] for r in rows] == texts
    assert [[c["colspan"] for c in r] for r in rows] == spans
    leaves = sorted(c["col"] for r in rows for c in r if c["col"] is not None)
    assert leaves == list(range(len(columns)))  # each column sorted by exactly one heading


FRICTION_SEAT = one_dof_model_text(
    {"optimal": {"M": 100.0, "K": 15791.367, "C": 125.66, "F": 1e-6}}, name="friction_seat", friction=True, ride=False
)
HEADLINE = ReportRecipe(
    n_freq=400,
    freq_min=0.5,
    freq_max=5.0,
    sets=("optimal",),
    excitations=(),
    analyses=("modes", "transmissibility"),
    design=False,
    nonlinear_amplitude=2.0,
)


@pytest.fixture(scope="module")
def friction_seat(tmp_path_factory):
    path = tmp_path_factory.mktemp("friction") / "friction_seat.toml"
    path.write_text(FRICTION_SEAT)
    return symride.load(str(path))


def _absolute_transmissibility_peak(zeta: float) -> tuple[float, float]:
    """``(r, |T|)`` at the maximum of the 1-DOF base-excitation transmissibility
    ``sqrt((1 + (2 zeta r)^2) / ((1 - r^2)^2 + (2 zeta r)^2))``: ``r^2 = 2 / (sqrt(1 + 8 zeta^2) + 1)``."""
    r2 = 2 / (np.sqrt(1 + 8 * zeta**2) + 1)
    return float(np.sqrt(r2)), float(np.sqrt((1 + 4 * zeta**2 * r2) / ((1 - r2) ** 2 + 4 * zeta**2 * r2)))


@pytest.mark.parametrize("n_freq", [50, 400, 5000], ids=["50pts", "400pts", "5000pts"])
def test_nonlinear_headline_without_friction_is_the_closed_form_peak(friction_seat, n_freq):
    """F -> 0: the linearized headline is the 1-DOF base-excitation transmissibility's maximum (zeta 0.05 at
    2 Hz), the continuous curve's on any grid (the recipe's grid sample was 10.0596 on 400 points)."""
    import dataclasses

    recipe = dataclasses.replace(HEADLINE, n_freq=n_freq)
    rows = _rows(render_report([friction_seat], recipe, cache=False)["comparison.csv"])
    (row,) = rows
    m, k, c = 100.0, 15791.367, 125.66
    fn, zeta = np.sqrt(k / m) / (2 * np.pi), c / (2 * np.sqrt(k * m))
    r, peak = _absolute_transmissibility_peak(zeta)
    assert row["peak_method"].startswith("eqlin, 2 m/s")
    assert_allclose(float(row["peak"]), peak, rtol=1e-6)
    assert_allclose(float(row["peak_f"]), r * fn, rtol=1e-4)  # a flat top: the value is what is sharp


@pytest.mark.parametrize("forces", [(5.0, 20.0, 60.0), (1.0, 2.0), (30.0, 90.0)], ids=["5-20-60N", "1-2N", "30-90N"])
def test_variants_differing_only_in_friction_differ_in_the_headline(friction_seat, forces):
    """The linear-only headline made friction variants identical; linearized, more friction damps the
    resonance more (the headline peak falls as F rises, from the frictionless closed form)."""
    import dataclasses

    recipe = dataclasses.replace(HEADLINE, vary={"F": forces})
    rows = _rows(render_report([friction_seat], recipe, cache=False)["comparison.csv"])
    peaks = [float(r["peak"]) for r in rows]
    assert len(rows) == len(forces) and all(r["peak_method"].startswith("eqlin") for r in rows)
    assert np.all(np.diff(peaks) < 0), peaks
    assert peaks[0] < 10.04  # below the frictionless peak 1 / (2 zeta) ~ 10.05


@pytest.mark.parametrize(
    "name, linear_peak, method",
    [
        ("seat_bounce", 23.756, "eqlin, 2 m/s²"),  # the curve's maximum (the grid's sample: 23.2)
        ("seat_onoff", math.inf, "eqlin, 2 m/s² (semi-active damper always on)"),  # undamped linear links (was 1215)
        ("seat_lateral", None, "eqlin, 2 m/s²"),
        ("cab_seat_bounce", None, "linear"),
    ],
    ids=["seat_bounce", "seat_onoff", "seat_lateral", "linear-cab_seat_bounce"],
)
def test_headline_of_a_bundled_model_names_its_method(name, linear_peak, method):
    import dataclasses

    recipe = dataclasses.replace(HEADLINE, freq_min=0.1, freq_max=20.0)
    files = render_report([symride.load(name)], recipe, cache=False)
    (row,) = _rows(files["comparison.csv"])
    assert row["peak_method"] == method
    (peak,) = [p for p in _rows(files[f"{name}-transmissibility.csv"]) if p["set"] == "optimal"][:1]
    linear = float(peak["peak"])
    if linear_peak is not None:  # the linear-only value the index used to show
        assert linear == pytest.approx(linear_peak, rel=0.01)
        assert float(row["peak"]) < linear / 3
    if method == "linear":
        assert float(row["peak"]) == linear
    assert "peak from" in files["index.html"] and method in files["index.html"]
