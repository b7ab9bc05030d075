"""Parameter sweeps: the thesis' one-at-a-time sensitivity studies, full grids and named variants.

:func:`sweep` assesses the operator's ride (:func:`symride.assess_ride`) of
every design of a study and collects, per design:

- per operator axis ``A``: ``A.peak_psd`` and ``A.peak_hz`` (the largest
  acceleration PSD and where it is: the maximum of the continuous curve,
  :attr:`symride.ride.AxisRide.peak`, not a sample of the grid; a
  near-undamped mode it sits on puts a warning in the design's
  ``warnings``), ``A.rms``, ``A.weighted_rms`` (ISO
  2631-1:1997), ``A.exposure_hours`` (ISO 2631 (1985) FDP allowable
  exposure, translational axes; NaN when even 1 min is exceeded, inf below
  the 24 h boundary), ``A.seat`` (SEAT, where the floor is known) and
  ``A.NAME`` for every other numeric ``axis`` criterion of the criteria table
  (:mod:`symride.criteria.table`: ``A.vdv``, ``A.msdv``, ...; one that does
  not apply is left out);
- ``vector_sum``, ``vdv_estimate`` (1997, the daily exposure *hours*) and
  every other numeric ``ride`` criterion (``comfort``; NaN where it does not
  apply);
- per suspension link ``L`` (the model's ``[ride] suspension``):
  ``L.rms_travel`` (rms relative displacement), ``L.peak_travel_psd`` (the
  continuous curve's maximum, as ``A.peak_psd``) and,
  for links with stops, ``L.p_stops``, the probability that the deflection
  reaches the stops at ``+-travel/2`` (the deflection Gaussian with the
  rms travel ``sigma``: :func:`gaussian_exceedance`,
  ``erfc(travel / 2 / (sigma sqrt 2))``);
- per mode of the analysed model (the linearized one for nonlinear seats):
  ``mode.C.hz`` and ``mode.C.zeta``, ``C`` its dominant coordinate.

Designs are built from the model's parameter set: ``vary={"Kz": [7e3,
8.5e3, 1e4]}`` varies each parameter alone from the set (the thesis'
studies, the set itself first as the base design), ``grid=True`` takes every
combination, ``variants={"soft": {"Kz": 6e3}}`` names designs.  Evaluations
run on an executor (:mod:`symride.design.executor`): the same numbers
serially, on processes or on Dask.

The result, :class:`SweepResult`, is a table (:meth:`~SweepResult.table`,
CSV and JSON export), PSD families (:meth:`~SweepResult.plot`) and normalised
local sensitivities ``d ln(metric) / d ln(parameter)`` at the base design
(:meth:`~SweepResult.sensitivities`, :meth:`~SweepResult.plot_tornado`).
"""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import plotting
from .._io import csv_text, excerpt, write_text_atomic
from ..criteria.axes import is_rotational
from ..criteria.table import CRITERIA, check_criteria
from ..errors import SymrideError
from ..excitation.library import get_excitation
from ..excitation.spectrum import PSD
from ..laws import law_physics
from ..model import Model
from ..registry import load
from ..ride import assess_ride
from ..symbolic.quantities import plain_number
from .executor import Executor, get_executor

__all__ = [
    "Variant",
    "SweepResult",
    "SweepError",
    "sweep",
    "one_at_a_time",
    "full_grid",
    "evaluate_design",
    "gaussian_exceedance",
    "MAX_DESIGNS",
]

#: the most designs one sweep evaluates
MAX_DESIGNS = 10_000
#: the most values one parameter takes in a sweep
MAX_VALUES = 1000


class SweepError(SymrideError, ValueError):
    """A sweep is malformed: unknown parameters, bad values, too many designs."""


@dataclass(frozen=True)
class Variant:
    """One design of a study: a label, its overrides of the parameter set, and (one-at-a-time rows) the
    parameter it varies and the value it takes."""

    label: str
    overrides: Mapping[str, float] = field(default_factory=dict)
    varies: str | None = None
    value: float | None = None


def _check_values(values: Mapping[str, Sequence[float]]) -> dict[str, list[float]]:
    problems, out = [], {}
    for name, vals in values.items():
        if not isinstance(vals, (str, bytes)) and isinstance(vals, Iterable):
            vals = list(vals)
        if not isinstance(vals, list) or not all(plain_number(v) for v in vals):
            problems.append(f"{name}: values must be numbers (not booleans or text), got {excerpt(repr(vals))}")
            continue
        vals = [float(v) for v in vals]
        if not vals or len(vals) > MAX_VALUES:
            problems.append(f"{name}: 1 to {MAX_VALUES} values, got {len(vals)}")
        elif not all(math.isfinite(v) for v in vals):
            problems.append(f"{name}: values must be finite, got {vals}")
        else:
            out[str(name)] = vals
    if problems:
        raise SweepError(problems)
    return out


def one_at_a_time(values: Mapping[str, Sequence[float]], base: bool = True) -> list[Variant]:
    """The base design (when *base*), then each parameter alone at each of its values.

    Examples
    --------
    >>> [v.label for v in one_at_a_time({"Kz": [7000, 10000], "Cz": [200]})]
    ['base', 'Kz = 7000', 'Kz = 10000', 'Cz = 200']
    """
    vals = _check_values(values)
    out = [Variant("base")] if base else []
    for name, vs in vals.items():
        out += [Variant(f"{name} = {v:g}", {name: v}, name, v) for v in vs]
    return out


def full_grid(values: Mapping[str, Sequence[float]]) -> list[Variant]:
    """Every combination of the parameters' values.

    Examples
    --------
    >>> [v.label for v in full_grid({"Kz": [7000, 10000], "Cz": [200, 800]})]
    ['Kz = 7000, Cz = 200', 'Kz = 7000, Cz = 800', 'Kz = 10000, Cz = 200', 'Kz = 10000, Cz = 800']
    """
    vals = _check_values(values)
    n = math.prod(len(v) for v in vals.values())
    if n > MAX_DESIGNS:
        raise SweepError(f"the grid has {n} designs; a sweep takes at most {MAX_DESIGNS}")
    names = list(vals)
    return [
        Variant(", ".join(f"{k} = {x:g}" for k, x in zip(names, combo)), dict(zip(names, combo)))
        for combo in itertools.product(*vals.values())
    ]


@dataclass(frozen=True)
class _Task:
    model: object  # a Model (serial) or a bundled name / file path (any executor)
    set: str
    overrides: Mapping[str, float]
    excitation: object  # name, path or PSD
    method: str
    hours: float
    n_freq: int
    criteria: tuple | None = None


def evaluate_design(task: _Task) -> dict:
    """Metrics and operator spectra of one design (runs on any executor: the task is picklable when its
    model is a name or path)."""
    model = task.model if isinstance(task.model, Model) else load(task.model)
    r = assess_ride(
        model,
        task.excitation,
        task.set,
        params=task.overrides,
        hours=task.hours,
        n_freq=task.n_freq,
        method=task.method,
        criteria=task.criteria,
    )
    m: dict = {}
    spectra = {}
    freqs = np.empty(0)
    for axis, a in r.axes.items():
        m[f"{axis}.peak_psd"] = float(a.peak.value)
        m[f"{axis}.peak_hz"] = float(a.peak.frequency)
        m[f"{axis}.rms"] = a.rms
        exposure = (
            {}
            if a.exposure is None
            else {f"{axis}.exposure_hours": math.nan if a.exposure.hours is None else float(a.exposure.hours)}
        )
        for name, value in a.criteria.items():  # the table's numeric criteria (None: does not apply)
            if CRITERIA[name].numeric and value is not None:
                m[f"{axis}.{name}"] = value
            if name == "weighted_rms":  # where it always was: after the weighted rms
                m |= exposure
        m |= exposure
        spectra[axis] = a.psd
        freqs = a.freqs_hz
    for name, value in r.criteria.items():
        if CRITERIA[name].numeric:
            m[name] = math.nan if value is None else value
    stops = _stop_travels(model, task.set, task.overrides)
    for link, (_, _d, rms, _unit) in r.relative_displacement.items():
        m[f"{link}.rms_travel"] = rms
        m[f"{link}.peak_travel_psd"] = float(r.relative_displacement_peaks[link].value)
        if link in stops:
            m[f"{link}.p_stops"] = gaussian_exceedance(stops[link], rms)
    seen: dict = {}
    for mode in r.modes or ():
        if mode.kind == "rigid":
            continue
        seen[mode.coordinate] = seen.get(mode.coordinate, 0) + 1
        key = mode.coordinate if seen[mode.coordinate] == 1 else f"{mode.coordinate}#{seen[mode.coordinate]}"
        m[f"mode.{key}.hz"] = float(mode.frequency_hz)
        m[f"mode.{key}.zeta"] = float(mode.damping_ratio)
    return {
        "metrics": m,
        "spectra": spectra,
        "freqs_hz": freqs,
        "warnings": list(r.warnings),
        "method": r.method,
        "excitation": r.excitation,
    }


def gaussian_exceedance(a: float, sigma: float) -> float:
    """``P(|x| > a)`` for a zero-mean Gaussian *x* of standard deviation *sigma*: ``erfc(a / (sigma sqrt 2))``.

    The probability that a link's deflection (rms *sigma*) reaches stops at ``+-a``; 0 for a link that does
    not move (*sigma* 0) and 1 for stops engaged at rest (*a* 0).

    Examples
    --------
    >>> round(gaussian_exceedance(0.050, 0.0163), 4)     # 16.3 mm rms against +-50 mm stops
    0.0022
    >>> round(gaussian_exceedance(1.0, 1.0), 4)           # one sigma: 1 - 0.6827
    0.3173
    """
    if not sigma > 0:
        return 0.0 if a > 0 else 1.0
    return math.erfc(a / (sigma * math.sqrt(2)))


def _stop_travels(model: Model, set_name: str, overrides) -> dict:
    """Half-travel of every link with stops: the deflection ``travel / 2`` at which they engage."""
    num = model.numeric(set_name, **overrides)
    engaging = ((law.link, law_physics(num, law).engages_at) for law in num.nonlinear_laws)
    return {link: at for link, at in engaging if at is not None}


@dataclass(frozen=True)
class SweepResult:
    """The designs of a sweep and what each gives (see the module notes for the metric names).

    Attributes
    ----------
    model, set, excitation, method : str
    variants : list of :class:`Variant`
    metrics : list of dict, one per variant: metric name -> float
    freqs_hz : array; spectra : list of dict axis -> operator acceleration PSD (one per variant)
    warnings : list of list of str (light damping, per variant)
    base : dict parameter -> value of the parameter set (for the varied parameters)
    """

    model: str
    set: str
    excitation: str
    method: str
    variants: list
    metrics: list
    freqs_hz: np.ndarray
    spectra: list
    warnings: list
    base: dict

    @property
    def metric_names(self) -> list[str]:
        """Every metric some design has, in first-seen order."""
        names: dict = {}
        for m in self.metrics:
            names.update(dict.fromkeys(m))
        return list(names)

    def column(self, metric: str) -> np.ndarray:
        """One metric over the designs (NaN where a design lacks it)."""
        if metric not in self.metric_names:
            raise SweepError(f"unknown metric {metric!r} (valid: {', '.join(self.metric_names)})")
        return np.array([m.get(metric, math.nan) for m in self.metrics], dtype=float)

    def table(self) -> list[dict]:
        """One row per design: label, varies, value, the overrides and every metric."""
        return [
            {"label": v.label, "varies": v.varies, "value": v.value, "overrides": dict(v.overrides), **m}
            for v, m in zip(self.variants, self.metrics)
        ]

    def to_csv(self, path: str | Path | None = None) -> str:
        """The table as CSV (one column per metric; overrides as ``NAME=VALUE`` pairs); written atomically
        to *path* when given."""
        names = self.metric_names
        text = csv_text(
            ["label", "varies", "value", "overrides", *names],
            [
                [
                    v.label,
                    v.varies or "",
                    v.value,
                    " ".join(f"{k}={x!r}" for k, x in v.overrides.items()),
                    *[_csv_number(m.get(n, math.nan)) for n in names],
                ]
                for v, m in zip(self.variants, self.metrics)
            ],
        )
        if path is not None:
            write_text_atomic(path, text)
        return text

    def as_dict(self) -> dict:
        """JSON-ready (NaN and infinities as null, the spectra left out)."""
        return {
            "model": self.model,
            "set": self.set,
            "excitation": self.excitation,
            "method": self.method,
            "base": self.base,
            "metric_names": self.metric_names,
            "rows": [{k: _json_value(x) for k, x in row.items()} for row in self.table()],
            "warnings": self.warnings,
            "sensitivities": {p: {k: _json_value(x) for k, x in s.items()} for p, s in self.sensitivities().items()},
        }

    def to_json(self, path: str | Path | None = None) -> str:
        text = json.dumps(self.as_dict(), indent=1, allow_nan=False)
        if path is not None:
            write_text_atomic(path, text)
        return text

    def sensitivities(self, metrics: Sequence[str] | None = None) -> dict[str, dict[str, float]]:
        """Normalised local sensitivities ``d ln(metric) / d ln(parameter)`` at the base design.

        For each parameter varied alone (one-at-a-time rows) whose base value is positive: a central
        difference over the nearest values below and above the base, or a one-sided one against the
        base design when the values lie on one side (none for a parameter varied only at its base
        value).  NaN where a metric is not positive.  Needs the
        base design (``vary`` sweeps include it).
        """
        names = list(metrics) if metrics is not None else self.metric_names
        unknown = [n for n in names if n not in self.metric_names]
        if unknown:
            raise SweepError(
                f"unknown metric(s) {', '.join(repr(n)[:40] for n in unknown[:5])} "
                f"(valid: {', '.join(self.metric_names)})"
            )
        try:
            b = next(i for i, v in enumerate(self.variants) if not v.overrides)
        except StopIteration:
            return {}
        out = {}
        for p, p0 in self.base.items():
            rows = [(v.value, i) for i, v in enumerate(self.variants) if v.varies == p and v.value > 0]
            if not rows or not p0 > 0:
                continue
            below = max((r for r in rows if r[0] < p0), default=None)
            above = min((r for r in rows if r[0] > p0), default=None)
            if below is None and above is None:  # varied only at its base value: no slope to take
                continue
            if below and above:
                (x1, i1), (x2, i2) = below, above
            else:
                (x1, i1), (x2, i2) = ((p0, b), above) if above else (below, (p0, b))
            out[p] = {
                n: _log_slope(self.metrics[i1].get(n, math.nan), self.metrics[i2].get(n, math.nan), x1, x2)
                for n in names
            }
        return out

    def plot(self, axis: str | None = None, ax=None):
        """The operator acceleration PSDs of *axis* (default: the first), one curve per design; returns the
        figure."""
        axes = list(self.spectra[0]) if self.spectra else []
        axis = axis or (axes[0] if axes else None)
        if axis not in axes:
            raise SweepError(f"unknown axis {axis!r} (valid: {', '.join(axes)})")
        # each design's curve with its peak (peak_hz, peak_psd) in it: the drawn peak is the tabulated one
        curves = {
            v.label: plotting.with_peak(
                self.freqs_hz, s[axis], m.get(f"{axis}.peak_hz", math.nan), m.get(f"{axis}.peak_psd", math.nan)
            )
            for v, s, m in zip(self.variants, self.spectra, self.metrics)
        }
        unit = "(rad/s^2)^2/Hz" if is_rotational(axis) else "(m/s^2)^2/Hz"
        return plotting.plot_psd_comparison(
            curves,
            f"{self.model}: {axis} acceleration PSD ({self.excitation})",
            ylabel=f"{axis} acceleration PSD ({unit})",
            ax=ax,
        )

    def plot_tornado(self, metric: str, ax=None):
        """Bars of ``d ln(metric) / d ln(parameter)`` per parameter, largest on top; returns the figure."""
        if metric not in self.metric_names:
            raise SweepError(f"unknown metric {metric!r} (valid: {', '.join(self.metric_names)})")
        s = {p: v[metric] for p, v in self.sensitivities([metric]).items() if math.isfinite(v[metric])}
        return plotting.plot_tornado(s, f"{self.model}: sensitivity of {metric}", ax=ax)


def _log_slope(m1, m2, x1, x2) -> float:
    if not (m1 > 0 and m2 > 0 and math.isfinite(m1) and math.isfinite(m2)):
        return math.nan
    return (math.log(m2) - math.log(m1)) / (math.log(x2) - math.log(x1))


def _json_value(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _csv_number(x: float) -> float | None:
    return None if isinstance(x, float) and math.isnan(x) else float(x)


def sweep(
    model: str | Model,
    excitation: str | PSD,
    set: str = "nominal",
    /,
    *,
    params: Mapping[str, float] | None = None,
    vary: Mapping[str, Sequence[float]] | None = None,
    grid: bool = False,
    variants: Mapping[str, Mapping[str, float]] | None = None,
    method: str = "auto",
    hours: float = 8.0,
    n_freq: int = 400,
    executor: str | Executor | None = None,
    progress: Callable | None = None,
    criteria: Sequence[str] | None = None,
    **executor_options,
) -> SweepResult:
    """Evaluate a family of designs of *model* under *excitation*.

    Parameters
    ----------
    model : str or Model
        A bundled model name, a model file path, or a :class:`~symride.Model` (which runs on the serial
        executor only, unless it was loaded from a file: the other executors load that file again).
    excitation : str or PSD
        An excitation name, a PSD file path or a :class:`~symride.excitation.spectrum.PSD`.
    set : str
        The parameter set the designs start from (default ``"nominal"``); positional only.
    params : mapping of str to float, optional
        Parameter values over the set's, ``{name: value}`` (SI), for every design (the base design's
        values; *vary* and *variants* change them further).
    vary : mapping of str to sequence of float, optional
        Parameter -> values (SI, 1 to 1000 finite numbers each): each parameter alone at each of its
        values, from the set (the set first, as the base design), or with *grid* every combination.
    grid : bool
        With *vary*, evaluate every combination of the varied parameters' values (a full grid, no base
        design) instead of one parameter at a time (default False); it needs *vary*.
    variants : mapping of str to mapping of str to float, optional
        Design name -> ``{parameter: value}`` overrides, designs of their own (after the *vary* ones).
    method : str
        As :func:`symride.assess_ride` (default ``"auto"``).
    hours : float
        Daily exposure, in hours, as :func:`symride.assess_ride` (default 8).
    n_freq : int
        Number of analysis frequencies of each design's spectra, as :func:`symride.assess_ride` (default
        400).
    executor : str or Executor, optional
        ``"serial"`` (default), ``"processes"``, ``"dask"`` or an :class:`~symride.design.executor.Executor`
        (used as it is, and not closed; a named one is closed when the sweep ends).
    progress : callable, optional
        Called with ``(done, total)`` as designs finish.
    criteria : sequence of str, optional
        Names of numeric criteria of the criteria table to compute (default: every numeric one the method
        can compute; those reading a time history take ``method="simulate"``).
    **executor_options
        Options of the named executor (``workers=``, ``scheduler=``, ``client=``...: its class's
        parameters); none with an :class:`~symride.design.executor.Executor` instance.

    Raises
    ------
    SweepError, UnknownParameterError, ParameterError
        Every problem of every design, before anything is computed.
    CriterionError
        An unknown criterion, a verdict, or one that needs a time history without ``method="simulate"``.

    Examples
    --------
    >>> r = sweep("seat_longitudinal", "silsoe_approx", vary={"Kx": [4000.0, 10000.0]}, n_freq=200)
    >>> [v.label for v in r.variants]
    ['base', 'Kx = 4000', 'Kx = 10000']
    >>> bool(r.column("longitudinal.peak_hz")[2] > r.column("longitudinal.peak_hz")[1])
    True
    """
    chosen = (
        None
        if criteria is None
        else tuple(
            c.name
            for c in check_criteria(
                criteria, numeric=True, needs=None if method == "simulate" else "psd", what="sweep criterion"
            )
        )
    )
    m = model if isinstance(model, Model) else load(model)
    if params is not None and not isinstance(params, Mapping):
        raise SweepError(f"params must be a mapping of parameter name to value, got {type(params).__name__}")
    common = {k: vals[0] for k, vals in _check_values({k: [v] for k, v in (params or {}).items()}).items()}
    designs: list[Variant] = []
    if vary:
        designs += full_grid(vary) if grid else one_at_a_time(vary)
    elif grid:
        raise SweepError("grid=True needs vary={parameter: values}")
    for name, overrides in (variants or {}).items():
        checked = _check_values({k: [v] for k, v in overrides.items()})
        designs.append(Variant(str(name), {k: vals[0] for k, vals in checked.items()}))
    if not designs:
        designs = [Variant("base")]
    if len(designs) > MAX_DESIGNS:
        raise SweepError(f"{len(designs)} designs; a sweep takes at most {MAX_DESIGNS}")
    duplicates = _duplicates([d.label for d in designs])
    if duplicates:
        raise SweepError(f"design labels must be unique, got duplicates: {', '.join(duplicates)}")
    problems = []
    for d in designs:  # validate every design before computing any
        try:
            m.numeric(set, **common, **d.overrides)
        except (SymrideError, ValueError) as exc:
            problems += [f"design {d.label!r}: {p}" for p in getattr(exc, "problems", [str(exc)])]
    if problems:
        raise SweepError(problems)
    ex = get_executor(executor, **executor_options)
    try:  # the executor is closed whatever fails below
        ref: object = m
        if ex.name != "serial":
            source = Path(m.spec.source)
            if not source.is_file():
                raise SweepError(f"model {m.name!r} was not loaded from a file: run it on the serial executor")
            ref = str(source)
        psd = excitation if isinstance(excitation, PSD) else get_excitation(excitation)
        tasks = [
            _Task(ref, set, {**common, **d.overrides}, psd, method, float(hours), int(n_freq), chosen) for d in designs
        ]
        results = ex.map(evaluate_design, tasks, progress)
    finally:
        if not isinstance(executor, Executor):
            ex.close()
    varied = {d.varies for d in designs if d.varies}
    base_values = {**m.values(set), **common}
    return SweepResult(
        m.name,
        set,
        results[0]["excitation"],
        results[0]["method"],
        designs,
        [r["metrics"] for r in results],
        results[0]["freqs_hz"],
        [r["spectra"] for r in results],
        [r["warnings"] for r in results],
        {p: float(base_values[p]) for p in sorted(varied)},
    )


def _duplicates(labels: Sequence[str]) -> list[str]:
    """The labels that occur more than once, sorted."""
    counts: dict = {}
    for x in labels:
        counts[x] = counts.get(x, 0) + 1
    return sorted(x for x, n in counts.items() if n > 1)
