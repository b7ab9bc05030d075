"""Check a written report in headless Chromium: what a reader's browser shows, at desktop and phone widths.

Usage::

    python tests/helpers/check_report_in_browser.py reports/output [--screenshots DIR] [--chromium PATH]

For every page of the report folder, at 1280 x 900 and 390 x 844 pixels, a
copy of the page with two small scripts added (one first, recording console
errors and failed loads; one last, measuring the rendered page) is opened in
headless Chromium (``--dump-dom``), and the page must show:

- MathML rendered as math (every ``<math>`` laid out with a math display type and a
  non-zero size), and no raw LaTeX or MathML markup as visible text;
- no console errors, uncaught exceptions or failed resource loads;
- nothing wider than the viewport (the page never scrolls sideways; wide tables and
  equations scroll inside their own boxes);
- every figure with a title and both axis labels of every panel, each label with its
  unit in parentheses;
- every table with at least one non-empty data row.

With ``--screenshots`` a PNG of each page at each width is written there.
Exits 1 and lists every problem when a check fails, 2 when Chromium is missing.
The test suite runs the same checks (``tests/test_browser.py``).
"""

from __future__ import annotations

import argparse
import html
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from symride.report.pdf import CHROMIUM_FLAGS, combined_html
from symride.report.pdf import find_chromium as default_chromium

#: viewports the checks run at: (name, width, height) in CSS pixels
VIEWPORTS = (("desktop", 1280, 900), ("phone", 390, 844))
#: viewports at which nothing may scroll inside its own box (equations and tables fit, as on paper)
FULL_WIDTHS = ("desktop",)
#: the printed pages' content boxes in CSS pixels (96 px/in), less the PDF's 12 mm margins: the variant pages
#: on portrait A4 (210 mm), the index on landscape A4 (297 mm; ``@page index`` of symride.report.pdf)
PRINT_WIDTH = round((210 - 2 * 12) / 25.4 * 96)
PRINT_WIDTH_INDEX = round((297 - 2 * 12) / 25.4 * 96)
#: Chromium's flags: symride's own (no network, no sandbox as root), and time for the page's scripts
FLAGS = (*CHROMIUM_FLAGS, "--hide-scrollbars", "--virtual-time-budget=4000", "--allow-file-access-from-files")

_HOOK = """<script>
window.__symrideProblems = [];
(function () {
  var record = function (what) { window.__symrideProblems.push(String(what)); };
  var original = console.error;
  console.error = function () { record("console error: " + Array.prototype.join.call(arguments, " "));
                                 return original.apply(console, arguments); };
  window.addEventListener("error", function (e) {
    if (e.target && e.target !== window) { record("failed to load " + (e.target.src || e.target.href)); }
    else { record("uncaught " + e.message); }
  }, true);
  window.addEventListener("unhandledrejection", function (e) { record("unhandled rejection " + e.reason); });
})();
</script>"""

_CHECKS = r"""<script>
window.addEventListener("load", function () {
  var problems = window.__symrideProblems;
  var out = {problems: problems, math: 0, figures: 0, tables: 0};
  var width = window.innerWidth;
  // MathML rendered as math
  var maths = document.querySelectorAll("math");
  out.math = maths.length;
  Array.prototype.forEach.call(maths, function (m, i) {
    var r = m.getBoundingClientRect(), display = getComputedStyle(m).display;
    if (display.indexOf("math") < 0) problems.push("math #" + i + " not rendered as math (display " + display + ")");
    if ((r.width === 0 || r.height === 0) && m.closest("details:not([open])") === null)
      problems.push("math #" + i + " has no size");
  });
  var text = document.body.innerText;
  [/\\(frac|left|right|begin|mathrm|dot|ddot)\b/, /<\/?(math|mi|mo|mn|mrow)\b/, /\$\$/].forEach(function (re) {
    var hit = text.match(re);
    if (hit) problems.push("raw markup visible as text: " + JSON.stringify(hit[0]));
  });
  // nothing wider than the viewport; at the full widths (desktop, the printed page) nothing scrolls out of
  // sight inside its own box either: every equation, table box and the body fit
  var full = window.__symrideFullWidth === true;
  if (document.documentElement.scrollWidth > width + 1)
    problems.push("page scrolls sideways: " + document.documentElement.scrollWidth + " px wide in a " + width + " px viewport");
  if (full && document.body.scrollWidth > document.body.clientWidth + 1)
    problems.push("body content is " + document.body.scrollWidth + " px wide in its " + document.body.clientWidth + " px box");
  Array.prototype.forEach.call(document.body.querySelectorAll("*"), function (el) {
    if (el.closest(".scroll, .math, .plot svg")) return;        // boxes that scroll: checked as a whole below
    var r = el.getBoundingClientRect();
    if (r.width > 0 && r.right > width + 1)
      problems.push("<" + el.tagName.toLowerCase() + "> reaches " + Math.round(r.right) + " px in a " + width + " px viewport");
  });
  if (full) Array.prototype.forEach.call(document.querySelectorAll(".scroll, .math"), function (box, i) {
    if (box.scrollWidth > box.clientWidth + 1) {
      var what = box.querySelector("math") ? "equation" : "table";
      problems.push(what + " box #" + (i + 1) + " (" + (box.textContent.trim().slice(0, 40)) + ") scrolls: " +
                    box.scrollWidth + " px of content in " + box.clientWidth + " px");
    }
  });
  // figures: title and labelled axes with units
  var svgs = document.querySelectorAll(".plot svg");
  out.figures = svgs.length;
  Array.prototype.forEach.call(svgs, function (svg, i) {
    var name = "figure #" + (i + 1);
    var all = Array.prototype.map.call(svg.querySelectorAll("text"), function (t) { return t.textContent.trim(); });
    if (all.length === 0) { problems.push(name + " has no text"); return; }
    var panels = Array.prototype.filter.call(svg.querySelectorAll("g[id^='axes_']"), function (g) {
      return g.querySelector("g[id^='matplotlib.axis']") !== null;
    });
    var suptitle = Array.prototype.some.call(svg.querySelectorAll(":scope > g > g[id^='text_'] text"),
                                             function (t) { return t.textContent.trim() !== ""; });
    panels.forEach(function (g, k) {
      var labels = Array.prototype.map.call(g.querySelectorAll("g[id^='matplotlib.axis']"), function (axis) {
        var own = Array.prototype.filter.call(axis.querySelectorAll("text"), function (t) {
          return t.closest("g[id^='xtick_'], g[id^='ytick_']") === null;
        });
        return own.map(function (t) { return t.textContent.trim(); }).join(" ");
      });
      labels.forEach(function (label, a) {
        var which = a === 0 ? "x" : "y";
        if (!label) problems.push(name + " panel " + (k + 1) + ": no " + which + " axis label");
        else if (!/\(.+\)/.test(label)) problems.push(name + " panel " + (k + 1) + ": " + which + " label " + JSON.stringify(label) + " has no unit");
      });
      var title = Array.prototype.some.call(g.querySelectorAll(":scope > g[id^='text_'] text"), function (t) {
        return t.textContent.trim() !== "";
      });
      if (!title && !suptitle) problems.push(name + " panel " + (k + 1) + ": no title");
    });
    if (panels.length === 0) problems.push(name + " has no axes");
  });
  // tables: a heading for every column, none blank
  Array.prototype.forEach.call(document.querySelectorAll("table"), function (table, i) {
    var name = "table #" + (i + 1) + " (" + (table.caption ? table.caption.textContent : (table.rows[0] ? table.rows[0].textContent.slice(0, 40) : "")) + ")";
    var head = table.tHead && table.tHead.rows.length ? table.tHead.rows[0] : table.rows[0];
    if (!head || head.querySelector("th") === null) { problems.push(name + " has no heading row"); return; }
    var spans = 0;
    Array.prototype.forEach.call(head.cells, function (cell) { spans += cell.colSpan; });
    var headings = table.tHead ? table.tHead.querySelectorAll("th") : head.cells;
    Array.prototype.forEach.call(headings, function (cell, k) {
      if (cell.textContent.trim() === "") problems.push(name + ": heading " + (k + 1) + " is blank");
    });
    Array.prototype.forEach.call(table.rows, function (tr, k) {
      var n = 0;
      Array.prototype.forEach.call(tr.cells, function (c) { n += c.colSpan; });
      if (n > spans) problems.push(name + ": row " + (k + 1) + " has " + n + " cells under " + spans + " headings");
    });
  });
  // tables: a non-empty data row
  var tables = document.querySelectorAll("table");
  out.tables = tables.length;
  Array.prototype.forEach.call(tables, function (table, i) {
    var ok = Array.prototype.some.call(table.querySelectorAll("tr"), function (tr) {
      return Array.prototype.some.call(tr.querySelectorAll("td"), function (td) { return td.textContent.trim() !== ""; });
    });
    if (!ok) problems.push("table #" + (i + 1) + " (" + (table.caption ? table.caption.textContent : table.rows[0].textContent.slice(0, 40)) + ") has no data row");
  });
  var pre = document.createElement("pre");
  pre.id = "symride-check";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>"""


def find_chromium(explicit: str | None = None) -> str | None:
    """The Chromium executable: *explicit*, else what :func:`symride.report.pdf.find_chromium` finds."""
    if explicit:
        return explicit if Path(explicit).is_file() else shutil.which(explicit)
    return default_chromium()


def check_page(
    chromium: str,
    page: Path,
    width: int,
    height: int,
    work: Path,
    screenshot: Path | None = None,
    *,
    full: bool = False,
) -> dict:
    """Open an instrumented copy of *page* at *width* x *height*; returns the measurements and problems.

    With *full*, no equation or table may scroll inside its own box (what a desktop reader and the paper get).
    """
    text = page.read_text(encoding="utf-8")
    hook = _HOOK + ("<script>window.__symrideFullWidth = true;</script>" if full else "")
    text = text.replace("<head>", "<head>" + hook, 1).replace("</body>", _CHECKS + "</body>", 1)
    copy = work / page.name
    copy.write_text(text, encoding="utf-8")
    profile = tempfile.mkdtemp(dir=work)
    args = [chromium, *FLAGS, f"--user-data-dir={profile}", f"--window-size={width},{height}"]
    proc = subprocess.run([*args, "--dump-dom", copy.as_uri()], capture_output=True, text=True, timeout=180)
    match = re.search(r'<pre id="symride-check">(.*?)</pre>', proc.stdout, flags=re.S)
    if not match:
        return {
            "problems": [f"the checks did not run (Chromium exit {proc.returncode}: {proc.stderr.strip()[-300:]})"],
            "math": 0,
            "figures": 0,
            "tables": 0,
        }
    result = json.loads(html.unescape(match.group(1)))
    if screenshot is not None:
        subprocess.run([*args, f"--screenshot={screenshot}", page.resolve().as_uri()], capture_output=True, timeout=180)
    return result


def check_report(
    folder: str | Path, chromium: str, screenshots: str | Path | None = None, shoot: tuple[str, ...] | None = None
) -> tuple[list, dict]:
    """Every page of a report folder at every viewport: (problems as ``page @ viewport: problem``, counts).

    With *screenshots*, a PNG per page and viewport goes there (only of the pages named in *shoot*, if given).
    """
    folder = Path(folder)
    pages = sorted(folder.glob("*.html"))
    if not pages:
        return [f"{folder}: no HTML pages"], {}
    shots = Path(screenshots) if screenshots else None
    if shots:
        shots.mkdir(parents=True, exist_ok=True)
    problems, counts = [], {"pages": len(pages), "math": 0, "figures": 0, "tables": 0}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for page in pages:
            for name, width, height in VIEWPORTS:
                shot = shots / f"{page.stem}-{name}.png" if shots and (shoot is None or page.name in shoot) else None
                result = check_page(chromium, page, width, height, work, shot, full=name in FULL_WIDTHS)
                problems += [f"{page.name} @ {name}: {p}" for p in result["problems"]]
                if name == VIEWPORTS[0][0]:
                    for key in ("math", "figures", "tables"):
                        counts[key] += result[key]
    return problems, counts


def print_layout(folder: str | Path, part: str = "pages") -> str:
    """The report as ``symride report --pdf`` prints it (:func:`symride.report.pdf.combined_html`), with its
    print rules applied on screen: *part* ``"index"`` is the index alone (printed on landscape pages, open it
    at :data:`PRINT_WIDTH_INDEX` pixels), ``"pages"`` the variant pages (portrait, :data:`PRINT_WIDTH`)."""
    folder = Path(folder)
    files = {p.name: p.read_text(encoding="utf-8") for p in folder.glob("*.html")}
    pages = sorted(n for n in files if n != "index.html")
    doc = combined_html(files, pages, "print layout").replace("@media print", "@media all")
    body = doc.split("<body>", 1)[1]
    index, rest = body.split('<section class="variant"', 1) if pages else (body, "</body></html>")
    head = doc.split("<body>", 1)[0] + "<body>"
    return head + (index + "</body></html>" if part == "index" else '<section class="variant"' + rest)


def check_print(folder: str | Path, chromium: str, screenshots: Path | None = None) -> tuple[list, dict]:
    """The checks on the printed layout of a report folder, at the width of the page's content box (the index
    on landscape pages, the variant pages on portrait ones): (problems as ``print ...: problem``, counts).
    With *screenshots*, ``print-index.png`` and ``print-pages.png`` go there."""
    problems, counts = [], {"math": 0, "figures": 0, "tables": 0}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        (work / "print").mkdir()
        for part, width in (("index", PRINT_WIDTH_INDEX), ("pages", PRINT_WIDTH)):
            page = work / "print" / f"print-{part}.html"
            page.write_text(print_layout(folder, part), encoding="utf-8")
            shot = Path(screenshots) / f"print-{part}.png" if screenshots else None
            result = check_page(chromium, page, width, 1100, work, shot, full=True)
            problems += [f"print {part} @ {width} px: {p}" for p in result["problems"]]
            for key in counts:
                counts[key] += result[key]
    return problems, counts


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", help="a report folder (symride report --out FOLDER)")
    parser.add_argument("--screenshots", metavar="DIR", help="write a PNG of each page at each width here")
    parser.add_argument("--chromium", help="Chromium executable (default: SYMRIDE_CHROMIUM, else chromium on PATH)")
    args = parser.parse_args(argv)
    chromium = find_chromium(args.chromium)
    if chromium is None:
        print("check_report_in_browser: Chromium not found (Debian: apt-get install chromium)", file=sys.stderr)
        return 2
    problems, counts = check_report(args.folder, chromium, args.screenshots)
    problems += check_print(args.folder, chromium, args.screenshots)[0]
    for p in problems:
        print(p)
    print(
        f"{counts.get('pages', 0)} pages, {counts.get('math', 0)} equations, {counts.get('figures', 0)} figures, "
        f"{counts.get('tables', 0)} tables at {len(VIEWPORTS)} widths: "
        f"{'OK' if not problems else f'{len(problems)} problem(s)'}"
    )
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
