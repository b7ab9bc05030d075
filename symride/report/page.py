"""One page of a report: a variant's analyses, its HTML, its data files and its summary.

:func:`render_variant` computes what the recipe asks for on one
:class:`~symride.report.recipe.ReportVariant` (modes, transmissibility,
ride, nonlinear comparison, design), renders the page, writes every table
of it as CSV and the equations as LaTeX, and returns a
:class:`PageResult` of plain text and JSON-ready numbers, which is what the
report cache stores and what the comparison index reads.  The page only
consumes analysis results and the plots they draw.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import jinja2
import numpy as np
import sympy as sp
from markupsafe import Markup, escape

from .._io import csv_text, json_safe  # csv_text: every CSV cell neutralised (symride._io.csv_cell)
from ..criteria import iso2631_1997 as iso97
from ..criteria.table import CRITERIA
from ..errors import SymrideError
from ..excitation.library import EXCITATIONS, get_excitation
from ..excitation.spectrum import axis_of_input, undriven_inputs
from ..laws import has_switched_law
from ..modelfile.loader import bundled_dir
from ..nonlinear.eqlin import harmonic_linearization, harmonic_maximum
from ..nonlinear.methods import SPECTRAL_METHODS
from ..plotting import figure_svg, with_peak
from ..ride import assess_ride
from ..speed import ride_over_speed
from ..symbolic import printing
from .design import design_context
from .nonlinear import nonlinear_context
from .recipe import ReportRecipe, ReportVariant

__all__ = ["PageResult", "render_variant", "source_label", "csv_text", "ENV", "CSS"]

ENV = jinja2.Environment(
    loader=jinja2.PackageLoader("symride.report", "templates"),
    autoescape=jinja2.select_autoescape(["html"]),
    keep_trailing_newline=True,
)
#: the style sheet every page embeds
CSS = (Path(__file__).parent / "templates" / "style.css").read_text(encoding="utf-8")
#: widths (em of the math font) a display equation may take on screen (a 1280 px desktop page holds about
#: 66) and on the printed A4 page (about 48); wider ones are set smaller there (:func:`math_fit`)
SCREEN_MATH_EM, PRINT_MATH_EM = 60.0, 42.0
#: never set an equation smaller than this fraction of the text's math size
MIN_MATH_FIT = 0.4


def math_fit(markup: str) -> str:
    """The ``style`` of a display equation's box: font scales that make it fit the desktop page and the printed
    page (``--fit-screen``, ``--fit-print``; empty when it fits both as it is).

    Long equations of motion are broken into rows when generated (:func:`symride.symbolic.printing.broken_equation`);
    what cannot be broken (a wide matrix) is scaled, down to :data:`MIN_MATH_FIT`.

    Examples
    --------
    >>> math_fit("<math><mi>x</mi></math>")
    ''
    """
    width = printing.mathml_width(markup)
    scales = {
        name: max(min(1.0, room / width), MIN_MATH_FIT) if width > 0 else 1.0
        for name, room in (("screen", SCREEN_MATH_EM), ("print", PRINT_MATH_EM))
    }
    return "; ".join(f"--fit-{k}: {v:.3f}" for k, v in scales.items() if v < 1.0)


ENV.globals["math_fit"] = math_fit


def breakable(text) -> Markup:
    """*text* escaped, with a line-break opportunity after each ``_`` (long model names wrap in narrow columns)."""
    return escape(str(text)).replace("_", Markup("_<wbr>"))


ENV.filters["breakable"] = breakable


@dataclass(frozen=True)
class PageResult:
    """A rendered variant page.

    Attributes
    ----------
    page : str
        File name of the page (``seat_bounce.html``).
    html : str
    files : dict of str to str
        Data files beside the page: its tables as CSV, its equations as LaTeX.
    summary : dict
        JSON-ready numbers of the comparison index and ``report.json``: modes
        and peak transmissibilities per set, ride results per excitation.
    curves : dict
        Spectra the index overlays: the main transmissibility, the ride PSDs.
    """

    page: str
    html: str
    files: dict = field(default_factory=dict)
    summary: dict = field(default_factory=dict)
    curves: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """Plain data (what the cache stores)."""
        return {
            "page": self.page,
            "html": self.html,
            "files": self.files,
            "summary": self.summary,
            "curves": self.curves,
        }


def _fmt(x: float) -> str:
    return "0" if x == 0 else f"{x:.6g}"


def source_label(source: str) -> str:
    """What a page says a model came from: the bundled file's name, or the user's file name, never a full path."""
    if source.startswith("<"):
        return source
    path = Path(source)
    try:
        if path.resolve().is_relative_to(bundled_dir().resolve()):
            return f"bundled model file {path.name}"
    except OSError:
        pass
    return f"model file {path.name}"


def _pairs(model) -> list[tuple[str, str]]:
    # model files list [input, output] pairs; default: every coordinate to the first input
    listed = model.spec.report.get("transmissibility", [])
    sym = model.symbolic
    return [(out, inp) for inp, out in listed] or [(c.name, sym.inputs[0].name) for c in sym.coordinates]


def _set_results(model, recipe: ReportRecipe) -> list[dict]:
    freqs = np.geomspace(recipe.freq_min, recipe.freq_max, recipe.n_freq)
    pairs = _pairs(model)
    outputs = list(dict.fromkeys(o for o, _ in pairs))
    results = []
    for set_name in recipe.model_sets(model):
        num = model.numeric(set_name)
        entry = {
            "set": set_name,
            "modes": [],
            "peaks": [],
            "plot": None,
            "matrices": {},
            "forced": {},
            "curve": None,
            "headline": None,
        }
        if "modes" in recipe.analyses:
            entry["modes"] = list(num.modes())
            entry["matrices"] = {k: [[_fmt(x) for x in row] for row in getattr(num, k)] for k in ("M", "C", "K")}
            entry["forced"] = {k: [[_fmt(x) for x in row] for row in getattr(num, k)] for k in ("Cf", "Kf")}
        if "transmissibility" in recipe.analyses:
            response = num.response(freqs, outputs)
            for out, inp in pairs:
                entry["peaks"].append(_peak_entry(response, out, inp))
            # the plotted curves: the recipe's grid with every pair's peak in it (the drawn peak is the number)
            shown = num.response(
                np.union1d(freqs, [p["f"] for p in entry["peaks"] if p["f"] > 0 and np.isfinite(p["h"])]), outputs
            )
            fig = shown.plot(pairs)
            fig.suptitle(f"{model.name} ({set_name})")
            entry["plot"] = figure_svg(fig)
            out, inp = pairs[0]
            entry["headline"], curve_f, curve = _headline(
                model, num, pairs[0], freqs, recipe.nonlinear_amplitude, entry["peaks"][0], response
            )
            entry["curve"] = {
                "pair": f"{out} / {inp}",
                "unit": entry["peaks"][0]["unit"],
                "method": entry["headline"]["method"],
                "f": curve_f.tolist(),
                "h": curve.tolist(),
            }
        results.append(entry)
    return results


def _peak_entry(response, out: str, inp: str) -> dict:
    """One pair's peak: the continuous curve's maximum (``f``, ``h``), the largest sample on the recipe's grid
    (``grid_f``, ``grid_h``) and whether a near-undamped mode makes it unbounded (``unbounded``, ``warning``)."""
    peak = response.maximum(out, inp)
    t = response.transmissibility(out, inp)
    i = int(np.argmax(t))
    unit = response.ratio_unit(out, inp)
    return {
        "pair": f"{out} / {inp}",
        "output": out,
        "input": inp,
        "f": float(peak.frequency),
        "h": float(peak.value),
        "unit": "-" if unit == "1" else unit,
        "grid_f": float(response.freqs_hz[i]),
        "grid_h": float(t[i]),
        "unbounded": peak.unbounded,
        "warning": peak.warning,
    }


def _headline(
    model, num, pair: tuple[str, str], freqs: np.ndarray, amplitude: float, linear_peak: dict, response
) -> tuple[dict, np.ndarray, np.ndarray]:
    """The peak of the main pair the comparison index shows, and the curve it overlays ``(peak, f, |H|)``.

    A linear model: the peak of its transmissibility (*linear_peak*, of the linear *response* on the grid; the
    curve is the grid's with the peak in it).  A model with nonlinear laws (friction, orifice, stops, a semi-active damper):
    the peak of its equivalent linearization under harmonic base acceleration of *amplitude* (the linear links
    alone would leave out the damping of the nonlinear ones), refined by solving the linearization again
    between the grid's points (:func:`~symride.nonlinear.eqlin.harmonic_maximum`; the curve gets that point),
    with ``method`` saying so; the linear view, labelled as such, if the linearization fails.  Where the
    amplitude equation has several roots (a jump) and its upper stable branch rises above the curve (the
    solver's root), ``upper_branch_f`` and ``upper_branch_h`` give that branch's maximum (else None).
    """
    out, inp = pair
    linear = with_peak(freqs, response.transmissibility(out, inp), linear_peak["f"], linear_peak["h"])
    if not num.nonlinear_laws:
        return {**linear_peak, "method": "linear"}, *linear
    unit = "rad/s²" if next((c.unit for c in model.symbolic.inputs if c.name == inp), "m") == "rad" else "m/s²"
    try:
        lin = harmonic_linearization(num, inp, amplitude, freqs, [out])
    except SymrideError as exc:
        return {
            **linear_peak,
            "method": f"linear links only (equivalent linearization failed: {exc.problems[0]})",
        }, *linear
    curve = lin.transmissibility(out)
    usable = lin.converged & np.isfinite(curve)
    if not usable.any():
        return {**linear_peak, "method": f"linear links only (equivalent linearization: {lin.message})"}, *linear
    peak = harmonic_maximum(num, lin, out)
    upper = harmonic_maximum(num, lin, out, branch="upper")  # a jump's upper stable branch, if above
    above = upper.value > peak.value * (1 + 1e-9)
    i = int(np.argmax(np.where(usable, curve, -np.inf)))
    method = f"eqlin, {amplitude:g} {unit}" + (" (semi-active damper always on)" if has_switched_law(num) else "")
    if lin.status != "converged":
        method += f" ({lin.message})"
    f, curve = with_peak(freqs, np.where(usable, curve, np.nan), peak.frequency, peak.value)
    return (
        {
            **linear_peak,
            "f": float(peak.frequency),
            "h": float(peak.value),
            "grid_f": float(freqs[i]),
            "grid_h": float(lin.transmissibility(out)[i]),
            "unbounded": peak.unbounded,
            "warning": peak.warning,
            "upper_branch_f": float(upper.frequency) if above else None,
            "upper_branch_h": float(upper.value) if above else None,
            "method": method,
        },
        f,
        curve,
    )


def _rides(model, recipe: ReportRecipe) -> tuple[list, list]:
    rides, not_applicable = [], []
    ride_set = recipe.model_ride_set(model)
    missing = recipe.ride_section_note(model)
    if missing:
        not_applicable.append(missing)
    if "ride" not in recipe.analyses or not model.spec.ride or ride_set is None:
        return rides, not_applicable
    sym = model.symbolic
    inputs = {axis_of_input(c.name) for c in sym.inputs}
    for exc in recipe.excitations:
        axes = set(get_excitation(exc).axes)
        if not axes & inputs:
            not_applicable.append(undriven_inputs(exc, sorted(axes), [c.name for c in sym.inputs]))
            continue
        ride = assess_ride(
            model, exc, ride_set, hours=recipe.hours, method=recipe.ride_method, criteria=recipe.criteria
        )
        rides.append(
            {
                "result": ride,
                "psd_plot": figure_svg(ride.plot()),
                "bands_plot": figure_svg(ride.plot_bands()),
                "zone": iso97.health_caution_zone(recipe.hours),
                "criteria": criteria_rows(ride),
            }
        )
    return rides, not_applicable


def _cell(value) -> str:
    """A criterion's value as the page and the CSV show it (a number to 4 figures, a verdict as text)."""
    if value is None:
        return ""
    if isinstance(value, list):
        return ", ".join(value)
    return value if isinstance(value, str) else f"{value:.4g}"


def criteria_rows(ride) -> list[dict]:
    """The ride's criteria table on the page: one row per criterion and axis (or the ride), with its unit,
    value and source; a criterion that needs a time history says so under the other methods."""
    rows = []
    for name in ride.criteria_names:
        c = CRITERIA.get(name)
        if c is None:
            continue
        if c.scope == "ride":
            where = [("ride", ride.criteria.get(name), c.unit_for())]
        else:
            where = [(a, r.criteria[name], c.unit_for(r.rms_unit)) for a, r in ride.axes.items() if name in r.criteria]
        for place, value, unit in where:
            note = (
                "needs a time history (ride_method simulate)"
                if value is None and "history" in c.needs and ride.method != "simulate"
                else ""
            )
            rows.append(
                {
                    "name": name,
                    "where": place,
                    "value": value,
                    "text": _cell(value),
                    "unit": unit if value is not None else "",
                    "title": c.title,
                    "source": c.source,
                    "note": note,
                }
            )
    return rows


def _speed_rides(model, recipe: ReportRecipe) -> list:
    """One ride-over-speed sweep per speed-dependent excitation that drives the model."""
    ride_set = recipe.model_ride_set(model)
    if "speed" not in recipe.analyses or not recipe.speeds or not model.spec.ride or ride_set is None:
        return []
    inputs = {axis_of_input(c.name) for c in model.symbolic.inputs}
    out = []
    for exc in recipe.excitations:
        source = EXCITATIONS.get(exc)
        if source is None or "speed" not in source.options or not set(source.axes) & inputs:
            continue
        sweep = ride_over_speed(
            model,
            exc,
            list(recipe.speeds),
            ride_set,
            hours=recipe.hours,
            method=recipe.ride_method if recipe.ride_method in SPECTRAL_METHODS else "auto",
        )
        out.append({"result": sweep, "plot": figure_svg(sweep.plot())})
    return out


def _context(variant: ReportVariant, recipe: ReportRecipe, files: dict[str, str]) -> dict:
    model = variant.model
    sym = model.symbolic
    results = _set_results(model, recipe)
    rides, not_applicable = _rides(model, recipe)
    analysed = recipe.model_sets(model)
    sets = [model.parameter_sets[s] for s in analysed]
    sets += [s for name, s in model.parameter_sets.items() if name not in analysed]
    notes = {k: v for k, v in model.notes.items() if k != "thesis_reference"}
    shown = printing.display_map(sym)
    nonlinear = (
        nonlinear_context(model, recipe.nonlinear_amplitude, recipe.model_nonlinear_sets(model))
        if "nonlinear" in recipe.analyses
        else None
    )
    # the thesis' rows and the bundled problems are those of the bundled model, not of a variant or a user's file
    own = not variant.overrides and source_label(model.source).startswith("bundled model file")
    wanted = recipe.design and "design" in recipe.analyses
    design = design_context(model) if wanted and own else None
    return {
        "name": model.name,
        "label": variant.label,
        "overrides": dict(variant.overrides),
        "title": model.title,
        "description": model.description,
        "source": source_label(model.source),
        "thesis": "; ".join(model.notes.get("thesis_reference", [])),
        "coordinates": sym.coordinates,
        "inputs": sym.inputs,
        "parameters": sym.primary_parameters,
        "sets": [
            {
                "name": s.name,
                "vals": {k: _fmt(v) for k, v in s.values.items()},
                "assumed": s.assumed,
                "description": s.description,
                "sources": {k: "; ".join(c) for k, c in s.sources.items()},
            }
            for s in sets
        ],
        "derived": printing.mathml_derived(sym),
        "equations": printing.mathml_equations(sym),
        "matrices": printing.mathml_matrix_form(sym),
        "coordinate_names": ", ".join(c.name for c in sym.coordinates),
        "input_names": ", ".join(c.name for c in sym.inputs),
        "nonlinear_laws": [
            {
                "name": l.name,
                "kind": law.kind,
                "deflection": printing.mathml(l.deflection.xreplace(shown)),
                "force": printing.mathml(law.force(sp.Symbol("d"), sp.Symbol("ddot")).xreplace(shown)),
            }
            for l, law in sym.nonlinear_elements
        ],
        "results": results,
        "rides": rides,
        "speed_rides": _speed_rides(model, recipe),
        "nonlinear": nonlinear,
        "rides_not_applicable": not_applicable,
        "ride_set_note": recipe.ride_set_note(model, variant.label),
        "ride_section_note": recipe.ride_section_note(model, variant.label),
        "design": design,
        "design_skipped": bool(wanted and not own),
        "notes": notes,
        "files": files,
    }


def _data_files(stem: str, ctx: dict, model) -> dict[str, str]:
    files = {f"{stem}.tex": model.latex()}
    params = ctx["parameters"]
    files[f"{stem}-parameters.csv"] = csv_text(
        ["parameter", "unit"] + [s["name"] for s in ctx["sets"]],
        [[p.name, p.unit] + [s["vals"][p.name] for s in ctx["sets"]] for p in params],
    )
    if any(r["modes"] for r in ctx["results"]):
        files[f"{stem}-modes.csv"] = csv_text(
            ["set", "mode", "frequency_hz", "damping_ratio", "dominant_coordinate", "kind"],
            [
                [r["set"], k, md.frequency_hz, md.damping_ratio, md.coordinate, md.kind]
                for r in ctx["results"]
                for k, md in enumerate(r["modes"], 1)
            ],
        )
    if any(r["peaks"] for r in ctx["results"]):
        files[f"{stem}-transmissibility.csv"] = csv_text(
            [
                "set",
                "output",
                "input",
                "peak_frequency_hz",
                "peak",
                "unit",
                "grid_peak_frequency_hz",
                "grid_peak",
                "unbounded",
            ],
            [
                [r["set"], p["output"], p["input"], p["f"], p["h"], p["unit"], p["grid_f"], p["grid_h"], p["unbounded"]]
                for r in ctx["results"]
                for p in r["peaks"]
            ],
        )
    if ctx["rides"]:
        files[f"{stem}-ride.csv"] = csv_text(
            [
                "excitation",
                "set",
                "method",
                "axis",
                "output",
                "rms",
                "unit",
                "weighting_1997",
                "weighted_rms_1997",
                "seat_value",
                "allowable_exposure_hours",
                "exposure_status",
                "vector_sum_1997",
                "health",
            ],
            [
                [
                    r.excitation,
                    r.parameter_set,
                    r.method,
                    axis,
                    a.output,
                    a.rms,
                    a.rms_unit,
                    a.weighting,
                    a.weighted_rms,
                    a.seat_value,
                    None if a.exposure is None else a.exposure.hours,
                    None if a.exposure is None else a.exposure.status,
                    r.vector_sum,
                    r.health,
                ]
                for r in (rd["result"] for rd in ctx["rides"])
                for axis, a in [*r.axes.items(), *((f"head {x}", h) for x, h in r.head.items())]
            ],
        )
        files[f"{stem}-criteria.csv"] = csv_text(
            ["excitation", "set", "method", "criterion", "where", "value", "unit", "source"],
            [
                [
                    rd["result"].excitation,
                    rd["result"].parameter_set,
                    rd["result"].method,
                    row["name"],
                    row["where"],
                    "; ".join(row["value"]) if isinstance(row["value"], list) else row["value"],
                    row["unit"],
                    row["source"],
                ]
                for rd in ctx["rides"]
                for row in rd["criteria"]
            ],
        )
    if ctx["speed_rides"]:
        files[f"{stem}-speed.csv"] = csv_text(
            [
                "excitation",
                "set",
                "speed_m_s",
                "axis",
                "output",
                "weighted_rms_1997",
                "unit",
                "vector_sum_1997",
                "health",
            ],
            [
                [sr.excitation, sr.parameter_set, v, axis, r.output, r.weighted_rms, r.rms_unit, a.vector_sum, a.health]
                for sr in (sd["result"] for sd in ctx["speed_rides"])
                for v, a in zip(sr.speeds, sr.assessments)
                for axis, r in [*a.axes.items(), *((f"head {x}", h) for x, h in a.head.items())]
            ],
        )
    return files


#: the keys of a peak in ``report.json`` (docs/cli.md): ``f``, ``h`` the continuous curve's maximum, ``grid_f``,
#: ``grid_h`` the largest sample on the recipe's grid, ``unbounded`` a near-undamped mode under it
_PEAK_KEYS = ("output", "input", "f", "h", "unit", "grid_f", "grid_h", "unbounded")


def _summary(variant: ReportVariant, ctx: dict, recipe: ReportRecipe) -> tuple[dict, dict]:
    model = variant.model
    per_set = {
        r["set"]: {
            "modes": [
                {
                    "frequency_hz": md.frequency_hz,
                    "damping_ratio": md.damping_ratio,
                    "coordinate": md.coordinate,
                    "kind": md.kind,
                }
                for md in r["modes"]
            ],
            "peaks": [{k: p[k] for k in _PEAK_KEYS} for p in r["peaks"]],
            "headline": None
            if r.get("headline") is None
            else {k: r["headline"].get(k) for k in (*_PEAK_KEYS, "upper_branch_f", "upper_branch_h", "method")},
        }
        for r in ctx["results"]
    }
    rides = []
    for rd in ctx["rides"]:
        d = rd["result"].as_dict()
        for a in [*d["axes"].values(), *d["head"].values()]:
            for k in ("band_center_hz", "band_rms", "weighted_band_rms_1985"):
                a.pop(k)
        rides.append(d)
    main = recipe.model_ride_set(model)
    main = main if main in per_set else next(iter(per_set), None)
    summary = {
        "label": variant.label,
        "model": model.name,
        "title": model.title,
        "dof": model.dof,
        "overrides": dict(variant.overrides),
        "source": source_label(model.source),
        "sets": per_set,
        "main_set": main,
        "rides": rides,
        "rides_not_applicable": ctx["rides_not_applicable"],
        "ride_set_note": ctx["ride_set_note"],
        "ride_section_note": ctx["ride_section_note"],
        "speed_rides": [
            {
                "excitation": sd["result"].excitation,
                "speeds_m_s": list(sd["result"].speeds),
                "vector_sum_1997": list(sd["result"].vector_sum),
                "weighted_rms_1997": {axis: list(sd["result"].weighted_rms(axis)) for axis in sd["result"].axes},
                "head_weighted_rms_1997": {
                    axis: list(sd["result"].head_weighted_rms(axis)) for axis in sd["result"].assessments[0].head
                },
            }
            for sd in ctx["speed_rides"]
        ],
        "design": None
        if ctx["design"] is None
        else {"trends_agree": ctx["design"]["trends_agree"], "trends": ctx["design"]["trends"]},
    }
    curve = next((r["curve"] for r in ctx["results"] if r["set"] == main), None)
    ride_curves = {
        rd["result"].excitation: {axis: _ride_curve(a) for axis, a in rd["result"].axes.items() if a.excited}
        for rd in ctx["rides"]
    }
    return json_safe(summary), json_safe({"transmissibility": curve, "ride": ride_curves})


def _ride_curve(a) -> dict:
    """The operator PSD the index overlays: the analysis grid with the spectrum's peak in it."""
    f, psd = (a.freqs_hz, a.psd) if a.peak is None else with_peak(a.freqs_hz, a.psd, a.peak.frequency, a.peak.value)
    return {"output": a.output, "unit": a.unit, "f": f.tolist(), "psd": psd.tolist()}


def render_variant(variant: ReportVariant, recipe: ReportRecipe, page: str) -> PageResult:
    """Compute and render one variant's page, named *page* (``NAME.html``), with its data files."""
    stem = page.removesuffix(".html")
    names = {
        "tex": f"{stem}.tex",
        "parameters": f"{stem}-parameters.csv",
        "modes": f"{stem}-modes.csv",
        "transmissibility": f"{stem}-transmissibility.csv",
        "ride": f"{stem}-ride.csv",
        "criteria": f"{stem}-criteria.csv",
        "speed": f"{stem}-speed.csv",
    }
    ctx = _context(variant, recipe, names)
    files = _data_files(stem, ctx, variant.model)
    ctx["files"] = {k: v for k, v in names.items() if v in files}
    html = ENV.get_template("model.html").render(m=ctx, css=CSS)
    summary, curves = _summary(variant, ctx, recipe)
    summary["page"] = page
    summary["files"] = sorted(files)
    return PageResult(page, html, files, summary, curves)
