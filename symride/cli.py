"""The ``symride`` command line (its contract: docs/cli.md).

Every command prints JSON with ``--json`` and readable text otherwise.
Errors go to stderr as ``symride: error: ...`` with exit status 2 for
invalid input (unknown model or parameter, bad values, malformed files) and
1 for a numerical failure.  Nothing is written to stdout on error.

Each command imports the heavy modules it uses in its own body, so ``symride
models`` does not pay for SymPy, python-control, scipy, matplotlib or numba
(docs/design.md, start-up time).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import time
import traceback
from collections.abc import Sequence

import numpy as np

from . import cli_studies as _studies
from ._cli_common import CLIError, _add_json, _add_params, _emit, _parse_options, _parse_sets, _sub
from ._io import excerpt
from ._random import check_seed
from ._version import __version__
from .errors import SymrideError
from .nonlinear.methods import METHODS, SPECTRAL_METHODS
from .registry import bundled_summaries, load

__all__ = ["main", "build_parser", "CLIError", "MAX_FREQS"]

EXIT_INPUT = 2
EXIT_NUMERIC = 1
EXIT_INTERNAL = 3
#: the most frequencies --freqs may ask for
MAX_FREQS = 10_000


def _parse_freqs(text: str) -> np.ndarray:
    """``F1,F2,...`` or ``START:STOP:N`` (N log-spaced points), at most MAX_FREQS, within (0, 10 kHz]."""
    shown = excerpt(text)
    try:
        if ":" in text:
            start, stop, num = text.split(":")
            start, stop, num = float(start), float(stop), int(num)
            if not (0 < start < stop) or num < 2:
                raise ValueError
            if num > MAX_FREQS:
                raise CLIError(f"--freqs asks for {num} frequencies; at most {MAX_FREQS}")
            freqs = np.geomspace(start, stop, num)
        else:
            items = text.split(",")
            if len(items) > MAX_FREQS:
                raise CLIError(f"--freqs lists {len(items)} frequencies; at most {MAX_FREQS}")
            freqs = np.array([float(x) for x in items if x.strip()])
    except ValueError:
        raise CLIError(f"--freqs must be F1,F2,... or START:STOP:N with 0 < START < STOP and N >= 2, "
                       f"got {shown}") from None
    if freqs.size == 0 or not np.all(np.isfinite(freqs)) or np.any(freqs <= 0) or np.any(freqs > 1e4):
        raise CLIError(f"--freqs: frequencies must be finite, > 0 and <= 10000 Hz, got {shown}")
    return freqs


def _numeric(args):
    model = load(args.model)
    return model, model.numeric(args.params, **_parse_sets(args.set))


def _matrix_strings(matrix) -> list[list[str]]:
    return [[str(matrix[i, j]) for j in range(matrix.shape[1])] for i in range(matrix.shape[0])]


# ---------------------------------------------------------------- commands
def cmd_models(args) -> None:
    # read from the files: listing derives nothing
    models = bundled_summaries(("bundled", "reading", "part", "composed") if args.all else ("bundled",))
    if args.json:
        _emit({"models": models})
        return
    width = max(len(m["name"]) for m in models)
    for m in models:
        kind = f"{m['kind']:<9} " if args.all else ""
        print(f"{kind}{m['name']:<{width}}  {m['dof']} DOF  {m['title']}")


def show_data(model) -> dict:
    """The ``show --json`` document of a model."""
    sym = model.symbolic
    return {
        "name": model.name,
        "title": model.title,
        "dof": model.dof,
        "coordinates": [c.name for c in sym.coordinates],
        "inputs": [c.name for c in sym.inputs],
        "parameters": [p.name for p in sym.primary_parameters],
        "derived_parameters": {p.name: str(p.expr) for p in sym.derived_parameters},
        "parameter_sets": list(model.parameter_sets),
        "M": _matrix_strings(sym.M),
        "C": _matrix_strings(sym.C),
        "K": _matrix_strings(sym.K),
        "Cf": _matrix_strings(sym.Cf),
        "Kf": _matrix_strings(sym.Kf),
        "nonlinear": [{"name": link.name, "kind": law.kind, "deflection": str(link.deflection)}
                      for link, law in sym.nonlinear_elements],
        "links": [{"name": l.name, "deflection": str(l.deflection), "laws": [law.kind for law in l.laws]}
                  for l in sym.links],
        "outputs": {o.name: str(o.expr) for o in sym.outputs},
        "source": model.source,
    }


def cmd_show(args) -> None:
    model = load(args.model)
    if args.json and args.latex:
        raise CLIError("choose one of --json and --latex")
    if args.latex:
        sys.stdout.write(model.latex())
        return
    data = show_data(model)
    if args.json:
        _emit(data)
        return
    print(f"{model.name}: {model.title} ({model.dof} DOF)")
    print(f"  coordinates: {', '.join(data['coordinates'])}")
    print(f"  inputs:      {', '.join(data['inputs'])}")
    print(f"  parameters:  {', '.join(data['parameters'])}")
    if data["derived_parameters"]:
        for k, v in data["derived_parameters"].items():
            print(f"  derived:     {k} = {v}")
    print(f"  sets:        {', '.join(data['parameter_sets'])}")
    for link in data["links"]:
        print(f"  link {link['name']}: d = {link['deflection']}  [{', '.join(link['laws'])}]")
    for key in ("M", "C", "K", "Cf", "Kf"):
        print(f"  {key} =")
        for row in data[key]:
            print("    [" + ", ".join(row) + "]")


def cmd_matrices(args) -> None:
    model, num = _numeric(args)
    data = {"model": model.name, "parameter_set": num.set_name, "coordinates": num.coordinates,
            "inputs": num.inputs}
    for key in ("M", "C", "K", "Cf", "Kf"):
        data[key] = getattr(num, key).tolist()
    if args.json:
        _emit(data)
        return
    np.set_printoptions(linewidth=160, precision=5, suppress=False)
    print(f"{model.name} ({num.set_name}); coordinates {', '.join(num.coordinates)}; inputs {', '.join(num.inputs)}")
    for key in ("M", "C", "K", "Cf", "Kf"):
        print(f"{key} =\n{getattr(num, key)}")


def cmd_modes(args) -> None:
    model, num = _numeric(args)
    modes = num.modes()
    if args.json:
        _emit({"model": model.name, "parameter_set": num.set_name, "modes": modes.as_dicts()})
        return
    print(f"{model.name} ({num.set_name}): linear modes" + (" (linear links only)" if num.nonlinear_laws else ""))
    print(f"  {'f (Hz)':>9}  {'zeta (-)':>8}  {'dominant':<10}  kind")
    for m in modes:
        zeta = "-" if m.damping_ratio != m.damping_ratio else f"{m.damping_ratio:.4f}"
        print(f"  {m.frequency_hz:9.4f}  {zeta:>8}  {m.coordinate:<10}  {m.kind}")


def cmd_harmonic(args) -> None:
    model = load(args.model)
    if not (args.amplitude > 0 and math.isfinite(args.amplitude) and args.amplitude <= 1e4):
        raise CLIError(f"--amplitude must be a finite number in (0, 10000], got {args.amplitude}")
    freqs = _parse_freqs(args.freqs)
    from . import harmonic as _harmonic
    r = _harmonic.harmonic_transmissibility(model, args.input, args.output, freqs, args.amplitude, args.params,
                                            params=_parse_sets(args.set), amplitude_kind=args.amplitude_kind,
                                            method=args.method or "auto", control=args.control)
    data = r.as_dict()
    if "ignored_nonlinear" in data:
        laws = ", ".join(f"{x['name']}.{x['kind']}" for x in data["ignored_nonlinear"])
        print(f"symride: note: --method linear ignores the nonlinear laws {laws}", file=sys.stderr)
    if r.peak is not None and r.peak["unbounded"]:
        print(f"symride: warning: {model.name}: {r.peak['warning']}", file=sys.stderr)
    if args.json:
        _emit(data)
        return
    ratio_unit = r.units["transmissibility_unit"]
    print(f"{model.name} ({r.parameter_set}): {args.output} / {args.input}, base {args.amplitude_kind} amplitude "
          f"{args.amplitude:g} {data['amplitude_unit']}, {r.description}")
    head = f"  {'f (Hz)':>10}  {'|T| (' + ratio_unit + ')':>14}"
    if "peak_on" in data:
        head += f"  {'peak on':>9}  {'peak off':>9}"
    if "locked" in data:
        head += "  friction"
    print(head)
    for i, f in enumerate(freqs):
        line = f"  {f:10.4f}  {data['transmissibility'][i]:14.6g}"
        if "peak_on" in data:
            line += f"  {data['peak_on'][i]:9.4g}  {data['peak_off'][i]:9.4g}"
        if "locked" in data:
            line += "  locked" if data["locked"][i] else "  stick-slip" if data["stick_slip"][i] else "  sliding"
            if data["multivalued"][i]:
                others = [b for b in data["branches"] if b["frequency_hz"] == f]
                line += "  JUMP: " + ", ".join(f"{b['transmissibility']:.4g} ({'stable' if b['stable'] else 'unstable'})"
                                               for b in others)
        print(line)
    if data.get("status") not in (None, "ok", "converged"):
        print(f"  status {data['status']}: {data['message']}")
    peak = data.get("peak")
    if peak is not None and peak["refined"]:
        print(f"  peak |T| {peak['value']:.6g} at {peak['frequency_hz']:.6g} Hz: the maximum of the continuous curve "
              f"over {freqs.min():g}-{freqs.max():g} Hz (largest listed {peak['largest_listed']:.6g} at "
              f"{peak['largest_listed_hz']:.6g} Hz)")
        if "upper_branch" in peak:
            print(f"  upper stable branch (a jump; an upward sweep follows it): |T| {peak['upper_branch']['value']:.6g} "
                  f"at {peak['upper_branch']['frequency_hz']:.6g} Hz")
    elif peak is not None:
        print(f"  largest |T| {peak['value']:.6g} at {peak['frequency_hz']:.6g} Hz: a sample of the listed "
              f"frequencies, not refined (its neighbours {peak['bracket_hz'][0]:.6g} and {peak['bracket_hz'][1]:.6g} Hz)")


STANDARDS = ("iso2631-1985",)


def cmd_limits(args) -> None:
    from .criteria import iso2631_1985 as iso85
    if args.standard not in STANDARDS:
        raise CLIError(f"unknown standard {excerpt(args.standard)} (valid: {', '.join(STANDARDS)})")
    data = iso85.limits_table(args.axis, args.hours, args.boundary)
    if args.json:
        _emit({"standard": args.standard, "axis": args.axis, "hours": args.hours, "boundary": args.boundary,
               **data})
        return
    print(f"ISO 2631 (1985) {args.boundary} boundary, {args.axis}, {args.hours:g} h")
    print(f"  {'centre (Hz)':>11}  {'rms (m/s^2)':>11}  {'PSD ((m/s^2)^2/Hz)':>18}")
    for f, a, p in zip(data["center_hz"], data["rms_limit"], data["psd_limit"]):
        print(f"  {f:11g}  {a:11.4g}  {p:18.4g}")


def cmd_excitations(args) -> None:
    from .excitation import library as _library
    items = [src.as_dict() for src in _library.EXCITATIONS.values()]
    if args.json:
        _emit({"excitations": items})
        return
    width = max(len(x["name"]) for x in items)
    for x in items:
        print(f"{x['name']:<{width}}  [{', '.join(x['axes'])}]  {x['description']}")


def cmd_ride(args) -> None:
    from . import ride as _ride
    from . import speed as _speed
    from .criteria import iso2631_1997 as iso97
    from .criteria import table as _criteria
    if args.speed is not None:                   # checked before the model is derived
        _speed.check_speed(args.speed, "--speed")
    speeds = _parse_speeds(args.speeds) if args.speeds is not None else None
    model = load(args.model)
    options = _parse_options(args.option)
    criteria = _parse_criteria(args.criteria)
    if args.speeds is not None:
        if criteria is not None:
            raise CLIError("--criteria takes one ride (--speed), not --speeds (each row holds every criterion)")
        return _ride_over_speed(model, args, options, speeds)
    if args.speed is not None:
        options["speed"] = args.speed
    result = _ride.assess_ride(model, args.excitation, args.params, hours=args.hours, method=args.method,
                               excitation_options=options, seed=args.seed, duration=args.duration, fs=args.fs,
                               criteria=criteria, params=_parse_sets(args.set))
    data = result.as_dict()
    if args.json:
        for warning in result.warnings:
            print(f"symride: warning: {model.name}: {warning}", file=sys.stderr)
        _emit(data)
        return
    print(f"{model.name} ({result.parameter_set}) under {result.excitation}, daily exposure {result.hours:g} h, "
          f"method {result.method}")
    for axis, r in result.axes.items():
        exp = "-" if r.exposure is None else r.exposure.describe()
        seat = "" if r.seat_value is None else f", SEAT {r.seat_value:.3f}"
        print(f"  {axis:<12} {r.output:<12} rms {r.rms:.3f}, {r.weighting} weighted {r.weighted_rms:.3f} {r.rms_unit}"
              f"{seat}; ISO 2631 (1985) FDP: {exp}")
    for axis, r in result.head.items():
        print(f"  head {axis:<7} {r.output:<12} rms {r.rms:.3f}, {r.weighting} weighted {r.weighted_rms:.3f} "
              f"{r.rms_unit} (for comparison: ISO 2631-1 assesses the seat surface)")
    if result.vector_sum is not None:
        lo, hi = iso97.health_caution_zone(result.hours)
        print(f"  health vector sum {result.vector_sum:.3f} m/s^2: {result.health} the caution zone "
              f"({lo:.2f}-{hi:.2f} m/s^2); estimated VDV {result.vdv_estimate:.2f} m/s^1.75")
    for line in _criteria_lines(result):
        print(line)
    untimed = [n for n in criteria or () if "history" in _criteria.CRITERIA[n].needs] if result.method != "simulate" \
        else []
    if untimed:
        print(f"  {', '.join(untimed)}: need a time history (--method simulate)")
    for link, (_, _, rms, unit) in result.relative_displacement.items():
        print(f"  relative displacement {link}: rms {rms:.4g} ({unit.split('^')[0]})")
    for warning in result.warnings:
        print(f"  WARNING: {warning}")
    if result.ignored_nonlinear:
        print(f"  note: LINEAR VIEW of a nonlinear model: ignored {', '.join(result.ignored_nonlinear)} "
              "(use --method eqlin or simulate)")


#: criteria the ride's text output prints on its own lines (axis lines, the health line)
_PRINTED_CRITERIA = ("weighted_rms", "seat", "vector_sum", "health", "vdv_estimate")


def _parse_criteria(text: str | None) -> list[str] | None:
    """``--criteria NAME,NAME,...`` (checked against the criteria table); None when not given."""
    if text is None:
        return None
    from .criteria import table as _criteria
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise CLIError(f"--criteria takes names from the criteria table (symride criteria), got {excerpt(text)}")
    return [c.name for c in _criteria.check_criteria(names, what="--criteria name")]


def _format_value(value, unit: str) -> str:
    if isinstance(value, list):
        return ", ".join(value) or "-"
    if isinstance(value, str):
        return value
    return f"{value:.4g}" + ("" if unit == "-" else f" {unit}")


def _criteria_lines(result) -> list[str]:
    """One line per computed criterion the axis and health lines do not show (None values left out)."""
    from .criteria import table as _criteria
    lines = []
    for name in result.criteria_names:
        c = _criteria.CRITERIA.get(name)
        if c is None or name in _PRINTED_CRITERIA:
            continue
        if c.scope == "ride":
            value = result.criteria.get(name)
            if value is not None:
                lines.append(f"  {name}: {_format_value(value, c.unit_for())}")
            continue
        cells = [f"{a} {_format_value(r.criteria[name], c.unit_for(r.rms_unit))}" for a, r in result.axes.items()
                 if r.criteria.get(name) is not None]
        if cells:
            lines.append(f"  {name}: {'; '.join(cells)}")
    return lines


def cmd_criteria(args) -> None:
    from .criteria import table as _criteria
    items = [c.describe() for c in _criteria.CRITERIA.values()]
    if args.json:
        _emit({"criteria": items})
        return
    width = max(len(x["name"]) for x in items)
    for x in items:
        where = "ride" if x["scope"] == "ride" else ("axes " + ", ".join(x["axes"]) if x["axes"] else "every axis")
        print(f"{x['name']:<{width}}  [{x['unit']}; {where}; needs {' and '.join(x['needs'])}]  {x['title']} "
              f"({x['source']})")


def _parse_speeds(text: str) -> list[float]:
    from . import speed as _speed
    try:
        speeds = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise CLIError(f"--speeds takes comma-separated speeds in m/s, got {excerpt(text)}") from None
    if not speeds:
        raise CLIError("--speeds takes at least one speed (m/s)")
    for v in speeds:
        _speed.check_speed(v, "--speeds: each speed")
    return speeds


def _ride_over_speed(model, args, options, speeds) -> None:
    from . import speed as _speed
    if args.speed is not None:
        raise CLIError("give --speed or --speeds, not both")
    if args.method not in SPECTRAL_METHODS:
        raise CLIError(f"--speeds takes --method {', '.join(SPECTRAL_METHODS)} (integrate one --speed at a time)")
    sweep = _speed.ride_over_speed(model, args.excitation, speeds, args.params,
                                   hours=args.hours, method=args.method, excitation_options=options,
                                   params=_parse_sets(args.set))
    if args.json:
        _emit(sweep.as_dict())
        return
    axes = sweep.axes
    print(f"{model.name} ({sweep.parameter_set}) under {args.excitation} over speed, daily exposure "
          f"{args.hours:g} h; ISO 2631-1:1997 weighted rms (m/s^2, rad/s^2)")
    head = list(sweep.assessments[0].head)
    print("  km/h    " + "".join(f"{a:>13}" for a in axes) + "".join(f"{'head ' + a:>15}" for a in head)
          + "   vector sum  health")
    for v, a in zip(sweep.speeds, sweep.assessments):
        cells = "".join(f"{a.axes[x].weighted_rms:>13.3f}" for x in axes) + \
            "".join(f"{a.head[x].weighted_rms:>15.3f}" for x in head)
        vs = "-" if a.vector_sum is None else f"{a.vector_sum:.3f}"
        print(f"  {v * 3.6:<7.3g} {cells}   {vs:>10}  {a.health or '-'}")


def cmd_report(args) -> None:
    from .report import builder as _report
    from .report import recipe as _report_recipe
    if not 0 <= args.jobs <= _report.MAX_JOBS:
        raise CLIError(f"--jobs must be from 0 (one per CPU) to {_report.MAX_JOBS}, got {args.jobs}")
    recipes = [a for a in args.models if _report_recipe.is_recipe_file(a)]
    if args.recipe:
        recipes.insert(0, args.recipe)
    if len(recipes) > 1:
        raise CLIError(f"one recipe per report, got {len(recipes)}: {', '.join(excerpt(r) for r in recipes)}")
    recipe = _report.load_recipe(recipes[0]) if recipes else _report.ReportRecipe()
    names = [a for a in args.models if a not in recipes]
    _report_recipe.recipe_models(recipe)  # the recipe's models are checked even when the command line replaces them
    if names:                      # models named on the command line replace the recipe's, and its variants
        for name in names:
            load(name)
        recipe = dataclasses.replace(recipe, models=tuple(names), variants=())
    overrides = _parse_sets(args.set)
    models = _report_recipe.recipe_models(recipe)
    for model in models + [load(v.model) for v in recipe.variants]:
        primary = [str(p) for p in model.parameters]
        for name in overrides:
            if name not in primary:
                raise CLIError(f"--set {excerpt(name)}: not a parameter of model {model.name!r} "
                               f"(valid: {', '.join(primary)})")
    if overrides:
        recipe = dataclasses.replace(recipe, overrides={**recipe.overrides, **overrides})
    variants = _report_recipe.plan_variants(recipe, models)   # every name checked before anything is written
    for note in filter(None, (n for v in variants for n in (recipe.ride_section_note(v.model, v.label),
                                                             recipe.ride_set_note(v.model, v.label)))):
        print(f"symride: warning: {note}", file=sys.stderr)
    _report.check_output_folder(args.out)
    jobs = args.jobs or min(os.cpu_count() or 1, len(variants)) or 1
    started = time.perf_counter()
    quiet = args.quiet or args.json
    counts = {"cached": 0, "computed": 0}

    def progress(label, done, count, how):
        counts[how] += 1
        if not quiet:
            print(f"symride: [{done}/{count}] {label} ({how}, {time.perf_counter() - started:.0f} s)",
                  file=sys.stderr, flush=True)

    index = _report.write_report(models, args.out, recipe, progress=progress, cache=not args.no_cache, jobs=jobs,
                                 pdf=args.pdf)
    if args.json:
        _emit({"index": str(index), "models": [m.name for m in models], "variants": [v.label for v in variants],
               "out": str(args.out), "seconds": time.perf_counter() - started, "pages_cached": counts["cached"],
               "pages_computed": counts["computed"]})
        return
    print(f"symride: report for {len(variants)} variant(s) written to {index} ({counts['computed']} computed, "
          f"{counts['cached']} from the cache)")


# ------------------------------------------------------------------ parser
def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``symride`` command."""
    parser = argparse.ArgumentParser(
        prog="symride", description="Ride analysis and design of off-road vehicle operator suspensions.",
        epilog="examples:\n  symride models\n  symride modes cab_seat_bounce --params optimal\n"
               "  symride report\n\nErrors go to stderr with exit status 2 (bad input) or 1 (numerical "
               "failure).\nThe full contract of every command: docs/cli.md.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"symride {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = _sub(sub, "models", "list the bundled models", ["symride models", "symride models --all",
                                                         "symride models --json"])
    p.add_argument("--all", action="store_true",
                   help="also the reading variants, the parts for composition and the composed models")
    _add_json(p)
    p.set_defaults(func=cmd_models)

    p = _sub(sub, "show", "symbolic equations of motion of a model",
             ["symride show cab5", "symride show cab5 --latex", "symride show my_seat.toml --json"])
    p.add_argument("model", help="bundled model name or model file path (.toml)")
    _add_json(p)
    p.add_argument("--latex", action="store_true", help="the equations of motion as LaTeX")
    p.set_defaults(func=cmd_show)

    p = _sub(sub, "matrices", "numeric M, C, K, Cf, Kf for a parameter set",
             ["symride matrices cab5 --params optimal --set K1=9000 --json"])
    p.add_argument("model", help="bundled model name or model file path")
    _add_params(p)
    _add_json(p)
    p.set_defaults(func=cmd_matrices)

    p = _sub(sub, "modes", "natural frequencies and damping ratios",
             ["symride modes cab_seat_bounce --params optimal", "symride modes seat_bounce --json"])
    p.add_argument("model", help="bundled model name or model file path")
    _add_params(p)
    _add_json(p)
    p.set_defaults(func=cmd_modes)

    p = _sub(sub, "harmonic", "transmissibility under harmonic base acceleration",
             ["symride harmonic cab5 --input phi0 --output operator_y --freqs 0.2:10:50 --amplitude 1",
              "symride harmonic seat_bounce --input z0 --output z1 --freqs 0.5:8:20 --amplitude 2 --method eqlin",
              "symride harmonic seat_onoff --input z0 --output z1 --freqs 1.5,3 --amplitude 5 --method simulate "
              "--control scheme2"])
    p.add_argument("model", help="bundled model name or model file path")
    p.add_argument("--input", required=True, help="input name (e.g. z0)")
    p.add_argument("--output", required=True, help="coordinate, link or output name")
    p.add_argument("--freqs", required=True,
                   help=f"F1,F2,... or START:STOP:N (N log-spaced), Hz; at most {MAX_FREQS}")
    p.add_argument("--amplitude", type=float, required=True,
                   help="base acceleration amplitude, m/s^2 (rad/s^2 for a rotational input); with "
                        "--amplitude-kind displacement, a displacement amplitude in m (rad)")
    p.add_argument("--amplitude-kind", choices=["acceleration", "displacement"], default="acceleration",
                   help="what --amplitude measures: constant acceleration (default) or constant displacement "
                        "over frequency")
    p.add_argument("--method", choices=tuple(METHODS),
                   help="linear (linear links only), eqlin (equivalent linearization) or simulate (time "
                        "integration); default auto: simulate under --control, eqlin for a model with nonlinear laws, "
                        "else linear")
    p.add_argument("--control", help="control law of a semi-active damper: passive, skyhook, scheme1, scheme2")
    _add_params(p)
    _add_json(p)
    p.set_defaults(func=cmd_harmonic)

    p = _sub(sub, "limits", "ISO 2631 (1985) boundaries at one-third-octave centres",
             ["symride limits --axis vertical --hours 4 --json"])
    p.add_argument("--standard", default="iso2631-1985", help=f"one of {', '.join(STANDARDS)}")
    p.add_argument("--axis", default="vertical", help="vertical or horizontal")
    p.add_argument("--hours", type=float, default=8.0, help="exposure duration, h (1 min to 24 h)")
    p.add_argument("--boundary", default="fdp", help="fdp, exposure (2 x FDP) or comfort (FDP / 3.15)")
    _add_json(p)
    p.set_defaults(func=cmd_limits)

    p = _sub(sub, "excitations", "list the bundled excitations", ["symride excitations --json"])
    _add_json(p)
    p.set_defaults(func=cmd_excitations)

    p = _sub(sub, "ride", "ride assessment of a model under an excitation",
             ["symride ride cab_seat_bounce --excitation silsoe_approx --params optimal",
              "symride ride seat_bounce --excitation examples/my_floor.psd --hours 4 --json",
              "symride ride seat_bounce --excitation silsoe_approx --method simulate --duration 120 --seed 3"])
    p.add_argument("model", help="bundled model name or model file path")
    p.add_argument("--excitation", required=True, help="excitation name (symride excitations) or PSD file")
    p.add_argument("--hours", type=float, default=8.0, help="daily exposure for the health evaluation, h")
    p.add_argument("--speed", type=float, help="speed for road and terrain excitations (iso8608_*, "
                   "terrain_iso8608_*), m/s, 0.1 to 30 (0.36 to 108 km/h)")
    p.add_argument("--speeds", metavar="V1,V2,...",
                   help="assess at each of these speeds (m/s) of a speed-dependent excitation, one row each")
    p.add_argument("--option", action="append", metavar="KEY=VALUE",
                   help="an excitation option (symride excitations lists them), e.g. coherence=none, "
                        "wheelbase=2.4 (repeatable)")
    p.add_argument("--method", default="auto",
                   help="auto (default: eqlin for a model with nonlinear laws, else linear), linear, eqlin "
                        "(Gaussian linearization) or simulate (time integration)")
    p.add_argument("--duration", type=float, default=300.0, help="simulated time for --method simulate, s "
                   "(10 to 3600; default 300)")
    p.add_argument("--fs", type=float, help="output sampling rate for --method simulate, Hz (8 to 2048; "
                   "default 64); the integration step is chosen from the model")
    p.add_argument("--seed", type=int, default=1, help="seed of the random phases for --method simulate "
                   "(default 1)")
    p.add_argument("--criteria", metavar="NAME,NAME,...", help="the criteria to compute (symride criteria lists "
                   "them; default: every one; mtvv, vdv_history, crest_factor need --method simulate)")
    _add_params(p)
    _add_json(p)
    p.set_defaults(func=cmd_ride)

    p = _sub(sub, "criteria", "list the ride criteria (the criteria table)", ["symride criteria --json"])
    _add_json(p)
    p.set_defaults(func=cmd_criteria)

    _studies.add_commands(sub)

    p = _sub(sub, "report", "write the HTML report",
             ["symride report", "symride report cab5 cab_seat_bounce --out reports/output",
              "symride report reports/cab_study.toml", "symride report seat_bounce --set Kz=9000 --no-cache"])
    p.add_argument("models", nargs="*", metavar="RECIPE|MODEL",
                   help="a recipe file and/or models (names or model files; they replace the recipe's models); "
                        "default: the recipe's models, or every bundled model")
    p.add_argument("--out", default="reports/output",
                   help="output folder, replaced whole (default: reports/output)")
    p.add_argument("--recipe", metavar="FILE", help="report recipe (TOML, see reports/README.md)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a parameter in every model and set (repeatable)")
    p.add_argument("--jobs", type=int, default=0, help="worker processes for the pages not cached "
                   "(0, the default: one per CPU; 1: in this process)")
    p.add_argument("--pdf", action="store_true", help="also print the whole report into report.pdf (needs "
                   "Chromium: a page break before each variant)")
    p.add_argument("--no-cache", action="store_true", help="compute every page (the cache is neither read nor "
                   "written)")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    _add_json(p)
    p.set_defaults(func=cmd_report)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    Invalid input (a symride error, an unreadable or unwritable path, an
    unknown keyword) exits with 2 and one ``symride: error:`` line; a
    numerical failure with 1; anything else is a bug in symride and exits
    with 3 after saying so (``SYMRIDE_DEBUG=1`` shows the traceback).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if getattr(args, "seed", None) is not None:      # every command's --seed, checked in one place
            check_seed(args.seed, "--seed")
        args.func(args)
    except BrokenPipeError:            # the reader went away (symride ... | head): not an error
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        return 130
    except np.linalg.LinAlgError as exc:
        print(f"symride: numerical failure: {exc}", file=sys.stderr)
        return EXIT_NUMERIC
    except (SymrideError, ValueError, TypeError, KeyError, LookupError) as exc:
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"symride: error: {message}", file=sys.stderr)
        return EXIT_INPUT
    except OSError as exc:
        where = f" {exc.filename}" if exc.filename else ""
        print(f"symride: error:{where} {exc.strerror or exc}", file=sys.stderr)
        return EXIT_INPUT
    except Exception as exc:  # a bug: say so plainly instead of a traceback
        if os.environ.get("SYMRIDE_DEBUG"):
            traceback.print_exc()
        print(f"symride: internal error: {type(exc).__name__}: {exc} (please report it; SYMRIDE_DEBUG=1 shows "
              "the traceback)", file=sys.stderr)
        return EXIT_INTERNAL
    return 0
