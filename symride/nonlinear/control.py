"""Control laws of the semi-active on-off damper (thesis ch. 7), a name -> law table.

A law decides, from the sprung side's absolute velocity ``v_abs`` (for
``seat_onoff`` ``z1'``), the relative velocity ``v_rel`` (``z1' - z0'``) and the
relative displacement ``d`` (``z1 - z0``), the damper coefficient as a
fraction of ``c_on``: 1 on, 0 off (the kernel applies ``off_fraction`` then).
Laws are numba-jitted functions, so the compiled integrators call them
directly.

* ``passive``: always on.
* ``skyhook`` (eq. 7.5): on when ``v_abs v_rel > 0``, with the force on the
  absolute velocity, ``c_on |v_abs| v_abs`` (eq. 7.5's ideal viscous skyhook
  ``C z1'`` in the orifice form of the on-off damper); off otherwise.
* ``scheme1`` (eq. 7.10): on when ``v_abs v_rel >= 0``.
* ``scheme2`` (eq. 7.11): on when ``v_rel d <= 0``.

Add a law with :func:`register_control_law` and a jitted function of the
same signature.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba

from .._jit import njit
from ..errors import SymrideError

__all__ = ["ControlLaw", "CONTROL_LAWS", "register_control_law", "control_law", "ControlLawError"]


class ControlLawError(SymrideError, ValueError):
    """Unknown control law or a law that is not a jitted function."""


@njit()
def _passive(v_abs, v_rel, d):  # pragma: no cover - compiled
    return 1.0


@njit()
def _skyhook(v_abs, v_rel, d):  # pragma: no cover - compiled
    return -1.0 if v_abs * v_rel > 0.0 else 0.0


@njit()
def _scheme1(v_abs, v_rel, d):  # pragma: no cover - compiled
    return 1.0 if v_abs * v_rel >= 0.0 else 0.0


@njit()
def _scheme2(v_abs, v_rel, d):  # pragma: no cover - compiled
    return 1.0 if v_rel * d <= 0.0 else 0.0


@dataclass(frozen=True)
class ControlLaw:
    """A named control law: ``function(v_abs, v_rel, d) -> fraction`` (numba-jitted).

    A fraction of 1 means on, 0 off, -1 the skyhook force on ``v_abs``.
    Built-in laws also carry a ``code`` the compiled kernels switch on, which
    keeps them cached on disk; a user's law is passed to the kernels as its
    jitted function (compiled once per process).
    """

    name: str
    function: object
    description: str = ""
    code: int | None = None

    def is_on(self, v_abs: float, v_rel: float, d: float) -> bool:
        """Whether the damper is on (skyhook's -1 counts as on)."""
        return self.function(v_abs, v_rel, d) != 0.0

    @property
    def kernel_argument(self):
        """What the compiled kernels receive: the built-in code or the jitted function."""
        return self.code if self.code is not None else self.function


CONTROL_LAWS: dict[str, ControlLaw] = {}


def register_control_law(name: str, function, description: str = "", *, _code: int | None = None) -> ControlLaw:
    """Add a law to :data:`CONTROL_LAWS` (replacing one of that name).

    Parameters
    ----------
    name : str
        The law's name, by which a simulation's *control* chooses it (:func:`control_law`).
    function : numba-jitted function
        ``function(v_abs, v_rel, d) -> fraction`` compiled with ``numba.njit``: of the sprung side's
        absolute velocity, the relative velocity and the relative displacement (SI; see the module notes),
        a fraction of ``c_on`` (1 on, 0 off, -1 the skyhook force on ``v_abs``).
    description : str
        What the law does, kept as the law's ``description`` (default empty).

    Returns
    -------
    ControlLaw
        The registered law.

    Raises
    ------
    ControlLawError
        *function* is not a numba-jitted function.
    """
    if not isinstance(function, numba.core.registry.CPUDispatcher):
        raise ControlLawError(f"control law {name!r} must be a numba.njit function of (v_abs, v_rel, d)")
    law = ControlLaw(name, function, description, _code)
    CONTROL_LAWS[name] = law
    return law


register_control_law("passive", _passive, "always on", _code=0)
register_control_law("skyhook", _skyhook, "eq. 7.5: on when z1'(z1' - z0') > 0, force on z1'", _code=1)
register_control_law("scheme1", _scheme1, "eq. 7.10: on when z1'(z1' - z0') >= 0", _code=2)
register_control_law("scheme2", _scheme2, "eq. 7.11: on when (z1' - z0')(z1 - z0) <= 0", _code=3)


def control_law(name: str) -> ControlLaw:
    """The law called *name*; unknown names list the valid ones."""
    if name not in CONTROL_LAWS:
        raise ControlLawError(f"unknown control law {name!r} (valid: {', '.join(CONTROL_LAWS)})")
    return CONTROL_LAWS[name]
