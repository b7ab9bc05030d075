"""Composition of symbolic models: sub-models in namespaces, inputs connected to motions.

A composed model is built from sub-models, each under a prefix (``cab``,
``seat``): every name of a sub-model is namespaced (``cab.z2``, ``seat.K7``,
link ``seat.suspension``).  A *connection* sets one of a sub-model's inputs
(a base displacement such as the seat's floor bounce ``seat.z0``) to a
motion of the rest of the system: an expression linear in the coordinates
of other sub-models and the composed model's own inputs.  The inputs
connected disappear; the equations are then derived once for the whole
system with Lagrange's equations, exactly as for a hand-written model (one
M, C, K, Cf, Kf; every link and nonlinear law kept).

Nothing here reads files: :mod:`symride.modelfile.compose` drives these
functions from a model file's ``[[submodels]]`` and ``[[connections]]``.

SymPy only: this module never imports numpy.

Examples
--------
Two masses on springs, each a one-mass model with a base input; the upper
one's base is connected to the lower mass:

>>> from symride.symbolic import Coordinate, Parameter, Body, Link, Spring
>>> x, x0, m, k = (sp.Symbol(n, real=True) for n in ("x", "x0", "m", "k"))
>>> one = SymbolicModel("one", [Coordinate("x")], [Coordinate("x0")],
...                     [Parameter("m", "mass"), Parameter("k", "stiffness")],
...                     [Body("mass", mass=m, translation=[x])], [Link("spring", x - x0, [Spring(k=k)])])
>>> low, up = namespace_model(one, "low"), namespace_model(one, "up")
>>> sym = {**low.symbols, **up.symbols}
>>> model = compose_models("two", [low, up], {sym["up.x0"]: sym["low.x"]})
>>> model.K
Matrix([
[low.k + up.k, -up.k],
[       -up.k,  up.k]])
>>> [c.name for c in model.inputs]
['low.x0']
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import sympy as sp

from .._names import qualify, valid_display
from ..errors import ModelError
from .elements import Body, Link, Output
from .laws import ForceLaw, SemiActiveDamper
from .quantities import Coordinate, Parameter
from .system import SymbolicModel

__all__ = [
    "Namespaced",
    "namespace_model",
    "resolve_connections",
    "compose_models",
    "namespaced_display",
    "MAX_COMPOSED_DOF",
    "MAX_COMPOSED_LINKS",
]

#: most coordinates (degrees of freedom) of a composed model, its parts' included: Lagrange's equations of
#: 16 cab5 sub-models (80 coordinates) take about 14 s to derive and build, 32 of them (160) 42 s
MAX_COMPOSED_DOF = 128
#: most links of a composed model, its parts' included
MAX_COMPOSED_LINKS = 256


def namespaced_display(display: str | None, name: str, prefix: str) -> str | None:
    """Display name of a namespaced symbol: the sub-model's, with the prefix as a superscript.

    ``z_2`` of sub-model ``cab`` prints as :math:`z_2^{cab}`; a display that
    would grow beyond what display names allow keeps its own form.

    Examples
    --------
    >>> namespaced_display("K_s^z", "Ksz", "seat"), namespaced_display(None, "z1", "seat")
    ('K_s^z^seat', 'z1^seat')
    """
    base = display or name
    candidate = f"{base}^{prefix.split('.')[-1]}"
    if valid_display(candidate):
        return candidate
    return display if display is None or valid_display(display) else None


@dataclass(frozen=True)
class Namespaced:
    """A sub-model's elements with every name under *prefix*.

    Attributes
    ----------
    prefix : str
    model : SymbolicModel
        The sub-model as derived on its own.
    coordinates, inputs : tuple of Coordinate
    parameters : tuple of Parameter
    bodies, links, outputs : tuples of Body, Link, Output
    symbols : dict of str to sympy.Expr
        What expressions of the composing model may name: every namespaced
        coordinate, input and parameter (its symbol) and every output and
        link (its expression in the namespaced symbols).
    """

    prefix: str
    model: SymbolicModel
    coordinates: tuple
    inputs: tuple
    parameters: tuple
    bodies: tuple
    links: tuple
    outputs: tuple
    symbols: dict = field(default_factory=dict)

    def input_names(self) -> list[str]:
        """Namespaced names of the sub-model's inputs."""
        return [c.name for c in self.inputs]


def _rename_law(law: ForceLaw, mapping: Mapping, control: str) -> ForceLaw:
    if isinstance(law, SemiActiveDamper):
        return law.replaced(mapping, control=control)
    return law.replaced(mapping)


def namespace_model(model: SymbolicModel, prefix: str) -> Namespaced:
    """Every name of *model* under *prefix* (``K7`` -> ``seat.K7``), its expressions renamed to match."""
    coords = tuple(
        Coordinate(qualify(prefix, c.name), c.quantity, c.description, namespaced_display(c.display, c.name, prefix))
        for c in model.coordinates
    )
    inputs = tuple(
        Coordinate(qualify(prefix, c.name), c.quantity, c.description, namespaced_display(c.display, c.name, prefix))
        for c in model.inputs
    )
    mapping: dict = {}
    for old, new in zip(model.coordinates + model.inputs, coords + inputs):
        mapping[old.symbol] = new.symbol
    for p in model.parameters:
        mapping[p.symbol] = sp.Symbol(qualify(prefix, p.name), real=True)
    params = tuple(
        Parameter(
            qualify(prefix, p.name),
            p.quantity,
            p.description,
            namespaced_display(p.display, p.name, prefix),
            p.expr.xreplace(mapping) if p.expr is not None else None,
        )
        for p in model.parameters
    )
    bodies = tuple(
        Body(
            qualify(prefix, b.name),
            b.mass.xreplace(mapping) if b.mass is not None else None,
            [x.xreplace(mapping) for x in b.translation],
            [(i.xreplace(mapping), a.xreplace(mapping)) for i, a in b.rotation],
            b.description,
        )
        for b in model.bodies
    )
    links = tuple(
        Link(
            qualify(prefix, l.name),
            l.deflection.xreplace(mapping),
            [_rename_law(law, mapping, f"u_{prefix}_{l.name}".replace(".", "_")) for law in l.laws],
            l.description,
        )
        for l in model.links
    )
    outputs = tuple(
        Output(qualify(prefix, o.name), o.expr.xreplace(mapping), o.quantity, o.description) for o in model.outputs
    )
    symbols: dict = {c.name: c.symbol for c in coords + inputs}
    symbols.update({p.name: p.symbol for p in params})
    symbols.update({l.name: l.deflection for l in links})
    symbols.update({o.name: o.expr for o in outputs})
    return Namespaced(prefix, model, coords, inputs, params, bodies, links, outputs, symbols)


def resolve_connections(connections: Mapping[sp.Symbol, sp.Expr]) -> dict[sp.Symbol, sp.Expr]:
    """Connections with connected inputs inside the expressions replaced until none is left.

    Raises
    ------
    ModelError
        The connections refer to each other in a cycle (``a.z0 = b.z0``,
        ``b.z0 = a.z0``).

    Examples
    --------
    >>> a, b, c = sp.symbols("a b c")
    >>> resolve_connections({a: 2*b, b: c})
    {a: 2*c, b: c}
    """
    resolved: dict = {}
    for start in connections:
        chain = [start]
        expr = connections[start]
        while expr.free_symbols & set(connections):
            hit = sorted(expr.free_symbols & set(connections), key=str)[0]
            if hit in chain:
                raise ModelError(f"connections form a cycle: {' -> '.join(str(s) for s in chain + [hit])}")
            chain.append(hit)
            expr = expr.xreplace({s: connections[s] for s in expr.free_symbols & set(connections)})
        resolved[start] = sp.expand(expr)
    return resolved


def compose_models(
    name: str,
    parts: Sequence[Namespaced],
    connections: Mapping[sp.Symbol, sp.Expr],
    *,
    coordinates: Sequence[Coordinate] = (),
    inputs: Sequence[Coordinate] = (),
    parameters: Sequence[Parameter] = (),
    bodies: Sequence[Body] = (),
    links: Sequence[Link] = (),
    outputs: Sequence[Output] = (),
    overrides: Mapping[str, Parameter] | None = None,
    title: str = "",
    description: str = "",
    partial: bool = False,
) -> SymbolicModel:
    """One symbolic model from namespaced *parts*, with their connected inputs replaced.

    Parameters
    ----------
    name : str
    parts : sequence of Namespaced
    connections : mapping of input symbol to expression
        Each connected input (a namespaced input of a part) and the motion it
        takes, linear in coordinates and remaining inputs (connected inputs
        inside are resolved with :func:`resolve_connections`).
    coordinates, inputs, parameters, bodies, links, outputs
        The composing model's own elements (plain names), first in order.
    overrides : mapping of str to Parameter, optional
        Namespaced parameters replaced, typically by derived ones tying a
        sub-model's parameter to another's (``seat.h = cab.h1``).
    title, description : str
    partial : bool
        Some declared elements were left out (see :class:`SymbolicModel`).

    Returns
    -------
    SymbolicModel
        Coordinates: own first, then each part's in order; inputs: own, then
        each part's unconnected inputs.  Raises :class:`ModelError` like any
        model when the result is invalid.
    """
    n_dof = len(coordinates) + sum(len(p.coordinates) for p in parts)
    n_links = len(links) + sum(len(p.links) for p in parts)
    if n_dof > MAX_COMPOSED_DOF or n_links > MAX_COMPOSED_LINKS:
        err = ModelError(
            f"model {name!r}: the composition has {n_dof} coordinates and {n_links} links "
            f"(at most {MAX_COMPOSED_DOF} and {MAX_COMPOSED_LINKS}, MAX_COMPOSED_DOF and "
            f"MAX_COMPOSED_LINKS of symride.symbolic.compose); nothing was derived"
        )
        err.locations = [("submodels",)]
        raise err
    try:
        mapping = resolve_connections(connections)
    except ModelError as exc:
        err = ModelError(f"model {name!r}: connections: {exc.problems[0]}")
        err.locations = [("connections",)]
        raise err from None
    overrides = dict(overrides or {})
    coords = list(coordinates)
    ins = list(inputs)
    params = list(parameters)
    all_bodies, all_links, all_outputs = list(bodies), list(links), list(outputs)
    for part in parts:
        coords.extend(part.coordinates)
        ins.extend(c for c in part.inputs if c.symbol not in mapping)
        params.extend(overrides.get(p.name, p) for p in part.parameters)
        all_bodies.extend(part.bodies)
        all_links.extend(part.links)
        all_outputs.extend(part.outputs)

    def sub(expr):
        return sp.expand(expr.xreplace(mapping)) if expr.free_symbols & set(mapping) else expr

    all_bodies = [
        Body(b.name, b.mass, [sub(x) for x in b.translation], [(i, sub(a)) for i, a in b.rotation], b.description)
        for b in all_bodies
    ]
    all_links = [Link(l.name, sub(l.deflection), l.laws, l.description) for l in all_links]
    all_outputs = [Output(o.name, sub(o.expr), o.quantity, o.description) for o in all_outputs]
    return SymbolicModel(
        name,
        coords,
        ins,
        params,
        all_bodies,
        all_links,
        all_outputs,
        title=title,
        description=description,
        partial=partial,
    )
