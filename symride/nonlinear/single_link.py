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
from typing import NamedTuple

import numpy as np

from .._derived import DerivedCache
from .._jit import njit
from ..analysis.frequency import modal_basis, receptance
from ..errors import LinearizationError
from ..numeric import NumericModel
from .branches import Branch
from .describing import C_EQ_MAX

__all__ = [
    "ROOT_SPAN",
    "ROOT_GRID",
    "SingleLinkSolution",
    "reference_damping",
    "reference_solutions",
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
    covering = basis.covering(w, *mats) if basis is not None and w.size >= 8 else None
    if covering is None:
        H = receptance(*mats, w / (2 * np.pi), method="direct")
        return H if rows is None else np.einsum("ri,fij->frj", rows, H)
    entry[1] = covering  # the range it was checked over, widened
    return covering.response(w, rows)


@njit(nogil=True)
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


@njit(nogil=True)
def _modulus_sq(U, wq, a_re, a_im, F, Cv, Ks, delta, c_max, c_ref):  # pragma: no cover - compiled
    """``|1 + (i w (c(U) - c_ref) + k(U)) a|^2`` of the single-link amplitude equation (Sherman-Morrison form)."""
    c, k = _link_coefficients(U, wq, F, Cv, Ks, delta, c_max)
    si = wq * (c - c_ref)
    re = 1.0 + k * a_re - si * a_im
    im = k * a_im + si * a_re
    return re * re + im * im


@njit(nogil=True, _nrt=False)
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
    """
    # one grid for every frequency: what depends on U alone (the stop's describing function, with its
    # asin and square root, and the two damping terms over w) is computed once per amplitude, and each
    # sample is then a few products with no division or library call.  rho > 1 is tested as
    # numer^2 > U^2 |1 + z a|^2 (no square root); the roots are those of log rho.  (No min, max or int
    # here: each is one more overload to compile on first use, 0.02 s apiece.)
    lr = math.log(ratio)
    for i in range(ug.size):
        u = u0 * math.exp(lr * i)
        ug[i] = u
        cu[i] = 8.0 * Cv * u / (3.0 * math.pi)  # c = w cu + cf / w below c_max
        cf[i] = 4.0 * F / (math.pi * u) if F > 0 else 0.0
        kg[i] = _link_coefficients(u, 1.0, 0.0, 0.0, Ks, delta, c_max)[1]  # the stop's k(U) alone
    count = 0
    for q in range(w.size):
        wq, ar, ai, nq = w[q], a_re[q], a_im[q], numer[q]
        inv_w = 1.0 / wq
        n2 = nq * nq
        i0, i1 = first[q], stop[q]
        # count the changes of rho > 1 along the grid, branch-free (unsigned indices: numba drops its
        # negative-index wraparound; 3x faster than signed ones); where there are several, sample again
        # and keep the intervals
        changes = 0
        prev = -1  # (no sample yet: the first is no change)
        for i in range(i0, i1):
            c = wq * cu[i] + cf[i] * inv_w
            if c > c_max:
                c = c_max
            si = wq * (c - c_ref)
            re = 1.0 + kg[i] * ar - si * ai
            im = kg[i] * ai + si * ar
            above = 1 if n2 > ug[i] * ug[i] * (re * re + im * im) else 0
            above_row[i] = above
            changes += (above != prev) & (prev >= 0)
            prev = above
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
            for _ in range(iterations):
                um = math.sqrt(ua * ub)
                if (n2 > um * um * _modulus_sq(um, wq, ar, ai, F, Cv, Ks, delta, c_max, c_ref)) == above_a:
                    ua = um
                else:
                    ub = um
            idx[count] = q
            amp[count] = math.sqrt(ua * ub)
            stab[count] = above_a
            c_out[count], k_out[count] = _link_coefficients(amp[count], wq, F, Cv, Ks, delta, c_max)
            count += 1
    return count


@njit(nogil=True, _nrt=False)
def _single_link_kernel(
    w, a_re, a_im, numer, F, Cv, Ks, delta, c_max, rtol, max_iter, c_ref, U_out, locked, stick, ok, c_out, k_out
):  # pragma: no cover - compiled
    """Per frequency: solve numer / |1 + (i w (c(U) - c_ref) + k(U)) a| = U (bracketed Illinois in log U).

    Fills *U_out* (zeros), *locked* and *stick* (False: locked by friction, sticking and slipping
    within each cycle), *ok* (True) and the link's coefficients at the solution *c_out*, *k_out*
    (c_max and 0 where friction holds it; zeros) that the caller allocates (no array is
    allocated in compiled code: each numpy constructor is one more overload to compile on first use,
    0.45 s of the two kernels' 2.3 s); returns the iteration count.
    """
    n = w.size
    iters = 0
    for q in range(n):
        wq = w[q]
        ar, ai, nq = a_re[q], a_im[q], numer[q]
        n2 = nq * nq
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
        fa = ln_n - 0.5 * math.log(max(m_lo, 1e-300)) - a
        fb = ln_n - 0.5 * math.log(max(m_hi, 1e-300)) - b
        side = 0
        u = hi
        c, k = _link_coefficients(hi, wq, F, Cv, Ks, delta, c_max)
        converged = False
        for it in range(max_iter):
            x = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
            u = math.exp(x)
            c, k = _link_coefficients(u, wq, F, Cv, Ks, delta, c_max)
            si = wq * (c - c_ref)
            re = 1.0 + k * ar - si * ai
            im = k * ai + si * ar
            fx = ln_n - 0.5 * math.log(max(re * re + im * im, 1e-300)) - x
            iters += 1
            if fx > 0:
                a, fa = x, fx
                if side == 1:
                    fb *= 0.5
                side = 1
            else:
                b, fb = x, fx
                if side == -1:
                    fa *= 0.5
                side = -1
            if abs(b - a) <= rtol or abs(fx) <= rtol:
                converged = True
                break
        ok[q] = converged
        U_out[q] = u
        c_out[q], k_out[q] = c, k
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
    branches: tuple  #: :class:`~symride.nonlinear.branches.Branch` of the jumps


def solve_single_link(
    num: NumericModel,
    nl,
    j_in: int,
    freqs_hz: np.ndarray,
    X0: np.ndarray,
    outputs: list,
    rows_q: np.ndarray,
    rows_q0: np.ndarray,
    rtol: float,
    max_iter: int,
    branches: bool = True,
    terms: tuple | None = None,
) -> SingleLinkSolution:
    """Harmonic linearization of a model with one nonlinear link (*nl*, a ``NonlinearLinks``).

    *terms* ``(F, Cv, Ks, delta)`` are the link's laws in the compiled describing function
    (:func:`single_link_terms`, which says whether every law of the link has its terms there).

    *freqs_hz* and *X0* (base displacement amplitude on input *j_in*) per frequency; *rows_q*,
    *rows_q0* the output rows of *outputs*.  With *branches* False no root scan runs (nor compiles):
    for a caller that only starts from the solution (the simulator's linearized start).
    """
    w = 2 * np.pi * freqs_hz
    g, g0 = nl.G[0], float(nl.G0[0, j_in])
    c_ref = reference_damping(num)
    P = reference_solutions(num, g, g0, j_in, c_ref, w, np.vstack([g[None, :], rows_q]))
    a_sm = P[:, 0, 0]
    num_sm = np.abs(P[:, 0, 1] - g0) * X0
    y_g, y_R = P[:, 1:, 0], P[:, 1:, 1] + rows_q0[None, :, j_in]
    n_f = w.size
    terms = single_link_terms(nl) if terms is None else terms
    if terms is None:
        raise LinearizationError(
            f"link {nl.names[0]!r} has laws without terms in the single-link kernel: the general path linearizes it"
        )
    laws = (*(float(x) for x in terms), C_EQ_MAX)
    a_re, a_im = a_sm.real.copy(), a_sm.imag.copy()
    U, c, k = np.zeros(n_f), np.zeros(n_f), np.zeros(n_f)
    locked, stick, ok = np.zeros(n_f, dtype=bool), np.zeros(n_f, dtype=bool), np.ones(n_f, dtype=bool)
    iters = _single_link_kernel(w, a_re, a_im, num_sm, *laws, rtol, max_iter, c_ref, U, locked, stick, ok, c, k)

    def outputs_at(q, cq, kq):
        # the same update for the outputs: with sigma = i w (c - c_ref) + k and b = g^T Z0^-1 R0,
        # y = y_R + sigma (g0 - b) / (1 + sigma a) y_g   (Z0 is complex symmetric)
        sigma = 1j * w[q] * (cq - c_ref) + kq
        return y_R[q] + (sigma * (g0 - P[q, 0, 1]) / (1.0 + sigma * a_sm[q]))[:, None] * y_g[q]

    found = ()
    if branches:
        # every root (a jump has three): they lie within a few times the solved amplitude (or the
        # linear one where friction holds the link)
        scale = np.where(U > 0, U, num_sm)
        floor = np.maximum(400.0 * laws[0] / (math.pi * w * C_EQ_MAX), scale / ROOT_SPAN)
        lo, hi = np.maximum(floor, 1e-300), np.maximum(scale * ROOT_SPAN, floor * 10)
        ratio = (ROOT_SPAN * ROOT_SPAN) ** (1.0 / (ROOT_GRID - 1))
        lr = math.log(ratio)
        # the grid is the absolute one, ratio^i: a frequency sees the same amplitudes whatever the other
        # frequencies of the call (anchored at the call's smallest amplitude, a frequency's roots depended on
        # its neighbours: the bounce seat's upper branch came and went at 1.92-1.93 Hz)
        u0 = math.exp(math.floor(math.log(float(lo.min())) / lr) * lr)
        n_grid = int(math.ceil(math.log(float(hi.max()) / u0) / lr)) + 2
        first = np.maximum(np.floor(np.log(lo / u0) / lr), 0).astype(np.uint64)
        stop = np.minimum(np.ceil(np.log(hi / u0) / lr) + 1, n_grid).astype(np.uint64)
        idx, ub, st = np.empty(4 * n_f, dtype=np.int64), np.empty(4 * n_f), np.empty(4 * n_f, dtype=bool)
        cb, kb = np.empty(4 * n_f), np.empty(4 * n_f)
        count = _single_link_roots(
            w,
            a_re,
            a_im,
            num_sm,
            *laws,
            c_ref,
            first,
            stop,
            u0,
            ratio,
            45,
            idx,
            ub,
            st,
            cb,
            kb,
            *np.empty((4, n_grid)),
            np.empty(n_grid, dtype=np.int64),
            np.empty(4),
            np.empty(4),
        )
        if count:
            q = idx[:count]
            Yb = np.abs(outputs_at(q, cb[:count], kb[:count]))
            found = tuple(
                Branch(fq, u, s, dict(zip(outputs, y)))  # (lists: no numpy scalar per field)
                for fq, u, s, y in zip(freqs_hz[q].tolist(), ub[:count].tolist(), st[:count].tolist(), Yb.tolist())
            )
    Y = outputs_at(slice(None), c, k)
    return SingleLinkSolution(U, c, k, locked, stick, ok, iters, Y, found)
