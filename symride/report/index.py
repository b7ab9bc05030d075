"""The comparison index: every variant of a report side by side.

Reads only the :class:`~symride.report.page.PageResult` summaries and curves
(so a cached page costs nothing here): a table of modes and peak
transmissibilities, one ride table per excitation (1997 weighted rms and
1985 allowable exposure per axis, health vector sum and verdict, estimated
VDV, rms suspension travel), the best value of each column marked among
the cells of the same unit, overlay plots of the same quantity across
variants, and every table also as CSV plus the whole run as ``report.json``.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence

from .._io import json_safe
from .._version import __version__
from ..plotting import figure_svg, plot_overlay
from .page import CSS, ENV, PageResult, csv_text
from .recipe import ReportRecipe

__all__ = ["index_files", "column_titles", "header_rows", "AXIS_ORDER"]

#: order of the ride axes in the tables
AXIS_ORDER = ("vertical", "lateral", "longitudinal", "roll", "pitch")


def _cell(value, unit: str = "", best: str | None = None, text: str | None = None, data=None) -> dict:
    """A table cell: the number it sorts by (or None), how it reads, what the CSV holds (default: the number,
    else the text), its unit, and whether lower (``min``) or higher (``max``) is better."""
    if text is None:
        text = "" if value is None else f"{value:.4g}"
    if data is None:
        data = value if value is not None else text
    return {"v": value, "text": text, "data": data, "unit": unit, "best": best, "is_best": False}


#: cells within this relative difference of the best are as good (ties), and a column whose cells all are
#: marks none
TIE_RTOL = 1e-6


def _mark_best(rows: list[dict], columns: Sequence[str]) -> None:
    """Mark in each column the best cell among the cells of the same unit (ties all marked; none when
    every cell ties)."""
    for col in columns:
        groups: dict[str, list[dict]] = {}
        for row in rows:
            cell = row["cells"].get(col)
            if cell and cell["best"] and isinstance(cell["v"], (int, float)) and not math.isnan(cell["v"]):
                groups.setdefault(cell["unit"], []).append(cell)
        for cells in groups.values():
            if len(cells) < 2:
                continue
            pick = min if cells[0]["best"] == "min" else max
            target = pick(c["v"] for c in cells)
            best = [c for c in cells if abs(c["v"] - target) <= TIE_RTOL * max(abs(target), 1e-300)]
            if len(best) < len(cells):
                for c in best:
                    c["is_best"] = True


def _parameter_cell(value) -> dict:
    return _cell(value, text="" if value is None else f"{value:.6g}")


def _exposure_cell(axis: dict) -> dict:
    hours, status = axis.get("allowable_exposure_hours"), axis.get("exposure_status")
    if status is None:
        return _cell(None)
    if status == "exceeds_1min_boundary":
        return _cell(0.0, "h", "max", "< 1 min")
    if hours is None or status == "below_24h_boundary":
        return _cell(24.0, "h", "max", "> 24 h")
    return _cell(float(hours), "h", "max", f"{hours:.3g} h")


def _modes_rows(results: Sequence[PageResult]) -> tuple[list[dict], list[str]]:
    params = list(dict.fromkeys(k for r in results for k in r.summary["overrides"]))
    rows = []
    for r in results:
        s = r.summary
        main = s["sets"].get(s["main_set"] or "", {"modes": [], "peaks": []})
        freqs = [m["frequency_hz"] for m in main["modes"]]
        zetas = [m["damping_ratio"] for m in main["modes"] if m["damping_ratio"] is not None]
        peak = main.get("headline") or (main["peaks"][0] if main["peaks"] else None)
        cells = {p: _parameter_cell(s["overrides"].get(p)) for p in params}
        cells["dof"] = _cell(s["dof"], text=str(s["dof"]))
        cells["set"] = _cell(None, text=s["main_set"] or "")
        cells["modes"] = _cell(
            freqs[0] if freqs else None,
            text=", ".join(f"{f:.2f}" for f in freqs),
            data=" ".join(repr(f) for f in freqs),
        )
        cells["zeta_min"] = _cell(min(zetas) if zetas else None, "1", "max")
        cells["pair"] = _cell(None, text=f"{peak['output']} / {peak['input']}" if peak else "")
        cells["peak_f"] = _cell(peak["f"] if peak else None)
        cells["peak"] = _cell(peak["h"] if peak else None, peak["unit"] if peak else "", "min")
        cells["peak_method"] = _cell(None, text=peak.get("method", "linear") if peak else "")
        rows.append({"label": s["label"], "page": r.page, "model": s["model"], "cells": cells})
    columns = params + MODE_COLUMNS
    _mark_best(rows, columns)
    return rows, params


#: the columns of the modes table after the parameters
MODE_COLUMNS = ["dof", "set", "modes", "zeta_min", "pair", "peak_f", "peak", "peak_method"]


def _wrms_cell(a: dict | None) -> dict:
    """The 1997 weighted rms cell of one axis summary (empty where the axis is absent or not excited)."""
    return _cell(a["weighted_rms_1997"], a["unit"], "min") if a and a["excited"] else _cell(None)


def _ride_tables(results: Sequence[PageResult], params: list[str]) -> list[dict]:
    excitations = list(dict.fromkeys(rd["excitation"] for r in results for rd in r.summary["rides"]))
    tables = []
    for exc in excitations:
        found = [(r, rd) for r in results for rd in r.summary["rides"] if rd["excitation"] == exc]
        present = {a for _, rd in found for a in rd["axes"]}
        axes = [a for a in AXIS_ORDER if a in present] + sorted(present - set(AXIS_ORDER))
        heads = [a for a in AXIS_ORDER if any(a in rd.get("head", {}) for _, rd in found)]
        rows = []
        for r, rd in found:
            cells = {p: _parameter_cell(r.summary["overrides"].get(p)) for p in params}
            for axis in axes:
                a = rd["axes"].get(axis)
                cells[f"{axis}:wrms"] = _wrms_cell(a)
                cells[f"{axis}:exposure"] = _exposure_cell(a) if a and a["excited"] else _cell(None)
            for axis in heads:
                cells[f"head {axis}:wrms"] = _wrms_cell(rd.get("head", {}).get(axis))
            cells["vector_sum"] = _cell(rd["vector_sum_1997"], "m/s^2", "min")
            zone = rd.get("health_caution_zone")
            cells["health"] = _cell(None, text=zone["assessment"] if zone else "")
            cells["vdv"] = _cell(rd["vdv_estimate"], "m/s^1.75", "min")
            travel = [v["rms"] for v in rd["relative_displacement"].values() if v["unit"].startswith("m")]
            cells["travel"] = _cell(max(travel) if travel else None, "m", "min")
            rows.append(
                {
                    "label": r.summary["label"],
                    "page": r.page,
                    "model": r.summary["model"],
                    "method": rd["method"],
                    "set": rd["parameter_set"],
                    "cells": cells,
                }
            )
        columns = (
            params
            + [f"{a}:{k}" for a in axes for k in ("wrms", "exposure")]
            + [f"head {a}:wrms" for a in heads]
            + ["vector_sum", "health", "vdv", "travel"]
        )
        _mark_best(rows, columns)
        units = {a: next((rd["axes"][a]["unit"] for _, rd in found if a in rd["axes"]), "") for a in axes}
        titles = {f"{a}:wrms": f"{a} weighted rms ({_pretty_unit(units[a])})" for a in axes}
        titles |= {f"{a}:exposure": f"{a} allowable exposure, 1985 FDP (h)" for a in axes}
        titles |= {f"head {a}:wrms": f"head {a} weighted rms (m/s²; biodynamic operators)" for a in heads}
        groups = {f"{a}:wrms": (a, f"weighted rms ({_pretty_unit(units[a])})") for a in axes}
        groups |= {f"{a}:exposure": (a, "allowable exposure (h)") for a in axes}
        groups |= {f"head {a}:wrms": (f"head {a}", "weighted rms (m/s²)") for a in heads}
        titles = column_titles(columns, titles)
        shown = _shown(rows, columns)
        # the model is in the modes table (and in the CSV); the set where a variant lacks the ride set
        lead = ["method"] + (["set"] if len({row["set"] for row in rows}) > 1 else [])
        tables.append(
            {
                "excitation": exc,
                "axes": axes,
                "rows": rows,
                "columns": columns,
                "titles": titles,
                "shown": shown,
                "lead": lead,
                "head": header_rows(
                    ["variant", *lead, *shown],
                    {"variant": "variant", "method": "method", "set": "set", **titles},
                    groups,
                ),
                "slug": re.sub(r"[^A-Za-z0-9_.-]+", "_", exc).strip("_.-") or "excitation",
            }
        )
    return tables


def _shown(rows: list[dict], columns: Sequence[str]) -> list[str]:
    """The columns the HTML table shows: those with a value in some row (a rotational axis has no 1985
    exposure, for instance); the CSV keeps every column."""
    return [c for c in columns if any(r["cells"][c]["v"] is not None or r["cells"][c]["text"] for r in rows)]


def _pretty_unit(unit: str) -> str:
    """A unit as the page prints it: ``m/s^2`` as ``m/s²``."""
    return unit.replace("^2", "²").replace("^3", "³")


def _overlays(results: Sequence[PageResult], tables: list[dict]) -> list[str]:
    figures = []
    panels: dict[str, dict] = {}
    for r in results:
        c = r.curves.get("transmissibility")
        if c:
            unit = c["unit"]
            panel = panels.setdefault(f"|H|, {unit}", {"ylabel": f"|H| ({unit})", "curves": {}})
            method = c.get("method", "linear")
            how = "" if method == "linear" else f" ({method.split(' (')[0]})"
            panel["curves"][f"{r.summary['label']}: {c['pair']}{how}"] = (c["f"], c["h"])
    if panels:
        figures.append(figure_svg(plot_overlay(panels, "Main transmissibility of each variant")))
    for table in tables:
        exc = table["excitation"]
        panels = {}
        for axis in table["axes"]:
            curves, unit = {}, ""
            for r in results:
                c = r.curves.get("ride", {}).get(exc, {}).get(axis)
                if c:
                    curves[r.summary["label"]] = (c["f"], c["psd"])
                    unit = c["unit"]
            if curves:
                panels[axis] = {"ylabel": f"PSD ({unit})", "curves": curves}
        if panels:
            figures.append(figure_svg(plot_overlay(panels, f"Operator acceleration PSD under {exc}")))
    return figures


_COLUMN_TITLES = {
    "dof": "DOF",
    "set": "set",
    "modes": "modes (Hz)",
    "zeta_min": "lowest damping ratio",
    "pair": "main output / input",
    "peak_f": "peak frequency (Hz)",
    "peak": "peak |H|",
    "peak_method": "peak from",
    "vector_sum": "health vector sum (m/s²)",
    "health": "health caution zone",
    "vdv": "estimated VDV (m/s^1.75)",
    "travel": "largest rms travel (m)",
}


def column_titles(columns: Sequence[str], own: dict[str, str] | None = None) -> dict[str, str]:
    """The heading of every column of one index table: *own* (a table's per-axis headings), else the common
    headings, else the column's key itself (a parameter name), so no heading is ever blank.

    Examples
    --------
    >>> column_titles(["K7", "peak"])
    {'K7': 'K7', 'peak': 'peak |H|'}
    """
    own = own or {}
    return {c: own.get(c) or _COLUMN_TITLES.get(c) or c for c in columns}


def header_rows(
    columns: Sequence[str], titles: dict[str, str], groups: dict[str, tuple[str, str]] | None = None
) -> list[list[dict]]:
    """The heading rows of an index table: one row, or, when some columns are *groups* (column -> (group,
    sub-heading)), a row of group headings over a row of sub-headings (adjacent columns of the same group
    share one heading; the other columns span both rows).  Each cell: ``text``, ``title`` (the whole
    heading), ``colspan``, ``rowspan`` and ``col``, the index of the column it heads (None for a group
    heading), which the sorting script uses.

    Examples
    --------
    >>> [[c["text"] for c in r] for r in header_rows(["a", "x:1", "x:2"], {"a": "A", "x:1": "x one",
    ...  "x:2": "x two"}, {"x:1": ("x", "one"), "x:2": ("x", "two")})]
    [['A', 'x'], ['one', 'two']]
    """
    groups = groups or {}
    if not any(c in groups for c in columns):
        return [
            [
                {"text": titles[c], "title": titles[c], "colspan": 1, "rowspan": 1, "col": k}
                for k, c in enumerate(columns)
            ]
        ]
    top: list[dict] = []
    sub: list[dict] = []
    for k, c in enumerate(columns):
        if c not in groups:
            top.append({"text": titles[c], "title": titles[c], "colspan": 1, "rowspan": 2, "col": k})
            continue
        group, text = groups[c]
        if top and top[-1]["col"] is None and top[-1]["text"] == group and columns[k - 1] in groups:
            top[-1]["colspan"] += 1
        else:
            top.append({"text": group, "title": group, "colspan": 1, "rowspan": 1, "col": None})
        sub.append({"text": text, "title": titles[c], "colspan": 1, "rowspan": 1, "col": k})
    return [top, sub]


def _csv(rows: list[dict], columns: list[str], extra: Sequence[str] = ()) -> str:
    header = ["variant", "model", *extra, *columns]
    return csv_text(
        header,
        [[r["label"], r["model"], *[r[e] for e in extra], *[r["cells"][c]["data"] for c in columns]] for r in rows],
    )


def index_files(results: Sequence[PageResult], recipe: ReportRecipe) -> dict[str, str]:
    """The index page, its tables as CSV and ``report.json``: file name -> text."""
    mode_rows, params = _modes_rows(results)
    mode_columns = params + MODE_COLUMNS
    tables = _ride_tables(results, params)
    files = {"comparison.csv": _csv(mode_rows, mode_columns)}
    for t in tables:
        files[f"comparison-ride-{t['slug']}.csv"] = _csv(t["rows"], t["columns"], ("method",))
    report = {
        "symride_version": __version__,
        "title": recipe.title,
        "recipe": recipe.fields(),
        "variants": [r.summary for r in results],
        "files": sorted(files) + ["report.json"],
    }
    files["report.json"] = json.dumps(json_safe(report), indent=1, allow_nan=False) + "\n"
    files["index.html"] = ENV.get_template("index.html").render(
        title=recipe.title,
        version=__version__,
        css=CSS,
        modes={
            "rows": mode_rows,
            "columns": mode_columns,
            "lead": ["model"],
            "shown": mode_columns,
            "head": header_rows(
                ["variant", "model", *mode_columns],
                {"variant": "variant", "model": "model", **column_titles(mode_columns)},
            ),
        },
        tables=tables,
        ride_notes=[r.summary["ride_set_note"] for r in results if r.summary.get("ride_set_note")],
        ride_missing=[r.summary["ride_section_note"] for r in results if r.summary.get("ride_section_note")],
        overlays=_overlays(results, tables),
        files=sorted(files),
        design=[(r.summary["label"], r.page, r.summary["design"]) for r in results if r.summary.get("design")],
    )
    return files
