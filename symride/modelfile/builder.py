"""Build a model in Python, with the same checks as a model file.

:class:`ModelBuilder` takes names and expression strings, parses every
expression with the restricted parser, and builds a validated
:class:`~symride.modelfile.spec.ModelSpec`.  The TOML loader drives the same
builder, so a model written in Python and one written as a file go through
one path.  Problems are collected and raised together by :meth:`build`.

Examples
--------
>>> b = ModelBuilder("sdof", title="Mass on a spring")
>>> b.coordinate("x"); b.input("x0")
>>> b.parameter("m", "mass"); b.parameter("k", "stiffness"); b.parameter("c", "damping")
>>> b.body("mass", mass="m", translation=["x"])
>>> b.link("mount", "x - x0", spring="k", damper="c")
>>> b.parameter_set("nominal", {"m": 100.0, "k": 4e4, "c": 400.0})
>>> spec = b.build()
>>> spec.symbolic.K
Matrix([[k]])
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import sympy as sp

from ..errors import ModelError, ModelFileError
from ..symbolic.elements import Body, Link, Output
from ..symbolic.laws import FORCE_LAWS, SemiActiveDamper
from ..symbolic.quantities import QUANTITIES, Coordinate, Parameter
from ..symbolic.system import SymbolicModel
from .exprparse import parse_expression
from .spec import RIDE_AXIS_NAMES, ModelSpec, ParameterSet

__all__ = ["ModelBuilder", "LINK_LAW_KEYS"]

#: keys of a link entry that name force laws (the FORCE_LAWS kinds)
LINK_LAW_KEYS = tuple(FORCE_LAWS)


@dataclass
class _Pending:
    kind: str
    data: dict
    loc: tuple = field(default_factory=tuple)


class ModelBuilder:
    """Collect a model's definition; :meth:`build` validates and derives it.

    Parameters
    ----------
    name : str
        Model name.
    title, description : str
        For listings and reports.
    """

    def __init__(self, name: str, *, title: str = "", description: str = ""):
        self.name = name
        self.title = title
        self.description = description
        self._coordinates: list[Coordinate] = []
        self._inputs: list[Coordinate] = []
        self._parameters: list[tuple[str, str, str, str | None, str | None]] = []
        self._bodies: list[_Pending] = []
        self._links: list[_Pending] = []
        self._outputs: list[_Pending] = []
        self._sets: list[tuple[str, dict, str | None, dict, str]] = []
        self.report: dict = {}
        self.notes: dict[str, list[str]] = {}
        self.ride: dict = {}
        self.problems: list[tuple[tuple, str]] = []
        self.source = "<python>"
        self.digest_source: bytes | None = None

    # ------------------------------------------------------------ declarations
    def coordinate(self, name: str, quantity: str = "translation", description: str = "",
                   display: str | None = None) -> None:
        """Declare a generalized coordinate (in contract order)."""
        self._coordinates.append(Coordinate(name, quantity, description, display))

    def input(self, name: str, quantity: str = "translation", description: str = "",
              display: str | None = None) -> None:
        """Declare an input (base displacement, in contract order)."""
        self._inputs.append(Coordinate(name, quantity, description, display))

    def parameter(self, name: str, quantity: str, description: str = "",
                  display: str | None = None, derived: str | None = None) -> None:
        """Declare a parameter; *derived* is its expression in other parameters."""
        self._parameters.append((name, quantity, description, display, derived))

    def body(self, name: str, *, mass: str | None = None, translation: Sequence[str] = (),
             rotation: Sequence[Sequence[str]] = (), description: str = "") -> None:
        """Declare a body: a mass moving with *translation*, inertias with *rotation*."""
        self._bodies.append(_Pending("bodies", dict(name=name, mass=mass, translation=list(translation),
                                                    rotation=[list(r) for r in rotation],
                                                    description=description), ("bodies", name)))

    def link(self, name: str, deflection: str, *, description: str = "", **laws) -> None:
        """Declare a link: a deflection and force laws by kind.

        Each keyword is a force-law kind (see :data:`~symride.symbolic.FORCE_LAWS`):
        ``spring``, ``damper``, ``coulomb``, ``orifice`` take one coefficient
        expression; ``stop`` takes ``{"Ks": ..., "travel": ...}``;
        ``semiactive`` takes ``{"c_on": ..., "off_fraction": ..., "form": "orifice"}``.
        """
        unknown = sorted(set(laws) - set(FORCE_LAWS))
        if unknown:
            raise TypeError(f"link {name!r}: unknown force law(s) {unknown} (valid: {sorted(FORCE_LAWS)})")
        self._links.append(_Pending("links", dict(name=name, deflection=deflection,
                                                  description=description, laws=laws), ("links", name)))

    def output(self, name: str, expr: str, quantity: str = "translation", description: str = "") -> None:
        """Declare a named output linear in coordinates and inputs."""
        self._outputs.append(_Pending("outputs", dict(name=name, expr=expr, quantity=quantity,
                                                      description=description), ("outputs", name)))

    def parameter_set(self, name: str, values: Mapping[str, float], *, base: str | None = None,
                      assumed: Mapping[str, str] | None = None, description: str = "") -> None:
        """Declare a parameter set; *base* names a set whose values it starts from."""
        self._sets.append((name, dict(values), base, dict(assumed or {}), description))

    # ------------------------------------------------------------------ build
    def _parse(self, text, symbols, loc):
        try:
            return parse_expression(text, symbols, where=".".join(map(str, loc)))
        except ModelFileError as exc:
            self.problems.append((loc, exc.problems[0].split(": ", 1)[-1]))
            return None

    def _build_law(self, kind, value, symbols, loc):
        cls = FORCE_LAWS[kind]
        names = list(cls.coefficients)
        extra = {}
        if isinstance(value, Mapping):
            value = dict(value)
            if cls is SemiActiveDamper:
                extra["form"] = value.pop("form", "orifice")
                extra["control"] = f"u_{loc[1]}"     # the control variable is named after the link
            unknown = sorted(set(value) - set(names))
            missing = sorted(set(names) - set(value))
            if unknown or missing:
                self.problems.append((loc, f"{kind} takes {names}; unknown {unknown}, missing {missing}"))
                return None
            raw = value
        elif len(names) == 1:
            raw = {names[0]: value}
        else:
            self.problems.append((loc, f"{kind} needs a table with {names}, got {value!r}"))
            return None
        coeffs = {k: self._parse(v, symbols, loc + (k,)) for k, v in raw.items()}
        if any(v is None for v in coeffs.values()):
            return None
        try:
            return cls(**extra, **coeffs)
        except (TypeError, ValueError) as exc:
            self.problems.append((loc, str(exc)))
            return None

    def _digest(self) -> str:
        if self.digest_source is not None:
            return hashlib.sha256(self.digest_source).hexdigest()
        content = json.dumps([self.name, [c.__dict__ for c in self._coordinates + self._inputs],
                              self._parameters, [b.data for b in self._bodies],
                              [l.data for l in self._links], [o.data for o in self._outputs],
                              self._sets], default=str, sort_keys=True)
        return hashlib.sha256(content.encode()).hexdigest()

    def build(self) -> ModelSpec:
        """Parse, validate and derive; raise one :class:`ModelError` with every problem."""
        problems = self.problems
        kin = {c.name: c.symbol for c in self._coordinates + self._inputs}
        params: list[Parameter] = []
        param_syms = {name: sp.Symbol(name, real=True) for name, *_ in self._parameters}
        symbols = {**param_syms, **kin}
        for name, quantity, desc, display, derived in self._parameters:
            expr = self._parse(derived, param_syms, ("parameters", name, "derived")) if derived else None
            params.append(Parameter(name, quantity, desc, display, expr))
        bodies = []
        for pending in self._bodies:
            d, loc = pending.data, pending.loc
            mass = self._parse(d["mass"], param_syms, loc + ("mass",)) if d["mass"] is not None else None
            trans = [self._parse(x, symbols, loc + (f"translation[{i}]",)) for i, x in enumerate(d["translation"])]
            rot = []
            for i, pair in enumerate(d["rotation"]):
                if len(pair) != 2:
                    problems.append((loc + (f"rotation[{i}]",), f"expected [inertia, angle], got {pair!r}"))
                    continue
                rot.append((self._parse(pair[0], param_syms, loc + (f"rotation[{i}]",)),
                            self._parse(pair[1], symbols, loc + (f"rotation[{i}]",))))
            if all(x is not None for x in trans) and all(a is not None and b is not None for a, b in rot) \
                    and (d["mass"] is None or mass is not None):
                bodies.append(Body(d["name"], mass, trans, rot, d["description"]))
        links = []
        for pending in self._links:
            d, loc = pending.data, pending.loc
            defl = self._parse(d["deflection"], symbols, loc + ("deflection",))
            laws = [self._build_law(kind, value, param_syms, loc + (kind,)) for kind, value in d["laws"].items()]
            if defl is not None and all(l is not None for l in laws):
                links.append(Link(d["name"], defl, laws, d["description"]))
        outputs = []
        for pending in self._outputs:
            d, loc = pending.data, pending.loc
            expr = self._parse(d["expr"], symbols, loc + ("expr",))
            if expr is not None:
                outputs.append(Output(d["name"], expr, d["quantity"], d["description"]))
        symbolic = None
        if not problems:
            try:
                symbolic = SymbolicModel(self.name, self._coordinates, self._inputs, params, bodies, links,
                                         outputs, title=self.title, description=self.description)
            except ModelError as exc:
                problems.extend(zip(exc.locations, (p.split(": ", 2)[-1] for p in exc.problems)))
        sets = self._build_sets(params)
        if symbolic is not None:
            self._check_ride(symbolic)
        if problems:
            err = ModelError([f"model {self.name!r}: {'.'.join(map(str, loc))}: {msg}" if loc
                              else f"model {self.name!r}: {msg}" for loc, msg in problems])
            err.locations = [loc for loc, _ in problems]
            raise err
        return ModelSpec(symbolic, sets, dict(self.report), dict(self.notes), self.source, self._digest(),
                         dict(self.ride))

    def ride_outputs(self, operator: Mapping[str, str], floor: Mapping[str, str] | None = None,
                     suspension: Sequence[str] = ()) -> None:
        """Name the outputs a ride assessment reads: operator and floor per axis, suspension links."""
        self.ride = {"operator": dict(operator), "floor": dict(floor or {}), "suspension": list(suspension)}

    def _check_ride(self, symbolic: SymbolicModel) -> None:
        ride = self.ride
        if not ride:
            return
        unknown = sorted(set(ride) - {"operator", "floor", "suspension"})
        if unknown:
            self.problems.append((("ride",), f"unknown key(s) {unknown} (valid: operator, floor, suspension)"))
        outputs = set(symbolic.output_names)
        inputs = {c.name for c in symbolic.inputs}
        for part in ("operator", "floor"):
            table = ride.get(part, {})
            if not isinstance(table, Mapping):
                self.problems.append((("ride", part), "must be a table of axis = output name"))
                continue
            for axis, name in table.items():
                if axis not in RIDE_AXIS_NAMES:
                    self.problems.append((("ride", part, axis), f"unknown axis {axis!r} "
                                          f"(valid: {', '.join(RIDE_AXIS_NAMES)})"))
                valid = outputs | (inputs if part == "floor" else set())
                if name not in valid:
                    self.problems.append((("ride", part, axis), f"unknown output {name!r} "
                                          f"(valid: {', '.join(sorted(valid))})"))
        links = {l.name for l in symbolic.links}
        for name in ride.get("suspension", []):
            if name not in links:
                self.problems.append((("ride", "suspension"), f"unknown link {name!r} "
                                      f"(valid: {', '.join(sorted(links))})"))

    def _build_sets(self, params: list[Parameter]) -> dict[str, ParameterSet]:
        primary = {p.name: p for p in params if p.expr is None}
        derived = {p.name for p in params if p.expr is not None}
        declared = {s[0] for s in self._sets}
        resolved: dict[str, ParameterSet] = {}
        raw = {s[0]: s for s in self._sets}
        if not self._sets:
            self.problems.append((("sets",), "no parameter set: a model needs at least one"))

        def resolve(name, chain):
            if name in resolved:
                return resolved[name]
            _, values, base, assumed, desc = raw[name]
            loc = ("sets", name)
            merged_values, merged_assumed = {}, {}
            if base is not None:
                if base not in declared:
                    self.problems.append((loc + ("base",), f"unknown base set {base!r} (valid: {sorted(declared)})"))
                elif base in chain:
                    self.problems.append((loc + ("base",), f"sets inherit in a cycle: {' -> '.join(chain + [base])}"))
                else:
                    parent = resolve(base, chain + [base])
                    merged_values.update(parent.values)
                    merged_assumed.update(parent.assumed)
            for key, value in values.items():
                if key in derived:
                    self.problems.append((loc + ("values", key), f"{key} is derived from other parameters "
                                          "and cannot be set"))
                elif key not in primary:
                    self.problems.append((loc + ("values", key), f"unknown parameter {key!r} "
                                          f"(valid: {', '.join(primary)})"))
                elif isinstance(value, bool) or not isinstance(value, (int, float)):
                    self.problems.append((loc + ("values", key), f"value must be a plain number, got {value!r}"))
                else:
                    reason = QUANTITIES[primary[key].quantity].check(float(value)) \
                        if primary[key].quantity in QUANTITIES else None
                    if reason:
                        self.problems.append((loc + ("values", key), f"{key} {reason}"))
                    merged_values[key] = float(value)
            for key in assumed:
                if key not in primary:
                    self.problems.append((loc + ("assumed", key), f"assumption for unknown parameter {key!r}"))
            merged_assumed.update(assumed)
            missing = [p for p in primary if p not in merged_values]
            if missing:
                self.problems.append((loc, f"no value for {', '.join(missing)}"))
            pset = ParameterSet(name, merged_values, merged_assumed, desc)
            resolved[name] = pset
            return pset

        for name in raw:
            resolve(name, [name])
        return {name: resolved[name] for name in raw}
