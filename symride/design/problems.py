"""Optimisation problems as data: design variables, fixed values, objective and constraints.

A problem file (TOML; the bundled ones, the thesis' sect. 6.2, are in
``symride/design/problems/``) names a model, the parameter set the other
parameters come from, an excitation and:

- ``[variables]``: design variables with bounds, ``NAME = [low, high]`` (SI);
- ``[equal]``: parameters held at a value, ``NAME = value``, or at another
  problem's optimum, ``NAME = { problem = "roll_isolator" }`` (the thesis'
  Ke = Ke* of the bounce-pitch problem);
- ``[objective]``: ``kind`` one of :data:`OBJECTIVES`, with ``axis``
  (operator axis) or ``output``, ``band = [low, high]`` Hz and, for
  ``rss_iso``, ``hours`` (the FDP boundary, default 4);
- ``[[constraints]]``: ``kind`` one of :data:`CONSTRAINTS`, what it reads
  (``axis``, ``output``, ``link`` or ``coordinate``), ``band`` and ``max``
  and/or ``min``;
- ``[thesis_optimum]``: the thesis' optimum, for comparison; ``[notes]``.

Objectives (to minimise): ``rss_iso`` the root sum square over the band of
the operator PSD minus the PSD equivalent of the ISO 2631 (1985) FDP
boundary (eq. 6.1, 6.3, 6.9, 6.17; the sum runs over frequencies 0.05 Hz
apart, as a sum over the thesis' harmonics); ``peak_psd`` the largest PSD
in the band (eq. 6.5, 6.7, 6.11, 6.14); and every numeric criterion of the
criteria table that reads spectra (:mod:`symride.criteria.table`):
``weighted_rms`` (ISO 2631-1:1997), ``vdv`` (the estimated VDV of the daily
exposure), ``seat`` (SEAT), ``msdv``, with ``axis``; ``vector_sum``,
``vdv_estimate``, ``comfort`` (the whole ride: no ``axis`` or ``output``).

Constraints (``g >= 0`` is feasible, as eq. 6.20): ``peak_psd`` and
``peak_travel_psd`` (the largest acceleration or relative-displacement PSD
in the band, eq. 6.2, 6.4, 6.6, 6.8, 6.10, 6.12-6.13, 6.15-6.16, 6.18),
``rms_travel`` (rms relative displacement against the stops) and
``natural_frequency`` (of the mode dominated by ``coordinate``, of the
analysed model), and every criterion an objective may be (``kind = "msdv"``,
``axis = "vertical"``, ``max = 10``).  Each is normalised by its limit:
``g = 1 - value / max`` or ``value / min - 1``.

Every problem is checked when it is loaded (unknown keys, models,
parameters, axes, bounds outside their quantity's range, a variable also
held equal), and every problem is reported at once with the file and line.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._blas import single_thread
from .._io import clip, read_user_file
from .._names import did_you_mean, valid_name
from ..analysis import quadrature
from ..analysis.ranges import DESIGN_RANGE, FIGURE_BAND
from ..criteria import iso2631_1985 as iso85
from ..criteria.axes import RIDE_AXES, is_rotational
from ..criteria.table import CRITERIA, RideQuantities, criteria_names
from ..errors import SymrideError
from ..excitation.library import excitation_spectrum, get_excitation
from ..nonlinear.gaussian import gaussian_linearized_model
from ..nonlinear.methods import SPECTRAL_METHODS, method_problem, resolve_method
from ..registry import load
from ..ride import weighted_item
from ..symbolic.quantities import QUANTITIES
from .catalog import (
    PROBLEMS_DIR,
    RIDE_TARGET,
    SPECTRUM_CONSTRAINTS,
    bundled_problems,
    constraint_label,
    constraint_target,
    path_like,
    resolve_ref,
)
from .optimizers import FEASIBILITY_TOL, PENALTIES
from .plan import plan_for
from .response import DesignResponse, InputSpectrum, MemoInputs, excitation_maximum

# (bundled_problems, PROBLEMS_DIR, path_like and resolve_ref live in .catalog, which lists the problems without
# their models; they are names of this module too)
__all__ = ["Problem", "Constraint", "Objective", "ProblemError", "ProblemEvaluator", "Evaluation", "load_problem",
           "bundled_problems", "objective_problems", "OBJECTIVES", "CONSTRAINTS", "PROBLEMS_DIR", "path_like",
           "resolve_ref"]

#: the objectives and constraints of their own; the criteria table's numeric criteria that read spectra are
#: objectives and constraints too (:func:`objective_kinds`, :func:`constraint_kinds`)
SPECTRUM_OBJECTIVES = ("rss_iso", "peak_psd")


def objective_kinds() -> tuple[str, ...]:
    """Every objective kind: :data:`SPECTRUM_OBJECTIVES` and the table's numeric criteria that read spectra
    (read when asked: a criterion registered later is one)."""
    return SPECTRUM_OBJECTIVES + tuple(criteria_names(numeric=True, needs="psd"))


def constraint_kinds() -> tuple[str, ...]:
    """Every constraint kind: :data:`SPECTRUM_CONSTRAINTS` and the table's criteria (as :func:`objective_kinds`)."""
    return SPECTRUM_CONSTRAINTS + tuple(n for n in criteria_names(numeric=True, needs="psd")
                                        if n not in SPECTRUM_CONSTRAINTS)


#: the objective and constraint kinds of the bundled criteria (the table may hold more: :func:`objective_kinds`)
OBJECTIVES = objective_kinds()
CONSTRAINTS = constraint_kinds()
_TOP_KEYS = {"name", "title", "thesis", "model", "set", "excitation", "method", "variables", "equal", "objective",
             "constraints", "thesis_optimum", "notes", "hours", "penalty"}
_TARGET_KEYS = {"kind", "axis", "output", "link", "coordinate", "band", "max", "min", "max_floor_ratio", "hours",
                "note", "floor"}
#: the sum of the rss objective runs over frequencies this far apart, Hz
RSS_SPACING = 0.05
#: the frequency range (Hz) of a design's spectra (:data:`~symride.analysis.ranges.DESIGN_RANGE`)
F_RANGE = DESIGN_RANGE


class ProblemError(SymrideError, ValueError):
    """A problem file or definition is invalid (file, line and reason)."""


@dataclass(frozen=True)
class Objective:
    kind: str
    axis: str | None = None
    output: str | None = None
    band: tuple = FIGURE_BAND
    hours: float = 4.0

    def __post_init__(self):
        problems = objective_problems(self.kind, self.axis)
        if problems:
            raise ProblemError(problems)

    @property
    def unit(self) -> str:
        """Unit of the objective's value (an acceleration of a rotational axis in rad, else in m)."""
        acc = "rad/s^2" if self.axis is not None and is_rotational(self.axis) else "m/s^2"
        if self.kind in CRITERIA:
            return CRITERIA[self.kind].unit_for(acc)
        return {"rss_iso": f"({acc})^2/Hz", "peak_psd": f"({acc})^2/Hz"}.get(self.kind, "-")


@dataclass(frozen=True)
class Constraint:
    kind: str
    target: str                 # operator axis, output, link or coordinate
    band: tuple = FIGURE_BAND
    max: float | None = None
    min: float | None = None
    max_floor_ratio: float | None = None
    floor_axis: str | None = None        # the floor axis max_floor_ratio reads (default: the target axis)

    def __post_init__(self):
        problems = []
        if self.kind not in constraint_kinds():
            problems.append(f"constraint kind must be one of {', '.join(constraint_kinds())}, got "
                            f"{clip(repr(self.kind), 40)}")
        if self.min is not None and self.max is not None and self.min > self.max:
            problems.append(f"constraint {self.kind}({self.target}): min {self.min:g} > max {self.max:g}: no "
                            "design can meet it")
        if problems:
            raise ProblemError(problems)

    @property
    def label(self) -> str:
        return constraint_label(self.kind, self.target, self.max, self.min, self.max_floor_ratio, self.floor_axis)


@dataclass(frozen=True)
class Problem:
    """A constrained optimisation problem on a model (see the module notes)."""

    name: str
    model: str
    objective: Objective
    variables: Mapping[str, tuple]
    set: str = "nominal"
    excitation: str = "thesis_fit"
    method: str = "auto"
    equal: Mapping[str, object] = field(default_factory=dict)
    constraints: tuple = ()
    title: str = ""
    thesis: str = ""
    thesis_optimum: Mapping[str, float] = field(default_factory=dict)
    notes: tuple = ()
    hours: float = 8.0
    source: str = "<python>"
    penalty: str = "rising"

    @property
    def depends_on(self) -> list[str]:
        """Problems whose optimum this one takes (``[equal]`` entries naming a problem)."""
        return [v["problem"] for v in self.equal.values() if isinstance(v, Mapping)]


def objective_problems(kind, axis: str | None) -> list[str]:
    """What is wrong with an objective of *kind* reading operator *axis* (None: an output); empty when valid.

    The one check of an objective's kind, wherever one is made (a problem file, ``Objective(...)``, the
    front's ``objective=``).

    Examples
    --------
    >>> objective_problems("vdv", "vertical"), objective_problems("sideways", "vertical")[0][:40]
    ([], 'objective kind must be one of rss_iso, p')
    """
    return _kind_problems(kind, axis, "objective", objective_kinds())


def _kind_problems(kind, axis: str | None, what: str, kinds: tuple) -> list[str]:
    """What is wrong with an objective or constraint (*what*) of *kind* on *axis*, against *kinds*."""
    if kind not in kinds:
        if kind in CRITERIA:
            why = "is a verdict, not a number" if not CRITERIA[kind].numeric else \
                "needs a time history (ride --method simulate); a problem evaluates spectra"
            return [f"{what} kind {kind!r} {why} ({what} kinds: {', '.join(kinds)})"]
        return [f"{what} kind must be one of {', '.join(kinds)}, got {clip(repr(kind), 40)}"]
    c = CRITERIA.get(kind) if kind not in SPECTRUM_OBJECTIVES + SPECTRUM_CONSTRAINTS else None
    if c is not None and c.scope == "ride":
        return [] if axis is None else [f"a {kind} {what} is a value of the whole ride: give no axis or output"]
    if c is not None and axis is None:
        return [f"a {kind} {what} reads an operator axis (axis = one of "
                f"{', '.join(a for a in RIDE_AXES if c.applies(a))})"]
    if axis is not None and axis not in RIDE_AXES:
        return [f"unknown operator axis {clip(repr(axis), 40)} (valid: {', '.join(RIDE_AXES)})"]
    if c is not None and not c.applies(axis):
        return [f"criterion {kind} applies to the {', '.join(c.axes)} axis, not {axis!r}"]
    if kind == "rss_iso" and axis is not None and is_rotational(axis):
        return ["rss_iso needs a translational axis (the FDP boundaries)"]
    return []


def _line_of(text: str, key: str) -> int | None:
    for i, line in enumerate(text.splitlines(), 1):
        if line.split("=")[0].strip().strip('"') == key or line.strip() == f"[{key}]":
            return i
    return None


def problem_key(problem: Problem) -> str:
    """What identifies a problem in a chain of ``[equal]`` dependencies: its file's resolved path (its name
    for a problem not read from a file)."""
    return problem.name if problem.source.startswith("<") else str(Path(problem.source).resolve())


def _table(data: Mapping, key: str, where, problems: list) -> Mapping:
    """``data[key]`` when it is a table (absent: empty); otherwise a problem and an empty table."""
    value = data.get(key, {})
    if not isinstance(value, Mapping):
        problems.append(f"{where(key)}: [{key}] must be a table of NAME = value, got {clip(repr(value), 40)}")
        return {}
    return value


def _band(value, where, problems) -> tuple:
    if value is None:
        return FIGURE_BAND
    if not (isinstance(value, list) and len(value) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
            and 0 < value[0] < value[1] <= 80):
        problems.append(f"{where}: band must be [low, high] with 0 < low < high <= 80 Hz, got {clip(repr(value), 60)}")
        return FIGURE_BAND
    return (float(value[0]), float(value[1]))


def load_problem(name_or_path: str | Path) -> Problem:
    """A bundled problem by name (:func:`bundled_problems`) or a problem file by path.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        A bundled problem's name or a problem file's path."""
    text_name = str(name_or_path)
    path = PROBLEMS_DIR / f"{text_name}.toml"
    if not (text_name.endswith(".toml") or "/" in text_name) and path.is_file():
        pass
    else:
        path = Path(text_name)
        if not path.is_file():
            raise ProblemError(f"unknown problem {clip(repr(text_name), 60)}: not a bundled problem (valid: "
                               f"{', '.join(bundled_problems())}) nor a problem file"
                               f"{did_you_mean(text_name, bundled_problems())}")
    text = read_user_file(path, "problem file", ProblemError, max_bytes=256 * 1024)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ProblemError(f"{path}: not valid TOML: {exc}") from None
    return problem_from_data(data, str(path), text)


def problem_from_data(data: Mapping, source: str = "<data>", text: str = "") -> Problem:
    """Validate a problem's TOML data (every problem reported at once) and build it."""
    problems: list[str] = []

    def where(key):
        line = _line_of(text, key) if text else None
        return f"{source}:{line if line else '?'}"

    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        problems.append(f"{where(unknown[0])}: unknown key(s) {', '.join(unknown)} (valid: {', '.join(sorted(_TOP_KEYS))})")
    for key in ("name", "model", "objective", "variables"):
        if key not in data:
            problems.append(f"{source}: missing {key!r}")
    if problems:
        raise ProblemError(problems)
    name = data["name"]
    if not (isinstance(name, str) and valid_name(name)):
        problems.append(f"{where('name')}: name must be a plain identifier, got {clip(repr(name), 60)}")
    model_ref = resolve_ref(str(data["model"]), source)
    try:
        model = load(model_ref)
    except (SymrideError, ValueError, OSError) as exc:
        raise ProblemError(f"{where('model')}: {exc}") from None
    set_name = str(data.get("set", "nominal"))
    if set_name not in model.spec.sets:
        problems.append(f"{where('set')}: model {model.name!r} has no set {set_name!r} "
                        f"(valid: {', '.join(model.spec.sets)})")
        raise ProblemError(problems)
    params = {p.name: p for p in model.symbolic.parameters}
    operator = dict(model.spec.ride.get("operator", {}))
    links = list(model.spec.ride.get("suspension", []))
    num = model.numeric(set_name)
    names = num.output_names

    variables = {}
    raw_vars = data["variables"]
    if not isinstance(raw_vars, Mapping) or not raw_vars:
        problems.append(f"{where('variables')}: [variables] must give NAME = [low, high] for at least one parameter")
        raw_vars = {}
    for var, bounds in raw_vars.items():
        w = where(var)
        if var not in params:
            problems.append(f"{w}: unknown design variable {var!r}{did_you_mean(var, params)} "
                            f"(parameters: {', '.join(params)})")
        elif params[var].derived:
            problems.append(f"{w}: {var} is derived from other parameters; it cannot be a design variable")
        elif not (isinstance(bounds, list) and len(bounds) == 2 and all(
                isinstance(b, (int, float)) and not isinstance(b, bool) and math.isfinite(b) for b in bounds)):
            problems.append(f"{w}: {var} needs [low, high], got {clip(repr(bounds), 60)}")
        elif not bounds[0] < bounds[1]:
            problems.append(f"{w}: {var}: bounds must satisfy low < high, got {bounds}")
        else:
            for b in bounds:
                reason = _quantity_check(params[var], float(b))
                if reason:
                    problems.append(f"{w}: {var} bound {b!r} {reason}")
            variables[var] = (float(bounds[0]), float(bounds[1]))
    equal = {}
    for par, value in _table(data, "equal", where, problems).items():
        w = where(par)
        if par not in params:
            problems.append(f"{w}: unknown parameter {par!r} in [equal]{did_you_mean(par, params)}")
        elif par in variables:
            problems.append(f"{w}: {par} is both a design variable and held equal")
        elif isinstance(value, Mapping):
            if set(value) != {"problem"} or not isinstance(value["problem"], str):
                problems.append(f"{w}: {par} = {{ problem = NAME }} takes another problem's optimum, got {value!r}")
            else:
                equal[par] = {"problem": resolve_ref(value["problem"], source)}
        elif isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
            equal[par] = float(value)
        else:
            problems.append(f"{w}: {par} must be a number or {{ problem = NAME }}, got {clip(repr(value), 60)}")
    obj = data["objective"]
    objective = None
    if not isinstance(obj, Mapping):
        problems.append(f"{where('objective')}: [objective] must be a table")
    else:
        found = len(problems)
        bad = sorted(set(obj) - _TARGET_KEYS)
        kind = obj.get("kind")
        if bad:
            problems.append(f"{where('objective')}: unknown objective key(s) {', '.join(bad)}")
        axis, output = obj.get("axis"), obj.get("output")
        ride_wide = kind in CRITERIA and CRITERIA[kind].scope == "ride"
        if ride_wide and kind in objective_kinds():
            if axis is not None or output is not None:
                problems.append(f"{where('objective')}: a {kind} objective is a value of the whole ride: give no "
                                "axis or output")
        elif (axis is None) == (output is None):
            problems.append(f"{where('objective')}: the objective reads an operator axis or an output (one of them)")
        elif axis is not None and axis not in operator:
            problems.append(f"{where('objective')}: model {model.name!r} has no operator axis {clip(repr(axis), 40)} "
                            f"(its axes: {', '.join(operator)})")
        elif output is not None and output not in names:
            problems.append(f"{where('objective')}: unknown output {clip(repr(output), 40)}"
                            f"{did_you_mean(str(output), names)}")
        else:
            problems += [f"{where('objective')}: {m}" for m in objective_problems(kind, axis)]
        if axis is None and kind not in objective_kinds():
            problems += [f"{where('objective')}: {m}" for m in objective_problems(kind, None)]
        hours = obj.get("hours", 4.0)
        if isinstance(hours, bool) or not (isinstance(hours, (int, float)) and 1 / 60 <= hours <= 24):
            problems.append(f"{where('objective')}: hours must be 1/60 to 24, got {clip(repr(hours), 40)}")
            hours = 4.0
        band = _band(obj.get("band"), where("objective"), problems)
        if len(problems) == found:
            objective = Objective(str(kind), axis, output, band, float(hours))

    constraints = []
    raw_cons = data.get("constraints", [])
    if not isinstance(raw_cons, list):
        problems.append(f"{where('constraints')}: use [[constraints]] entries")
        raw_cons = []
    for i, c in enumerate(raw_cons, 1):
        w = f"{source}: constraint {i}"
        if not isinstance(c, Mapping):
            problems.append(f"{w}: must be a table ([[constraints]] with kind = ...), got {clip(repr(c), 40)}")
            continue
        bad = sorted(set(c) - _TARGET_KEYS)
        kind = c.get("kind")
        if bad:
            problems.append(f"{w}: unknown key(s) {', '.join(bad)} (valid: {', '.join(sorted(_TARGET_KEYS))})")
            continue
        if kind not in constraint_kinds():
            problems += [f"{w}: {m}" for m in _kind_problems(kind, None, "constraint", constraint_kinds())]
            continue
        lo, hi, ratio = c.get("min"), c.get("max"), c.get("max_floor_ratio")
        if lo is None and hi is None and ratio is None:
            problems.append(f"{w}: needs max, min or max_floor_ratio")
            continue
        if any(v is not None and (isinstance(v, bool) or not (isinstance(v, (int, float)) and v > 0
                                                               and math.isfinite(v))) for v in (lo, hi, ratio)):
            problems.append(f"{w}: max, min and max_floor_ratio must be positive numbers, got "
                            f"{clip(repr({k: c[k] for k in ('max', 'min', 'max_floor_ratio') if k in c}), 80)}")
            continue
        if lo is not None and hi is not None and lo > hi:
            problems.append(f"{w}: {kind}: min {lo:g} > max {hi:g}: no design can meet it")
            continue
        floor_axes = model.spec.ride.get("floor", {})
        floor_axis = c.get("floor")
        if floor_axis is not None and (ratio is None or floor_axis not in floor_axes):
            problems.append(f"{w}: floor = AXIS names the floor axis whose peak max_floor_ratio multiplies (the "
                            f"model's floor axes: {', '.join(floor_axes) or 'none'}), got {clip(repr(floor_axis), 40)}"
                            + ("" if ratio is not None else " without max_floor_ratio"))
            continue
        if ratio is not None and (kind != "peak_psd" or (floor_axis or c.get("axis")) not in floor_axes):
            problems.append(f"{w}: max_floor_ratio bounds the peak_psd of an operator axis (or of an output, with "
                            f"floor = AXIS) by the floor's peak on that axis (the model's floor axes: "
                            f"{', '.join(floor_axes) or 'none'})")
            continue
        target = constraint_target(c, kind)
        if kind not in SPECTRUM_CONSTRAINTS:             # a criterion of the table: an operator axis or the ride
            found = [m for m in _kind_problems(kind, c.get("axis"), "constraint", constraint_kinds())]
            if c.get("axis") is not None and c["axis"] not in operator:
                found.append(f"model {model.name!r} has no operator axis {clip(repr(c['axis']), 40)} (its axes: "
                             f"{', '.join(operator)})")
            if any(c.get(k) is not None for k in ("link", "coordinate", "output")):
                found.append(f"a {kind} constraint reads an operator axis (axis =) or the whole ride, not a link, "
                             "coordinate or output")
            if found:
                problems += [f"{w}: {m}" for m in found]
                continue
        elif kind in ("peak_travel_psd", "rms_travel"):
            if (c.get("link") or c.get("output")) not in names:
                problems.append(f"{w}: {kind} reads a link or an output (link = NAME; the model's suspension "
                                f"links: {', '.join(links) or 'none'})")
                continue
        elif kind == "natural_frequency":
            if c.get("coordinate") not in num.coordinates:
                problems.append(f"{w}: natural_frequency reads the mode of a coordinate (coordinate = NAME, one of "
                                f"{', '.join(num.coordinates)})")
                continue
        elif c.get("axis") is not None:
            if c["axis"] not in operator:
                problems.append(f"{w}: unknown operator axis {clip(repr(c['axis']), 40)} (valid: "
                                f"{', '.join(operator)})")
                continue
        elif c.get("output") not in names:
            problems.append(f"{w}: peak_psd reads an operator axis or an output (axis = / output =)")
            continue
        constraints.append(Constraint(kind, str(target), _band(c.get("band"), w, problems),
                                      None if hi is None else float(hi), None if lo is None else float(lo),
                                      None if ratio is None else float(ratio),
                                      None if floor_axis is None else str(floor_axis)))

    optimum = {}
    for par, value in _table(data, "thesis_optimum", where, problems).items():
        if par not in params or isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            problems.append(f"{where(par)}: thesis_optimum: {par!r} must be a parameter with a number")
        else:
            optimum[par] = float(value)
    method = str(data.get("method", "auto"))
    if method_problem(method, SPECTRAL_METHODS):
        problems.append(f"{where('method')}: {method_problem(method, SPECTRAL_METHODS)}")
    penalty = data.get("penalty", "rising")
    if penalty not in PENALTIES:
        problems.append(f"{where('penalty')}: penalty must be one of {', '.join(PENALTIES)} (Hooke-Jeeves' penalty: "
                        f"fixed = eq. 6.25, rising = eq. 6.23), got {clip(repr(penalty), 40)}")
        penalty = "rising"
    try:
        get_excitation(str(data.get("excitation", "thesis_fit")))
    except (SymrideError, ValueError, OSError) as exc:
        problems.append(f"{where('excitation')}: {exc}")
    day = data.get("hours", 8.0)
    if isinstance(day, bool) or not isinstance(day, (int, float)) or not (1 / 60 <= day <= 24):
        problems.append(f"{where('hours')}: hours (the daily exposure of vdv objectives) must be 1/60 to 24, "
                        f"got {clip(repr(day), 40)}")
        day = 8.0
    notes = data.get("notes", [])
    if not (isinstance(notes, list) and all(isinstance(n, str) for n in notes)):
        problems.append(f"{where('notes')}: notes must be a list of strings")
        notes = []
    if problems:
        raise ProblemError(problems)
    return Problem(name, model.name if source.startswith("<") else model_ref, objective, variables,
                   set_name, str(data.get("excitation", "thesis_fit")), method, equal, tuple(constraints),
                   str(data.get("title", "")), str(data.get("thesis", "")), optimum, tuple(notes),
                   float(day), source, str(penalty))


def _quantity_check(param, value: float) -> str | None:
    return QUANTITIES[param.quantity].check(value)


@dataclass(frozen=True)
class Evaluation:
    """One design's objective and constraints.

    Attributes
    ----------
    values : the model parameters the design sets (variables and equalities)
    objective : float
    constraints : list of dict: label, value, limit ("max"/"min" and the number), g (>= 0 feasible); a
        maximum over frequency also gives ``frequency_hz`` (where it is) and ``unbounded``
    converged : bool
        The Gaussian linearization of the design's nonlinear laws reached its fixed point and every integral
        over frequency converged (True for a linear evaluation with converged integrals); the spectra of one
        that did not are not the design's.
    warnings : tuple of str
        One sentence per maximum (objective or constraint) that sits on a near-undamped mode of the
        (linearized) model, naming the mode: its value grows without bound as that mode's damping goes to
        zero, so it measures how close to singular the design is (:attr:`unbounded`).
    objective_frequency : float or None
        Where the objective's maximum is (Hz), for a peak objective.
    """

    values: dict
    objective: float
    constraints: list
    converged: bool = True
    warnings: tuple = ()
    objective_frequency: float | None = None

    @property
    def feasible(self) -> bool:
        """Every constraint met, within the optimisers' feasibility tolerance (1e-6 of its limit), on a
        converged linearization."""
        return self.converged and all(c["g"] >= -FEASIBILITY_TOL for c in self.constraints)

    unbounded = property(lambda self: bool(self.warnings),
                         doc="The objective or a constraint is a maximum on a near-undamped mode (:attr:`warnings`).")


class ProblemEvaluator:
    """Evaluates a problem's objective and constraints for design-variable values.

    The model is derived once; each call builds the numeric model, linearizes the nonlinear laws (Gaussian,
    when the method asks for it) with their variances integrated off the grid (adaptive quadrature on the
    linearized model's own panels: :func:`~symride.nonlinear.gaussian.gaussian_linearization` with
    ``spectrum=``), and reads every maximum over frequency as the maximum of the continuous curve and every
    integral on a converged quadrature (:class:`~symride.design.response.DesignResponse`).  The *n_freq*
    log-spaced frequencies over 0.1-20 Hz only seed the maxima and the linearization's first estimate: the
    numbers do not depend on them.  :attr:`plan` (:func:`symride.design.plan.plan_for`, None: no plan)
    evaluates a seat's problem to the same numbers without building those objects.
    """

    def __init__(self, problem: Problem, equal_values: Mapping[str, float] | None = None, n_freq: int = 240):
        if isinstance(n_freq, bool) or not isinstance(n_freq, int) or not 16 <= n_freq <= 20_000:
            raise ProblemError(f"n_freq must be an integer from 16 to 20000, got {n_freq!r}")
        self.problem, self.model = problem, load(problem.model)
        self.psd = get_excitation(problem.excitation)
        self.spectrum = excitation_spectrum(problem.excitation)
        fixed = {}
        for par, v in problem.equal.items():
            if isinstance(v, Mapping):
                if equal_values is None or par not in equal_values:
                    raise ProblemError(f"problem {problem.name!r}: {par} takes the optimum of problem "
                                       f"{v['problem']!r}: solve that first (symride.optimize does)")
                fixed[par] = float(equal_values[par])
            else:
                fixed[par] = float(v)
        self.fixed = fixed
        lo, hi = problem.objective.band
        self.rss_f = np.arange(lo, hi + 1e-9, RSS_SPACING)
        self.f = np.geomspace(F_RANGE[0], F_RANGE[1], n_freq)
        self.evaluations = 0
        floor = self.model.spec.ride.get("floor", {})
        self._check_targets(floor)
        # what every design reads of the excitation, for the model's inputs alone, kept on the fixed grids
        inputs = [c.name for c in self.model.symbolic.inputs]
        self.input_psd = MemoInputs(self.psd, inputs)
        shared = quadrature.resonance_edges(*F_RANGE, (), self.spectrum.breakpoints)  # every design's panels
        self.input_spectrum = InputSpectrum(self.spectrum, inputs, quadrature.kronrod_rule(shared)[0])
        o = problem.objective
        self.rss_boundary = (iso85.boundary_psd(RIDE_AXES[o.axis].criterion if o.axis else "vertical", o.hours,
                                                self.rss_f) if o.kind == "rss_iso" else None)
        self.limits = []                                 # the upper bound of each constraint (None: no max)
        for c in problem.constraints:
            limit = c.max
            if c.max_floor_ratio is not None:
                peak = excitation_maximum(self.spectrum, floor[c.floor_axis or c.target], c.band, self.f).value
                limit = min(limit if limit is not None else math.inf, c.max_floor_ratio * peak)
            self.limits.append(limit)
        self.plan = plan_for(self)                       # the fast path of a problem it covers (None: none)

    def _check_targets(self, floor: Mapping) -> None:
        """Every axis, output, link and coordinate the problem reads is the model's (a Problem made in Python
        skips the file's checks): one error naming each unknown one and the valid names."""
        p, problems = self.problem, []
        operator = self.model.spec.ride.get("operator", {})
        num = self.model.numeric(p.set) if p.set in self.model.spec.sets else None
        if num is None:
            raise ProblemError(f"problem {p.name!r}: model {self.model.name!r} has no set {p.set!r} "
                               f"(valid: {', '.join(self.model.spec.sets)})")
        outputs = list(num.output_names)
        o = p.objective
        if o.kind in CRITERIA and CRITERIA[o.kind].scope == "ride":
            pass
        elif o.axis is not None and o.axis not in operator:
            problems.append(f"objective: model {self.model.name!r} has no operator axis {o.axis!r} "
                            f"(its axes: {', '.join(operator) or 'none'})")
        elif o.axis is None and o.output not in outputs:
            problems.append(f"objective: unknown output {clip(repr(o.output), 40)}{did_you_mean(str(o.output), outputs)}")
        for c in p.constraints:
            if c.kind == "natural_frequency":
                valid = list(num.coordinates)
            elif c.kind not in SPECTRUM_CONSTRAINTS:
                valid = [RIDE_TARGET] if CRITERIA[c.kind].scope == "ride" else \
                    [a for a in operator if CRITERIA[c.kind].applies(a)]
            elif c.kind == "peak_psd":
                valid = list(operator) + outputs
            else:
                valid = outputs
            if c.target not in valid:
                problems.append(f"constraint {c.label}: unknown target {clip(repr(c.target), 40)} (valid: "
                                f"{', '.join(valid[:30])})")
            elif c.max_floor_ratio is not None and (c.floor_axis or c.target) not in floor:
                problems.append(f"constraint {c.label}: max_floor_ratio needs a floor axis (the model's: "
                                f"{', '.join(floor) or 'none'})")
        if problems:
            raise ProblemError([f"problem {p.name!r}: {m}" for m in problems])

    def linearize(self, num):
        """``(linear model, converged)``: *num* itself when linear (or the method is ``linear``), else its
        Gaussian linearization under the problem's excitation, the variances integrated off the grid."""
        if resolve_method(self.problem.method, num) == "linear":
            return num, True
        lin, g = gaussian_linearized_model(num, self.input_psd, self.f, spectrum=self.input_spectrum,
                                           receptance="modal")
        return lin, bool(g.converged.all())

    def __call__(self, x: Mapping[str, float]) -> Evaluation:
        """The objective and constraints of the design *x* (design-variable values, SI)."""
        with single_thread():  # small matrices throughout: one BLAS thread, set once, not per product
            return self._evaluate(x)

    def _evaluate(self, x: Mapping[str, float]) -> Evaluation:
        self.evaluations += 1
        values = {**self.fixed, **{k: float(v) for k, v in x.items()}}
        if self.plan is not None and (fast := self.plan(values)) is not None:  # None: a design it cannot take
            return Evaluation(values, *fast)
        num = self.model.numeric(self.problem.set, **values)
        lin, converged = self.linearize(num)
        resp = DesignResponse(lin, self.input_spectrum, self.f)
        operator = self.model.spec.ride.get("operator", {})
        p = self.problem
        warnings: list[str] = []

        def peak(output, band, quantity, what):
            m = resp.maximum(output, band, quantity)
            if m.unbounded:
                warnings.append(f"{what}: {m.warning}")
            return m

        o = p.objective
        out = operator[o.axis] if o.axis else (o.output or "")
        integrals = self._integrals(resp, num)
        converged = converged and integrals[1]
        objective_frequency = None
        if o.kind == "rss_iso":
            s = resp.psd(out, self.rss_f, keep=True)
            objective = float(math.sqrt(np.sum((s - self.rss_boundary) ** 2)))
        elif o.kind == "peak_psd":
            m = peak(out, o.band, "acceleration", f"objective peak_psd({out})")
            objective, objective_frequency = float(m.value), float(m.frequency)
        else:                                            # a criterion of the table (Objective refuses others)
            objective = self._criterion(o.kind, o.axis, integrals[0], "objective")
        cons = []
        modes = lin.modes() if any(c.kind == "natural_frequency" for c in p.constraints) else None
        for c, limit in zip(p.constraints, self.limits):
            extra = {}
            if c.kind in ("peak_psd", "peak_travel_psd"):
                target = operator.get(c.target, c.target) if c.kind == "peak_psd" else c.target
                m = peak(target, c.band, "acceleration" if c.kind == "peak_psd" else "displacement",
                         f"constraint {c.label}")
                v = float(m.value)
                extra = {"frequency_hz": float(m.frequency), "unbounded": m.unbounded}
            elif c.kind == "rms_travel":
                v = math.sqrt(max(integrals[0][("travel", c.target)], 0.0))
            elif c.kind not in SPECTRUM_CONSTRAINTS:
                v = self._criterion(c.kind, None if c.target == RIDE_TARGET else c.target, integrals[0],
                                    f"constraint {c.label}")
            else:
                v = min((m.frequency_hz for m in modes if m.coordinate == c.target), default=math.nan)
            g = min(1 - v / limit if limit is not None else math.inf,
                    v / c.min - 1 if c.min is not None else math.inf)
            cons.append({"label": c.label, "value": v, "max": limit, "min": c.min,
                         "g": -math.inf if math.isnan(v) else g, **extra})
        return Evaluation(values, objective, cons, converged, tuple(warnings), objective_frequency)

    def _integrals(self, resp: DesignResponse, num) -> tuple[dict, bool]:
        """The mean squares the objective and the constraints read, by one adaptive integration over
        :data:`F_RANGE`: ``({key: value}, converged)``."""
        p, o = self.problem, self.problem.objective
        items, keys = [], []
        reads = [(o.kind, o.axis)] if o.kind in CRITERIA else []
        reads += [(c.kind, None if c.target == RIDE_TARGET else c.target) for c in p.constraints
                  if c.kind not in SPECTRUM_CONSTRAINTS]
        for kind, axis in reads:
            for key, item in self._criterion_items(CRITERIA[kind], axis, num):
                if key not in keys:
                    items.append(item)
                    keys.append(key)
        for c in p.constraints:
            if c.kind == "rms_travel" and ("travel", c.target) not in keys:
                items.append(("displacement", c.target, None))
                keys.append(("travel", c.target))
        if not items:
            return {}, True
        values, q = resp.integrals(items, *F_RANGE)
        return dict(zip(keys, (float(v) for v in values))), bool(q.converged)

    def _criterion_axes(self, c, axis: str | None) -> list[str]:
        """The operator axes criterion *c* reads: *axis* (an ``axis`` criterion), else those it applies to."""
        operator = self.model.spec.ride.get("operator", {})
        return [axis] if c.scope == "axis" else [a for a in operator if c.applies(a)]

    def _criterion_items(self, c, axis: str | None, num) -> list[tuple]:
        """``[(key, integral item)]`` of the mean squares criterion *c* reads: each axis' own weighting, the
        further weightings it names, and the floor's (each axis of the model with a floor)."""
        operator = self.model.spec.ride.get("operator", {})
        floors = self.model.spec.ride.get("floor", {})
        out = []
        for a in self._criterion_axes(c, axis):
            kind, name, own = weighted_item(num, operator[a], a)
            for w in (own, *c.weightings(a)):
                out.append((("w", a, w), (kind, name, w)))
            if c.reads_floor and a in floors:
                out.append((("floor", a), weighted_item(num, floors[a], a)))
        return out

    def _criterion(self, kind: str, axis: str | None, ms: dict, what: str) -> float:
        """Criterion *kind* (of *axis*) from the mean squares *ms* (:meth:`_integrals`); one that does not
        apply (SEAT without a floor) is an error naming it."""
        c = CRITERIA[kind]
        axes = self._criterion_axes(c, axis)
        rms = {k: math.sqrt(max(v, 0.0)) for k, v in ms.items()}
        q = RideQuantities(self.problem.hours, {a: RIDE_AXES[a][1] for a in axes},
                           {a: RIDE_AXES[a][2] for a in axes},
                           {a: "rad/s^2" if RIDE_AXES[a][0] == "rotational" else "m/s^2" for a in axes},
                           {a: rms[("w", a, RIDE_AXES[a][1])] for a in axes},
                           {a: rms[("floor", a)] for a in axes if ("floor", a) in rms},
                           {(k[1], k[2]): v for k, v in rms.items() if k[0] == "w" and k[2] != RIDE_AXES[k[1]][1]})
        value = c.evaluate(q, axis if c.scope == "axis" else None)
        if value is None:
            raise ProblemError(f"problem {self.problem.name!r}: {what}: criterion {kind!r} does not apply to "
                               f"{axis or 'the ride'} of model {self.model.name!r} (SEAT needs the model's floor)")
        return value
