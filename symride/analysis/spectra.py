"""Output power spectral densities of a linear model under multi-input excitation.

For input spectra ``S_in(f)`` (a full cross-spectral matrix per frequency,
Hermitian, one-sided, per Hz) the output spectra are

    S_out(f) = H(f) S_in(f) H(f)^H

with ``H`` the response of the outputs to the inputs.  The product runs in
a compiled kernel over all frequencies (:mod:`symride.analysis.kernels`).

Mean squares of a model's output spectra (:meth:`PSDResponse.integral`) do
not depend on the grid they were asked on: the response is evaluated again
where the adaptive quadrature of :mod:`symride.analysis.quadrature` needs it
(clustered at every resonance), on the input spectra interpolated between
the grid's points (auto-spectra log-log, coherencies linear in log f, as
:meth:`~symride.excitation.spectrum.PSD.at` does), so a lightly damped peak
between two grid points is integrated, not missed.  Only the input is read
from the grid: a white input gives the same mean square on 50 points as on
50 000.  A :class:`PSDResponse` built from arrays alone integrates its
samples by the trapezoidal rule, with a Richardson error estimate.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import plotting
from ..excitation.spectrum import interpolate_auto, interpolate_coherency
from . import quadrature
from .frequency import scale_to

__all__ = [
    "output_auto_psd",
    "output_psd",
    "PSDResponse",
    "ModelSpectra",
    "as_cross_spectra",
    "interpolate_cross_spectra",
]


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
        raise ValueError(
            f"input spectra must have shape ({n_freq}, {n_in}, {n_in}) or ({n_freq}, {n_in}), got {S.shape}"
        )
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
    from . import kernels as _kernels  # numba: on the first spectrum, not at start-up

    return _kernels.hermitian_sandwich(H, S_in)


def output_auto_psd(H: np.ndarray, S_in: np.ndarray) -> np.ndarray:
    """The auto-spectra of :func:`output_psd` alone: ``(n_freq, n_out)`` real (compiled kernel).

    Examples
    --------
    >>> H = np.ones((1, 1, 2)); S = np.diag([1.0, 4.0])[None]
    >>> output_auto_psd(H, S).tolist()
    [[5.0]]
    """
    from . import kernels as _kernels

    return _kernels.sandwich_diagonal(H, S_in)


def interpolate_cross_spectra(f: np.ndarray, S: np.ndarray, g) -> np.ndarray:
    """Cross-spectral matrices *S* ``(n, m, m)`` tabulated on *f* at frequencies *g* ``-> (len(g), m, m)``.

    Auto-spectra log-log (:func:`~symride.excitation.spectrum.interpolate_auto`), cross-spectra as their
    coherency linear in log f times the interpolated autos, so coherence stays at most 1; held outside *f*.
    """
    f = np.asarray(f, dtype=float)
    g = np.asarray(g, dtype=float)
    m = S.shape[1]
    d = np.real(np.diagonal(S, axis1=1, axis2=2))
    auto = np.stack([interpolate_auto(f, d[:, i], g) for i in range(m)], axis=1) if m else np.zeros((g.size, 0))
    out = np.zeros((g.size, m, m), dtype=complex)
    idx = np.arange(m)
    out[:, idx, idx] = auto
    for i in range(m):
        for j in range(i + 1, m):
            if not np.any(S[:, i, j]):
                continue
            den = np.sqrt(d[:, i] * d[:, j])
            with np.errstate(divide="ignore", invalid="ignore"):
                coh = np.where(den > 0, S[:, i, j] / np.where(den > 0, den, 1.0), 0.0)
            v = interpolate_coherency(f, coh, g) * np.sqrt(auto[:, i] * auto[:, j])
            out[:, i, j], out[:, j, i] = v, np.conj(v)
    return out


#: a tabulated input's point counts as a breakpoint of its interpolant when a log-log slope changes by more than this
KINK_SLOPE = 0.05
#: the most grid points taken as breakpoints (the largest kinks first): the quadrature refines the rest itself
MAX_BREAKPOINTS = 4000


def _kinks(f: np.ndarray, S: np.ndarray) -> np.ndarray:
    """The grid points where the log-log interpolant of an input auto-spectrum turns (see :data:`KINK_SLOPE`)."""
    if f.size < 3:
        return f.copy()
    d = np.real(np.diagonal(S, axis1=1, axis2=2))
    with np.errstate(divide="ignore", invalid="ignore"):
        lf = np.log(np.maximum(f, 1e-300))
        slopes = np.diff(np.log(np.maximum(d, 1e-300)), axis=0) / np.diff(lf)[:, None]
    turn = np.nan_to_num(np.abs(np.diff(slopes, axis=0)), nan=np.inf, posinf=np.inf).max(axis=1, initial=0.0)
    inner = f[1:-1]
    pick = np.flatnonzero(turn > KINK_SLOPE)
    if pick.size > MAX_BREAKPOINTS:
        pick = pick[np.argsort(turn[pick])[::-1][:MAX_BREAKPOINTS]]
    return np.sort(inner[pick])


class ModelSpectra:
    """A model's output auto-spectra at any frequency, for integrals (the source of a :class:`PSDResponse`).

    Parameters
    ----------
    num : NumericModel
    freqs_hz, S_in : the input spectra tabulated, ``(n,)`` and ``(n, m, m)``
    outputs, quantity, input_quantity : as :meth:`NumericModel.output_psd`
    """

    def __init__(self, num, freqs_hz, S_in, outputs, quantity, input_quantity):
        self.num, self.f, self.S_in = num, np.asarray(freqs_hz, dtype=float), S_in
        self.outputs, self.quantity, self.input_quantity = list(outputs), quantity, input_quantity

    def auto_at(self, g: np.ndarray) -> np.ndarray:
        """``(len(g), n_out)`` auto-spectra at *g* (Hz, strictly increasing)."""
        S = interpolate_cross_spectra(self.f, self.S_in, g)
        H = scale_to(self.num.frequency_response(g, self.outputs), g, self.quantity, self.input_quantity)
        return output_auto_psd(H, S)

    def edges(self, lo: float, hi: float) -> np.ndarray:
        """Initial panel edges on ``[lo, hi]``: the model's resonances, the input's kinks."""
        return quadrature.resonance_edges(lo, hi, self.num.modes(), _kinks(self.f, self.S_in))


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
    source : ModelSpectra or None
        Where the spectra come from, to integrate them off the grid
        (:meth:`integral`); None for spectra given as arrays only.
    """

    freqs_hz: np.ndarray
    S: np.ndarray | None
    outputs: list
    quantity: str
    units: list
    model: str = ""
    auto: np.ndarray | None = None
    source: ModelSpectra | None = None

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

    def integral(self, output: str, f_min: float | None = None, f_max: float | None = None) -> tuple[float, float]:
        """``(mean square, estimated absolute error)`` of one output over the grid's range (or ``[f_min, f_max]``
        within it).

        With a :attr:`source` (spectra of a model) the integral is the adaptive quadrature of
        :mod:`symride.analysis.quadrature` on the model's response (grid-independent, see the module notes);
        the error is its estimate.  Without one, the trapezoidal rule on the samples, the error estimated as
        ``|T(h) - T(2h)| / 3`` (Richardson).
        """
        col = self.outputs.index(output) if output in self.outputs else self.psd(output)  # psd() names the valid
        f = self.freqs_hz
        lo = float(f[0]) if f_min is None else max(float(f_min), float(f[0]))
        hi = float(f[-1]) if f_max is None else min(float(f_max), float(f[-1]))
        if not hi > lo:
            return 0.0, 0.0
        if self.source is not None:
            start = lo if lo > 0 else min(float(f[f > 0][0]) if np.any(f > 0) else hi, hi) / 1e3
            edges = self.source.edges(start, hi)
            if lo == 0:
                edges = np.concatenate([[0.0], edges])
            q = quadrature.integrate(lambda g: self.source.auto_at(g)[:, col], edges)
            v, e = q.over()
            return float(v[0]), float(e[0])
        s = self.psd(output)
        sel = (f >= lo) & (f <= hi)
        fine = float(np.trapezoid(s[sel], f[sel]))
        fs, ss = f[sel], s[sel]
        coarse = float(np.trapezoid(ss[::2], fs[::2])) if fs.size % 2 == 1 and fs.size >= 3 else math.nan
        return fine, abs(fine - coarse) / 3 if math.isfinite(coarse) else math.nan

    def mean_square(self, output: str) -> float:
        """Integral of the auto-spectrum over the grid's range (see :meth:`integral`)."""
        return self.integral(output)[0]

    def rms(self, output: str) -> float:
        """Root mean square of one output over the grid's range (see :meth:`integral`)."""
        return float(np.sqrt(max(self.mean_square(output), 0.0)))

    def plot(self, outputs: Sequence[str] | None = None, ax=None):
        """Log-log auto-spectra of the outputs; returns the figure."""
        return plotting.plot_psd(self, list(outputs or self.outputs), ax=ax)
