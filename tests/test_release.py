"""Every bundled model's report numbers against the last release's (tests/data/release-0.1.0).

The report is ``symride report`` verbatim (every bundled model and the comparison index, rendered once
per worker and shared with tests/test_browser.py).  Every number in the release's ``report.json`` and
CSV files must be in the current ones; keys and columns may be added, never removed (the output is a
contract).  Numbers are equal to :data:`RTOL`, except what a search finds, compared to the accuracy the
search promises (``symride.analysis.peaks``: the maximum refined to ``XTOL = 1e-4`` of its bracket in
log frequency, a bracket being at most two seed spacings, 0.18 in log frequency on the report's
60-point grid):

* where a maximum sits (:data:`FREQUENCY_RTOL` = 5e-5): each search is within ``1e-4 x 0.18 = 1.8e-5``
  of it, two searches within twice that; on a flat top the value is what is sharp;
* the value of a maximum (:data:`MAXIMUM_RTOL` = 2e-7): a search stopped ``dx`` from the top is
  ``(dx / w)^2`` below it, ``w`` the peak's half-power width in log frequency; around a resonance the
  bracket is a few ``w`` wide (seeded at ``f_d (1 + k zeta)``), so ``(1e-4 x 4)^2 = 1.6e-7`` -- the
  near-undamped peaks of seat_pitch meet it;
* a response below :data:`NOISE_FLOOR` (SI) is rounding noise (an axis the input does not drive): its
  value and where its maximum sits are not compared.

:data:`CORRECTED` lists the numbers the release had wrong, each with why; they must have moved in the
direction the correction says (a maximum found better is larger), by no more than it says.
"""

import csv
import json
import math
import re
from pathlib import Path

import pytest

from conftest import BUNDLED_REPORT_GROUP

RELEASE = Path(__file__).parent / "data" / "release-0.1.0"
RTOL = 1e-9
FREQUENCY_RTOL = 5e-5
MAXIMUM_RTOL = 2e-7
NOISE_FLOOR = 1e-20
#: where a maximum sits, and its value: in report.json ...
_MAXIMUM_FREQUENCY = re.compile(r"(peak_psd/frequency_hz|/peaks\[\d+\]/f|headline/f|upper_branch_f)$")
_MAXIMUM_VALUE = re.compile(r"(peak_psd/value|/peaks\[\d+\]/h|headline/h|upper_branch_h)$")
#: ... and in the CSV files (column names)
_CSV_MAXIMUM_FREQUENCY = {"peak_frequency_hz", "peak_f"}
_CSV_MAXIMUM_VALUE = {"peak"}

#: report.json paths the release had wrong -> (why, the largest relative change the correction makes); each
#: is a maximum, so the corrected value is larger
CORRECTED = {
    re.compile(r"/variants\[\d+\]/sets/nominal/headline/upper_branch_[fh]$"): (
        "the upper branch of a jump: 0.1.0's root scan (25 amplitudes a decade, anchored at each call's smallest "
        "amplitude) missed the branch's last 0.02 Hz before its fold, and a frequency's roots depended on the "
        "other frequencies of the call; converged at 100 a decade on one absolute grid (seat_bounce 10.377 -> "
        "10.40905, seat_longitudinal 6.377 -> 6.41336)",
        0.02,
    )
}

pytestmark = [pytest.mark.xdist_group(BUNDLED_REPORT_GROUP), pytest.mark.slow]  # the session's bundled report


def _leaves(value, path=""):
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _leaves(item, f"{path}/{key}")
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from _leaves(item, f"{path}[{i}]")
    else:
        yield path, value


def _keyed(rows: list[dict], header: list[str]) -> dict:
    """CSV rows keyed by their non-numeric cells (a row's identity: model, set, output, axis ...), in order."""
    out = {}
    for row in rows:
        key = tuple((h, row[h]) for h in header if not _number(row[h]))
        k, n = key, 1
        while k in out:  # rows that differ only in numbers: keep their order
            n += 1
            k = (*key, ("#", n))
        out[k] = row
    return out


def _number(text):
    try:
        return math.isfinite(float(text)) or text.strip().lower() in ("inf", "-inf", "nan")
    except (TypeError, ValueError):
        return False


def _differs(what: str, old, new, rtol: float = RTOL) -> str | None:
    if isinstance(old, bool) or not isinstance(old, (int, float)):
        return None if old == new else f"{what}: {old!r} -> {new!r}"
    if isinstance(new, bool) or not isinstance(new, (int, float)):
        return f"{what}: {old!r} -> {new!r}"
    if old == new or (math.isnan(old) and math.isnan(new)):
        return None
    if math.isfinite(old) and math.isfinite(new) and abs(new - old) <= rtol * max(abs(old), abs(new)):
        return None
    return f"{what}: {old!r} -> {new!r} (rtol {rtol:g})"


def _json_rtol(path: str, old: dict) -> float | None:
    """The tolerance of a report.json number (None: noise, not compared)."""
    if _MAXIMUM_FREQUENCY.search(path) or _MAXIMUM_VALUE.search(path):
        value = old.get(
            re.sub(
                r"(frequency_hz|/f|_f)$", lambda m: {"frequency_hz": "value", "/f": "/h", "_f": "_h"}[m.group(1)], path
            ),
            None,
        )
        value = old.get(path) if value is None else value
        if isinstance(value, (int, float)) and not isinstance(value, bool) and abs(value) < NOISE_FLOOR:
            return None
        return FREQUENCY_RTOL if _MAXIMUM_FREQUENCY.search(path) else MAXIMUM_RTOL
    return RTOL


def test_every_number_of_the_release_report_json_is_unchanged(bundled_report):
    old = dict(_leaves(json.loads((RELEASE / "report.json").read_text(encoding="utf-8"))))
    new = dict(_leaves(json.loads((bundled_report / "report.json").read_text(encoding="utf-8"))))
    missing = sorted(k for k in old if k not in new)
    assert not missing, f"{len(missing)} keys of the release's report.json are gone: {missing[:8]}"
    # the files a report wrote: a set (a new output file may come anywhere in the list), the release's kept
    listed = re.compile(r"^(.*/files)\[\d+\]$")
    files: dict[str, tuple[set, set]] = {}
    for k in list(old):
        if m := listed.match(k):
            files.setdefault(m.group(1), (set(), set()))[0].add(old.pop(k))
    for k in list(new):
        if m := listed.match(k):
            files.setdefault(m.group(1), (set(), set()))[1].add(new.pop(k))
    gone = {where: sorted(a - b) for where, (a, b) in files.items() if a - b}
    assert not gone, f"files the release wrote are no longer written: {gone}"
    corrected = {k: next(c for c in CORRECTED if c.search(k)) for k in old if any(c.search(k) for c in CORRECTED)}
    changed = [
        d
        for k, v in old.items()
        if k != "/symride_version"
        and k not in corrected
        and (rtol := _json_rtol(k, old)) is not None
        and (d := _differs(k, v, new[k], rtol))
    ]
    assert not changed, f"{len(changed)} of {len(old)} numbers changed: {changed[:8]}"
    for key, pattern in corrected.items():
        _why, bound = CORRECTED[pattern]
        if old[key] is None:  # no jump whose upper branch rises above: none now either
            assert new[key] is None, (key, new[key])
        elif key.endswith("_h"):
            assert old[key] <= new[key] <= old[key] * (1 + bound), (key, old[key], new[key])
        else:
            assert new[key] == pytest.approx(old[key], rel=bound), (key, old[key], new[key])


@pytest.mark.parametrize("name", sorted(p.name for p in RELEASE.glob("*.csv")))
def test_every_number_of_the_release_csv_files_is_unchanged(bundled_report, name):
    def read(path):
        with path.open(encoding="utf-8", newline="") as fh:
            reader = csv.DictReader(fh)
            rows = list(reader)
        return list(reader.fieldnames or []), rows

    old_header, old_rows = read(RELEASE / name)
    assert (bundled_report / name).is_file(), f"{name} is no longer written"
    new_header, new_rows = read(bundled_report / name)
    assert set(old_header) <= set(new_header), f"{name}: columns gone: {sorted(set(old_header) - set(new_header))}"
    old, new = _keyed(old_rows, old_header), _keyed(new_rows, old_header)
    assert list(old) == list(new), f"{name}: rows differ: {[k for k in old if k not in new][:3]}"
    changed = []
    for key, row in old.items():
        for column in old_header:
            a, b = row[column], new[key][column]
            if _number(a) and _number(b):
                noise = _number(row.get("peak", "")) and abs(float(row["peak"])) < NOISE_FLOOR
                rtol = (
                    FREQUENCY_RTOL
                    if column in _CSV_MAXIMUM_FREQUENCY
                    else MAXIMUM_RTOL
                    if column in _CSV_MAXIMUM_VALUE
                    else RTOL
                )
                d = (
                    None
                    if noise and rtol != RTOL
                    else _differs(f"{name} {dict(key)} {column}", float(a), float(b), rtol)
                )
            else:
                d = None if a == b else f"{name} {dict(key)} {column}: {a!r} -> {b!r}"
            if d:
                changed.append(d)
    assert not changed, f"{len(changed)} cells changed: {changed[:6]}"
