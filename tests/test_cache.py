"""The report cache: unchanged pages reused, changed ones recomputed, corrupted entries rebuilt; interrupts."""

import hashlib
import json
import os
import socket
import threading

import pytest

import symride
from symride.report.builder import ReportOutputError, render_report, write_report
from symride.report.cache import CACHE_MARKER, MAX_ENTRY_BYTES, ReportCache, page_key
from symride.report.recipe import ReportRecipe, plan_variants

pytestmark = pytest.mark.slow  # every test renders and re-renders reports

TINY = ReportRecipe(n_freq=20, sets=("optimal",), excitations=(), analyses=("modes", "transmissibility"), design=False)


def _run(cache, models=("seat_lateral", "seat_longitudinal"), recipe=TINY, **kw):
    log = []
    files = render_report(
        [symride.load(m) for m in models],
        recipe,
        cache=cache,
        progress=lambda label, done, n, how: log.append((label, how)),
        **kw,
    )
    return files, dict(log)


def test_second_run_comes_from_the_cache_with_identical_files(tmp_path):
    cache = ReportCache(tmp_path)
    first, how1 = _run(cache)
    second, how2 = _run(cache)
    assert set(how1.values()) == {"computed"} and set(how2.values()) == {"cached"}
    assert first == second
    assert first == _run(False)[0]  # and equal to an uncached run


def test_only_the_changed_variant_is_recomputed(tmp_path):
    cache = ReportCache(tmp_path)
    _run(cache)
    import dataclasses

    recipe = dataclasses.replace(TINY, variants=(), overrides={})
    _, how = _run(cache, recipe=recipe)
    assert set(how.values()) == {"cached"}  # an equal recipe hits
    changed = dataclasses.replace(TINY, n_freq=21)
    _, how = _run(cache, recipe=changed)
    assert set(how.values()) == {"computed"}  # an analysis setting is part of the key
    lateral = symride.load("seat_lateral").variant(Ky=6000.0)
    key_a = page_key(plan_variants(TINY, [lateral])[0], TINY, "seat_lateral.html")
    key_b = page_key(plan_variants(TINY, [symride.load("seat_lateral")])[0], TINY, "seat_lateral.html")
    assert key_a != key_b  # parameter values are part of the key


@pytest.mark.parametrize("damage", ["garbage", "truncated", "wrong-key", "wrong-types"])
def test_a_corrupted_entry_is_rebuilt(tmp_path, damage):
    cache = ReportCache(tmp_path)
    first, _ = _run(cache, models=("seat_lateral",))
    (entry,) = tmp_path.glob("*/*.json")
    text = entry.read_text()
    entry.write_text(
        {
            "garbage": "\x00not json",
            "truncated": text[: len(text) // 2],
            "wrong-key": text.replace('"key": "', '"key": "0', 1),
            "wrong-types": json.dumps({"format": 1, "key": entry.stem, "result": {"page": 3}}),
        }[damage]
    )
    again, how = _run(cache, models=("seat_lateral",))
    assert how == {"seat_lateral": "computed"} and again == first
    assert cache.get(entry.stem) is not None  # and stored again


def test_cache_is_pruned_oldest_first(tmp_path):
    cache = ReportCache(tmp_path)
    _run(cache)
    sizes = sorted(p.stat().st_size for p in tmp_path.glob("*/*.json"))
    cache.prune(max_bytes=sizes[-1])
    assert len(list(tmp_path.glob("*/*.json"))) == 1


def test_parallel_pages_equal_serial_pages(tmp_path):
    serial, _ = _run(False)
    parallel, _ = _run(False, jobs=2)
    assert serial == parallel


def test_jobs_are_bounded():
    with pytest.raises(ValueError, match="jobs must be an integer from 1 to 64"):
        render_report([symride.load("seat_lateral")], TINY, jobs=0)


def test_an_interrupted_run_leaves_the_previous_report_and_no_temporary_files(tmp_path):
    out = tmp_path / "report"
    write_report([symride.load("seat_lateral")], out, TINY, cache=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def interrupt(label, done, count, how):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_report(
            [symride.load("seat_longitudinal"), symride.load("seat_lateral")],
            out,
            TINY,
            cache=False,
            progress=interrupt,
        )
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_an_output_folder_that_cannot_be_written_is_refused_before_work(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ReportOutputError, match="exists and is not a folder"):
        write_report([symride.load("seat_lateral")], blocker, TINY)
    with pytest.raises(ReportOutputError, match="cannot write|not a writable folder|exists and is not a folder"):
        write_report([symride.load("seat_lateral")], blocker / "sub", TINY)


# ------------------------------------------------------------------------------------------------------------
# issue 22: the cache deletes only what it wrote, and a bad entry (a FIFO, a link, nesting, names) is rebuilt


def _entry_files(folder):
    return sorted(p for p in folder.rglob("*.json") if not p.is_symlink())


def _cached(tmp_path, models=("seat_lateral",)):
    """A marked cache of real entries in tmp_path/cache/report, and the first run's files."""
    cache = ReportCache(tmp_path / "cache" / "report")
    files, _ = _run(cache, models=models)
    return cache, files


def _forge(entry, change):
    """Rewrite the entry file *entry* after change(result), with a digest that matches again (a forgery the
    digest alone cannot catch)."""
    data = json.loads(entry.read_text())
    change(data["result"])
    data["digest"] = hashlib.sha256(json.dumps(data["result"], sort_keys=True).encode()).hexdigest()
    entry.write_text(json.dumps(data))


@pytest.mark.parametrize(
    "case",
    [
        "unmarked-user-folder",
        "symlinked-subfolder",
        "foreign-name-in-subfolder",
        "entry-name-user-content",
        "entry-in-another-subfolder",
        "symlinked-entry",
        "marker-is-a-link",
        "cache-folder-is-a-link",
        "marker-other-text",
    ],
)
def test_prune_and_clear_delete_only_what_symride_wrote(tmp_path, case):
    outside = tmp_path / "outside"
    outside.mkdir()
    mine = outside / ("ab" * 32 + ".json")  # a user's file, named like an entry
    mine.write_text('{"format": 2, "key": "' + "ab" * 32 + '"}')
    cache, _ = _cached(tmp_path)
    folder = cache.folder
    (real,) = _entry_files(folder)
    keep = [mine]
    if case == "unmarked-user-folder":  # SYMRIDE_CACHE_DIR at a folder that has a report/
        folder = tmp_path / "home" / "report"
        (folder / "ab").mkdir(parents=True)
        keep += [folder / "ab" / real.name]
        keep[-1].write_text(real.read_text())  # even a copy of a real entry: not in symride's folder
        keep += [real]  # (in another cache, untouched)
        cache = ReportCache(folder)
    elif case == "symlinked-subfolder":
        (folder / "ab").symlink_to(outside)
    elif case == "foreign-name-in-subfolder":
        keep += [real.parent / "notes.json", real.parent / (real.stem.upper() + ".json")]
        for p in keep[1:]:
            p.write_text(real.read_text())
    elif case == "entry-name-user-content":
        keep += [real.parent / (real.stem[:2] + "0" * 62 + ".json")]
        keep[-1].write_text('{"mine": true}')
    elif case == "entry-in-another-subfolder":
        other = "00" if real.parent.name != "00" else "11"
        (folder / other).mkdir()
        keep += [folder / other / real.name]
        keep[-1].write_text(real.read_text())
    elif case == "symlinked-entry":
        (real.parent / mine.name).symlink_to(mine)
        keep += [real.parent / mine.name]
    elif case == "marker-is-a-link":
        marker = folder / CACHE_MARKER
        (outside / "m").write_text(marker.read_text())
        marker.unlink()
        marker.symlink_to(outside / "m")
        keep += [real]
    elif case == "cache-folder-is-a-link":
        cache = ReportCache(tmp_path / "linked")
        cache.folder.symlink_to(folder)
        keep += [real]
    else:
        (folder / CACHE_MARKER).write_text("my notes\n")
        keep += [real]
    for action in (lambda: cache.prune(max_bytes=0), cache.clear):
        action()
        assert all(os.path.lexists(p) for p in keep), [p for p in keep if not os.path.lexists(p)]
    if real not in keep:  # symride's own entry did go
        assert not real.exists()


def test_an_unmarked_folder_of_only_entries_is_adopted_and_one_with_anything_else_is_not_used(tmp_path):
    cache, _ = _cached(tmp_path)
    (cache.folder / CACHE_MARKER).unlink()  # an earlier symride's cache: entries only
    (cache.folder / f".{CACHE_MARKER}.abcdefgh.tmp").write_text("symride")  # and a marker write interrupted
    assert cache.get(_entry_files(cache.folder)[0].stem) is None  # not marked: not read
    _run(cache, models=("seat_longitudinal",))
    assert (cache.folder / CACHE_MARKER).is_file() and len(_entry_files(cache.folder)) == 2
    user = ReportCache(tmp_path / "user")
    user.folder.mkdir()
    (user.folder / "thesis.json").write_text("{}")
    _, how = _run(user, models=("seat_lateral",))
    assert how == {"seat_lateral": "computed"}
    assert sorted(p.name for p in user.folder.rglob("*")) == ["thesis.json"]  # nothing written into it


@pytest.mark.parametrize(
    "case",
    [
        "fifo",
        "link-to-entry",
        "folder",
        "socket",
        "nested-json",
        "oversize",
        "page-with-path",
        "page-named-index",
        "other-page",
        "file-with-path",
        "file-named-index",
        "file-named-marker",
        "file-of-another-page",
        "hidden-file",
        "summary-wrong-type",
        "extra-field",
        "digest-mismatch",
        "huge-integer",
    ],
)
def test_a_bad_entry_is_discarded_and_rebuilt_never_fatal(tmp_path, monkeypatch, case):
    cache, first = _cached(tmp_path)
    (entry,) = _entry_files(cache.folder)
    key = entry.stem
    text = entry.read_text()
    if case in ("fifo", "link-to-entry", "folder", "socket"):
        entry.unlink()
        if case == "fifo":
            os.mkfifo(entry)
        elif case == "link-to-entry":
            (tmp_path / "elsewhere.json").write_text(text)
            entry.symlink_to(tmp_path / "elsewhere.json")
        elif case == "folder":
            entry.mkdir()
        else:
            sock = socket.socket(socket.AF_UNIX)
            cwd = os.getcwd()
            os.chdir(entry.parent)  # a socket's path is at most 108 bytes
            try:
                sock.bind(entry.name)
            finally:
                os.chdir(cwd)
            sock.close()
    elif case == "nested-json":
        entry.write_text('{"format": 2, "key": "' + key + '", "result": ' + "[" * 200_000 + "]" * 200_000 + "}")
    elif case == "oversize":
        monkeypatch.setattr("symride.report.cache.MAX_ENTRY_BYTES", len(text) - 1)
    elif case == "digest-mismatch":
        assert "</h1>" in text
        entry.write_text(text.replace("</h1>", "</h1><script>alert(1)</script>", 1))  # the page's html edited
    elif case == "huge-integer":
        entry.write_text(text.replace('"dof": 1', '"dof": 1' + "0" * 5000, 1))
    else:
        stem = "seat_lateral"
        _forge(
            entry,
            {
                "page-with-path": lambda r: r.update(page="../../x.html"),
                "page-named-index": lambda r: r.update(page="index.html"),
                "other-page": lambda r: r.update(page="seat_longitudinal.html"),
                "file-with-path": lambda r: r["files"].update({f"{stem}-../../../x.csv": "a"}),
                "file-named-index": lambda r: r["files"].update({"index.html": "<p>"}),
                "file-named-marker": lambda r: r["files"].update({".symride-report": ""}),
                "file-of-another-page": lambda r: r["files"].update({"seat_longitudinal-modes.csv": ""}),
                "hidden-file": lambda r: r["files"].update({f".{stem}.csv": ""}),
                "summary-wrong-type": lambda r: r["summary"].update(dof="1"),
                "extra-field": lambda r: r.update(script="x"),
            }[case],
        )
    result = []
    worker = threading.Thread(target=lambda: result.append(cache.get(key, "seat_lateral.html")), daemon=True)
    worker.start()
    worker.join(timeout=10)
    assert not worker.is_alive(), "reading the cache blocked"
    assert result == [None]
    again, how = _run(cache, models=("seat_lateral",))
    assert how == {"seat_lateral": "computed"} and again == first
    monkeypatch.undo()
    if case != "folder":  # rebuilt in place (a folder there cannot be replaced)
        assert cache.get(key, "seat_lateral.html") is not None and entry.is_file() and not entry.is_symlink()
    if case == "link-to-entry":
        assert (tmp_path / "elsewhere.json").read_text() == text  # the link replaced, not followed


def test_a_page_larger_than_the_entry_limit_is_not_stored(tmp_path, monkeypatch):
    monkeypatch.setattr("symride.report.cache.MAX_ENTRY_BYTES", 1000)
    cache = ReportCache(tmp_path)
    _run(cache, models=("seat_lateral",))
    assert _entry_files(tmp_path) == [] and MAX_ENTRY_BYTES == 64 << 20


def test_an_interrupted_writes_temporary_is_pruned_when_stale(tmp_path):
    cache, _ = _cached(tmp_path)
    (entry,) = _entry_files(cache.folder)
    fresh = entry.parent / f".{entry.name}.abcdefgh.tmp"
    stale = entry.parent / f".{entry.name}.zyxwvuts.tmp"
    for p in (fresh, stale):
        p.write_text("{")
    os.utime(stale, (0, 0))
    cache.prune()
    assert fresh.exists() and not stale.exists() and entry.exists()
