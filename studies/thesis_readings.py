"""Evidence for the readings of the rotational isolators: fit each candidate reading to what the thesis
states about it and compare.

Each reading (the bundled model or a reading variant of ``symride.reading_models()``) replaces the
base model in the rows of Table 5.2 and of the text statements that concern it; the floor spectrum of
the axes those rows excite is fitted to them (``symride.identify``), and the reading is scored by
the fraction of Table 5.2's trends it reproduces, the median error of the values and the resonances
the text states.  Run from the repository root::

    python studies/thesis_readings.py [roll|pitch] [--out FILE.json]

Roll takes about 10 s per reading, pitch about 2 min.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import symride
from symride import identify as I

STATEMENTS = I.TABLE_5_3.parent / "thesis_statements.toml"
CASES = {
    "roll": {
        "base": "seat_roll",
        "readings": ["seat_roll_eq217", "seat_roll", "seat_roll_support_damper"],
        "floor_axes": {"roll"},
        "forms": [I.PeakForm("phi", ((0.5, 2.0), (2.0, 4.5)))],
        "starts": 12,
    },
    "pitch": {
        "base": "seat_pitch",
        "readings": ["seat_pitch", "seat_pitch_eq213", "seat_pitch_eq215"],
        "floor_axes": {"vertical", "pitch"},
        "forms": [I.PeakForm("z", ((0.8, 1.8), (1.8, 4.0))), I.PeakForm("theta", ((0.3, 1.5), (1.5, 3.5)))],
        "starts": 3,
    },
}


def rows_for(case: dict, reading: str) -> list:
    data = I.read_study(I.TABLE_5_2) + I.read_study(STATEMENTS)
    out = []
    for d in data:
        if d.model == case["base"]:
            out.append(replace(d, model=reading))
        elif d.model == I.FLOOR and d.axis in case["floor_axes"]:
            out.append(d)
    return out


def evaluate(case_name: str) -> list[dict]:
    case = CASES[case_name]
    results = []
    for reading in case["readings"]:
        t0 = time.perf_counter()
        data = rows_for(case, reading)
        fit = I.identify_input(data, case["forms"], starts=case["starts"])
        stated = [r for r in fit.rows if r["kind"] == "peak_frequency" and r["model"] != I.FLOOR]
        modes = symride.load(reading).numeric("optimal").modes()
        results.append(
            {
                "reading": reading,
                "rows": len(data),
                "status": fit.status,
                "trend_agreement": fit.trend_agreement,
                "trends": f"{sum(t['agrees'] for t in fit.trends())}/{len(fit.trends())}",
                "median_error": fit.fit_error,
                "peak_frequencies": [
                    {"label": r["label"], "stated": r["stated"], "predicted": r["predicted"]} for r in stated
                ],
                "linear_modes_optimal": [
                    {"coordinate": m.coordinate, "hz": m.frequency_hz, "damping_ratio": m.damping_ratio} for m in modes
                ],
                "parameters": fit.parameters,
                "seconds": time.perf_counter() - t0,
                "table": [{k: r[k] for k in ("label", "stated", "predicted")} for r in fit.rows],
            }
        )
        print(
            f"{reading}: trends {results[-1]['trends']}, median error {100 * fit.fit_error:.0f} %, "
            + ", ".join(
                f"{p['label'].split(': ')[-1]} {p['predicted']:.3g} Hz" for p in results[-1]["peak_frequencies"]
            ),
            file=sys.stderr,
        )
    return results


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("case", choices=sorted(CASES))
    p.add_argument("--out", type=Path)
    args = p.parse_args(argv)
    results = evaluate(args.case)
    if args.out:
        args.out.write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
