"""Every code block of the user guide (docs/*.md) runs, in order, as a reader would run it.

Per document, in a fresh folder: a ``toml`` block whose first line is
``# file: NAME`` is written to NAME; ``bash`` blocks run in a shell with the
installed ``symride`` on PATH; ``python`` blocks run in one namespace
(``>>>`` blocks as doctests, their printed output compared).  Blocks in
other languages, and plain blocks, are formats and output shown, not code.
The installation chapter's install commands are the README quick start,
which ``.ci/run`` runs verbatim on a fresh machine; here they are checked to
be those commands and not run again.
"""

import doctest
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import symride
from conftest import script_module
from symride.criteria.table import CRITERIA
from symride.design.optimizers import OPTIMIZERS

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted((ROOT / "docs").glob("*.md"))
_FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def blocks(path: Path) -> list[tuple[str, str]]:
    return [(lang, body) for lang, body in _FENCE.findall(path.read_text(encoding="utf-8"))]


RUNNABLE = [p for p in DOCS if any(lang in ("python", "bash") for lang, _ in blocks(p))]


def quick_start() -> list[str]:
    """The README quick start's commands (``.ci/run`` runs them on a fresh machine)."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    return [b for lang, b in _FENCE.findall(section) if lang == "bash"]


def _run_bash(code: str, cwd: Path) -> None:
    scripts = Path(sys.executable).parent
    env = dict(os.environ, PATH=f"{scripts}{os.pathsep}{os.environ.get('PATH', '')}")
    proc = subprocess.run(
        ["bash", "-euo", "pipefail", "-c", code], cwd=cwd, env=env, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, f"{code}\n--- stderr:\n{proc.stderr}"
    assert "Traceback" not in proc.stderr


def _run_doctest(code: str, namespace: dict, name: str) -> None:
    parser = doctest.DocTestParser()
    test = parser.get_doctest(code, namespace, name, name, 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out = []
    runner.run(test, out=out.append, clear_globs=False)
    namespace.update(test.globs)  # DocTest runs on a copy: what a block defines, the next one sees
    assert runner.failures == 0, "".join(out)


@pytest.fixture
def registries_restored():
    """The extension tables as they were before a page's blocks ran (a page shows how to register an
    optimiser, a law or a criterion; the registration must not reach the other tests)."""
    tables = [OPTIMIZERS, CRITERIA]
    saved = [dict(t) for t in tables]
    yield
    for table, before in zip(tables, saved):
        table.clear()
        table.update(before)


@pytest.mark.slow
@pytest.mark.parametrize("path", RUNNABLE, ids=[p.name for p in RUNNABLE])
def test_every_code_block_runs(path, tmp_path, monkeypatch, registries_restored):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__guide__"}
    ran = 0
    for k, (lang, body) in enumerate(blocks(path)):
        first = body.splitlines()[0] if body.strip() else ""
        if lang == "toml" and first.startswith("# file:"):
            name = first.split(":", 1)[1].strip()
            assert "/" not in name and name.endswith(".toml"), name
            (tmp_path / name).write_text(body, encoding="utf-8")
        elif lang == "bash" and body in quick_start():
            continue  # installs: run by .ci/run, checked below
        elif lang == "bash":
            _run_bash(body, tmp_path)
            ran += 1
        elif lang == "python" and body.lstrip().startswith(">>>"):
            _run_doctest(body, namespace, f"{path.name} block {k + 1}")
            ran += 1
        elif lang == "python":
            exec(compile(body, f"{path.name} block {k + 1}", "exec"), namespace)
            ran += 1
    assert ran > 0


def test_the_guide_covers_what_it_promises():
    names = {p.name for p in DOCS}
    assert {"README.md", "install.md", "tutorial.md", "model-files.md", "cli.md", "api.md", "thesis.md"} <= names
    index = (ROOT / "docs" / "README.md").read_text(encoding="utf-8")
    for name in names - {"README.md"}:
        assert f"({name})" in index, f"docs/README.md does not link {name}"


def test_install_commands_are_the_readme_quick_start():
    install = [b for lang, b in blocks(ROOT / "docs" / "install.md") if lang == "bash" and "pip install" in b]
    assert install and all(b in quick_start() for b in install)


def test_api_reference_is_generated_from_the_current_docstrings():
    api_reference = script_module("api_reference")
    assert (ROOT / "docs" / "api.md").read_text(encoding="utf-8") == api_reference.render(), (
        "docs/api.md is stale: run python tools/api_reference.py"
    )
    text = api_reference.render()
    for name in symride.__all__:
        if not name.startswith("_"):
            assert f"`{name}" in text, name
    for method in ("modes", "response", "output_psd", "state_space"):  # what users call on a numeric model
        assert f"#### `NumericModel.{method}`" in text, method


_NUMBER = re.compile(r"-?\d+(?:\.(\d+))?(?:e[-+]?\d+)?")


def same_up_to_last_digit(committed: str, generated: str) -> list[str]:
    """Where two generated pages differ beyond one unit in the last printed digit of a number.

    The text between numbers must be identical; a number may differ by one unit in its last printed
    digit (a value on a rounding boundary flips with the CPU's floating-point paths: numpy's AVX-512
    and AVX2 sums round differently).  Returns the differences, empty when the pages agree.
    """
    na, nb = list(_NUMBER.finditer(committed)), list(_NUMBER.finditer(generated))
    if len(na) != len(nb) or _NUMBER.sub("#", committed) != _NUMBER.sub("#", generated):
        return ["the text (or the count of numbers) differs"]
    out = []
    for x, y in zip(na, nb):
        if x.group(0) == y.group(0):
            continue
        digits = len(x.group(1) or "")
        mantissa = x.group(0).lower().split("e")
        unit = 10.0 ** (-digits) * (10.0 ** int(mantissa[1]) if len(mantissa) == 2 else 1.0)
        if abs(float(x.group(0)) - float(y.group(0))) > 1.0001 * unit:
            out.append(f"{x.group(0)} -> {y.group(0)}")
    return out


@pytest.mark.parametrize(
    ("committed", "generated", "agree"),
    [
        ("| 0.437 | 1.11 |", "| 0.437 | 1.12 |", True),
        ("| 0.437 | 1.11 |", "| 0.437 | 1.13 |", False),
        ("| 2.5e-03 |", "| 2.6e-03 |", True),
        ("| 2.5e-03 |", "| 2.5e-02 |", False),
        ("a 1.11 b", "c 1.11 b", False),
        ("| 12 |", "| 13 |", True),
        ("| 12 |", "| 12 | 4 |", False),
    ],
    ids=["last-digit", "two-units", "exponent-last-digit", "exponent-moved", "text", "integer", "count"],
)
def test_study_pages_compare_up_to_the_last_printed_digit(committed, generated, agree):
    assert (same_up_to_last_digit(committed, generated) == []) is agree


@pytest.mark.slow
@pytest.mark.parametrize("study", ["chain_study", "biodynamic_study"])
def test_a_study_page_is_generated_from_the_current_code(study):
    page = study.replace("_", "-")
    differences = same_up_to_last_digit(
        (ROOT / "docs" / f"{page}.md").read_text(encoding="utf-8"), script_module(study).study()
    )
    assert not differences, f"docs/{page}.md is stale ({differences[:5]}): run python studies/{study}.py"


# -------------------------------------------------------------------------------------------------------------
# docs/thesis.md: every number in its prose is printed by one of its doctest blocks (which the code-block test
# runs and compares), so none is a figure copied once and left to go stale
# -------------------------------------------------------------------------------------------------------------
#: a number right after one of these is a reference (an equation, table, figure, section), not a result
_REFERENCE = re.compile(
    r"(?:eqs?\.|Tables?|Figs?\.|sect\.|App\.|ch\.|Appendix|Model|class)\s*"
    r"(?:\d+(?:\.\d+)*\s*(?:-|,|and|to)\s*)*$",
    re.I,
)
_PROSE_NUMBER = re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?![\w.]*\w)")
#: numbers of the prose that are not results: counts and constants of the text itself, each with its reason
THESIS_PROSE_CONSTANTS = {
    "1983": "the thesis' year",
    "5": "'5-DOF', the model's name",
    "7": "'the 7 x 8 printed C', the shape of a printed matrix",
    "8": "'the 7 x 8 printed C', the shape of a printed matrix",
    "3": "'significant only up to 3 Hz', a quote",
    "10": "the inventory's reading-noise rule, a change below 10 %",
    "2.6": "the tractor's bounce resonance as the text states it",
    "42": "the thesis' own statement of scheme I's reduction under its measured input (ch. 7)",
    "50": "the thesis' own statement of scheme II's reduction under its measured input (ch. 7)",
}


def _prose(text: str) -> str:
    """*text* without its code blocks and inline code."""
    return re.sub(r"`[^`\n]*`", " ", _FENCE.sub(" ", text))


def _doctest_outputs(path: Path) -> set[str]:
    numbers = set()
    for lang, body in blocks(path):
        if lang == "python" and body.lstrip().startswith(">>>"):
            for example in doctest.DocTestParser().get_examples(body):
                numbers |= set(_PROSE_NUMBER.findall(example.want)) | set(_PROSE_NUMBER.findall(example.source))
    return numbers


def prose_numbers(text: str) -> list[str]:
    """The numbers of *text*'s prose that are not references (eq. 6.2, Table 5.1, Figs. 3.3-3.7, ...)."""
    prose = _prose(text)
    return [m.group(0) for m in _PROSE_NUMBER.finditer(prose) if not _REFERENCE.search(prose[: m.start()][-60:])]


@pytest.mark.parametrize(
    ("text", "numbers"),
    [
        ("the roll mode at 0.519 Hz (Fig. 6.12: 0.55 Hz)", ["0.519", "0.55"]),
        ("eq. 6.25 and Tables 5.1-5.3, Figs. 5.28 and 5.33-5.36", []),
        ("scheme II: 1.01, then 1.20 (and 0.19)", ["1.01", "1.20", "0.19"]),
        ("`4 C1 / (2 sqrt(4 K1 Mc))` is 0.856", ["0.856"]),
        ("```python\nx = 12.5\n```\n", []),
    ],
    ids=["values", "references", "list-of-values", "inline-code", "code-block"],
)
def test_prose_numbers_skip_references_and_code(text, numbers):
    assert prose_numbers(text) == numbers


def test_every_number_in_the_thesis_chapter_is_recomputed():
    """Every number docs/thesis.md states in prose is printed (or typed as the thesis' value) by one of its
    ``>>>`` blocks, which :func:`test_every_code_block_runs` runs and compares."""
    path = ROOT / "docs" / "thesis.md"
    printed = _doctest_outputs(path) | set(THESIS_PROSE_CONSTANTS)
    missing = sorted({n for n in prose_numbers(path.read_text(encoding="utf-8")) if n not in printed})
    assert not missing, f"docs/thesis.md states {missing} in prose with no doctest block printing them"
