"""The largest value of a response over a frequency band: the maximum of the continuous curve, not a sample.

A lightly damped mode's response peak has half-power half-width ``zeta f_n``:
at ``zeta = 2e-4`` and 0.5 Hz that is 1e-4 Hz, and a PSD read on 300
log-spaced points samples its flank (the roll isolator's peak roll PSD was
2.46 on 300 points and 29.4 on 3000).  :func:`band_maximum` finds the true
maximum of a response given as a function of frequency:

1. **Seeds.**  The response is evaluated on *seed* frequencies (the caller's
   grid inside the band, or :data:`SEEDS_PER_DECADE` log-spaced ones), at the
   band edges, at the *breakpoints* (kinks and peaks of the input spectrum)
   and, around every damped natural frequency ``f_d`` in the band, at
   ``f_d (1 + k zeta)`` for ``k = -4 ... 4`` (so the half-power band of every
   resonance holds seeds, however narrow).
2. **Brackets.**  Every local maximum among the seeds (a band edge counts
   when it is larger than its neighbour) at least :data:`REFINE_FRACTION` of
   the largest brackets a maximum of the curve between its two neighbouring
   seeds.
3. **Refinement.**  A batched zoom in log frequency: each bracket gets
   :data:`ZOOM_POINTS` evenly spaced points, the bracket shrinks to the
   neighbours of its largest point, until it is narrower than :data:`XTOL`
   of its first width; a parabola through the last three points gives one
   more trial.  Every bracket's points go to *response* in one call per
   round (about seven rounds), so a response that is cheap per frequency
   but costly per call (a frequency response solved for a vector of
   frequencies) is called ten times less often than by a scalar search
   (Brent's method needs about twenty calls per bracket).  The largest value
   found is the maximum.

The result also says which modes in the band are :data:`NEAR_UNDAMPED`
(``zeta`` below it): a peak they dominate grows as ``1 / zeta^2`` (a PSD) or
``1 / zeta`` (a transmissibility) and is unbounded as the damping goes to
zero, so a design that reaches it is exploiting a near-singular resonance
(the result's :attr:`BandMaximum.unbounded` and :attr:`BandMaximum.warning`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["BandMaximum", "band_maximum", "NEAR_UNDAMPED", "REFINE_FRACTION", "SEEDS_PER_DECADE", "XTOL", "ZOOM_POINTS"]

#: a mode with a damping ratio below this makes a peak it dominates near-singular (unbounded as zeta -> 0)
NEAR_UNDAMPED = 1e-3
#: log-spaced seeds per decade when the caller gives no grid
SEEDS_PER_DECADE = 40
#: the refinement's tolerance in log frequency, as a fraction of the bracket's width (a bracket around a resonance
#: spans a few half-power widths, so the maximum's value is found to about 1e-8 of itself)
XTOL = 1e-4
#: points per bracket and round of the zoom (each round shrinks a bracket (ZOOM_POINTS + 1) / 2 times)
ZOOM_POINTS = 8
#: brackets whose seed is below this fraction of the largest seed are not refined: away from the resonances
#: (where the seeds are dense) the curve is smooth between seeds and cannot rise that much
REFINE_FRACTION = 0.5
# the most brackets refined (the largest seeds first); the others are far below the maximum
_MAX_BRACKETS = 24


@dataclass(frozen=True)
class BandMaximum:
    """The maximum of a response over a band.

    Attributes
    ----------
    value : float
        The maximum of the continuous curve.
    frequency : float
        Where it is, Hz.
    sampled : float
        The largest seed value (what a grid read would report).
    evaluations : int
        Response evaluations spent (seeds and refinement).
    band : tuple of float
    near_undamped : tuple of (frequency_hz, damping_ratio)
        Modes in the band damped below :data:`NEAR_UNDAMPED`.
    dominant_mode : tuple of (frequency_hz, damping_ratio) or None
        The near-undamped mode the maximum sits on (within its half-power band, or within 1 % of
        its frequency), if any.
    """

    value: float
    frequency: float
    sampled: float
    evaluations: int
    band: tuple
    near_undamped: tuple = ()
    dominant_mode: tuple | None = None

    @property
    def unbounded(self) -> bool:
        """The maximum sits on a near-undamped mode: it grows without bound as that mode's damping goes to
        zero, so its value measures how close to singular the design is, not its response."""
        return self.dominant_mode is not None

    @property
    def warning(self) -> str:
        """A sentence naming the near-undamped mode the maximum sits on ('' when none)."""
        if self.dominant_mode is None:
            return ""
        fn, zeta = self.dominant_mode
        return (
            f"the maximum over {self.band[0]:g}-{self.band[1]:g} Hz ({self.value:.4g} at {self.frequency:.5g} Hz) "
            f"sits on a near-undamped mode ({fn:.4g} Hz, damping ratio {zeta:.2g} < {NEAR_UNDAMPED:g}): it is "
            f"unbounded as that damping goes to zero"
        )

    def as_dict(self) -> dict:
        """JSON-ready fields."""
        return {
            "value": float(self.value),
            "frequency_hz": float(self.frequency),
            "sampled": float(self.sampled),
            "unbounded": self.unbounded,
            "near_undamped_modes": [
                {"frequency_hz": float(f), "damping_ratio": float(z)} for f, z in self.near_undamped
            ],
        }


def _modes(modes: Iterable) -> list[tuple[float, float]]:
    out = []
    for mode in modes:
        fn, zeta = (mode.frequency_hz, mode.damping_ratio) if hasattr(mode, "frequency_hz") else mode
        fn, zeta = float(fn), float(zeta)
        if fn > 0 and math.isfinite(fn) and 0 <= zeta < 1:
            out.append((fn, zeta))
    return out


def band_maximum(
    response: Callable[[np.ndarray], np.ndarray],
    band: Sequence[float],
    *,
    grid: np.ndarray | None = None,
    values: np.ndarray | None = None,
    modes: Iterable = (),
    breakpoints: Iterable[float] = (),
    xtol: float = XTOL,
    zoom: Callable | None = None,
) -> BandMaximum:
    """The maximum of *response* over *band* (Hz), refined around the seeds' maxima and every resonance.

    Parameters
    ----------
    response : callable
        ``response(f) -> values`` for a 1-D array of frequencies (Hz), non-negative and finite.
    band : (low, high)
        ``0 < low < high``, Hz.
    grid, values : ndarray, optional
        Frequencies already evaluated and their responses (reused as seeds; those outside the band
        are ignored).  Without them the seeds are :data:`SEEDS_PER_DECADE` log-spaced frequencies.
    modes : iterable of Mode or of ``(frequency_hz, damping_ratio)``
        The resonances of the model whose response this is.
    breakpoints : iterable of float
        Frequencies where the response may have a kink or a peak of its own (the input spectrum's).
    xtol : float
        The refinement's tolerance in log frequency, as a fraction of each bracket's width.
    zoom : callable, optional
        ``zoom(brackets, xtol) -> (points, evaluations)``, the refinement in place of the batched zoom, for a
        caller that evaluates the response itself (compiled: :mod:`symride.design.plan`): the same contract
        as the zoom's (``brackets`` of ``(seed, low end, high end)`` points ``(log f, value)``; one largest
        point ``(log f, value)`` per bracket) and the response evaluations it spent.

    Returns
    -------
    BandMaximum

    Examples
    --------
    A 1-DOF transmissibility with zeta = 0.001: its peak 1 / (2 zeta sqrt(1 - zeta^2)) ~ 500 (here
    ``|H|^2`` of base excitation), which 300 log-spaced points miss by a factor of several:

    >>> fn, z = 1.0, 1e-3
    >>> H2 = lambda f: (1 + (2 * z * f / fn) ** 2) / ((1 - (f / fn) ** 2) ** 2 + (2 * z * f / fn) ** 2)
    >>> g = np.geomspace(0.1, 10, 300)
    >>> peak = band_maximum(H2, (0.1, 10), grid=g, values=H2(g), modes=[(fn, z)])
    >>> round(float(np.max(H2(g))), 1) < 0.5 * peak.value, round(math.sqrt(peak.value), 2)
    (True, 500.0)
    >>> peak.unbounded
    False
    """
    lo, hi = float(band[0]), float(band[1])
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ValueError(f"band must be (low, high) with 0 < low < high, got {band!r}")
    count = [0]

    def evaluate(f):
        f = np.atleast_1d(np.asarray(f, dtype=float))
        count[0] += f.size
        return np.asarray(response(f), dtype=float).reshape(f.shape)

    seeds_f, seeds_v = [], []
    if grid is not None:
        g = np.asarray(grid, dtype=float)
        inside = (g >= lo) & (g <= hi)
        if values is not None:
            seeds_f.append(g[inside])
            seeds_v.append(np.asarray(values, dtype=float)[inside])
        else:
            seeds_f.append(g[inside])
            seeds_v.append(evaluate(g[inside]))
    else:
        n = max(int(math.ceil(SEEDS_PER_DECADE * math.log10(hi / lo))), 4)
        f = np.geomspace(lo, hi, n + 1)
        seeds_f.append(f)
        seeds_v.append(evaluate(f))
    modes = _modes(modes)
    extra = [lo, hi, *(float(b) for b in breakpoints if lo < b < hi)]
    for fn, zeta in modes:
        fd = fn * math.sqrt(1 - zeta * zeta)
        width = max(zeta, 1e-7)
        pts = fd * (1 + width * np.arange(-4, 5))
        extra += [float(p) for p in pts if lo <= p <= hi]
    have = np.concatenate(seeds_f) if seeds_f else np.zeros(0)
    extra = np.unique(np.asarray(extra))
    if have.size:
        extra = extra[~np.isin(extra, have)]
    if extra.size:
        seeds_f.append(extra)
        seeds_v.append(evaluate(extra))
    f = np.concatenate(seeds_f)
    v = np.concatenate(seeds_v)
    order = np.argsort(f, kind="stable")
    f, v = f[order], v[order]
    keep = np.concatenate([[True], np.diff(f) > 0])
    f, v = f[keep], v[keep]
    sampled_i = int(np.argmax(v))
    best_f, best_v = float(f[sampled_i]), float(v[sampled_i])
    if f.size >= 2:
        left = np.concatenate([[-np.inf], v[:-1]])
        right = np.concatenate([v[1:], [-np.inf]])
        peaks = np.flatnonzero((v >= left) & (v >= right) & (v >= REFINE_FRACTION * best_v))
        peaks = peaks[np.argsort(-v[peaks], kind="stable")][:_MAX_BRACKETS]
        logf = np.log(f)
        brackets = [(i, max(i - 1, 0), min(i + 1, f.size - 1)) for i in peaks]
        brackets = [((logf[i], v[i]), (logf[a], v[a]), (logf[b], v[b])) for i, a, b in brackets if b > a]
        if zoom is None:
            found = _zoom(evaluate, brackets, xtol)
        else:
            found, spent = zoom(brackets, xtol)
            count[0] += spent
        for x, value in found:
            if value > best_v:
                best_v, best_f = value, float(math.exp(x))
    near = tuple((fn, zeta) for fn, zeta in modes if zeta < NEAR_UNDAMPED and lo <= fn <= hi)
    dominant = None
    for fn, zeta in near:
        if abs(best_f - fn) <= max(2 * zeta * fn, 0.01 * fn):
            dominant = (fn, zeta)
            break
    return BandMaximum(best_v, best_f, float(v[sampled_i]), count[0], (lo, hi), near, dominant)


def _zoom(evaluate: Callable[[np.ndarray], np.ndarray], brackets: list, xtol: float) -> list[tuple[float, float]]:
    """The largest point ``(log f, value)`` found in each bracket ``(seed, low end, high end)``, each a point
    ``(log f, value)``.

    Each round evaluates :data:`ZOOM_POINTS` evenly spaced points in every unfinished bracket in one call;
    a bracket then shrinks to the two neighbours of its largest known point and is finished when narrower
    than ``xtol`` of its first width.  Last, one call evaluates each bracket's parabolic vertex through its
    largest point and the two neighbours (in log frequency), kept only if larger.
    """
    points = [sorted({p[0]: (float(p[0]), float(p[1])) for p in (lo, seed, hi)}.values()) for seed, lo, hi in brackets]
    widths = [max(xtol * (hi[0] - lo[0]), 1e-13) for _seed, lo, hi in brackets]
    lows = [float(lo[0]) for _seed, lo, _hi in brackets]
    highs = [float(hi[0]) for _seed, _lo, hi in brackets]
    inner = np.arange(1, ZOOM_POINTS + 1) / (ZOOM_POINTS + 1)
    for _round in range(200):
        active = [k for k in range(len(points)) if highs[k] - lows[k] > widths[k]]
        if not active:
            break
        trial = np.concatenate([lows[k] + (highs[k] - lows[k]) * inner for k in active])
        values = _sorted_call(evaluate, trial).reshape(len(active), ZOOM_POINTS)
        for row, k in enumerate(active):
            known = [p for p in points[k] if lows[k] <= p[0] <= highs[k]]
            known += [(float(x), float(y)) for x, y in zip(lows[k] + (highs[k] - lows[k]) * inner, values[row])]
            known = _distinct(sorted(known), 1e-9 * (highs[k] - lows[k]))
            j = max(range(len(known)), key=lambda i: known[i][1])
            lows[k], highs[k] = known[max(j - 1, 0)][0], known[min(j + 1, len(known) - 1)][0]
            points[k] = known
    best = []
    vertices = []
    for k, known in enumerate(points):
        valued = known
        j = max(range(len(valued)), key=lambda i: valued[i][1])
        best.append(valued[j])
        if 0 < j < len(valued) - 1:
            (x0, y0), (x1, y1), (x2, y2) = valued[j - 1], valued[j], valued[j + 1]
            den = (x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0)
            if den != 0:
                x = x1 - 0.5 * ((x1 - x0) ** 2 * (y1 - y2) - (x1 - x2) ** 2 * (y1 - y0)) / den
                if x0 < x < x2 and x != x1:
                    vertices.append((k, x))
    if vertices:
        values = _sorted_call(evaluate, np.array([x for _k, x in vertices]))
        for (k, x), value in zip(vertices, values):
            if float(value) > best[k][1]:
                best[k] = (x, float(value))
    return [(float(x), float(value)) for x, value in best]


def _distinct(points: list[tuple[float, float]], eps: float) -> list[tuple[float, float]]:
    """Sorted points with those closer than *eps* to the previous one merged (the larger value kept): a
    point met again (a seed and a trial one rounding apart) must not be its own neighbour, which would
    shrink the bracket onto one side of the maximum."""
    out = [points[0]]
    for x, y in points[1:]:
        if x - out[-1][0] <= eps:
            if y > out[-1][1]:
                out[-1] = (x, y)
        else:
            out.append((x, y))
    return out


def _sorted_call(evaluate: Callable[[np.ndarray], np.ndarray], logf: np.ndarray) -> np.ndarray:
    """*evaluate* at ``exp(logf)``, called on the distinct frequencies in increasing order (as a spectrum's
    interpolation takes them), the values returned in *logf*'s order."""
    unique, inverse = np.unique(logf, return_inverse=True)
    return np.asarray(evaluate(np.exp(unique)), dtype=float).reshape(-1)[inverse.reshape(-1)]
