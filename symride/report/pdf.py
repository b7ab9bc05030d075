"""The report as one PDF, printed by headless Chromium.

Chromium is used because it renders the pages' MathML natively and is the
browser the report is checked in; the well-kept Python HTML-to-PDF library,
WeasyPrint, has no MathML support, and wkhtmltopdf is unmaintained.  The
index and every variant page are joined into one document (links between
pages become links inside it), with a page break before each variant, and
printed with ``--print-to-pdf``.  Chromium is an external program: symride
looks for it on ``PATH`` (``chromium``, ``chromium-browser``,
``google-chrome``) or takes ``SYMRIDE_CHROMIUM``.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

from ..errors import SymrideError

__all__ = [
    "PDFError",
    "find_chromium",
    "require_chromium",
    "combined_html",
    "html_to_pdf",
    "CHROMIUM_FLAGS",
    "PDF_TIMEOUT",
]

#: flags of a headless Chromium on a machine without network (no background connections, no sandbox as root)
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)
#: seconds Chromium may take to print
PDF_TIMEOUT = 600

_PRINT_CSS = """
@page { size: A4; margin: 12mm; }
@page index { size: A4 landscape; margin: 12mm; }
#page-index { page: index; }
.variant { break-before: page; }
@media print {
  body { max-width: none; margin: 0; font-size: 10pt; }
  .scroll, .math { overflow: visible; }
  table { font-size: 0.8em; } nav, .toc { display: none; }
  th, td { padding: 0.15em 0.3em; }
  .math math { font-size: calc(1.05em * var(--fit-print, 1)); }
  .plot svg { max-width: 100%; height: auto; break-inside: avoid; }
  h2, h3 { break-after: avoid; }
}
"""


class PDFError(SymrideError, RuntimeError):
    """The PDF cannot be printed: no Chromium, or Chromium failed."""


def require_chromium() -> str:
    """The Chromium executable, or raise :class:`PDFError` saying how to install one."""
    chromium = find_chromium()
    if chromium is None:
        raise PDFError(
            "--pdf needs Chromium and none was found (Debian: apt-get install chromium; or set "
            "SYMRIDE_CHROMIUM to the executable)"
        )
    return chromium


def find_chromium() -> str | None:
    """The Chromium executable: ``SYMRIDE_CHROMIUM``, else the first of chromium, chromium-browser, google-chrome
    on PATH; None when there is none."""
    explicit = os.environ.get("SYMRIDE_CHROMIUM")
    if explicit:
        return explicit if Path(explicit).is_file() else shutil.which(explicit)
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


def _body(html: str) -> str:
    match = re.search(r"<body[^>]*>(.*)</body>", html, flags=re.S)
    body = match.group(1) if match else html
    return re.sub(r"<script>.*?</script>", "", body, flags=re.S)


def combined_html(files: dict[str, str], pages: Sequence[str], title: str) -> str:
    """One printable document: the index, then each page of *pages* after a page break.

    Links to a page (``NAME.html``, ``NAME.html#part``) become links to its part of the document.
    """
    css = re.search(r"<style>(.*?)</style>", files["index.html"], flags=re.S)
    parts = [f'<section id="page-index">{_body(files["index.html"])}</section>']
    for page in pages:
        parts.append(f'<section class="variant" id="page-{page[:-5]}">{_body(files[page])}</section>')
    text = "\n".join(parts)
    text = re.sub(r'href="([A-Za-z0-9_.-]+)\.html(#[^"]*)?"', lambda m: f'href="#page-{m.group(1)}"', text)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{_escape(title)}</title><style>{css.group(1) if css else ''}{_PRINT_CSS}</style></head>"
        f"<body>{text}</body></html>"
    )


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def html_to_pdf(html: str, chromium: str | None = None) -> bytes:
    """Print an HTML document to PDF bytes with headless Chromium.

    Raises
    ------
    PDFError
        No Chromium (say how to install it), Chromium failed or timed out.
    """
    chromium = chromium or require_chromium()
    with tempfile.TemporaryDirectory(prefix="symride-pdf-") as tmp:
        page = Path(tmp) / "report.html"
        page.write_text(html, encoding="utf-8")
        out = Path(tmp) / "report.pdf"
        args = [
            chromium,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={Path(tmp) / 'profile'}",
            "--no-pdf-header-footer",
            f"--print-to-pdf={out}",
            page.as_uri(),
        ]
        try:
            proc = subprocess.run(args, capture_output=True, text=True, timeout=PDF_TIMEOUT)
        except subprocess.TimeoutExpired:
            raise PDFError(f"Chromium did not print the PDF within {PDF_TIMEOUT} s") from None
        except OSError as exc:
            raise PDFError(f"cannot run Chromium {chromium}: {exc.strerror or exc}") from None
        if not out.is_file() or out.stat().st_size == 0:
            raise PDFError(f"Chromium failed to print the PDF (exit {proc.returncode}: {proc.stderr.strip()[-300:]})")
        return out.read_bytes()
