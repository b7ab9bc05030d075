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

from .._io import clip, excerpt
from .._names import did_you_mean, name_problem, qualify, valid_qualified_name
from ..errors import ForceLawError, ModelError, ModelFileError
from ..laws import FORCE_LAWS
from ..symbolic.compose import Namespaced, compose_models, namespace_model
from ..symbolic.dimensions import dimension_of_quantity
from ..symbolic.elements import Body, Link, Output
from ..symbolic.laws import force_law_class
from ..symbolic.quantities import QUANTITIES, Coordinate, Parameter, plain_number
from ..symbolic.system import SymbolicModel
from .exprparse import parse_expression
from .spec import RIDE_AXIS_NAMES, RIDE_KEYS, RIDE_POINTS, ModelSpec, ParameterSet, source_problem

__all__ = ["ModelBuilder", "link_law_keys"]


def link_law_keys() -> tuple[str, ...]:
    """The keys of a link entry that name force laws: the law table's kinds when asked (a law registered
    after import is one), sorted."""
    return tuple(sorted(FORCE_LAWS))


def _where(loc: tuple) -> str:
    """A problem's location as ``links.seat.deflection``; a part that is no plain name (a set named
    ``"a b"``, text with markup or control characters) is quoted and cut short."""
    return ".".join(part if valid_qualified_name(part.split("[")[0]) else excerpt(part, 30)
                    for part in map(str, loc))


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
        #: the data laws read from files beside the model file (a measured table): part of the digest
        self._law_data: list[bytes] = []
        self._submodels: list[tuple[str, ModelSpec, tuple]] = []
        self._connections: list[tuple[list, list, tuple]] = []
        self._ties: list[tuple[str, str, str, str | None, tuple]] = []
        self._set_sources: dict[str, dict[str, str]] = {}
        #: per set, the thesis' cells each value comes from (``sources``)
        self._set_cells: dict[str, dict[str, list]] = {}
        #: sub-models that could not be read (their problems are reported already)
        self.failed_prefixes: set[str] = set()
        #: kind -> names of declarations that could not be used (see :meth:`leave_out`)
        self._left_out: dict[str, set[str]] = {}
        #: symbols of left-out parameters, coordinates and inputs (while building)
        self._unusable: set[sp.Symbol] = set()
        #: whether an element was left out (while building): the whole-model checks are skipped
        self._partial = False
        #: whether an entry without a usable name was left out
        self._unnamed_left_out = False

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
            raise ForceLawError(f"link {name!r}: unknown force law(s) {unknown}{did_you_mean(unknown[0], FORCE_LAWS)} "
                                f"(valid: {', '.join(link_law_keys())})")
        self._links.append(_Pending("links", dict(name=name, deflection=deflection,
                                                  description=description, laws=laws), ("links", name)))

    def output(self, name: str, expr: str, quantity: str = "translation", description: str = "") -> None:
        """Declare a named output linear in coordinates and inputs."""
        self._outputs.append(_Pending("outputs", dict(name=name, expr=expr, quantity=quantity,
                                                      description=description), ("outputs", name)))

    def parameter_set(self, name: str, values: Mapping[str, float], *, base: str | None = None,
                      assumed: Mapping[str, str] | None = None, description: str = "",
                      submodels: Mapping[str, str] | None = None,
                      sources: Mapping[str, object] | None = None) -> None:
        """Declare a parameter set; *base* names a set whose values it starts from.

        In a composed model, *submodels* names the set each sub-model's values
        come from (``{"cab": "optimal"}``; a sub-model not named gives its set
        of the same name); *values* may then set namespaced parameters
        (``"seat.K7"``).  *name* follows the identifier rule of every name
        (:func:`symride._names.name_problem`), and each value is a plain
        number (not a bool or text); :meth:`build` reports what breaks either.
        *sources* gives, per parameter, the thesis' cells its value comes from (a citation or a list of
        them, :func:`symride.modelfile.spec.parse_source`); a set with sources must give every value it
        sets a source or an assumption, and one cell of each source must print the value.
        """
        if not isinstance(values, Mapping):
            self.problems.append((("sets", name, "values"), f"must be a mapping of parameter name to value, "
                                  f"got {type(values).__name__}"))
            self.leave_out("sets", name)
            return
        self._sets.append((name, dict(values), base, dict(assumed or {}), description))
        if submodels:
            self._set_sources[name] = dict(submodels)
        if sources:
            self._set_cells[name] = {k: [v] if isinstance(v, str) else v for k, v in dict(sources).items()}

    def leave_out(self, kind: str, name: str | None) -> None:
        """Note that the declaration *name* of *kind* could not be used (its problem is reported already).

        *kind* is ``"coordinates"``, ``"inputs"``, ``"parameters"``, ``"bodies"``,
        ``"links"``, ``"outputs"`` or ``"sets"``.  :meth:`build` still runs every
        check that does not need it and skips those that do: an expression
        naming a left-out symbol, a set value for a left-out parameter, a set
        based on a left-out set, and the checks of the whole model (every
        coordinate has inertia).  The TOML loader calls it for every entry it
        cannot pass on, so that one pass reports every independent problem;
        *name* is None for an entry without a usable name.
        """
        names = self._left_out.setdefault(kind, set())
        if isinstance(name, str):
            names.add(name)
        else:
            self._unnamed_left_out = True

    # ------------------------------------------------------------ composition
    def submodel(self, prefix: str, spec: ModelSpec) -> None:
        """Include the model *spec* as a sub-system whose names are all under *prefix* (``cab.z2``).

        Examples
        --------
        >>> from symride import load
        >>> b = ModelBuilder("two_seats")
        >>> b.submodel("low", load("seat_bounce").spec); b.submodel("up", load("seat_bounce").spec)
        >>> b.connect("up.z0", "low.z1")
        >>> spec = b.build()
        >>> spec.symbolic.dof, [c.name for c in spec.symbolic.inputs], sorted(spec.sets)
        (4, ['low.z0'], ['bostrom', 'nominal', 'optimal', 'table5_1'])
        """
        self._submodels.append((prefix, spec, ("submodels", prefix)))

    def connect(self, inputs: str | Sequence[str], to: str | Sequence[str], *, loc: tuple = ()) -> None:
        """Set sub-model input(s) to motion(s) of the rest of the system, one expression per input.

        *inputs* are namespaced input names (``"seat.z0"``); each expression in
        *to* is linear in coordinates (``"cab.z2 - cab.a3*cab.theta2"``) and may
        name sub-model outputs (``"cab.operator_z"``).
        """
        ins = [inputs] if isinstance(inputs, str) else list(inputs)
        tos = [to] if isinstance(to, (str, int, float)) else list(to)
        self._connections.append((ins, tos, loc or ("connections", len(self._connections))))

    def tie(self, name: str, expr: str, *, description: str = "", display: str | None = None) -> None:
        """Make the sub-model parameter *name* (``"seat.h"``) derived: ``name = expr`` (``"cab.h1"``)."""
        self._ties.append((name, expr, description, display, ("parameters", name)))

    # ------------------------------------------------------------------ build
    def _parse(self, text, symbols, loc):
        try:
            return parse_expression(text, symbols, where=".".join(map(str, loc)))
        except ModelFileError as exc:
            self.problems.append((loc, exc.problems[0].split(": ", 1)[-1]))
            return None

    def _build_law(self, kind, value, symbols, loc):
        cls = force_law_class(kind, ".".join(map(str, loc)))
        names = list(cls.coefficients)
        extra = {}
        if isinstance(value, Mapping):
            value = dict(value)
            options = {k: value.pop(k) for k in cls.options if k in value}
            try:      # a form, a file (read relative to the model file here): the law's own reading
                extra = cls.model_file_options(options, link=str(loc[1]), source=self.source)
            except (TypeError, ValueError) as exc:
                self.problems.append((loc, str(exc)))
                return None
            if "file" in options:     # what the file held, so that a changed file is another model
                self._law_data.append(json.dumps([list(map(str, loc)), extra], default=str, sort_keys=True).encode())
            unknown = sorted(set(value) - set(names))
            missing = sorted(set(names) - set(value))
            if unknown or missing:
                hint = did_you_mean(unknown[0], names) if unknown else ""
                self.problems.append((loc, f"{kind} takes {names}; unknown {unknown}{hint}, missing {missing}"))
                return None
            raw = value
        elif cls.options:
            self.problems.append((loc, f"{kind} needs a table with {names + list(cls.options)}, got {clip(repr(value), 60)}"))
            return None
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
            return hashlib.sha256(b"\0".join([self.digest_source, *self._law_data])).hexdigest()
        content = json.dumps([self.name, [c.__dict__ for c in self._coordinates + self._inputs],
                              self._parameters, [b.data for b in self._bodies],
                              [l.data for l in self._links], [o.data for o in self._outputs],
                              self._sets, [(p, spec.digest) for p, spec, _ in self._submodels],
                              self._connections, self._ties, self._set_sources]
                             + ([self._set_cells] if self._set_cells else []), default=str, sort_keys=True)
        return hashlib.sha256(content.encode()).hexdigest()

    def _usable(self, *exprs) -> bool:
        """False (and the model partial) when one of *exprs* failed to parse or names a left-out symbol."""
        if any(e is None or e.free_symbols & self._unusable for e in exprs):
            self._partial = True
            return False
        return True

    def _left_out_parameter(self, name: str) -> None:
        self.leave_out("parameters", name)
        self._unusable.add(sp.Symbol(name, real=True))

    def _parameters_built(self, param_syms: Mapping) -> list[Parameter]:
        """The declared parameters; a derived one whose expression failed, or names a left-out symbol
        (in any order of derivation), is left out."""
        exprs = {}
        for name, _, _, _, derived in self._parameters:
            if derived is not None:
                exprs[name] = self._parse(derived, param_syms, ("parameters", name, "derived"))
                if exprs[name] is None:
                    self._left_out_parameter(name)
        changed = True
        while changed:
            changed = False
            for name, expr in exprs.items():
                if expr is not None and expr.free_symbols & self._unusable:
                    exprs[name] = None
                    self._left_out_parameter(name)
                    changed = True
        return [Parameter(name, quantity, desc, display, exprs.get(name))
                for name, quantity, desc, display, derived in self._parameters
                if derived is None or exprs[name] is not None]

    def _bodies_built(self, param_syms: Mapping, symbols: Mapping) -> list[Body]:
        bodies = []
        for pending in self._bodies:
            d, loc = pending.data, pending.loc
            mass = self._parse(d["mass"], param_syms, loc + ("mass",)) if d["mass"] is not None else None
            trans = [self._parse(x, symbols, loc + (f"translation[{i}]",)) for i, x in enumerate(d["translation"])]
            rot, whole = [], True
            for i, pair in enumerate(d["rotation"]):
                if len(pair) != 2:
                    self.problems.append((loc + (f"rotation[{i}]",), f"expected [inertia, angle], got {pair!r}"))
                    whole = False
                    continue
                rot.append((self._parse(pair[0], param_syms, loc + (f"rotation[{i}]",)),
                            self._parse(pair[1], symbols, loc + (f"rotation[{i}]",))))
            exprs = [*trans, *(x for pair in rot for x in pair)] + ([mass] if d["mass"] is not None else [])
            if self._usable(*exprs) and whole:
                bodies.append(Body(d["name"], mass, trans, rot, d["description"]))
            else:
                self._partial = True
        return bodies

    def _links_built(self, param_syms: Mapping, symbols: Mapping) -> list[Link]:
        """Each link with the force laws that could be read (a law that could not is left out, and with
        it the link when it has none left)."""
        links = []
        for pending in self._links:
            d, loc = pending.data, pending.loc
            defl = self._parse(d["deflection"], symbols, loc + ("deflection",))
            laws = [self._build_law(kind, value, param_syms, loc + (kind,)) for kind, value in d["laws"].items()]
            usable = [law for law in laws if law is not None and self._usable(*law.params.values())]
            if len(usable) < len(laws):
                self._partial = True
            if self._usable(defl) and (usable or not laws):
                links.append(Link(d["name"], defl, usable, d["description"]))
        return links

    def _outputs_built(self, symbols: Mapping) -> list[Output]:
        outputs = []
        for pending in self._outputs:
            d, loc = pending.data, pending.loc
            expr = self._parse(d["expr"], symbols, loc + ("expr",))
            if self._usable(expr):
                outputs.append(Output(d["name"], expr, d["quantity"], d["description"]))
        return outputs

    def build(self) -> ModelSpec:
        """Parse, validate and derive; raise one :class:`ModelError` with every problem.

        Every check runs in one pass: names, expressions, dimensions, links,
        outputs, inputs, the ride section and the parameter sets.  An element
        whose expression cannot be read is left out of the checks that need
        it (and of nothing else), so each problem is reported once.
        """
        problems = self.problems
        left = self._left_out
        self._unusable = {sp.Symbol(n, real=True) for kind in ("parameters", "coordinates", "inputs")
                          for n in left.get(kind, ())}
        self._partial = self._unnamed_left_out or bool(self.failed_prefixes) or \
            any(left.get(kind) for kind in ("coordinates", "inputs", "parameters", "bodies", "links", "outputs"))
        parts = self._namespaced_parts()
        kin = {c.name: c.symbol for c in self._coordinates + self._inputs}
        param_syms = {name: sp.Symbol(name, real=True) for name, *_ in self._parameters}
        for part in parts:
            param_syms.update({p.name: p.symbol for p in part.parameters})
            kin.update({c.name: c.symbol for c in part.coordinates + part.inputs})
        # left-out declarations still name their symbols, so what uses one is left out, not "unknown"
        for kind, table in (("parameters", param_syms), ("coordinates", kin), ("inputs", kin)):
            for name in left.get(kind, ()):
                table.setdefault(name, sp.Symbol(name, real=True))
        symbols = {**param_syms, **kin}
        for part in parts:
            symbols.update(part.symbols)
        params = self._parameters_built(param_syms)
        overrides = self._tied_parameters(parts, param_syms)
        connections = self._parsed_connections(parts, symbols)
        bodies = self._bodies_built(param_syms, symbols)
        links = self._links_built(param_syms, symbols)
        outputs = self._outputs_built(symbols)
        symbolic = None
        try:
            if parts:
                symbolic = compose_models(self.name, parts, connections, coordinates=self._coordinates,
                                          inputs=self._inputs, parameters=params, bodies=bodies,
                                          links=links, outputs=outputs, overrides=overrides,
                                          title=self.title, description=self.description, partial=self._partial)
            else:
                symbolic = SymbolicModel(self.name, self._coordinates, self._inputs, params, bodies, links,
                                         outputs, title=self.title, description=self.description,
                                         partial=self._partial)
        except ModelError as exc:
            locations = getattr(exc, "locations", None) or [()] * len(exc.problems)
            problems.extend(zip(locations, (p.split(": ", 2)[-1] for p in exc.problems)))
        all_params = params + [overrides.get(p.name, p) for part in parts for p in part.parameters]
        sets = self._build_sets(all_params, parts)
        self._check_ride(parts, connections)
        self._check_report(parts, connections)
        if problems:
            err = ModelError([f"model {self.name!r}: {_where(loc)}: {msg}" if loc
                              else f"model {self.name!r}: {msg}" for loc, msg in problems])
            err.locations = [loc for loc, _ in problems]
            raise err
        return ModelSpec(symbolic, sets, dict(self.report), dict(self.notes), self.source, self._digest(),
                         dict(self.ride))

    def ride_outputs(self, operator: Mapping[str, str], floor: Mapping[str, str] | None = None,
                     suspension: Sequence[str] = (), head: Mapping[str, str] | None = None) -> None:
        """Name the outputs a ride assessment reads: operator (seat surface) and floor per axis,
        suspension links, and for a biodynamic operator the head per axis."""
        self.ride = {"operator": dict(operator), "floor": dict(floor or {}), "suspension": list(suspension)}
        if head:
            self.ride["head"] = dict(head)

    def _declared(self, parts: Sequence[Namespaced], connections: Mapping) -> tuple[list, list, list]:
        """Names of the outputs (coordinates, links, outputs), inputs and links the model declares, the
        left-out ones included (a ride or report entry naming one is not unknown)."""
        left = self._left_out
        links = [p.data["name"] for p in self._links] + sorted(left.get("links", ())) + \
            [l.name for part in parts for l in part.links]
        outputs = [c.name for c in self._coordinates] + sorted(left.get("coordinates", ())) + links + \
            [o.data["name"] for o in self._outputs] + sorted(left.get("outputs", ())) + \
            [c.name for part in parts for c in part.coordinates] + [o.name for part in parts for o in part.outputs]
        inputs = [c.name for c in self._inputs] + sorted(left.get("inputs", ())) + \
            [c.name for part in parts for c in part.inputs if c.symbol not in connections]
        return list(dict.fromkeys(outputs)), list(dict.fromkeys(inputs)), list(dict.fromkeys(links))

    def _check_ride(self, parts: Sequence[Namespaced], connections: Mapping) -> None:
        ride = self.ride
        if not ride:
            return
        unknown = sorted(set(ride) - set(RIDE_KEYS))
        if unknown:
            self.problems.append((("ride",), f"unknown key(s) {unknown}{did_you_mean(unknown[0], RIDE_KEYS)} "
                                  f"(valid: {', '.join(RIDE_KEYS)})"))
        outputs, inputs, links = self._declared(parts, connections)
        for part in RIDE_POINTS:
            table = ride.get(part, {})
            if not isinstance(table, Mapping):
                self.problems.append((("ride", part), "must be a table of axis = output name"))
                continue
            for axis, name in table.items():
                if axis not in RIDE_AXIS_NAMES:
                    self.problems.append((("ride", part, axis), f"unknown axis {excerpt(str(axis), 30)}"
                                          f"{did_you_mean(axis, RIDE_AXIS_NAMES)} "
                                          f"(valid: {', '.join(RIDE_AXIS_NAMES)})"))
                valid = outputs + (inputs if part == "floor" else [])
                if name not in valid:
                    what = "output or input" if part == "floor" else "output"
                    self.problems.append((("ride", part, axis), f"unknown {what} {excerpt(str(name), 30)}"
                                          f"{did_you_mean(name, valid)} (valid: {', '.join(sorted(valid))})"))
        for name in ride.get("suspension", []):
            if name not in links:
                self.problems.append((("ride", "suspension"), f"unknown link {excerpt(str(name), 30)}"
                                      f"{did_you_mean(name, links)} (valid: {', '.join(sorted(links))})"))

    def _check_report(self, parts: Sequence[Namespaced], connections: Mapping) -> None:
        """The [report] transmissibility pairs name an input and an output of the model."""
        pairs = self.report.get("transmissibility", []) if isinstance(self.report, Mapping) else []
        outputs, inputs, _ = self._declared(parts, connections)
        for i, pair in enumerate(pairs if isinstance(pairs, (list, tuple)) else []):
            if not (isinstance(pair, (list, tuple)) and len(pair) == 2):
                continue        # the loader reports the shape
            loc = ("report", f"transmissibility[{i}]")
            inp, out = pair
            if inp not in inputs:
                self.problems.append((loc, f"unknown input {excerpt(str(inp), 30)}{did_you_mean(inp, inputs)} "
                                      f"(pairs are [input, output]; inputs: {', '.join(inputs) or 'none'})"))
            if out not in outputs:
                self.problems.append((loc, f"unknown output {excerpt(str(out), 30)}{did_you_mean(out, outputs)} "
                                      f"(valid: {', '.join(outputs)})"))

    def _build_sets(self, params: list[Parameter], parts: Sequence[Namespaced] = ()) -> dict[str, ParameterSet]:
        primary = {p.name: p for p in params if p.expr is None}
        derived = {p.name for p in params if p.expr is not None}
        left_params = self._left_out.get("parameters", set())
        left_sets = self._left_out.get("sets", set())
        own_sets = self._sets
        if parts and not own_sets:
            common = [n for n in self._submodels[0][1].sets if all(n in spec.sets for _, spec, _ in self._submodels)]
            own_sets = [(n, {}, None, {}, "") for n in common]
        declared = [s[0] for s in own_sets]
        for name in dict.fromkeys(declared + sorted(map(str, left_sets))):
            reason = name_problem(name, "parameter set")
            if reason:
                self.problems.append((("sets", name), f"{reason}: set names reach file names, tables and "
                                      "spreadsheets"))
            if declared.count(name) > 1:
                self.problems.append((("sets", name), f"parameter set {name!r} is declared "
                                      f"{declared.count(name)} times"))
        resolved: dict[str, ParameterSet] = {}
        raw = {s[0]: s for s in own_sets}
        if not own_sets and not left_sets:
            self.problems.append((("sets",), "no parameter set: a model needs at least one"
                                  + (" (the sub-models have no set name in common: declare [sets.NAME] with "
                                     "submodels = { prefix = \"set\", ... })" if parts else "")))
        #: sets whose values are not all known (a base left out): their missing values are not reported
        unknowable: set[str] = set()
        #: per set, the parameters it or its bases give a value for (a wrong value is reported where it is)
        given: dict[str, set] = {}

        def resolve(name, chain):
            if name in resolved:
                return resolved[name]
            _, values, base, assumed, desc = raw[name]
            loc = ("sets", name)
            merged_values, merged_assumed, merged_sources = {}, {}, {}
            cells = self._set_cells.get(name, {})
            unset: tuple = ()         # sub-models whose set is missing (reported): their values are not asked for
            if parts and base is None:
                sub_values, sub_assumed, sub_desc, unset = self._submodel_set_values(name, loc, derived)
                merged_values.update(sub_values)
                merged_assumed.update(sub_assumed)
                desc = desc or sub_desc
            if base is not None:
                if base in left_sets:
                    unknowable.add(name)
                elif base not in raw:
                    self.problems.append((loc + ("base",), f"unknown base set {excerpt(str(base), 30)}"
                                          f"{did_you_mean(base, raw)} (valid: {', '.join(raw)})"))
                    unknowable.add(name)
                elif base in chain:
                    self.problems.append((loc + ("base",), f"sets inherit in a cycle: {' -> '.join(chain + [base])}"))
                    unknowable.add(name)
                else:
                    parent = resolve(base, chain + [base])
                    merged_values.update(parent.values)
                    merged_assumed.update(parent.assumed)
                    merged_sources.update(parent.sources)
                    given[name] = set(given.get(base, ()))
                    if base in unknowable:
                        unknowable.add(name)
            given.setdefault(name, set()).update(values)
            for key, value in values.items():
                if key in left_params:
                    continue            # its declaration is reported: the value cannot be checked
                if key in derived:
                    self.problems.append((loc + ("values", key), f"{key} is derived from other parameters "
                                          "and cannot be set"))
                elif key not in primary:
                    self.problems.append((loc + ("values", key), f"unknown parameter {excerpt(str(key), 30)}"
                                          f"{did_you_mean(key, primary)} (valid: {', '.join(primary)})"))
                elif not plain_number(value):
                    self.problems.append((loc + ("values", key), f"value must be a plain number (not a "
                                          f"boolean or text), got {type(value).__name__} {clip(repr(value), 60)}"))
                else:
                    reason = QUANTITIES[primary[key].quantity].check(float(value)) \
                        if primary[key].quantity in QUANTITIES else None
                    if reason:
                        self.problems.append((loc + ("values", key), f"{key} {reason}"))
                    merged_values[key] = float(value)
            for key in assumed:
                if key not in primary and key not in left_params:
                    self.problems.append((loc + ("assumed", key), f"assumption for unknown parameter "
                                          f"{excerpt(str(key), 30)}{did_you_mean(key, primary)} "
                                          f"(valid: {', '.join(primary)})"))
            merged_assumed.update(assumed)
            for key, cited in cells.items():
                if key not in primary and key not in left_params:
                    self.problems.append((loc + ("sources", key), f"source for unknown parameter "
                                          f"{excerpt(str(key), 30)}{did_you_mean(key, primary)} "
                                          f"(valid: {', '.join(primary)})"))
                    continue
                reason = source_problem(key, cited, merged_values.get(key))
                if reason:
                    self.problems.append((loc + ("sources", key), reason))
                else:
                    merged_sources[key] = tuple(cited)
            unsourced = [k for k in values if k in primary and k not in cells and k not in assumed]
            if cells and unsourced:
                self.problems.append((loc + ("sources",), f"set {name} cites the thesis' cells, so every value "
                                      f"it sets needs a source or an assumption: none for {', '.join(unsourced)}"))
            merged_sources = {k: v for k, v in merged_sources.items() if k not in values or k in cells}
            missing = [p for p in primary if p not in merged_values and p not in given[name]
                       and p.split(".")[0] not in unset]
            if missing and name not in unknowable:
                self.problems.append((loc, f"no value for {', '.join(missing)}"))
            pset = ParameterSet(name, merged_values, merged_assumed, desc, merged_sources)
            resolved[name] = pset
            return pset

        for name in raw:
            resolve(name, [name])
        return {name: resolved[name] for name in raw}

    # ------------------------------------------------------- composition: build
    def _namespaced_parts(self) -> list[Namespaced]:
        parts, seen = [], set()
        own = {c.name for c in self._coordinates + self._inputs} | {p[0] for p in self._parameters}
        for prefix, spec, loc in self._submodels:
            if prefix in seen:
                self.problems.append((loc, f"duplicate sub-model name {prefix!r}"))
                continue
            if prefix in own:
                self.problems.append((loc, f"sub-model name {prefix!r} is also a name of this model"))
                continue
            seen.add(prefix)
            parts.append(namespace_model(spec.symbolic, prefix))
        return parts

    def _tied_parameters(self, parts: Sequence[Namespaced], param_syms: Mapping) -> dict[str, Parameter]:
        by_name = {p.name: p for part in parts for p in part.parameters}
        out: dict[str, Parameter] = {}
        for name, text, desc, display, loc in self._ties:
            if name.split(".")[0] in self.failed_prefixes:
                continue
            if name not in by_name:
                self.problems.append((loc, f"unknown sub-model parameter {name!r}{did_you_mean(name, by_name)} "
                                      f"(valid: {', '.join(sorted(by_name))})"))
                continue
            if name in out:
                self.problems.append((loc, f"{name} is tied twice"))
                continue
            old = by_name[name]
            expr = self._parse(text, param_syms, loc + ("derived",))
            if not self._usable(expr):
                continue
            if old.symbol in expr.free_symbols:
                self.problems.append((loc + ("derived",), f"{name} cannot be derived from itself"))
                continue
            out[name] = Parameter(name, old.quantity, desc or old.description, display or old.display, expr)
        return out

    def _parsed_connections(self, parts: Sequence[Namespaced], symbols: Mapping) -> dict:
        """Input symbol -> expression of every connection, each checked (unknown input, twice, dimension)."""
        inputs = {c.name: c for part in parts for c in part.inputs}
        coords = {c.name for part in parts for c in part.coordinates}
        quantities = {s: p.quantity for part in parts for p in part.parameters for s in [p.symbol]}
        quantities.update({sp.Symbol(n, real=True): q for n, q, *_ in self._parameters})
        kinds = {c.symbol: c.quantity for part in parts for c in part.coordinates + part.inputs}
        kinds.update({c.symbol: c.quantity for c in self._coordinates + self._inputs})
        dims = {s: dimension_of_quantity(q) for s, q in {**quantities, **kinds}.items() if q in QUANTITIES}
        out: dict = {}
        first: dict[str, tuple] = {}
        for ins, tos, loc in self._connections:
            if len(ins) != len(tos):
                self.problems.append((loc + ("inputs",), f"dimension mismatch: {len(ins)} input(s) {ins} but {len(tos)} "
                                      "expression(s) in to: one expression per input"))
                continue
            if not ins:
                self.problems.append((loc, "connects no input"))
                continue
            for name, text in zip(ins, tos):
                where, where_to = loc + ("inputs",), loc + ("to",)
                if isinstance(name, str) and name.split(".")[0] in self.failed_prefixes:
                    continue
                if not isinstance(name, str) or name not in inputs:
                    what = "a coordinate, not an input (connections set inputs)" if name in coords else \
                        "not an input of a sub-model"
                    self.problems.append((where, f"unknown input {name!r}: {what}{did_you_mean(str(name), inputs)} "
                                          f"(valid: {', '.join(inputs)})"))
                    continue
                if name in first:
                    self.problems.append((where, f"input {name} is connected twice (first at "
                                          f"{'.'.join(map(str, first[name]))})"))
                    continue
                first[name] = loc
                expr = self._parse(text, symbols, where_to)
                if not self._usable(expr):
                    continue
                coord = inputs[name]
                reason = self._connection_problem(expr, coord, kinds, dims)
                if reason:
                    self.problems.append((where_to, f"{name} = {text}: {reason}"))
                    continue
                out[coord.symbol] = expr
        return out

    @staticmethod
    def _connection_problem(expr, coord: Coordinate, kinds: Mapping, dims: Mapping) -> str | None:
        """Why *expr* cannot be the motion of input *coord*, or None."""
        moving = expr.free_symbols & set(kinds)
        if not moving:
            return "a connection must be a motion, linear in coordinates or inputs, but it names none"
        e = sp.expand(expr)
        rest = e
        for s in sorted(moving, key=str):
            coeff = sp.diff(e, s)
            if coeff.free_symbols & set(kinds):
                return f"not linear in {s}"
            rest -= coeff * s
        if sp.expand(rest) != 0:
            return f"has a constant term {sp.expand(rest)}: motions are measured from static equilibrium"
        problems: list = []
        SymbolicModel._check_dimension(expr, coord.quantity, dims, (), f"the {coord.quantity} input {coord.name}",
                                       problems.append)
        if problems:
            return f"dimension mismatch: {problems[0][1]}"
        return None

    def _submodel_set_values(self, name: str, loc: tuple, derived: set) -> tuple[dict, dict, str, tuple]:
        """Namespaced values and assumptions of set *name* from each sub-model's chosen set, and the
        prefixes of the sub-models that have no such set (each reported)."""
        sources = self._set_sources.get(name, {})
        prefixes = [p for p, _, _ in self._submodels]
        for prefix in sources:
            if prefix not in prefixes:
                self.problems.append((loc + ("submodels", prefix), f"unknown sub-model {excerpt(str(prefix), 30)}"
                                      f"{did_you_mean(prefix, prefixes)} (valid: {', '.join(prefixes)})"))
        values, assumed, descs, unset = {}, {}, [], []
        for prefix, spec, _ in self._submodels:
            set_name = sources.get(prefix, name)
            if set_name not in spec.sets:
                unset.append(prefix)
                self.problems.append((loc + ("submodels", prefix), f"sub-model {prefix} ({spec.symbolic.name}) "
                                      f"has no set {excerpt(str(set_name), 30)}{did_you_mean(set_name, spec.sets)} "
                                      f"(valid: {', '.join(spec.sets)}): name one with "
                                      f"submodels = {{ {prefix} = \"...\" }}"))
                continue
            pset = spec.sets[set_name]
            values.update({qualify(prefix, k): v for k, v in pset.values.items() if qualify(prefix, k) not in derived})
            assumed.update({qualify(prefix, k): v for k, v in pset.assumed.items()
                            if qualify(prefix, k) not in derived})
            descs.append(f"{prefix}: {set_name}")
        return values, assumed, "; ".join(descs), tuple(unset)
