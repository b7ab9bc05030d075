"""Table 7.1 (the on-off seat's peak acceleration transmissibility) re-run, with every reading of
control scheme II that was tried and the convergence of the cells.

The cells are steady-state peaks of the harmonic response (``Simulator.harmonic``: RK4, 400 samples a
period, stop when the peak and the first harmonic change by less than ``tol`` over three periods) to
base acceleration 4.94 m/s^2 (the amplitude that reproduces the passive column, documented in
``models/seat_onoff.toml``).  ``on``/``off`` is the largest |z1''| while the damper is on/off; the
transmissibility is the larger of the two.  Run from the repository root::

    python studies/table_7_1.py                 # the table at the default settings and refined
    python studies/table_7_1.py --readings      # also every reading of scheme II against the thesis
    python studies/table_7_1.py --json out.json

About a minute (the refined runs, and the readings compile one small law each).
A refined run that reaches ``max_periods`` is reported as not converged: the fixed-step switching
leaves a period-to-period jitter of about 1e-4 in a few cells, above the 1e-5 asked.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))  # the repository's package, not an installed one

import symride  # noqa: E402
from symride._jit import njit  # noqa: E402
from symride.nonlinear.control import register_control_law  # noqa: E402
from symride.nonlinear.simulate import Simulator  # noqa: E402

RATIOS = (0.25, 0.40, 0.50, 0.75, 1.0, 1.4, 1.75, 2.0, 2.5)
AMPLITUDE = 4.94
#: Table 7.1 as printed: (on-cycle, off-cycle) per ratio, None for its "--"; passive has one column
THESIS = {
    "passive": [
        (1.08, None),
        (1.17, None),
        (1.20, None),
        (1.22, None),
        (1.16, None),
        (1.02, None),
        (0.78, None),
        (0.64, None),
        (0.43, None),
    ],
    "scheme1": [
        (1.12, None),
        (1.16, None),
        (1.07, 1.04),
        (1.20, 1.06),
        (1.16, 0.93),
        (0.94, 0.58),
        (0.70, 0.38),
        (0.56, 0.29),
        (0.37, 0.18),
    ],
    "scheme2": [
        (1.04, None),
        (1.01, 1.03),
        (None, 1.20),
        (1.08, 1.62),
        (1.16, 1.14),
        (0.91, 0.59),
        (0.65, 0.37),
        (0.51, 0.30),
        (0.33, 0.19),
    ],
}
DEFAULT = {"samples_per_period": 400, "tol": 1e-3}
REFINED = {"samples_per_period": 1600, "tol": 1e-5, "max_periods": 200}


# ---------------------------------------------------------------- readings of eq. 7.11 (scheme II)
# each law: (v_abs = z1', v_rel = z1' - z0', d = z1 - z0) -> 1 on, 0 off (the off coefficient is
# off_fraction * Cz); "printed" is the bundled ``scheme2``
@njit()
def _reversed(v_abs, v_rel, d):  # pragma: no cover - compiled
    return 1.0 if v_rel * d >= 0.0 else 0.0  # relative velocity read as z0' - z1'


@njit()
def _abs_velocity(v_abs, v_rel, d):  # pragma: no cover - compiled
    return 1.0 if v_abs * d <= 0.0 else 0.0  # the seat's absolute velocity in place of the relative


@njit()
def _abs_velocity_reversed(v_abs, v_rel, d):  # pragma: no cover - compiled
    return 1.0 if v_abs * d >= 0.0 else 0.0


@njit()
def _spring_preload(v_abs, v_rel, d):  # pragma: no cover - compiled
    # the spring force's sign including the weight it carries (static deflection M g / K = 0.1225 m):
    # within the stroke it never changes sign, so the damper is on in one direction of motion only
    return 1.0 if v_rel * (d - 89.5 * 9.81 / 7167.0) <= 0.0 else 0.0


@njit()
def _balance(v_abs, v_rel, d):  # pragma: no cover - compiled
    # on while opposing the spring, but never more than the spring force (continuously modulated:
    # not the thesis' two-position valve, tried as the limit of "damper force opposes spring force")
    if v_rel * d > 0.0:
        return 0.0
    f = 3000.0 * v_rel * v_rel
    s = 7167.0 * abs(d)
    return 1.0 if f <= s else s / f


#: name -> (law, parameter overrides, amplitude kind, what it reads)
READINGS = {
    "printed": (
        "scheme2",
        {},
        "acceleration",
        "eq. 7.8/7.11 as printed: on when (z1' - z0')(z1 - z0) <= 0, C'z = 0.05 Cz (sect. 7.5.1)",
    ),
    "reversed": (_reversed, {}, "acceleration", "relative velocity z0' - z1': on when (z1' - z0')(z1 - z0) >= 0"),
    "abs-velocity": (_abs_velocity, {}, "acceleration", "on when z1' (z1 - z0) <= 0"),
    "abs-velocity-reversed": (_abs_velocity_reversed, {}, "acceleration", "on when z1' (z1 - z0) >= 0"),
    "spring-preload": (_spring_preload, {}, "acceleration", "relative displacement from the unloaded spring"),
    "off-zero": ("scheme2", {"off_fraction": 0.0}, "acceleration", "off state C'z = 0 (sect. 7.2: 'zero damping')"),
    "off-0.2": ("scheme2", {"off_fraction": 0.2}, "acceleration", "off state C'z = 0.2 Cz"),
    "balance": (_balance, {"off_fraction": 0.0}, "acceleration", "on-force clipped at the spring force"),
    "displacement-input": (
        "scheme2",
        {},
        "displacement",
        "constant base displacement 0.0419 m (fitted to the passive column)",
    ),
}
DISPLACEMENT = 0.0419  # m: the constant base displacement that best fits the passive column


def cells(law, *, overrides=None, amplitude_kind="acceleration", **settings) -> list[dict]:
    """Table 7.1's cells of one law: peak, on, off and whether each steady state converged."""
    num = symride.load("seat_onoff").numeric("optimal", **(overrides or {}))
    fn = math.sqrt(num.K[0, 0] / num.M[0, 0]) / (2 * math.pi)
    sim = Simulator(num, law)
    amplitude = DISPLACEMENT if amplitude_kind == "displacement" else AMPLITUDE
    out = []
    for r in RATIOS:
        h = sim.harmonic("z0", amplitude, r * fn, "z1", amplitude_kind=amplitude_kind, **settings)
        out.append(
            {
                "ratio": r,
                "peak": h.peak / h.amplitude,
                "on": h.peak_on,
                "off": h.peak_off,
                "converged": h.converged,
                "periods": h.periods,
            }
        )
    return out


def thesis_peak(law: str) -> list[float]:
    """The larger of each row's printed cells."""
    return [max(x for x in pair if x is not None) for pair in THESIS[law]]


def _fmt(x) -> str:
    return "  -  " if x is None else f"{x:5.3f}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--readings", action="store_true", help="also every reading of scheme II")
    parser.add_argument("--json", type=Path, help="write the numbers to this file")
    args = parser.parse_args(argv)
    result = {"ratios": list(RATIOS), "amplitude": AMPLITUDE, "thesis": THESIS, "laws": {}, "readings": {}}
    print("f/fn      " + " ".join(f"{r:>11.2f}" for r in RATIOS))
    for law in ("passive", "scheme1", "scheme2"):
        default = cells(law, **DEFAULT)
        refined = cells(law, **REFINED)
        change = max(
            abs(a[k] - b[k]) for a, b in zip(default, refined) for k in ("peak", "on", "off") if a[k] is not None
        )
        result["laws"][law] = {"default": default, "refined": refined, "max_change": change}
        print(
            f"{law:9s} "
            + " ".join(f"{_fmt(c['on'])}/{_fmt(c['off']) if law != 'passive' else '  -  '}" for c in default)
        )
        print(f"{'thesis':9s} " + " ".join(f"{_fmt(a)}/{_fmt(b)}" for a, b in THESIS[law]))
        print(
            f"  refined ({REFINED['samples_per_period']} samples a period, tol {REFINED['tol']:g}): "
            f"largest change of a cell {change:.1e}; all converged: "
            f"{all(c['converged'] for c in default + refined)}"
        )
    if args.readings:
        print("\nscheme II readings: peak transmissibility (max of the on and off cells)")
        print(f"{'thesis':22s} " + " ".join(f"{x:5.2f}" for x in thesis_peak("scheme2")))
        for name, (law, overrides, kind, what) in READINGS.items():
            if not isinstance(law, str):
                law = register_control_law(f"table_7_1_{name}", law, what)
            row = cells(law, overrides=overrides, amplitude_kind=kind, **DEFAULT)
            peaks = [c["peak"] for c in row]
            low = max(abs(p - t) for p, t, r in zip(peaks, thesis_peak("scheme2"), RATIOS) if r < 1)
            high = max(abs(p - t) for p, t, r in zip(peaks, thesis_peak("scheme2"), RATIOS) if r >= 1)
            result["readings"][name] = {"what": what, "cells": row, "max_error_below": low, "max_error_above": high}
            print(
                f"{name:22s} "
                + " ".join(f"{p:5.2f}" + ("" if c["converged"] else "!") for p, c in zip(peaks, row))
                + f"   |err| below {low:.2f}, from fn {high:.2f}"
            )
    if args.json:
        args.json.write_text(json.dumps(result, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
