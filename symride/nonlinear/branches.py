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

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["Branch", "Branches"]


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


class Branches(Sequence):
    """The :class:`Branch` of every root at the frequencies with several, held as arrays and made into
    :class:`Branch` objects on first use (a harmonic linearization whose branches nobody reads, an
    optimiser's or a sweep's, does not pay for them).  A read-only sequence: equal to the tuple of its
    branches, its length and frequencies known without making them.

    Parameters
    ----------
    freqs_hz, U : (n,) float arrays
        Frequency and link amplitude of each root.
    stable : (n,) bool array
    transmissibility : (n, n_out) float array
        ``|H|`` of each output on each root.
    outputs : sequence of str
    """

    __slots__ = ("freqs_hz", "_U", "_stable", "_T", "_outputs", "_made")

    def __init__(self, freqs_hz, U, stable, transmissibility, outputs):
        self.freqs_hz = np.asarray(freqs_hz, dtype=float)
        self._U, self._stable, self._T = U, stable, transmissibility
        self._outputs = tuple(outputs)
        self._made: tuple | None = None

    def _all(self) -> tuple:
        if self._made is None:
            outs = self._outputs
            self._made = tuple(
                Branch(fq, u, s, dict(zip(outs, y)))  # (lists: no numpy scalar per field)
                for fq, u, s, y in zip(
                    self.freqs_hz.tolist(), self._U.tolist(), self._stable.tolist(), self._T.tolist()
                )
            )
        return self._made

    def __len__(self) -> int:
        return self.freqs_hz.size

    def __getitem__(self, i):
        return self._all()[i]

    def __iter__(self):
        return iter(self._all())

    def __eq__(self, other) -> bool:
        if isinstance(other, (Branches, tuple, list)):
            return len(self) == len(other) and all(a == b for a, b in zip(self, other))
        return NotImplemented

    __hash__ = None

    def __repr__(self) -> str:
        return f"Branches({list(self)!r})" if len(self) else "Branches([])"

    def __reduce__(self):
        return Branches, (self.freqs_hz, self._U, self._stable, self._T, self._outputs)
