"""Input identification: the floor spectrum that makes known models give known responses.

The thesis reports its results (peak acceleration PSDs of many seat and cab
variants, Tables 5.1-5.3; peak frequencies, levels and exposure times in its
text) but not the measured floor spectra behind them.  :func:`identify_input`
recovers a parametric multi-axis floor spectrum from such statements: each
:class:`ResponseDatum` names a model (or the floor spectrum itself), a
parameter set with overrides, an operator axis or output, and what is
stated: a peak PSD, a peak frequency, a level at a frequency or an allowable
exposure, as a value or a bound.  Each :class:`PeakForm` gives one
excitation axis the form

    S(f) = floor + sum_i A_i exp(-(ln(f / fc_i))^2 / (2 B_i^2)),

resonance peaks (log-normal in frequency) on a floor, axes uncorrelated (the
thesis neglects cross-spectra, sect. 3.3).  The parameters are fitted by
bounded least squares on weighted log residuals (scipy's ``least_squares``,
trust-region reflective, optionally from several seeded starts), each
prediction a ride analysis of the datum's model under the candidate
spectrum (``method``: the Gaussian linearization for nonlinear seats by
default; the thesis used the frequency-dependent one, whose results depend
on the harmonics' spacing, see docs/ride.md).  Data marked ``holdout`` are
left out of the fit and predicted afterwards.  The result reports every
parameter with its standard error (from the Jacobian at the optimum, scaled
by the residual variance), the residual of every datum, the held-out
errors, and the fitted spectrum as a :class:`~symride.excitation.spectrum.PSD`.
:func:`compare_study` evaluates a given spectrum against the same data.

Studies are TOML files (``[[rows]]`` of datum fields); the thesis' Tables
5.1-5.3 and the statements of its text ship as ``TABLE_5_1``, ``TABLE_5_2``,
``TABLE_5_3`` and ``STATEMENTS``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from . import trend_inventory as _inv
from ._io import clip, read_toml_file, toml_entries
from ._names import did_you_mean
from ._random import check_seed
from .analysis.ranges import FIGURE_BAND
from .criteria import iso2631_1985 as iso85
from .criteria.axes import RIDE_AXES, ROTATIONAL_EXCITATION_AXES
from .errors import SymrideError
from .excitation.spectrum import PSD, PSD_UNITS, axis_of_input
from .excitation.timeseries import rms_half_power_spacing
from .nonlinear.gaussian import gaussian_linearization, stochastic_linearization
from .nonlinear.methods import IDENTIFY_METHODS, method_problem, resolve_method
from .registry import load
from .ride import band_assessment

__all__ = ["IdentificationError", "ResponseDatum", "PeakForm", "StudyComparison", "Identification",
           "identify_input", "compare_study", "default_forms", "DEFAULT_FORMS", "read_study", "study_data", "axes_read", "mark_holdout", "peak_value", "peak_frequency",
           "KINDS", "RELATIONS", "FLOOR", "STUDY_UNITS", "SCALES", "thesis_trend_inventory",
           "TABLE_5_1", "TABLE_5_2", "TABLE_5_3", "STATEMENTS", "THESIS_STUDIES"]

#: the thesis' Table 5.1 (translational seats) as a study file
TABLE_5_1 = Path(__file__).parent / "excitation" / "data" / "thesis_table_5_1.toml"
#: the thesis' Table 5.2 (rotational seats), rows read as the models' nominal sets
TABLE_5_2 = Path(__file__).parent / "excitation" / "data" / "thesis_table_5_2.toml"
#: the thesis' Table 5.3 (cab suspensions, with and without seats)
TABLE_5_3 = Path(__file__).parent / "excitation" / "data" / "thesis_table_5_3.toml"
#: what the thesis' text states about the input and the responses (ch. 1, 3, 5-7), each row citing it
STATEMENTS = Path(__file__).parent / "excitation" / "data" / "thesis_statements.toml"
#: the bundled studies by their command-line names
THESIS_STUDIES = {"table5.1": TABLE_5_1, "table5.2": TABLE_5_2, "table5.3": TABLE_5_3, "statements": STATEMENTS}
#: frequency grid of the candidate spectra, Hz
FIT_FREQS = np.geomspace(*FIGURE_BAND, 300)
#: fixed-point tolerance of the Gaussian linearizations inside a fit: the residuals must be smooth far below
#: the finite-difference step of the Jacobian (diff_step 1e-4), or the fit follows the iteration's noise
FIT_RTOL = 1e-10
_BOUNDS_A = (1e-4, 1e3)
_BOUNDS_B = (0.03, 1.0)
_BOUNDS_FLOOR = (1e-6, 1.0)


class IdentificationError(SymrideError, ValueError):
    """A study or a form is malformed, or there are fewer data than parameters."""


#: what a datum states about a spectrum
KINDS = ("peak", "peak_frequency", "level", "exposure")
#: how the stated value bounds the prediction
RELATIONS = ("=", ">", "<")
#: the excitation spectrum itself (``model = "floor"``), axis by axis
FLOOR = "floor"
_FLOOR_AXES = {axis: a.excitation_axis for axis, a in RIDE_AXES.items()}
#: units a study may state its translational acceleration PSDs in (rotational ones are (rad/s^2)^2/Hz)
STUDY_UNITS = ("(m/s^2)^2/Hz", "g^2/Hz")
#: how a study's magnitudes are compared: as stated, or after one free factor for the whole study
SCALES = ("fixed", "free")


@dataclass(frozen=True)
class ResponseDatum:
    """A stated response of a model (or of the floor spectrum itself) under the unknown input.

    Parameters
    ----------
    label : name of the datum in reports
    model : bundled model, reading variant or model file; ``"floor"`` for the excitation spectrum
    axis : operator axis (``vertical``, ``longitudinal``, ``lateral``, ``pitch``, ``roll``)
    value : the stated value, SI units: a PSD (``peak``, ``level``), Hz (``peak_frequency``) or hours
        (``exposure``)
    set, overrides : the parameter set and plain-number overrides
    holdout : left out of the fit, predicted afterwards
    varies : the parameter the row varies (for trends), when it overrides several
    kind : ``peak`` (largest PSD within *band*), ``peak_frequency`` (where it is), ``level`` (the PSD
        at frequency *at*) or ``exposure`` (allowable exposure under the ISO 2631 (1985) fatigue-
        decreased-proficiency boundary, translational axes)
    relation : ``=``, or ``>`` / ``<`` for a statement that only bounds the value ("within the 4 h
        limits" is ``exposure > 4``)
    band : ``(low, high)`` Hz where the peak is sought (default: the whole fit band)
    at : frequency of a ``level``, Hz
    output : a model output, coordinate or link to read instead of the operator axis
    quantity : of *output*: ``acceleration`` (default) or ``displacement`` (a link's relative motion)
    weight : multiplies the datum's residual in the fit
    study : the study (table) the datum belongs to: its magnitudes are scored together
    unit : of a translational acceleration PSD *value* (:data:`STUDY_UNITS`; the prediction is converted)
    free_scale : compare the magnitude after one factor common to the datum's *study*, fitted in closed
        form (the least-squares mean of the study's log residuals): for tables whose unit or input level
        is not known; trends, frequencies and exposures are unaffected
    """

    label: str
    model: str
    axis: str
    value: float
    set: str = "nominal"
    overrides: Mapping[str, float] = field(default_factory=dict)
    holdout: bool = False
    varies: str | None = None
    kind: str = "peak"
    relation: str = "="
    band: tuple | None = None
    at: float | None = None
    output: str | None = None
    quantity: str = "acceleration"
    weight: float = 1.0
    study: str | None = None
    unit: str = "(m/s^2)^2/Hz"
    free_scale: bool = False

    def __post_init__(self):
        problems = []
        if self.unit not in STUDY_UNITS:
            problems.append(f"datum {self.label!r}: unknown unit {self.unit!r} (valid: {', '.join(STUDY_UNITS)})")
        if self.kind not in KINDS:
            problems.append(f"datum {self.label!r}: unknown kind {self.kind!r} (valid: {', '.join(KINDS)})")
        if self.relation not in RELATIONS:
            problems.append(f"datum {self.label!r}: unknown relation {self.relation!r} (valid: {', '.join(RELATIONS)})")
        if self.axis not in RIDE_AXES:
            problems.append(f"datum {self.label!r}: unknown axis {self.axis!r} (valid: {', '.join(RIDE_AXES)})")
        if not isinstance(self.holdout, bool):
            problems.append(f"datum {self.label!r}: holdout must be True or False, got {self.holdout!r}")
        if not (_number(self.value) and self.value > 0):
            problems.append(f"datum {self.label!r}: value must be a positive number, got {self.value!r}")
        if self.band is not None and not (len(self.band) == 2 and 0 < self.band[0] < self.band[1] <= 100):
            problems.append(f"datum {self.label!r}: band must be (low, high) with 0 < low < high <= 100 Hz, "
                            f"got {self.band!r}")
        if (self.kind == "level") != (self.at is not None):
            problems.append(f"datum {self.label!r}: 'at' (Hz) is required by kind 'level' and only by it")
        elif self.at is not None and not 0 < self.at <= 100:
            problems.append(f"datum {self.label!r}: at must be in (0, 100] Hz, got {self.at!r}")
        if self.kind == "exposure" and RIDE_AXES.get(self.axis, ("rotational",))[0] == "rotational":
            problems.append(f"datum {self.label!r}: exposure is defined for the translational axes only")
        if self.kind == "exposure" and not (1 / 60 <= self.value <= 24):
            problems.append(f"datum {self.label!r}: an exposure is 1/60 to 24 hours, got {self.value!r}")
        if self.quantity not in ("acceleration", "displacement"):
            problems.append(f"datum {self.label!r}: quantity must be acceleration or displacement, "
                            f"got {self.quantity!r}")
        if self.model == FLOOR and (self.output is not None or self.overrides or self.quantity != "acceleration"):
            problems.append(f"datum {self.label!r}: a floor datum reads the excitation spectrum itself: no output, "
                            "overrides or quantity")
        if not (_number(self.weight) and 0 < self.weight <= 100):
            problems.append(f"datum {self.label!r}: weight must be in (0, 100], got {self.weight!r}")
        if problems:
            raise IdentificationError(problems)

    @property
    def scalable(self) -> bool:
        """Whether the datum states a PSD magnitude (``peak`` or ``level``), which a unit or scale multiplies."""
        return self.kind in ("peak", "level") and self.quantity == "acceleration"

    @property
    def unit_factor(self) -> float:
        """SI value of one unit of the datum's *value* (1 for rotational axes and for other kinds)."""
        rotational = RIDE_AXES.get(self.axis, ("rotational",))[0] == "rotational"
        return 1.0 if rotational or not self.scalable else PSD_UNITS[self.unit][0]

    @property
    def parameter(self) -> str | None:
        """The parameter the row varies (for trends): ``varies``, or the only override."""
        if self.varies is not None:
            return self.varies
        return next(iter(self.overrides)) if len(self.overrides) == 1 else None


@dataclass(frozen=True)
class PeakForm:
    """The parametric spectrum of one excitation axis: resonance peaks on a floor.

    Parameters
    ----------
    axis : excitation axis (``z``, ``x``, ``y``, ``theta``, ``phi``)
    peaks : one ``(f_low, f_high)`` range (Hz) per peak for its centre frequency
    unit : PSD unit of the axis (default: ``(rad/s^2)^2/Hz`` for ``theta`` and ``phi``,
        ``(m/s^2)^2/Hz`` otherwise)
    """

    axis: str
    peaks: tuple
    unit: str | None = None

    def __post_init__(self):
        if self.unit is None:
            object.__setattr__(self, "unit", "(rad/s^2)^2/Hz" if self.axis in ROTATIONAL_EXCITATION_AXES else "(m/s^2)^2/Hz")
        problems = []
        if self.unit not in PSD_UNITS:
            problems.append(f"form {self.axis!r}: unknown unit {self.unit!r} (valid: {', '.join(PSD_UNITS)})")
        if not self.peaks:
            problems.append(f"form {self.axis!r}: at least one peak")
        for lo, hi in self.peaks:
            if not (0 < lo < hi <= 100):
                problems.append(f"form {self.axis!r}: peak range must satisfy 0 < low < high <= 100 Hz, "
                                f"got {lo}, {hi}")
        if problems:
            raise IdentificationError(problems)

    @property
    def names(self) -> list[str]:
        out = []
        for i in range(len(self.peaks)):
            out += [f"{self.axis}.A{i + 1}", f"{self.axis}.fc{i + 1}", f"{self.axis}.B{i + 1}"]
        return out + [f"{self.axis}.floor"]

    def bounds(self) -> tuple[list[float], list[float]]:
        lo, hi = [], []
        for f_lo, f_hi in self.peaks:
            lo += [_BOUNDS_A[0], f_lo, _BOUNDS_B[0]]
            hi += [_BOUNDS_A[1], f_hi, _BOUNDS_B[1]]
        return lo + [_BOUNDS_FLOOR[0]], hi + [_BOUNDS_FLOOR[1]]

    def start(self) -> list[float]:
        out = []
        for f_lo, f_hi in self.peaks:
            out += [1.0, math.sqrt(f_lo * f_hi), 0.2]
        return out + [1e-3]

    def density(self, p: Sequence[float], f: np.ndarray) -> np.ndarray:
        """S(f) for the parameter values *p* (in :attr:`names` order)."""
        s = np.full(f.shape, float(p[-1]))
        for i in range(len(self.peaks)):
            A, fc, B = p[3 * i: 3 * i + 3]
            s = s + A * np.exp(-np.log(f / fc) ** 2 / (2 * B * B))
        return s


@dataclass(frozen=True)
class StudyComparison:
    """Stated against predicted responses, row by row, with the trends they show.

    Attributes
    ----------
    rows : list of dict: label, model, axis, kind, relation, parameter (the one the row varies, if
        known), stated, predicted, ratio, holdout, satisfied (for ``>`` / ``<`` rows: whether the
        prediction lies on the stated side; None for ``=`` rows), converged (False where the Gaussian
        linearization of the row's design did not converge: its prediction is not reliable)
    """

    rows: list

    def trends(self) -> list[dict]:
        """Per pair of successive rows (in file order) varying the same parameter of the same model on
        the same axis: the direction of the stated and of the predicted change (``up``, ``down``; a predicted
        change within :data:`symride.trend_inventory.FLAT` is ``flat``, a tie that agrees with no table), whether
        they agree, and the trend's ``status`` in the thesis' trend inventory (``firm``, ``within reading
        noise``, ``contradicted``; None for a pair the inventory does not list with these printed values,
        see :func:`thesis_trend_inventory`)."""
        inventory = thesis_trend_inventory()
        out = []
        for a, b in _successive_pairs(self.rows):
            stated = _inv.direction(a["stated"], b["stated"])
            predicted = _inv.direction(a["predicted"], b["predicted"], _inv.FLAT)
            entry = inventory.get((a["label"], b["label"]))
            same = entry is not None and all(math.isclose(x, y, rel_tol=1e-9)
                                             for x, y in zip(entry.stated, (a["stated"], b["stated"])))
            out.append({"from": a["label"], "to": b["label"], "stated": stated, "predicted": predicted,
                        "agrees": stated == predicted, "status": entry.status if same else None})
        return out

    @property
    def trend_agreement(self) -> float:
        """Fraction of :meth:`trends` whose predicted direction is the stated one."""
        t = self.trends()
        return sum(x["agrees"] for x in t) / len(t) if t else math.nan

    @property
    def firm_trend_agreement(self) -> float:
        """The firm-trend score: fraction of the ``firm`` trends (of the thesis' inventory) whose
        predicted direction is the thesis' (NaN without any)."""
        firm = [x["agrees"] for x in self.trends() if x["status"] == _inv.FIRM]
        return sum(firm) / len(firm) if firm else math.nan

    def trend_counts(self) -> dict:
        """Per status (and ``unlisted``): ``{"trends": n, "agreeing": m}``."""
        out = {s: {"trends": 0, "agreeing": 0} for s in (*_inv.STATUSES, "unlisted")}
        for x in self.trends():
            c = out[x["status"] or "unlisted"]
            c["trends"] += 1
            c["agreeing"] += x["agrees"]
        return out

    @property
    def fit_error(self) -> float:
        """Median of ``|predicted / stated - 1|`` over the ``=`` rows not held out."""
        return _median_error([r for r in self.rows if not r["holdout"] and r["relation"] == "="])

    @property
    def holdout_error(self) -> float:
        """Median of ``|predicted / stated - 1|`` over the held-out ``=`` rows (NaN without any)."""
        return _median_error([r for r in self.rows if r["holdout"] and r["relation"] == "="])

    @property
    def bounds_satisfied(self) -> float:
        """Fraction of the ``>`` / ``<`` rows whose prediction lies on the stated side (NaN without any)."""
        b = [r["satisfied"] for r in self.rows if r["relation"] != "="]
        return sum(b) / len(b) if b else math.nan

    @property
    def scales(self) -> dict:
        """Per study with a free scale, the factor its predicted magnitudes are multiplied by."""
        return {r["study"]: r["scale"] for r in self.rows if r.get("free_scale")}

    def by_study(self) -> dict:
        """Per study (table), its scores: trend agreement, median errors fitted and held out, scale."""
        out = {}
        for name in dict.fromkeys(r.get("study") for r in self.rows):
            sub = StudyComparison([r for r in self.rows if r.get("study") == name])
            out[str(name)] = {"rows": len(sub.rows), "trend_agreement": sub.trend_agreement,
                              "fit_error": sub.fit_error, "holdout_error": sub.holdout_error,
                              "scale": sub.scales.get(name, 1.0)}
        return out

    def table(self) -> list[dict]:
        """One entry per row: the row's fields and ``trend``, the agreement of the change *into* this row
        from the previous row of its group (``agrees``, ``disagrees``, or ``""`` for a group's first row)."""
        into = {t["to"]: t for t in self.trends()}
        return [{**r, "trend": ("agrees" if into[r["label"]]["agrees"] else "disagrees") if r["label"] in into
                 else "", "trend_status": into[r["label"]]["status"] if r["label"] in into else None}
                for r in self.rows]

    def as_dict(self) -> dict:
        counts = self.trend_counts()
        return {"rows": self.rows, "trends": self.trends(), "trend_agreement": self.trend_agreement,
                "firm_trend_agreement": self.firm_trend_agreement, "firm_trends": counts[_inv.FIRM]["trends"],
                "firm_trends_agreeing": counts[_inv.FIRM]["agreeing"], "trend_counts": counts,
                "fit_error": self.fit_error, "holdout_error": self.holdout_error,
                "bounds_satisfied": self.bounds_satisfied, "scales": self.scales, "studies": self.by_study()}


@dataclass(frozen=True)
class Identification(StudyComparison):
    """The fitted spectrum and how well it reproduces the data.

    Attributes
    ----------
    forms : the fitted :class:`PeakForm` s
    parameters : dict name -> value
    relative_std : dict name -> standard error over value (NaN when the fit has no spare data)
    rows : as :class:`StudyComparison`
    status, message : ``"converged"`` or ``"not_converged"``, and the optimiser's message
    evaluations : int
    """

    forms: tuple = ()
    parameters: dict = field(default_factory=dict)
    relative_std: dict = field(default_factory=dict)
    status: str = ""
    message: str = ""
    evaluations: int = 0

    def psd(self, freqs_hz=None, name: str = "identified") -> PSD:
        """The fitted spectrum on *freqs_hz* (default 0.2-20 Hz)."""
        f = FIT_FREQS if freqs_hz is None else np.asarray(freqs_hz, dtype=float)
        return _spectrum(self.forms, [self.parameters[n] for form in self.forms for n in form.names], f, name)

    def as_dict(self) -> dict:
        return {"parameters": self.parameters, "relative_std": self.relative_std, **super().as_dict(),
                "status": self.status, "message": self.message, "evaluations": self.evaluations}


def _peak(f: np.ndarray, s: np.ndarray) -> tuple[float, float]:
    """(frequency, value) of the largest sample, refined by the parabola through log S over log f at the
    three samples around it (the sample itself at the ends or where the parabola opens upward)."""
    i = int(np.argmax(s))
    if i == 0 or i == s.size - 1 or np.any(s[i - 1:i + 2] <= 0):
        return float(f[i]), float(s[i])
    x = np.log(f[i - 1:i + 2])
    a, b, c = np.polyfit(x - x[1], np.log(s[i - 1:i + 2]), 2)
    if a >= 0:
        return float(f[i]), float(s[i])
    return float(math.exp(x[1] - b / (2 * a))), float(math.exp(c - b * b / (4 * a)))


def peak_value(f: np.ndarray, s: np.ndarray) -> float:
    """The peak of a sampled spectrum, refined by a parabola through log S at the three samples around it.

    A smooth function of the spectrum's parameters (the plain maximum of the samples jumps from one
    sample to the next), which the least-squares fit needs.

    Examples
    --------
    >>> f = np.geomspace(1, 4, 40); s = np.exp(-np.log(f / 2.05) ** 2)
    >>> round(peak_value(f, s), 6)
    1.0
    """
    return _peak(f, s)[1]


def peak_frequency(f: np.ndarray, s: np.ndarray) -> float:
    """Where a sampled spectrum peaks: the vertex of the parabola through log S over log f at the three
    samples around the largest (the sample's own frequency at the ends).

    Examples
    --------
    >>> f = np.geomspace(1, 4, 40); s = np.exp(-np.log(f / 2.05) ** 2)
    >>> round(peak_frequency(f, s), 4)
    2.05
    """
    return _peak(f, s)[0]


def _successive_pairs(rows: Sequence[Mapping]) -> list[tuple]:
    """Successive ``=`` peak rows (dicts of label, model, axis, parameter, kind, relation) of one model, axis
    and varied parameter, in file order: the trends of a study."""
    groups: dict = {}
    for r in rows:
        if r["parameter"] is not None and r["kind"] == "peak" and r["relation"] == "=":
            groups.setdefault((r["model"], r["axis"], r["parameter"]), []).append(r)
    return [pair for rs in groups.values() for pair in zip(rs, rs[1:])]


@functools.lru_cache(maxsize=1)
def thesis_trend_inventory() -> dict:
    """The thesis' trend inventory (:mod:`symride.trend_inventory`), ``(from, to) -> TrendEntry``, checked
    against the bundled Tables 5.1-5.3: every trend of the tables listed once, with the printed values, and
    nothing else.

    Raises
    ------
    TrendInventoryError
        The inventory is malformed or disagrees with the study files (every problem at once).

    Examples
    --------
    >>> inv = thesis_trend_inventory()
    >>> inv[("K_phi = 3 kN/m (roll)", "K_phi = 4 kN/m (roll)")].section
    '5.4.2'
    """
    entries = _inv.load_inventory(_inv.THESIS_TRENDS)
    listed = {(e.from_label, e.to_label): e for e in entries}
    problems, found = [], set()
    for table, path in (("5.1", TABLE_5_1), ("5.2", TABLE_5_2), ("5.3", TABLE_5_3)):
        rows = [{"label": d.label, "model": d.model, "axis": d.axis, "parameter": d.parameter, "kind": d.kind,
                 "relation": d.relation, "stated": d.value} for d in read_study(path)]
        for a, b in _successive_pairs(rows):
            key = (a["label"], b["label"])
            e = listed.get(key)
            if e is None:
                problems.append(f"Table {table}: trend {a['label']} -> {b['label']} is not in the inventory")
                continue
            found.add(key)
            if e.table != table or not all(math.isclose(x, y, rel_tol=1e-9)
                                           for x, y in zip(e.stated, (a["stated"], b["stated"]))):
                problems.append(f"trend {a['label']} -> {b['label']}: the inventory gives Table {e.table}, "
                                f"{e.stated[0]:g} -> {e.stated[1]:g}; the study file Table {table}, "
                                f"{a['stated']:g} -> {b['stated']:g}")
    problems += [f"trend {k[0]} -> {k[1]}: no such pair of successive rows in the study files"
                 for k in listed if k not in found]
    if problems:
        raise _inv.TrendInventoryError(problems)
    return listed


#: the least log change a trend residual asks in the thesis' direction (2 %: a tie is not a trend)
TREND_MARGIN = 0.02


def _firm_pairs(data: Sequence[ResponseDatum]) -> list[tuple[int, int, int]]:
    """(i, j, +1 / -1) per ``firm`` trend of the thesis' inventory between rows i -> j of *data*."""
    inventory = thesis_trend_inventory()
    index = {d.label: k for k, d in enumerate(data)}
    rows = [{"label": d.label, "model": d.model, "axis": d.axis, "parameter": d.parameter, "kind": d.kind,
             "relation": d.relation, "stated": d.value} for d in data]
    out = []
    for a, b in _successive_pairs(rows):
        e = inventory.get((a["label"], b["label"]))
        if e is not None and e.status == _inv.FIRM and all(
                math.isclose(x, y, rel_tol=1e-9) for x, y in zip(e.stated, (a["stated"], b["stated"]))):
            out.append((index[a["label"]], index[b["label"]], 1 if e.direction == "up" else -1))
    return out


def _median_error(rows) -> float:
    return float(np.median([abs(r["ratio"] - 1) for r in rows])) if rows else math.nan


def _spectrum(forms, p, f, name="candidate") -> PSD:
    auto, units, k = {}, {}, 0
    for form in forms:
        n = len(form.names)
        auto[form.axis] = form.density(p[k:k + n], f)
        units[form.axis] = form.unit
        k += n
    return PSD(f, auto, units, name=name, description="identified floor spectrum (symride.identify)")


def mark_holdout(data: Sequence[ResponseDatum], fraction: float = 1 / 3, seed: int = 1) -> list[ResponseDatum]:
    """A copy of *data* with a seeded random *fraction* of the tabulated rows (``peak`` rows stated with
    ``=``) marked ``holdout``; statements of other kinds stay in the fit."""
    if not (_number(fraction) and 0 <= fraction < 1):
        raise IdentificationError(f"the held-out fraction must be in [0, 1), got {fraction!r}")
    rng = np.random.default_rng(check_seed(seed))
    table = [i for i, d in enumerate(data) if d.kind == "peak" and d.relation == "="]
    n = int(round(fraction * len(table)))
    chosen = {table[i] for i in rng.permutation(len(table))[:n].tolist()}
    return [replace(d, holdout=i in chosen) for i, d in enumerate(data)]


_STUDY_KEYS = {"label", "model", "axis", "value", "set", "overrides", "holdout", "note", "varies", "kind",
               "relation", "band", "at", "output", "quantity", "weight", "source"}


_TEXT_KEYS = ("label", "model", "axis", "set", "varies", "kind", "relation", "output", "quantity", "note", "source")


def _number(v) -> bool:
    """A TOML number (not a boolean), finite."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _row_problems(row: Mapping) -> list[str]:
    """What is wrong with the fields of one study row (types, NaN, empty lists), before a datum is made."""
    problems = []
    unknown = sorted(set(row) - _STUDY_KEYS)
    if unknown:
        problems.append(f"unknown key(s) {', '.join(clip(repr(k), 30) for k in unknown)} "
                        f"(valid: {', '.join(sorted(_STUDY_KEYS))})")
    missing = [k for k in ("label", "model", "axis", "value") if k not in row]
    if missing:
        problems.append(f"missing {', '.join(missing)}")
    for key in _TEXT_KEYS:
        if key in row and not (isinstance(row[key], str) and row[key].strip()):
            problems.append(f"{key} must be a non-empty string, got {clip(repr(row[key]), 60)}")
    if "value" in row and not _number(row["value"]):
        problems.append(f"value must be a positive number, got {clip(repr(row['value']), 60)}")
    if "holdout" in row and not isinstance(row["holdout"], bool):
        problems.append(f"holdout must be true or false (a TOML boolean, unquoted), got "
                        f"{clip(repr(row['holdout']), 40)}")
    overrides = row.get("overrides", {})
    if not isinstance(overrides, Mapping) or not all(_number(v) for v in overrides.values()):
        problems.append(f"overrides must be a table of finite numbers, got {clip(repr(overrides), 60)}")
    band = row.get("band")
    if band is not None and not (isinstance(band, list) and len(band) == 2 and all(map(_number, band))):
        problems.append(f"band must be [low, high] in Hz, got {clip(repr(band), 60)}")
    for key in ("at", "weight"):
        if key in row and not _number(row[key]):
            problems.append(f"{key} must be a finite number, got {clip(repr(row[key]), 40)}")
    return problems


_STUDY_TABLE_KEYS = {"name", "unit", "scale"}


def _study_header(data: Mapping, path: Path) -> tuple[dict, list[str]]:
    """The ``[study]`` table of a study file (name, unit, scale) as datum fields, and its problems."""
    head = data.get("study", {})
    if not isinstance(head, Mapping):
        return {}, [f"{path}: [study] must be a table (name, unit, scale), got {clip(repr(head), 40)}"]
    problems = [f"{path}: [study]: unknown key(s) {', '.join(clip(repr(k), 30) for k in sorted(set(head) - _STUDY_TABLE_KEYS))} "
                f"(valid: {', '.join(sorted(_STUDY_TABLE_KEYS))})"] if set(head) - _STUDY_TABLE_KEYS else []
    name, unit, scale = head.get("name", path.stem), head.get("unit", STUDY_UNITS[0]), head.get("scale", "fixed")
    if not (isinstance(name, str) and name.strip()):
        problems.append(f"{path}: [study] name must be a non-empty string, got {clip(repr(name), 40)}")
    if unit not in STUDY_UNITS:
        problems.append(f"{path}: [study] unit must be one of {', '.join(STUDY_UNITS)} (the unit of its "
                        f"translational acceleration PSDs), got {clip(repr(unit), 40)}")
    if scale not in SCALES:
        problems.append(f"{path}: [study] scale must be one of {', '.join(SCALES)}, got {clip(repr(scale), 40)}")
    return {"study": name, "unit": unit, "free_scale": scale == "free"}, problems


def read_study(path: str | Path) -> list[ResponseDatum]:
    """Read a study file: ``[[rows]]`` of :class:`ResponseDatum` fields (label, model, axis, value, and
    optional set, overrides, holdout, varies, kind, relation, band, at, output, quantity, weight), with
    free-text ``note`` and ``source``.  Every problem of every row is reported at once: strings where
    strings belong, finite numbers (not booleans) where numbers belong, ``holdout`` a TOML boolean (not
    ``"false"``, not 0 or 1), labels unique.

    Parameters
    ----------
    path : str or pathlib.Path
        The study file (TOML)."""
    path = Path(path)
    data = read_toml_file(path, "study file", IdentificationError, max_bytes=1024 * 1024)
    rows = toml_entries(data, "rows", path, IdentificationError, fields="tables of label, model, axis, value",
                        what="rows", holds="a study")
    head, problems = _study_header(data, path)
    out, labels = [], {}
    for i, row in enumerate(rows, 1):
        where = f"{path}: row {i}"
        if not isinstance(row, Mapping):
            problems.append(f"{where}: a row must be a table ([[rows]] with label, model, axis, value), got "
                            f"{clip(repr(row), 40)}")
            continue
        found = _row_problems(row)
        if isinstance(row.get("label"), str):
            if row["label"] in labels:
                found.append(f"label {clip(repr(row['label']), 60)} is also row {labels[row['label']]}'s "
                             "(labels name the rows of trends and tables: make them unique)")
            labels.setdefault(row["label"], i)
        if found:
            problems += [f"{where}: {p}" for p in found]
            continue
        band = row.get("band")
        try:
            out.append(ResponseDatum(
                row["label"], row["model"], row["axis"], float(row["value"]), row.get("set", "nominal"),
                {str(k): float(v) for k, v in row.get("overrides", {}).items()}, row.get("holdout", False),
                row.get("varies"), row.get("kind", "peak"), row.get("relation", "="),
                None if band is None else (float(band[0]), float(band[1])),
                float(row["at"]) if "at" in row else None, row.get("output"),
                row.get("quantity", "acceleration"), float(row.get("weight", 1.0)), **head))
        except IdentificationError as exc:
            problems += [f"{where}: {p}" for p in exc.problems]
    if problems:
        raise IdentificationError(problems)
    return out


def study_data(name: str | Path) -> list[ResponseDatum]:
    """The rows of a bundled study (:data:`THESIS_STUDIES`, or ``"thesis"`` for all of them) or a study file.

    Raises
    ------
    IdentificationError
        Neither a bundled study nor a file: the message lists the bundled ones.
    """
    text = str(name)
    if text == "thesis":
        return [d for path in THESIS_STUDIES.values() for d in read_study(path)]
    if text in THESIS_STUDIES:
        return read_study(THESIS_STUDIES[text])
    if not text.strip() or not Path(text).is_file():
        valid = list(THESIS_STUDIES) + ["thesis"]
        raise IdentificationError(f"unknown study {clip(repr(text), 60)}: not a bundled study (valid: "
                                  f"{', '.join(valid)}) nor a study file{did_you_mean(text, valid)}")
    return read_study(text)


#: how nonlinear seats are linearized: ``auto``/``eqlin`` the Gaussian linearization, ``scheme_a`` the thesis'
#: per-harmonic one (eq. 4.32-4.34) at App. IV's harmonic spacing, ``linear`` not at all (the linear part)
_METHODS = IDENTIFY_METHODS
#: samples of the excitation on which App. IV's spacing rule reads the rms spectrum
SPACING_SAMPLES = 4000


class _Evaluator:
    """Predicts every datum under candidate spectra: one numeric model per distinct design, one
    response computation per design and quantity, all on the frequency grid *f*."""

    def __init__(self, data: Sequence[ResponseDatum], method: str, f: np.ndarray):
        if method_problem(method, _METHODS):
            raise IdentificationError(method_problem(method, _METHODS))
        self.data, self.method, self.f = list(data), method, f
        models, problems = {}, []
        for d in data:                              # every unknown model named once, with its datum
            if d.model != FLOOR and d.model not in models:
                try:
                    models[d.model] = load(d.model)
                except SymrideError as exc:
                    models[d.model] = None
                    problems.append(f"datum {d.label!r}: {exc}")
        self.groups: dict = {}                      # (model, set, overrides, quantity) -> [numeric, outputs]
        self.where = []                             # per datum: group key (None for the floor) and output
        self.reads: list[set] = []                  # per datum: the excitation axes its prediction reads
        for d in data:
            if d.model != FLOOR and models[d.model] is None:
                continue
            if d.model == FLOOR:
                self.where.append((None, _FLOOR_AXES[d.axis]))
                self.reads.append({_FLOOR_AXES[d.axis]})
                continue
            operator = models[d.model].spec.ride.get("operator", {})
            output = d.output
            if output is None:
                if d.axis not in operator:
                    problems.append(f"datum {d.label!r}: model {d.model!r} has no operator axis {d.axis!r} "
                                    f"(its axes: {', '.join(operator) or 'none'})")
                    continue
                output = operator[d.axis]
            key = (d.model, d.set, tuple(sorted(d.overrides.items())), d.quantity)
            if key not in self.groups:
                try:
                    self.groups[key] = [models[d.model].numeric(d.set, **d.overrides), []]
                except SymrideError as exc:         # an unknown set or parameter, a bad value
                    problems.append(f"datum {d.label!r}: {exc}")
                    continue
            num, outputs = self.groups[key]
            if output not in num.output_names:
                problems.append(f"datum {d.label!r}: model {d.model!r} has no output {output!r}"
                                f"{did_you_mean(output, num.output_names)} (valid: {', '.join(num.output_names)})")
                continue
            if output not in outputs:
                outputs.append(output)
            self.where.append((key, output))
            self.reads.append({axis_of_input(i) for i in num.inputs})
        if problems:
            raise IdentificationError(problems)

    def spectra(self, psd: PSD) -> list[np.ndarray]:
        f, out = self.f, {}
        self.unconverged = set()                     # designs whose linearization did not converge
        self.refine = {}                             # scheme A designs: output PSD at any frequencies
        spacing: dict = {}                           # App. IV's spacing per excitation axis
        for key, (num, outputs) in self.groups.items():
            q = key[3]
            how = resolve_method(self.method, num) if num.nonlinear_laws else "linear"
            if how == "scheme_a":
                r, ok = _scheme_a(num, psd, outputs, f, q, spacing)
                if not ok:
                    self.unconverged.add(key)
                self.refine[key] = (lambda g, o, num=num, q=q:
                                    _scheme_a(num, psd, [o], g, q, spacing, (f[0], f[-1]))[0][o])
            elif how == "eqlin":
                g = gaussian_linearization(num, psd, outputs, f, quantity=q, rtol=FIT_RTOL)
                if not g.linearization.converged.all():
                    self.unconverged.add(key)
                r = g.psd
            else:
                resp = num.output_psd(f, psd.input_matrix(num.inputs, f), outputs, quantity=q, cross=False)
                r = {o: resp.psd(o) for o in outputs}
            out.update({(key, o): r[o] for o in outputs})
        floor = lambda axis: psd.at(f).auto.get(axis, np.zeros(f.size))
        return [floor(o) if key is None else out[(key, o)] for key, o in self.where]

    def converged(self) -> list[bool]:
        """Per datum, whether its linearization converged in the last :meth:`spectra` call."""
        return [key not in self.unconverged for key, _ in self.where]

    def __call__(self, psd: PSD) -> tuple[np.ndarray, np.ndarray]:
        """Predicted values (in each datum's unit, times its study's free scale) and weighted log residuals
        of every datum; the free scales are kept in :attr:`scales`.  Scheme A's peaks are refined off the
        grid (:func:`_refined_peak`)."""
        values, raw = [], []
        for d, s, (key, o) in zip(self.data, self.spectra(psd), self.where):
            if key in self.refine and d.kind in ("peak", "peak_frequency"):
                fp, sp = _refined_peak(self.f, s, d, lambda g: self.refine[key](g, o))
                v = sp if d.kind == "peak" else fp
                r = math.log(max(v, 1e-300)) - math.log(d.value)
            else:
                v, r = _predict(d, self.f, s)
            values.append(v / d.unit_factor)
            raw.append(r - math.log(d.unit_factor))
        self.scales = {}
        for name in dict.fromkeys(d.study for d in self.data if d.free_scale):
            group = [i for i, d in enumerate(self.data) if d.free_scale and d.study == name and d.scalable]
            fit = [i for i in group if self.data[i].relation == "=" and not self.data[i].holdout]
            w2 = np.array([self.data[i].weight ** 2 for i in fit])       # none fitted: no scale (held-out rows
                                                                          # must not set it)
            log_s = -float(np.dot(w2, [raw[i] for i in fit]) / w2.sum()) if fit else 0.0
            self.scales[name] = math.exp(log_s)
            for i in group:
                values[i] *= self.scales[name]
                raw[i] += log_s
        res = [d.weight * (min(r, 0.0) if d.relation == ">" else max(r, 0.0) if d.relation == "<" else r)
               for d, r in zip(self.data, raw)]
        return np.array(values), np.array(res)


def harmonic_spacing(psd: PSD, axis: str, f_min: float, f_max: float) -> float:
    """App. IV's harmonic spacing for excitation axis *axis* of *psd* over *f_min*-*f_max* Hz: half the narrowest
    half-power band of its third-octave rms spectrum
    (:func:`symride.excitation.timeseries.rms_half_power_spacing`, on :data:`SPACING_SAMPLES` log samples)."""
    dense = np.geomspace(f_min, f_max, SPACING_SAMPLES)
    return rms_half_power_spacing(dense, psd.at(dense).auto[axis])


def _scheme_a(num, psd: PSD, outputs, f: np.ndarray, quantity: str, spacing: dict,
              band: tuple | None = None) -> tuple[dict, bool]:
    """Output PSDs under scheme A (eq. 4.32-4.34): every excitation axis split into harmonics of App. IV's
    spacing over *band* (default: *f*'s range; *spacing* caches it per axis), each harmonic linearized at its
    own amplitude as if it acted alone (axes uncorrelated, their responses added), evaluated on *f*; and
    whether every linearization converged."""
    lo, hi = (float(f[0]), float(f[-1])) if band is None else (float(band[0]), float(band[1]))
    out, ok = {o: np.zeros(f.size) for o in outputs}, True
    for inp in num.inputs:
        axis = axis_of_input(inp)
        if axis not in psd.auto:
            continue
        if axis not in spacing:
            dense = np.geomspace(lo, hi, SPACING_SAMPLES)
            spacing[axis] = harmonic_spacing(psd, axis, lo, hi) if np.any(psd.at(dense).auto[axis] > 0) else None
        if spacing[axis] is None:
            continue
        res = stochastic_linearization(num, psd, inp, outputs, f_min=lo, f_max=hi, df=spacing[axis],
                                       quantity=quantity, freqs_hz=f, rtol=FIT_RTOL)
        ok = ok and bool(res.linearization.converged.all())
        for o in outputs:
            out[o] = out[o] + res.psd[o] * _upper_branch_gain(res.linearization, o) ** 2
    return out, ok


def _upper_branch_gain(lin, output: str) -> np.ndarray:
    """Per frequency, the upper stable branch's ``|H|`` over the solved one's (1 where the amplitude equation
    has one root): where a harmonic's response is multi-valued (the jump of Figs. 4.7-4.10), scheme A reads
    the upper branch, as a sweep up in frequency does, so that the curve is one function of frequency and not
    the continuation's choice on a particular grid."""
    gain = np.ones(lin.freqs_hz.size)
    if not lin.branches:
        return gain
    solved = lin.transmissibility(output)
    for i in np.flatnonzero(lin.multivalued):
        upper = max((b.transmissibility[output] for b in lin.branches_at(lin.freqs_hz[i]) if b.stable),
                    default=solved[i])
        if solved[i] > 0:
            gain[i] = max(upper, solved[i]) / solved[i]
    return gain


#: zoom rounds of a refined peak (each narrows the bracket four-fold) and local maxima refined
_ZOOM_ROUNDS, _ZOOM_PEAKS = 8, 12


def _refined_peak(f: np.ndarray, s: np.ndarray, d: ResponseDatum, evaluate) -> tuple[float, float]:
    """(frequency, value) of the largest maximum of the continuous curve *evaluate* within the datum's band:
    the grid's :data:`_ZOOM_PEAKS` highest local maxima, each bracketed by its neighbours and zoomed on nine
    log-spaced points per round, :data:`_ZOOM_ROUNDS` rounds (a lightly damped resonance is a peak no grid
    samples)."""
    m = np.ones(f.size, bool) if d.band is None else (f >= d.band[0]) & (f <= d.band[1])
    idx = np.flatnonzero(m)
    if idx.size < 3:
        raise IdentificationError(f"datum {d.label!r}: band {d.band} holds fewer than 3 of the analysis "
                                  f"frequencies ({f[0]:g}-{f[-1]:g} Hz)")
    sm = s[idx]
    local = [i for i in range(sm.size) if (i == 0 or sm[i] >= sm[i - 1]) and (i == sm.size - 1 or sm[i] >= sm[i + 1])]
    best = (float(f[idx[int(np.argmax(sm))]]), float(np.max(sm)))
    for i in sorted(local, key=lambda i: -sm[i])[:_ZOOM_PEAKS]:
        lo, hi = f[idx[max(i - 1, 0)]], f[idx[min(i + 1, sm.size - 1)]]
        for _ in range(_ZOOM_ROUNDS):
            g = np.geomspace(lo, hi, 9)
            sg = evaluate(g)
            j = int(np.argmax(sg))
            if sg[j] > best[1]:
                best = (float(g[j]), float(sg[j]))
            lo, hi = g[max(j - 1, 0)], g[min(j + 1, 8)]
    return best


def _predict(d: ResponseDatum, f: np.ndarray, s: np.ndarray) -> tuple[float, float]:
    """The datum's predicted value and its log residual (positive: the prediction is above the
    stated value; for an exposure, longer than stated)."""
    if d.kind == "level":
        v = float(np.exp(np.interp(math.log(d.at), np.log(f), np.log(np.maximum(s, 1e-300)))))
        return v, math.log(v) - math.log(d.value)
    if d.kind == "exposure":
        crit = RIDE_AXES[d.axis].criterion
        centres, band = iso85.band_rms(f, s)
        weighted, exp, _ = band_assessment(d.axis, centres, band)
        worst = float(np.nanmax(weighted)) if np.any(np.isfinite(weighted)) else 0.0
        hours = 1 / 60 if exp is None or exp.hours is None else min(exp.hours, 24.0)
        return hours, math.log(iso85.flat_level(crit, d.value)) - math.log(max(worst, 1e-300))
    m = np.ones(f.size, bool) if d.band is None else (f >= d.band[0]) & (f <= d.band[1])
    if m.sum() < 3:
        raise IdentificationError(f"datum {d.label!r}: band {d.band} holds fewer than 3 of the analysis "
                                  f"frequencies ({f[0]:g}-{f[-1]:g} Hz)")
    v = peak_value(f[m], s[m]) if d.kind == "peak" else peak_frequency(f[m], s[m])
    return v, math.log(max(v, 1e-300)) - math.log(d.value)


def _rows(data, predicted, residuals, converged, scales=None) -> list[dict]:
    scales = scales or {}
    return [{"label": d.label, "model": d.model, "axis": d.axis, "kind": d.kind, "relation": d.relation,
             "parameter": d.parameter, "stated": d.value, "predicted": float(v), "ratio": float(v / d.value),
             "holdout": d.holdout, "satisfied": None if d.relation == "=" else bool(r == 0.0),
             "converged": bool(c), "study": d.study, "unit": d.unit if d.scalable else None,
             "free_scale": d.free_scale and d.scalable,
             "scale": scales.get(d.study, 1.0) if d.free_scale and d.scalable else 1.0}
            for d, v, r, c in zip(data, predicted, residuals, converged)]


def axes_read(data: Sequence[ResponseDatum], method: str = "auto") -> set[str]:
    """The excitation axes the predictions of *data* read (their models' inputs; a floor datum its axis).

    Examples
    --------
    >>> sorted(axes_read(read_study(TABLE_5_1)))
    ['x', 'y', 'z']
    """
    ev = _Evaluator(data, method, FIT_FREQS[:4])
    return set().union(*ev.reads) if ev.reads else set()


#: the default peak forms of the floor axes (peak centre ranges, Hz): the tractor's bounce resonances at 0.8-1.8
#: and 1.8-4 Hz (thesis sect. 5.3: 2.6 Hz), its pitch-coupled longitudinal one and its lateral one
DEFAULT_FORMS = (PeakForm("z", ((0.8, 1.8), (1.8, 4.0))), PeakForm("x", ((0.8, 4.0),)), PeakForm("y", ((0.5, 3.0),)))


def default_forms(data: Sequence[ResponseDatum], method: str = "auto") -> list[PeakForm]:
    """The forms of :data:`DEFAULT_FORMS` whose axis the study *data* reads (a form no datum reads would leave
    its parameters unidentifiable).

    Raises
    ------
    IdentificationError
        The study reads none of the default axes: give forms of its own.

    Examples
    --------
    >>> [f.axis for f in default_forms(read_study(TABLE_5_1))]
    ['z', 'x', 'y']
    """
    read = axes_read(data, method)
    forms = [f for f in DEFAULT_FORMS if f.axis in read]
    if not forms:
        raise IdentificationError(f"the study reads none of the default axes {', '.join(f.axis for f in DEFAULT_FORMS)} "
                                  f"(it reads {', '.join(sorted(read)) or 'none'}): give forms of its own "
                                  "(--form AXIS:LO-HI)")
    return forms


def _check_identifiable(forms: Sequence[PeakForm], data: Sequence[ResponseDatum], ev: _Evaluator) -> None:
    """Refuse forms whose parameters no fitted datum constrains, and floor data on an axis no form describes."""
    read = set().union(*ev.reads) if ev.reads else set()
    axes = [form.axis for form in forms]
    problems = [f"form {form.axis!r}: no fitted datum reads excitation axis {form.axis!r} (the fitted data read "
                f"{', '.join(sorted(read)) or 'none'}): its parameters {', '.join(form.names)} would be "
                "unidentifiable (any value fits); drop the form or add data that read it"
                for form in forms if form.axis not in read]
    problems += [f"datum {d.label!r}: reads the floor spectrum's {d.axis} axis ({_FLOOR_AXES[d.axis]!r}), which no "
                 f"form describes (forms: {', '.join(axes)})"
                 for d in data if d.model == FLOOR and _FLOOR_AXES[d.axis] not in axes]
    if problems:
        raise IdentificationError(problems)


def compare_study(data: Sequence[ResponseDatum], psd: PSD, *, method: str = "auto",
                  n_freq: int = 300) -> StudyComparison:
    """Predict every datum under the spectrum *psd* and compare with the stated value.

    Responses are computed on *n_freq* log-spaced frequencies over the spectrum's range within
    0.2-20 Hz (the band of the thesis' figures).

    Parameters
    ----------
    data : sequence of ResponseDatum
        The stated responses.
    psd : PSD
        The input spectrum.
    method : str
        How nonlinear models are analysed: ``auto``, ``linear``, ``eqlin`` or ``scheme_a``.
    n_freq : int
        Number of frequencies.

    Examples
    --------
    >>> from symride.excitation import library
    >>> c = compare_study(read_study(TABLE_5_3)[:6], library.get_excitation("silsoe_approx"))
    >>> [t["agrees"] for t in c.trends()]
    [True, True, True]
    """
    f_lo, f_hi = max(psd.f_min, FIT_FREQS[0]), min(psd.f_max, FIT_FREQS[-1])
    if not f_lo < f_hi:
        raise IdentificationError(f"PSD {psd.name!r} covers {psd.f_min:g}-{psd.f_max:g} Hz, outside "
                                  f"{FIT_FREQS[0]:g}-{FIT_FREQS[-1]:g} Hz")
    ev = _Evaluator(data, method, np.geomspace(f_lo, f_hi, n_freq))
    values, res = ev(psd)
    return StudyComparison(_rows(data, values, res, ev.converged(), ev.scales))


def identify_input(data: Sequence[ResponseDatum], forms: Sequence[PeakForm], *, method: str = "auto",
                   n_freq: int = 300, max_nfev: int = 200, starts: int = 1, seed: int = 0,
                   initial: Mapping[str, float] | None = None, trend_weight: float = 0.0) -> Identification:
    """Fit the spectra of *forms* so that every fitted datum's model gives its stated response.

    The residual of a datum is ``weight * (ln(predicted) - ln(stated))`` (for an exposure, of the
    boundary level against the worst weighted band), one-sided for ``>`` and ``<`` data; scipy's
    ``least_squares`` minimises their sum of squares over the log parameters within the forms' bounds.
    The problem is not convex (a peak can settle on either side of a resonance): with ``starts > 1``
    the fit also starts from ``starts - 1`` points drawn uniformly in the log bounds (seeded by
    *seed*) and keeps the lowest cost.  *initial* (parameter name -> value, e.g. an earlier fit's
    ``parameters``) replaces the default first start for the names it gives.

    With *trend_weight* > 0, every ``firm`` trend of the thesis' inventory between two fitted rows adds the
    residual ``trend_weight * max(0, TREND_MARGIN - s ln(b / a))`` (``a``, ``b`` the two predictions, ``s``
    +1 for a stated rise, -1 for a fall): nothing when the prediction moves the thesis' way by at least
    :data:`TREND_MARGIN`, a cost growing with the wrong-way change otherwise.  Trends into held-out rows are
    left out, so that they are predicted, not fitted.

    Parameters
    ----------
    data : sequence of ResponseDatum
        The stated responses; held-out ones are predicted, not fitted.
    forms : sequence of PeakForm
        One parametric spectrum per excitation axis.
    method : str
        How nonlinear models are analysed (as in :func:`compare_study`).
    n_freq : int
        Number of frequencies.
    max_nfev : int
        Evaluations allowed to ``least_squares`` per start.
    starts : int
        Number of starts (1 to 64).
    seed : int
        Seed of the random starts.
    initial : mapping of str to float, optional
        First-start values of some parameters.
    trend_weight : float
        Weight of the firm trends' hinge residuals (0: not fitted).

    Raises
    ------
    IdentificationError
        Unknown models, axes or outputs, a datum's axis no form describes, or fewer fitted
        data than parameters.
    """
    forms = tuple(forms)
    axes = [f.axis for f in forms]
    if len(set(axes)) != len(axes):
        raise IdentificationError(f"one form per excitation axis, got {axes}")
    fitted_idx = [i for i, d in enumerate(data) if not d.holdout]
    names = [n for form in forms for n in form.names]
    if isinstance(starts, bool) or not (isinstance(starts, int) and 1 <= starts <= 64):
        raise IdentificationError(f"starts must be an integer from 1 to 64, got {starts!r}")
    lo = np.log([b for form in forms for b in form.bounds()[0]])
    hi = np.log([b for form in forms for b in form.bounds()[1]])
    start = dict(zip(names, (s for form in forms for s in form.start())))
    unknown = sorted(set(initial or {}) - set(names))
    if unknown:
        raise IdentificationError(f"initial: unknown parameter(s) {', '.join(unknown)} (valid: {', '.join(names)})")
    bad = {k: v for k, v in (initial or {}).items() if not (_number(v) and v > 0)}
    if bad:
        raise IdentificationError(f"initial: values must be positive finite numbers, got "
                                  f"{clip(repr(bad), 80)}")
    start.update(initial or {})
    x0 = np.clip(np.log([start[n] for n in names]), lo + 1e-9, hi - 1e-9)
    f = np.geomspace(FIT_FREQS[0], FIT_FREQS[-1], n_freq)
    fitted = _Evaluator([data[i] for i in fitted_idx], method, f)
    _check_identifiable(forms, [data[i] for i in fitted_idx], fitted)
    n_scales = len({data[i].study for i in fitted_idx if data[i].free_scale and data[i].scalable})
    if len(fitted_idx) < len(names) + n_scales:
        raise IdentificationError(f"{len(fitted_idx)} fitted data for {len(names)} parameters"
                                  + (f" and {n_scales} free study scales" if n_scales else "")
                                  + ": hold out fewer rows or use fewer peaks")
    everything = _Evaluator(data, method, f)

    if not (_number(trend_weight) and 0 <= trend_weight <= 100):
        raise IdentificationError(f"trend_weight must be a number in [0, 100], got {trend_weight!r}")
    pairs = _firm_pairs([data[i] for i in fitted_idx]) if trend_weight > 0 else []

    def residuals(x):
        values, res = fitted(_spectrum(forms, np.exp(x), f))
        if not pairs:
            return res
        logs = np.log(np.maximum(values, 1e-300))
        trend = [trend_weight * max(0.0, TREND_MARGIN - sign * (logs[j] - logs[i])) for i, j, sign in pairs]
        return np.concatenate([res, trend])

    rng = np.random.default_rng(check_seed(seed))
    sol, nfev = None, 0
    for k in range(starts):
        x_start = x0 if k == 0 else rng.uniform(lo + 1e-9, hi - 1e-9)
        trial = least_squares(residuals, x_start, bounds=(lo, hi), diff_step=1e-4, xtol=1e-8, ftol=1e-10,
                              max_nfev=max_nfev)
        nfev += trial.nfev
        if sol is None or trial.cost < sol.cost:
            sol = trial
    p = np.exp(sol.x)
    dof = len(fitted_idx) - len(names) - n_scales
    rel_std = np.full(len(names), math.nan)
    if dof > 0:
        s2 = float(np.sum(sol.fun ** 2)) / dof
        cov = s2 * np.linalg.pinv(sol.jac.T @ sol.jac)
        rel_std = np.sqrt(np.maximum(np.diag(cov), 0.0))       # std of ln p = relative std of p
    status = "converged" if sol.success else "not_converged"
    values, res = everything(_spectrum(forms, p, f))
    return Identification(_rows(data, values, res, everything.converged(), everything.scales), forms,
                          dict(zip(names, p.tolist())),
                          dict(zip(names, rel_std.tolist())), status, sol.message, int(nfev))
