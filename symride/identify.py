"""Input identification: the floor spectrum that makes known models give known responses.

The thesis reports its results (peak acceleration PSDs of many seat and cab
variants, Tables 5.1-5.3) but not the measured floor spectra behind them.
:func:`identify_input` recovers a parametric multi-axis floor spectrum from
such tabulated responses: each :class:`ResponseDatum` names a model, a
parameter set with overrides, an operator axis and the peak acceleration
PSD it should show; each :class:`PeakForm` gives one excitation axis the
form

    S(f) = floor + sum_i A_i exp(-(ln(f / fc_i))^2 / (2 B_i^2)),

resonance peaks (log-normal in frequency) on a floor, axes uncorrelated (the
thesis neglects cross-spectra, sect. 3.3).  The parameters are fitted by
bounded least squares on ``ln(predicted) - ln(stated)`` (scipy's
``least_squares``, trust-region reflective), each prediction a ride
assessment of the datum's model under the candidate spectrum (``method``:
the Gaussian linearization for nonlinear seats by default, as the thesis
did).  Data marked ``holdout`` are left out of the fit and predicted
afterwards.  The result reports every parameter with its standard error
(from the Jacobian at the optimum, scaled by the residual variance), the
residual of every datum, the held-out errors, and the fitted spectrum as a
:class:`~symride.excitation.spectrum.PSD`.

Studies are TOML files (``[[rows]]`` of datum fields); the thesis' Tables 5.1
and 5.2 ship as ``symride.identify.TABLE_5_1`` and ``TABLE_5_2``.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from ._io import clip, read_user_file
from .errors import SymrideError
from .excitation.spectrum import PSD, PSD_UNITS
from .registry import load
from .nonlinear.eqlin import gaussian_linearization
from .ride import RIDE_AXES

__all__ = ["IdentificationError", "ResponseDatum", "PeakForm", "Identification", "identify_input", "read_study",
           "mark_holdout", "peak_value", "TABLE_5_1", "TABLE_5_2"]

#: the thesis' Table 5.1 (translational seats) as a study file
TABLE_5_1 = Path(__file__).parent / "excitation" / "data" / "thesis_table_5_1.toml"
#: the thesis' Table 5.2 (rotational seats), rows read as the models' nominal sets
TABLE_5_2 = Path(__file__).parent / "excitation" / "data" / "thesis_table_5_2.toml"
#: frequency grid of the candidate spectra, Hz
FIT_FREQS = np.geomspace(0.2, 20.0, 300)
_BOUNDS_A = (1e-4, 1e3)
_BOUNDS_B = (0.03, 1.0)
_BOUNDS_FLOOR = (1e-6, 1.0)


class IdentificationError(SymrideError, ValueError):
    """A study or a form is malformed, or there are fewer data than parameters."""


@dataclass(frozen=True)
class ResponseDatum:
    """A stated response: model, parameters, operator axis and its peak acceleration PSD (SI units)."""

    label: str
    model: str
    axis: str
    value: float
    set: str = "nominal"
    overrides: Mapping[str, float] = field(default_factory=dict)
    holdout: bool = False
    varies: str | None = None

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
            object.__setattr__(self, "unit", "(rad/s^2)^2/Hz" if self.axis in ("theta", "phi") else "(m/s^2)^2/Hz")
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
class Identification:
    """The fitted spectrum and how well it reproduces the data.

    Attributes
    ----------
    parameters : dict name -> value
    relative_std : dict name -> standard error over value (NaN when the fit has no spare data)
    rows : list of dict: label, model, axis, parameter (the one override, if one), stated, predicted,
        ratio, holdout
    status, message : ``"converged"`` or ``"not_converged"``, and the optimiser's message
    evaluations : int
    """

    forms: tuple
    parameters: dict
    relative_std: dict
    rows: list
    status: str
    message: str
    evaluations: int

    def psd(self, freqs_hz=None, name: str = "identified") -> PSD:
        """The fitted spectrum on *freqs_hz* (default 0.2-20 Hz)."""
        f = FIT_FREQS if freqs_hz is None else np.asarray(freqs_hz, dtype=float)
        return _spectrum(self.forms, [self.parameters[n] for form in self.forms for n in form.names], f, name)

    def trends(self) -> list[dict]:
        """Per pair of successive rows (in file order) varying the same parameter of the same model on
        the same axis: the direction of the stated and of the predicted change (``up``, ``down``) and
        whether they agree."""
        groups: dict = {}
        for r in self.rows:
            if r["parameter"] is not None:
                groups.setdefault((r["model"], r["axis"], r["parameter"]), []).append(r)
        out = []
        for rows in groups.values():
            for a, b in zip(rows, rows[1:]):
                stated = "up" if b["stated"] > a["stated"] else "down"
                predicted = "up" if b["predicted"] > a["predicted"] else "down"
                out.append({"from": a["label"], "to": b["label"], "stated": stated, "predicted": predicted,
                            "agrees": stated == predicted})
        return out

    @property
    def trend_agreement(self) -> float:
        """Fraction of :meth:`trends` whose predicted direction is the stated one."""
        t = self.trends()
        return sum(x["agrees"] for x in t) / len(t) if t else math.nan

    @property
    def fit_error(self) -> float:
        """Median of |predicted / stated - 1| over the fitted data."""
        return _median_error([r for r in self.rows if not r["holdout"]])

    @property
    def holdout_error(self) -> float:
        """Median of |predicted / stated - 1| over the held-out data (NaN without any)."""
        return _median_error([r for r in self.rows if r["holdout"]])

    def as_dict(self) -> dict:
        return {"parameters": self.parameters, "relative_std": self.relative_std, "rows": self.rows,
                "trends": self.trends(), "trend_agreement": self.trend_agreement,
                "status": self.status, "message": self.message, "evaluations": self.evaluations,
                "fit_error": self.fit_error, "holdout_error": self.holdout_error}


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
    i = int(np.argmax(s))
    if i == 0 or i == s.size - 1 or np.any(s[i - 1:i + 2] <= 0):
        return float(s[i])
    x = np.log(f[i - 1:i + 2])
    y = np.log(s[i - 1:i + 2])
    a, b, c = np.polyfit(x - x[1], y, 2)
    if a >= 0:
        return float(s[i])
    return float(math.exp(c - b * b / (4 * a)))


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
    """A copy of *data* with a seeded random *fraction* of the rows marked ``holdout``."""
    rng = np.random.default_rng(seed)
    n = int(round(fraction * len(data)))
    chosen = set(rng.permutation(len(data))[:n].tolist())
    return [ResponseDatum(d.label, d.model, d.axis, d.value, d.set, dict(d.overrides), i in chosen, d.varies)
            for i, d in enumerate(data)]


def read_study(path: str | Path) -> list[ResponseDatum]:
    """Read a study file: ``[[rows]]`` with label, model, axis, value, and optional set, overrides,
    holdout and varies (the parameter the row varies, when it overrides several)."""
    path = Path(path)
    try:
        data = tomllib.loads(read_user_file(path, "study file", IdentificationError, max_bytes=1024 * 1024))
    except tomllib.TOMLDecodeError as exc:
        raise IdentificationError(f"{path}: not valid TOML: {exc}") from None
    rows = data.get("rows")
    if not isinstance(rows, list) or not rows:
        raise IdentificationError(f"{path}: needs [[rows]] entries")
    allowed = {"label", "model", "axis", "value", "set", "overrides", "holdout", "note", "varies"}
    out, problems = [], []
    for i, row in enumerate(rows, 1):
        where = f"{path}: row {i}"
        unknown = sorted(set(row) - allowed)
        if unknown:
            problems.append(f"{where}: unknown key(s) {', '.join(unknown)} (valid: {', '.join(sorted(allowed))})")
            continue
        missing = [k for k in ("label", "model", "axis", "value") if k not in row]
        value = row.get("value")
        overrides = row.get("overrides", {})
        if missing:
            problems.append(f"{where}: missing {', '.join(missing)}")
        elif isinstance(value, bool) or not isinstance(value, (int, float)) or not (value > 0 and math.isfinite(value)):
            problems.append(f"{where}: value must be a positive number, got {clip(repr(value), 60)}")
        elif row["axis"] not in RIDE_AXES:
            problems.append(f"{where}: unknown axis {clip(repr(row['axis']), 40)} (valid: {', '.join(RIDE_AXES)})")
        elif not isinstance(overrides, Mapping) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in overrides.values()):
            problems.append(f"{where}: overrides must be a table of numbers")
        else:
            out.append(ResponseDatum(str(row["label"]), str(row["model"]), row["axis"], float(value),
                                     str(row.get("set", "nominal")), {k: float(v) for k, v in overrides.items()},
                                     bool(row.get("holdout", False)),
                                     str(row["varies"]) if "varies" in row else None))
    if problems:
        raise IdentificationError(problems)
    return out


def identify_input(data: Sequence[ResponseDatum], forms: Sequence[PeakForm], *, method: str = "auto",
                   n_freq: int = 300, max_nfev: int = 200) -> Identification:
    """Fit the spectra of *forms* so that every fitted datum's model gives its stated peak PSD.

    Raises
    ------
    IdentificationError
        Unknown models or axes, an axis no form describes, or fewer fitted
        data than parameters.
    """
    forms = tuple(forms)
    axes = [f.axis for f in forms]
    if len(set(axes)) != len(axes):
        raise IdentificationError(f"one form per excitation axis, got {axes}")
    models = {d.model: load(d.model) for d in data}
    fitted = [d for d in data if not d.holdout]
    fitted_idx = [i for i, d in enumerate(data) if not d.holdout]
    names = [n for form in forms for n in form.names]
    if len(fitted) < len(names):
        raise IdentificationError(f"{len(fitted)} fitted data for {len(names)} parameters: hold out fewer rows "
                                  "or use fewer peaks")
    lo = np.log([b for form in forms for b in form.bounds()[0]])
    hi = np.log([b for form in forms for b in form.bounds()[1]])
    x0 = np.clip(np.log([s for form in forms for s in form.start()]), lo + 1e-9, hi - 1e-9)

    if method not in ("auto", "linear", "eqlin"):
        raise IdentificationError(f"method must be auto, linear or eqlin, got {method!r}")
    f = np.geomspace(FIT_FREQS[0], FIT_FREQS[-1], n_freq)
    setups = []
    for d in data:                                   # numeric model and operator output of every datum, once
        operator = models[d.model].spec.ride.get("operator", {})
        if d.axis not in operator:
            raise IdentificationError(f"datum {d.label!r}: model {d.model!r} has no operator axis {d.axis!r} "
                                      f"(its axes: {', '.join(operator) or 'none'})")
        setups.append((models[d.model].numeric(d.set, **d.overrides), operator[d.axis]))

    def response(num, output, psd):
        """Operator acceleration PSD as assess_ride computes it (eqlin for nonlinear models under auto).

        Taken straight from the linearization rather than through assess_ride, which builds a
        linearized NumericModel first: the same spectrum (to 1e-14; the exact-recovery test fits data
        made by assess_ride) at a quarter of the cost, on the fit's hot path.
        """
        if num.nonlinear_laws and method != "linear":
            return gaussian_linearization(num, psd, [output], f).psd[output]
        return num.output_psd(f, psd.input_matrix(num.inputs, f), [output]).psd(output)

    def predict(p, which):
        psd = _spectrum(forms, p, f)
        return np.array([peak_value(f, response(*setups[i], psd)) for i in which])

    stated = np.log([d.value for d in fitted])

    def residuals(x):
        return np.log(np.maximum(predict(np.exp(x), fitted_idx), 1e-300)) - stated

    sol = least_squares(residuals, x0, bounds=(lo, hi), diff_step=1e-4, xtol=1e-8, ftol=1e-10, max_nfev=max_nfev)
    p = np.exp(sol.x)
    dof = len(fitted) - len(names)
    rel_std = np.full(len(names), math.nan)
    if dof > 0:
        s2 = float(np.sum(sol.fun ** 2)) / dof
        cov = s2 * np.linalg.pinv(sol.jac.T @ sol.jac)
        rel_std = np.sqrt(np.maximum(np.diag(cov), 0.0))       # std of ln p = relative std of p
    predicted = predict(p, range(len(data)))
    rows = [{"label": d.label, "model": d.model, "axis": d.axis,
             "parameter": d.parameter, "stated": d.value,
             "predicted": float(v), "ratio": float(v / d.value), "holdout": d.holdout}
            for d, v in zip(data, predicted)]
    status = "converged" if sol.success else "not_converged"
    return Identification(forms, dict(zip(names, p.tolist())), dict(zip(names, rel_std.tolist())), rows, status,
                          sol.message, int(sol.nfev))
