"""Harmonic linearization with one nonlinear link: the Sherman-Morrison form and its compiled kernels.

With one link carrying nonlinear laws (every bundled seat but ``seat_pitch``)
adding ``s g g^T`` (``s = i w c + k``) to the dynamic stiffness gives, by the
Sherman-Morrison formula, the link deflection per unit base displacement
``(b - g0) / (1 + s a)``, with ``a = g^T Z0^-1 g`` and ``b = g^T Z0^-1 R0``
from a reference system computed once per frequency.  The reference carries
a damping ``c_ref`` on the link (:func:`reference_damping`), so it stays
regular where the linear part alone is undamped; the update is exact for any
reference.  Its two responses, to a unit force along the link and to the
base, come from its modal expansion, built once per numeric model and input
and kept by the model, and are projected at once on the link and the
requested outputs.

Per frequency a compiled kernel then solves the amplitude equation
``rho(U) = numer / |1 + (i w (c(U) - c_ref) + k(U)) a| / U = 1`` (bracketed
Illinois in ``log U``), decides lock-up and stick-slip, and a second kernel
looks for every root of a jump on one amplitude grid shared by all
frequencies.  Kernels write into arrays the caller allocates: no numpy
constructor is compiled in them (each one is another overload to compile on
first use).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .._derived import DerivedCache
from .._jit import njit
from ..analysis.frequency import modal_basis, receptance
from ..numeric import NumericModel
from .branches import Branches
from .describing import C_EQ_MAX

__all__ = [
    "ROOT_SPAN",
    "ROOT_GRID",
    "SingleLinkPlan",
    "SingleLinkSolution",
    "reference_damping",
    "reference_solutions",
    "single_link_plan",
    "single_link_terms",
    "solve_single_link",
]

#: every root of the amplitude equation is looked for between 1/ROOT_SPAN and ROOT_SPAN times the
#: solved amplitude, on log-spaced amplitudes ROOT_GRID to that span (100 a decade: two roots closer than
#: 2.3 % in amplitude, near the fold where a jump's upper and middle branches meet, are one sign change
#: apart and missed; at 25 a decade the bounce seat's upper branch ended 0.02 Hz early and its maximum read
#: 10.3977 for 10.40905, converged from 50 a decade on), on the same absolute grid for every frequency
ROOT_SPAN = 20.0
ROOT_GRID = 264
#: the grid's ratio between neighbouring amplitudes, and its logarithm
RATIO = (ROOT_SPAN * ROOT_SPAN) ** (1.0 / (ROOT_GRID - 1))
LOG_RATIO = math.log(RATIO)
#: the reference damping of each numeric model, and its reference system's modal expansion per input
C_REF = DerivedCache("reference damping of numeric models", max_keys=1)
REFERENCES = DerivedCache("reference-system expansions of numeric models, per input")


def reference_damping(num: NumericModel) -> float:
    """The damping put on the nonlinear links of the reference system (regular where the linear part
    alone is undamped), N s/m; computed once per numeric model."""
    return C_REF.get(num, lambda: 0.2 * math.sqrt(float(np.max(np.diag(num.K))) * float(np.max(np.diag(num.M)))) + 1e-9)


def reference_solutions(
    num: NumericModel, g: np.ndarray, g0: float, j_in: int, c_ref: float, w: np.ndarray, rows: np.ndarray | None = None
) -> np.ndarray:
    """``(n_f, n_rows, 2)``: ``rows Z0^-1 g`` and ``rows Z0^-1 R0`` at every frequency *w* (rad/s).

    ``Z0 = K - w^2 M + i w (C + c_ref g g^T)`` is the dynamic stiffness with the reference damping on
    the link (deflection row *g*, base coefficient *g0* on input *j_in*) and ``R0 = Kf + i w (Cf +
    c_ref g g0^T)`` its input column: the receptance of a system with two inputs, a unit force along
    ``g`` and the base, seen through *rows* (``(n_rows, n)``; the coordinates when None).  Its modal
    expansion is built once per numeric model and input (:data:`REFERENCES`) and evaluated
    like the model's own frequency responses; the direct solve where the expansion does not hold.
    """

    def build():
        mats = (
            num.M,
            num.C + c_ref * np.outer(g, g),
            num.K,
            np.stack([np.zeros_like(g), num.Cf[:, j_in] + c_ref * g * g0], axis=1),
            np.stack([g, num.Kf[:, j_in]], axis=1),
        )
        return [mats, modal_basis(*mats)]

    entry = REFERENCES.get(num, build, key=j_in)
    mats, basis = entry
    covering = None
    if basis is not None and w.size >= 8:
        w_lo, w_hi = _extent(w)  # (numpy's min and max: 5 us of overhead)
        inside = basis.finite and basis.checked[0] <= w_lo and w_hi <= basis.checked[1]
        covering = basis if inside else basis.covering(w, *mats)
    if covering is None:
        H = receptance(*mats, w / (2 * np.pi), method="direct")
        return H if rows is None else np.einsum("ri,fij->frj", rows, H)
    entry[1] = covering  # the range it was checked over, widened
    return modal_rows(covering, w, rows)


@njit(nogil=True, _nrt=False, error_model="numpy")
def _extent(w):  # pragma: no cover - compiled
    """``(min(w), max(w))`` in one pass."""
    lo, hi = w[0], w[0]
    for x in w:
        lo, hi = min(lo, x), max(hi, x)
    return lo, hi


def modal_rows(basis, w: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
    """``basis.response(w, rows)`` (a :class:`~symride.analysis.frequency.ModalBasis`) evaluated by the
    compiled :func:`_modal_response`: ``(n_f, n_rows, m)`` complex, equal to it to rounding.

    The expansion's numpy evaluation costs 45 us at 500 frequencies for the two-mode bounce seat, most of
    it the overhead of its dozen array operations; this loop, 4 us.  (The linear commands keep the numpy
    one: they do not import numba.)
    """
    Q = basis._Q.reshape(basis.n, -1)
    if rows is not None:
        Q = np.asarray(rows, dtype=float) @ Q
    n_rows = Q.shape[0]
    out = np.empty((w.size, n_rows * basis.m), dtype=complex)
    _modal_response(
        np.ascontiguousarray(w, dtype=float),
        basis._s,
        basis._r,
        basis._real,
        np.ascontiguousarray(Q.reshape(n_rows * basis.m, -1)),
        out,
        np.empty((Q.shape[1] // basis.m, 2)),
    )
    return out.reshape(w.size, n_rows, basis.m)


@njit(nogil=True, _nrt=False, error_model="numpy")
def _modal_response(w, s, r, lam_real, Q, out, X):  # pragma: no cover - compiled
    """``out[q, o] = sum_j Q[o, j] X_j(w_q)``: a modal expansion's responses, its resolvents ``X`` those of
    ``ModalBasis._resolvents``: ``i w g``, ``g`` of the K pairs (``g = 1 / (s - w^2 + i r w)``), ``1 / (i w -
    l)`` of the real eigenvalues, the coefficients ``Q`` (``(n_out, 2K + R)``) real.  *X* ``(2K + R, 2)``:
    scratch, the resolvents of one frequency (real and imaginary parts), computed once for every output."""
    K = s.size
    for q in range(w.size):
        wq = w[q]
        for j in range(K):
            dr, di = s[j] - wq * wq, r[j] * wq
            inv = 1.0 / (dr * dr + di * di)
            g_re, g_im = dr * inv, -di * inv  # g = 1 / (dr + i di); i w g = -w g_im + i w g_re
            X[j, 0], X[j, 1] = -wq * g_im, wq * g_re
            X[K + j, 0], X[K + j, 1] = g_re, g_im
        for j in range(lam_real.size):
            inv = 1.0 / (lam_real[j] * lam_real[j] + wq * wq)  # 1 / (i w - l) = (-l - i w) / (l^2 + w^2)
            X[2 * K + j, 0], X[2 * K + j, 1] = -lam_real[j] * inv, -wq * inv
        for o in range(out.shape[1]):
            acc_re, acc_im = 0.0, 0.0  # (kept in locals, written once)
            for j in range(X.shape[0]):
                acc_re += Q[o, j] * X[j, 0]
                acc_im += Q[o, j] * X[j, 1]
            out[q, o] = complex(acc_re, acc_im)


@njit(nogil=True, error_model="numpy")
def _link_coefficients(U, wq, F, Cv, Ks, delta, c_max):  # pragma: no cover - compiled
    """``(c_eq, k_eq)`` of one link at amplitude U > 0: the describing functions for one value."""
    c = 8.0 * Cv * wq * U / (3.0 * math.pi)
    if F > 0:
        c += 4.0 * F / (math.pi * wq * U)
    if c > c_max:
        c = c_max
    k = 0.0
    if Ks > 0 and U > delta:
        r = delta / U
        k = Ks * (1.0 - (2.0 / math.pi) * (math.asin(r) + r * math.sqrt(1.0 - r * r)))
    return c, k


@njit(nogil=True, error_model="numpy")
def _modulus_sq(U, wq, a_re, a_im, F, Cv, Ks, delta, c_max, c_ref):  # pragma: no cover - compiled
    """``|1 + (i w (c(U) - c_ref) + k(U)) a|^2`` of the single-link amplitude equation (Sherman-Morrison form)."""
    c, k = _link_coefficients(U, wq, F, Cv, Ks, delta, c_max)
    si = wq * (c - c_ref)
    re = 1.0 + k * a_re - si * a_im
    im = k * a_im + si * a_re
    return re * re + im * im


@njit(nogil=True, _nrt=False, error_model="numpy")
def _sample(wq, inv_w, ar, ai, n2, c_max, c_ref, ug, cu, cf, kg, i):  # pragma: no cover - compiled
    """rho > 1 at grid point *i*, tested as ``numer^2 > U^2 |1 + z a|^2`` (1 or 0)."""
    c = min(wq * cu[i] + cf[i] * inv_w, c_max)
    si = wq * (c - c_ref)
    re = 1.0 + kg[i] * ar - si * ai
    im = kg[i] * ai + si * ar
    return 1 if n2 > ug[i] * ug[i] * (re * re + im * im) else 0


@njit(nogil=True, _nrt=False, error_model="numpy")
def _scan(wq, inv_w, ar, ai, n2, c_max, c_ref, ug, cu, cf, kg, i_from, i_to, above_row):  # pragma: no cover
    """:func:`_sample` at grid points *i_from* to *i_to* - 1 (unsigned, i_to > i_from), each into *above_row*;
    returns the changes between consecutive samples.

    Two loops without a branch or a carried value, which the compiler vectorizes: the samples, then their
    changes (one loop carrying the previous sample took 3x as long)."""
    for i in range(i_from, i_to):
        above_row[i] = _sample(wq, inv_w, ar, ai, n2, c_max, c_ref, ug, cu, cf, kg, i)
    changes = 0
    for i in range(i_from + np.uint64(1), i_to):
        changes += above_row[i] != above_row[i - np.uint64(1)]
    return changes


@njit(nogil=True, _nrt=False, error_model="numpy")
def _monotone_below_stops(wq, ar, ai, F, Cv, c_ref, u_first):  # pragma: no cover - compiled
    """Whether ``U^2 |1 + z(U) a|^2`` cannot decrease for U >= *u_first* while no stop is engaged (k = 0)
    and the damping is below its cap: then rho > 1 changes at most once there.

    With friction and orifice alone ``U (1 + z a) = alpha + beta U + gamma U^2`` (``alpha = i a 4F/pi``,
    ``beta = 1 - i a w c_ref``, ``gamma = i a w^2 8Cv/(3 pi)``), so the derivative of its squared modulus is
    ``2 (cf D + c1 U + 3 w^2 cu D U^2 + c3 U^3)`` with ``cf = 4F/pi``, ``cu = 8Cv/(3 pi)``, ``c1 = |beta|^2 +
    2 w^2 cu cf |a|^2``, ``c3 = 2 w^4 cu^2 |a|^2`` and ``D = -Im a - w c_ref |a|^2 = w v^H C v >= 0`` (``v =
    Z0^-1 g``: the damping of the linear part alone, which a passive model has).  It is >= 0 from *u_first*
    on when ``cf D + c1 u_first >= 0`` and ``3 w^2 cu D + c3 u_first >= 0`` (each grows with U): true for any
    passive model, and tested rather than assumed (D is a difference that rounds to either sign where the
    linear part has no damping).
    """
    cfp = 4.0 * F / math.pi
    cup = 8.0 * Cv / (3.0 * math.pi)
    a2 = ar * ar + ai * ai
    D = -ai - wq * c_ref * a2
    b_re, b_im = 1.0 + ai * wq * c_ref, -ar * wq * c_ref
    c1 = b_re * b_re + b_im * b_im + 2.0 * wq * wq * cup * cfp * a2
    c3 = 2.0 * (wq * wq) * (wq * wq) * cup * cup * a2
    return cfp * D + c1 * u_first >= 0.0 and 3.0 * wq * wq * cup * D + c3 * u_first >= 0.0


@njit(nogil=True, _nrt=False, error_model="numpy")
def _root_bounds(w, U, numer, F, c_max, span, lr, first, stop):  # pragma: no cover - compiled
    """The amplitude grid of :func:`_single_link_roots` for these frequencies: fills *first* and *stop*
    (unsigned) and returns ``(u0, n_grid)``.

    Every root (a jump has three) lies within *span* times the solved amplitude *U* (or the linear one,
    *numer*, where friction holds the link), above the floor of the one-root solver; the grid is the
    absolute one, ``u0 ratio^i`` with ``u0`` a power of the ratio (``lr = log ratio``): a frequency sees the
    same amplitudes whatever the other frequencies of the call (anchored at the call's smallest amplitude, a
    frequency's roots depended on its neighbours: the bounce seat's upper branch came and went at 1.92-1.93 Hz).
    """
    lo_min, hi_max = math.inf, 0.0
    for q in range(w.size):
        scale = U[q] if U[q] > 0 else numer[q]
        floor = max(400.0 * F / (math.pi * w[q] * c_max), scale / span)
        lo, hi = max(floor, 1e-300), max(scale * span, floor * 10)
        lo_min, hi_max = min(lo_min, lo), max(hi_max, hi)
    u0 = math.exp(math.floor(math.log(lo_min) / lr) * lr)
    n_grid = math.ceil(math.log(hi_max / u0) / lr) + 2
    for q in range(w.size):
        scale = U[q] if U[q] > 0 else numer[q]
        floor = max(400.0 * F / (math.pi * w[q] * c_max), scale / span)
        lo, hi = max(floor, 1e-300), max(scale * span, floor * 10)
        first[q] = max(math.floor(math.log(lo / u0) / lr), 0)
        stop[q] = min(math.ceil(math.log(hi / u0) / lr) + 1, n_grid)
    return u0, n_grid


@njit(nogil=True, _nrt=False, error_model="numpy")
def _refine(ua, ub, wq, ar, ai, n2, F, Cv, Ks, delta, c_max, c_ref, iterations):  # pragma: no cover - compiled
    """The root of ``h(U) = numer^2 - U^2 |1 + z(U) a|^2`` between grid neighbours *ua* < *ub* (h changes sign
    between them), to the last bits: Illinois on h (no exponential or logarithm; 6-9 steps where bisection
    in log U took 45, each one amplitude equation with a stop's arcsine), at most *iterations* steps.

    Bisection's result (the geometric midpoint of a bracket 6e-16 wide) and this one are the same crossing:
    they agree to 2e-14 on the bundled models (tests/test_single_link.py).
    """
    ha = n2 - ua * ua * _modulus_sq(ua, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)
    hb = n2 - ub * ub * _modulus_sq(ub, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)
    ta, tb = abs(ha), abs(hb)  # |h| at the ends (ha, hb are halved by the Illinois steps)
    side = 0
    for _ in range(iterations):
        x = (ua * hb - ub * ha) / (hb - ha)
        if not ua < x < ub:  # rounding at the last bits (or equal values): no point between the ends
            break
        hx = n2 - x * x * _modulus_sq(x, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)
        if hx == 0.0:
            return x
        if (hx > 0) == (ha > 0):
            ua, ha, ta = x, hx, abs(hx)
            if side == 1:
                hb *= 0.5
            side = 1
        else:
            ub, hb, tb = x, hx, abs(hx)
            if side == -1:
                ha *= 0.5
            side = -1
        if ub - ua <= 4e-16 * ub:
            break
    return ua if ta < tb else ub  # the end nearer the root


@njit(nogil=True, _nrt=False, error_model="numpy")
def _single_link_roots(
    w,
    a_re,
    a_im,
    numer,
    F,
    Cv,
    Ks,
    delta,
    c_max,
    c_ref,
    first,
    stop,
    u0,
    ratio,
    iterations,
    prune,
    idx,
    amp,
    stab,
    c_out,
    k_out,
    ug,
    cu,
    cf,
    kg,
    above_row,
    ua_s,
    ub_s,
):  # pragma: no cover - compiled
    """The roots of rho(U) = 1 at frequencies where it has several (a jump), per frequency.

    Samples rho > 1 on the amplitudes ``u0 ratio^i`` for i from ``first[q]`` to ``stop[q] - 1``
    (unsigned) at frequency q; where it changes more than once, refines every change by bisection in
    log U.  Fills (frequency index, U, stable, c_eq, k_eq) into *idx*, *amp*, *stab*, *c_out*,
    *k_out* (4 per frequency, allocated by the caller), stable where rho falls through 1 as U grows,
    and returns how many.  *ug*, *cu*, *cf*, *kg* (as long as the grid), *above_row* (as long, integers),
    *ua_s* and *ub_s* (4) are scratch space the caller allocates.

    With *prune*, the grid points below the stops, where rho > 1 changes at most once
    (:func:`_monotone_below_stops`), are sampled at their two ends only (not at all where no stop is
    engaged on the frequency's grid), those with a stop engaged one by one: the same count of changes,
    from a fifth of the samples; where it finds several, every point is sampled again as without it (the
    intervals the same).  (Counting the engaged points by bounds of ``|U (1 + z a)|^2`` over halved ranges
    took 875 bounds and 1500 samples for their 28 000 at 500 frequencies, but saved 4 us of 45 and cost a
    second of compilation on first use.)
    """
    # one grid for every frequency: what depends on U alone (the stop's describing function, with its
    # asin and square root, and the two damping terms over w) is computed once per amplitude, and each
    # sample is then a few products with no division or library call.  rho > 1 is tested as
    # numer^2 > U^2 |1 + z a|^2 (no square root); the roots are those of log rho.  (No min, max or int
    # here: each is one more overload to compile on first use, 0.02 s apiece.)
    lr = math.log(ratio)
    n_grid = np.uint64(ug.size)
    engaged = n_grid  # the first grid point with a stop engaged (k > 0); unsigned, as first and stop
    for i in range(ug.size):
        u = u0 * math.exp(lr * i)
        ug[i] = u
        cu[i] = 8.0 * Cv * u / (3.0 * math.pi)  # c = w cu + cf / w below c_max
        cf[i] = 4.0 * F / (math.pi * u) if F > 0 else 0.0
        kg[i] = _link_coefficients(u, 1.0, 0.0, 0.0, Ks, delta, c_max)[1]  # the stop's k(U) alone
        if kg[i] > 0 and engaged == n_grid:
            engaged = np.uint64(i)
    count = 0
    for q in range(w.size):
        wq, ar, ai, nq = w[q], a_re[q], a_im[q], numer[q]
        inv_w = 1.0 / wq
        n2 = nq * nq
        i0, i1 = first[q], stop[q]
        # count the changes of rho > 1 along the grid, branch-free (unsigned indices: numba drops its
        # negative-index wraparound; 3x faster than signed ones); where there are several, sample again
        # and keep the intervals
        full = True
        if prune and i1 > i0:
            i_a = engaged if engaged > i0 else i0  # [i0, i_a): no stop engaged; [i_a, i1): engaged
            if i_a > i1:
                i_a = i1
            if (
                i_a > i0
                and wq * cu[i_a - np.uint64(1)] + cf[i0] * inv_w <= c_max  # no damping capped below the stops
                and _monotone_below_stops(wq, ar, ai, F, Cv, c_ref, ug[i0])
            ):
                full = False
                if i1 <= i_a:
                    continue  # no stop engaged on the grid: one change at most, no jump
                above_0 = _sample(wq, inv_w, ar, ai, n2, c_max, c_ref, ug, cu, cf, kg, i0)
                above_row[i_a - np.uint64(1)] = _sample(
                    wq, inv_w, ar, ai, n2, c_max, c_ref, ug, cu, cf, kg, i_a - np.uint64(1)
                )  # fmt: skip
                changes = 1 if above_row[i_a - np.uint64(1)] != above_0 else 0  # below the stops: one at most
                # with a stop engaged: every point, from the last one below
                changes += _scan(wq, inv_w, ar, ai, n2, c_max, c_ref, ug, cu, cf, kg, i_a - np.uint64(1), i1, above_row)
                if changes >= 2:
                    full = True  # every point, for the intervals
        if full:
            changes = _scan(wq, inv_w, ar, ai, n2, c_max, c_ref, ug, cu, cf, kg, i0, i1, above_row) if i1 > i0 else 0
        if changes < 2:
            continue  # one root (the solver's) or none: no jump here
        found = 0
        for i in range(i0 + 1, i1):
            if above_row[i] != above_row[i - 1] and found < 4:
                ua_s[found], ub_s[found] = ug[i - 1], ug[i]
                found += 1
        for r in range(found):
            ua, ub = ua_s[r], ub_s[r]
            # the ends again with the amplitude equation itself (the grid's products round differently)
            above_a = n2 > ua * ua * _modulus_sq(ua, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)
            if above_a == (n2 > ub * ub * _modulus_sq(ub, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)):
                continue
            amp[count] = _refine(ua, ub, wq, ar, ai, n2, F, Cv, Ks, delta, c_max, c_ref, iterations)
            idx[count] = q
            stab[count] = above_a
            c_out[count], k_out[count] = _link_coefficients(amp[count], wq, F, Cv, Ks, delta, c_max)
            count += 1
    return count


@njit(nogil=True, _nrt=False, error_model="numpy")
def _prepare(P, block, ok):  # pragma: no cover - compiled
    """The one-root kernel's inputs from the reference solutions *P*: into *block* (``(11, n_f)``) the zeros
    of ``U``, ``c``, ``k`` (rows 0-2) and ``a = g^T Z0^-1 g`` (rows 3, 4: real and imaginary parts); *ok*
    all True.  (Row 5, the modulus of the deflection without the link's element, is numpy's: numba's
    complex ``abs`` rounds differently from numpy's in a third of the last bits.)"""
    for q in range(P.shape[0]):
        a = P[q, 0, 0]
        block[0, q] = 0.0
        block[1, q] = 0.0
        block[2, q] = 0.0
        block[3, q] = a.real
        block[4, q] = a.imag
        ok[q] = True


@njit(nogil=True, _nrt=False, error_model="numpy")
def _link_outputs(w, P, g0, c_ref, base, idx, c, k, Y):  # pragma: no cover - compiled
    """``Y[r]``: the outputs per unit base displacement at frequency ``idx[r]`` with the link's coefficients
    ``c[r]``, ``k[r]``, by the same update: with ``sigma = i w (c - c_ref) + k``, ``a = P[q, 0, 0]``, ``b =
    P[q, 0, 1]`` (``g^T Z0^-1 g``, ``g^T Z0^-1 R0``), ``y = P[q, 1:, 1] + base + sigma (g0 - b) / (1 + sigma a)
    P[q, 1:, 0]`` (Z0 is complex symmetric)."""
    for r in range(idx.size):
        q = idx[r]
        sigma = complex(k[r], w[q] * (c[r] - c_ref))
        factor = sigma * (g0 - P[q, 0, 1]) / (1.0 + sigma * P[q, 0, 0])
        for o in range(Y.shape[1]):
            Y[r, o] = (P[q, 1 + o, 1] + base[o]) + factor * P[q, 1 + o, 0]


#: frequencies whose Illinois iterations :func:`_single_link_kernel` interleaves: each iteration is one chain
#: of an exponential, a division and a logarithm (24 ns of latency); four independent chains overlap (8 ns each)
LANES = 4


@njit(nogil=True, _nrt=False, error_model="numpy")
def _single_link_kernel(
    w, a_re, a_im, numer, F, Cv, Ks, delta, c_max, rtol, max_iter, c_ref, U_out, locked, stick, ok, c_out, k_out,
    state, lanes,
):  # pragma: no cover - compiled  # fmt: skip
    """Per frequency: solve numer / |1 + (i w (c(U) - c_ref) + k(U)) a| = U (bracketed Illinois in log U).

    Fills *U_out* (zeros), *locked* and *stick* (False: locked by friction, sticking and slipping
    within each cycle), *ok* (True) and the link's coefficients at the solution *c_out*, *k_out*
    (c_max and 0 where friction holds it; zeros) that the caller allocates (no array is
    allocated in compiled code: each numpy constructor is one more overload to compile on first use,
    0.45 s of the two kernels' 2.3 s); returns the iteration count.  *state* ``(5, n_f)`` and *lanes*
    ``(LANES,)`` (integers) are scratch space.

    The brackets are found frequency by frequency; the Illinois iterations of :data:`LANES` frequencies then
    run interleaved, a frequency taking the next one's place in its lane when it converges: each frequency
    takes the same steps as alone (the same arithmetic; the updates written as selections, no branch to
    mispredict), in a quarter of the latency.
    """
    n = w.size
    iters = 0
    xa, xb, fa_s, fb_s, ln_s = state[0], state[1], state[2], state[3], state[4]
    for q in range(n):
        wq = w[q]
        ar, ai, nq = a_re[q], a_im[q], numer[q]
        n2 = nq * nq
        ln_s[q] = math.nan  # no iteration here (locked, sticking and slipping)
        # bracket: rho(U) > 1 tested as numer^2 > U^2 |1 + z a|^2 (no square root, no division); the
        # moduli kept for log rho at the ends.  (Direct calls, not a closure: numba types a closure per
        # loop and compiles it far more slowly.)
        hi = max(nq, 1e-300) * 2.0
        m_hi = _modulus_sq(hi, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)
        for _ in range(200):
            if n2 < hi * hi * m_hi:
                break
            hi *= 4.0
            m_hi = _modulus_sq(hi, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)
        floor = max(400.0 * F / (math.pi * wq * c_max), hi * 1e-14)
        lo = hi * 0.25
        m_lo = _modulus_sq(lo, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)
        if (
            n2 < lo * lo * m_lo
            and lo <= delta  # no stop engaged from the floor to lo
            and 8.0 * Cv * wq * lo / (3.0 * math.pi) + 4.0 * F / (math.pi * wq * floor) <= c_max  # nor the cap
            and _monotone_below_stops(wq, ar, ai, F, Cv, c_ref, floor)
        ):
            # U^2 |1 + z a|^2 cannot decrease from the floor to lo: the search down to the floor finds no
            # root there if the floor has none (the locked frequencies' five samples, one)
            m_floor = _modulus_sq(floor, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)
            if n2 < floor * floor * m_floor:
                lo, m_lo = floor, m_floor
        while n2 < lo * lo * m_lo and lo > floor * 1.0001:
            lo = max(lo * 0.1, floor)
            m_lo = _modulus_sq(lo, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)
        if n2 < lo * lo * m_lo:
            if F > 0:
                # no sliding root: friction holds the link only while the force it carries rigid (c_max,
                # no stop engaged) stays within F; above, it sticks and slips (the rigid response reported)
                si = wq * (c_max - c_ref)
                re, im = 1.0 - si * ai, si * ar
                if c_max * wq * nq / math.sqrt(re * re + im * im) > F * (1.0 + 1e-9):
                    stick[q] = True
                else:
                    locked[q] = True
                c_out[q] = c_max
            continue
        # Illinois on log rho = log numer - log |1 + z a| - log U in x = log U: one exp and one log
        # per step; the coefficients of the last step are the solution's
        ln_n = math.log(max(nq, 1e-300))
        a = math.log(lo)
        b = math.log(hi)
        xa[q], xb[q] = a, b
        fa_s[q] = ln_n - 0.5 * math.log(max(m_lo, 1e-300)) - a
        fb_s[q] = ln_n - 0.5 * math.log(max(m_hi, 1e-300)) - b
        ln_s[q] = ln_n
        ok[q] = False
        U_out[q] = hi
        c_out[q], k_out[q] = _link_coefficients(hi, wq, F, Cv, Ks, delta, c_max)
    if max_iter <= 0:
        return iters
    # the lanes: lanes[l] the frequency q in lane l (-1: none) and, packed above it, its steps taken and the
    # side of its last step: (steps * 4 + side + 1) << 32 | q; its bracket and values in xa, xb, fa_s, fb_s
    nxt = 0
    active = 0
    for l in range(lanes.size):
        while nxt < n and math.isnan(ln_s[nxt]):
            nxt += 1
        if nxt < n:
            lanes[l] = (1 << 32) | nxt  # no step yet, side 0
            nxt += 1
            active += 1
        else:
            lanes[l] = -1
    while active > 0:
        for l in range(lanes.size):
            code = lanes[l]
            if code < 0:
                continue
            q = code & 0xFFFFFFFF
            packed = code >> 32
            side = (packed & 3) - 1
            it = packed >> 2
            wq, ar, ai = w[q], a_re[q], a_im[q]
            a, b, fa, fb = xa[q], xb[q], fa_s[q], fb_s[q]
            x = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
            u = math.exp(x)
            c, k = _link_coefficients(u, wq, F, Cv, Ks, delta, c_max)
            si = wq * (c - c_ref)
            re = 1.0 + k * ar - si * ai
            im = k * ai + si * ar
            fx = ln_s[q] - 0.5 * math.log(max(re * re + im * im, 1e-300)) - x
            iters += 1
            it += 1
            pos = fx > 0
            xa[q] = x if pos else a
            fa_s[q] = fx if pos else (fa * 0.5 if side == -1 else fa)
            xb[q] = b if pos else x
            fb_s[q] = (fb * 0.5 if side == 1 else fb) if pos else fx
            side = 1 if pos else -1
            a_new, b_new = xa[q], xb[q]
            converged = abs(b_new - a_new) <= rtol or abs(fx) <= rtol
            if converged or it >= max_iter:
                ok[q] = converged
                U_out[q] = u
                c_out[q], k_out[q] = c, k
                while nxt < n and math.isnan(ln_s[nxt]):
                    nxt += 1
                if nxt < n:
                    lanes[l] = (1 << 32) | nxt
                    nxt += 1
                else:
                    lanes[l] = -1
                    active -= 1
            else:
                lanes[l] = ((it * 4 + side + 1) << 32) | q
    return iters


def single_link_terms(nl) -> tuple[float, float, float, float] | None:
    """``(F, Cv, Ks, delta)`` of the one nonlinear link of *nl* (a ``NonlinearLinks``) for the compiled
    kernels, the sums of its laws' :meth:`~symride.laws.LawPhysics.single_link_terms`, or None when a law of
    it has none (the general path linearizes it)."""
    F = Cv = Ks = 0.0
    delta = math.inf
    for p in nl.physics[0]:
        terms = p.single_link_terms()
        if terms is None:
            return None
        F += terms.get("F", 0.0)
        Cv += terms.get("Cv", 0.0)
        if "Ks" in terms:
            Ks, delta = terms["Ks"], terms["delta"]
    return F, Cv, Ks, delta


class SingleLinkSolution(NamedTuple):
    """What :func:`solve_single_link` returns, per frequency (``(n_f,)`` arrays unless stated)."""

    U: np.ndarray  #: deflection amplitude of the link (0 where friction holds it)
    c: np.ndarray  #: equivalent damping (c_max where friction holds it)
    k: np.ndarray  #: equivalent stiffness
    locked: np.ndarray  #: friction locks the link
    stick_slip: np.ndarray  #: the link sticks and slips within each cycle (rigid response reported)
    converged: np.ndarray
    iterations: int
    Y: np.ndarray  #: ``(n_f, n_out)`` complex outputs per unit base displacement
    branches: Sequence  #: :class:`~symride.nonlinear.branches.Branches` of the jumps (or ``()``)


class SingleLinkPlan:
    """What every harmonic linearization of one numeric model, input and outputs shares, built once
    (:func:`single_link_plan`): the link's row and base coefficient, the reference damping, the rows the
    reference system is seen through (the link's, then the outputs'), the outputs' base coefficients, the
    link's terms in the compiled describing function, and the reference expansion's coefficients folded
    into those rows (for the expansion it was folded for: refolded when a wider range replaces it).

    It refers to no model (a :class:`~symride._derived.DerivedCache` value must not)."""

    __slots__ = ("g", "g0", "j_in", "c_ref", "rows", "base", "laws", "outputs", "n_out", "_basis", "_Q")

    def __init__(self, num: NumericModel, nl, j_in: int, outputs: list, terms: tuple):
        rows_q, rows_q0 = num.output_rows(outputs)
        self.g, self.g0, self.j_in = nl.G[0], float(nl.G0[0, j_in]), j_in
        self.c_ref = reference_damping(num)
        self.rows = np.empty((1 + rows_q.shape[0], self.g.size))
        self.rows[0], self.rows[1:] = self.g, rows_q
        self.base = np.ascontiguousarray(rows_q0[:, j_in], dtype=float)
        self.laws = (*(float(x) for x in terms), C_EQ_MAX)
        self.outputs, self.n_out = list(outputs), rows_q.shape[0]
        self._basis = self._Q = None

    def reference(self, num: NumericModel, w: np.ndarray) -> np.ndarray:
        """``(n_f, 1 + n_out, 2)`` complex: :func:`reference_solutions` through :attr:`rows`, C-contiguous."""
        entry = REFERENCES.peek(num, self.j_in)
        basis = None if entry is None else entry[1]
        if basis is None or w.size < 8 or not basis.finite:
            return np.ascontiguousarray(reference_solutions(num, self.g, self.g0, self.j_in, self.c_ref, w, self.rows))
        w_lo, w_hi = _extent(w)
        if not (basis.checked[0] <= w_lo and w_hi <= basis.checked[1]):
            return np.ascontiguousarray(reference_solutions(num, self.g, self.g0, self.j_in, self.c_ref, w, self.rows))
        if basis is not self._basis:  # (the expansion a wider check replaced: fold the rows again)
            Q = self.rows @ basis._Q.reshape(basis.n, -1)
            self._Q, self._basis = np.ascontiguousarray(Q.reshape(Q.shape[0] * basis.m, -1)), basis
        out = np.empty((w.size, self.rows.shape[0] * basis.m), dtype=complex)
        _modal_response(w, basis._s, basis._r, basis._real, self._Q, out, np.empty((self._Q.shape[1], 2)))
        return out.reshape(w.size, self.rows.shape[0], basis.m)


#: the :class:`SingleLinkPlan` of each numeric model, per input and outputs
PLANS = DerivedCache("single-link plans of numeric models, per input and outputs", max_keys=16)


def single_link_plan(num: NumericModel, nl, j_in: int, outputs: list, terms: tuple) -> SingleLinkPlan:
    """The :class:`SingleLinkPlan` of *num* (its ``NonlinearLinks`` *nl*, one link with *terms*), input
    *j_in* and *outputs*, built once (kept in :data:`PLANS`; an unknown output raises ``KeyError`` from
    :meth:`NumericModel.output_rows`, and nothing is kept)."""
    return PLANS.get(num, lambda: SingleLinkPlan(num, nl, j_in, outputs, terms), key=(j_in, *outputs))


def solve_single_link(
    num: NumericModel,
    plan: SingleLinkPlan,
    freqs_hz: np.ndarray,
    w: np.ndarray,
    X0: np.ndarray,
    rtol: float,
    max_iter: int,
    branches: bool = True,
) -> SingleLinkSolution:
    """Harmonic linearization of a model with one nonlinear link, by its :class:`SingleLinkPlan` *plan*
    (:func:`single_link_plan`: the input, the outputs and the link's terms in the compiled describing
    function).

    *freqs_hz*, their angular frequencies *w* and *X0* (base displacement amplitude on the plan's input)
    per frequency.  With *branches* False no root scan runs (nor compiles): for a caller that only starts
    from the solution (the simulator's linearized start).
    """
    P = plan.reference(num, w)
    n_f = w.size
    g0, c_ref, laws = plan.g0, plan.c_ref, plan.laws
    block = np.empty((11, n_f))  # U, c, k, a_re, a_im, numer, then the kernel's scratch
    flags = np.zeros((3, n_f), dtype=bool)  # locked, stick-slip, converged
    _prepare(P, block, flags[2])
    np.multiply(np.abs(P[:, 0, 1] - g0), X0, out=block[5])
    iters = _single_link_kernel(
        w, block[3], block[4], block[5], *laws, rtol, max_iter, c_ref, block[0], flags[0], flags[1], flags[2],
        block[1], block[2], block[6:], np.empty(LANES, dtype=np.int64),
    )  # fmt: skip
    Y = np.empty((n_f, plan.n_out), dtype=complex)
    _link_outputs(w, P, g0, c_ref, plan.base, np.arange(n_f), block[1], block[2], Y)
    found = ()
    if branches:
        first_stop = np.empty((2, n_f), dtype=np.uint64)
        bounds = _root_bounds(w, block[0], block[5], laws[0], C_EQ_MAX, ROOT_SPAN, LOG_RATIO, *first_stop)
        found = _every_root(w, block, laws, c_ref, first_stop, bounds, RATIO, P, g0, plan.base, freqs_hz, plan.outputs)
    return SingleLinkSolution(block[0], block[1], block[2], flags[0], flags[1], flags[2], iters, Y, found)


def _every_root(w, block, laws, c_ref, first_stop, bounds, ratio, P, g0, base, freqs_hz, outputs, prune=True):
    """The :class:`~symride.nonlinear.branches.Branches` of every root where there are several (a jump):
    :func:`_single_link_roots` on the grid :func:`_single_link_solve` set up, and the outputs at each root."""
    n_f = w.size
    u0, n_grid = float(bounds[0]), int(bounds[1])
    idx, st, found = np.empty(4 * n_f, dtype=np.int64), np.empty(4 * n_f, dtype=bool), np.empty((3, 4 * n_f))
    scratch = np.empty((4, n_grid))
    count = _single_link_roots(
        w, block[3], block[4], block[5], *laws, c_ref, first_stop[0], first_stop[1], u0, ratio, 45, prune, idx,
        found[0], st, found[1], found[2], scratch[0], scratch[1], scratch[2], scratch[3],
        np.empty(n_grid, dtype=np.int64), np.empty(4), np.empty(4),
    )  # fmt: skip
    if not count:
        return ()
    Yb = np.empty((count, base.size), dtype=complex)
    _link_outputs(w, P, g0, c_ref, base, idx[:count], found[1, :count], found[2, :count], Yb)
    return Branches(freqs_hz[idx[:count]], found[0, :count], st[:count], np.abs(Yb), outputs)
