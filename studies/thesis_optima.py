"""Our optimum of every bundled problem next to the thesis' (Tables 6.3, 6.4), under the fitted input and another
plausible one, with the variables on their bounds and the objective's flatness; the 5-DOF cab optimum's modes
against sect. 6.4.2.  Writes docs/thesis-optima.md and studies/results/thesis_optima.json.  Run from the
repository root (a few minutes on one core; it prints its run time)::

    python studies/thesis_optima.py [--starts N]

Every number is an evaluation of symride's problem (symride.design.problems): true maxima over frequency,
converged integrals, the Gaussian linearization's variances off the grid, so nothing here depends on a
frequency grid.  "Flatness" is the change of the objective when one variable alone moves from our optimum to
the thesis' value (the others held at ours): a change of a few per cent means the data cannot tell the two
apart.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import math
import time
from pathlib import Path

import numpy as np

import symride
from symride._io import write_text_atomic
from symride.design import bundled_problems, load_problem, optimize
from symride.design.problems import ProblemEvaluator
from symride.excitation.library import excitation_spectrum, get_excitation
from symride.nonlinear.gaussian import gaussian_linearized_model

ROOT = Path(__file__).resolve().parents[1]
#: the input the problems are posed under, and the other plausible one every optimum is re-found under
INPUTS = ("thesis_fit", "silsoe_approx")
#: sect. 6.4.2: natural frequencies (Hz) and damping ratios of the optimum 5-DOF cab
CAB_MODES = {
    "bounce": (1.1, 0.78),
    "pitch": (0.45, 0.19),
    "roll": (0.4, 0.30),
    "lateral": (1.01, 0.83),
    "longitudinal": (1.32, 0.45),
}
CAB_COORDS = {"z2": "bounce", "theta2": "pitch", "phi2": "roll", "y2": "lateral", "x2": "longitudinal"}
#: a variable whose move to the thesis' value changes the objective by less than this is "flat"
FLAT = 0.02


def _flatness(problem, result) -> dict:
    """Per variable: the objective (and feasibility) with that variable alone moved to the thesis' value."""
    equal = {k: result.values[k] for k, v in problem.equal.items() if isinstance(v, dict)}
    ev = ProblemEvaluator(problem, equal)
    out = {}
    for k, tv in problem.thesis_optimum.items():
        if k not in result.optimum:
            continue
        e = ev({**result.optimum, k: tv})
        out[k] = {
            "thesis_value": tv,
            "objective": e.objective,
            "feasible": e.feasible,
            "change": e.objective / result.objective - 1 if result.objective else math.nan,
        }
    return out


def _solve(name, excitation, starts, solved):
    """*name* under *excitation* (its dependencies under the same input, solved once per input)."""
    p = load_problem(name)
    if excitation != p.excitation:
        p = dataclasses.replace(p, excitation=excitation)
    key = (name, excitation)
    if key not in solved:
        deps = {
            d: solved[(Path(d).stem if "/" in d else d, excitation)][1]
            for d in p.depends_on
            if (Path(d).stem if "/" in d else d, excitation) in solved
        }
        solved[key] = (p, optimize(p, starts=starts, seed=1, solved=deps))
    return solved[key]


def _order(names):
    """Problems after the problems they depend on."""
    done, out = set(), []
    while len(out) < len(names):
        for n in names:
            deps = {Path(d).stem if "/" in d else d for d in load_problem(n).depends_on}
            if n not in done and deps <= done:
                done.add(n)
                out.append(n)
    return out


def _lateral_modes(values: dict, excitation: str) -> tuple:
    """The lateral seat's Gaussian-linearized isolator (c_eq, stop k_eq) and mode under *excitation*."""
    num = symride.load("seat_lateral").numeric("optimal", **values)
    f = np.geomspace(0.1, 20.0, 240)
    lin, g = gaussian_linearized_model(num, get_excitation(excitation), f, spectrum=excitation_spectrum(excitation))
    mode = min(lin.modes(), key=lambda m: m.frequency_hz)
    return float(g.c_eq[0][0]), float(g.k_eq[0][0]), mode.frequency_hz, mode.damping_ratio


def _explanations(results) -> list[str]:
    """Sect. 6.4.1's lateral Opt. 2 and the longitudinal optimum against ours, and the bounce-pitch chain."""
    lines = ["## Why the lateral and longitudinal optima differ from Table 6.3", ""]
    p = load_problem("lateral_seat_2")
    ev = ProblemEvaluator(p)
    thesis = dict(p.thesis_optimum)
    heavy = {"Fy": p.variables["Fy"][1], "Cy": p.variables["Cy"][1], "Ky": thesis["Ky"]}
    ksy = symride.load("seat_lateral").values("optimal")["Ksy"]
    for label, x in (("Table 6.3's Opt. 2", thesis), ("the largest friction and damping at the same Ky", heavy)):
        e = ev(x)
        c, k, fn, z = _lateral_modes(x, p.excitation)
        lines.append(
            f"- {label} ({', '.join(f'{n} = {v:g}' for n, v in x.items())}): peak lateral PSD "
            f"{e.objective:.4g} at {e.objective_frequency:.3g} Hz; linearized damper {c:.4g} N s/m, "
            f"stops {k:.4g} N/m (Ksy = {ksy:g} N/m, not given by the thesis), mode {fn:.3g} Hz, "
            f"damping ratio {z:.2g}."
        )
    lines += [
        "",
        "Under the fitted input the thesis' lightly damped Opt. 2 isolator travels into its stops: "
        "their equivalent stiffness moves the isolator's mode up to the floor's lateral peak near 1 Hz, "
        "and the peak PSD the objective minimises rises; heavy friction and damping keep it off the "
        "stops. Sect. 6.4.1 (3)'s 'low values for Coulomb damping' need an input (or stops) under which "
        "the seat does not reach them: the result depends on the assumed stop stiffness and on the "
        "input's lateral level, neither of which the thesis gives.",
        "",
    ]
    lo = results["longitudinal_seat"]
    for exc, r in lo.items():
        active = [c["label"] for c in r["constraints"] if abs(c["g"]) < 1e-3]
        lines.append(
            f"- longitudinal under {exc}: Kx = {r['optimum']['Kx']:.5g} N/m "
            f"({r['active_bounds'].get('Kx', 'inside its bounds')}), active constraints: "
            f"{', '.join(active) or 'none'}, {'feasible' if r['feasible'] else 'infeasible'}."
        )
    lines += [
        "",
        "With the travel bounded at every frequency the longitudinal stiffness is set by the travel "
        "PSD constraint where it is active (the former rms-travel bound let Kx fall to its 5 kN/m bound); "
        "its value moves with the input.",
        "",
    ]
    pb = results["pitch_bounce_isolator"]
    lines += ["## The bounce-pitch chain", ""]
    for exc, r in pb.items():
        roll = results["roll_isolator"][exc]
        lines.append(
            f"- under {exc}: Ke = {r['values']['Ke']:.5g} N/m from the roll optimum "
            f"({'feasible' if roll['feasible'] else 'infeasible: the least violating point'}); the "
            f"bounce-pitch optimum is {'feasible' if r['feasible'] else 'infeasible'}."
        )
    lines += [
        "",
        "The roll optimum is no longer a grid artefact (C_phi is not driven to its lower bound: the roll "
        "mode's peak is refined, and a design on a near-undamped mode is flagged); where it is infeasible "
        "the Ke it passes on is the least violating point's, and the chain inherits that.",
        "",
    ]
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=3)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    solved: dict = {}
    results: dict = {}
    sections = []
    for name in _order(bundled_problems()):
        per_input = {}
        for exc in INPUTS:
            p, r = _solve(name, exc, args.starts, solved)
            per_input[exc] = (p, r, _flatness(p, r) if exc == INPUTS[0] else {})
        results[name] = {exc: {**r.as_dict(), "flatness": fl} for exc, (p, r, fl) in per_input.items()}
        sections.append((name, per_input))
    seconds = time.perf_counter() - t0
    lines = [
        "# Our optima against the thesis' (Tables 6.3, 6.4)",
        "",
        f"Generated by `studies/thesis_optima.py` ({datetime.date.today().isoformat()}, symride "
        f"{symride.__version__}, {args.starts} seeded starts per problem and input, Hooke-Jeeves with each "
        f"problem's penalty, {seconds:.0f} s); do not edit by hand. The problems are those of sect. 6.2 as "
        "bundled ([optimisation.md](optimisation.md)): the relative-displacement PSD bounded at every "
        "frequency by the stroke rule stated in each problem's notes, the cab's caps on its own outputs, the "
        "thesis' fixed penalty (eq. 6.25). Every maximum over frequency is the maximum of the continuous "
        "curve and every integral a converged quadrature, so no number here moves with the frequency grid.",
        "",
        f"Each problem is solved under `{INPUTS[0]}` (the fitted input it is posed under) and again under "
        f"`{INPUTS[1]}`. `low`/`high`: the variable sits on that bound. Flatness: the objective's change "
        "when that variable alone moves from our optimum to the thesis' value (the others held at ours); "
        f"below {FLAT:.0%} the objective cannot tell the two values apart.",
        "",
    ]
    survives = []
    for name, per_input in sections:
        p, r, flat = per_input[INPUTS[0]]
        _, r2, _ = per_input[INPUTS[1]]
        t = r.thesis or {}
        lines += [
            f"## {name}: {p.title}",
            "",
            f"{p.thesis}. Objective `{p.objective.kind}`; penalty "
            f"`{r.penalty}`; "
            + (
                f"{r.starts_at_best} of {len(r.starts)} starts reach the best objective."
                if r.feasible
                else f"none of {len(r.starts)} starts is feasible."
            ),
            "",
            f"| variable | ours ({INPUTS[0]}) | ours ({INPUTS[1]}) | thesis | objective with the thesis' value alone |",
            "|---|---:|---:|---:|---:|",
        ]
        for k, v in r.optimum.items():
            tv = t.get("values", {}).get(k)
            fl = flat.get(k)
            fcell = "-" if fl is None else (f"{fl['change']:+.1%}" + ("" if fl["feasible"] else " (infeasible)"))
            lines.append(
                f"| {k} | {v:.5g} {r.active_bounds.get(k, '')} | {r2.optimum[k]:.5g} "
                f"{r2.active_bounds.get(k, '')} | {'-' if tv is None else f'{tv:.5g}'} | {fcell} |"
            )
        for k, v in p.equal.items():
            lines.append(
                f"| {k} (held) | {r.values[k]:.5g} | {r2.values[k]:.5g} | {p.thesis_optimum.get(k, '-')} | - |"
            )
        lines += [
            "",
            f"Objective under {INPUTS[0]}: ours {r.objective:.4g} "
            f"({'feasible' if r.feasible else 'infeasible'}), the thesis' design "
            f"{t.get('objective', float('nan')):.4g} ({'feasible' if t.get('feasible') else 'infeasible'})."
            f" Under {INPUTS[1]}: ours {r2.objective:.4g} ({'feasible' if r2.feasible else 'infeasible'}), "
            f"the thesis' {(r2.thesis or {}).get('objective', float('nan')):.4g} "
            f"({'feasible' if (r2.thesis or {}).get('feasible') else 'infeasible'}).",
            "",
        ]
        for c in r.constraints:
            lines.append(f"- `{c['label']}`: {c['value']:.4g} (g = {c['g']:+.3g})")
        for w in r.warnings:
            lines.append(f"- warning: {w}")
        for w in t.get("warnings", []):
            lines.append(f"- warning (the thesis' design): {w}")
        lines += [
            "",
            f"Seconds: {r.seconds:.1f} under {INPUTS[0]} ({r.evaluations} evaluations), "
            f"{r2.seconds:.1f} under {INPUTS[1]} ({r2.evaluations}).",
            "",
        ]
        agree = [
            k
            for k in r.optimum
            if abs(r.optimum[k] - r2.optimum[k]) <= 0.05 * abs(p.variables[k][1] - p.variables[k][0])
        ]
        firm = [k for k in agree if k in flat and abs(flat[k]["change"]) >= FLAT]
        survives.append((name, r, agree, firm))
        if name == "cab5_roll":
            modes = symride.load("cab5").numeric("optimal", **r.optimum).modes()
            lines += [
                "Modes of our optimum against sect. 6.4.2:",
                "",
                "| mode | ours Hz | thesis Hz | ours zeta | thesis zeta |",
                "|---|---:|---:|---:|---:|",
            ]
            for m in modes:
                label = CAB_COORDS.get(m.coordinate, m.coordinate)
                th = CAB_MODES.get(label, (float("nan"), float("nan")))
                lines.append(f"| {label} | {m.frequency_hz:.3f} | {th[0]:.2f} | {m.damping_ratio:.3f} | {th[1]:.2f} |")
            lines.append("")
    lines += [
        "## What survives",
        "",
        "A variable's optimum value is stated as a finding only where both inputs "
        "put it within 5 % of its range of each other and moving it to the thesis' value changes the "
        f"objective by at least {FLAT:.0%}; everything else depends on the input or is flat.",
        "",
    ]
    for name, r, agree, firm in survives:
        if not r.feasible:
            worst = min(r.constraints, key=lambda c: c["g"])
            lines.append(
                f"- `{name}`: nothing: no design within the bounds is feasible under {INPUTS[0]} (the "
                f"point shown is the least violating; `{worst['label']}` is {worst['value']:.3g}, "
                f"{worst['value'] / worst['max']:.2g} times its bound)."
                if worst.get("max")
                else f"- `{name}`: nothing: no design within the bounds is feasible under {INPUTS[0]}."
            )
            continue
        lines.append(
            f"- `{name}` (feasible): input-independent: {', '.join(agree) or 'none'}; of those, "
            f"not flat: {', '.join(f'{k} = {r.optimum[k]:.4g}' for k in firm) or 'none'}."
        )
    lines.append("")
    lines += _explanations(results)
    write_text_atomic(ROOT / "docs" / "thesis-optima.md", "\n".join(lines))
    (ROOT / "studies" / "results").mkdir(exist_ok=True)
    write_text_atomic(
        ROOT / "studies" / "results" / "thesis_optima.json",
        json.dumps({"seconds": seconds, "inputs": INPUTS, "results": results}, indent=1),
    )
    print(f"thesis_optima: {len(sections)} problems x {len(INPUTS)} inputs in {seconds:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
