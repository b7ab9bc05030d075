"""The printable report: one document, page breaks, links inside it; a clear error without Chromium."""

import re
import xml.dom.minidom

import pytest

import symride
from symride.report.builder import write_report
from symride.report.page import PRINT_MATH_EM, math_fit
from symride.report.pdf import PDFError, combined_html
from symride.report.recipe import ReportRecipe
from symride.symbolic import printing
from symride.symbolic.printing import MAX_EQUATION_EM, broken_equation, mathml_width

FILES = {
    "index.html": '<html><head><style>body{}</style></head><body><a href="a.html">a</a>'
    '<a href="b.html#ride-1">b</a><script>sort()</script></body></html>',
    "a.html": '<html><body><h1>A</h1><a href="index.html">back</a></body></html>',
    "b.html": '<html><body><h1>B &amp; C</h1><a href="a.csv">data</a></body></html>',
}


def test_combined_document_joins_pages_with_breaks_and_internal_links():
    doc = combined_html(FILES, ["a.html", "b.html"], "T <1>")
    assert doc.count('<section class="variant"') == 2 and '<section id="page-index">' in doc
    assert 'href="#page-a"' in doc and 'href="#page-b"' in doc and 'href="#page-index"' in doc
    assert 'href="a.csv"' in doc  # data files stay as they are
    assert "<script>" not in doc and "break-before: page" in doc and "<title>T &lt;1&gt;</title>" in doc
    assert doc.index("<h1>A</h1>") < doc.index("<h1>B &amp; C</h1>")


def test_pdf_without_chromium_fails_before_any_work(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMRIDE_CHROMIUM", str(tmp_path / "no-such-chromium"))
    monkeypatch.setenv("PATH", str(tmp_path))
    calls = []
    with pytest.raises(PDFError, match="--pdf needs Chromium.*apt-get install chromium"):
        write_report(
            [symride.load("seat_lateral")],
            tmp_path / "r",
            ReportRecipe(n_freq=20),
            pdf=True,
            progress=lambda *a: calls.append(a),
        )
    assert calls == [] and not (tmp_path / "r").exists()


# ---------------------------------------------------------------- issue 22: nothing cut at the right margin


def _tokens(markup: str) -> list[str]:
    """The visible tokens of MathML markup, in order (what a reader sees, whatever the layout)."""
    dom = xml.dom.minidom.parseString(f"<r>{markup}</r>")
    out = []
    for node in dom.getElementsByTagName("*"):
        if node.tagName in ("mi", "mn", "mo") and node.firstChild is not None:
            text = node.firstChild.data.strip().replace("\u2212", "-")
            if text and text != "\u2062":
                out.append(text)
    return out


def _side(n: int, minus: str = "-") -> str:
    terms = []
    for k in range(n):
        if k:
            terms.append(f"<mo>{minus if k % 3 == 0 else '+'}</mo>")
        terms.append(
            f"<mrow><msub><mi>K</mi><mn>{k}</mn></msub><mo>&#8290;</mo><msub><mi>z</mi><mn>{k}</mn></msub></mrow>"
        )
    return "<mrow>" + "".join(terms) + "</mrow>"


HUGE = "<mrow>" + "".join("<mi>a</mi><mo>&#8290;</mo>" for _ in range(120)) + "<mi>b</mi></mrow>"
EQUATIONS = {
    "short": (_side(2), "<mn>0</mn>", 1),
    "long-left": (_side(40), "<mn>0</mn>", 5),
    "long-both": (_side(30), _side(30), 7),
    "real-minus": (_side(40, "&#8722;"), "<mn>0</mn>", 5),
    "one-huge-summand": (HUGE, _side(3), 2),
}


@pytest.mark.parametrize("case", EQUATIONS, ids=list(EQUATIONS))
def test_long_equations_break_into_rows_that_fit(case):
    lhs, rhs, min_rows = EQUATIONS[case]
    body = broken_equation(lhs, rhs)
    xml.dom.minidom.parseString(f"<math>{body}</math>")
    rows = re.findall(r"<mtr>(.*?)</mtr>", body)
    assert len(rows) >= min_rows if min_rows > 1 else rows == []
    # nothing lost or reordered: the same tokens as the one-line equation
    assert _tokens(body) == _tokens(f"{lhs}<mo>=</mo>{rhs}")
    for k, row in enumerate(rows):
        tokens = _tokens(row)
        assert tokens, "an empty row"
        if k:
            assert tokens[0] in ("+", "-", "="), tokens[:3]  # continuation rows start with their sign
        if case != "one-huge-summand":
            assert mathml_width(row) <= MAX_EQUATION_EM + 0.01
    assert sum(_tokens(r).count("=") for r in rows) == (1 if rows else 0)


def test_cab5_equations_are_broken_and_its_matrices_scaled_for_print():
    """cab5's first equations ran 190-250 em wide (the PDF cut them at the right margin)."""
    sym = symride.load("cab5").symbolic
    equations = printing.mathml_equations(sym)
    assert sum("<mtable" in e for e in equations) == 3
    assert all(mathml_width(e) <= MAX_EQUATION_EM for e in equations)
    matrices = printing.mathml_matrix_form(sym)
    fits = {k: math_fit(v) for k, v in matrices.items()}
    assert fits["M"] == ""  # fits as it is
    for name in ("C", "K"):
        scale = float(re.search(r"--fit-print: ([0-9.]+)", fits[name]).group(1))
        assert scale * mathml_width(matrices[name]) == pytest.approx(PRINT_MATH_EM, rel=1e-3)
        screen = re.search(r"--fit-screen: ([0-9.]+)", fits[name])
        assert screen is None or float(screen.group(1)) > 0.95  # about as wide as a desktop page holds


def test_math_fit_never_shrinks_below_its_floor():
    wide = "<math>" + "".join("<mi>x</mi><mo>+</mo>" for _ in range(400)) + "<mi>x</mi></math>"
    assert math_fit(wide) == "--fit-screen: 0.400; --fit-print: 0.400"


def test_print_rules_keep_wide_content_inside_the_page():
    doc = combined_html(FILES, ["a.html", "b.html"], "T")
    assert "@page index { size: A4 landscape" in doc and "#page-index { page: index; }" in doc
    assert "var(--fit-print, 1)" in doc and ".scroll, .math { overflow: visible; }" in doc


@pytest.mark.slow
@pytest.mark.skipif(
    __import__("symride.report.pdf", fromlist=["find_chromium"]).find_chromium() is None,
    reason="Chromium not found on PATH (Debian: apt-get install chromium)",
)
def test_pdf_prints_the_index_landscape_and_the_pages_portrait(tmp_path):
    recipe = ReportRecipe(n_freq=30, sets=("optimal",), excitations=(), analyses=("modes",), design=False)
    write_report([symride.load("seat_lateral"), symride.load("cab5")], tmp_path / "r", recipe, pdf=True, cache=False)
    data = (tmp_path / "r" / "report.pdf").read_bytes()
    boxes = [
        tuple(round(float(x)) for x in m.groups())
        for m in re.finditer(rb"/MediaBox\s*\[\s*0 0 ([0-9.]+) ([0-9.]+)\s*\]", data)
    ]
    assert (842, 595) in boxes  # A4 landscape: the index
    assert (595, 842) in boxes  # A4 portrait: the variant pages
    assert boxes.count((842, 595)) < boxes.count((595, 842))
