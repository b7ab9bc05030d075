"""Ride criteria as a table: name -> :class:`Criterion`, read by the ride, sweeps, problems, the report and the CLI.

A criterion is one number (or verdict) computed from the ride quantities of
an assessment (:class:`RideQuantities`): the weighted rms of each operator
axis (integrated over frequency from the model's response), the weighted rms
of the floor under the seat, the mean squares under further weightings a
criterion asks for (``Wf`` for motion sickness), and under
``method="simulate"`` the operator's acceleration time histories.  Every
layer looks criteria up here (:func:`get_criterion`, :func:`check_criteria`)
and refuses an unknown name with the valid ones.

The bundled criteria are the modules of this package (each registers its
classes when imported; :data:`CRITERIA` imports them all):
:mod:`~symride.criteria.standard` (weighted rms, SEAT, the estimated VDV,
the health vector sum and verdict), :mod:`~symride.criteria.comfort` (ISO
2631-1 Annex C), :mod:`~symride.criteria.motion_sickness` (MSDV) and
:mod:`~symride.criteria.time_history` (VDV, MTVV and crest factor of the
simulated weighted acceleration).  A criterion of your own is a subclass of
:class:`Criterion` given to :func:`register_criterion`; docs/ride.md
("Writing a criterion") shows one.

Examples
--------
>>> from symride.criteria.table import get_criterion
>>> c = get_criterion("msdv")
>>> c.scope, c.unit_for("m/s^2"), sorted(c.needs)
('axis', 'm/s^1.5', ['psd'])
"""

from __future__ import annotations

import abc
import importlib
import math
import pkgutil
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import numpy as np

from .._io import clip
from .._names import did_you_mean, valid_name
from . import iso2631_1997 as iso97
from .iso2631_1985 import CriterionError

__all__ = [
    "Criterion",
    "RideQuantities",
    "CRITERIA",
    "NEEDS",
    "SCOPES",
    "register_criterion",
    "get_criterion",
    "check_criteria",
    "criteria_names",
    "unregister_criterion",
    "evaluate_all",
]

#: what a criterion may need: ``psd`` (the ride's spectra, integrated over frequency) and/or ``history``
#: (the operator's acceleration time histories: ``method="simulate"`` only)
NEEDS = ("psd", "history")
#: ``axis``: one value per operator axis it applies to; ``ride``: one value for the whole ride
SCOPES = ("axis", "ride")


@dataclass(frozen=True)
class RideQuantities:
    """The ride quantities a criterion computes from (one assessment; SI units).

    Attributes
    ----------
    hours : float
        Daily exposure, h.
    weightings : dict of axis name to str
        The ISO 2631-1:1997 weighting of each operator axis (``Wk`` vertical, ``Wd`` horizontal, ``We``
        rotational).
    directions : dict of axis name to str or None
        The ISO 2631-1 direction of each axis (``x``, ``y``, ``z``; None for a rotational axis).
    rms_units : dict of axis name to str
        The unit of each axis' acceleration rms (``m/s^2`` or ``rad/s^2``).
    weighted_rms : dict of axis name to float
        Weighted rms of each axis under its own weighting.
    floor_weighted_rms : dict of axis name to float
        Weighted rms of the floor under the seat, for the axes whose floor the model names.
    extra_weighted_rms : dict of (axis, weighting) to float
        Weighted rms under the further weightings the criteria asked for (:meth:`Criterion.weightings`).
    histories : dict of axis name to array, or None
        Unweighted acceleration time history of each axis (``method="simulate"``), sampled at *fs*.
    fs : float or None
        Sampling rate of the histories, Hz.
    """

    hours: float
    weightings: Mapping[str, str]
    directions: Mapping[str, str | None]
    rms_units: Mapping[str, str]
    weighted_rms: Mapping[str, float]
    floor_weighted_rms: Mapping[str, float] = field(default_factory=dict)
    extra_weighted_rms: Mapping[tuple, float] = field(default_factory=dict)
    histories: Mapping[str, np.ndarray] | None = None
    fs: float | None = None

    @property
    def axes(self) -> list[str]:
        """The operator axes assessed."""
        return list(self.weighted_rms)

    @property
    def seconds(self) -> float:
        """The daily exposure in seconds."""
        return self.hours * 3600.0

    def weighted(self, axis: str, weighting: str | None = None) -> float:
        """Weighted rms of *axis* under *weighting* (default: the axis' own)."""
        if weighting is None or weighting == self.weightings.get(axis):
            return self.weighted_rms[axis]
        if (axis, weighting) not in self.extra_weighted_rms:
            raise CriterionError(
                f"the ride computed no {weighting}-weighted rms of axis {axis!r}: a criterion "
                "reading it must list it in its weightings()"
            )
        return self.extra_weighted_rms[(axis, weighting)]

    def weighted_history(self, axis: str, weighting: str | None = None) -> np.ndarray:
        """The acceleration time history of *axis* weighted by *weighting* (default: the axis' own), in the
        frequency domain (:func:`~symride.criteria.iso2631_1997.weight_in_frequency_domain`)."""
        if self.histories is None or axis not in self.histories:
            raise CriterionError(f"no time history of axis {axis!r}: criteria that need one take method='simulate'")
        return iso97.weight_in_frequency_domain(weighting or self.weightings[axis], self.histories[axis], self.fs)

    @property
    def history_seconds(self) -> float:
        """Duration of the time histories, s (0 without them)."""
        if not self.histories:
            return 0.0
        return next(iter(self.histories.values())).size / self.fs


class Criterion(abc.ABC):
    """A ride criterion: what it is, what it needs and how its value follows from the ride quantities.

    The contract (a subclass sets the class attributes and implements :meth:`compute`):

    * ``name``: its key in the table (an identifier): the name users give
      (``symride ride --criteria``, a problem's ``kind``, a sweep's metric
      ``AXIS.name`` or ``name``, a report recipe's ``criteria``);
    * ``title`` and ``source``: what it is and the standard or paper that
      defines it (shown by ``symride criteria`` and the docs);
    * ``unit``: the unit of its value; ``{acc}`` stands for the axis'
      acceleration unit (``m/s^2`` or ``rad/s^2``) and ``{len}`` for its
      length unit (``m`` or ``rad``) (:meth:`unit_for`);
    * ``scope``: ``"axis"`` (one value per operator axis in ``axes``) or
      ``"ride"`` (one value for the ride, reading the axes it needs);
    * ``axes``: the operator axes it applies to (``None``: every axis);
    * ``needs``: a subset of :data:`NEEDS`: ``{"psd"}`` (the spectra's
      integrals: every method), ``{"history"}`` (a simulated time history:
      ``method="simulate"`` only; ``None`` under the other methods);
    * ``numeric``: True for a number (a sweep metric, an optimisation
      objective or constraint); False for a verdict (text or a list of text,
      reported only);
    * ``json_key``: the key of its value in ``symride ride --json`` (an
      axis' entry or the top level; default: ``name``);
    * ``reads_floor``: True when it reads the floor's weighted rms
      (:attr:`RideQuantities.floor_weighted_rms`; SEAT): an optimisation
      then integrates the floor's spectrum too.

    :meth:`compute` takes the :class:`RideQuantities` of one assessment and
    the axis (None for a ``ride`` criterion) and returns the value, or None
    where it does not apply (no floor for SEAT, no translational axis for a
    vector sum).  It must not change *q*.  :meth:`weightings` names further
    weightings whose mean squares it reads (:meth:`RideQuantities.weighted`).
    """

    name: ClassVar[str]
    title: ClassVar[str] = ""
    source: ClassVar[str] = ""
    unit: ClassVar[str] = "-"
    scope: ClassVar[str] = "axis"
    axes: ClassVar[tuple[str, ...] | None] = None
    needs: ClassVar[frozenset] = frozenset({"psd"})
    numeric: ClassVar[bool] = True
    json_key: ClassVar[str | None] = None
    reads_floor: ClassVar[bool] = False

    @abc.abstractmethod
    def compute(self, q: RideQuantities, axis: str | None):
        """The value from the ride quantities *q* (of *axis*, for an ``axis`` criterion); None where it does
        not apply."""

    def weightings(self, axis: str) -> tuple[str, ...]:
        """Weightings besides the axis' own whose weighted rms of *axis* the criterion reads (default none)."""
        return ()

    def applies(self, axis: str) -> bool:
        """Whether the criterion reads (``axis`` scope: is computed for) operator *axis*."""
        return self.axes is None or axis in self.axes

    @property
    def key(self) -> str:
        """The JSON key of the value (:attr:`json_key`, else :attr:`name`)."""
        return self.json_key or self.name

    def unit_for(self, rms_unit: str = "m/s^2") -> str:
        """The unit of the value for an axis whose acceleration rms is in *rms_unit*."""
        return self.unit.format(acc=rms_unit, len=rms_unit.split("/")[0])

    def evaluate(self, q: RideQuantities, axis: str | None = None):
        """:meth:`compute`, None where the criterion needs a time history *q* lacks.  A value of the wrong
        kind (a number's is a real number, NaN allowed; a verdict's text or a list of text), or an arithmetic,
        lookup or value error inside :meth:`compute`, is a :class:`~symride.CriterionError` naming the
        criterion and the axis."""
        if "history" in self.needs and q.histories is None:
            return None
        try:
            value = self.compute(q, axis)
        except CriterionError:
            raise
        except (ArithmeticError, LookupError, ValueError, TypeError) as exc:
            where = "the ride" if axis is None else f"axis {axis!r}"
            raise CriterionError(
                f"criterion {self.name!r} failed on {where}: {type(exc).__name__}: {clip(str(exc), 80)}"
            ) from exc
        if value is None or isinstance(value, str):
            return value
        if self.numeric:
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise CriterionError(f"criterion {self.name!r} returned {clip(repr(value), 40)}, not a number")
            return float(value)
        if isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value):
            return list(value)
        raise CriterionError(
            f"criterion {self.name!r} (a verdict) returned {clip(repr(value), 40)}: give text or a list of text"
        )

    def describe(self) -> dict:
        """JSON-ready: name, title, unit, scope, axes, needs, numeric, source."""
        return {
            "name": self.name,
            "title": self.title,
            "unit": self.unit,
            "scope": self.scope,
            "axes": None if self.axes is None else list(self.axes),
            "needs": sorted(self.needs),
            "numeric": self.numeric,
            "json_key": self.key,
            "source": self.source,
        }


#: the table: criterion name -> criterion (bundled ones first; :func:`register_criterion` adds)
CRITERIA: dict[str, Criterion] = {}


def _criterion_problems(c) -> list[str]:
    if not isinstance(c, Criterion):
        return [
            f"a criterion is an instance (or subclass) of symride.criteria.table.Criterion, got {clip(repr(c), 40)}"
        ]
    name = getattr(c, "name", None)
    problems = []
    if not valid_name(name):
        problems.append(f"criterion name must be an identifier, got {clip(repr(name), 40)}")
    label = f"criterion {clip(repr(name), 40)}"
    if c.scope not in SCOPES:
        problems.append(f"{label}: scope must be one of {', '.join(SCOPES)}, got {clip(repr(c.scope), 40)}")
    if not (isinstance(c.needs, (set, frozenset)) and c.needs and set(c.needs) <= set(NEEDS)):
        problems.append(
            f"{label}: needs must be a non-empty subset of {{{', '.join(NEEDS)}}}, got {clip(repr(c.needs), 40)}"
        )
    if not isinstance(c.unit, str):
        problems.append(f"{label}: unit must be text, got {clip(repr(c.unit), 40)}")
    else:
        try:
            c.unit_for()
        except (KeyError, IndexError, ValueError):
            problems.append(f"{label}: unit {clip(repr(c.unit), 40)} may hold only {{acc}} and {{len}}")
    if c.axes is not None and not (isinstance(c.axes, tuple) and all(isinstance(a, str) for a in c.axes)):
        problems.append(f"{label}: axes must be None or a tuple of axis names, got {clip(repr(c.axes), 40)}")
    if c.json_key is not None and not valid_name(c.json_key):
        problems.append(f"{label}: json_key must be an identifier, got {clip(repr(c.json_key), 40)}")
    return problems


def register_criterion(criterion: Criterion | type, *, replace: bool = False) -> Criterion:
    """Add *criterion* (an instance, or a subclass to instantiate) to :data:`CRITERIA`; returns the instance.

    Every problem of its definition is reported at once; a name already in the table is refused unless
    *replace*.  A JSON key another criterion of the same scope uses is refused too (two values would
    share a key).

    Parameters
    ----------
    criterion : Criterion or type
        The criterion, or a :class:`Criterion` subclass (instantiated without arguments).
    replace : bool
        Replace a criterion of the same name already in the table (its place in the table is kept).

    Returns
    -------
    Criterion
        The registered instance.

    Raises
    ------
    CriterionError
        Every problem of the definition, or a name or JSON key already taken.
    """
    c = criterion() if isinstance(criterion, type) and issubclass(criterion, Criterion) else criterion
    problems = _criterion_problems(c)
    if not problems:
        if c.name in CRITERIA and not replace:
            problems.append(f"criterion {c.name!r} is already in the table (replace=True replaces it)")
        clash = [o.name for o in CRITERIA.values() if o.name != c.name and o.scope == c.scope and o.key == c.key]
        if clash:
            problems.append(f"criterion {c.name!r}: JSON key {c.key!r} is criterion {clash[0]!r}'s")
    if problems:
        raise CriterionError(problems)
    _SEQUENCE.setdefault(c.name, len(_SEQUENCE))
    CRITERIA[c.name] = c
    ordered = sorted(CRITERIA.values(), key=_rank)
    CRITERIA.clear()
    CRITERIA.update((o.name, o) for o in ordered)
    return c


#: registration order of every name (a replaced criterion keeps its place)
_SEQUENCE: dict[str, int] = {}
#: the bundled criteria modules, in the table's order: the long-standing criteria first, then by name
_BUNDLED_ORDER = ("standard", "comfort", "motion_sickness", "time_history")


def _rank(c: Criterion) -> tuple:
    """The table's order: bundled criteria by :data:`_BUNDLED_ORDER` and their order in their module,
    then the others as registered -- whichever module was imported first (a bundled criterion's module
    imported before this one registers last), so the table, its JSON and the docs read the same."""
    package, _, module = type(c).__module__.rpartition(".")
    if package == __package__:
        where = _BUNDLED_ORDER.index(module) if module in _BUNDLED_ORDER else len(_BUNDLED_ORDER)
        return (0, where, module, _SEQUENCE[c.name])
    return (1, 0, "", _SEQUENCE[c.name])


def unregister_criterion(name: str) -> None:
    """Remove criterion *name* from the table (a registered one; an unknown name is an error)."""
    get_criterion(name)
    del CRITERIA[name]


def _unknown(names: list[str], valid: list[str], what: str = "criterion") -> str:
    shown = ", ".join(clip(repr(n), 40) for n in names[:5])
    plural = {"criterion": "criteria"}.get(what, what + "s") if len(names) > 1 else what
    return f"unknown {plural} {shown}{did_you_mean(str(names[0]), valid)} (valid: {', '.join(valid)})"


def get_criterion(name: str) -> Criterion:
    """The criterion called *name*; an unknown name raises :class:`~symride.CriterionError` with the valid
    ones."""
    if not isinstance(name, str) or name not in CRITERIA:
        raise CriterionError(_unknown([name], list(CRITERIA)))
    return CRITERIA[name]


def criteria_names(*, numeric: bool | None = None, needs: str | None = None, scope: str | None = None) -> list[str]:
    """Names in the table, filtered: only numbers (*numeric* True) or verdicts, those computable from
    *needs* alone (``"psd"``: without a time history), of one *scope*.

    Examples
    --------
    >>> "weighted_rms" in criteria_names(numeric=True, needs="psd"), "mtvv" in criteria_names(needs="psd")
    (True, False)
    """
    return [
        n
        for n, c in CRITERIA.items()
        if (numeric is None or c.numeric == numeric)
        and (needs is None or set(c.needs) <= {needs})
        and (scope is None or c.scope == scope)
    ]


def check_criteria(
    names: Iterable[str] | None, *, numeric: bool | None = None, needs: str | None = None, what: str = "criterion"
) -> list[Criterion]:
    """The criteria called *names* (None: every criterion of the table), in order; every unknown one (or
    one that is not a number, with *numeric*, or needs more than *needs*) in one error naming the valid
    ones.  *what* names the option in the message (``--criteria``, ``objective kind``)."""
    if names is None:
        return [CRITERIA[n] for n in criteria_names(numeric=numeric, needs=needs)]
    if isinstance(names, str):
        names = [names]
    names = list(names)
    valid = criteria_names(numeric=numeric, needs=needs)
    unknown = [n for n in names if not (isinstance(n, str) and n in CRITERIA)]
    problems = [_unknown(unknown, valid or list(CRITERIA), what)] if unknown else []
    for n in names:
        if n in unknown or n in valid:
            continue
        c = CRITERIA[n]
        if numeric and not c.numeric:
            problems.append(f"{what} {n!r} is a verdict, not a number (numbers: {', '.join(valid)})")
        else:
            problems.append(f"{what} {n!r} needs a time history (method 'simulate'); here: {', '.join(valid)}")
    if problems:
        raise CriterionError(problems)
    return [CRITERIA[n] for n in dict.fromkeys(names)]


def evaluate_all(criteria: Iterable[Criterion], q: RideQuantities) -> tuple[dict, dict]:
    """``(per axis {axis: {name: value}}, ride {name: value})`` of *criteria* on *q* (an axis criterion
    only on the axes it applies to)."""
    per_axis: dict = {a: {} for a in q.axes}
    ride: dict = {}
    for c in criteria:
        if c.scope == "ride":
            ride[c.name] = c.evaluate(q, None)
            continue
        for a in q.axes:
            if c.applies(a):
                per_axis[a][c.name] = c.evaluate(q, a)
    return per_axis, ride


def finite_or_none(value):
    """*value* with a non-finite float as None (JSON)."""
    return None if isinstance(value, float) and not math.isfinite(value) else value


def _import_bundled() -> None:
    """Import every public module of this package: the bundled criteria register themselves."""
    importlib.import_module(f"{__package__}.standard")  # the long-standing ones first
    for info in pkgutil.iter_modules([str(Path(__file__).parent)]):
        if not info.name.startswith("_"):
            importlib.import_module(f"{__package__}.{info.name}")


_import_bundled()
