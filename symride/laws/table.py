"""The law table itself: :data:`LAW_PHYSICS`, :func:`register_law` and the look-ups (see :mod:`symride.laws`)."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from .._io import clip
from ..errors import ForceLawError
from ..symbolic.laws import (
    FORCE_LAWS,
    CoulombFriction,
    ForceLaw,
    LimitStop,
    OrificeDamper,
    SemiActiveDamper,
    Spring,
    ViscousDamper,
    _register_symbolic,
    check_law_class,
    force_law_class,
)
from .physics import (
    CoulombPhysics,
    GeneratedPhysics,
    LawPhysics,
    LinearSpringPhysics,
    OrificePhysics,
    SemiActivePhysics,
    StopPhysics,
    ViscousDamperPhysics,
)

__all__ = ["LAW_PHYSICS", "register_law", "law_physics", "physics_class", "law_kinds", "has_switched_law"]

_LAW_PHYSICS: dict[str, type[LawPhysics]] = {}
#: kind -> LawPhysics class, read-only (the numeric half of the table; :func:`register_law` adds to it)
LAW_PHYSICS: Mapping[str, type[LawPhysics]] = MappingProxyType(_LAW_PHYSICS)


def law_kinds() -> list[str]:
    """Every registered kind, sorted."""
    return sorted(FORCE_LAWS)


def register_law(law: type[ForceLaw], physics: type[LawPhysics] = GeneratedPhysics) -> type[ForceLaw]:
    """Register the force law *law* with its numeric *physics* under ``law.kind``; returns *law*.

    *physics* defaults to :class:`~symride.laws.physics.GeneratedPhysics` (everything from the symbolic
    force: right for a smooth law).  Raises :class:`~symride.errors.ForceLawError` listing every problem:
    a kind taken already, a class that is not a :class:`ForceLaw` or :class:`LawPhysics` subclass or leaves
    an abstract method unimplemented.  Nothing is registered then.

    Examples
    --------
    >>> import sympy as sp
    >>> class Softening(ForceLaw):
    ...     kind = "doctest_softening"
    ...     coefficients = {"k": ("stiffness", "rotational_stiffness"), "a": ("ratio", "ratio")}
    ...     def force(self, d, v):
    ...         return self.k * sp.tanh(self.a * d) / self.a
    >>> register_law(Softening).__name__
    'Softening'
    >>> register_law(Softening)
    Traceback (most recent call last):
    ...
    symride.errors.ForceLawError: force-law kind 'doctest_softening' is registered already (Softening)
    """
    problems = check_law_class(law)
    if not problems and law.kind in _LAW_PHYSICS:
        problems.append(f"force-law kind {law.kind!r} is registered already ({law.__name__})")
    if not (isinstance(physics, type) and issubclass(physics, LawPhysics)):
        problems.append(f"the physics of a force law must be a LawPhysics subclass, got {clip(repr(physics), 60)}")
    elif getattr(physics, "__abstractmethods__", None):
        problems.append(f"{physics.__name__} does not implement {', '.join(sorted(physics.__abstractmethods__))}")
    if problems:
        raise ForceLawError(problems)
    _register_symbolic(law)
    _LAW_PHYSICS[law.kind] = physics
    return law


def physics_class(kind: str, where: str = "") -> type[LawPhysics]:
    """The :class:`LawPhysics` class of *kind*; an unknown kind, or one registered in the symbolic table
    alone, raises :class:`~symride.errors.ForceLawError` naming *where* and the valid kinds."""
    cls = _LAW_PHYSICS.get(kind)
    if cls is None:
        force_law_class(kind, where)  # an unknown kind: its own message
        at = f"{where}: " if where else ""
        raise ForceLawError(
            f"{at}force-law kind {clip(repr(kind), 60)} has no numeric physics (register it "
            f"with symride.laws.register_law; valid kinds: {', '.join(sorted(_LAW_PHYSICS))})"
        )
    return cls


def law_physics(num, law) -> LawPhysics:
    """The :class:`LawPhysics` of one law of a numeric model (*law* one of ``num.laws``, a
    :class:`~symride.codegen.LawCoefficients`)."""
    where = f"model {num.name!r}, link {law.link!r}, {law.kind}"
    symbolic = num.symbolic.links[law.link_index].laws[law.law_index]
    return physics_class(law.kind, where)(symbolic, law.values, where)


for _law, _physics in (
    (Spring, LinearSpringPhysics),
    (ViscousDamper, ViscousDamperPhysics),
    (CoulombFriction, CoulombPhysics),
    (OrificeDamper, OrificePhysics),
    (LimitStop, StopPhysics),
    (SemiActiveDamper, SemiActivePhysics),
):
    _LAW_PHYSICS[_law.kind] = _physics


def has_switched_law(num) -> bool:
    """Whether a law of the numeric model *num* is switched by a control law (a semi-active damper): the
    linearizations take it as always on, and a control law acts only in the time domain."""
    return any(physics_class(law.kind, f"model {num.name!r}, link {law.link!r}").switched for law in num.nonlinear_laws)
