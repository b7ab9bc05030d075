"""Frequency response of a linear model, vectorized over frequency.

The receptance to the inputs is ``H(w) = (K - w^2 M + i w C)^-1 (Kf + i w Cf)``,
evaluated for all frequencies at once (no Python loop per frequency): by a
modal expansion of the state matrix when it is well conditioned, else by
one batched LAPACK solve (see :func:`receptance`).  Outputs are linear maps of coordinates and inputs,
``y = a.q + b.q0``; velocities and accelerations multiply by ``(i w)^k``.
Because both the output and the input carry the same factor, an
acceleration transmissibility equals the displacement transmissibility.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from .. import plotting
from .._blas import single_thread
from .statespace import state_matrices

__all__ = [
    "ModalBasis",
    "modal_basis",
    "receptance",
    "apply_outputs",
    "scale_to",
    "FrequencyResponse",
    "QUANTITY_ORDER",
]

#: quantity -> time-derivative order
QUANTITY_ORDER = {"displacement": 0, "velocity": 1, "acceleration": 2}


def _direct(M, C, K, Cf, Kf, w) -> np.ndarray:
    Z = K[None] - (w**2)[:, None, None] * M[None] + 1j * w[:, None, None] * C[None]
    R = Kf[None] + 1j * w[:, None, None] * Cf[None]
    try:
        return np.linalg.solve(Z, R)
    except np.linalg.LinAlgError:
        cond = np.linalg.cond(Z)
        bad = w[~np.isfinite(cond) | (cond > 1e15)] / (2 * np.pi)
        raise np.linalg.LinAlgError(
            f"dynamic stiffness is singular at {', '.join(f'{f:.6g} Hz' for f in bad)} "
            "(an undamped resonance): add damping or move the frequency"
        ) from None


#: the modal path is used when the eigenvector matrix is at most this ill-conditioned
MODAL_MAX_CONDITION = 1e6
#: and when spot checks against the direct solve agree to this relative accuracy
MODAL_CHECK_RTOL = 1e-9


def _decompose(M, C, K, Cf, Kf):
    """``(eigenvalues, residues)`` of the state matrix, ``H(s) = sum_k P_k / (s - lambda_k)`` (y = q).

    None when the state matrix is (nearly) defective: the Frobenius condition
    bound ``|V| |V^-1|`` (an upper bound of the 2-norm condition number, no
    SVD needed) exceeds :data:`MODAL_MAX_CONDITION`.
    """
    A, B, _, _ = state_matrices(M, C, K, Cf, Kf)
    lam, V = np.linalg.eig(A)
    if not np.all(np.isfinite(lam)) or np.count_nonzero(lam.imag > 0) != np.count_nonzero(lam.imag < 0):
        return None  # (a real matrix has conjugate pairs; ModalBasis sums each pair as one real term)
    try:
        Vinv = np.linalg.inv(V)
    except np.linalg.LinAlgError:
        return None
    if np.linalg.norm(V) * np.linalg.norm(Vinv) > MODAL_MAX_CONDITION:
        return None
    n, m = Kf.shape
    W = Vinv @ B  # (2n, m) modal input participation
    return lam, (V[:n, :, None] * W[None, :, :]).transpose(1, 0, 2).reshape(2 * n, n * m)


def _modal(M, C, K, Cf, Kf, w):
    """``H = V diag(1/(s - lambda)) V^-1 B`` for all frequencies (unchecked :class:`ModalBasis`);
    ``(H, eigenvalues)`` or None (see :func:`_decompose`)."""
    parts = _decompose(M, C, K, Cf, Kf)
    if parts is None:
        return None
    lam, P = parts
    n, m = Kf.shape
    return ModalBasis(n, m, lam, P, (0.0, np.inf)).receptance(w), lam


#: a resolvent term ``1/|d|`` counts as bounded when ``|d|^2`` stays above this at every frequency
_FINITE_FLOOR = 1e-280
#: a residue below this fraction of the largest one of its mode counts as a structural zero (a mode its
#: input does not excite, or its output does not see): dropping it changes no response by more than that
#: fraction of the mode's largest contribution, far inside MODAL_CHECK_RTOL
STRUCTURAL_ZERO = 1e-13
#: the block product replaces the dense one when at most this fraction of the coefficients is nonzero
SPARSE_FRACTION = 0.5


def _blocks(Q: np.ndarray):
    """The nonzero pattern of the real coefficients *Q* (rows: output-input pairs, columns: resolvents):
    ``(zero_rows, blocks)`` with blocks ``(rows, columns, Q[rows][:, columns])`` of rows sharing one column
    support, or None when *Q* is too dense for that to pay.  A model that decouples (bounce and pitch from
    roll and lateral) has most of its pairs and modes apart: the 7-DOF cab and seat's 35 x 14 coefficients
    are 88 % zero."""
    scale = np.max(np.abs(Q), axis=0, initial=0.0)
    nonzero = np.abs(Q) > STRUCTURAL_ZERO * scale
    if nonzero.sum() > SPARSE_FRACTION * Q.size:
        return None
    groups: dict = {}
    for i, row in enumerate(nonzero):
        if row.any():
            groups.setdefault(row.tobytes(), []).append(i)
    out = []
    for rows in groups.values():
        cols = np.flatnonzero(nonzero[rows[0]])
        out.append((np.array(rows), cols, np.ascontiguousarray(Q[np.ix_(rows, cols)])))
    return np.flatnonzero(~nonzero.any(axis=1)), tuple(out)


@dataclass(frozen=True)
class ModalBasis:
    """A checked modal expansion of one model's receptance, to evaluate on any frequency grid.

    ``H(w) = sum_k P_k / (i w - lambda_k)`` with the residues ``P_k`` of the
    state-space eigenvalues ``lambda_k``.  Built by :func:`modal_basis`, which
    checks it against the direct solve; a :class:`~symride.NumericModel` keeps
    its basis, so its repeated frequency responses and output spectra share
    one eigendecomposition.

    The model is real, so its eigenvalues come in conjugate pairs (and real
    ones), and a pair sums to one real-coefficient term::

        P/(iw - l) + conj(P)/(iw - conj(l)) = (iw A + B) / (|l|^2 - w^2 - 2 i w Re l)

    with ``A = 2 Re P`` and ``B = -2 Re(P conj(l))``.  :meth:`response`
    evaluates the pairs' resolvents ``g = 1/d`` and ``i w g`` once per
    frequency and multiplies them by the real coefficients in one real
    matrix product, laid out so that its result is already the complex
    response: half the arithmetic of the complex product over all the
    eigenvalues.  Output rows fold into the coefficients before the product,
    so a response of chosen outputs costs no more than the coordinates'.
    Where most coefficients are structural zeros (a model that decouples),
    the receptance's product runs over the nonzero blocks only (found once,
    with the basis).
    """

    n: int
    m: int
    eigenvalues: np.ndarray  # (2n,) complex
    P: np.ndarray  # (2n, n m) complex residues
    checked: tuple  # (w_low, w_high), rad/s: the range the checks span
    #: the resolvent is finite at every frequency >= 0 (no eigenvalue on or next to the imaginary axis)
    finite: bool = field(init=False)
    _s: np.ndarray = field(init=False, repr=False)  # (K,) |l|^2 of the pairs
    _r: np.ndarray = field(init=False, repr=False)  # (K,) -2 Re l of the pairs
    _sr1: np.ndarray = field(init=False, repr=False)  # (K, 3) rows [s, r, 1]: d = s + r (i w) + (-w^2)
    _real: np.ndarray = field(init=False, repr=False)  # (R,) real eigenvalues
    _Q: np.ndarray = field(init=False, repr=False)  # (n, m, 2K + R) real coefficients [A, B, P_real]
    _Q_blocks: tuple | None = field(init=False, repr=False)  # _blocks of _Q, or None (dense)

    def __post_init__(self):
        lam = np.asarray(self.eigenvalues)
        upper, real = lam.imag > 0, lam.imag == 0
        lu, Pu = lam[upper], self.P[upper]
        Q = np.concatenate([2 * Pu.real, -2 * (Pu * np.conj(lu)[:, None]).real, self.P[real].real]).T
        set_ = object.__setattr__
        set_(self, "_s", (lu * np.conj(lu)).real.copy())
        set_(self, "_r", -2 * lu.real)
        set_(self, "_real", lam[real].real.copy())
        set_(self, "_sr1", np.stack([self._s, self._r, np.ones_like(self._s)], axis=1))
        set_(self, "_Q", np.ascontiguousarray(Q).reshape(self.n, self.m, -1))
        set_(self, "_Q_blocks", _blocks(self._Q.reshape(self.n * self.m, -1)))
        # min over w of |d|^2 = (s - w^2)^2 + r^2 w^2: 4 Re^2 Im^2 when s >= 2 Re^2, else s^2
        re, im = lu.real, lu.imag
        bound = np.where(self._s >= 2 * re**2, 4 * re**2 * im**2, self._s**2)
        set_(
            self,
            "finite",
            bool(np.all(bound > _FINITE_FLOOR) and np.all(self._real**2 > _FINITE_FLOOR) and np.all(np.isfinite(Q))),
        )

    def _resolvents(self, w: np.ndarray) -> np.ndarray:
        """``(2K + R, n_freq)`` complex: ``i w g``, ``g`` of the pairs, ``1/(i w - l)`` of the real eigenvalues.

        The pairs' denominators ``d = s - w^2 + i r w`` come from one small real
        matrix product ``[s, r, 1] @ [1, i w, -w^2]`` (written straight into
        the complex layout; element-wise numpy writing real and imaginary parts
        separately took twice as long), then one complex reciprocal and one
        product by ``i w``.  (A compiled loop does this in 26 us instead of
        68 us at 7 pairs and 2000 frequencies, but importing numba would add
        half a second to every linear command.)
        """
        K, nf = self._s.size, w.size
        X = np.empty((2 * K + self._real.size, nf), dtype=complex)
        powers = np.zeros((3, nf), dtype=complex)  # 1, i w, -w^2
        powers[0] = 1.0
        powers[1].imag = w
        powers[2] = -w * w
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            if K:
                g = X[K : 2 * K]
                np.matmul(self._sr1, powers.view(float), out=g.view(float))
                np.reciprocal(g, out=g)
                np.multiply(g, powers[1], out=X[:K])
            if self._real.size:
                np.reciprocal(powers[1][None, :] - self._real[:, None], out=X[2 * K :])
        return X

    def response(self, w: np.ndarray, rows_q=None, rows_q0=None) -> np.ndarray:
        """``(n_freq, n_out, m)`` complex outputs ``y = a.q + b.q0`` per unit input at *w* (rad/s).

        Without *rows_q* the outputs are the coordinates (the receptance).
        *rows_q* ``(n_out, n)`` and *rows_q0* ``(n_out, m)`` are the output
        rows of :func:`apply_outputs`.  The array is a view whose frequency
        axis is the slowest in memory order: each transfer function
        ``[:, i, j]`` is contiguous.
        """
        w = np.asarray(w, dtype=float).reshape(-1)
        if rows_q is None:
            Q, blocks = self._Q, self._Q_blocks
        else:
            rows_q = np.atleast_2d(np.asarray(rows_q, dtype=float))
            Q = rows_q @ self._Q.reshape(self.n, -1)  # (tensordot costs 10 us more per call)
            blocks = None  # finding the blocks of chosen outputs (~80 us) costs what it would save
        n_out = Q.shape[0]
        X = self._resolvents(w).view(float)  # (2K + R, 2 n_freq), re/im interleaved
        with single_thread():
            if blocks is None:
                Y = Q.reshape(n_out * self.m, -1) @ X  # rows: (output, input); re/im interleaved
            else:  # the structural zeros skipped
                zero_rows, parts = blocks
                Y = np.empty((n_out * self.m, X.shape[1]))
                Y[zero_rows] = 0.0
                for rows, cols, Qb in parts:
                    Y[rows] = Qb @ X[cols]
        Y = Y.view(complex).reshape(n_out, self.m, w.size)
        if rows_q0 is not None:
            q0 = np.atleast_2d(np.asarray(rows_q0, dtype=float))
            if np.any(q0):
                Y.real[...] += q0[:, :, None]
        return Y.transpose(2, 0, 1)

    def receptance(self, w: np.ndarray) -> np.ndarray:
        """``(n_freq, n, m)`` complex receptance at angular frequencies *w* (rad/s) (see :meth:`response`)."""
        return self.response(w)

    def covering(self, w: np.ndarray, M, C, K, Cf, Kf) -> ModalBasis | None:
        """This expansion where it holds at every frequency of *w* (rad/s), else None (use the direct solve).

        Beyond the checked range it is checked again at the new ends (against
        the direct solve of *M*, *C*, *K*, *Cf*, *Kf*, the matrices it was
        built from) and returned as a copy that remembers the wider range, so
        a caller that keeps the copy does not check those ends again.  None
        also when a resolvent is unbounded (a mode without damping).
        """
        if not self.finite:
            return None
        lo, hi = self.checked
        outside = [x for x in (float(np.min(w)), float(np.max(w))) if x < lo or x > hi]
        if not outside:
            return self
        if not self.agrees(M, C, K, Cf, Kf, outside):
            return None
        return replace(self, checked=(min(lo, *outside), max(hi, *outside)))

    def agrees(self, M, C, K, Cf, Kf, w) -> bool:
        """The expansion equals the direct solve at *w* to :data:`MODAL_CHECK_RTOL` (False if that is singular)."""
        try:
            check = _direct(M, C, K, Cf, Kf, np.asarray(w, dtype=float))
        except np.linalg.LinAlgError:
            return False
        H = self.receptance(w)
        ref = np.maximum(np.abs(check).max(axis=(1, 2), keepdims=True), 1e-300)
        return bool(np.all(np.isfinite(H)) and np.max(np.abs(H - check) / ref) <= MODAL_CHECK_RTOL)


def modal_basis(M, C, K, Cf, Kf) -> ModalBasis | None:
    """The modal expansion of the receptance, checked against the direct solve; None where it is not exact.

    None when the state matrix is (nearly) defective (the Frobenius bound of the
    eigenvector condition number exceeds :data:`MODAL_MAX_CONDITION`), or the
    expansion differs from the direct solve by more than :data:`MODAL_CHECK_RTOL`
    at the check frequencies: a decade below the lowest natural frequency, just
    off the lowest and the highest, between neighbouring ones, and a decade above.
    """
    M, C, K, Cf, Kf = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (M, C, K, Cf, Kf))
    with single_thread():
        parts = _decompose(M, C, K, Cf, Kf)
    if parts is None:
        return None
    lam, P = parts
    n, m = Kf.shape
    wn = np.unique(np.abs(lam[(np.abs(lam) > 0) & (lam.imag >= 0)]))  # one per pair: never a pair's own
    # midpoint, which is its resonance when it is undamped
    if wn.size == 0:
        wn = np.array([1.0])
    wc = np.unique(
        np.concatenate([[wn[0] / 10, 1.01 * wn[0], 0.99 * wn[-1], 10 * wn[-1]], np.sqrt(wn[:-1] * wn[1:])[:8]])
    )
    basis = ModalBasis(n, m, lam, P, (float(wc[0]), float(wc[-1])))
    return basis if basis.agrees(M, C, K, Cf, Kf, wc) else None


def receptance(M, C, K, Cf, Kf, freqs_hz, *, method: str = "auto") -> np.ndarray:
    """Coordinate displacement per unit input displacement, shape ``(n_freq, n, m)``.

    Parameters
    ----------
    M, C, K : (n, n) arrays
    Cf, Kf : (n, m) arrays
    freqs_hz : (n_freq,) array, Hz
    method : {"auto", "modal", "direct"}
        ``"direct"`` solves ``(K - w^2 M + i w C) H = Kf + i w Cf`` for all
        frequencies in one batched LAPACK call.  ``"modal"`` diagonalizes
        the state matrix once and evaluates every frequency with one real
        matrix product (:class:`ModalBasis`; an order of magnitude faster); it is used by
        ``"auto"`` when the eigenvectors are well conditioned and spot checks
        against the direct solve (at the largest response and at the
        frequency ends) agree to :data:`MODAL_CHECK_RTOL`, and the direct
        solve otherwise.

    Raises
    ------
    numpy.linalg.LinAlgError
        When the dynamic stiffness is singular at a frequency (an undamped
        resonance hit exactly); the message names the frequency.

    Examples
    --------
    SDOF base excitation, ``|T| = sqrt((k^2 + (c w)^2) / ((k - m w^2)^2 + (c w)^2))``:

    >>> H = receptance([[1.0]], [[0.4]], [[4.0]], [[0.4]], [[4.0]], [0.0, 1 / np.pi])
    >>> np.round(np.abs(H[:, 0, 0]), 6).tolist()
    [1.0, 5.09902]
    """
    if method not in ("auto", "modal", "direct"):
        raise ValueError(f"method must be 'auto', 'modal' or 'direct', got {method!r}")
    M, C, K, Cf, Kf = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (M, C, K, Cf, Kf))
    w = 2 * np.pi * np.asarray(freqs_hz, dtype=float).reshape(-1)
    with single_thread():
        return _receptance(M, C, K, Cf, Kf, w, method)


def _receptance(M, C, K, Cf, Kf, w, method):
    if method == "direct" or w.size < 8:
        return _direct(M, C, K, Cf, Kf, w)
    out = _modal(M, C, K, Cf, Kf, w)
    H = None if out is None else out[0]
    if H is None:
        if method == "modal":
            raise np.linalg.LinAlgError("the state matrix is (nearly) defective: use method='direct'")
        return _direct(M, C, K, Cf, Kf, w)
    if method == "auto":
        # spot checks: both ends of the grid (the quasi-static end is where modal
        # terms cancel most) and the frequencies nearest the lowest and highest mode
        wn = np.abs(out[1])
        idx = np.unique(
            [
                int(np.argmin(w)),
                int(np.argmax(w)),
                int(np.abs(w - wn.min()).argmin()),
                int(np.abs(w - wn.max()).argmin()),
            ]
        )
        check = _direct(M, C, K, Cf, Kf, w[idx])
        scale = np.maximum(np.abs(check).max(axis=(1, 2), keepdims=True), 1e-300)
        if not np.all(np.isfinite(H[idx])) or np.max(np.abs(H[idx] - check) / scale) > MODAL_CHECK_RTOL:
            return _direct(M, C, K, Cf, Kf, w)
    return H


def apply_outputs(H, rows_q, rows_q0) -> np.ndarray:
    """Outputs ``y = a.q + b.q0`` from the receptance *H*: shape ``(n_freq, n_out, m)``.

    Each output per unit input, both displacements (or, equally, both
    velocities or both accelerations).
    """
    rows_q = np.atleast_2d(np.asarray(rows_q, dtype=float))
    rows_q0 = np.atleast_2d(np.asarray(rows_q0, dtype=float))
    return np.matmul(rows_q[None], H) + rows_q0[None]


def scale_to(Y, freqs_hz, out_quantity: str, in_quantity: str) -> np.ndarray:
    """Rescale a displacement-per-displacement response to *out_quantity* per *in_quantity*."""
    k = QUANTITY_ORDER[out_quantity] - QUANTITY_ORDER[in_quantity]
    if k == 0:
        return Y
    s = 2j * np.pi * np.asarray(freqs_hz, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return Y * (s**k)[:, None, None]


@dataclass(frozen=True)
class FrequencyResponse:
    """Complex frequency response of named outputs to named inputs.

    Attributes
    ----------
    freqs_hz : (n_freq,) array
    H : (n_freq, n_out, n_in) complex array
        Output per unit input, both of the same kind (displacement per
        displacement = acceleration per acceleration).
    outputs, inputs : lists of names
    model : str
    output_units, input_units : lists of str, optional
        ``"m"`` or ``"rad"`` per output and input (empty when unknown); they
        give the unit of each ratio (:meth:`ratio_unit`).
    source : NumericModel or None
        The model the response is of (:meth:`NumericModel.response` sets it):
        with it, :meth:`maximum` and :meth:`peak` are the maxima of the
        continuous curves, evaluated off the grid; without it, grid samples.
    """

    freqs_hz: np.ndarray
    H: np.ndarray
    outputs: list
    inputs: list
    model: str = ""
    output_units: list = field(default_factory=list)
    input_units: list = field(default_factory=list)
    source: object = field(default=None, repr=False, compare=False)

    def ratio_unit(self, output: str, input: str) -> str:
        """Unit of ``|output / input|``: ``"1"`` for like quantities, else e.g. ``"m/rad"``.

        Examples
        --------
        >>> r = FrequencyResponse(np.ones(1), np.ones((1, 2, 1)), ["z1", "y1"], ["phi0"], "", ["m", "rad"], ["rad"])
        >>> r.ratio_unit("z1", "phi0"), r.ratio_unit("y1", "phi0")
        ('m/rad', '1')
        """
        if not self.output_units or not self.input_units:
            return "1"
        out = self.output_units[self._index(self.outputs, output, "output")]
        inp = self.input_units[self._index(self.inputs, input, "input")]
        return "1" if out == inp else f"{out}/{inp}"

    def __getitem__(self, key: tuple[str, str]) -> np.ndarray:
        """``response[output, input]``: the complex response of one pair."""
        out, inp = key
        return self.H[:, self._index(self.outputs, out, "output"), self._index(self.inputs, inp, "input")]

    @staticmethod
    def _index(names, name, what):
        if name not in names:
            raise KeyError(f"no {what} {name!r} (valid: {', '.join(names)})")
        return names.index(name)

    def transmissibility(self, output: str, input: str) -> np.ndarray:
        """``|H|`` of one pair (acceleration transmissibility)."""
        return np.abs(self[output, input])

    def phase_deg(self, output: str, input: str) -> np.ndarray:
        """Phase of one pair in degrees, unwrapped."""
        return np.degrees(np.unwrap(np.angle(self[output, input])))

    def maximum(self, output: str, input: str, band: tuple[float, float] | None = None):
        """The largest ``|H|`` of one pair over *band* (Hz; default: the grid's range) as a
        :class:`~symride.analysis.peaks.BandMaximum`.

        With a :attr:`source` model it is the maximum of the continuous curve
        (:func:`~symride.analysis.peaks.band_maximum`: the grid's samples as seeds, refined around
        their maxima and around every damped natural frequency of the model by Brent's method on
        the exact response), with the near-undamped mode it sits on, if any (``unbounded``,
        ``warning``); it does not depend on the grid.  Without one, the grid's largest sample
        (``value == sampled``).  On a mode without damping (one the pair responds to) the value is
        infinite, at that mode's frequency.

        Examples
        --------
        The bounce seat's linear links (damping ratio 0.021 at 1.15 Hz): the largest sample of ``|z1/z0|``
        is 9.26 on 50 log-spaced points over 0.1-20 Hz and 23.21 on 400; the curve's maximum is one number:

        >>> import symride
        >>> num = symride.load("seat_bounce").numeric("optimal")
        >>> coarse, fine = (num.response(np.geomspace(0.1, 20, n), ["z1"]).maximum("z1", "z0") for n in (50, 400))
        >>> round(coarse.value, 6) == round(fine.value, 6), round(coarse.value, 4), coarse.sampled < coarse.value
        (True, 23.7562, True)
        """
        from . import peaks as _peaks  # scipy.optimize: when a peak is asked for, not at start-up

        t = self.transmissibility(output, input)
        f = np.asarray(self.freqs_hz, dtype=float)
        lo, hi = (float(f.min()), float(f.max())) if band is None else (float(band[0]), float(band[1]))
        positive = f > 0
        if self.source is None or not np.any(positive) or not hi > max(lo, 0.0):
            sel = (f >= lo) & (f <= hi)
            i = int(np.argmax(np.where(sel, t, -np.inf)))
            return _peaks.BandMaximum(float(t[i]), float(f[i]), float(t[i]), 0, (lo, hi))
        num, j = self.source, self._index(self.inputs, input, "input")
        start = max(lo, float(f[positive].min()))

        peak = num.response_maximum(
            lambda g: np.abs(num.frequency_response(g, [output])[:, 0, j]),
            (start, hi),
            grid=f[positive],
            values=t[positive],
        )
        at_zero = (f == 0) & (lo <= 0)
        if np.any(at_zero) and float(np.max(t[at_zero])) > peak.value:  # the static response is the largest
            return replace(peak, value=float(np.max(t[at_zero])), frequency=0.0, dominant_mode=None)
        return peak

    def peak(self, output: str, input: str) -> tuple[float, float]:
        """``(frequency_hz, |H|)`` of the largest transmissibility of one pair over the grid's range: the
        continuous curve's maximum with a :attr:`source` model (:meth:`maximum`), else the grid's largest
        sample."""
        m = self.maximum(output, input)
        return float(m.frequency), float(m.value)

    def plot(self, pairs: Sequence[tuple[str, str]] | None = None, ax=None):
        """Transmissibility of (output, input) pairs against frequency; returns the figure."""
        pairs = pairs or [(o, i) for i in self.inputs for o in self.outputs]
        return plotting.plot_transmissibility(self, pairs, ax=ax)
