"""Compiled kernels of a design problem's evaluation plan (:mod:`symride.design.plan`).

Small models (a seat: two coordinates, one input, one nonlinear link) are solved frequency by frequency
by complex Gaussian elimination with partial pivoting, in arrays the caller allocates: no numpy
constructor is compiled in a kernel, no reference counting (``_nrt=False``).  The same responses as the
checked modal expansion the general path evaluates, to rounding.
"""

from __future__ import annotations

import math

from .._jit import njit

__all__ = [
    "base_terms",
    "base_terms_2",
    "output_responses",
    "quadratic_forms",
    "link_spectra",
    "gaussian_fixed_point",
    "tabulated_psd",
    "zoom_tabulated",
    "base_terms_2_auto",
    "LAW_COULOMB",
    "LAW_ORIFICE",
    "LAW_STOP",
]


@njit(nogil=True, _nrt=False, error_model="numpy", inline="always")
def _reciprocal(z):
    d = z.real * z.real + z.imag * z.imag
    return complex(z.real / d, -z.imag / d)


@njit(nogil=True, _nrt=False, error_model="numpy")
def _solve(Z, R, n, ncols):
    """Overwrite ``R[:n, :ncols]`` with ``Z^-1 R`` (``Z`` overwritten) by Gaussian elimination with partial
    pivoting (on ``|Re| + |Im|``); False when a pivot is zero."""
    for j in range(n):
        p = j
        best = abs(Z[j, j].real) + abs(Z[j, j].imag)
        for i in range(j + 1, n):
            a = abs(Z[i, j].real) + abs(Z[i, j].imag)
            if a > best:
                best, p = a, i
        if best == 0.0:
            return False
        if p != j:
            for t in range(n):
                Z[j, t], Z[p, t] = Z[p, t], Z[j, t]
            for t in range(ncols):
                R[j, t], R[p, t] = R[p, t], R[j, t]
        inv = _reciprocal(Z[j, j])
        Z[j, j] = inv
        for i in range(j + 1, n):
            fac = Z[i, j] * inv
            for t in range(j + 1, n):
                Z[i, t] -= fac * Z[j, t]
            for t in range(ncols):
                R[i, t] -= fac * R[j, t]
    for j in range(n - 1, -1, -1):
        inv = Z[j, j]
        for t in range(ncols):
            s = R[j, t]
            for i in range(j + 1, n):
                s -= Z[j, i] * R[i, t]
            R[j, t] = s * inv
    return True


@njit(nogil=True, _nrt=False, error_model="numpy")
def _solve2(Z, R, ncols):
    """:func:`_solve` of a 2 x 2 system by Cramer's rule (half the work of the elimination)."""
    det = Z[0, 0] * Z[1, 1] - Z[0, 1] * Z[1, 0]
    if det.real == 0.0 and det.imag == 0.0:
        return False
    inv = _reciprocal(det)
    for t in range(ncols):
        r0, r1 = R[0, t], R[1, t]
        R[0, t] = (Z[1, 1] * r0 - Z[0, 1] * r1) * inv
        R[1, t] = (Z[0, 0] * r1 - Z[1, 0] * r0) * inv
    return True


@njit(nogil=True, _nrt=False, error_model="numpy")
def _dynamic_stiffness(M, C, K, w, Z, n):
    for i in range(n):
        for j in range(n):
            Z[i, j] = complex(K[i, j] - w * w * M[i, j], w * C[i, j])


@njit(nogil=True, _nrt=False, error_model="numpy")
def base_terms(M, C, K, Cf, Kf, G, G0, w, Z, R, A, D0):
    """The links' mutual receptance ``A = G Z0^-1 G^T`` (n_f, L, L) and their deflections per unit base
    acceleration ``D0`` (n_f, L, m) of the model ``(M, C, K, Cf, Kf)`` at *w* (rad/s), as
    :func:`symride.nonlinear.eqlin._base_deflections`; *Z* ``(n, n)`` and *R* ``(n, L + m)`` complex work
    arrays.  Returns False when the dynamic stiffness is singular at a frequency (nothing else is
    meaningful then)."""
    n, L, m = M.shape[0], G.shape[0], Kf.shape[1]
    for f in range(w.size):
        wf = w[f]
        _dynamic_stiffness(M, C, K, wf, Z, n)
        for i in range(n):
            for l in range(L):
                R[i, l] = G[l, i]
            for j in range(m):
                R[i, L + j] = complex(Kf[i, j], wf * Cf[i, j])
        if not (_solve2(Z, R, L + m) if n == 2 else _solve(Z, R, n, L + m)):
            return False
        for l in range(L):
            for j in range(L + m):
                s = 0j
                for i in range(n):
                    s += G[l, i] * R[i, j]
                if j < L:
                    A[f, l, j] = s
                else:
                    D0[f, l, j - L] = (s - G0[l, j - L]) / (-(wf * wf))
    return True


@njit(nogil=True, _nrt=False, error_model="numpy")
def base_terms_2(M, C, K, Cf, Kf, G, G0, w, ar, ai, D0):
    """:func:`base_terms` of a model with two coordinates and one link (a seat), by Cramer's rule in
    scalars: ``A = ar + i ai`` (n_f,), ``D0`` (n_f, m)."""
    m = Kf.shape[1]
    g0, g1 = G[0, 0], G[0, 1]
    for f in range(w.size):
        wf = w[f]
        w2 = wf * wf
        z00 = complex(K[0, 0] - w2 * M[0, 0], wf * C[0, 0])
        z01 = complex(K[0, 1] - w2 * M[0, 1], wf * C[0, 1])
        z10 = complex(K[1, 0] - w2 * M[1, 0], wf * C[1, 0])
        z11 = complex(K[1, 1] - w2 * M[1, 1], wf * C[1, 1])
        det = z00 * z11 - z01 * z10
        if det.real == 0.0 and det.imag == 0.0:
            return False
        inv = _reciprocal(det)
        # G Z^-1 = [g0, g1] adj(Z) / det
        h0 = (g0 * z11 - g1 * z10) * inv
        h1 = (g1 * z00 - g0 * z01) * inv
        a = h0 * g0 + h1 * g1
        ar[f] = a.real
        ai[f] = a.imag
        for j in range(m):
            s = h0 * complex(Kf[0, j], wf * Cf[0, j]) + h1 * complex(Kf[1, j], wf * Cf[1, j])
            D0[f, j] = (s - G0[0, j]) / (-w2)
    return True


@njit(nogil=True, _nrt=False, error_model="numpy")
def output_responses(M, C, K, Cf, Kf, rows_q, rows_q0, w, Z, R, H):
    """Outputs ``y = rows_q . q + rows_q0 . q0`` per unit input (n_f, n_out, m) of the model at *w* (rad/s)
    (*Z*, *R* ``(n, m)`` complex work arrays); False when the dynamic stiffness is singular."""
    n, m, n_out = M.shape[0], Kf.shape[1], rows_q.shape[0]
    for f in range(w.size):
        wf = w[f]
        _dynamic_stiffness(M, C, K, wf, Z, n)
        for i in range(n):
            for j in range(m):
                R[i, j] = complex(Kf[i, j], wf * Cf[i, j])
        if not (_solve2(Z, R, m) if n == 2 else _solve(Z, R, n, m)):
            return False
        for o in range(n_out):
            for j in range(m):
                s = complex(rows_q0[o, j], 0.0)
                for i in range(n):
                    s += rows_q[o, i] * R[i, j]
                H[f, o, j] = s
    return True


@njit(nogil=True, _nrt=False, error_model="numpy")
def quadratic_forms(H, S, scale, out):
    """``out[f, o] = scale[f] Re(H[f, o] S[f] H[f, o]^H)``: auto-spectra of responses *H* (n_f, n_out, m)
    under the input matrix *S* (n_f, m, m)."""
    n_out, m = H.shape[1], H.shape[2]
    for f in range(H.shape[0]):
        for o in range(n_out):
            s = 0.0
            for j in range(m):
                hj = H[f, o, j]
                for k in range(m):
                    p = hj * S[f, j, k] * H[f, o, k].conjugate()
                    s += p.real
            out[f, o] = scale[f] * s


@njit(nogil=True, _nrt=False, error_model="numpy")
def link_spectra(q0, ar, ai, w, c, k, P):
    """The deflection spectrum ``P[f] = q0 / |1 + A (k + i w c)|^2`` of one link carrying ``(c, k)``, with
    ``q0`` its deflection's auto-spectrum without them and ``A = ar + i ai`` its receptance (the
    push-through identity); a loop without a reduction, so that it vectorizes."""
    for f in range(w.size):
        wc = w[f] * c
        re = 1.0 + ar[f] * k - ai[f] * wc
        im = ai[f] * k + ar[f] * wc
        P[f] = q0[f] / (re * re + im * im)


#: the laws whose Gaussian linearization :func:`gaussian_fixed_point` evaluates (LawPhysics classes' codes)
LAW_COULOMB, LAW_ORIFICE, LAW_STOP = 1, 2, 3
_SQRT_2_PI = math.sqrt(2.0 / math.pi)
_EPS = 2.220446049250313e-16


@njit(nogil=True, _nrt=False, error_model="numpy")
def _slopes(q0, ar, ai, w, weights, weights_rate, kinds, params, c, k, c_max, P, out):
    """The coefficients ``out[0:2]`` the model linearized with ``(c, k)`` asks for, and its deflection
    variance ``out[2]`` (the map :func:`symride.nonlinear.gaussian._gaussian_coefficients` iterates)."""
    link_spectra(q0, ar, ai, w, c, k, P)
    var_d, var_v = 0.0, 0.0
    for f in range(w.size):
        var_d += weights[f] * P[f]
        var_v += weights_rate[f] * P[f]
    s_d, s_v = math.sqrt(max(var_d, 1e-300)), math.sqrt(max(var_v, 1e-300))
    c_new, k_new = 0.0, 0.0
    for j in range(kinds.size):
        if kinds[j] == LAW_COULOMB:
            c_new += params[j, 0] * _SQRT_2_PI / s_v
        elif kinds[j] == LAW_ORIFICE:
            c_new += 2 * _SQRT_2_PI * params[j, 0] * s_v
        else:
            z = params[j, 1] / 2 / s_d
            k_new += params[j, 0] * math.erfc(z / math.sqrt(2.0))
    out[0], out[1], out[2] = min(c_new, c_max), k_new, var_d


@njit(nogil=True, _nrt=False, error_model="numpy", inline="always")
def _log_c(c):
    return math.log(max(c, 1e-300))


@njit(nogil=True, _nrt=False, error_model="numpy")
def _min_norm_solve(dR, d, r, gamma, X):
    """``gamma[:d]`` = the minimum-norm least-squares solution of ``dR[:, :d] gamma = r`` (*dR* 2 x depth), as
    ``numpy.linalg.lstsq(..., rcond=None)``: singular values at most ``eps max(2, d)`` of the largest count as
    zero.  The SVD by one-sided Jacobi rotations of the two columns of ``X = dR^T`` (accurate to the small
    singular values' own size)."""
    for i in range(d):
        X[i, 0], X[i, 1] = dR[0, i], dR[1, i]
    v00, v01, v10, v11 = 1.0, 0.0, 0.0, 1.0
    for _sweep in range(8):
        a = b = g = 0.0
        for i in range(d):
            a += X[i, 0] * X[i, 0]
            b += X[i, 1] * X[i, 1]
            g += X[i, 0] * X[i, 1]
        if g == 0.0 or abs(g) <= _EPS * math.sqrt(a * b):
            break
        zeta = (b - a) / (2 * g)
        t = (1.0 if zeta >= 0 else -1.0) / (abs(zeta) + math.sqrt(1 + zeta * zeta))
        cs = 1 / math.sqrt(1 + t * t)
        sn = cs * t
        for i in range(d):
            x0, x1 = X[i, 0], X[i, 1]
            X[i, 0], X[i, 1] = cs * x0 - sn * x1, sn * x0 + cs * x1
        v00, v01, v10, v11 = cs * v00 - sn * v01, sn * v00 + cs * v01, cs * v10 - sn * v11, sn * v10 + cs * v11
    s0 = s1 = 0.0
    for i in range(d):
        s0 += X[i, 0] * X[i, 0]
        s1 += X[i, 1] * X[i, 1]
    s0, s1 = math.sqrt(s0), math.sqrt(s1)
    cut = _EPS * max(2, d) * max(s0, s1)
    # X = U S V^T -> dR = V S U^T, pinv(dR) r = U S^-1 V^T r; V's columns are (v00, v10) and (v01, v11)
    p0 = (v00 * r[0] + v10 * r[1]) / s0 if s0 > cut else 0.0
    p1 = (v01 * r[0] + v11 * r[1]) / s1 if s1 > cut else 0.0
    for i in range(d):
        gamma[i] = (X[i, 0] / s0 if s0 > cut else 0.0) * p0 + (X[i, 1] / s1 if s1 > cut else 0.0) * p1


@njit(nogil=True, _nrt=False, error_model="numpy")
def gaussian_fixed_point(
    q0,
    ar,
    ai,
    w,
    weights,
    weights_rate,
    kinds,
    params,
    k_scale,
    rtol,
    max_iter,
    start,
    c_max,
    P,
    dY,
    dR,
    X,
    sl,
    r,
    gamma,
    out,
):
    """The Gaussian fixed point of one link, as :func:`symride.nonlinear.gaussian._gaussian_coefficients`
    iterates it (Anderson mixing of depth ``dY.shape[1]`` in ``(log c, k)``, safeguarded), with the
    variances of :func:`link_spectra` and the laws *kinds* compiled (:data:`LAW_COULOMB`: ``params[j, 0]``
    the force; :data:`LAW_ORIFICE`: the coefficient; :data:`LAW_STOP`: stiffness and travel).  From
    ``start[:2]`` ``(c, k)`` when ``start[2]`` is 1, else from the coefficients the model without them asks
    for.  Work arrays: *P* (n_f,), *dY*, *dR* (2, depth), *X* (depth, 2), *sl* (3,), *r* (2,), *gamma*
    (depth,).  ``out`` = ``[c, k, var_d, converged, iterations, best residual, best c, best k]``; not
    converged in *max_iter* iterations (Powell's method then takes over, in Python) leaves ``out[3] = 0``."""
    depth = dY.shape[1]
    if start[2] == 1.0:
        c, k = start[0], start[1]
    else:
        _slopes(q0, ar, ai, w, weights, weights_rate, kinds, params, 0.0, 0.0, c_max, P, sl)
        c, k = sl[0], sl[1]
    best_res, best_c, best_k = math.inf, c, k
    n_hist, have_prev = 0, False
    py0 = py1 = pr0 = pr1 = 0.0
    converged = False
    it = 2
    while it <= max_iter:
        _slopes(q0, ar, ai, w, weights, weights_rate, kinds, params, c, k, c_max, P, sl)
        c_new, k_new = sl[0], sl[1]
        res_c = abs(_log_c(c_new) - _log_c(c)) if c_new > 1e-12 else 0.0
        res = max(res_c, abs(k_new - k) / k_scale)
        if res <= rtol:
            c, k, converged = c_new, k_new, True
            break
        if res < best_res:
            best_res, best_c, best_k = res, c, k
        y0, y1 = _log_c(c), k
        r0, r1 = _log_c(c_new) - y0, k_new - y1
        if have_prev and math.sqrt(r0 * r0 + r1 * r1) > math.sqrt(pr0 * pr0 + pr1 * pr1):
            n_hist, have_prev = 0, False
            n0, n1 = y0 + 0.5 * r0, y1 + 0.5 * r1
        else:
            if have_prev:
                if n_hist == depth:
                    for j in range(depth - 1):
                        dY[0, j], dY[1, j] = dY[0, j + 1], dY[1, j + 1]
                        dR[0, j], dR[1, j] = dR[0, j + 1], dR[1, j + 1]
                    n_hist -= 1
                dY[0, n_hist], dY[1, n_hist] = y0 - py0, y1 - py1
                dR[0, n_hist], dR[1, n_hist] = r0 - pr0, r1 - pr1
                n_hist += 1
            py0, py1, pr0, pr1, have_prev = y0, y1, r0, r1, True
            if n_hist == 0:
                n0, n1 = y0 + 0.5 * r0, y1 + 0.5 * r1
            else:
                r[0], r[1] = r0, r1
                _min_norm_solve(dR, n_hist, r, gamma, X)
                n0, n1 = y0 + r0, y1 + r1
                for j in range(n_hist):
                    n0 -= (dY[0, j] + dR[0, j]) * gamma[j]
                    n1 -= (dY[1, j] + dR[1, j]) * gamma[j]
        c, k = min(math.exp(n0), c_max), max(n1, 0.0)
        it += 1
    out[0], out[1], out[2], out[3], out[4] = c, k, sl[2], 1.0 if converged else 0.0, it
    out[5], out[6], out[7] = best_res, best_c, best_k


@njit(nogil=True, _nrt=False, error_model="numpy")
def _loglog(f, g, logf, logv):
    """The tabulated auto-spectrum ``(g, exp(logv))`` at *f*, as :meth:`symride.excitation.spectrum.PSD.at`
    interpolates it (``numpy.interp`` in log-log, the frequency clipped to the table; zero outside it)."""
    n = g.size
    if not (f >= g[0] - 1e-12 and f <= g[n - 1] + 1e-12):
        return 0.0
    x = math.log(min(max(f, g[0]), g[n - 1]))
    if x >= logf[n - 1]:
        return math.exp(logv[n - 1])
    if x <= logf[0]:
        return math.exp(logv[0])
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if logf[mid] <= x:
            lo = mid
        else:
            hi = mid
    slope = (logv[lo + 1] - logv[lo]) / (logf[lo + 1] - logf[lo])
    return math.exp(slope * (x - logf[lo]) + logv[lo])


@njit(nogil=True, _nrt=False, error_model="numpy")
def tabulated_psd(M, C, K, Cf, Kf, rows_q, rows_q0, f, g, logf, logv, power, Z, R, out):
    """The auto-spectrum ``out[i] = |y|^2 S(f_i) w^power`` of the one output ``y = rows_q . q + rows_q0 . q0``
    of the model at *f* (Hz) under one input whose acceleration PSD is the table ``(g, exp(logv))``
    (:func:`_loglog`); *power* 0 for an acceleration, -4 for a displacement.  False when the dynamic
    stiffness is singular."""
    n = M.shape[0]
    for i in range(f.size):
        wf = 2 * math.pi * f[i]
        _dynamic_stiffness(M, C, K, wf, Z, n)
        for r in range(n):
            R[r, 0] = complex(Kf[r, 0], wf * Cf[r, 0])
        if not (_solve2(Z, R, 1) if n == 2 else _solve(Z, R, n, 1)):
            return False
        y = complex(rows_q0[0, 0], 0.0)
        for r in range(n):
            y += rows_q[0, r] * R[r, 0]
        out[i] = (y.real * y.real + y.imag * y.imag) * _loglog(f[i], g, logf, logv) * wf**power
    return True


@njit(nogil=True, _nrt=False, error_model="numpy")
def _psd_point(M, C, K, Cf, Kf, rows_q, rows_q0, f, g, logf, logv, power, Z, R):
    """:func:`tabulated_psd` at one frequency (NaN when the dynamic stiffness is singular there)."""
    n = M.shape[0]
    wf = 2 * math.pi * f
    _dynamic_stiffness(M, C, K, wf, Z, n)
    for r in range(n):
        R[r, 0] = complex(Kf[r, 0], wf * Cf[r, 0])
    if not (_solve2(Z, R, 1) if n == 2 else _solve(Z, R, n, 1)):
        return math.nan
    y = complex(rows_q0[0, 0], 0.0)
    for r in range(n):
        y += rows_q[0, r] * R[r, 0]
    return (y.real * y.real + y.imag * y.imag) * _loglog(f, g, logf, logv) * wf**power


@njit(nogil=True, _nrt=False, error_model="numpy")
def _insert(px, pv, count, x, v):
    """Insert ``(x, v)`` into the first *count* points ``(px, pv)``, kept sorted by ``(x, v)`` (as Python sorts
    pairs); returns the new count."""
    i = count
    while i > 0 and (px[i - 1] > x or (px[i - 1] == x and pv[i - 1] > v)):
        px[i], pv[i] = px[i - 1], pv[i - 1]
        i -= 1
    px[i], pv[i] = x, v
    return count + 1


@njit(nogil=True, _nrt=False, error_model="numpy")
def zoom_tabulated(
    M, C, K, Cf, Kf, rows_q, rows_q0, g, logf, logv, power, brackets, xtol, n_zoom, Z, R, px, pv, qx, qv, best
):
    """:func:`symride.analysis.peaks._zoom` of the response :func:`tabulated_psd` compiled: the largest point
    ``best[b] = (log f, value)`` of each bracket ``brackets[b] = ((seed), (low end), (high end))`` of
    ``(log f, value)`` points, by rounds of *n_zoom* evenly spaced points until a bracket is narrower than
    *xtol* of its first width, then its parabolic vertex.  Work arrays: *px*, *pv*, *qx*, *qv* (n_b, 64).
    Returns the number of response evaluations, or -1 when one was not finite (a singular dynamic
    stiffness)."""
    nb = brackets.shape[0]
    count = 0
    for b in range(nb):
        # the bracket's points, distinct in log f (a later one replacing an equal one: a dict's rule), sorted
        m = 0
        for t in range(3):
            j = 1 if t == 0 else (0 if t == 1 else 2)  # the low end, the seed, the high end
            x, v = brackets[b, j, 0], brackets[b, j, 1]
            found = -1
            for i in range(m):
                if qx[b, i] == x:
                    found = i
            if found >= 0:
                qv[b, found] = v
            else:
                qx[b, m], qv[b, m] = x, v
                m += 1
        n = 0
        for i in range(m):
            n = _insert(px[b], pv[b], n, qx[b, i], qv[b, i])
        lo, hi = brackets[b, 1, 0], brackets[b, 2, 0]
        width = max(xtol * (hi - lo), 1e-13)
        for _round in range(200):
            if not (hi - lo > width):
                break
            k = 0
            for i in range(n):
                if lo <= px[b, i] <= hi:
                    k = _insert(qx[b], qv[b], k, px[b, i], pv[b, i])
            for i in range(1, n_zoom + 1):
                x = lo + (hi - lo) * (i / (n_zoom + 1))
                v = _psd_point(M, C, K, Cf, Kf, rows_q, rows_q0, math.exp(x), g, logf, logv, power, Z, R)
                count += 1
                if not math.isfinite(v):
                    return -1
                k = _insert(qx[b], qv[b], k, x, v)
            # merge points closer than eps to the previous one (the larger value kept)
            eps = 1e-9 * (hi - lo)
            n = 1
            px[b, 0], pv[b, 0] = qx[b, 0], qv[b, 0]
            for i in range(1, k):
                if qx[b, i] - px[b, n - 1] <= eps:
                    if qv[b, i] > pv[b, n - 1]:
                        px[b, n - 1], pv[b, n - 1] = qx[b, i], qv[b, i]
                else:
                    px[b, n], pv[b, n] = qx[b, i], qv[b, i]
                    n += 1
            j = 0
            for i in range(1, n):
                if pv[b, i] > pv[b, j]:
                    j = i
            lo, hi = px[b, max(j - 1, 0)], px[b, min(j + 1, n - 1)]
        j = 0
        for i in range(1, n):
            if pv[b, i] > pv[b, j]:
                j = i
        best[b, 0], best[b, 1] = px[b, j], pv[b, j]
        if 0 < j < n - 1:
            x0, y0, x1, y1, x2, y2 = px[b, j - 1], pv[b, j - 1], px[b, j], pv[b, j], px[b, j + 1], pv[b, j + 1]
            den = (x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0)
            if den != 0:
                x = x1 - 0.5 * ((x1 - x0) ** 2 * (y1 - y2) - (x1 - x2) ** 2 * (y1 - y0)) / den
                if x0 < x < x2 and x != x1:
                    v = _psd_point(M, C, K, Cf, Kf, rows_q, rows_q0, math.exp(x), g, logf, logv, power, Z, R)
                    count += 1
                    if not math.isfinite(v):
                        return -1
                    if v > best[b, 1]:
                        best[b, 0], best[b, 1] = x, v
    return count


@njit(nogil=True, _nrt=False, error_model="numpy")
def base_terms_2_auto(M, C, K, Cf, Kf, G, G0, f, S, ar, ai, q0):
    """:func:`base_terms_2` of a seat under one input whose acceleration auto-spectrum at *f* (Hz) is *S*,
    with the link's deflection spectrum ``q0 = |D0|^2 S`` at once (no input matrix): ``A = ar + i ai``,
    ``q0`` (n_f,).  False when the dynamic stiffness is singular at a frequency."""
    g0, g1 = G[0, 0], G[0, 1]
    for i in range(f.size):
        wf = 2 * math.pi * f[i]
        w2 = wf * wf
        z00 = complex(K[0, 0] - w2 * M[0, 0], wf * C[0, 0])
        z01 = complex(K[0, 1] - w2 * M[0, 1], wf * C[0, 1])
        z10 = complex(K[1, 0] - w2 * M[1, 0], wf * C[1, 0])
        z11 = complex(K[1, 1] - w2 * M[1, 1], wf * C[1, 1])
        det = z00 * z11 - z01 * z10
        if det.real == 0.0 and det.imag == 0.0:
            return False
        inv = _reciprocal(det)
        h0 = (g0 * z11 - g1 * z10) * inv
        h1 = (g1 * z00 - g0 * z01) * inv
        a = h0 * g0 + h1 * g1
        ar[i] = a.real
        ai[i] = a.imag
        s = h0 * complex(Kf[0, 0], wf * Cf[0, 0]) + h1 * complex(Kf[1, 0], wf * Cf[1, 0])
        d = (s - G0[0, 0]) / (-w2)
        q0[i] = (d.real * d.real + d.imag * d.imag) * S[i]
    return True
