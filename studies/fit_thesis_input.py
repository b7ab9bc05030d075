"""Fit the thesis' Silsoe floor spectrum to everything the thesis states, and ship it.

The data are the thesis' Tables 5.1-5.3 (every row) and the statements of its text about the input
and the responses to it (chapters 1, 3, 5-7: peak frequencies and levels, exposure times, the ISO
class 2 spectrum as a prior for bounce), ``symride/excitation/data/thesis_*.toml``.  Two fits of the
same forms (two resonance peaks on a floor per axis, axes uncorrelated):

1. **hold-out**: a third of the table rows (seeded) left out, to measure how well the fitted input
   predicts rows it did not see;
2. **shipped**: every row, started from the hold-out fit; written as the excitation ``thesis_fit``
   (``symride/excitation/data/thesis_fit.psd``).

Both are reported row by row (thesis value, ours, trend) in ``docs/thesis-fit.md`` and as JSON in
``studies/results/thesis_fit.json``.  Run from the repository root (about an hour on 2 cores)::

    python studies/fit_thesis_input.py [--starts N] [--max-nfev N]

``--reuse`` re-evaluates the fitted parameters of ``studies/results/thesis_fit.json`` with the current code
and rewrites the outputs without fitting again (seconds; for changes that move the predictions slightly).

``--text-weight W`` scales the weights of the text statements (a study of the tension between the tables
and the text); with W != 1 only ``studies/results/thesis_fit_text_weight_W.json`` is written, nothing is
shipped.
"""

from __future__ import annotations

import argparse
import datetime
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import symride
from symride import identify as I
from symride._io import write_text_atomic
from symride.criteria import iso2631_1985 as iso85
from symride.excitation.datafile import write_psd_file

ROOT = Path(__file__).resolve().parents[1]
DATA = I.TABLE_5_1.parent
STUDIES = {
    "Table 5.1": I.TABLE_5_1,
    "Table 5.2": I.TABLE_5_2,
    "Table 5.3": I.TABLE_5_3,
    "text": DATA / "thesis_statements.toml",
}
FORMS = [
    I.PeakForm("z", ((0.8, 1.8), (1.8, 4.0))),
    I.PeakForm("x", ((0.5, 1.6), (1.6, 3.5))),
    I.PeakForm("y", ((0.5, 2.0), (2.0, 5.0))),
    I.PeakForm("theta", ((0.3, 1.5), (1.5, 3.5))),
    I.PeakForm("phi", ((0.5, 2.0), (2.0, 4.5))),
]
FREQS = np.round(np.geomspace(0.2, 20.0, 241), 6)
#: the bounce start of both fits (issue 23): the tractor's 2.6-2.65 Hz resonance (sect. 5.1, eq. 3.2) as the main
#: peak (B 0.15) and a shoulder at 1 Hz, 4 % of it (B 0.15), the power the 1.25-1.3 Hz seat resonance needs
#: (sect. 5.2: "excessively large resonant peak around 1.25 Hz").  Unfitted, on the tables' baselines, with silsoe_approx
#: on the other axes, it puts all
#: 9 firm bounce trends of Tables 5.1 and 5.3 in the thesis' direction (of 0.10-0.20 x 2-8 % x 0.15-0.25 x 1-1.25 Hz
#: tried, the best).  The other axes start from the previous fit (studies/results/thesis_fit.json).
BOUNCE_START = {"z.A1": 0.22, "z.fc1": 1.0, "z.B1": 0.15, "z.A2": 5.5, "z.fc2": 2.65, "z.B2": 0.15, "z.floor": 1e-3}


def load_data() -> tuple[list, list]:
    data, origin = [], []
    for name, path in STUDIES.items():
        rows = I.read_study(path)
        data += rows
        origin += [name] * len(rows)
    return data, origin


def summary(fit, origin) -> dict:
    out = {"all": _scores(fit, [True] * len(fit.rows))}
    for name in STUDIES:
        out[name] = _scores(fit, [o == name for o in origin])
    return out


def _scores(fit, mask) -> dict:
    rows = [r for r, m in zip(fit.rows, mask) if m]
    sub = I.StudyComparison(rows)
    t = sub.trends()
    firm = sub.trend_counts()["firm"]
    return {
        "rows": len(rows),
        "trends": len(t),
        "trends_agreeing": sum(x["agrees"] for x in t),
        "trend_agreement": sub.trend_agreement,
        "firm_trends": firm["trends"],
        "firm_trends_agreeing": firm["agreeing"],
        "firm_trend_agreement": sub.firm_trend_agreement,
        "fit_error": sub.fit_error,
        "holdout_error": sub.holdout_error,
        "bounds_satisfied": sub.bounds_satisfied,
    }


#: the exposures the text states for the optimal designs (sect. 6.4.1, 6.4.2), with what it says of each
EXPOSURES = [
    (
        "optimal bounce seat",
        "seat_bounce",
        "vertical",
        "exceeds the 4 h boundary at the tractor's 2.6 Hz (not at its own 1.25 Hz); 'very satisfactory' for 2.5 h",
    ),
    ("optimal longitudinal seat", "seat_longitudinal", "longitudinal", "'well within' the 4 h boundary"),
    ("optimal cab, longitudinal", "cab5", "longitudinal", "'close to' the 4 h boundary"),
]


def exposures(psd) -> list[dict]:
    """Allowable ISO 2631 (1985) FDP exposure of each of :data:`EXPOSURES` under *psd*, and the third-octave band
    that exceeds the 4 h boundary most (its weighted rms over the 4 h flat level), on 2000 log frequencies
    0.2-20 Hz (the seats Gaussian-linearized)."""
    f = np.geomspace(0.2, 20.0, 2000)
    data = [
        I.ResponseDatum(label, model, axis, 4.0, set="optimal", kind="exposure") for label, model, axis, _ in EXPOSURES
    ]
    ev = I._Evaluator(data, "auto", f)
    out = []
    for (label, model, axis, says), s in zip(EXPOSURES, ev.spectra(psd)):
        crit = I.RIDE_AXES[axis][0]
        centres, band = iso85.band_rms(f, s)
        ratio = iso85.old_weighting(crit, centres) * band / iso85.flat_level(crit, 4.0)
        k = int(np.nanargmax(ratio))
        hours = iso85.allowable_exposure(centres, band, crit).hours
        out.append(
            {
                "design": label,
                "model": model,
                "axis": axis,
                "text": says,
                "hours": hours,
                "worst_band_hz": float(centres[k]),
                "worst_over_4h": float(ratio[k]),
            }
        )
    return out


def firm_heldout(fit) -> tuple[int, int]:
    """(agreeing, total) firm trends into or out of a held-out row."""
    held = {r["label"] for r in fit.rows if r["holdout"]}
    t = [x for x in fit.trends() if x["status"] == "firm" and (x["from"] in held or x["to"] in held)]
    return sum(x["agrees"] for x in t), len(t)


def markdown(holdout, shipped, approx, origin, meta, extra) -> str:
    h, s, a_ = summary(holdout, origin), summary(shipped, origin), summary(approx, origin)
    pct = lambda v: "-" if v != v else f"{100 * v:.0f} %"
    lines = [
        "# The thesis' floor spectrum, fitted to the thesis' own results",
        "",
        "Generated by `studies/fit_thesis_input.py` "
        f"({meta['date']}, {meta['minutes']:.0f} min, "
        f"symride {symride.__version__}); do not edit by hand.",
        "",
        "The excitation `thesis_fit` is a five-axis floor spectrum (bounce z, longitudinal x, lateral y, "
        "pitch theta, roll phi; two resonance peaks on a floor per axis, axes uncorrelated as sect. 3.3 "
        "assumes) fitted by `symride.identify` to every row of the thesis' Tables 5.1-5.3 and to the "
        "statements of its text (peak frequencies and levels, exposure times, and, as a weak bounce "
        "prior, the ISO class 2 spectrum of eq. 3.2, 5.5 (m/s^2)^2/Hz at 2.65 Hz, which is the ISO "
        "seat-attachment spectrum and not the Silsoe floor: sect. 3.2's ISO data 'limits itself to the "
        "bounce excitation alone', the Silsoe floor spectra are Figs. 3.3-3.7). The study files are "
        "`symride/excitation/data/thesis_*.toml`; every text "
        "statement cites its sentence. Nonlinear seats are evaluated on the Gaussian linearization (the "
        "thesis computed its tables with the frequency-dependent one, eq. 4.32-4.34; docs/ride.md says "
        "why symride does not).",
        "",
        "Units: Tables 5.1-5.3 print none (the figures they summarise are labelled in g). Each table is "
        "read in (m/s^2)^2/Hz (translational) and (rad/s^2)^2/Hz (rotational), the unit of the input "
        "spectra, and its magnitudes are compared after one free factor per table (the study files' "
        '[study] scale = "free"): '
        + "; ".join(f"{name} x {value:.3g}" for name, value in shipped.scales.items())
        + " (shipped fit). "
        "Every row varies one parameter from its table's own baseline set (the models' table5_* sets, "
        "each value citing its cells).",
        "",
        *_firm_section(extra, pct),
        "## Scores",
        "",
        "| data | rows | trends as the thesis | median error (fitted) | median error (held out) | bounds met |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for name in ["all", *STUDIES]:
        a, b = h[name], s[name]
        lines.append(
            f"| {name} (hold-out fit) | {a['rows']} | {a['trends_agreeing']}/{a['trends']} "
            f"({pct(a['trend_agreement'])}) | {pct(a['fit_error'])} | {pct(a['holdout_error'])} | "
            f"{pct(a['bounds_satisfied'])} |"
        )
        lines.append(
            f"| {name} (shipped fit) | {b['rows']} | {b['trends_agreeing']}/{b['trends']} "
            f"({pct(b['trend_agreement'])}) | {pct(b['fit_error'])} | - | {pct(b['bounds_satisfied'])} |"
        )
    for name in ["all", *STUDIES]:
        a = a_[name]
        lines.append(
            f"| {name} (`silsoe_approx`, not fitted) | {a['rows']} | {a['trends_agreeing']}/{a['trends']} "
            f"({pct(a['trend_agreement'])}) | {pct(a['fit_error'])} | - | {pct(a['bounds_satisfied'])} |"
        )
    lines += [
        "",
        "The hold-out fit leaves out a third of the table rows (seed 1) and predicts them; the shipped "
        "fit uses every row; `silsoe_approx` is the earlier spectrum rebuilt from the text's statements "
        "alone, evaluated on the same rows. A trend is the direction of change between successive rows "
        "of one model, axis and parameter.",
        "",
        "Text statements `silsoe_approx` meets: "
        + "; ".join(
            r["label"]
            for r, o in zip(approx.rows, origin)
            if o == "text" and (r["satisfied"] if r["satisfied"] is not None else abs(r["ratio"] - 1) <= 0.15)
        )
        + ". Those `thesis_fit` meets: "
        + "; ".join(
            r["label"]
            for r, o in zip(shipped.rows, origin)
            if o == "text" and (r["satisfied"] if r["satisfied"] is not None else abs(r["ratio"] - 1) <= 0.15)
        )
        + " (an equality counts as met within 15 %).",
        "",
        "## Fitted parameters (shipped)",
        "",
        "| parameter | value | relative standard error |",
        "|---|---:|---:|",
    ]
    for k, v in shipped.parameters.items():
        rs = shipped.relative_std[k]
        lines.append(f"| {k} | {v:.4g} | {'-' if rs != rs else f'{100 * rs:.0f} %'} |")
    lines += [
        "",
        "Amplitudes A in the axis' PSD unit, centres fc in Hz, widths B in ln(f) units, "
        "S(f) = floor + sum A exp(-(ln(f/fc))^2 / (2 B^2)).",
        "",
    ]
    for name in STUDIES:
        lines += [
            f"## {name}",
            "",
            "| row | model | axis | kind | thesis | ours (shipped) | ratio | trend | ours (hold-out fit) | held out |",
            "|---|---|---|---|---:|---:|---:|---|---:|---|",
        ]
        for rs, rh, o in zip(shipped.table(), holdout.rows, origin):
            if o != name:
                continue
            rel = "" if rs["relation"] == "=" else rs["relation"] + " "
            ok = "" if rs["satisfied"] is None else (" (met)" if rs["satisfied"] else " (not met)")
            lines.append(
                f"| {rs['label']} | {rs['model']} | {rs['axis']} | {rs['kind']} | {rel}{rs['stated']:.4g} | "
                f"{rs['predicted']:.4g}{ok} | {rs['ratio']:.2f} | {rs['trend']} | "
                f"{rh['predicted']:.4g} | {'yes' if rh['holdout'] else ''} |"
            )
        lines.append("")
    return "\n".join(lines)


def _firm_section(extra, pct) -> list[str]:
    lines = [
        "## Firm trends and the exposures the text states",
        "",
        "The trend inventory (`symride/excitation/data/thesis_trends.toml`) classes each of the tables' 71 trends "
        "(successive rows of one parameter's block): `contradicted` where a sentence of the thesis says the "
        "opposite (2: the K_phi rows of Table 5.2 against sect. 5.4.2 (iii), 'softer torsional shaft provides "
        "better roll response'), `within reading noise` where the printed change is below 10 % (10), `firm` "
        "otherwise (59). The firm-trend score is the fraction of the firm trends predicted in the thesis' "
        "direction. Scheme A is the thesis' own per-harmonic linearization (eq. 4.32-4.34) at App. IV's "
        "spacing (half the narrowest half-power band of the input's third-octave rms spectrum). "
        + (
            f"The fit weighs each firm trend predicted the wrong way (trend weight {extra['trend_weight']:g}, "
            f"margin {100 * I.TREND_MARGIN:.0f} %) beside the magnitudes."
            if extra["trend_weight"] > 0
            else "The shipped fit weighs the magnitudes and statements only (`--trend-weight 0`); fits that also "
            "weigh the firm trends (`--bounce-start --trend-weight W`) moved the exposures towards the text "
            "but did not reach 90 % of the firm trends and lost text statements (the floor's lateral peak "
            "left 1.1 Hz), so they are not shipped."
        ),
        "",
        "| spectrum | firm trends, Gaussian | firm trends, scheme A | firm trends into held-out rows |",
        "|---|---:|---:|---:|",
    ]
    for name, row in extra["scores"].items():
        g, a = row["gaussian"], row["scheme_a"]
        held = row.get("heldout")
        lines.append(
            f"| {name} | {g[0]}/{g[1]} ({pct(g[0] / g[1])}) | {a[0]}/{a[1]} ({pct(a[0] / a[1])}) | "
            + (f"{held[0]}/{held[1]} ({pct(held[0] / held[1])})" if held else "-")
            + " |"
        )
    lines += [
        "",
        "| design | the text says | spectrum | allowable exposure (h) | band exceeding 4 h most | "
        "its weighted rms / 4 h level |",
        "|---|---|---|---:|---:|---:|",
    ]
    for name, rows in extra["exposures"].items():
        for e in rows:
            hours = "< 1 min" if e["hours"] is None else f"{e['hours']:.2f}"
            lines.append(
                f"| {e['design']} | {e['text']} | {name} | {hours} | {e['worst_band_hz']:g} Hz | "
                f"{e['worst_over_4h']:.2f} |"
            )
    return lines + [""]


def _reevaluate(rows, saved: dict) -> I.Identification:
    """A saved fit's parameters, its rows predicted again by the current code."""
    params = saved["parameters"]
    spectrum = I.Identification([], tuple(FORMS), params).psd(I.FIT_FREQS)  # the fit's own grid
    comp = I.compare_study(rows, spectrum)
    rel = {k: (float("nan") if v is None else v) for k, v in saved["relative_std"].items()}
    return I.Identification(
        comp.rows, tuple(FORMS), params, rel, saved["status"], saved["message"], saved["evaluations"]
    )


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--starts", type=int, default=3)
    p.add_argument("--max-nfev", type=int, default=60)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--text-weight", type=float, default=1.0)
    p.add_argument("--reuse", action="store_true")
    p.add_argument(
        "--trend-weight",
        type=float,
        default=0.0,
        help="weight of the firm-trend residuals (identify_input trend_weight; 0: magnitudes only)",
    )
    p.add_argument(
        "--bounce-start",
        action="store_true",
        help="start both fits from BOUNCE_START on z and the previous fit on the other axes",
    )
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    data, origin = load_data()
    if args.text_weight != 1.0:
        data = [replace(d, weight=d.weight * args.text_weight) if o == "text" else d for d, o in zip(data, origin)]
    held = I.mark_holdout(data, 1 / 3, args.seed)
    saved = json.loads((ROOT / "studies" / "results" / "thesis_fit.json").read_text())
    # the spectrum this fit replaces (a re-evaluation keeps the one the saved fit replaced)
    previous = (
        saved.get("previous_parameters", saved["shipped"]["parameters"])
        if args.reuse
        else saved["shipped"]["parameters"]
    )
    if args.reuse:
        holdout, shipped = (_reevaluate(rows, saved[key]) for rows, key in ((held, "holdout"), (data, "shipped")))
        minutes = saved["meta"]["minutes"]
        print("re-evaluated the saved fits")
    else:
        start = {**previous, **BOUNCE_START} if args.bounce_start else None
        holdout = I.identify_input(
            held,
            FORMS,
            starts=args.starts,
            seed=args.seed,
            max_nfev=args.max_nfev,
            initial=start,
            trend_weight=args.trend_weight,
        )
        print(f"hold-out fit: {holdout.status}, {holdout.evaluations} evaluations, {time.perf_counter() - t0:.0f} s")
        shipped = I.identify_input(
            data, FORMS, initial=holdout.parameters, max_nfev=args.max_nfev, trend_weight=args.trend_weight
        )
        minutes = (time.perf_counter() - t0) / 60
    print(f"shipped fit: {shipped.status}, {shipped.evaluations} evaluations, {minutes:.1f} min")
    meta = {
        "date": datetime.date.today().isoformat(),
        "minutes": minutes,
        "starts": args.starts,
        "max_nfev": args.max_nfev,
        "seed": args.seed,
        "text_weight": args.text_weight,
        "trend_weight": args.trend_weight,
        "bounce_start": args.bounce_start,
    }
    if args.text_weight != 1.0:
        (ROOT / "studies" / "results").mkdir(exist_ok=True)
        write_text_atomic(
            ROOT / "studies" / "results" / f"thesis_fit_text_weight_{args.text_weight:g}.json",
            json.dumps(
                {
                    "meta": meta,
                    "holdout": {**holdout.as_dict(), "summary": summary(holdout, origin)},
                    "shipped": {**shipped.as_dict(), "summary": summary(shipped, origin)},
                    "origin": origin,
                },
                indent=1,
            ),
        )
        return 0
    psd = shipped.psd(FREQS, name="thesis_fit")
    s = summary(shipped, origin)["all"]
    psd = symride.PSD(
        psd.freqs_hz,
        psd.auto,
        psd.units,
        name="thesis_fit",
        description="Silsoe track cab-floor spectrum of a class 2 tractor as the thesis' own results "
        "imply it (Rakheja 1983): bounce z, longitudinal x, lateral y at the cab floor "
        "centre; pitch theta, roll phi. Cross-spectra neglected (sect. 3.3).",
        provenance="Fitted by symride.identify (studies/fit_thesis_input.py) to Tables 5.1-5.3 "
        "and the statements of chapters 1, 3, 5-7 (symride/excitation/data/thesis_*.toml); "
        f"{s['trends_agreeing']} of {s['trends']} table trends as the thesis, median "
        f"error {100 * s['fit_error']:.0f} %; row by row in docs/thesis-fit.md. Forms: two "
        "log-normal peaks on a floor per axis, parameters: "
        + "; ".join(f"{k} = {v:.4g}" for k, v in shipped.parameters.items()),
    )
    write_psd_file(psd, DATA / "thesis_fit.psd")
    approx = I.compare_study(data, symride.get_excitation("silsoe_approx"))
    tables = [d for d, o in zip(data, origin) if o != "text"]
    before = I.Identification([], tuple(FORMS), previous).psd(I.FIT_FREQS, name="previous thesis_fit")
    spectra = {
        "previous `thesis_fit`": before,
        "`thesis_fit`": psd,
        "`silsoe_approx`": symride.get_excitation("silsoe_approx"),
    }
    if previous == shipped.parameters:
        del spectra["previous `thesis_fit`"]
    extra = {"trend_weight": args.trend_weight, "scores": {}, "exposures": {}}
    for name, spectrum in spectra.items():
        row = {}
        for method, key in (("auto", "gaussian"), ("scheme_a", "scheme_a")):
            firm = I.compare_study(tables, spectrum, method=method).trend_counts()["firm"]
            row[key] = (firm["agreeing"], firm["trends"])
        extra["scores"][name] = row
        extra["exposures"][name] = exposures(spectrum)
    extra["scores"]["`thesis_fit`"]["heldout"] = firm_heldout(holdout)
    write_text_atomic(ROOT / "docs" / "thesis-fit.md", markdown(holdout, shipped, approx, origin, meta, extra))
    (ROOT / "studies" / "results").mkdir(exist_ok=True)
    write_text_atomic(
        ROOT / "studies" / "results" / "thesis_fit.json",
        json.dumps(
            {
                "meta": meta,
                "holdout": {**holdout.as_dict(), "summary": summary(holdout, origin)},
                "shipped": {**shipped.as_dict(), "summary": summary(shipped, origin)},
                "silsoe_approx": {**approx.as_dict(), "summary": summary(approx, origin)},
                "origin": origin,
                "firm_and_exposures": extra,
                "previous_parameters": previous,
            },
            indent=1,
        ),
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
