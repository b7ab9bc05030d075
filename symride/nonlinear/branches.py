"""Every root of an amplitude equation: the branches of a multi-valued (jump) response.

Near a resonance softened by friction (or hardened by stops) the
equivalent-linear amplitude equation ``rho(U) = Phi(U) / U = 1`` can have
three roots at one frequency: the jump phenomenon of the thesis' Figs.
4.7-4.10.  :func:`~symride.nonlinear.eqlin.harmonic_linearization` finds all
of them for a model with one nonlinear link: a compiled kernel samples
``log rho`` on a logarithmic grid of amplitudes around the solved one
(1/20 to 20 times it, 25 points a decade) at every frequency, and refines each sign change by
bisection in ``log U``; each root becomes a :class:`Branch`.

Stability is judged as the averaging (slowly varying amplitude) argument
does: a root where ``rho`` falls through 1 as ``U`` grows (``Phi'(U) < 1``)
attracts nearby amplitudes and is stable; a root where it rises through 1
repels them and is unstable (the middle root of a jump).  Time integration
confirms it: a sweep up in frequency follows the upper branch, a sweep down
the lower one (``Simulator.sweep``).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Branch"]


@dataclass(frozen=True)
class Branch:
    """One root of the amplitude equation at one frequency.

    Attributes
    ----------
    freq_hz : float
    U : float
        Deflection amplitude of the nonlinear link on this branch.
    stable : bool
        Whether the branch attracts nearby amplitudes (see the module notes).
    transmissibility : dict of output -> float
        ``|H|`` of each output of the linearized model on this branch.
    """

    freq_hz: float
    U: float
    stable: bool
    transmissibility: dict
