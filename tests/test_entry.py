"""The console entry (symride/_entry.py): the process ends with the command's status, its output whole, and
the exit handlers run, without the interpreter's teardown."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

SYMRIDE = [sys.executable, "-m", "symride"]
#: 2000 frequencies of cab5: 88 kB of JSON, more than a pipe holds
BIG = ["harmonic", "cab5", "--input", "z0", "--output", "z2", "--freqs", "0.5:8:2000", "--amplitude", "1", "--json"]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("args", "status", "stderr"),
    [
        (["show", "cab5", "--json"], 0, ""),
        (["show", "nosuch"], 2, "unknown model 'nosuch'"),
        (["--version"], 0, ""),
        (["modes", "cab5", "--params", "nosuch"], 2, "nosuch"),
        (["show"], 2, "usage:"),
    ],
    ids=["ok", "unknown-model", "version", "unknown-set", "usage"],
)
def test_the_process_ends_with_the_commands_status(args, status, stderr):
    proc = subprocess.run(SYMRIDE + args, capture_output=True, text=True, timeout=120)
    assert proc.returncode == status, proc.stderr
    assert stderr in proc.stderr
    if status == 0 and "--json" in args:
        assert json.loads(proc.stdout)["name"] == "cab5"


@pytest.mark.slow
def test_output_larger_than_a_pipe_reaches_a_file_whole(tmp_path):
    out = tmp_path / "h.json"
    with out.open("w") as f:
        proc = subprocess.run(SYMRIDE + BIG, stdout=f, stderr=subprocess.PIPE, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert len(data["frequency_hz"]) == len(data["transmissibility"]) == 2000


@pytest.mark.slow
def test_a_reader_that_goes_away_is_not_an_error():
    """``symride ... | head -c 100``: status 0 and nothing on stderr (no 'Exception ignored' from the flush)."""
    proc = subprocess.Popen(SYMRIDE + BIG, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert len(proc.stdout.read(100)) == 100
    proc.stdout.close()
    status = proc.wait(timeout=120)
    assert status == 0
    assert proc.stderr.read() == b""


def test_exit_handlers_registered_by_the_command_still_run(tmp_path):
    """What the command's imports register with atexit (multiprocessing, logging, temporary folders) runs
    before the process ends; only the teardown is skipped."""
    mark = tmp_path / "ran"
    code = textwrap.dedent(f"""
        import atexit, sys
        from symride._entry import run
        atexit.register(lambda: open({str(mark)!r}, "w").write("yes"))
        sys.argv = ["symride", "models"]
        sys.exit(run())
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "cab5" in proc.stdout
    assert mark.read_text() == "yes"
