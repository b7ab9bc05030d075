"""Report content for nonlinear seats: linearized vs integrated transmissibility, on-off comparison.

Only consumes results (equivalent linearization, harmonic simulations) and
the plots they draw.
"""

from __future__ import annotations

import math

import numpy as np

from ..model import Model
from ..laws import has_switched_law
from ..nonlinear.eqlin import harmonic_linearization
from ..nonlinear.simulate import SimulationError, Simulator
from ..excitation.library import get_excitation
from ..excitation.timeseries import sine_series, welch
from ..plotting import figure_svg, plot_force_traces, plot_linearized_vs_integrated, plot_psd_comparison

__all__ = ["nonlinear_context", "ONOFF_RATIOS"]

#: frequency ratios of Table 7.1
ONOFF_RATIOS = (0.25, 0.40, 0.50, 0.75, 1.0, 1.4, 1.75, 2.0, 2.5)


def nonlinear_context(model: Model, amplitude: float, sets, n_points: int = 8) -> dict | None:
    """Sections for a model with nonlinear laws, or None for a linear model."""
    sets = [s for s in sets if s in model.parameter_sets]
    probe = model.numeric(sets[0] if sets else None)
    if not probe.nonlinear_laws:
        return None
    listed = model.spec.report.get("transmissibility", [])
    inp, out = listed[0] if listed else (probe.inputs[0], probe.coordinates[0])
    semi = has_switched_law(probe)
    if semi:
        return _onoff_context(model, inp, out, sets[0] if sets else None)
    curves, points, bands = {}, {}, []
    f_curve = np.geomspace(0.3, 10.0, 120)
    f_pts = np.geomspace(0.4, 8.0, n_points)
    for s in sets:
        num = model.numeric(s)
        lin = harmonic_linearization(num, inp, amplitude, f_curve, [out])
        curves[s] = (f_curve, lin.transmissibility(out))
        sim = Simulator(num)
        values, failed = [], []
        for f in f_pts:
            try:
                values.append(sim.harmonic(inp, amplitude, f, out).first_harmonic)
            except SimulationError as exc:           # a numerical failure is a result: a gap and its reason
                values.append(np.nan)
                failed.append(f"{f:.3g} Hz ({exc.problems[0]})")
        points[s] = (f_pts, np.array(values))
        band = lin.lockup_band()
        message = lin.message + (f"; time integration failed at {', '.join(failed)}" if failed else "")
        bands.append({"set": s, "band": band, "message": message})
    fig = plot_linearized_vs_integrated(curves, points, f"{model.name}: |{out}/{inp}|, {amplitude:g} m/s^2")
    return {"kind": "eqlin", "input": inp, "output": out, "amplitude": amplitude, "plot": figure_svg(fig),
            "bands": bands}


def _onoff_context(model: Model, inp: str, out: str, set_name: str | None) -> dict:
    num = model.numeric(set_name)
    fn = math.sqrt(num.K[0, 0] / num.M[0, 0]) / (2 * math.pi)
    amplitude = 4.94
    rows = []
    for law in ("passive", "scheme1", "scheme2"):
        sim = Simulator(num, law)
        res = [sim.harmonic(inp, amplitude, r * fn, out) for r in ONOFF_RATIOS]
        rows.append({"law": law, "on": [x.peak_on for x in res], "off": [x.peak_off for x in res]})
    resp = Simulator(num, "scheme1").harmonic(inp, amplitude, fn, out)
    p = resp.last_period
    fig = plot_force_traces(p, num.M[0, 0] * p.qdd[:, 0], num.K[0, 0] * (p.q[:, 0] - p.x0[:, 0]), 0,
                            f"{model.name}, scheme I, f/fn = 1, {amplitude:g} m/s^2")
    # random bounce input: seat acceleration PSD of each law (Figs. 7.16-7.17)
    series = sine_series(get_excitation("thesis_fit"), f_min=0.1, f_max=10.0, df=0.01, seed=3, axes=["z"])
    curves, band = {}, {}
    for law in ("passive", "scheme1", "scheme2"):
        result = Simulator(num, law).random(series, 150.0, 64.0)
        est = welch(result.history([out]), nperseg=64 * 25)
        sel = (est.freqs_hz >= 0.3) & (est.freqs_hz <= 10.0)
        curves[law] = (est.freqs_hz[sel], est.auto[out][sel])
        band[law] = est.mean_square(out, 2.4, 2.8)
    improvement = {law: 1 - band[law] / band["passive"] for law in ("scheme1", "scheme2")}
    psd_fig = plot_psd_comparison(curves, f"{model.name}: {out} under thesis_fit (z), 150 s integrated")
    return {"kind": "onoff", "amplitude": amplitude, "ratios": ONOFF_RATIOS, "rows": rows,
            "traces": figure_svg(fig), "fn": fn, "psd": figure_svg(psd_fig), "improvement": improvement}
