"""The symbolic model: validation and Lagrange's equations.

:class:`SymbolicModel` gathers coordinates, inputs, parameters, bodies, links
and outputs, checks them all at construction (every problem reported at
once), and derives

    M q'' + C q' + K q = Cf q0' + Kf q0 + Q_nl(q, q', q0, q0'),
    Q_nl = -sum_i G_i^T f_i(d_i, d_i'),

from the energy functions T, V, D with Lagrange's equations (thesis eq.
2.22-2.26):  d/dt(dT/dq') + dD/dq' + dV/dq = Q_nl.  The kinematics are
linear with constant coefficients, so d/dt of dT/dq' is dT/dq' with each
rate replaced by the acceleration; the matrices are the Jacobians of the
equations with respect to q'', q', q, q0' and q0.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from functools import cached_property

import sympy as sp

from .._io import clip, excerpt
from .._names import NAME_RULE, did_you_mean, valid_qualified_name
from ..errors import ModelError
from .dimensions import DimensionError, describe, dimension_of, dimension_of_quantity
from .elements import Body, Link, Output
from .laws import ForceLaw
from .quantities import QUANTITIES, Coordinate, Parameter, valid_display, valid_name

__all__ = ["ModelSymbols", "SymbolicModel"]


def _names(symbols: Iterable[sp.Symbol]) -> str:
    return ", ".join(sorted(str(s) for s in symbols))


def _hint(unknown: Iterable[sp.Symbol], valid: Iterable[sp.Symbol]) -> str:
    """The close-match hint for the first of the *unknown* symbols among the *valid* ones."""
    first = sorted(str(s) for s in unknown)
    return did_you_mean(first[0], [str(s) for s in valid]) if first else ""


def _a(quantity: str) -> str:
    """``"an angle"``, ``"a mass"``: a quantity name with its article."""
    word = quantity.replace("_", " ")
    return ("an " if word[0] in "aeiou" else "a ") + word


class ModelSymbols:
    """The symbols of a model's coordinates and inputs, its degrees of freedom and its parameters' split:
    what :class:`SymbolicModel` and :class:`~symride.symbolic.mechanics.MechanicalModel` share (each has
    ``coordinates``, ``inputs`` and ``parameters``)."""

    @property
    def q(self) -> tuple[sp.Symbol, ...]:
        """Coordinate symbols."""
        return tuple(c.symbol for c in self.coordinates)

    @property
    def qd(self) -> tuple[sp.Symbol, ...]:
        """Coordinate rate symbols (named ``"z2'"``)."""
        return tuple(c.rate for c in self.coordinates)

    @property
    def qdd(self) -> tuple[sp.Symbol, ...]:
        """Coordinate acceleration symbols (named ``"z2''"``)."""
        return tuple(c.accel for c in self.coordinates)

    @property
    def q0(self) -> tuple[sp.Symbol, ...]:
        """Input symbols."""
        return tuple(c.symbol for c in self.inputs)

    @property
    def q0d(self) -> tuple[sp.Symbol, ...]:
        """Input rate symbols."""
        return tuple(c.rate for c in self.inputs)

    @property
    def primary_parameters(self) -> tuple[Parameter, ...]:
        """Parameters given values directly (not derived)."""
        return tuple(p for p in self.parameters if not p.derived)

    @property
    def derived_parameters(self) -> tuple[Parameter, ...]:
        """Parameters computed from others, in evaluation order."""
        return tuple(p for p in self.parameters if p.derived)

    @property
    def dof(self) -> int:
        """Number of degrees of freedom."""
        return len(self.coordinates)

    @cached_property
    def _rates(self) -> dict:
        return {c.symbol: c.rate for c in self.coordinates + self.inputs}


class SymbolicModel(ModelSymbols):
    """A suspension model in symbols, validated at construction.

    Parameters
    ----------
    name : str
        Model name (``"cab5"``).
    coordinates : sequence of Coordinate
        Generalized coordinates, in contract order.
    inputs : sequence of Coordinate
        Base displacements (chassis or cab floor), in contract order.
    parameters : sequence of Parameter
        Primary parameters and derived ones (``expr`` set), derived after
        what they depend on or in any order (they are sorted).
    bodies : sequence of Body
    links : sequence of Link
    outputs : sequence of Output, optional
        Named derived quantities.
    title, description : str
        For listings and reports.
    partial : bool
        True when some declared elements were left out because they could
        not be read (their problems are reported elsewhere): every check of
        what is given still runs, but the checks that need the whole model
        (it has coordinates, each of them has inertia) are skipped.  Such a
        model only collects problems; the model-file builder never returns
        one.

    Raises
    ------
    ModelError
        With every problem found: bad or duplicate names, unknown symbols,
        kinematics that are not linear, zero deflections, coordinates
        without inertia, derived parameters that depend on themselves.
        ``ModelError.locations`` holds, per problem, a path such as
        ``("links", "seat", "deflection")``.

    Examples
    --------
    A mass on a spring and damper over a moving base:

    >>> from symride.symbolic import Coordinate, Parameter, Body, Link, Spring, ViscousDamper
    >>> m, k, c = (sp.Symbol(n, real=True) for n in ("m", "k", "c"))
    >>> x, x0 = (sp.Symbol(n, real=True) for n in ("x", "x0"))
    >>> model = SymbolicModel(
    ...     "sdof", [Coordinate("x")], [Coordinate("x0")],
    ...     [Parameter("m", "mass"), Parameter("k", "stiffness"), Parameter("c", "damping")],
    ...     [Body("mass", mass=m, translation=[x])],
    ...     [Link("mount", x - x0, [Spring(k=k), ViscousDamper(c=c)])])
    >>> model.M, model.K, model.Kf, model.Cf
    (Matrix([[m]]), Matrix([[k]]), Matrix([[k]]), Matrix([[c]]))
    """

    def __init__(
        self,
        name: str,
        coordinates: Sequence[Coordinate],
        inputs: Sequence[Coordinate],
        parameters: Sequence[Parameter],
        bodies: Sequence[Body],
        links: Sequence[Link],
        outputs: Sequence[Output] = (),
        *,
        title: str = "",
        description: str = "",
        partial: bool = False,
    ):
        self.name = name
        self.title = title or name
        self.description = description
        self.coordinates = tuple(coordinates)
        self.inputs = tuple(inputs)
        self.bodies = tuple(bodies)
        self.links = tuple(links)
        self.outputs = tuple(outputs)
        problems: list[tuple[tuple, str]] = []
        self.parameters = self._sort_parameters(tuple(parameters), problems)
        self._validate(problems, whole=not partial)
        if problems:
            err = ModelError(
                [
                    f"model {name!r}: {'.'.join(map(str, loc))}: {msg}" if loc else f"model {name!r}: {msg}"
                    for loc, msg in problems
                ]
            )
            err.locations = [loc for loc, _ in problems]
            raise err

    # ------------------------------------------------------------------ symbols
    def parameter(self, name: str) -> Parameter:
        """The parameter called *name*."""
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(
            f"model {self.name!r} has no parameter {name!r}"
            f"{did_you_mean(name, [p.name for p in self.parameters])} "
            f"(valid: {', '.join(p.name for p in self.parameters)})"
        )

    def variable(self, name: str) -> Coordinate:
        """The coordinate or input called *name*."""
        for c in self.coordinates + self.inputs:
            if c.name == name:
                return c
        raise KeyError(name)

    # --------------------------------------------------------------- validation
    @staticmethod
    def _sort_parameters(params, problems):
        primary = [p for p in params if not p.derived]
        derived = {p.name: p for p in params if p.derived}
        known = {p.symbol for p in primary}
        ordered = list(primary)
        pending = dict(derived)
        while pending:
            ready = [p for p in pending.values() if p.expr.free_symbols <= known]
            if not ready:
                break
            for p in sorted(ready, key=lambda p: p.name):
                ordered.append(p)
                known.add(p.symbol)
                del pending[p.name]
        all_names = {p.symbol for p in params}
        for p in pending.values():
            unknown = p.expr.free_symbols - all_names
            if unknown:
                problems.append(
                    (
                        ("parameters", p.name),
                        f"derived from unknown symbol(s) "
                        f"{_names(unknown)}{_hint(unknown, all_names)} (valid: {_names(all_names)})",
                    )
                )
            else:
                problems.append(
                    (
                        ("parameters", p.name),
                        f"derived parameters depend on each other in a cycle: {', '.join(sorted(pending))}",
                    )
                )
            ordered.append(p)
        return tuple(ordered)

    def _validate(self, problems, whole: bool = True):
        add = problems.append
        if not valid_name(self.name):
            add((("name",), f"model name {excerpt(str(self.name))} is not a valid name ({NAME_RULE}): it names files"))
        if whole and not self.coordinates:
            add(((), "has no coordinates"))
        # names: valid, unique in their namespace
        symbol_names: dict[str, str] = {}
        for kind, items in (
            ("coordinates", self.coordinates),
            ("inputs", self.inputs),
            ("parameters", self.parameters),
        ):
            for item in items:
                if not valid_qualified_name(item.name):
                    add(((kind, item.name), f"is not a valid name ({NAME_RULE}; sub-model names joined by '.')"))
                if item.display is not None and not valid_display(item.display):
                    add(
                        (
                            (kind, item.name, "display"),
                            f"display {excerpt(str(item.display))} is not a display "
                            "name (letters and digits with _subscripts and ^superscripts, e.g. K_s^z)",
                        )
                    )
                if item.name in symbol_names:
                    add(((kind, item.name), f"duplicate name (already one of the {symbol_names[item.name]})"))
                symbol_names.setdefault(item.name, kind)
        for kind, items in (("coordinates", self.coordinates), ("inputs", self.inputs)):
            for item in items:
                if item.quantity not in ("translation", "rotation"):
                    add(
                        (
                            (kind, item.name),
                            f"quantity must be 'translation' or 'rotation', got {item.quantity!r}"
                            f"{did_you_mean(item.quantity, ('translation', 'rotation'))}",
                        )
                    )
        for p in self.parameters:
            if p.quantity not in QUANTITIES:
                add(
                    (
                        ("parameters", p.name),
                        f"unknown quantity {clip(repr(p.quantity), 60)}"
                        f"{did_you_mean(p.quantity, QUANTITIES)} (valid: {', '.join(sorted(QUANTITIES))})",
                    )
                )
        out_names: dict[str, str] = {c.name: "coordinates" for c in self.coordinates}
        for kind, items in (("bodies", self.bodies), ("links", self.links), ("outputs", self.outputs)):
            seen = set()
            for item in items:
                if not valid_qualified_name(item.name):
                    add(((kind, item.name), f"is not a valid name ({NAME_RULE}; sub-model names joined by '.')"))
                if item.name in seen:
                    add(((kind, item.name), "duplicate name"))
                seen.add(item.name)
                if kind != "bodies":
                    if item.name in out_names and out_names[item.name] != kind:
                        add(
                            (
                                (kind, item.name),
                                f"name already used by the {out_names[item.name]}: "
                                "coordinates, links and outputs share one namespace of outputs",
                            )
                        )
                    out_names.setdefault(item.name, kind)

        q, q0 = set(self.q), set(self.q0)
        params = {p.symbol for p in self.parameters}
        dims = self._symbol_dimensions()

        def check(expr, quantity, where, what):
            """Add a problem when *expr* (checked for unknown symbols already) lacks *quantity*'s dimension."""
            if expr.free_symbols - set(dims):
                return
            self._check_dimension(expr, quantity, dims, where, what, add)

        for p in self.parameters:
            if p.expr is not None and p.quantity in QUANTITIES:
                check(p.expr, p.quantity, ("parameters", p.name, "derived"), f"derived parameter {p.name}")
        for body in self.bodies:
            if not body.kinematic_terms():
                add((("bodies", body.name), "has neither mass nor inertia"))
            if body.mass is not None:
                n = len(problems)
                self._check_coefficient(body.mass, params, ("bodies", body.name, "mass"), add)
                if len(problems) == n:
                    check(body.mass, "mass", ("bodies", body.name, "mass"), "mass")
            for i, x in enumerate(body.translation):
                n = len(problems)
                self._check_linear(
                    x, q, params, ("bodies", body.name, f"translation[{i}]"), add, inputs=q0, inputs_allowed=False
                )
                if len(problems) == n:
                    check(x, "translation", ("bodies", body.name, f"translation[{i}]"), "translation")
            for i, (inertia, angle) in enumerate(body.rotation):
                n = len(problems)
                self._check_coefficient(inertia, params, ("bodies", body.name, f"rotation[{i}]"), add)
                self._check_linear(
                    angle, q, params, ("bodies", body.name, f"rotation[{i}]"), add, inputs=q0, inputs_allowed=False
                )
                if len(problems) == n:
                    check(inertia, "inertia", ("bodies", body.name, f"rotation[{i}]"), "inertia")
                    check(angle, "rotation", ("bodies", body.name, f"rotation[{i}]"), "angle")
        for link in self.links:
            n = len(problems)
            self._check_linear(link.deflection, q | q0, params, ("links", link.name, "deflection"), add)
            if not link.laws:
                add((("links", link.name), "has no force law"))
            rotational = self.is_rotational(link)
            if len(problems) == n:
                check(
                    link.deflection,
                    "rotation" if rotational else "translation",
                    ("links", link.name, "deflection"),
                    f"{'rotational' if rotational else 'translational'} deflection",
                )
            for law in link.laws:
                for cname, expr in law.params.items():
                    where = ("links", link.name, law.kind, cname)
                    n = len(problems)
                    self._check_coefficient(expr, params, where, add)
                    expected = law.coefficients[cname][1 if rotational else 0]
                    if len(problems) == n:
                        check(
                            expr,
                            expected,
                            where,
                            f"{law.kind} coefficient {cname} on this "
                            f"{'rotational' if rotational else 'translational'} link",
                        )
        for out in self.outputs:
            n = len(problems)
            self._check_linear(out.expr, q | q0, params, ("outputs", out.name), add)
            if len(problems) == n and out.quantity in ("translation", "rotation"):
                check(out.expr, out.quantity, ("outputs", out.name), f"{out.quantity} output")
        if whole and not problems:
            diag = self.M.diagonal()
            for c, m in zip(self.coordinates, diag):
                if m == 0:
                    add(
                        (
                            ("coordinates", c.name),
                            "has no inertia: no body moves with it, so the mass matrix would be singular",
                        )
                    )

    def _symbol_dimensions(self) -> dict:
        dims = {}
        for p in self.parameters:
            if p.quantity in QUANTITIES:
                dims[p.symbol] = dimension_of_quantity(p.quantity)
        for c in self.coordinates + self.inputs:
            if c.quantity in ("translation", "rotation"):
                dims[c.symbol] = dimension_of_quantity(c.quantity)
        return dims

    @staticmethod
    def _check_dimension(expr, quantity, dims, where, what, add) -> None:
        """Problem when *expr* (with symbols) does not have the dimension of *quantity*."""
        if not expr.free_symbols:
            return  # a pure number takes the unit of what it sets
        expected = dimension_of_quantity(quantity)
        try:
            got = dimension_of(expr, dims)
        except DimensionError as exc:
            add((where, f"{expr} is not dimensionally consistent: it {exc}"))
            return
        if got != expected:
            names = [q for q in QUANTITIES if dimension_of_quantity(q) == got]
            called = f"{_a(names[0])} ({QUANTITIES[names[0]].unit})" if names else f"in {describe(got)}"
            add((where, f"{what} should be {_a(quantity)} ({QUANTITIES[quantity].unit}), but {expr} is {called}"))

    def _quantity_of(self, sym):
        for p in self.parameters:
            if p.symbol == sym:
                return p.quantity
        return None

    @staticmethod
    def _check_coefficient(expr, params, where, add):
        unknown = expr.free_symbols - params
        if unknown:
            add(
                (
                    where,
                    f"unknown symbol(s) {_names(unknown)}: a coefficient may use parameters only"
                    f"{_hint(unknown, params)} (valid: {_names(params)})",
                )
            )

    def _check_linear(self, expr, kin, params, where, add, *, inputs=frozenset(), inputs_allowed=True):
        free = expr.free_symbols
        if not inputs_allowed and free & inputs:
            if free & kin:
                add(
                    (
                        where,
                        f"moves with input(s) {_names(free & inputs)} and coordinate(s) "
                        f"{_names(free & kin)}: a body's motion is either in coordinates or, prescribed, in inputs "
                        "only (write the motion in absolute coordinates)",
                    )
                )
                return
            # prescribed motion (inputs only): no equation of its own; in a composed model the
            # inputs become coordinates of another sub-model and the inertia counts there
            kin = inputs
        unknown = free - kin - params
        if unknown:
            add(
                (
                    where,
                    f"unknown symbol(s) {_names(unknown)}{_hint(unknown, kin | params)} "
                    f"(valid: {_names(kin)}, parameters {_names(params)})",
                )
            )
            return
        e = sp.expand(expr)
        rest = e
        for s in sorted(kin & free, key=str):
            coeff = sp.diff(e, s)
            if coeff.free_symbols & kin:
                add((where, f"is not linear in {s}: {expr}"))
                return
            rest = rest - coeff * s
        rest = sp.expand(rest)
        if rest != 0:
            if rest.free_symbols & kin:
                add((where, f"is not linear in the coordinates: {expr}"))
            else:
                add(
                    (
                        where,
                        f"has a constant term {rest}: displacements are measured from static "
                        "equilibrium, so they must vanish when coordinates and inputs do",
                    )
                )
            return
        if not free & kin:
            add((where, f"is identically zero in the coordinates{'' if not inputs_allowed else ' and inputs'}: {expr}"))

    # ------------------------------------------------------------- derivation
    def is_rotational(self, link: Link) -> bool:
        """True when every coordinate and input in the link's deflection is an angle."""
        kin = {c.symbol: c for c in self.coordinates + self.inputs}
        used = [kin[s] for s in link.deflection.free_symbols if s in kin]
        return bool(used) and all(c.quantity == "rotation" for c in used)

    def rate(self, expr: sp.Expr) -> sp.Expr:
        """Time derivative of an expression linear in coordinates and inputs."""
        return expr.xreplace(self._rates)

    @cached_property
    def T(self) -> sp.Expr:
        """Kinetic energy in the coordinate rates."""
        return sp.expand(sum((b.kinetic_energy(self._rates) for b in self.bodies), sp.Integer(0)))

    @cached_property
    def V(self) -> sp.Expr:
        """Potential energy of the springs in coordinates and inputs."""
        return sp.expand(
            sum(
                (
                    law.energy(link.deflection, self.rate(link.deflection))
                    for link in self.links
                    for law in link.linear_laws
                    if law.energy_kind == "potential"
                ),
                sp.Integer(0),
            )
        )

    @cached_property
    def D(self) -> sp.Expr:
        """Rayleigh dissipation function of the viscous dampers."""
        return sp.expand(
            sum(
                (
                    law.energy(link.deflection, self.rate(link.deflection))
                    for link in self.links
                    for law in link.linear_laws
                    if law.energy_kind == "dissipation"
                ),
                sp.Integer(0),
            )
        )

    @cached_property
    def linear_equations(self) -> sp.ImmutableMatrix:
        """Left-hand sides of Lagrange's equations without the nonlinear forces.

        Row i is ``d/dt(dT/dq_i') + dD/dq_i' + dV/dq_i``.  Each energy is a sum
        of squares of linear forms (``T = sum I x'^2/2``, ``V = sum k d^2/2``,
        ``D = sum c d'^2/2``), so each partial derivative is taken term by
        term: ``d(I x'^2/2)/dq_i' = I (dx/dq_i) x'``, and d/dt of it replaces the
        rates by accelerations.  This equals differentiating :attr:`T`,
        :attr:`V`, :attr:`D` (a test checks it) without expanding them first.
        """
        accel = {c.symbol: c.accel for c in self.coordinates}
        index = {qi: i for i, qi in enumerate(self.q)}
        rows = [[] for _ in self.coordinates]
        for body in self.bodies:
            for inertia, x in body.kinematic_terms():
                coeffs = self.linear_coefficients(x)
                if not any(s in index for s in coeffs):
                    continue  # prescribed motion: no equation of its own
                x_accel = x.xreplace(accel)
                for qi, dx in coeffs.items():
                    if qi in index:
                        rows[index[qi]].append(inertia * dx * x_accel)
        for link in self.links:
            d = link.deflection
            coeffs = self.linear_coefficients(d)
            for law in link.linear_laws:
                coeff = next(iter(law.params.values()))
                value = d if law.energy_kind == "potential" else self.rate(d)
                for qi, dd in coeffs.items():
                    if qi in index:
                        rows[index[qi]].append(coeff * dd * value)
        return sp.ImmutableMatrix([sp.expand(sp.Add(*terms)) for terms in rows])

    def linear_coefficients(self, expr: sp.Expr) -> dict:
        """``{symbol: coefficient}`` of a validated linear expression in coordinates and inputs.

        Read term by term from the expanded expression (no differentiation),
        so the cost follows the expression's size, not the number of
        coordinates: sparse models (chains) derive in linear time.  Cached
        per expression (:attr:`_linear_cache`).
        """
        cache = self._linear_cache
        hit = cache.get(expr)
        if hit is not None:
            return hit
        kin = self._kinematic_symbols
        out: dict = {}
        for term in sp.Add.make_args(sp.expand(expr)):
            factors = sp.Mul.make_args(term)
            found = [f for f in factors if f in kin]
            if len(found) != 1:
                raise ModelError(
                    f"model {self.name!r}: internal error, term {term} of {expr} is not linear in "
                    "one coordinate or input"
                )
            rest = sp.Mul(*[f for f in factors if f is not found[0]])
            out[found[0]] = out.get(found[0], sp.Integer(0)) + rest
        cache[expr] = out
        return out

    @cached_property
    def _linear_cache(self) -> dict:
        """:meth:`linear_coefficients` by expression: this model's own memo, left out of its pickles."""
        return {}

    def __getstate__(self) -> dict:
        """The model's attributes and derivation, without :attr:`_linear_cache` (rebuilt when used)."""
        state = dict(self.__dict__)
        state.pop("_linear_cache", None)
        return state

    @cached_property
    def _kinematic_symbols(self) -> frozenset:
        return frozenset(self.q) | frozenset(self.q0)

    @cached_property
    def _coefficients(self) -> list[dict]:
        """Per row of :attr:`linear_equations`: kinematic symbol -> coefficient.

        The rows are linear in the kinematic symbols, so their Jacobians are
        read off term by term (one pass over each sum instead of one
        differentiation per symbol).
        """
        kin = set(self.qdd) | set(self.qd) | set(self.q) | set(self.q0d) | set(self.q0)
        out = []
        for row in self.linear_equations:
            coeffs: dict[sp.Symbol, list] = {}
            for term in sp.Add.make_args(row):
                factors = sp.Mul.make_args(term)
                found = [f for f in factors if f in kin]
                if len(found) != 1:
                    raise ModelError(
                        f"model {self.name!r}: internal error, equation term {term} "
                        "is not linear in one kinematic symbol"
                    )
                rest = [f for f in factors if f is not found[0]]
                coeffs.setdefault(found[0], []).append(sp.Mul(*rest))
            out.append({sym: sp.Add(*terms) for sym, terms in coeffs.items()})
        return out

    def _jacobian(self, symbols, sign=1) -> sp.ImmutableMatrix:
        """Jacobian of :attr:`linear_equations` with respect to *symbols*, times *sign*."""
        if not symbols:
            return sp.ImmutableMatrix(sp.zeros(self.dof, 0))
        zero = sp.Integer(0)
        return sp.ImmutableMatrix([[sign * row.get(s, zero) for s in symbols] for row in self._coefficients])

    @cached_property
    def M(self) -> sp.ImmutableMatrix:
        """Mass matrix."""
        return self._jacobian(self.qdd)

    @cached_property
    def C(self) -> sp.ImmutableMatrix:
        """Damping matrix of the viscous dampers."""
        return self._jacobian(self.qd)

    @cached_property
    def K(self) -> sp.ImmutableMatrix:
        """Stiffness matrix of the springs."""
        return self._jacobian(self.q)

    @cached_property
    def Cf(self) -> sp.ImmutableMatrix:
        """Forced damping matrix (multiplies the input rates)."""
        return self._jacobian(self.q0d, -1)

    @cached_property
    def Kf(self) -> sp.ImmutableMatrix:
        """Forced stiffness matrix (multiplies the inputs)."""
        return self._jacobian(self.q0, -1)

    @cached_property
    def G(self) -> sp.ImmutableMatrix:
        """Link geometry: row i is dd_i/dq for link i (in :attr:`links` order)."""
        zero = sp.Integer(0)
        return sp.ImmutableMatrix(
            [[self.linear_coefficients(l.deflection).get(s, zero) for s in self.q] for l in self.links]
        )

    @cached_property
    def G0(self) -> sp.ImmutableMatrix:
        """Input geometry: ``d = G q - G0 q0``, so row i is -dd_i/dq0."""
        if not self.inputs:
            return sp.ImmutableMatrix(sp.zeros(len(self.links), 0))
        zero = sp.Integer(0)
        return sp.ImmutableMatrix(
            [[-self.linear_coefficients(l.deflection).get(s, zero) for s in self.q0] for l in self.links]
        )

    @property
    def nonlinear_elements(self) -> list[tuple[Link, ForceLaw]]:
        """Every ``(link, law)`` pair whose law is nonlinear."""
        return [(link, law) for link in self.links for law in link.nonlinear_laws]

    @cached_property
    def nonlinear_forces(self) -> sp.ImmutableMatrix:
        """Generalized forces ``Q_nl = -sum G_i^T f_i(d_i, d_i')`` of the nonlinear laws."""
        q_nl = sp.zeros(self.dof, 1)
        for i, link in enumerate(self.links):
            if link.nonlinear_laws:
                f = link.force(link.deflection, self.rate(link.deflection), nonlinear_only=True)
                q_nl -= self.G[i, :].T * f
        return sp.ImmutableMatrix(q_nl)

    def equations(self) -> list[sp.Eq]:
        """The equations of motion, one per coordinate, nonlinear forces on the left.

        ``sum_j (M_ij q_j'' + C_ij q_j' + K_ij q_j) - (Cf q0' + Kf q0)_i - Q_nl,i = 0``
        """
        return [sp.Eq(lhs - qnl, 0) for lhs, qnl in zip(self.linear_equations, self.nonlinear_forces)]

    def output_rows(self, name: str) -> tuple[sp.ImmutableMatrix, sp.ImmutableMatrix]:
        """Rows ``(a, b)`` with output ``y = a.q + b.q0`` for a coordinate, link or output name."""
        for c in self.coordinates:
            if c.name == name:
                expr = c.symbol
                break
        else:
            expr = next((l.deflection for l in self.links if l.name == name), None)
            if expr is None:
                expr = next((o.expr for o in self.outputs if o.name == name), None)
            if expr is None:
                raise KeyError(f"model {self.name!r} has no output {name!r} (valid: {', '.join(self.output_names)})")
        coeffs = self.linear_coefficients(expr)
        zero = sp.Integer(0)
        a = sp.ImmutableMatrix([[coeffs.get(s, zero) for s in self.q]])
        b = (
            sp.ImmutableMatrix([[coeffs.get(s, zero) for s in self.q0]])
            if self.inputs
            else sp.ImmutableMatrix(sp.zeros(1, 0))
        )
        return a, b

    @property
    def output_names(self) -> list[str]:
        """Everything :meth:`output_rows` accepts: coordinates, links, outputs."""
        return [c.name for c in self.coordinates] + [l.name for l in self.links] + [o.name for o in self.outputs]

    def output_quantity(self, name: str) -> str:
        """``"translation"`` or ``"rotation"`` for an output name."""
        for c in self.coordinates:
            if c.name == name:
                return c.quantity
        for l in self.links:
            if l.name == name:
                return "rotation" if self.is_rotational(l) else "translation"
        for o in self.outputs:
            if o.name == name:
                return o.quantity
        raise KeyError(name)

    def __repr__(self):
        return f"<SymbolicModel {self.name!r}: {self.dof} DOF, {len(self.links)} links>"
