"""Bounded reading of user files, output files written as meant, CSV cells, atomic multi-file output."""

import csv
import fcntl
import importlib
import io
import os
import socket
import stat
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import symride._io as io_module
from symride._io import (
    PARTIAL_MARKER,
    atomic_folder,
    check_output_file,
    clean_stale_temporaries,
    clip,
    csv_cell,
    csv_text,
    excerpt,
    is_mount_point,
    read_user_file,
    write_text_atomic,
)
from symride.cli import main
from symride.design.sweep import SweepResult, Variant
from symride.errors import OutputFileError, SymrideError
from symride.excitation.datafile import write_psd_file
from symride.excitation.library import get_excitation
from symride.report.builder import write_atomic


class Boom(ValueError):
    pass


def test_reads_utf8_and_drops_a_byte_order_mark(tmp_path):
    path = tmp_path / "a.txt"
    path.write_bytes(b"\xef\xbb\xbfK = 1\n")
    assert read_user_file(path, "file", Boom) == "K = 1\n"


@pytest.mark.parametrize("kind", ["fifo", "folder", "device", "missing"])
def test_refuses_what_is_not_a_regular_file_without_blocking(tmp_path, kind):
    path = {"fifo": tmp_path / "f", "folder": tmp_path, "device": "/dev/zero", "missing": tmp_path / "none"}[kind]
    if kind == "fifo":
        os.mkfifo(path)
    result = []
    worker = threading.Thread(target=lambda: result.append(pytest.raises(Boom, read_user_file, path, "file", Boom)))
    worker.start()
    worker.join(timeout=10)
    assert not worker.is_alive(), "reading blocked"
    assert result and str(path) in str(result[0].value)


@pytest.mark.parametrize("case", ["link-not-followed", "swapped-for-a-fifo", "swapped-for-another-file"])
def test_a_link_or_a_file_swapped_in_while_opening_is_refused(tmp_path, monkeypatch, case):
    path = tmp_path / "entry"
    path.write_text("mine")
    if case == "link-not-followed":
        (tmp_path / "real").write_text("x")
        path.unlink()
        path.symlink_to(tmp_path / "real")
        expected = "a symbolic link"
    else:
        real_open, other = os.open, tmp_path / "other"
        other.write_text("planted")  # made first: its own inode

        def swap(p, flags, *args, **kwargs):  # between the check and the open
            if case == "swapped-for-a-fifo":
                os.unlink(path)
                os.mkfifo(path)
            else:
                os.replace(other, path)
            return real_open(p, flags, *args, **kwargs)

        monkeypatch.setattr(io_module.os, "open", swap)
        expected = "changed while being opened"
    result = []
    worker = threading.Thread(
        target=lambda: result.append(pytest.raises(Boom, read_user_file, path, "file", Boom, follow_symlinks=False)),
        daemon=True,
    )
    worker.start()
    worker.join(timeout=10)
    assert not worker.is_alive(), "reading blocked"
    assert result and expected in str(result[0].value)


def test_refuses_files_over_the_limit_before_reading(tmp_path):
    path = tmp_path / "big"
    path.write_bytes(b"x" * 2000)
    with pytest.raises(Boom, match="too large: 2000 bytes"):
        read_user_file(path, "file", Boom, max_bytes=1000)


def test_refuses_non_utf8(tmp_path):
    path = tmp_path / "latin"
    path.write_bytes(b"caf\xe9")
    with pytest.raises(Boom, match="not UTF-8"):
        read_user_file(path, "file", Boom)


def test_excerpts_are_short():
    assert len(excerpt("x" * 100_000)) < 100 and clip("y" * 100_000).endswith("(100000 characters)")


def test_atomic_folder_swaps_whole_or_not_at_all(tmp_path):
    target = tmp_path / "out"
    with atomic_folder(target) as tmp:
        (tmp / "a").write_text("1")
    assert [p.name for p in target.iterdir()] == ["a"]
    with pytest.raises(RuntimeError):
        with atomic_folder(target) as tmp:
            (tmp / "b").write_text("2")
            raise RuntimeError("interrupted")
    assert [p.name for p in target.iterdir()] == ["a"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    with atomic_folder(target) as tmp:
        (tmp / "c").write_text("3")
    assert [p.name for p in target.iterdir()] == ["c"] and sorted(p.name for p in tmp_path.iterdir()) == ["out"]


# ------------------------------------------------------------------------------------------------------------
# issue 22: output files written the way a user means them, never renamed over a special file or a link


def _leftovers(folder):
    """Temporary files a write left in *folder*."""
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def _reader(path):
    """A reader of the FIFO *path* (opened without waiting for a writer): its descriptor."""
    return os.open(path, os.O_RDONLY | os.O_NONBLOCK)


def _device(path, kind):
    """A device node standing in for /dev/zero (character) or an unused loop device (block): made in tmp."""
    mode, dev = {"char": (stat.S_IFCHR, os.makedev(1, 5)), "block": (stat.S_IFBLK, os.makedev(7, 250))}[kind]
    try:
        os.mknod(path, mode | 0o600, dev)
    except PermissionError:
        pytest.skip("making a device node needs root")


def test_new_and_regular_files_are_replaced_whole_keeping_their_mode(tmp_path):
    new = tmp_path / "sub" / "new.csv"
    write_text_atomic(new, "a,b\n")
    assert new.read_text() == "a,b\n" and stat.S_IMODE(new.stat().st_mode) == 0o644
    old = tmp_path / "old.csv"
    old.write_text("previous")
    os.chmod(old, 0o600)
    inode = old.stat().st_ino
    write_text_atomic(old, b"\x00bytes")
    assert old.read_bytes() == b"\x00bytes" and stat.S_IMODE(old.stat().st_mode) == 0o600
    assert old.stat().st_ino != inode  # renamed into place, not written in place
    assert _leftovers(tmp_path) == [] and _leftovers(tmp_path / "sub") == []


@pytest.mark.parametrize(
    "case",
    ["fifo-read", "link-to-fifo-read", "link-to-regular", "relative-link", "dev-null-link", "stdout-link", "dash"],
)
def test_special_outputs_are_written_as_meant_and_stay_what_they_were(tmp_path, case, capfd):
    path, target = tmp_path / "out.csv", tmp_path / "target.csv"
    reader = None
    if case in ("fifo-read", "link-to-fifo-read"):
        fifo = tmp_path / "fifo"
        os.mkfifo(fifo)
        if case == "link-to-fifo-read":
            path.symlink_to(fifo)
        else:
            path = fifo
        reader = _reader(fifo)
    elif case in ("link-to-regular", "relative-link"):
        target.write_text("previous")
        path.symlink_to(target if case == "link-to-regular" else target.name)
    elif case == "dev-null-link":
        path.symlink_to(os.devnull)
    elif case == "stdout-link":
        path.symlink_to("/proc/self/fd/1")  # what /dev/stdout is
    else:
        path = "-"
    before = os.lstat(path).st_mode if path != "-" else None
    assert write_text_atomic(path, "x,y\n1,2\n") == Path(path)
    if reader is not None:
        assert os.read(reader, 1000) == b"x,y\n1,2\n"
        os.close(reader)
    out = capfd.readouterr().out
    assert (out == "x,y\n1,2\n") == (case in ("stdout-link", "dash"))
    if case in ("link-to-regular", "relative-link"):
        assert target.read_text() == "x,y\n1,2\n"
    if before is not None:
        assert os.lstat(path).st_mode == before  # a FIFO stays a FIFO, a link a link
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode) and _leftovers(tmp_path) == []


@pytest.mark.parametrize(
    "case",
    [
        "fifo-no-reader",
        "char-device",
        "block-device",
        "socket",
        "folder",
        "dangling-link",
        "link-to-device",
        "link-to-folder",
        "foreign-link-in-sticky-folder",
        "empty-name",
        "dot",
    ],
)
def test_refused_outputs_are_left_as_they_were_with_a_clear_error(tmp_path, monkeypatch, case):
    monkeypatch.chdir(tmp_path)
    path, target = tmp_path / "out.csv", tmp_path / "target"
    sock = None
    if case == "fifo-no-reader":
        os.mkfifo(path)
    elif case in ("char-device", "link-to-device"):
        _device(target if case == "link-to-device" else path, "char")
    elif case == "block-device":
        _device(path, "block")
    elif case == "socket":
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(path))
    elif case == "folder":
        path.mkdir()
    elif case == "link-to-folder":
        target.mkdir()
    elif case == "foreign-link-in-sticky-folder":
        shared = tmp_path / "shared"
        shared.mkdir()
        os.chmod(shared, 0o1777)
        target.write_text("someone else's")
        path = shared / "out.csv"
        path.symlink_to(target)
        os.lchown(path, 54321, 54321)  # planted by another user
    elif case in ("empty-name", "dot"):
        path = "" if case == "empty-name" else "."
    if case in ("dangling-link", "link-to-device", "link-to-folder"):
        path.symlink_to(target)
    before = os.lstat(path) if str(path) not in ("", ".") else None
    expected = {
        "fifo-no-reader": "no process is reading",
        "char-device": "is a device",
        "block-device": "is a device",
        "socket": "is a socket",
        "folder": "is a folder",
        "dangling-link": "symbolic link to nothing",
        "link-to-device": "is a device",
        "link-to-folder": "is a folder",
        "foreign-link-in-sticky-folder": "owned by another user",
        "empty-name": "empty file name",
        "dot": "is a folder",
    }[case]
    result = []
    worker = threading.Thread(
        target=lambda: result.append(pytest.raises(OutputFileError, write_text_atomic, path, "x\n")), daemon=True
    )
    worker.start()
    worker.join(timeout=10)
    assert not worker.is_alive(), "writing blocked"
    assert result and expected in str(result[0].value) and str(path) in str(result[0].value)
    assert isinstance(result[0].value, SymrideError) and isinstance(result[0].value, OSError)
    if case == "fifo-no-reader":
        check_output_file(path)  # a reader may come: only writing can tell
    else:
        with pytest.raises(OutputFileError, match=expected):
            check_output_file(path)  # the same answer before any work
    if before is not None:
        after = os.lstat(path)
        assert (after.st_mode, after.st_ino, after.st_rdev) == (before.st_mode, before.st_ino, before.st_rdev)
    if case == "foreign-link-in-sticky-folder":
        assert target.read_text() == "someone else's"
    assert not (case == "dangling-link" and target.exists())
    assert _leftovers(tmp_path) == []
    if sock is not None:
        sock.close()


@pytest.mark.parametrize("failure", ["rename", "write", "interrupt"])
def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch, failure):
    path = tmp_path / "out.csv"
    path.write_text("previous")

    def fail(*args):
        raise {
            "rename": OSError(28, "No space left on device"),
            "write": OSError(5, "Input/output error"),
            "interrupt": KeyboardInterrupt(),
        }[failure]

    monkeypatch.setattr(io_module.os, "replace", fail) if failure == "rename" else monkeypatch.setattr(
        io_module, "_write_stream", fail
    )
    with pytest.raises(KeyboardInterrupt if failure == "interrupt" else OSError):
        write_text_atomic(path, "new")
    assert path.read_text() == "previous" and _leftovers(tmp_path) == []


@pytest.mark.parametrize("writer", ["psd-file", "sweep-csv", "report-file"])
def test_every_writer_goes_through_the_one_helper(tmp_path, writer):
    """The PSD writer (identify --write), the sweep CSV and a report's files never rename over a link."""
    target, link = tmp_path / "target", tmp_path / "link"
    target.write_text("previous")
    link.symlink_to(target)
    if writer == "psd-file":
        write_psd_file(get_excitation("thesis_fit"), link)
        assert target.read_text().startswith("# symride-psd 1")
    elif writer == "sweep-csv":
        result = SweepResult(
            "m", "nominal", "e", "eqlin", [Variant("base", {})], [{"z.rms": 1.5}], np.array([1.0]), [], [], {}
        )
        result.to_csv(link)
        assert target.read_text() == "label,varies,value,overrides,z.rms\nbase,,,,1.5\n"
    else:
        write_atomic(link, "<html></html>")
        assert target.read_text() == "<html></html>"
    assert link.is_symlink() and _leftovers(tmp_path) == []


# ------------------------------------------------------------------------------------------------ CSV cells


@pytest.mark.parametrize(
    "text",
    [
        "=cmd|' /C calc'!A0",
        "+1+cmd|' /C calc'!A0",
        "-2+3+cmd|' /C calc'!A0",
        "@SUM(1+9)*cmd|' /C calc'!A0",
        "\t=1+1",
        "\r=1+1",
        "\n=1+1",
        '  =HYPERLINK("x")',
        "\u00a0=1+1",
        "\uff1d1+1",
        "-1+2",
        "=",
        "+K1",
        "@",
    ],
    ids=[
        "equals",
        "plus",
        "minus",
        "at",
        "tab",
        "cr",
        "lf",
        "blanks-equals",
        "nbsp-equals",
        "fullwidth-equals",
        "minus-sum",
        "lone-equals",
        "plus-name",
        "lone-at",
    ],
)
def test_a_cell_a_spreadsheet_would_evaluate_is_neutralised(text):
    cell = csv_cell(text)
    assert cell == "'" + text
    rows = list(csv.reader(io.StringIO(csv_text(["h"], [[text]]), newline="")))
    assert rows == [["h"], [cell]]  # the csv module keeps it whole, quotes and line ends


@pytest.mark.parametrize(
    "value, expected",
    [
        ("-1.5e3", "-1.5e3"),
        ("+3", "+3"),
        ("-", "-"),
        (" 2.5", " 2.5"),
        ("K1 = 5000", "K1 = 5000"),
        ("", ""),
        (None, ""),
        (-0.25, "-0.25"),
        (-3, "-3"),
        (True, "True"),
        (float("nan"), "nan"),
        ("a=b", "a=b"),
    ],
    ids=[
        "number-text",
        "plus-number",
        "lone-minus-unit",
        "blank-number",
        "label",
        "empty",
        "none",
        "negative-float",
        "negative-int",
        "bool",
        "nan",
        "equals-inside",
    ],
)
def test_numbers_and_plain_text_stay_as_they_are(value, expected):
    assert csv_cell(value) == expected


@pytest.mark.parametrize(
    "text", ["a\rb", "a\nb", "a\r\nb", 'a"b,c', "a,\r"], ids=["cr", "lf", "crlf", "quote-comma", "comma-cr"]
)
def test_line_breaks_and_separators_inside_a_cell_stay_inside_it(text):
    rows = list(csv.reader(io.StringIO(csv_text(["h", "n"], [[text, 1.5]]), newline="")))
    assert rows == [["h", "n"], [text, "1.5"]]


def test_numpy_numbers_stay_numbers():
    assert [csv_cell(v) for v in (np.float64(-1.0), np.int64(-7), np.float32(0.5))] == ["-1.0", "-7", "0.5"]


def test_the_header_is_neutralised_too():
    assert csv_text(["=evil", "ok"], []) == "'=evil,ok\n"


# ---------------------------------------------------------------------------------- mount points, temporaries


@pytest.mark.parametrize(
    "path, expected", [("/", True), ("/proc", True), ("/no/such/folder", False)], ids=["root", "proc", "missing"]
)
def test_mount_points_are_recognised(path, expected):
    assert is_mount_point(path) is expected


def test_a_folder_not_mounted_is_not_a_mount_point(tmp_path):
    assert not is_mount_point(tmp_path)


_KILL = """
import os, signal, sys
from pathlib import Path
from symride import _io
target, stage = Path(sys.argv[1]), sys.argv[2]
real = os.rename
def rename(a, b):
    real(a, b)
    if (stage == "between-renames" and str(b).endswith(".old")) or (stage == "after-swap" and str(a).endswith(".new")):
        os.kill(os.getpid(), signal.SIGKILL)
os.rename = rename
with _io.atomic_folder(target) as tmp:
    (tmp / "a").write_text("new")
    if stage == "building":
        os.kill(os.getpid(), signal.SIGKILL)
"""


@pytest.mark.parametrize("stage", ["building", "between-renames", "after-swap"])
def test_a_killed_run_is_cleaned_by_the_next_and_the_previous_content_kept(tmp_path, stage):
    target = tmp_path / "out"
    with atomic_folder(target) as tmp:
        (tmp / "a").write_text("previous")
    run = subprocess.run([sys.executable, "-c", _KILL, str(target), stage], capture_output=True)
    assert run.returncode == -9, run.stderr
    assert len(list(tmp_path.iterdir())) > 1  # the killed run left its temporaries
    cleaned = clean_stale_temporaries(target)
    assert {p.suffix for p in cleaned} >= {".lock"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    expected = "new" if stage == "after-swap" else "previous"
    assert (target / "a").read_text() == expected  # killed before the swap: the old content back
    with atomic_folder(target) as tmp:
        (tmp / "b").write_text("next")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"] and sorted(os.listdir(target)) == ["b"]


def test_a_running_swap_is_never_cleaned(tmp_path):
    target = tmp_path / "out"
    with atomic_folder(target) as tmp:
        (tmp / "a").write_text("1")
        assert clean_stale_temporaries(target) == []  # its lock is held: in use
        assert (tmp / PARTIAL_MARKER).is_file() and (tmp / "a").is_file()
    assert sorted(os.listdir(target)) == ["a"]


def _stale(tmp_path, stem, *, header="symride temporary folder\n", marker=True, new="folder"):
    """A killed run's temporaries beside tmp_path/out, or a look-alike of them."""
    (tmp_path / f"{stem}.lock").write_text(header + "pid 1\n")
    new_path = tmp_path / f"{stem}.new"
    if new == "folder":
        new_path.mkdir()
        (new_path / "page.html").write_text("x")
        if marker:
            (new_path / PARTIAL_MARKER).write_text("symride temporary folder\npid 1\n")
    return new_path


@pytest.mark.parametrize(
    "case",
    [
        "no-lock-file",
        "old-style-name",
        "lock-not-symrides",
        "lock-in-use",
        "no-marker-inside",
        "new-is-a-link",
        "new-of-another-user",
        "lock-is-a-link",
        "other-target",
    ],
)
def test_nothing_but_symrides_own_stale_temporaries_is_cleaned(tmp_path, case):
    target = tmp_path / "out"
    target.mkdir()
    stem = ".out." + "ab" * 8
    keep = []
    if case == "no-lock-file":
        new = tmp_path / f"{stem}.new"
        new.mkdir()
        (new / PARTIAL_MARKER).write_text("symride temporary folder\n")
        keep = [new]
    elif case == "old-style-name":
        keep = [tmp_path / ".out.ar9htdlw.new"]
        keep[0].mkdir()
    elif case == "lock-not-symrides":
        keep = [_stale(tmp_path, stem, header="my own notes\n"), tmp_path / f"{stem}.lock"]
    elif case == "lock-in-use":
        keep = [_stale(tmp_path, stem), tmp_path / f"{stem}.lock"]
        held = open(keep[1], "rb")
        fcntl.flock(held, fcntl.LOCK_EX)
    elif case == "no-marker-inside":
        keep = [_stale(tmp_path, stem, marker=False)]
    elif case == "new-is-a-link":
        elsewhere = tmp_path / "elsewhere"
        elsewhere.mkdir()
        (elsewhere / PARTIAL_MARKER).write_text("symride temporary folder\n")
        _stale(tmp_path, stem, new="none").symlink_to(elsewhere)
        keep = [tmp_path / f"{stem}.new", elsewhere / PARTIAL_MARKER]
    elif case == "new-of-another-user":
        new = _stale(tmp_path, stem)
        os.chown(new, 54321, 54321)
        keep = [new]
    elif case == "lock-is-a-link":
        real = tmp_path / "real-lock"
        real.write_text("symride temporary folder\n")
        (tmp_path / f"{stem}.lock").symlink_to(real)
        new = tmp_path / f"{stem}.new"
        new.mkdir()
        (new / PARTIAL_MARKER).write_text("symride temporary folder\n")
        keep = [new, real]
    else:
        keep = [_stale(tmp_path, ".other." + "cd" * 8)]
    clean_stale_temporaries(target)
    assert all(os.path.lexists(p) for p in keep), [p for p in keep if not os.path.lexists(p)]
    assert target.is_dir()
    if case == "lock-in-use":
        held.close()


@pytest.mark.parametrize(
    "command, case",
    [
        ("sweep", "dangling-link"),
        ("sweep", "folder"),
        ("sweep", "device"),
        ("sweep", "empty-name"),
        ("identify", "dangling-link"),
        ("identify", "folder"),
        ("identify", "socket"),
    ],
)
def test_the_commands_refuse_an_output_before_computing(tmp_path, monkeypatch, capsys, command, case):
    def never(*args, **kwargs):
        raise AssertionError("computed before the output was checked")

    monkeypatch.setattr(importlib.import_module("symride.design.sweep"), "sweep", never)
    monkeypatch.setattr(importlib.import_module("symride.identify"), "identify_input", never)
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    if case == "dangling-link":
        out.symlink_to(tmp_path / "nowhere")
    elif case == "folder":
        out.mkdir()
    elif case == "device":
        _device(out, "char")
    elif case == "socket":
        sock = socket.socket(socket.AF_UNIX)
        sock.bind("out")
        sock.close()
    target = "" if case == "empty-name" else str(out)
    argv = (
        ["sweep", "seat_lateral", "--vary", "Ky=5000,6000", "--excitation", "thesis_fit", "--csv", target]
        if command == "sweep"
        else ["identify", "table5.1", "--write", target]
    )
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("symride: error: ") and target in err and "internal error" not in err
    assert os.path.lexists(out) == (case != "empty-name") and sorted(os.listdir(tmp_path)) == (
        [] if case == "empty-name" else ["out"]
    )
