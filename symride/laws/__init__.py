"""The force-law table: one entry per law kind, its symbolic class and its numeric physics.

A law is registered once, with :func:`register_law`: its
:class:`~symride.symbolic.laws.ForceLaw` subclass (the symbolic force, SymPy
only) goes into :data:`symride.symbolic.FORCE_LAWS` and its
:class:`~symride.laws.physics.LawPhysics` subclass (harmonic and Gaussian
equivalent coefficients, compiled force) into :data:`LAW_PHYSICS`, under the
same kind.  A kind taken already, a class that is not a law or does not
implement its abstract methods, is refused.  Every layer that handles laws
(the model-file builder and loader, the harmonic and Gaussian linearizations,
the single-link kernel, the simulator, the sweep) reads this table when it
runs, so a law registered after import (a user's, from outside the package)
is seen everywhere, and a kind the table does not have is refused everywhere
with a :class:`~symride.errors.ForceLawError` naming it and the valid kinds.

Writing a law: docs/force-laws.md.  The laws beyond the thesis' six are each
one module of this package: :mod:`~symride.laws.cubic` (Duffing spring),
:mod:`~symride.laws.tabulated` (measured force-deflection or force-velocity
table), :mod:`~symride.laws.air_spring` (polytropic air spring).
"""

from __future__ import annotations

from ..errors import ForceLawError
from ..symbolic.laws import FORCE_LAWS, ForceLaw

# the laws beyond the thesis' six, each one module that registers its law when imported
from . import air_spring, cubic, tabulated  # noqa: F401  (registration)
from .physics import GeneratedPhysics, LawPhysics, first_harmonic, gaussian_expectation
from .table import LAW_PHYSICS, has_switched_law, law_kinds, law_physics, physics_class, register_law

__all__ = [
    "LAW_PHYSICS",
    "FORCE_LAWS",
    "ForceLaw",
    "LawPhysics",
    "GeneratedPhysics",
    "register_law",
    "law_physics",
    "physics_class",
    "law_kinds",
    "has_switched_law",
    "first_harmonic",
    "gaussian_expectation",
    "ForceLawError",
]
