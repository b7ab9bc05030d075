"""The bundled report as a browser shows it: headless Chromium, desktop and phone widths.

Runs ``symride report`` as the README does (in a fresh folder), then the
checks of ``tests/helpers/check_report_in_browser.py`` on every page.  Skips, with
the reason, when Chromium is not installed (Debian: ``apt-get install
chromium``; ``.ci/run`` installs it).
"""

import importlib.util
import re
import struct
from pathlib import Path

import pytest

import symride
from conftest import BUNDLED_REPORT_GROUP

_SCRIPT = Path(__file__).resolve().parent / "helpers" / "check_report_in_browser.py"
_spec = importlib.util.spec_from_file_location("check_report_in_browser", _SCRIPT)
browser = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(browser)

CHROMIUM = browser.find_chromium()
pytestmark = [
    pytest.mark.skipif(
        CHROMIUM is None,
        reason="Chromium not found on PATH (Debian: apt-get install "
        "chromium); run tests/helpers/check_report_in_browser.py by hand where it is",
    ),
    pytest.mark.xdist_group(BUNDLED_REPORT_GROUP),  # the session's bundled report (conftest), once
    pytest.mark.slow,
]


@pytest.fixture(scope="module")
def checked(bundled_report, tmp_path_factory):
    shots = tmp_path_factory.mktemp("shots")
    problems, counts = browser.check_report(bundled_report, CHROMIUM, shots, shoot=("index.html", "cab5.html"))
    return problems, counts, shots


def test_every_bundled_model_has_a_page(bundled_report):
    pages = {p.name for p in bundled_report.glob("*.html")}
    assert pages == {"index.html"} | {f"{m}.html" for m in symride.bundled_models()}


def test_the_browser_shows_no_problem(checked):
    problems, counts, _ = checked
    assert problems == []
    assert counts["pages"] == 11 and counts["math"] > 100 and counts["figures"] > 50 and counts["tables"] > 100


@pytest.mark.parametrize("page", ["index", "cab5"])
@pytest.mark.parametrize("viewport", browser.VIEWPORTS, ids=[v[0] for v in browser.VIEWPORTS])
def test_screenshots_at_desktop_and_phone_width(checked, page, viewport):
    name, width, _ = viewport
    png = checked[2] / f"{page}-{name}.png"
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    (png_width,) = struct.unpack(">I", data[16:20])
    assert png_width == width


BROKEN = (
    """<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1"><title>broken</title></head><body>
<p>\\frac{a}{b} as text</p>
<div style="width: 3000px">too wide</div>
<table><tr><th>head only</th></tr></table>
<div class="plot"><svg xmlns="http://www.w3.org/2000/svg" width="100" height="50"><g id="figure_1">
<g id="axes_1"><g id="matplotlib.axis_1"><g id="xtick_1"><text>1</text></g><g id="text_1"><text>frequency</text></g></g>
<g id="matplotlib.axis_2"><g id="ytick_1"><text>1</text></g></g></g></g></svg></div>
<img src="missing.png" alt="missing">
<table><thead><tr><th>a</th><th></th></tr></thead><tbody><tr><td>1</td><td>2</td><td>3</td></tr></tbody></table>
<div class="scroll"><div style="width: 2000px">a table that scrolls out of sight</div></div>
<div class="math"><math display="block"><mi>x</mi>"""
    + "<mo>+</mo><mi>x</mi>" * 300
    + """</math></div>
<script>console.error("boom");</script>
</body></html>"""
)


def test_the_checks_can_fail(tmp_path):
    """Each fault of a deliberately broken page is found (the checks are not vacuous)."""
    (tmp_path / "broken.html").write_text(BROKEN)
    problems, _ = browser.check_report(tmp_path, CHROMIUM)
    desktop = [p for p in problems if "@ desktop" in p]
    expected = [
        "raw markup visible as text",
        "page scrolls sideways",
        "has no data row",
        'x label "frequency" has no unit',
        "no y axis label",
        "no title",
        "console error: boom",
        "failed to load",
        "heading 2 is blank",
        "has 3 cells under 2 headings",
        "table box #1 (a table that scrolls out of sight) scrolls",
        "equation box #2",
    ]
    for fault in expected:
        assert any(fault in p for p in desktop), (fault, desktop)
    phone = [p for p in problems if "@ phone" in p]
    assert not any("box #" in p for p in phone)  # at phone width a wide box may scroll


def test_pdf_has_a_page_break_before_each_variant(tmp_path):
    from symride.report.builder import write_report
    from symride.report.recipe import ReportRecipe

    recipe = ReportRecipe(n_freq=30, sets=("optimal",), excitations=(), analyses=("modes",), design=False)
    write_report(
        [symride.load("seat_lateral"), symride.load("seat_longitudinal")], tmp_path / "r", recipe, pdf=True, cache=False
    )
    data = (tmp_path / "r" / "report.pdf").read_bytes()
    assert data.startswith(b"%PDF-")
    pages = len(re.findall(rb"/Type\s*/Page(?!s)", data))
    assert pages >= 3  # the index, then each variant from a new page


# ---------------------------------------------------------------- issue 22: blank headings, content cut off
def test_the_printed_report_keeps_everything_inside_the_page(bundled_report):
    """The index on landscape A4, every page on portrait A4: no equation, table or text beyond the content box
    (cab5's first equations and the index's last ride columns were cut at the right margin)."""
    problems, counts = browser.check_print(bundled_report, CHROMIUM)
    assert problems == []
    assert counts["math"] > 100 and counts["tables"] > 100


@pytest.mark.parametrize("page", ["index.html", "cab5.html"])
def test_no_box_scrolls_at_desktop_width(checked, page):
    problems = [p for p in checked[0] if p.startswith(f"{page} @ desktop")]
    assert problems == []


def _folder_with(tmp_path, body: str) -> Path:
    """A report folder: the real index's head and style, and one page holding *body*."""
    from symride.report.page import CSS

    page = (
        f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>t</title><style>{CSS}</style>'
        f"</head><body><h1>page</h1>{body}</body></html>"
    )
    (tmp_path / "index.html").write_text(page.replace("<h1>page</h1>" + body, '<h1>index</h1><a href="p.html">p</a>'))
    (tmp_path / "p.html").write_text(page)
    return tmp_path


CUT = {
    "long-equation": '<div class="math"><math display="block">'
    + "<mi>x</mi><mo>+</mo>" * 150
    + "<mi>x</mi></math></div>",
    "wide-table": '<div class="scroll"><table><tr>'
    + "<th>heading</th>" * 40
    + "</tr><tr>"
    + "<td>0.123456</td>" * 40
    + "</tr></table></div>",
    "wide-text": '<p style="white-space: nowrap">' + "unbreakable " * 90 + "</p>",
}


@pytest.mark.parametrize("case", CUT, ids=list(CUT))
def test_the_print_check_sees_content_beyond_the_page(tmp_path, case):
    problems, _ = browser.check_print(_folder_with(tmp_path, CUT[case]), CHROMIUM)
    assert any(p.startswith("print pages") for p in problems), problems
