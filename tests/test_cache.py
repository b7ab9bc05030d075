"""The report cache: unchanged pages reused, changed ones recomputed, corrupted entries rebuilt; interrupts."""

import json

import pytest

import symride
from symride.report.builder import ReportOutputError, render_report, write_report
from symride.report.cache import ReportCache, page_key
from symride.report.recipe import ReportRecipe, plan_variants

TINY = ReportRecipe(n_freq=20, sets=("optimal",), excitations=(), analyses=("modes", "transmissibility"),
                    design=False)


def _run(cache, models=("seat_lateral", "seat_longitudinal"), recipe=TINY, **kw):
    log = []
    files = render_report([symride.load(m) for m in models], recipe, cache=cache,
                          progress=lambda label, done, n, how: log.append((label, how)), **kw)
    return files, dict(log)


def test_second_run_comes_from_the_cache_with_identical_files(tmp_path):
    cache = ReportCache(tmp_path)
    first, how1 = _run(cache)
    second, how2 = _run(cache)
    assert set(how1.values()) == {"computed"} and set(how2.values()) == {"cached"}
    assert first == second
    assert first == _run(False)[0]                         # and equal to an uncached run


def test_only_the_changed_variant_is_recomputed(tmp_path):
    cache = ReportCache(tmp_path)
    _run(cache)
    import dataclasses
    recipe = dataclasses.replace(TINY, variants=(), overrides={})
    _, how = _run(cache, recipe=recipe)
    assert set(how.values()) == {"cached"}                 # an equal recipe hits
    changed = dataclasses.replace(TINY, n_freq=21)
    _, how = _run(cache, recipe=changed)
    assert set(how.values()) == {"computed"}               # an analysis setting is part of the key
    lateral = symride.load("seat_lateral").variant(Ky=6000.0)
    key_a = page_key(plan_variants(TINY, [lateral])[0], TINY, "seat_lateral.html")
    key_b = page_key(plan_variants(TINY, [symride.load("seat_lateral")])[0], TINY, "seat_lateral.html")
    assert key_a != key_b                                  # parameter values are part of the key


@pytest.mark.parametrize("damage", ["garbage", "truncated", "wrong-key", "wrong-types"])
def test_a_corrupted_entry_is_rebuilt(tmp_path, damage):
    cache = ReportCache(tmp_path)
    first, _ = _run(cache, models=("seat_lateral",))
    (entry,) = tmp_path.glob("*/*.json")
    text = entry.read_text()
    entry.write_text({"garbage": "\x00not json", "truncated": text[: len(text) // 2],
                      "wrong-key": text.replace('"key": "', '"key": "0', 1),
                      "wrong-types": json.dumps({"format": 1, "key": entry.stem, "result": {"page": 3}})}[damage])
    again, how = _run(cache, models=("seat_lateral",))
    assert how == {"seat_lateral": "computed"} and again == first
    assert cache.get(entry.stem) is not None               # and stored again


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
        write_report([symride.load("seat_longitudinal"), symride.load("seat_lateral")], out, TINY,
                     cache=False, progress=interrupt)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_an_output_folder_that_cannot_be_written_is_refused_before_work(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ReportOutputError, match="exists and is not a folder"):
        write_report([symride.load("seat_lateral")], blocker, TINY)
    with pytest.raises(ReportOutputError, match="cannot write|not a writable folder|exists and is not a folder"):
        write_report([symride.load("seat_lateral")], blocker / "sub", TINY)
