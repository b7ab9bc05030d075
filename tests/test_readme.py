"""The README's command-line section, run verbatim with the installed ``symride`` command."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import BUNDLED_REPORT_GROUP

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _commands() -> list[str]:
    section = README.split("## Command line", 1)[1]
    block = re.search(r"```bash\n(.*?)```", section, re.S).group(1)
    out = []
    for line in block.splitlines():
        command = re.split(r"\s#", line, maxsplit=1)[0].strip()
        if command:
            out.append(command)
    return out


COMMANDS = _commands()


def test_the_section_was_found():
    assert len(COMMANDS) >= 10 and all(c.startswith("symride ") for c in COMMANDS)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A folder holding what the commands name (examples/, reports/), as a checkout does."""
    where = tmp_path_factory.mktemp("readme")
    shutil.copytree(ROOT / "examples", where / "examples")
    (where / "reports").mkdir()
    for recipe in (ROOT / "reports").glob("*.toml"):
        shutil.copy(recipe, where / "reports" / recipe.name)
    return where


def _is_report(command: str) -> bool:
    return command.startswith("symride report")


#: a report command runs after the quick start's `symride report` (the session's bundled report, conftest), as
#: the README's reader runs it: with the report cache that run filled
CASES = [
    pytest.param(
        c,
        id=re.sub(r"\W+", "-", c[8:])[:60],
        marks=[pytest.mark.xdist_group(BUNDLED_REPORT_GROUP), pytest.mark.slow] if _is_report(c) else [],
    )
    for c in COMMANDS
]


@pytest.mark.parametrize("command", CASES)
def test_readme_command_runs(command, workdir, request):
    if _is_report(command):
        request.getfixturevalue("bundled_report_cache")  # the quick start's report cache: a user's re-run
    scripts = Path(sys.executable).parent
    if not (scripts / "symride").exists():  # pragma: no cover - not installed with a console script
        pytest.skip(f"no installed symride command beside {sys.executable}")
    env = dict(os.environ, PATH=f"{scripts}{os.pathsep}{os.environ.get('PATH', '')}")
    result = subprocess.run(command, shell=True, cwd=workdir, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"{command}\n{result.stderr}"
    assert "Traceback" not in result.stderr
    assert result.stdout.strip(), f"{command} printed nothing"
