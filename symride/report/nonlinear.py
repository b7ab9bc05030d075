"""Report content for nonlinear seats: linearized vs integrated transmissibility, on-off comparison.

Only consumes results (equivalent linearization, harmonic simulations) and
the plots they draw.
"""

from __future__ import annotations

import numpy as np

from ..analysis.ranges import HARMONIC_RANGE
from ..excitation.library import get_excitation
from ..excitation.spectrum import axis_of_input
from ..excitation.timeseries import sine_series, welch
from ..laws import has_switched_law
from ..model import Model
from ..nonlinear.eqlin import harmonic_linearization
from ..nonlinear.simulate import SimulationError, Simulator
from ..plotting import figure_svg, plot_force_traces, plot_linearized_vs_integrated, plot_psd_comparison

__all__ = [
    "nonlinear_context",
    "onoff_natural_frequency",
    "onoff_amplitude",
    "ONOFF_RATIOS",
    "ONOFF_EXCITATION",
    "IMPROVEMENT_BAND",
]

#: frequency ratios of Table 7.1
ONOFF_RATIOS = (0.25, 0.40, 0.50, 0.75, 1.0, 1.4, 1.75, 2.0, 2.5)
#: the random input of the on-off comparison (Figs. 7.16-7.17 use the measured floor motion it fits)
ONOFF_EXCITATION = "thesis_fit"
#: Hz: the band of the random-input improvement, around the tractor's 2.6 Hz bounce resonance (thesis sect. 5.3),
#: where the thesis reads its 42 % and 50 % (Figs. 7.16-7.17)
IMPROVEMENT_BAND = (2.4, 2.8)


def onoff_natural_frequency(num, output: str) -> tuple[float, str]:
    """``(fn, coordinate)``: the natural frequency (Hz) Table 7.1's ratios f/fn are of, for the model *num*: the
    undamped natural frequency of its linear links (the semi-active damper is nonlinear: the linear model sees
    the springs alone) of the mode that *output*'s coordinate dominates, or of its lowest elastic mode when
    *output* is no coordinate or dominates none.

    Examples
    --------
    >>> from symride import load
    >>> fn, c = onoff_natural_frequency(load("seat_onoff").numeric("optimal"), "z1")
    >>> round(fn, 4), c                          # sqrt(7167 / 89.5) / (2 pi)
    (1.4242, 'z1')
    """
    modes = [m for m in num.modes() if m.kind != "rigid"]
    if not modes:
        raise ValueError(f"model {num.name!r} has no elastic mode: Table 7.1's f/fn has no fn")
    own = [m for m in modes if m.coordinate == output]
    mode = min(own or modes, key=lambda m: m.frequency_hz)
    return float(mode.frequency_hz), mode.coordinate


def onoff_amplitude(model: Model, amplitude: float) -> tuple[float, str]:
    """``(amplitude, source)``: the harmonic base acceleration (m/s^2) of the on-off comparison: the model
    file's ``[report] onoff_amplitude`` when it gives one (``seat_onoff``: 4.94 m/s^2, the amplitude that
    reproduces Table 7.1's passive column), else *amplitude* (the recipe's ``nonlinear_amplitude``)."""
    own = model.spec.report.get("onoff_amplitude") if isinstance(model.spec.report, dict) else None
    if own is not None:
        return float(own), "the model's [report] onoff_amplitude"
    return float(amplitude), "the recipe's nonlinear_amplitude"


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
        return _onoff_context(model, inp, out, sets[0] if sets else None, amplitude)
    curves, points, bands = {}, {}, []
    f_curve = np.geomspace(*HARMONIC_RANGE, 120)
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
            except SimulationError as exc:  # a numerical failure is a result: a gap and its reason
                values.append(np.nan)
                failed.append(f"{f:.3g} Hz ({exc.problems[0]})")
        points[s] = (f_pts, np.array(values))
        band = lin.lockup_band()
        message = lin.message + (f"; time integration failed at {', '.join(failed)}" if failed else "")
        bands.append({"set": s, "band": band, "message": message})
    fig = plot_linearized_vs_integrated(curves, points, f"{model.name}: |{out}/{inp}|, {amplitude:g} m/s^2")
    return {
        "kind": "eqlin",
        "input": inp,
        "output": out,
        "amplitude": amplitude,
        "plot": figure_svg(fig),
        "bands": bands,
    }


def _onoff_context(model: Model, inp: str, out: str, set_name: str | None, amplitude: float) -> dict:
    """Table 7.1 (peaks on / off at f/fn), the force traces at fn, and the random-input PSDs of each law, for
    the reported model and set, at :func:`onoff_amplitude` and :func:`onoff_natural_frequency`."""
    num = model.numeric(set_name)
    fn, coordinate = onoff_natural_frequency(num, out)
    amplitude, amplitude_source = onoff_amplitude(model, amplitude)
    k, j = num.coordinates.index(coordinate), num.inputs.index(inp)
    rows = []
    for law in ("passive", "scheme1", "scheme2"):
        sim = Simulator(num, law)
        res = [sim.harmonic(inp, amplitude, r * fn, out) for r in ONOFF_RATIOS]
        rows.append({"law": law, "on": [x.peak_on for x in res], "off": [x.peak_off for x in res]})
    resp = Simulator(num, "scheme1").harmonic(inp, amplitude, fn, out)
    p = resp.last_period
    fig = plot_force_traces(
        p,
        num.M[k, k] * p.qdd[:, k],
        num.K[k, k] * (p.q[:, k] - p.x0[:, j]),
        0,
        f"{model.name}, scheme I, f/fn = 1, {amplitude:g} m/s^2",
    )
    # random input along the input's axis: acceleration PSD of each law (Figs. 7.16-7.17)
    axis = axis_of_input(inp)
    psd = get_excitation(ONOFF_EXCITATION)
    curves, band, improvement, psd_svg = {}, {}, None, None
    if axis in psd.auto:
        series = sine_series(psd, f_min=0.1, f_max=HARMONIC_RANGE[1], df=0.01, seed=3, axes=[axis])
        for law in ("passive", "scheme1", "scheme2"):
            result = Simulator(num, law).random(series, 150.0, 64.0)
            est = welch(result.history([out]), nperseg=64 * 25)
            sel = (est.freqs_hz >= HARMONIC_RANGE[0]) & (est.freqs_hz <= HARMONIC_RANGE[1])
            curves[law] = (est.freqs_hz[sel], est.auto[out][sel])
            band[law] = est.mean_square(out, *IMPROVEMENT_BAND)
        improvement = {law: 1 - band[law] / band["passive"] for law in ("scheme1", "scheme2")}
        psd_svg = figure_svg(
            plot_psd_comparison(curves, f"{model.name}: {out} under {ONOFF_EXCITATION} ({axis}), 150 s integrated")
        )
    return {
        "kind": "onoff",
        "input": inp,
        "output": out,
        "amplitude": amplitude,
        "amplitude_source": amplitude_source,
        "ratios": ONOFF_RATIOS,
        "rows": rows,
        "traces": figure_svg(fig),
        "fn": fn,
        "fn_coordinate": coordinate,
        "set": num.set_name,
        "psd": psd_svg,
        "improvement": improvement,
        "excitation": ONOFF_EXCITATION,
        "axis": axis,
        "improvement_band": IMPROVEMENT_BAND,
    }
