"""The batch report as a user runs it: cold, warm, and after one model's parameter set changed.

Each run is ``symride report RECIPE --out DIR`` as a fresh process on this
machine's cores (worker processes, ``--jobs 0``), with a report cache of
its own (``SYMRIDE_CACHE_DIR``) and the compiled kernels already cached (the
goal is "cold, kernels compiled").  The recipe is the bundled report with
``seat_bounce`` replaced by a copy of its file, so that the third run can
change a value of its ``optimal`` set and only that page is recomputed.
The serial run (``--jobs 1``, no cache) is the peer: the same pages in one
process, as before the cache and the workers existed.  The three reports
must hold the same numbers where nothing changed (``report.json``).

Goals (issue 12): cold < 60 s, warm < 10 s, one set changed < 15 s.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import write_result

import symride


def _run(recipe: Path, out: Path, cache: Path, *extra: str) -> tuple[float, dict]:
    env = dict(os.environ, SYMRIDE_CACHE_DIR=str(cache))
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "symride", "report", str(recipe), "--out", str(out), "--json", *extra],
        env=env,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"symride report failed:\n{proc.stderr}")
    return seconds, json.loads(proc.stdout)


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="bench-report-") as tmp:
        tmp = Path(tmp)
        seat = tmp / "seat_bounce.toml"
        shutil.copy(symride.load("seat_bounce").source, seat)
        models = [str(seat) if n == "seat_bounce" else n for n in symride.bundled_models()]
        recipe = tmp / "bundled.toml"
        recipe.write_text(f'title = "bundled, one model as a file"\nmodels = {json.dumps(models)}\n')
        cache = tmp / "cache"
        # warm the kernels (the goal is cold pages, kernels compiled): one nonlinear page
        subprocess.run(
            [
                sys.executable,
                "-m",
                "symride",
                "report",
                "seat_onoff",
                "seat_bounce",
                "--out",
                str(tmp / "w"),
                "--quiet",
                "--no-cache",
            ],
            check=True,
            capture_output=True,
        )
        serial, _ = _run(recipe, tmp / "serial", cache, "--jobs", "1", "--no-cache")
        cold, d_cold = _run(recipe, tmp / "out", cache)
        first = json.loads((tmp / "out" / "report.json").read_text())
        warm, d_warm = _run(recipe, tmp / "out", cache)
        text = seat.read_text()
        edited = text.replace("Kz = 7167.0,", "Kz = 7500.0,", 1)  # the optimal set's suspension spring
        if edited == text:
            raise SystemExit("the optimal set of seat_bounce.toml no longer reads Kz = 7167.0: update the benchmark")
        seat.write_text(edited)
        changed, d_changed = _run(recipe, tmp / "out", cache)
        last = json.loads((tmp / "out" / "report.json").read_text())
        serial_json = json.loads((tmp / "serial" / "report.json").read_text())
    same = [
        a["sets"] == b["sets"] and a["rides"] == b["rides"] for a, b in zip(first["variants"], serial_json["variants"])
    ]
    unchanged = [
        a["sets"] == b["sets"] and a["rides"] == b["rides"] for a, b in zip(first["variants"], last["variants"])
    ]
    result = {
        "pages": len(first["variants"]),
        "serial_no_cache_s": serial,
        "cold_s": cold,
        "warm_s": warm,
        "one_set_changed_s": changed,
        "cold_speedup_vs_serial": serial / cold,
        "pages_computed": {
            "cold": d_cold["pages_computed"],
            "warm": d_warm["pages_computed"],
            "changed": d_changed["pages_computed"],
        },
        "cold_equals_serial": all(same),
        "pages_unchanged_after_the_edit": sum(unchanged),
        "goals": {"cold_s": 60, "warm_s": 10, "one_set_changed_s": 15},
    }
    path = write_result("report", result)
    print(json.dumps(result, indent=1))
    print(f"written to {path}")


if __name__ == "__main__":
    main()
