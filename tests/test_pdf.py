"""The printable report: one document, page breaks, links inside it; a clear error without Chromium."""

import pytest

import symride
from symride.report.builder import write_report
from symride.report.pdf import PDFError, combined_html
from symride.report.recipe import ReportRecipe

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
    assert 'href="a.csv"' in doc                           # data files stay as they are
    assert "<script>" not in doc and "break-before: page" in doc and "<title>T &lt;1&gt;</title>" in doc
    assert doc.index("<h1>A</h1>") < doc.index("<h1>B &amp; C</h1>")


def test_pdf_without_chromium_fails_before_any_work(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMRIDE_CHROMIUM", str(tmp_path / "no-such-chromium"))
    monkeypatch.setenv("PATH", str(tmp_path))
    calls = []
    with pytest.raises(PDFError, match="--pdf needs Chromium.*apt-get install chromium"):
        write_report([symride.load("seat_lateral")], tmp_path / "r", ReportRecipe(n_freq=20), pdf=True,
                     progress=lambda *a: calls.append(a))
    assert calls == [] and not (tmp_path / "r").exists()
