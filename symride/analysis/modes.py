"""Modes of a linear model: frequencies, damping ratios, shapes.

Eigenvalues of the state matrix come as complex pairs (underdamped modes),
as real pairs (overdamped modes) or as zeros (rigid-body motion).

* A complex pair ``lambda = -zeta w_n +- i w_n sqrt(1 - zeta^2)`` gives
  ``frequency_hz = |lambda| / 2 pi`` and ``damping_ratio = -Re(lambda)/|lambda|``.
* Two real roots of one overdamped mode are paired by the similarity of
  their coordinate shapes; ``w_n = sqrt(l1 l2)`` and
  ``zeta = -(l1 + l2) / (2 w_n) > 1``.
* A motion in the null space of K (a zero eigenvalue of the mass-normalised
  stiffness) is a rigid mode: frequency 0, damping ratio NaN,
  ``kind = "rigid"``.  The null space decides, not the size of a root: the
  slow root ``-k/c`` of a heavily damped link is tiny but belongs to an
  overdamped mode.

The dominant coordinate of a mode is the one holding the largest share of
the mode's kinetic energy, so translations and rotations compare fairly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import lazy_loader
import numpy as np

from .. import plotting
from .statespace import state_matrices

la = lazy_loader.load("scipy.linalg", suppress_warning=True)  # imported on first use (start-up time)

__all__ = ["Mode", "ModalResult", "compute_modes"]


@dataclass(frozen=True)
class Mode:
    """One mode of vibration.

    Attributes
    ----------
    frequency_hz : float
        ``|lambda| / 2 pi`` (the undamped natural frequency).
    damping_ratio : float
        Fraction of critical damping (> 1 for an overdamped mode, NaN for a
        rigid one).
    shape : complex ndarray
        Coordinate amplitudes, largest kinetic-energy component scaled to 1.
    coordinate : str
        Dominant coordinate.
    energy_fractions : ndarray
        Share of the modal kinetic energy per coordinate (sums to 1).
    eigenvalues : tuple of complex
        The root or roots the mode was built from.
    kind : {"undamped", "underdamped", "overdamped", "rigid"}
        ``undamped``: a complex pair with damping ratio within
        :data:`UNDAMPED_ZETA` of zero (reported as exactly 0).
    """

    frequency_hz: float
    damping_ratio: float
    shape: np.ndarray
    coordinate: str
    energy_fractions: np.ndarray
    eigenvalues: tuple
    kind: str

    @property
    def damped_frequency_hz(self) -> float:
        """``Im(lambda) / 2 pi``; 0 for an overdamped or rigid mode."""
        return abs(self.eigenvalues[0].imag) / (2 * math.pi) if self.kind in ("underdamped", "undamped") else 0.0

    def as_dict(self) -> dict:
        """JSON-ready fields (the CLI's ``modes`` entries)."""
        zeta = None if math.isnan(self.damping_ratio) else float(self.damping_ratio)
        return {
            "frequency_hz": float(self.frequency_hz),
            "damping_ratio": zeta,
            "coordinate": self.coordinate,
            "kind": self.kind,
        }


class ModalResult(Sequence):
    """Modes sorted by frequency, with the coordinates they refer to.

    Behaves as a sequence of :class:`Mode`; :meth:`plot` draws the shapes.
    """

    def __init__(self, modes: Sequence[Mode], coordinates: Sequence[str], model: str = ""):
        self.modes = sorted(modes, key=lambda m: (m.frequency_hz, m.coordinate))
        self.coordinates = list(coordinates)
        self.model = model

    def __getitem__(self, i):
        return self.modes[i]

    def __len__(self):
        return len(self.modes)

    def __repr__(self):
        rows = ", ".join(f"{m.coordinate} {m.frequency_hz:.3g} Hz zeta {m.damping_ratio:.3g}" for m in self)
        return f"<ModalResult {self.model}: {rows}>"

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies, ascending."""
        return np.array([m.frequency_hz for m in self])

    @property
    def damping_ratios(self) -> np.ndarray:
        """Damping ratios in frequency order."""
        return np.array([m.damping_ratio for m in self])

    def as_dicts(self) -> list[dict]:
        """JSON-ready list, one dict per mode."""
        return [m.as_dict() for m in self]

    def plot(self, ax=None):
        """Bar chart of each mode's kinetic-energy distribution; returns the figure."""
        return plotting.plot_modes(self, ax=ax)


def _energy(shape: np.ndarray, M: np.ndarray) -> np.ndarray:
    contrib = np.real(np.conj(shape) * (M @ shape))
    total = contrib.sum()
    return contrib / total if total > 0 else np.abs(shape) ** 2 / max(np.sum(np.abs(shape) ** 2), 1e-300)


def _make_mode(lams, shape, M, names, kind, wn, zeta) -> Mode:
    frac = _energy(shape, M)
    k = int(np.argmax(frac))
    scaled = shape / shape[k] if abs(shape[k]) > 0 else shape
    # "+ 0.0" turns the -0.0 of an undamped root into 0.0
    return Mode(
        float(wn / (2 * math.pi)), float(zeta) + 0.0, scaled, names[k], frac, tuple(complex(l) for l in lams), kind
    )


#: complex pairs with |damping ratio| at most this are "undamped" (rounding of an exact zero)
UNDAMPED_ZETA = 1e-12
#: eigenvalues of one solve smaller than this fraction of its frequency scale are solved again at a smaller scale
TRUSTED_FRACTION = 1e-6
#: rates of the model closer than this factor share one frequency scale
SCALE_MERGE = 1e4
#: eigenvalues of the mass-normalised stiffness below this fraction of the largest span K's null space
RIGID_TOL = 1e-13


def _rates(M, C, K) -> np.ndarray:
    """The model's rates (rad/s), descending: sqrt(K_ii / M_ii), C_ii / M_ii and K_ii / C_ii, merged within
    :data:`SCALE_MERGE`; at least one (1.0 when the diagonals give none)."""
    # (Python numbers: the diagonals are short, and numpy's dozen calls on them cost more than the loops)
    rates = []
    for mi, ci, ki in zip(np.abs(np.diag(M)).tolist(), np.abs(np.diag(C)).tolist(), np.abs(np.diag(K)).tolist()):
        for num, den, root in ((ki, mi, True), (ci, mi, False), (ki, ci, False)):
            r = num / den if den > 0 else math.inf if num > 0 else math.nan  # (numpy's x / 0)
            r = math.sqrt(r) if root else r
            if math.isfinite(r) and r > 0:
                rates.append(r)
    out: list[float] = []
    for r in sorted(rates, reverse=True):
        if not out or r < out[-1] / SCALE_MERGE:
            out.append(r)
    return np.array(out or [1.0])


def _frequency_scale(M, C, K) -> float:
    """A frequency (rad/s) of the order of the model's highest: sqrt(max K_ii / M_ii), or max C_ii / M_ii."""
    return float(_rates(M, C, K)[0])


def _pencil_eig(M, C, K, s):
    """Eigenvalues and coordinate shapes of ``lambda^2 M + lambda C + K`` by the QZ algorithm on the
    companion pencil scaled by *s* (``lambda = s mu``, coefficients normalised): no inverse of M, so the
    small eigenvalues of a heavily damped model come out to full relative accuracy (the large ones go to
    infinity)."""
    n = M.shape[0]
    Ms, Cs, Ks = M, C / s, K / s**2
    norm = max(np.abs(Ms).max(), np.abs(Cs).max(), np.abs(Ks).max())
    Ms, Cs, Ks = Ms / norm, Cs / norm, Ks / norm
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Ks, -Cs]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), Ms]])
    (alpha, beta), vec = la.eig(A, B, homogeneous_eigvals=True)
    finite = np.abs(beta) > 0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        lam = np.where(finite, s * alpha / np.where(finite, beta, 1.0), np.inf)
    return lam, vec[:n]


def _eigen(M, C, K):
    """Eigenvalues (rad/s) and coordinate shapes of the model, each accurate relative to its own size.

    One eigen-solve of the state matrix scaled by the model's highest rate gets every eigenvalue to an
    absolute accuracy of about eps times that rate.  Those below :data:`TRUSTED_FRACTION` of it (the slow
    roots of a heavily damped link, k/c next to c/m) are solved again at the next smaller rate of the model,
    on the QZ pencil (:func:`_pencil_eig`), keeping as many of the smallest as were untrusted, and so on.
    """
    n = M.shape[0]
    rates = _rates(M, C, K)
    s = float(rates[0])
    # Scale time so the state matrix is of order one: with s a frequency scale and the state [q, q'/s],
    # A/s = [[0, I], [-M^-1 K / s^2, -M^-1 C / s]] has eigenvalues lambda / s.
    A, *_ = state_matrices(M, C / s, K / s**2, np.zeros((n, 0)), np.zeros((n, 0)))
    mu, vec = np.linalg.eig(A)
    if not np.all(np.isfinite(mu)):
        raise np.linalg.LinAlgError(
            "the eigenvalues of the state matrix are not finite: the parameter values span too many orders of magnitude"
        )
    lam, shapes = (s * mu).astype(complex), vec[:n, :].astype(complex)
    for r in rates[1:]:
        untrusted = np.flatnonzero(np.abs(lam) <= TRUSTED_FRACTION * s)
        if untrusted.size == 0:
            break
        lam2, shapes2 = _pencil_eig(M, C, K, float(r))
        finite = np.isfinite(lam2)
        if np.count_nonzero(finite) < untrusted.size:
            break
        order = np.argsort(np.where(finite, np.abs(lam2), np.inf))[: untrusted.size]
        lam[untrusted], shapes[:, untrusted] = lam2[order], shapes2[:, order]
        s = float(r)
    return lam, shapes


def _null_space(M, K) -> np.ndarray:
    """M-orthonormal basis ``(n, r)`` of K's null space (rigid-body motions): the eigenvectors of the
    mass-normalised stiffness ``L^-1 K L^-T`` with eigenvalues at most :data:`RIGID_TOL` of the largest."""
    L = np.linalg.cholesky(M)
    Kw = np.linalg.solve(L, np.linalg.solve(L, K.T).T)
    Kw = (Kw + Kw.T) / 2
    mu, V = np.linalg.eigh(Kw)
    top = float(np.max(np.abs(mu))) if mu.size else 0.0
    null = np.abs(mu) <= RIGID_TOL * top if top > 0 else np.ones(mu.shape, dtype=bool)
    return np.linalg.solve(L.T, V[:, null])


def _in_null_space(shape: np.ndarray, N: np.ndarray, M: np.ndarray) -> bool:
    """The shape lies (mostly) in the span of the M-orthonormal columns of *N*."""
    if N.shape[1] == 0:
        return False
    total = float(np.real(np.conj(shape) @ M @ shape))
    coeff = N.T @ M @ shape
    return total > 0 and float(np.sum(np.abs(coeff) ** 2)) >= 0.5 * total


def compute_modes(M, C, K, coordinates: Sequence[str], *, model: str = "", imag_tol: float = 1e-9) -> ModalResult:
    """Modes of ``M q'' + C q' + K q = 0``.

    Rigid-body modes are the motions in K's null space (a zero eigenvalue of
    the mass-normalised stiffness), however much they are damped; every other
    pair of real roots is an overdamped mode with ``w_n^2 = l1 l2``, however
    far apart the roots lie (``m = 1, k = 1, c = 1e12``: roots ``-k/c`` and
    ``-c/m``, ``w_n = 1`` rad/s, ``zeta = 5e11``).  Each eigenvalue is computed
    to a relative accuracy that does not depend on the spread of the model's
    rates (see :func:`_eigen`).

    Parameters
    ----------
    M, C, K : (n, n) arrays
    coordinates : names of the n coordinates
    model : str
        Name carried by the result.
    imag_tol : float
        Roots with ``|Im| <= imag_tol |lambda|`` count as real.

    Examples
    --------
    A 1-DOF oscillator with w_n = 2 rad/s and zeta = 0.25:

    >>> r = compute_modes([[1.0]], [[1.0]], [[4.0]], ["x"])
    >>> round(r[0].frequency_hz * 2 * math.pi, 12), round(r[0].damping_ratio, 12)
    (2.0, 0.25)

    Heavily overdamped, a real pair 24 decades apart:

    >>> r = compute_modes([[1.0]], [[1e12]], [[1.0]], ["x"])
    >>> r[0].kind, round(r[0].frequency_hz, 6), float(r[0].damping_ratio)
    ('overdamped', 0.159155, 500000000000.0)
    """
    M, C, K = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (M, C, K))
    n = M.shape[0]
    lam, shapes = _eigen(M, C, K)
    N = _null_space(M, K)
    s = _frequency_scale(M, C, K)
    # a pair of roots at zero that rounding split into +-i eps is a rigid motion: real zeros
    for i in range(2 * n):
        if lam[i].imag != 0 and abs(lam[i]) <= TRUSTED_FRACTION * s and _in_null_space(shapes[:, i], N, M):
            lam[i] = 0.0
    modes: list[Mode] = []
    scale = np.maximum(np.abs(lam), 1e-300)
    complex_idx = [i for i in range(2 * n) if lam[i].imag > imag_tol * scale[i]]
    for i in complex_idx:
        wn = abs(lam[i])
        zeta = -lam[i].real / wn
        kind = "undamped" if abs(zeta) <= UNDAMPED_ZETA else "underdamped"
        modes.append(
            _make_mode(
                [lam[i], np.conj(lam[i])], shapes[:, i], M, coordinates, kind, wn, 0.0 if kind == "undamped" else zeta
            )
        )
    real_idx = [i for i in range(2 * n) if abs(lam[i].imag) <= imag_tol * scale[i]]
    real_idx.sort(key=lambda i: abs(lam[i].real))
    unpaired = list(real_idx)
    while len(unpaired) >= 2:
        i = unpaired.pop(0)
        a = shapes[:, i].real
        best, best_sim = None, -1.0
        for j in unpaired:
            b = shapes[:, j].real
            denom = math.sqrt(max(a @ M @ a, 0) * max(b @ M @ b, 0)) or 1.0
            sim = abs(a @ M @ b) / denom
            if sim > best_sim + 1e-12:
                best, best_sim = j, sim
        unpaired.remove(best)
        l1, l2 = lam[i].real, lam[best].real
        shape = shapes[:, i].real.astype(complex)
        if _in_null_space(shape, N, M) or _in_null_space(shapes[:, best].real.astype(complex), N, M):
            modes.append(_make_mode([l1, l2], shape, M, coordinates, "rigid", 0.0, float("nan")))
        else:
            wn = math.sqrt(abs(l1) * abs(l2))
            modes.append(_make_mode([l1, l2], shape, M, coordinates, "overdamped", wn, -(l1 + l2) / (2 * wn)))
    return ModalResult(modes, coordinates, model)
