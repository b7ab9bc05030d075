"""Compiled kernels of a design problem's evaluation plan (:mod:`symride.design.plan`).

Small models (a seat: two coordinates, one input, one nonlinear link) are solved frequency by frequency
by complex Gaussian elimination with partial pivoting, in arrays the caller allocates: no numpy
constructor is compiled in a kernel, no reference counting (``_nrt=False``).  The same responses as the
checked modal expansion the general path evaluates, to rounding.
"""

from __future__ import annotations

from .._jit import njit

__all__ = ["base_terms", "output_responses", "quadratic_forms", "link_spectra", "link_variances"]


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
def link_spectra(q0, A, w, c, k, out):
    """The deflection and rate spectra ``out[f] = [P, w^2 P]`` of one link carrying ``(c, k)``:
    ``P = q0 / |1 + A (k + i w c)|^2`` with ``q0`` its deflection's auto-spectrum without them."""
    for f in range(w.size):
        d = 1.0 + A[f] * complex(k, w[f] * c)
        p = q0[f] / (d.real * d.real + d.imag * d.imag)
        out[f, 0] = p
        out[f, 1] = p * w[f] * w[f]


@njit(nogil=True, _nrt=False, error_model="numpy")
def link_variances(q0, A, w, weights, weights_rate, c, k, out):
    """``out = [weights . P, weights_rate . P]`` (the deflection and rate variances of one link carrying
    ``(c, k)``, :func:`link_spectra`'s ``P``, integrated by the rule's weights)."""
    vd, vv = 0.0, 0.0
    for f in range(w.size):
        d = 1.0 + A[f] * complex(k, w[f] * c)
        p = q0[f] / (d.real * d.real + d.imag * d.imag)
        vd += weights[f] * p
        vv += weights_rate[f] * p
    out[0] = vd
    out[1] = vv
