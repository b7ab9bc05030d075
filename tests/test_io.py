"""Bounded reading of user files and atomic multi-file output."""

import os
import threading

import pytest

from symride._io import atomic_folder, clip, excerpt, read_user_file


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
