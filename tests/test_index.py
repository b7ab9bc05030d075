"""The comparison index: a 3 x 3 grid equals nine separate runs; best marks, CSV, report.json, sorting."""

import csv
import io
import json
import math
import re

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from symride.report.builder import render_report
from symride.report.recipe import ReportRecipe

FAST = ReportRecipe(title="grid", n_freq=30, sets=("optimal",), excitations=("thesis_fit",),
                    analyses=("modes", "transmissibility", "ride"), design=False)
K7 = (6000.0, 8000.0, 10000.0)
C7 = (100.0, 200.0, 400.0)


def _rows(text):
    return list(csv.DictReader(io.StringIO(text)))


@pytest.fixture(scope="module")
def grid():
    import dataclasses
    recipe = dataclasses.replace(FAST, vary={"K7": K7, "C7": C7})
    return render_report([symride.load("cab_seat_bounce")], recipe, cache=False, jobs=2)


def test_grid_gives_nine_pages(grid):
    pages = sorted(n for n in grid if n.endswith(".html") and n != "index.html")
    assert len(pages) == 9 and "cab_seat_bounce_K7-8000_C7-200.html" in pages
    for name in pages:
        assert f'href="{name}"' in grid["index.html"]


@pytest.mark.parametrize("k7", K7, ids=lambda v: f"K7={v:g}")
@pytest.mark.parametrize("c7", C7, ids=lambda v: f"C7={v:g}")
def test_grid_numbers_equal_a_separate_run(grid, k7, c7):
    import dataclasses
    alone = render_report([symride.load("cab_seat_bounce")], dataclasses.replace(FAST, overrides={"K7": k7, "C7": c7}),
                          cache=False)
    label = f"cab_seat_bounce (K7={k7:g}, C7={c7:g})"
    for name in ("comparison.csv", "comparison-ride-thesis_fit.csv"):
        row = next(r for r in _rows(grid[name]) if r["variant"] == label)
        (single,) = _rows(alone[name])
        assert {k: v for k, v in row.items() if k != "variant"} == {k: v for k, v in single.items() if k != "variant"}
    # and the numbers are those of the analyses themselves
    model = symride.load("cab_seat_bounce")
    ride = symride.assess_ride(model, "thesis_fit", "optimal", K7=k7, C7=c7)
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
    assert html.count("<svg") == 2                        # overlays: transmissibility, ride PSD


def test_a_column_where_every_variant_ties_marks_none(grid):
    """The seat's K7 and C7 do not change the cab's lateral ride: that column has no best."""
    rows = _rows(grid["comparison-ride-thesis_fit.csv"])
    lateral = [float(r["lateral:wrms"]) for r in rows]
    assert max(lateral) - min(lateral) <= 1e-6 * max(lateral)
    marked = _marked(grid["index.html"], "ride-thesis_fit")
    assert not any(v in marked for v in lateral)
    assert ">10000<" in grid["index.html"]                 # parameter values as numbers, not 1e+04
