"""What a model definition holds besides its symbols: parameter sets, notes.

:class:`ModelSpec` is what both the TOML loader and the Python builder
produce; :class:`symride.Model` wraps one.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field

from ..criteria.axes import RIDE_AXIS_NAMES
from ..symbolic.system import SymbolicModel

__all__ = [
    "ParameterSet",
    "ModelSpec",
    "SourceCell",
    "parse_source",
    "source_problem",
    "RIDE_AXIS_NAMES",
    "RIDE_POINTS",
    "RIDE_KEYS",
    "SOURCE_UNITS",
    "SOURCE_COLUMNS",
    "MAX_SOURCE_CELLS",
]

#: the [ride] tables of axis = output name: the seat surface under the operator, the floor, and the head
#: of a biodynamic operator (reported beside the seat-surface assessment)
RIDE_POINTS = ("operator", "floor", "head")
#: every key of a [ride] section
RIDE_KEYS = (*RIDE_POINTS, "suspension")


#: units a cited cell may print its parameter value in, with their SI factor (the thesis' own spellings)
SOURCE_UNITS = {
    "N": 1.0,
    "N/m": 1.0,
    "kN/m": 1e3,
    "KN/m": 1e3,
    "Ns/m": 1.0,
    "kNs/m": 1e3,
    "Ns^2/m^2": 1.0,
    "N m/rad": 1.0,
    "kg": 1.0,
    "m": 1.0,
}
#: result columns of the thesis' Tables 5.1-5.3
SOURCE_COLUMNS = ("BOUNCE", "LONGITUDINAL", "LATERAL", "PITCH", "ROLL")
#: cells one parameter may cite
MAX_SOURCE_CELLS = 8
_NUM = r"[0-9]+(?:\.[0-9]*)?"
_UNIT = "|".join(re.escape(u) for u in sorted(SOURCE_UNITS, key=len, reverse=True))
_TABLE_CELL = re.compile(
    rf"Table ([0-9]+\.[0-9]+), ([A-Za-z][A-Za-z0-9_ ]{{0,19}}?) = ({_NUM}) ({_UNIT}): "
    rf"({'|'.join(SOURCE_COLUMNS)}) ({_NUM})"
)
_ANNOTATION = re.compile(rf"Fig\. ([0-9]+\.[0-9]+) annotation, ([A-Za-z][A-Za-z0-9_ ]{{0,19}}?) = ({_NUM}) ({_UNIT})")
_SOURCE_FORMS = (
    "'Table 5.1, F_z = 10 N: BOUNCE 24.0' (a table row: its parameter value and unit as printed, "
    "the result column and the value printed there) or 'Fig. 5.28 annotation, K_5 = 8 kN/m'"
)


@dataclass(frozen=True)
class SourceCell:
    """A cell of the thesis that a parameter value comes from.

    Attributes
    ----------
    text : the citation as written
    where : ``"Table 5.1"`` or ``"Fig. 5.28"``
    symbol : the parameter as the thesis prints it (``F_z``, ``K1 to K2``)
    value : the printed parameter value in SI units
    column, printed : the result column and the value printed in it (a table cell); None for an annotation
    """

    text: str
    where: str
    symbol: str
    value: float
    column: str | None = None
    printed: float | None = None


def parse_source(text: str) -> SourceCell | None:
    """The cell *text* cites, or None if it names no cell (see :func:`source_problem`).

    Examples
    --------
    >>> parse_source("Table 5.1, F_z = 10 N: BOUNCE 24.0")
    SourceCell(text='Table 5.1, F_z = 10 N: BOUNCE 24.0', where='Table 5.1', symbol='F_z', value=10.0, column='BOUNCE', printed=24.0)
    >>> parse_source("Fig. 5.28 annotation, K_5 = 8 kN/m").value
    8000.0
    >>> parse_source("the middle value") is None
    True
    """
    m = _TABLE_CELL.fullmatch(text) if isinstance(text, str) else None
    if m:
        return SourceCell(text, f"Table {m[1]}", m[2], float(m[3]) * SOURCE_UNITS[m[4]], m[5], float(m[6]))
    m = _ANNOTATION.fullmatch(text) if isinstance(text, str) else None
    if m:
        return SourceCell(text, f"Fig. {m[1]}", m[2], float(m[3]) * SOURCE_UNITS[m[4]])
    return None


def source_problem(name: str, cells, value: float | None) -> str | None:
    """What is wrong with the sources *cells* (a string or a list of strings) of parameter *name*, whose
    value in the set is *value* (None: not known); None if nothing is.  Every string must cite a cell
    (:func:`parse_source`) and one of them must print the value itself."""
    cells = [cells] if isinstance(cells, str) else cells
    if (
        not isinstance(cells, list)
        or not cells
        or len(cells) > MAX_SOURCE_CELLS
        or not all(isinstance(c, str) for c in cells)
    ):
        return (
            f"sources of {name} must be a cited cell or an array of 1 to {MAX_SOURCE_CELLS} of them ({_SOURCE_FORMS})"
        )
    parsed = [parse_source(c) for c in cells]
    bad = [c for c, p in zip(cells, parsed) if p is None]
    if bad:
        return f"source {bad[0][:80]!r} of {name} names no cell: write {_SOURCE_FORMS}"
    if value is not None and not any(math.isclose(p.value, value, rel_tol=1e-9, abs_tol=1e-12) for p in parsed):
        return (
            f"{name} = {value:g}, but no cell it cites prints that value ("
            + ", ".join(f"{p.where} {p.symbol} = {p.value:g}" for p in parsed)
            + ")"
        )
    return None


@dataclass(frozen=True)
class ParameterSet:
    """Values for every primary parameter of a model.

    Parameters
    ----------
    name : str
        Set name (``"nominal"``, ``"optimal"``).
    values : mapping of str to float
        One value per primary parameter, SI units.
    assumed : mapping of str to str
        Parameters whose values the thesis does not give, with the reason
        for the value chosen.
    description : str
        Where the values come from.
    sources : mapping of str to tuple of str
        The thesis' cells each value comes from (:func:`parse_source`), for the sets that
        reproduce a table's baseline; a set that cites any gives every value it sets a source or an
        assumption.
    """

    name: str
    values: Mapping[str, float]
    assumed: Mapping[str, str] = field(default_factory=dict)
    description: str = ""
    sources: Mapping[str, tuple] = field(default_factory=dict)


@dataclass(frozen=True)
class ModelSpec:
    """A validated model definition.

    Parameters
    ----------
    symbolic : SymbolicModel
    sets : mapping of str to ParameterSet
    report : mapping
        Report recipe of the model (``transmissibility`` pairs...).
    notes : mapping of str to list of str
        Differences from the thesis, comparisons, assumptions.
    ride : mapping
        ``operator`` and ``floor`` (axis -> output or input name),
        ``suspension`` (link names) and optionally ``head`` (axis -> output
        name, a biodynamic operator's head) for ride assessment.
    source : str
        File path, or ``"<python>"`` for a builder model.
    digest : str
        SHA-256 of the definition (file bytes, or the builder's content).
    """

    symbolic: SymbolicModel
    sets: Mapping[str, ParameterSet]
    report: Mapping = field(default_factory=dict)
    notes: Mapping[str, list] = field(default_factory=dict)
    source: str = "<python>"
    digest: str = ""
    ride: Mapping = field(default_factory=dict)
