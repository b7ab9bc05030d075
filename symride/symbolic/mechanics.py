"""Nonlinear mechanics: Lagrange's equations of a mechanism, its static equilibrium and its tangent model.

:class:`MechanicalModel` takes the same building blocks as
:class:`~symride.symbolic.system.SymbolicModel` (coordinates, inputs,
parameters, bodies, links, outputs) but lets every kinematic expression be
any smooth function of the coordinates (see :mod:`symride.symbolic.kinematics`):
body positions and rotation angles, link deflections, named points and links
between two points (:class:`~symride.symbolic.kinematics.DistanceLink`).  It
adds gravity (an acceleration vector along the bodies' translation axes; each
body's potential is ``-m g . r``) and derives, kept symbolic,

    E(q, q', q'', q0, q0') = M(q) q'' + h(q, q') + sum_i (dd_i/dq)^T f_i(d_i, d_i') - Q_g(q) = 0,

from Lagrange's equations (thesis eq. 2.22-2.26).  For a kinematic term
(inertia ``I`` moving with ``x(q)``, kinetic energy ``I x'^2 / 2``),
``d/dt(dT/dq_i') - dT/dq_i = I (dx/dq_i) x''`` with
``x'' = (dx/dq) q'' + q'^T (d^2x/dq^2) q'``, so each term contributes its own
inertia and its velocity-squared (centripetal, Coriolis) forces without
expanding ``T``.  Each link's laws act along its deflection: the generalized
force is ``-(dd/dq)^T f(d, d')``, so a nonlinear law on a nonlinear
deflection is exact, and a spring's preload (its force at the reference
configuration) enters the equilibrium and, through ``d/dq (dd/dq)^T``, the
geometric stiffness of the tangent model.

Three results build on the equations:

* :meth:`MechanicalModel.equilibrium`: the static residual (``E`` at rest,
  the base at its reference) and its Jacobian in the unknowns, ready for a
  Newton solve; a target value for some coordinates (the seat at mid-travel)
  trades each for an adjusted parameter (a preload's free length, a lever
  position).
* :meth:`MechanicalModel.tangent`: the linear model about an operating
  point, ``M, C, K, Cf, Kf`` with the geometric and gravity stiffness, and
  the link geometry ``G, G0`` there for the nonlinear laws.
* The existing linear models are the special case: for kinematics linear in
  the coordinates and no gravity, the tangent model at the reference is
  exactly :class:`SymbolicModel`'s ``M, C, K, Cf, Kf``
  (:meth:`MechanicalModel.from_symbolic`; a test checks every bundled model).

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import sympy as sp

from .._io import excerpt
from .._names import NAME_RULE, did_you_mean, valid_qualified_name
from ..errors import ModelError
from .dimensions import DimensionError, dimension_of, dimension_of_quantity
from .elements import Body, Link, Output
from .geometry import geometry_problems, reference_geometry_problems
from .kinematics import DistanceLink, Point, jacobian, nonsmooth_parts, rate_of
from .quantities import QUANTITIES, Coordinate, Parameter, valid_display, valid_name
from .system import ModelSymbols, SymbolicModel, _hint, _names

__all__ = ["MechanicalModel", "EquilibriumProblem", "TangentModel"]

_LENGTH = dimension_of_quantity("length")


@dataclass(frozen=True)
class EquilibriumProblem:
    """A static equilibrium to solve: ``residual(unknowns) = 0``.

    Attributes
    ----------
    unknowns : tuple of sympy.Symbol
        The coordinates left free and the adjusted parameters, in that order.
    residual : sympy.ImmutableMatrix
        One row per coordinate: the static generalized force (N or N m) with
        the targeted coordinates replaced by their targets.
    jacobian : sympy.ImmutableMatrix
        ``d residual / d unknowns`` (square).
    fixed : dict
        Coordinate symbol -> its target expression (empty without a target).
    guess : dict
        Unknown -> a starting value expression (the reference configuration
        for a coordinate, nothing for an adjusted parameter, whose current
        value is the natural start).
    """

    unknowns: tuple
    residual: sp.ImmutableMatrix
    jacobian: sp.ImmutableMatrix
    fixed: dict
    guess: dict


@dataclass(frozen=True)
class TangentModel:
    """The linear model about an operating point.

    ``M dq'' + C dq' + K dq = Cf dq0' + Kf dq0 - G^T f_nl(G dq - G0 dq0, ...)`` for small
    motions ``dq`` about the operating point (the base at its reference).

    Attributes
    ----------
    M, C, K, Cf, Kf : sympy.ImmutableMatrix
        Tangent mass, damping, stiffness (geometric and gravity terms
        included), forced damping and forced stiffness matrices.
    G, G0 : sympy.ImmutableMatrix
        Link geometry at the operating point: row i is ``dd_i/dq`` and
        ``-dd_i/dq0`` (for the nonlinear laws, which stay nonlinear).
    at : dict
        Coordinate symbol -> its value at the operating point.
    """

    M: sp.ImmutableMatrix
    C: sp.ImmutableMatrix
    K: sp.ImmutableMatrix
    Cf: sp.ImmutableMatrix
    Kf: sp.ImmutableMatrix
    G: sp.ImmutableMatrix
    G0: sp.ImmutableMatrix
    at: dict


class MechanicalModel(ModelSymbols):
    """A mechanism in symbols: smooth nonlinear kinematics, gravity, preloads; validated at construction.

    Parameters
    ----------
    name : str
        Model name.
    coordinates, inputs : sequence of Coordinate
        Generalized coordinates and base displacements, in contract order.
    parameters : sequence of Parameter
        Primary and derived parameters (sorted as by :class:`SymbolicModel`).
    bodies : sequence of Body
        Each translation component (a position along one of the model's
        axes, a length) and rotation angle may be any smooth expression of
        the coordinates and parameters; a body moves with coordinates or,
        prescribed, with inputs only (as in :class:`SymbolicModel`).
    links : sequence of Link or DistanceLink
        A :class:`Link`'s deflection is any smooth expression of coordinates,
        inputs and parameters (a length or an angle, told by its dimension),
        used as written: its value at the reference configuration is a
        preload.  A :class:`DistanceLink` is resolved to a :class:`Link`
        (:meth:`DistanceLink.resolved`).
    outputs : sequence of Output
        Named smooth quantities.
    points : sequence of Point
        Named points (those of the distance links are added; a point named
        twice must be the same point).
    gravity : sequence of sympy.Expr
        Gravitational acceleration along the translation axes (``(0, -g)``
        with ``z`` up in the plane ``(x, z)``); every body with a mass and a
        moving translation then has one translation component per axis.
        Empty (the default): no gravity, motions measured from equilibrium as
        in the linear models.
    reference : mapping of str to sympy.Expr
        Coordinate or input name -> its value at the reference configuration
        (an expression in parameters; 0 when left out): where distance links
        are unstressed and where :meth:`tangent` linearizes by default.
    title, description : str
        For listings and reports.

    Raises
    ------
    ModelError
        With every problem found: names, unknown symbols (with close
        matches), expressions that are not smooth or not dimensionally
        right, gravity that does not match the bodies' axes, and singular
        geometry at the reference configuration (a distance link of zero
        length, a link whose deflection has a zero gradient there: a dead
        point, a coordinate without inertia there).

    Examples
    --------
    A pendulum of length L on a torsion spring under gravity:

    >>> from symride.symbolic import Spring
    >>> th = sp.Symbol("theta", real=True)
    >>> m, L, k, g = (sp.Symbol(n, real=True) for n in ("m", "L", "k", "g"))
    >>> model = MechanicalModel(
    ...     "pendulum", [Coordinate("theta", "rotation")], [],
    ...     [Parameter("m", "mass"), Parameter("L", "length"),
    ...      Parameter("k", "rotational_stiffness"), Parameter("g", "acceleration")],
    ...     [Body("bob", mass=m, translation=[L * sp.sin(th), -L * sp.cos(th)])],
    ...     [Link("hinge", th, [Spring(k=k)])], gravity=[0, -g])
    >>> sp.trigsimp(model.mass_matrix)
    Matrix([[L**2*m]])
    >>> model.tangent().K
    Matrix([[L*g*m + k]])
    """

    def __init__(
        self,
        name: str,
        coordinates: Sequence[Coordinate],
        inputs: Sequence[Coordinate],
        parameters: Sequence[Parameter],
        bodies: Sequence[Body],
        links: Sequence[Link | DistanceLink],
        outputs: Sequence[Output] = (),
        *,
        points: Sequence[Point] = (),
        gravity: Sequence[sp.Expr] = (),
        reference: Mapping[str, sp.Expr] | None = None,
        title: str = "",
        description: str = "",
    ):
        self.name = name
        self.title = title or name
        self.description = description
        self.coordinates = tuple(coordinates)
        self.inputs = tuple(inputs)
        self.bodies = tuple(bodies)
        self.outputs = tuple(outputs)
        self.gravity = tuple(sp.sympify(g) for g in gravity)
        self.declared_links = tuple(links)
        problems: list[tuple[tuple, str]] = []
        self.parameters = SymbolicModel._sort_parameters(tuple(parameters), problems)
        self.reference = self._reference(reference or {}, problems)
        self.points = self._collect_points(tuple(points), problems)
        self._unresolved: set[str] = set()
        self.links = tuple(self._resolve(link, problems) for link in self.declared_links)
        self._validate(problems)
        if problems:
            err = ModelError(
                [
                    f"model {name!r}: {'.'.join(map(str, loc))}: {msg}" if loc else f"model {name!r}: {msg}"
                    for loc, msg in problems
                ]
            )
            err.locations = [loc for loc, _ in problems]
            raise err

    @classmethod
    def from_symbolic(cls, model: SymbolicModel) -> MechanicalModel:
        """The mechanical model of a linear :class:`SymbolicModel` (no gravity, reference at zero)."""
        return cls(
            model.name,
            model.coordinates,
            model.inputs,
            model.parameters,
            model.bodies,
            model.links,
            model.outputs,
            title=model.title,
            description=model.description,
        )

    # ------------------------------------------------------------------ symbols
    def rate(self, expr: sp.Expr) -> sp.Expr:
        """Time derivative of a smooth expression of coordinates and inputs (chain rule)."""
        return rate_of(expr, self._rates)

    # --------------------------------------------------------------- validation
    def _reference(self, given: Mapping[str, sp.Expr], problems) -> dict:
        names = {c.name: c for c in self.coordinates + self.inputs}
        params = {p.symbol for p in self.parameters}
        ref = {c.symbol: sp.Integer(0) for c in self.coordinates + self.inputs}
        for key, value in given.items():
            where = ("reference", str(key))
            if key not in names:
                problems.append(
                    (where, f"is not a coordinate or input{did_you_mean(str(key), names)} (valid: {', '.join(names)})")
                )
                continue
            value = sp.sympify(value)
            unknown = value.free_symbols - params
            if unknown:
                problems.append(
                    (
                        where,
                        f"unknown symbol(s) {_names(unknown)}: a reference value may use parameters only"
                        f"{_hint(unknown, params)} (valid: {_names(params)})",
                    )
                )
                continue
            ref[names[key].symbol] = value
        return ref

    def _resolve(self, link, problems) -> Link:
        """A declared link as a :class:`Link` (a distance link between points of different spaces: a problem)."""
        if not isinstance(link, DistanceLink):
            return link
        try:
            return link.resolved(self.reference)
        except ValueError as exc:
            problems.append((("links", link.name), str(exc)))
            self._unresolved.add(link.name)
            return Link(link.name, sp.Integer(0), link.laws, link.description)

    def _collect_points(self, points, problems) -> tuple[Point, ...]:
        found: dict[str, Point] = {}
        for p in points:
            if p.name in found:
                problems.append((("points", p.name), "duplicate name"))
            found.setdefault(p.name, p)
        for link in self.declared_links:
            if isinstance(link, DistanceLink):
                for p in (link.start, link.end):
                    if p.name in found and found[p.name] != p:
                        problems.append(
                            (
                                ("links", link.name),
                                f"point {p.name!r} differs from the point of that name declared before",
                            )
                        )
                    found.setdefault(p.name, p)
        return tuple(found.values())

    def _dims(self) -> dict:
        dims = {p.symbol: dimension_of_quantity(p.quantity) for p in self.parameters if p.quantity in QUANTITIES}
        for c in self.coordinates + self.inputs:
            if c.quantity in ("translation", "rotation"):
                dims[c.symbol] = dimension_of_quantity(c.quantity)
        return dims

    def _validate(self, problems) -> None:
        add = problems.append
        if not valid_name(self.name):
            add((("name",), f"model name {excerpt(str(self.name))} is not a valid name ({NAME_RULE})"))
        if not self.coordinates:
            add(((), "has no coordinates"))
        seen: dict[str, str] = {}
        for kind, items in (
            ("coordinates", self.coordinates),
            ("inputs", self.inputs),
            ("parameters", self.parameters),
        ):
            for item in items:
                if not valid_qualified_name(item.name):
                    add(((kind, item.name), f"is not a valid name ({NAME_RULE})"))
                if item.display is not None and not valid_display(item.display):
                    add(((kind, item.name, "display"), f"display {excerpt(str(item.display))} is not a display name"))
                if item.name in seen:
                    add(((kind, item.name), f"duplicate name (already one of the {seen[item.name]})"))
                seen.setdefault(item.name, kind)
                quantities = ("translation", "rotation") if kind != "parameters" else tuple(QUANTITIES)
                if item.quantity not in quantities:
                    add(
                        (
                            (kind, item.name),
                            f"unknown quantity {excerpt(str(item.quantity))}"
                            f"{did_you_mean(str(item.quantity), quantities)} (valid: {', '.join(sorted(quantities))})",
                        )
                    )
        for kind, items in (("bodies", self.bodies), ("links", self.links), ("outputs", self.outputs)):
            names: set[str] = set()
            for item in items:
                if not valid_qualified_name(item.name):
                    add(((kind, item.name), f"is not a valid name ({NAME_RULE})"))
                if item.name in names:
                    add(((kind, item.name), "duplicate name"))
                names.add(item.name)
        q, q0 = frozenset(self.q), frozenset(self.q0)
        params = frozenset(p.symbol for p in self.parameters)
        dims = self._dims()

        def expr_ok(expr, allowed, where, quantity=None, what="") -> bool:
            """Unknown symbols, smoothness and (for a *quantity*) the dimension of *expr*; True when fine."""
            n = len(problems)
            unknown = expr.free_symbols - allowed
            if unknown:
                add((where, f"unknown symbol(s) {_names(unknown)}{_hint(unknown, allowed)} (valid: {_names(allowed)})"))
                return False
            rough = nonsmooth_parts(expr)
            if rough:
                add(
                    (
                        where,
                        f"is not smooth in the coordinates ({', '.join(map(str, rough))}): kinematics are "
                        "differentiated twice; write a stop or a switch as a force law",
                    )
                )
            if quantity is not None and expr.free_symbols:
                SymbolicModel._check_dimension(expr, quantity, dims, where, what, add)
            return len(problems) == n

        for p in self.parameters:
            if p.expr is not None and p.quantity in QUANTITIES:
                expr_ok(p.expr, params, ("parameters", p.name, "derived"), p.quantity, f"derived parameter {p.name}")
        for sym, value in self.reference.items():
            c = next(c for c in self.coordinates + self.inputs if c.symbol == sym)
            if value.free_symbols:
                expr_ok(value, params, ("reference", c.name), c.quantity, f"reference value of {c.name}")
        for i, g in enumerate(self.gravity):
            expr_ok(g, params, ("gravity", i), "acceleration", "gravity")
        gravity_on = any(g != 0 for g in self.gravity)
        for body in self.bodies:
            base = ("bodies", body.name)
            if not body.kinematic_terms():
                add((base, "has neither mass nor inertia"))
            if body.mass is not None:
                expr_ok(body.mass, params, base + ("mass",), "mass", "mass")

            def motion_ok(x, where, quantity):
                """A displacement moves with coordinates or, prescribed, with inputs only."""
                free = x.free_symbols
                if free & q and free & q0:
                    add(
                        (
                            where,
                            f"moves with input(s) {_names(free & q0)} and coordinate(s) {_names(free & q)}: "
                            "a body's motion is either in coordinates or, prescribed, in inputs only",
                        )
                    )
                    return
                expr_ok(x, (q0 if free & q0 else q) | params, where, quantity, quantity)

            for i, x in enumerate(body.translation):
                motion_ok(x, base + (f"translation[{i}]",), "translation")
            for i, (inertia, angle) in enumerate(body.rotation):
                expr_ok(inertia, params, base + (f"rotation[{i}]",), "inertia", "inertia")
                motion_ok(angle, base + (f"rotation[{i}]",), "rotation")
            free = set().union(*(x.free_symbols for x in body.translation)) if body.translation else set()
            if gravity_on and body.mass is not None and free & q and len(body.translation) != len(self.gravity):
                add(
                    (
                        base,
                        f"has {len(body.translation)} translation component(s) but gravity has "
                        f"{len(self.gravity)}: under gravity a body's translation is its position along every axis",
                    )
                )
        bad_points: set[str] = set()
        npos = {len(p.position) for p in self.points}
        if len(npos) > 1:
            add(
                (
                    ("points",),
                    "points have different numbers of components "
                    f"({', '.join(f'{p.name}: {len(p.position)}' for p in self.points)})",
                )
            )
        for p in self.points:
            for i, x in enumerate(p.position):
                if not expr_ok(
                    x, q | q0 | params, ("points", p.name, f"position[{i}]"), "translation", "point coordinate"
                ):
                    bad_points.add(p.name)
        if len(npos) > 1:
            bad_points.update(p.name for p in self.points)
        for declared, link in zip(self.declared_links, self.links):
            base = ("links", link.name)
            if not link.laws:
                add((base, "has no force law"))
            if isinstance(declared, DistanceLink):
                ok = not {declared.start.name, declared.end.name} & bad_points and link.name not in self._unresolved
                if declared.free_length is not None:
                    ok = expr_ok(declared.free_length, params, base + ("free_length",), "length", "free length") and ok
            else:
                ok = expr_ok(link.deflection, q | q0 | params, base + ("deflection",))
                if ok and link.deflection.free_symbols and self._deflection_kind(link, dims) is None:
                    ok = False
                    add((base + ("deflection",), f"{link.deflection} is neither a length (m) nor an angle (rad)"))
            if ok and not link.deflection.free_symbols & (q | q0):
                add((base + ("deflection",), f"does not move with the coordinates or inputs: {link.deflection}"))
            rotational = self.is_rotational(link) if ok else False
            for law in link.laws:
                for cname, expr in law.params.items():
                    where = base + (law.kind, cname)
                    if expr_ok(expr, params, where) and expr.free_symbols:
                        SymbolicModel._check_dimension(
                            expr,
                            law.coefficients[cname][1 if rotational else 0],
                            dims,
                            where,
                            f"{law.kind} coefficient {cname} on this {'rotational' if rotational else 'translational'} link",
                            add,
                        )
        for out in self.outputs:
            expr_ok(out.expr, q | q0 | params, ("outputs", out.name), out.quantity, f"{out.quantity} output")
        if not problems:
            self._check_reference_geometry(add)

    def _deflection_kind(self, link: Link, dims) -> str | None:
        try:
            got = dimension_of(link.deflection, dims)
        except DimensionError:
            return None
        return "translation" if got == _LENGTH else "rotation" if not got else None

    def is_rotational(self, link: Link) -> bool:
        """True when the link's deflection is an angle (told by its dimension, not by its symbols)."""
        return self._deflection_kind(link, self._dims()) == "rotation"

    def _check_reference_geometry(self, add) -> None:
        for where, message in reference_geometry_problems(self):
            add((where, message))

    def geometry_problems(
        self, values: Mapping[str, float], at: Mapping[str, float] | None = None, *, tol: float = 1e-9
    ) -> list[str]:
        """Singular geometry at one configuration (see :func:`symride.symbolic.geometry.geometry_problems`)."""
        return geometry_problems(self, values, at, tol=tol)

    # --------------------------------------------------------------- derivation
    @cached_property
    def kinematic_terms(self) -> list[tuple[sp.Expr, sp.Expr]]:
        """``(inertia, displacement)`` of every body that moves with coordinates."""
        q = set(self.q)
        return [(i, x) for b in self.bodies for i, x in b.kinematic_terms() if x.free_symbols & q]

    @cached_property
    def deflections(self) -> sp.ImmutableMatrix:
        """The links' deflections, one row per link."""
        return sp.ImmutableMatrix(len(self.links), 1, [l.deflection for l in self.links])

    @cached_property
    def link_jacobian(self) -> sp.ImmutableMatrix:
        """``dd/dq``: row i is the gradient of link i's deflection in the coordinates."""
        return jacobian(list(self.deflections), self.q)

    @cached_property
    def input_jacobian(self) -> sp.ImmutableMatrix:
        """``dd/dq0``: row i is the gradient of link i's deflection in the inputs."""
        return jacobian(list(self.deflections), self.q0)

    @cached_property
    def kinetic_energy(self) -> sp.Expr:
        """``T = sum I x'^2 / 2`` in coordinates and their rates."""
        return sp.Add(*[inertia * self.rate(x) ** 2 / 2 for inertia, x in self.kinematic_terms])

    @cached_property
    def gravity_potential(self) -> sp.Expr:
        """``V_g = -sum m g . r`` of the bodies that move with coordinates."""
        if not any(g != 0 for g in self.gravity):
            return sp.Integer(0)
        q = set(self.q)
        terms = []
        for b in self.bodies:
            if b.mass is not None and any(x.free_symbols & q for x in b.translation):
                terms.append(-b.mass * sp.Add(*[g * x for g, x in zip(self.gravity, b.translation)]))
        return sp.Add(*terms)

    @cached_property
    def potential_energy(self) -> sp.Expr:
        """``V = sum k d^2 / 2 + V_g``: the springs (linear potential laws) on their deflections, and gravity."""
        return self.gravity_potential + sp.Add(
            *[
                law.energy(link.deflection, self.rate(link.deflection))
                for link in self.links
                for law in link.linear_laws
                if law.energy_kind == "potential"
            ]
        )

    @cached_property
    def dissipation(self) -> sp.Expr:
        """Rayleigh's ``D = sum c d'^2 / 2`` of the viscous dampers (linear dissipative laws)."""
        return sp.Add(
            *[
                law.energy(link.deflection, self.rate(link.deflection))
                for link in self.links
                for law in link.linear_laws
                if law.energy_kind == "dissipation"
            ]
        )

    def _inertia_rows(self) -> list[sp.Expr]:
        rates = {c.symbol: c.rate for c in self.coordinates}
        rows = [[] for _ in self.coordinates]
        for inertia, x in self.kinematic_terms:
            grad = [sp.diff(x, s) for s in self.q]
            accel = sp.Add(*[gj * aj for gj, aj in zip(grad, self.qdd)]) + sp.Add(
                *[rate_of(gj, rates) * vj for gj, vj in zip(grad, self.qd) if gj.free_symbols]
            )
            for i, gi in enumerate(grad):
                if gi != 0:
                    rows[i].append(inertia * gi * accel)
        return [sp.Add(*r) for r in rows]

    def _link_rows(self, *, nonlinear: bool) -> list[sp.Expr]:
        rows = [[] for _ in self.coordinates]
        for i, link in enumerate(self.links):
            laws = link.nonlinear_laws if nonlinear else link.linear_laws
            if not laws:
                continue
            d = link.deflection
            v = self.rate(d)
            f = sp.Add(*[law.force(d, v) for law in laws])
            for j in range(self.dof):
                gij = self.link_jacobian[i, j]
                if gij != 0:
                    rows[j].append(gij * f)
        return [sp.Add(*r) for r in rows]

    @cached_property
    def linear_law_equations(self) -> sp.ImmutableMatrix:
        """``E`` without the nonlinear laws: inertia, gravity, springs and viscous dampers (column)."""
        inertia = self._inertia_rows()
        links = self._link_rows(nonlinear=False)
        vg = self.gravity_potential
        rows = [a + b + (sp.diff(vg, s) if vg != 0 else 0) for a, b, s in zip(inertia, links, self.q)]
        return sp.ImmutableMatrix(self.dof, 1, rows)

    @cached_property
    def nonlinear_forces(self) -> sp.ImmutableMatrix:
        """``Q_nl = -sum (dd_i/dq)^T f_i(d_i, d_i')`` of the nonlinear laws (column)."""
        return sp.ImmutableMatrix(self.dof, 1, [-r for r in self._link_rows(nonlinear=True)])

    @cached_property
    def equations(self) -> sp.ImmutableMatrix:
        """The left-hand sides ``E`` of the equations of motion ``E = 0``, one row per coordinate."""
        return self.linear_law_equations - self.nonlinear_forces

    @cached_property
    def mass_matrix(self) -> sp.ImmutableMatrix:
        """``M(q) = dE/dq''`` (symmetric, configuration-dependent)."""
        return jacobian(list(self.equations), self.qdd)

    @cached_property
    def forcing(self) -> sp.ImmutableMatrix:
        """``F(q, q', q0, q0')`` with ``M(q) q'' = F``: every force but the inertia of ``q''``."""
        zero = {a: sp.Integer(0) for a in self.qdd}
        return sp.ImmutableMatrix(self.dof, 1, [-e.xreplace(zero) for e in self.equations])

    # ------------------------------------------------------------- equilibrium
    @cached_property
    def static_residual(self) -> sp.ImmutableMatrix:
        """``E`` at rest (``q' = q'' = 0``) with the base at its reference: zero at a static equilibrium."""
        rest = {s: sp.Integer(0) for s in self.qd + self.qdd + self.q0d}
        rest.update({s: self.reference[s] for s in self.q0})
        return sp.ImmutableMatrix(self.dof, 1, [e.xreplace(rest) for e in self.equations])

    def equilibrium(
        self, target: Mapping[str, sp.Expr] | None = None, adjust: Sequence[str] = ()
    ) -> EquilibriumProblem:
        """The static equilibrium as a root-finding problem.

        Parameters
        ----------
        target : mapping of str to sympy.Expr, optional
            Coordinate name -> the value it must take at equilibrium (the
            seat at mid-travel); each targeted coordinate is traded for one
            parameter of *adjust*.
        adjust : sequence of str
            Names of the primary parameters found instead (a spring's free
            length, a lever position), as many as targets.

        Raises
        ------
        ModelError
            Unknown names, a parameter that does not enter the residual, or
            targets and adjusted parameters that do not pair up.
        """
        target = dict(target or {})
        problems = []
        coords = {c.name: c.symbol for c in self.coordinates}
        primary = {p.name: p.symbol for p in self.parameters if not p.derived}
        fixed = {}
        for key, value in target.items():
            if key not in coords:
                problems.append(
                    f"target {key!r} is not a coordinate{did_you_mean(str(key), coords)} (valid: {', '.join(coords)})"
                )
            else:
                fixed[coords[key]] = sp.sympify(value)
        adjusted = []
        for key in adjust:
            if key not in primary:
                problems.append(
                    f"adjusted {key!r} is not a primary parameter{did_you_mean(str(key), primary)} "
                    f"(valid: {', '.join(primary)})"
                )
            else:
                adjusted.append(primary[key])
        if len(adjust) != len(target):
            problems.append(f"{len(target)} target(s) need as many adjusted parameters, got {len(adjust)}")
        residual = self.static_residual
        if not problems:
            residual = residual.xreplace(fixed)
            expanded = residual.xreplace(self.derived_substitution)
            for sym in adjusted:
                if not expanded.has(sym):
                    problems.append(f"adjusted parameter {sym} does not enter the static equilibrium")
        if problems:
            raise ModelError([f"model {self.name!r}: equilibrium: {p}" for p in problems])
        unknowns = tuple(s for s in self.q if s not in fixed) + tuple(adjusted)
        expanded = residual.xreplace(self.derived_substitution)
        guess = {s: self.reference[s] for s in self.q if s not in fixed}
        return EquilibriumProblem(unknowns, expanded, jacobian(list(expanded), unknowns), fixed, guess)

    @cached_property
    def derived_substitution(self) -> dict:
        """Derived parameter symbol -> its expression in primary parameters."""
        out: dict = {}
        for p in self.parameters:
            if p.derived:
                out[p.symbol] = p.expr.xreplace(out)
        return out

    # ----------------------------------------------------------- linearization
    def tangent(self, at: Mapping[sp.Symbol | str, sp.Expr] | None = None) -> TangentModel:
        """The linear model about the operating point *at* (the reference configuration by default).

        *at* maps coordinates (symbols or names) to their values there, each
        left out at its reference value; the rates vanish and the inputs sit
        at their reference.  ``K = dE/dq`` there includes the geometric
        stiffness ``sum (d/dq (dd_i/dq)^T) f_i`` of preloaded links and the
        curvature of the gravity potential.
        """
        names = {c.name: c.symbol for c in self.coordinates}
        point = {s: self.reference[s] for s in self.q}
        for key, value in (at or {}).items():
            sym = names.get(key, key) if isinstance(key, str) else key
            if sym not in point:
                raise ModelError(
                    f"model {self.name!r}: tangent: {key!r} is not a coordinate (valid: {', '.join(names)})"
                )
            point[sym] = sp.sympify(value)
        op = dict(point)
        op.update({s: sp.Integer(0) for s in self.qd + self.qdd + self.q0d})
        op.update({s: self.reference[s] for s in self.q0})
        E = list(self.linear_law_equations)
        zero = sp.Integer(0)
        # each Jacobian is taken after the operating point's values of the other, independent, symbols
        # are in (differentiation in one symbol commutes with fixing another): smaller expressions
        rates = {s: zero for s in self.qd + self.qdd + self.q0d}
        at_rest = [e.xreplace(rates) for e in E]
        config = {s: v for s, v in op.items() if s in set(self.q + self.q0)}
        moving = [e.xreplace({**config, **{s: zero for s in self.qdd}}) for e in E]

        def jac(rows, symbols, sign=1):
            return sp.ImmutableMatrix(
                self.dof, len(symbols), [sign * sp.diff(e, s).xreplace(op) for e in rows for s in symbols]
            )

        return TangentModel(
            M=self.mass_matrix.xreplace(op),
            C=jac(moving, self.qd),
            K=jac(at_rest, self.q),
            Cf=jac(moving, self.q0d, -1),
            Kf=jac(at_rest, self.q0, -1),
            G=self.link_jacobian.xreplace(op),
            G0=-self.input_jacobian.xreplace(op),
            at=point,
        )

    def __repr__(self):
        return f"<MechanicalModel {self.name!r}: {self.dof} DOF, {len(self.links)} links, {len(self.points)} points>"
