"""Mechanism model files: points, distance links, gravity and nonlinear kinematics (TOML).

A mechanism file is a model file (docs/model-files.md) whose expressions may
call the smooth functions of :data:`~symride.modelfile.exprparse.KINEMATIC_FUNCTIONS`
(``sin(th)``, ``sqrt(L**2 - z**2)``) and which adds

* ``[[points]]``: ``name`` and ``position``, an array of expressions (one
  length per axis);
* links between two points: ``from`` and ``to`` (point names) instead of a
  ``deflection``, and optionally ``free_length`` (see
  :class:`~symride.symbolic.kinematics.DistanceLink`);
* ``gravity``: an array of expressions, the gravitational acceleration
  along the axes;
* ``[reference]``: coordinate or input name = its value at the reference
  configuration (an expression in parameters).

:func:`parse_mechanism_text` reads one into a :class:`MechanismSpec` (the
:class:`~symride.symbolic.mechanics.MechanicalModel` and its parameter sets).
The file is data: TOML is parsed by :mod:`tomllib` and every expression by
the restricted parser; nothing is executed.  Every problem is reported at
once, each as ``source:line: where: reason``; each parameter set's geometry
is checked at the reference configuration (no coincident mounting points,
no dead point, a regular mass matrix).  Composition, ``[ride]`` and
``[report]`` are not part of mechanism files yet (refused with a message).

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import sympy as sp

from .._io import clip
from .._names import did_you_mean
from ..errors import ModelError, ModelFileError
from ..symbolic.kinematics import DistanceLink, Point
from ..symbolic.mechanics import MechanicalModel
from .builder import ModelBuilder, link_law_keys
from .exprparse import parse_expression
from .files import check_keys, read_with_bases
from .loader import _UNNAMED, _fill_builder, _LineIndex
from .spec import ParameterSet

__all__ = ["MechanismSpec", "MechanismBuilder", "parse_mechanism_text"]

#: top-level keys only a mechanism file has
MECHANISM_KEYS = ("points", "gravity", "reference")
#: top-level keys of a model file a mechanism file does not take yet
_NOT_YET = ("submodels", "connections", "ride", "report")
_POINT_KEYS = {"name", "position", "description"}
_DISTANCE_KEYS = {"name", "from", "to", "free_length", "description"}


@dataclass(frozen=True)
class MechanismSpec:
    """A mechanism read from a file: its symbolic model and parameter sets.

    Attributes
    ----------
    mechanical : MechanicalModel
    sets : dict of str to ParameterSet
    notes : dict of str to list of str
    source : str
        The file (or ``"<string>"``) it was read from.
    """

    mechanical: MechanicalModel
    sets: Mapping[str, ParameterSet]
    notes: Mapping[str, list] = field(default_factory=dict)
    source: str = "<python>"


class MechanismBuilder(ModelBuilder):
    """A :class:`ModelBuilder` for mechanisms: smooth functions in expressions, points, distance links,
    gravity and a reference configuration; :meth:`build` gives a :class:`MechanismSpec`."""

    def __init__(self, name: str, *, title: str = "", description: str = ""):
        super().__init__(name, title=title, description=description)
        self._points: list[tuple[str, list, str]] = []
        self._distance_links: list[tuple[str, str, str, object, dict, str]] = []
        self._gravity: list = []
        self._reference: dict = {}

    def point(self, name: str, position, description: str = "") -> None:
        """Declare a point: one expression per axis."""
        self._points.append((name, list(position), description))

    def distance_link(
        self, name: str, start: str, end: str, *, free_length=None, description: str = "", **laws
    ) -> None:
        """Declare a link between the points *start* and *end* (names), with force laws by kind."""
        self._distance_links.append((name, start, end, free_length, laws, description))

    def gravity(self, components) -> None:
        """Set the gravitational acceleration along the axes (expressions)."""
        self._gravity = list(components)

    def reference(self, values: Mapping[str, object]) -> None:
        """Set the reference configuration: coordinate or input name -> expression in parameters."""
        self._reference = dict(values)

    def _parse(self, text, symbols, loc):
        try:
            return parse_expression(text, symbols, where=".".join(map(str, loc)), functions=True)
        except ModelFileError as exc:
            self.problems.append((loc, exc.problems[0].split(": ", 1)[-1]))
            return None

    def build(self) -> MechanismSpec:  # type: ignore[override]
        """Parse and validate; raise one :class:`ModelError` with every problem."""
        problems = self.problems
        left = self._left_out
        kin = {c.name: c.symbol for c in self._coordinates + self._inputs}
        param_syms = {name: sp.Symbol(name, real=True) for name, *_ in self._parameters}
        # left-out declarations still name their symbols, so what uses one is left out, not "unknown"
        self._unusable = {
            sp.Symbol(n, real=True) for kind in ("parameters", "coordinates", "inputs") for n in left.get(kind, ())
        }
        for kind, table in (("parameters", param_syms), ("coordinates", kin), ("inputs", kin)):
            for n in left.get(kind, ()):
                table.setdefault(n, sp.Symbol(n, real=True))
        symbols = {**param_syms, **kin}
        params = self._parameters_built(param_syms)
        bodies = self._bodies_built(param_syms, symbols)
        links: list = self._links_built(param_syms, symbols)
        outputs = self._outputs_built(symbols)
        points: dict[str, Point] = {}
        for name, position, description in self._points:
            loc = ("points", name)
            exprs = [self._parse(x, symbols, loc + (f"position[{i}]",)) for i, x in enumerate(position)]
            if name in points:
                problems.append((loc, "duplicate name"))
            elif not exprs:
                problems.append((loc, "position has no components"))
            elif all(e is not None for e in exprs):
                points[name] = Point(name, exprs, description)
        declared = {p[0] for p in self._points}
        for name, start, end, free_length, laws, description in self._distance_links:
            loc = ("links", name)
            ends = []
            for key, ref in (("from", start), ("to", end)):
                if ref not in declared:
                    problems.append(
                        (
                            loc + (key,),
                            f"unknown point {clip(repr(ref), 40)}{did_you_mean(str(ref), declared)} "
                            f"(valid: {', '.join(sorted(declared)) or 'no points declared'})",
                        )
                    )
                ends.append(points.get(ref))
            free = self._parse(free_length, param_syms, loc + ("free_length",)) if free_length is not None else None
            built = [self._build_law(kind, value, param_syms, loc + (kind,)) for kind, value in laws.items()]
            if not laws:
                problems.append((loc, f"has no force law (valid: {', '.join(link_law_keys())})"))
            if (
                all(p is not None for p in ends)
                and all(b is not None for b in built)
                and (free_length is None or free is not None)
            ):
                links.append(DistanceLink(name, ends[0], ends[1], built, free, description))
        gravity = [self._parse(g, param_syms, ("gravity", i)) for i, g in enumerate(self._gravity)]
        reference = {k: self._parse(v, param_syms, ("reference", k)) for k, v in self._reference.items()}
        sets = self._build_sets(params)
        mechanical = None
        if not problems and all(g is not None for g in gravity) and all(v is not None for v in reference.values()):
            try:
                mechanical = MechanicalModel(
                    self.name,
                    self._coordinates,
                    self._inputs,
                    params,
                    bodies,
                    links,
                    outputs,
                    points=list(points.values()),
                    gravity=gravity,
                    reference=reference,
                    title=self.title,
                    description=self.description,
                )
            except ModelError as exc:
                locations = getattr(exc, "locations", None) or [()] * len(exc.problems)
                problems.extend(zip(locations, (p.split(": ", 2)[-1] for p in exc.problems)))
            else:
                if not problems:  # each set's geometry at the reference configuration: no dead point there
                    for set_name, pset in sets.items():
                        for message in mechanical.geometry_problems(pset.values):
                            problems.append((("sets", set_name), f"{message} (with this set's values)"))
        if problems:
            err = ModelError(
                [
                    f"model {self.name!r}: {'.'.join(map(str, loc))}: {msg}" if loc else f"model {self.name!r}: {msg}"
                    for loc, msg in problems
                ]
            )
            err.locations = [loc for loc, _ in problems]
            raise err
        return MechanismSpec(mechanical, sets, dict(self.notes), self.source)


def _take_mechanism_parts(data: dict, builder: MechanismBuilder, problems: list) -> dict:
    """Declare the points, distance links, gravity and reference of *data*; the rest, for the model-file
    reader (links with a deflection stay there)."""
    rest = {k: v for k, v in data.items() if k not in MECHANISM_KEYS}
    for key in _NOT_YET:
        if key in data:
            problems.append(
                (
                    (key,),
                    f"a mechanism file has no {key} yet (points, distance links, gravity and "
                    "reference are what it adds to a model file)",
                )
            )
            rest.pop(key)
    points = data.get("points", [])
    if not isinstance(points, list) or not all(isinstance(p, Mapping) for p in points):
        problems.append((("points",), "must be an array of tables ([[points]])"))
        points = []
    for i, entry in enumerate(points):
        name = entry.get("name")
        loc = ("points", name if isinstance(name, str) else i)
        check_keys(entry, _POINT_KEYS, loc, problems)
        position = entry.get("position")
        if not isinstance(name, str):
            problems.append((loc, f"a point needs a name (a string), got {clip(repr(name), 40)}"))
        elif not isinstance(position, list) or not all(
            isinstance(x, (str, int, float)) and not isinstance(x, bool) for x in position
        ):
            problems.append((loc + ("position",), f"must be an array of expressions, got {clip(repr(position), 60)}"))
        else:
            builder.point(
                name, position, entry.get("description", "") if isinstance(entry.get("description"), str) else ""
            )
    links = data.get("links", [])
    if isinstance(links, list):
        kept = []
        for i, entry in enumerate(links):
            if not isinstance(entry, Mapping) or not ({"from", "to"} & set(entry)):
                kept.append(entry)
                continue
            name = entry.get("name")
            loc = ("links", name if isinstance(name, str) else i)
            check_keys(entry, _DISTANCE_KEYS | set(link_law_keys()), loc, problems)
            if "deflection" in entry:
                problems.append((loc, "a link has either a deflection or from and to (two points), not both"))
                continue
            missing = [k for k in ("name", "from", "to") if not isinstance(entry.get(k), str)]
            if missing:
                problems.append((loc, f"a link between points needs {', '.join(missing)} (strings)"))
                continue
            laws = {k: v for k, v in entry.items() if k in link_law_keys()}
            builder.distance_link(
                name,
                entry["from"],
                entry["to"],
                free_length=entry.get("free_length"),
                description=entry.get("description", "") if isinstance(entry.get("description"), str) else "",
                **laws,
            )
        rest["links"] = kept
    gravity = data.get("gravity", [])
    if not isinstance(gravity, list) or not all(
        isinstance(g, (str, int, float)) and not isinstance(g, bool) for g in gravity
    ):
        problems.append((("gravity",), f"must be an array of expressions, got {clip(repr(gravity), 60)}"))
    else:
        builder.gravity(gravity)
    reference = data.get("reference", {})
    if not isinstance(reference, Mapping) or not all(
        isinstance(v, (str, int, float)) and not isinstance(v, bool) for v in reference.values()
    ):
        problems.append((("reference",), "must be a table of coordinate = expression"))
    else:
        builder.reference(reference)
    return rest


def parse_mechanism_text(text: str, source: str = "<string>") -> MechanismSpec:
    """Validate a mechanism from TOML *text*; *source* names it in messages.

    Raises
    ------
    ModelFileError
        With every problem as ``source:line: where: reason``.
    """
    data, _ = read_with_bases(text, source)
    problems: list[tuple[tuple, str]] = []
    name = data.get("name")
    if not isinstance(name, str):
        problems.append((("name",), f'missing top-level name = "..." (a string), got {clip(repr(name), 60)}'))
        name = _UNNAMED
    text_of = {k: data.get(k, "") if isinstance(data.get(k, ""), str) else "" for k in ("title", "description")}
    builder = MechanismBuilder(name, **text_of)
    builder.source = source
    rest = _take_mechanism_parts(data, builder, problems)
    _fill_builder(rest, builder, problems)
    builder.problems.extend(problems)
    index = _LineIndex(text)
    try:
        return builder.build()
    except ModelError as exc:
        found = sorted(
            ((index.line(loc) or 0, loc, message) for loc, message in zip(exc.locations, exc.problems)),
            key=lambda item: item[0],
        )
        err = ModelFileError([f"{source}:{line or '?'}: {message}" for line, _, message in found])
        err.locations = [loc for _, loc, _ in found]
        raise err from None
