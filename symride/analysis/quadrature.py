"""Integrals over frequency that do not depend on the analysis grid, with an error estimate.

A mean square ``integral S(f) df`` of a lightly damped response is dominated
by a peak of half-power half-width ``zeta f_n``: at ``zeta = 0.001`` and 2 Hz
that is 0.002 Hz, narrower than any plotting grid resolves (1000 log-spaced
points over 0.05-80 Hz are 0.7 % apart: the trapezoidal rule on them gave a
ride rms 37 % low).  Here the integrand is evaluated where it needs to be,
not on the user's grid:

* **Panels.**  :func:`resonance_edges` lays panel edges 8 per decade over the
  range, plus, around every damped natural frequency ``f_d`` of the model,
  edges at ``f_d +- h 2^j`` (``h = zeta f_n / 2``, ``j = 0, 1, ...``) until
  they reach the log-spaced ones, so each half-power band is spread over
  several panels; the breakpoints of the input spectrum (its tabulated
  frequencies, the ends of a formula's pieces) and of the quantity asked
  (one-third-octave band edges) are panel edges too, so no panel straddles a
  kink or a band limit.
* **Rule.**  :func:`integrate` applies the 15-point Gauss-Kronrod rule on
  each panel, its embedded 7-point Gauss rule giving the panel's error
  estimate ``|K15 - G7|`` (conservative: the Kronrod value is far more
  accurate than the Gauss one it is compared with), and bisects the panels
  that hold the most error until every requested integral meets
  ``error <= rtol |value|`` (:data:`DEFAULT_RTOL`, 1e-6), or
  :data:`MAX_NODES` evaluations are spent, or the panels left to split are
  too narrow to split (:data:`MIN_PANEL`: a singularity, an undamped
  resonance whose integral is infinite); then the result says it did not
  converge (it is never silently truncated).  The integrand is a vector
  function (several outputs, weighted and unweighted, at once) evaluated on
  all new nodes in one call.

The same integrator serves ride rms, weighted rms, band rms and output-PSD
rms (:meth:`symride.analysis.spectra.PSDResponse.integral`), and any other
integral over frequency of a model response (design objectives).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Quadrature",
    "integrate",
    "kronrod_rule",
    "resonance_edges",
    "DEFAULT_RTOL",
    "MAX_NODES",
    "PANELS_PER_DECADE",
]

#: relative accuracy every integral is driven to
DEFAULT_RTOL = 1e-6
#: the most integrand evaluations one integration spends
MAX_NODES = 400_000
#: log-spaced panel edges per decade (before refinement)
PANELS_PER_DECADE = 8

# 15-point Kronrod nodes on [-1, 1] (non-negative half) and weights; the odd-indexed nodes are the 7-point Gauss
_XK = np.array(
    [
        0.991455371120812639206854697526329,
        0.949107912342758524526189684047851,
        0.864864423359769072789712788640926,
        0.741531185599394439863864773280788,
        0.586087235467691130294144845693013,
        0.405845151377397166906606412076961,
        0.207784955007898467600689403773245,
        0.000000000000000000000000000000000,
    ]
)
_WK = np.array(
    [
        0.022935322010529224963732008058970,
        0.063092092629978553290700663189204,
        0.104790010322250183839876322541518,
        0.140653259715525918745189590510238,
        0.169004726639267902826583426598550,
        0.190350578064785409913256402421014,
        0.204432940075298892414161999234649,
        0.209482141084727828012999174891714,
    ]
)
_WG = np.array(
    [
        0.129484966168869693270611432679082,
        0.279705391489276667901467771423780,
        0.381830050505118944950369775488975,
        0.417959183673469387755102040816327,
    ]
)
_NODES = np.concatenate([-_XK[:-1], _XK[::-1]])  # 15 nodes, ascending
_WEIGHTS_K = np.concatenate([_WK[:-1], _WK[::-1]])
_WEIGHTS_G = np.zeros(15)
_WEIGHTS_G[[1, 3, 5, 7, 9, 11, 13]] = np.concatenate([_WG[:-1], _WG[::-1]])


@dataclass(frozen=True)
class Quadrature:
    """The converged panels of one integration.

    Attributes
    ----------
    edges : (P + 1,) array
        Panel edges, Hz, ascending.
    panel_values, panel_errors : (P, k) arrays
        Each panel's Gauss-Kronrod integral of each of the k integrands, and its error estimate.
    converged : bool
        Every requested integral met its tolerance.
    n_nodes : int
        Integrand evaluations spent.
    rtol : float
        The relative tolerance asked for.
    """

    edges: np.ndarray
    panel_values: np.ndarray
    panel_errors: np.ndarray
    converged: bool
    n_nodes: int
    rtol: float

    def over(self, lo: float | None = None, hi: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(values, errors)`` of the k integrals over ``[lo, hi]`` (default the whole range).

        *lo* and *hi* must be panel edges (give them to :func:`integrate` as breakpoints).

        Raises
        ------
        ValueError
            A limit is not a panel edge.
        """
        a = 0 if lo is None else self._edge(lo)
        b = self.edges.size - 1 if hi is None else self._edge(hi)
        return self.panel_values[a:b].sum(axis=0), self.panel_errors[a:b].sum(axis=0)

    def _edge(self, x: float) -> int:
        i = int(np.argmin(np.abs(self.edges - x)))
        if abs(self.edges[i] - x) > 1e-12 * max(abs(x), 1e-300):
            raise ValueError(f"{x} Hz is not a panel edge of this integration: pass it as a breakpoint")
        return i

    def relative_errors(self, lo: float | None = None, hi: float | None = None) -> np.ndarray:
        """Estimated relative error of each integral over ``[lo, hi]`` (0 for a zero integral with no error)."""
        v, e = self.over(lo, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(e == 0, 0.0, e / np.abs(v))


def resonance_edges(lo: float, hi: float, modes: Iterable = (), breakpoints: Iterable[float] = ()) -> np.ndarray:
    """Initial panel edges on ``[lo, hi]`` (Hz): log-spaced, clustered at each resonance, with *breakpoints*.

    Parameters
    ----------
    lo, hi : float
        The range, ``0 < lo < hi``.
    modes : iterable of Mode or of ``(frequency_hz, damping_ratio)``
        Undamped natural frequencies and damping ratios; modes damped at or
        above 1 (no resonance), rigid ones and those with NaN damping add no
        cluster.
    breakpoints : iterable of float
        Frequencies that must be panel edges (kinks of the input, band limits);
        those outside ``(lo, hi)`` are ignored.

    Examples
    --------
    A 2 Hz mode with zeta 0.001 puts edges 0.001 Hz apart at its peak:

    >>> e = resonance_edges(0.05, 80.0, [(2.0, 0.001)])
    >>> bool(np.min(np.abs(e - 2.0)) < 1e-6), bool(np.sum(np.abs(e - 2.0) < 0.01) >= 5)
    (True, True)
    """
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ValueError(f"need 0 < lo < hi < inf, got {lo}, {hi}")
    n = max(int(math.ceil(PANELS_PER_DECADE * math.log10(hi / lo))), 1)
    edges = [np.geomspace(lo, hi, n + 1)]
    for mode in modes:
        fn, zeta = (mode.frequency_hz, mode.damping_ratio) if hasattr(mode, "frequency_hz") else mode
        if not (fn > 0 and math.isfinite(fn) and 0 <= zeta < 1):
            continue
        fd = fn * math.sqrt(1 - zeta**2)
        h = max(zeta * fn / 2, 1e-9 * fn)
        reach = max(fd * (10 ** (1 / PANELS_PER_DECADE) - 1), h)
        steps = h * 2.0 ** np.arange(0, max(int(math.ceil(math.log2(reach / h))), 0) + 1)
        edges.append(np.concatenate([[fd], fd - steps, fd + steps]))
    b = np.asarray(breakpoints if isinstance(breakpoints, np.ndarray) else list(breakpoints), dtype=float).reshape(-1)
    edges.append(b[np.isfinite(b)])
    e = np.concatenate(edges)
    e = np.unique(np.concatenate([[lo, hi], e[(e > lo) & (e < hi)]]))
    # merge edges closer than 1e-12 relative (a breakpoint on top of a cluster edge)
    keep = np.concatenate([[True], np.diff(e) > 1e-12 * e[1:]])
    keep[-1] = True
    return e[keep]


def integrate(
    func: Callable[[np.ndarray], np.ndarray],
    edges: Sequence[float],
    *,
    rtol: float = DEFAULT_RTOL,
    segments: Sequence[tuple[float, float]] = (),
    segment_components: Sequence[int] | None = None,
    floor: float = 1e-3,
    atol=0.0,
    max_nodes: int = MAX_NODES,
) -> Quadrature:
    """Adaptive Gauss-Kronrod (G7-K15) integration of a vector function over frequency (see the module notes).

    Parameters
    ----------
    func : callable
        ``func(f)`` for a strictly increasing array ``f`` (Hz) returns ``(len(f), k)`` real values (or
        ``(len(f),)``: k = 1).
    edges : sequence of float
        Initial panel edges (:func:`resonance_edges`), ascending; the first
        and last are the limits.
    rtol : float
        Relative tolerance of every integral over the whole range.
    segments : sequence of (lo, hi)
        Sub-ranges (panel edges among *edges*) whose integrals must converge
        too (one-third-octave bands), each to ``rtol`` of its own value or
        ``floor * rtol`` of the whole-range integral, whichever is larger.
    segment_components : sequence of int, optional
        The integrands the segments apply to (default all).
    floor : float
        See *segments*.
    atol : float or (k,) array
        Absolute tolerance of each integral (an integral below it needs no
        relative accuracy: an output the input does not reach, whose
        spectrum is rounding noise).
    max_nodes : int
        Evaluation budget; when it is spent the result has ``converged`` False.

    Returns
    -------
    Quadrature

    Examples
    --------
    ``integral 1 / (1 + ((f - 2) / 1e-3)^2) df`` over 0.001-4 Hz is ``1e-3 (atan(1999) + atan(2000))``:

    >>> q = integrate(lambda f: 1 / (1 + ((f - 2) / 1e-3) ** 2), resonance_edges(1e-3, 4.0, [(2.0, 1e-3)]))
    >>> v, e = q.over()
    >>> bool(abs(v[0] / (1e-3 * (math.atan(1999) + math.atan(2000))) - 1) < 1e-9), q.converged
    (True, True)
    """
    edges = np.asarray(edges, dtype=float)
    if edges.ndim != 1 or edges.size < 2 or not np.all(np.diff(edges) > 0) or not np.all(np.isfinite(edges)):
        raise ValueError("panel edges must be finite and increase strictly")
    if not (0 < rtol < 1):
        raise ValueError(f"rtol must lie in (0, 1), got {rtol}")
    kron, err = _panel_rule(edges[:-1], edges[1:], func)
    n_nodes = 15 * (edges.size - 1)
    seg = [(float(a), float(b)) for a, b in segments]
    while True:
        total = kron.sum(axis=0)
        tol = np.maximum(rtol * np.abs(total), atol)
        need = err.sum(axis=0) > tol
        mark = np.zeros(kron.shape[0], dtype=bool)
        for c in np.flatnonzero(need):
            mark |= _worst(err[:, c], tol[c])
        if seg:
            comps = np.arange(kron.shape[1]) if segment_components is None else np.asarray(segment_components)
            for lo, hi in seg:
                sel = (edges[:-1] >= lo * (1 - 1e-12)) & (edges[1:] <= hi * (1 + 1e-12))
                if not sel.any():
                    continue
                v, e = kron[sel][:, comps].sum(axis=0), err[sel][:, comps].sum(axis=0)
                stol = np.maximum(rtol * np.abs(v), floor * tol[comps])
                idx = np.flatnonzero(sel)
                for j in np.flatnonzero(e > stol):
                    mark[idx[_worst(err[idx, comps[j]], stol[j])]] = True
        splittable = (edges[1:] - edges[:-1]) > MIN_PANEL * np.maximum(np.abs(edges[1:] + edges[:-1]) / 2, 1e-300)
        if not mark.any():
            return Quadrature(edges, kron, err, True, n_nodes, rtol)
        mark &= splittable
        if not mark.any():  # what is left to split cannot be: a singularity (undamped mode)
            return Quadrature(edges, kron, err, False, n_nodes, rtol)
        new_count = 2 * int(mark.sum())
        if n_nodes + 15 * new_count > max_nodes:
            return Quadrature(edges, kron, err, False, n_nodes, rtol)
        a, b = edges[:-1][mark], edges[1:][mark]
        mids = (a + b) / 2
        sub = np.stack([a, mids, b], axis=1)  # each marked panel -> two halves
        kh, eh = [], []
        for lo_, hi_ in ((sub[:, 0], sub[:, 1]), (sub[:, 1], sub[:, 2])):
            k_, e_ = _panel_rule(lo_, hi_, func)
            kh.append(k_)
            eh.append(e_)
        n_nodes += 15 * new_count
        # rebuild the panel list: unmarked panels kept, each marked one replaced by its halves, in order
        starts = np.concatenate([edges[:-1][~mark], a, mids])
        order = np.argsort(starts, kind="stable")
        kron = np.concatenate([kron[~mark], kh[0], kh[1]])[order]
        err = np.concatenate([err[~mark], eh[0], eh[1]])[order]
        edges = np.concatenate([starts[order], edges[-1:]])


#: a panel narrower than this fraction of its frequency cannot be split (its nodes would coincide in floating
#: point): its error counts as its whole value, so an integral that needs it split does not converge
MIN_PANEL = 1e-11


def kronrod_rule(edges: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """``(nodes, weights)`` of the 15-point Kronrod rule on each panel between *edges*: a fixed rule for
    integrating many integrands that share their peaks (an iteration's next step on the panels an
    :func:`integrate` refined for the previous one, ``weights @ g(nodes)``).

    Examples
    --------
    >>> x, w = kronrod_rule([0.0, 1.0, 3.0])
    >>> x.shape, round(float(w.sum()), 12), round(float(w @ x**2), 12)
    ((30,), 3.0, 9.0)
    """
    e = np.asarray(edges, dtype=float)
    half, mid = (e[1:] - e[:-1]) / 2, (e[1:] + e[:-1]) / 2
    return (
        (mid[:, None] + half[:, None] * _NODES[None, :]).reshape(-1),
        (half[:, None] * _WEIGHTS_K[None, :]).reshape(-1),
    )


def _panel_rule(a: np.ndarray, b: np.ndarray, func):
    """``(K15, |K15 - G7|)`` of each panel ``[a_i, b_i]``: arrays ``(P, k)`` (see :data:`MIN_PANEL`)."""
    half, mid = (b - a) / 2, (b + a) / 2
    x = (mid[:, None] + half[:, None] * _NODES[None, :]).reshape(-1)
    if x.size < 2 or np.all(x[1:] > x[:-1]):  # panels in order (as integrate keeps them): func sees x as it is
        y = np.asarray(func(x), dtype=float).reshape(a.size, 15, -1)
    else:
        xu, inverse = np.unique(x, return_inverse=True)  # func sees strictly increasing frequencies
        yu = np.asarray(func(xu), dtype=float)
        y = yu.reshape(xu.size, -1)[inverse.reshape(-1)].reshape(a.size, 15, -1)
    kron = np.einsum("pnk,n->pk", y, _WEIGHTS_K) * half[:, None]
    gauss = np.einsum("pnk,n->pk", y, _WEIGHTS_G) * half[:, None]
    err = np.abs(kron - gauss)
    tiny = (b - a) <= MIN_PANEL * np.maximum(np.abs(mid), 1e-300)
    err[tiny] = np.maximum(err[tiny], np.abs(kron[tiny]))
    return kron, err


def _worst(err: np.ndarray, tol: float) -> np.ndarray:
    """Mask of the panels holding the most error: splitting them leaves at most tol / 4 in the others."""
    order = np.argsort(err)[::-1]
    rest = np.cumsum(err[order][::-1])[::-1]  # error left in the panels from position i on
    n = int(np.searchsorted(-rest, -tol / 4, side="left"))
    mask = np.zeros(err.size, dtype=bool)
    mask[order[: max(n, 1)]] = True
    return mask
