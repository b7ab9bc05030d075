"""Plots of analysis results (matplotlib; no pyplot state).

Analysis modules compute; this module only draws.  Text is drawn as typed (no
math text: names from files may hold ``$``).  Every function returns a
:class:`matplotlib.figure.Figure` built without pyplot, so plotting works
headless and never touches a global figure registry.  Pass ``ax`` to draw
into an existing axes instead.
"""

from __future__ import annotations

import atexit
import functools
import importlib
import io
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import lazy_loader
import numpy as np
from platformdirs import user_cache_dir

from .criteria.axes import RIDE_AXES, TRANSLATIONAL_AXES

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure


def _usable_folder(path: Path) -> bool:
    """*path* is a writable folder, or could be made one (its first existing ancestor is a writable folder)."""
    probe = path
    while not probe.exists() and probe != probe.parent:
        if probe.is_symlink():  # a dangling link: mkdir would fail
            return False
        probe = probe.parent
    return probe.is_dir() and os.access(probe, os.W_OK | os.X_OK)


def matplotlib_config_dir(environ=os.environ, home: Path | None = None, platform: str = sys.platform) -> str | None:
    """The folder matplotlib should keep its configuration and font cache in, when its own default is unusable.

    matplotlib uses ``MPLCONFIGDIR``, else ``$XDG_CONFIG_HOME/matplotlib`` or ``~/.config/matplotlib``
    (``~/.matplotlib`` off Linux); when that folder cannot be made (a read-only or missing home, as in a
    sandbox) it warns on stderr, on every run, and uses a temporary folder.  symride then names a folder
    instead: ``matplotlib`` in symride's per-user cache folder when that is usable, else a temporary folder
    of its own (removed at exit).  None when ``MPLCONFIGDIR`` is set or matplotlib's default is usable.
    """
    if environ.get("MPLCONFIGDIR"):
        return None
    home = Path(home) if home is not None else Path(environ.get("HOME") or os.path.expanduser("~"))
    if platform.startswith(("linux", "freebsd")):
        base = Path(environ["XDG_CONFIG_HOME"]) if environ.get("XDG_CONFIG_HOME") else home / ".config"
        default = base / "matplotlib"
    else:
        default = home / ".matplotlib"
    if _usable_folder(default):
        return None
    try:
        ours = Path(user_cache_dir("symride", appauthor=False)) / "matplotlib"
    except (OSError, KeyError, RuntimeError):
        ours = None
    if ours is not None and _usable_folder(ours):
        return str(ours)
    folder = tempfile.mkdtemp(prefix="symride-matplotlib-")
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    return folder


_MPL_DIR = matplotlib_config_dir()
if _MPL_DIR is not None:  # before matplotlib is first imported: it reads this then
    os.environ["MPLCONFIGDIR"] = _MPL_DIR

# matplotlib is imported on first plot, not when symride is (start-up time of the CLI)
matplotlib = lazy_loader.load("matplotlib")


def _new_figure(**options) -> Figure:
    """A pyplot-free matplotlib Figure (importing matplotlib.figure on first use)."""
    return importlib.import_module("matplotlib.figure").Figure(**options)


from .criteria.iso2631_1985 import boundary_psd, flat_level


def _as_typed(plot):
    """Draw every text a plot function creates as typed: titles, labels and legends are built from file,
    model, set and excitation names, and a ``$`` in one would otherwise start matplotlib's math text (which
    garbles the name or aborts in its parser).  symride's own labels use no math text."""

    @functools.wraps(plot)
    def typed(*args, **kwargs):
        with matplotlib.rc_context({"text.parse_math": False}):
            return plot(*args, **kwargs)

    return typed


def as_typed(fig: Figure) -> Figure:
    """Turn off math-text parsing on every text of *fig* (also those a caller added, such as a suptitle);
    returns *fig*.

    The walk does not make tick labels: an axis' children are its ticks, made on first request (a log
    axis' minor ticks by the dozen: ``fig.findobj`` made them all, a third of a report figure's time),
    so of an axis only its label, its offset text and the ticks it already has are taken; the ticks
    drawing makes are made under :func:`figure_svg`'s ``text.parse_math`` off."""
    text_class = importlib.import_module("matplotlib.text").Text
    axis_class = importlib.import_module("matplotlib.axis").Axis
    stack = [fig]
    while stack:
        artist = stack.pop()
        if isinstance(artist, text_class):
            artist.set_parse_math(False)
        if isinstance(artist, axis_class):
            made = [t for kind in ("majorTicks", "minorTicks") for t in vars(artist).get(kind, ())]
            stack.extend([artist.label, artist.offsetText, *made])
            continue
        stack.extend(artist.get_children())
    return fig


__all__ = [
    "as_typed",
    "matplotlib_config_dir",
    "plot_transmissibility",
    "plot_modes",
    "plot_psd",
    "plot_excitation",
    "plot_ride_psd",
    "plot_ride_bands",
    "plot_eqlin",
    "plot_linearized_vs_integrated",
    "plot_force_traces",
    "plot_psd_comparison",
    "plot_overlay",
    "plot_speed_ride",
    "plot_driving_point",
    "figure_svg",
    "with_peak",
]


def with_peak(f, y, frequency: float, value: float) -> tuple[np.ndarray, np.ndarray]:
    """A sampled curve ``(f, y)`` with its refined peak ``(frequency, value)`` in it, so that the curve drawn
    reaches the maximum printed beside it (grids sample a lightly damped peak's flank); unchanged when the
    peak is already a point of it, or not finite.

    Examples
    --------
    >>> [a.tolist() for a in with_peak([1.0, 2.0, 3.0], [1.0, 3.0, 2.0], 2.2, 3.5)]
    [[1.0, 2.0, 2.2, 3.0], [1.0, 3.0, 3.5, 2.0]]
    """
    f, y = np.asarray(f, dtype=float), np.asarray(y, dtype=float)
    if not (math.isfinite(frequency) and math.isfinite(value)) or np.any(f == frequency):
        return f, y
    k = int(np.searchsorted(f, frequency))
    return np.insert(f, k, frequency), np.insert(y, k, value)


#: fixed margins of symride's figures, inches: left, right, bottom, top (single axes), top (panel grid),
#: and the gaps between panels (horizontal, vertical).  A fixed layout renders about twice as fast as
#: matplotlib's constrained layout and the labels are sized for it.
MARGINS = {"left": 0.85, "right": 0.2, "bottom": 0.55, "top": 0.45, "top_grid": 0.8, "wspace": 0.95, "hspace": 0.85}


def _fixed_layout(fig, nrows: int, ncols: int, suptitle: bool = False) -> None:
    """Place a figure's grid of axes with the fixed inch margins of :data:`MARGINS`."""
    width, height = fig.get_size_inches()
    m = MARGINS
    top = m["top_grid"] if suptitle else m["top"]
    avail_w = width - m["left"] - m["right"]
    avail_h = height - m["bottom"] - top
    ax_w = max((avail_w - (ncols - 1) * m["wspace"]) / ncols, 0.5)
    ax_h = max((avail_h - (nrows - 1) * m["hspace"]) / nrows, 0.5)
    fig.subplots_adjust(
        left=m["left"] / width,
        right=1 - m["right"] / width,
        bottom=m["bottom"] / height,
        top=1 - top / height,
        wspace=m["wspace"] / ax_w,
        hspace=m["hspace"] / ax_h,
    )


def _axes(ax, size=(6.4, 4.0)):
    if ax is not None:
        return ax.figure, ax
    fig = _new_figure(figsize=size)
    _fixed_layout(fig, 1, 1)
    return fig, fig.add_subplot()


@_as_typed
def plot_transmissibility(response, pairs, ax=None) -> Figure:
    """|H| of each (output, input) pair of a FrequencyResponse, log frequency axis.

    Without *ax*, pairs are grouped by input, one panel per input.
    """
    inputs = list(dict.fromkeys(inp for _, inp in pairs))
    if ax is not None:
        fig, axes = ax.figure, {inp: ax for inp in inputs}
    else:
        cols = min(len(inputs), 2)
        rows = -(-len(inputs) // cols)
        fig = _new_figure(figsize=(6.4 if cols == 1 else 10.0, 3.2 * rows + 0.9))
        _fixed_layout(fig, rows, cols, suptitle=True)
        grid = fig.subplots(rows, cols, squeeze=False, sharex=True)
        flat = list(grid.ravel())
        axes = dict(zip(inputs, flat))
        for extra in flat[len(inputs) :]:
            extra.set_visible(False)
        fig.suptitle(response.model)
    units: dict = {}
    for out, inp in pairs:
        unit = response.ratio_unit(out, inp)
        units.setdefault(inp, set()).add(unit)
        label = f"{out} / {inp}" + ("" if unit == "1" else f" ({unit})")
        axes[inp].plot(response.freqs_hz, response.transmissibility(out, inp), label=label)
    for inp, a in axes.items():
        a.set_xscale("log")
        a.set_xlabel("frequency (Hz)")
        a.tick_params(labelbottom=True)  # every panel of a grid keeps its frequency labels
        kinds = units.get(inp, {"1"})
        if kinds == {"1"}:
            a.set_ylabel("transmissibility |H| (-)")
            a.axhline(1.0, color="0.6", lw=0.8, ls=":")
        else:
            a.set_ylabel("|H| (" + ", ".join(sorted(k if k != "1" else "-" for k in kinds)) + ")")
        a.set_title(f"input {inp}", fontsize="medium")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize="small")
    return fig


@_as_typed
def plot_modes(result, ax=None) -> Figure:
    """Kinetic-energy share of each coordinate, one bar group per mode."""
    fig, ax = _axes(ax)
    n_modes = len(result)
    coords = result.coordinates
    width = 0.8 / max(len(coords), 1)
    x = np.arange(n_modes)
    for j, c in enumerate(coords):
        ax.bar(x + j * width, [m.energy_fractions[j] for m in result], width, label=c)
    ax.set_xticks(x + 0.4 - width / 2, [f"{m.frequency_hz:.3g} Hz" for m in result])
    ax.set_ylabel("kinetic energy share")
    ax.set_title(f"{result.model}: modes")
    ax.legend(fontsize="small", ncol=2)
    return fig


@_as_typed
def plot_psd(response, outputs, ax=None) -> Figure:
    """Log-log auto-spectra of a PSDResponse's outputs."""
    fig, ax = _axes(ax)
    for name in outputs:
        s = response.psd(name)
        ax.loglog(response.freqs_hz, np.where(s > 0, s, np.nan), label=name)
    _log_ylim(ax, [response.psd(name) for name in outputs])
    ax.set_xlabel("frequency (Hz)")
    units = sorted({response.units[response.outputs.index(name)] for name in outputs})
    ax.set_ylabel(f"{response.quantity} PSD ({', '.join(units)})")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(response.model)
    ax.legend(fontsize="small")
    return fig


def _log_ylim(ax, arrays, decades: float = 8.0) -> None:
    """Bottom of a log axis at the smallest positive value, at most *decades* below the largest."""
    positive = np.concatenate([np.asarray(a, dtype=float).ravel() for a in arrays])
    positive = positive[np.isfinite(positive) & (positive > 0)]
    if positive.size:
        top = float(positive.max())
        ax.set_ylim(max(float(positive.min()), top * 10.0**-decades) / 2, top * 2)


_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")


def _decade_label(value: float, _pos=None) -> str:
    """A log-axis label without math text: ``0.1``, ``10``, ``10\u207b\u2076``."""
    if value <= 0:
        return ""
    exponent = int(round(np.log10(value)))
    if -3 <= exponent <= 4:
        return f"{value:g}"
    return "10" + str(exponent).translate(_SUPERSCRIPT)


def _plain_log_ticks(fig) -> None:
    """Log axes labelled in plain text (math-text parsing of tick labels is most of a figure's render time)."""
    ticker = importlib.import_module("matplotlib.ticker")
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_scale() == "log":
                axis.set_major_formatter(ticker.FuncFormatter(_decade_label))
                axis.set_minor_formatter(ticker.LogFormatter(labelOnlyBase=False, minor_thresholds=(1, 0.4)))


def figure_svg(fig: Figure) -> str:
    """The figure as an inline SVG string (no XML declaration), for HTML reports.

    Text stays text (titles and labels are searchable, the SVG is smaller), log axes are labelled
    without math text, and element ids come from a fixed hash salt, so the same figure gives the same
    bytes in every run.
    """
    _plain_log_ticks(fig)
    as_typed(fig)
    buf = io.StringIO()
    # texts made while drawing (tick labels) are taken as typed too
    with matplotlib.rc_context({"svg.hashsalt": "symride", "svg.fonttype": "none", "text.parse_math": False}):
        fig.savefig(buf, format="svg", metadata={"Date": None})
    text = buf.getvalue()
    start = text.find("<svg")
    return text[start:] if start >= 0 else text


@_as_typed
def plot_excitation(psd, axes, ax=None) -> Figure:
    """Log-log auto-spectra of an excitation PSD."""
    fig, ax = _axes(ax)
    for name in axes:
        ax.loglog(
            psd.freqs_hz, np.where(psd.auto[name] > 0, psd.auto[name], np.nan), label=f"{name} [{psd.units[name]}]"
        )
    _log_ylim(ax, [psd.auto[name] for name in axes])
    ax.set_xlabel("frequency (Hz)")
    units = sorted({psd.units[name] for name in axes})
    ax.set_ylabel(f"{psd.quantity} PSD ({', '.join(units)})")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(psd.name)
    ax.legend(fontsize="small")
    return fig


def _translational(assessment):
    """(axis, result, 1985 criterion axis or None) for every excited axis."""
    return [
        (a, r, RIDE_AXES[a].criterion if a in TRANSLATIONAL_AXES else None)
        for a, r in assessment.axes.items()
        if r.excited
    ]


def _panel_grid(n_panels: int, row_height: float):
    """A figure with n_panels axes in two columns; unused axes hidden."""
    cols = min(max(n_panels, 1), 2)
    nrows = -(-max(n_panels, 1) // cols)
    fig = _new_figure(figsize=(6.4 if cols == 1 else 10.0, row_height * nrows + 0.9))
    _fixed_layout(fig, nrows, cols, suptitle=True)
    flat = list(fig.subplots(nrows, cols, squeeze=False).ravel())
    for extra in flat[n_panels:]:
        extra.set_visible(False)
    return fig, flat


#: at most this many curves get a legend entry in an overlay panel (the rest are drawn unlabelled)
MAX_LEGEND = 12


@_as_typed
def plot_overlay(panels, title: str) -> Figure:
    """The same quantity across variants: one log-log panel per entry of *panels*.

    *panels* maps a panel title to ``{"ylabel": str, "curves": {label: (f, y)}}``.
    """
    fig, flat = _panel_grid(len(panels), 3.4)
    for ax, (name, panel) in zip(flat, panels.items()):
        arrays = []
        for k, (label, (f, y)) in enumerate(panel["curves"].items()):
            y = np.asarray(y, dtype=float)
            ax.loglog(f, np.where(y > 0, y, np.nan), lw=1.0, label=label if k < MAX_LEGEND else None)
            arrays.append(y)
        _log_ylim(ax, arrays)
        ax.set_title(name)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(panel["ylabel"])
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="xx-small")
    fig.suptitle(title)
    return fig


@_as_typed
def plot_ride_psd(assessment, hours) -> Figure:
    """Operator acceleration PSD per axis against ISO 2631 (1985) FDP PSD equivalents."""
    rows = _translational(assessment)
    fig, flat = _panel_grid(len(rows), 3.3)
    for ax, (axis, r, crit) in zip(flat, rows):
        f, psd = (r.freqs_hz, r.psd) if r.peak is None else with_peak(r.freqs_hz, r.psd, r.peak.frequency, r.peak.value)
        ax.loglog(f, np.where(psd > 0, psd, np.nan), color="C0", label=f"{r.output}")
        limits = [r.psd]
        if crit is not None:
            fb = np.geomspace(1.0, 80.0, 60)
            for k, h in enumerate(hours):
                ax.loglog(fb, boundary_psd(crit, h, fb), color=f"C{k + 1}", ls="--", lw=0.9, label=f"FDP {h:g} h")
                limits.append(boundary_psd(crit, h, fb))
        _log_ylim(ax, limits)
        ax.set_title(f"{axis}")
        ax.set_xlabel("frequency (Hz)")
        ax.tick_params(labelbottom=True)
        ax.set_ylabel(f"PSD ({r.unit})")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="x-small")
    fig.suptitle(f"{assessment.model} ({assessment.parameter_set}) under {assessment.excitation}")
    return fig


@_as_typed
def plot_ride_bands(assessment, hours) -> Figure:
    """Weighted one-third-octave band rms per axis against the FDP flat levels."""
    rows = _translational(assessment)
    fig, flat = _panel_grid(len(rows), 3.0)
    for ax, (axis, r, crit) in zip(flat, rows):
        x = np.arange(r.band_centres_hz.size)
        ax.bar(x, np.nan_to_num(r.weighted_band_rms), color="C0", label="weighted band rms")
        ax.set_xticks(x, [f"{c:g}" for c in r.band_centres_hz], rotation=90, fontsize="x-small")
        if crit is not None:
            for k, h in enumerate(hours):
                ax.axhline(flat_level(crit, h), color=f"C{k + 1}", ls="--", lw=0.9, label=f"FDP {h:g} h")
        ax.set_title(axis)
        ax.set_xlabel("one-third-octave centre (Hz)")
        ax.set_ylabel(f"rms ({'m/s^2' if crit else 'rad/s^2'})")
        ax.legend(fontsize="x-small")
    fig.suptitle(f"{assessment.model} ({assessment.parameter_set}) under {assessment.excitation}")
    return fig


@_as_typed
def plot_eqlin(result, outputs, ax=None) -> Figure:
    """Transmissibility of an equivalent linearization; locked frequencies shaded."""
    fig, ax = _axes(ax)
    for k, name in enumerate(outputs):
        ax.plot(result.freqs_hz, result.transmissibility(name), color=f"C{k}", label=f"{name} / {result.input}")
        stable = [(b.freq_hz, b.transmissibility[name]) for b in result.branches if b.stable]
        unstable = [(b.freq_hz, b.transmissibility[name]) for b in result.branches if not b.stable]
        if stable:
            ax.plot(*zip(*stable), "o", color=f"C{k}", ms=3, label=f"{name}: stable branches (jump)")
        if unstable:
            ax.plot(*zip(*unstable), "x", color=f"C{k}", ms=4, label=f"{name}: unstable branch")
    if result.locked.size and np.any(result.locked[:, 0]):
        band = result.lockup_band()
        ax.axvspan(band[0], band[1], color="0.9", label="friction lock-up")
    ax.set_xscale("log")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("transmissibility |H|")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"{result.model}: equivalent linearization, {result.amplitude:g} m/s^2")
    ax.legend(fontsize="small")
    return fig


@_as_typed
def plot_linearized_vs_integrated(curves, points, title, ax=None) -> Figure:
    """Linearized transmissibility curves (label -> (f, T)) with integrated points (label -> (f, T))."""
    fig, ax = _axes(ax)
    for k, (label, (f, t)) in enumerate(curves.items()):
        ax.plot(f, t, color=f"C{k}", label=f"{label} (linearized)")
        if label in points:
            fp, tp = points[label]
            ax.plot(fp, tp, "o", color=f"C{k}", ms=4, label=f"{label} (integrated)")
    ax.set_xscale("log")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("transmissibility (first harmonic)")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(title)
    ax.legend(fontsize="x-small")
    return fig


@_as_typed
def plot_force_traces(period, inertia, spring, damper_index, title, ax=None) -> Figure:
    """Inertia, spring and damper forces over one period of a SimulationResult (Figs. 7.4-7.15)."""
    fig, ax = _axes(ax)
    t = period.t - period.t[0]
    ax.plot(t, inertia, label="inertia M z1''")
    ax.plot(t, spring, label="spring")
    ax.plot(t, period.forces[:, damper_index], label="damper")
    if period.on.size:
        on = period.on[:, 0]
        ax.fill_between(t, 0, 1, where=~on, transform=ax.get_xaxis_transform(), color="0.92", label="damper off")
    ax.set_xlabel("time in the period (s)")
    ax.set_ylabel("force (N)")
    ax.grid(True, alpha=0.3)
    ax.set_title(title)
    ax.legend(fontsize="x-small")
    return fig


@_as_typed
def plot_psd_comparison(curves, title, ylabel="acceleration PSD ((m/s^2)^2/Hz)", ax=None) -> Figure:
    """Several spectra (label -> (f, S)) on log-log axes."""
    fig, ax = _axes(ax)
    for label, (f, s) in curves.items():
        s = np.asarray(s, dtype=float)
        ax.loglog(f, np.where(s > 0, s, np.nan), label=label)
    _log_ylim(ax, [s for _, s in curves.values()])
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(title)
    ax.legend(fontsize="small")
    return fig


@_as_typed
def plot_tornado(sensitivities, title, ax=None) -> Figure:
    """Horizontal bars of normalised sensitivities d ln(metric) / d ln(parameter), largest |value| on top."""
    items = sorted(sensitivities.items(), key=lambda kv: abs(kv[1]))
    fig, ax = _axes(ax, size=(6.4, max(2.0, 0.45 * len(items) + 1.2)))
    names = [k for k, _ in items]
    values = [v for _, v in items]
    ax.barh(range(len(items)), values, color=["tab:red" if v > 0 else "tab:blue" for v in values])
    ax.set_yticks(range(len(items)), names)
    ax.axvline(0.0, color="black", lw=0.8)
    ax.set_xlabel("d ln(metric) / d ln(parameter) (-)")
    ax.set_ylabel("parameter")
    ax.set_title(title)
    return fig


@_as_typed
def plot_convergence(history, title, ylabel="best feasible objective", ax=None) -> Figure:
    """Best feasible objective against the number of evaluations (step plot)."""
    fig, ax = _axes(ax)
    if history:
        n, f = zip(*history)
        ax.step(n, f, where="post")
    ax.set_xlabel("objective evaluations (-)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.4)
    return fig


@_as_typed
def plot_pareto(points, references, title, xlabel, ylabel, ax=None) -> Figure:
    """A front (line and dots) with reference designs marked."""
    fig, ax = _axes(ax)
    if points:
        x, y = zip(*sorted(points))
        ax.plot(x, y, "o-", label="front (epsilon-constraint optima)")
    for (label, (x, y)), marker in zip(references.items(), "s^DvP"):
        ax.plot([x], [y], marker, ms=8, label=label)
    ax.set_xlabel(f"{xlabel} (SI units)")
    ax.set_ylabel(f"objective: {ylabel}")
    ax.set_title(title)
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize="small")
    return fig


@_as_typed
def plot_speed_ride(sweep, ax=None) -> Figure:
    """ISO 2631-1:1997 weighted rms of each translational axis and the health vector sum against speed."""
    fig, ax = _axes(ax)
    kmh = np.asarray(sweep.speeds) * 3.6
    for k, axis in enumerate(a for a in sweep.axes if a in TRANSLATIONAL_AXES):
        ax.plot(kmh, sweep.weighted_rms(axis), marker="o", ms=3, color=f"C{k}", label=f"{axis} (weighted)")
    ax.plot(kmh, sweep.vector_sum, color="k", lw=1.6, label="health vector sum")
    ax.set_xlabel("speed (km/h)")
    ax.set_ylabel("weighted rms acceleration (m/s^2)")
    ax.set_title(f"{sweep.model} ({sweep.parameter_set}) under {sweep.excitation}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small")
    return fig


@_as_typed
def plot_driving_point(result, ax=None, band=None) -> Figure:
    """Apparent mass magnitude (and its phase on a second axis) against frequency; *band* ``(freqs, low, high,
    label)`` (kg) is shaded behind it (a target range)."""
    fig, ax = _axes(ax)
    f = result.freqs_hz
    if band is not None:
        bf, low, high, label = band
        ax.fill_between(bf, low, high, color="C2", alpha=0.2, lw=0, label=label)
    ax.semilogx(f, np.abs(result.apparent_mass), color="C0", label="|apparent mass|")
    ax.axhline(result.static_mass, color="0.5", ls="--", lw=0.9, label="static (rigid) mass")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("apparent mass (kg)")
    ax.set_title(f"{result.model}: driving point at {result.input}")
    ax.grid(True, which="both", alpha=0.3)
    twin = ax.twinx()
    twin.semilogx(f, np.degrees(np.angle(result.apparent_mass)), color="C1", lw=0.9, label="phase")
    twin.set_ylabel("phase (deg)")
    ax.legend(fontsize="x-small", loc="upper right")
    return fig
