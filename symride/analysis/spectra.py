"""Output power spectral densities of a linear model under multi-input excitation.

For input spectra ``S_in(f)`` (a full cross-spectral matrix per frequency,
Hermitian, one-sided, per Hz) the output spectra are

    S_out(f) = H(f) S_in(f) H(f)^H

with ``H`` the response of the outputs to the inputs.  The product runs in
a compiled kernel over all frequencies (:mod:`symride.analysis.kernels`).  Mean squares come from the trapezoidal rule
over the frequency grid.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import plotting
from .._lazy import LazyModule

# the compiled kernel module imports numba: loaded on the first spectrum, not at start-up
_kernels = LazyModule("symride.analysis.kernels")

__all__ = ["output_auto_psd", "output_psd", "PSDResponse", "as_cross_spectra"]


def as_cross_spectra(S_in, n_freq: int, n_in: int) -> np.ndarray:
    """Input spectra as a ``(n_freq, n_in, n_in)`` array.

    Accepts a full array of that shape, or ``(n_freq, n_in)`` auto-spectra
    of uncorrelated inputs (placed on the diagonal).

    Raises
    ------
    ValueError
        Wrong shape, non-finite values, negative auto-spectra or a matrix
        that is not Hermitian.
    """
    S = np.asarray(S_in)
    if S.shape == (n_freq, n_in):
        if not np.all(np.isfinite(S)):
            raise ValueError("input spectra contain NaN or inf")
        if np.any(np.real(S) < 0):
            raise ValueError("input auto-spectra must be >= 0")
        full = np.zeros((n_freq, n_in, n_in), dtype=complex)
        idx = np.arange(n_in)
        full[:, idx, idx] = S
        return full
    if S.shape != (n_freq, n_in, n_in):
        raise ValueError(f"input spectra must have shape ({n_freq}, {n_in}, {n_in}) or ({n_freq}, {n_in}), "
                         f"got {S.shape}")
    if not np.all(np.isfinite(S)):
        raise ValueError("input spectra contain NaN or inf")
    scale = max(float(np.abs(S).max()), 1e-300)
    if float(np.abs(S - np.conj(np.swapaxes(S, 1, 2))).max()) > 1e-9 * scale:
        raise ValueError("the input cross-spectral matrix must be Hermitian at every frequency")
    if np.any(np.real(np.diagonal(S, axis1=1, axis2=2)) < 0):
        raise ValueError("input auto-spectra (diagonal) must be >= 0")
    return S.astype(complex, copy=False)


def output_psd(H: np.ndarray, S_in: np.ndarray) -> np.ndarray:
    """``H S_in H^H`` per frequency: ``(n_freq, n_out, n_out)`` complex (compiled kernel).

    *S_in* must be Hermitian at every frequency (:func:`as_cross_spectra` checks it).

    Examples
    --------
    A unit gain on two uncorrelated inputs of PSD 1 and 4 sums their power:

    >>> H = np.ones((1, 1, 2)); S = np.diag([1.0, 4.0])[None]
    >>> output_psd(H, S).real.tolist()
    [[[5.0]]]
    """
    return _kernels.hermitian_sandwich(H, S_in)


def output_auto_psd(H: np.ndarray, S_in: np.ndarray) -> np.ndarray:
    """The auto-spectra of :func:`output_psd` alone: ``(n_freq, n_out)`` real (compiled kernel).

    Examples
    --------
    >>> H = np.ones((1, 1, 2)); S = np.diag([1.0, 4.0])[None]
    >>> output_auto_psd(H, S).tolist()
    [[5.0]]
    """
    return _kernels.sandwich_diagonal(H, S_in)


@dataclass(frozen=True)
class PSDResponse:
    """Output spectra of a model under an input spectrum.

    Attributes
    ----------
    freqs_hz : (n_freq,) array
    S : (n_freq, n_out, n_out) complex array, or None
        Auto-spectra on the diagonal, cross-spectra off it; None when only
        the auto-spectra were computed (``output_psd(..., cross=False)``).
    outputs : list of str
    quantity : str
        ``"acceleration"``, ``"velocity"`` or ``"displacement"``.
    units : list of str
        PSD unit per output.
    model : str
    auto : (n_freq, n_out) real array
        The auto-spectra (the diagonal of S); filled from S when not given.
    """

    freqs_hz: np.ndarray
    S: np.ndarray | None
    outputs: list
    quantity: str
    units: list
    model: str = ""
    auto: np.ndarray | None = None

    def __post_init__(self):
        if self.auto is None:
            if self.S is None:
                raise ValueError("PSDResponse needs the cross-spectral matrix S or the auto-spectra")
            object.__setattr__(self, "auto", np.ascontiguousarray(np.diagonal(self.S, axis1=1, axis2=2).real))

    def psd(self, output: str) -> np.ndarray:
        """Auto-spectrum (real) of one output."""
        if output not in self.outputs:
            raise KeyError(f"no output {output!r} (valid: {', '.join(self.outputs)})")
        return self.auto[:, self.outputs.index(output)]

    def cross(self, a: str, b: str) -> np.ndarray:
        """Cross-spectrum of outputs *a* and *b* (complex).

        Raises
        ------
        ValueError
            Only the auto-spectra were computed.
        """
        if self.S is None:
            raise ValueError("only the auto-spectra were computed: call output_psd(..., cross=True)")
        for o in (a, b):
            if o not in self.outputs:
                raise KeyError(f"no output {o!r} (valid: {', '.join(self.outputs)})")
        return self.S[:, self.outputs.index(a), self.outputs.index(b)]

    def mean_square(self, output: str) -> float:
        """Integral of the auto-spectrum over the frequency grid (trapezoidal)."""
        return float(np.trapezoid(self.psd(output), self.freqs_hz))

    def rms(self, output: str) -> float:
        """Root mean square of one output over the frequency grid."""
        return float(np.sqrt(self.mean_square(output)))

    def plot(self, outputs: Sequence[str] | None = None, ax=None):
        """Log-log auto-spectra of the outputs; returns the figure."""
        return plotting.plot_psd(self, list(outputs or self.outputs), ax=ax)
