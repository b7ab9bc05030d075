"""Nonlinear seats: equivalent linearization speed, compiled integration vs solve_ivp, schemes A and B.

* harmonic linearization of the 2-DOF bounce seat at 500 frequencies (goal <= 1 ms), against the peers an
  engineer would hand-write in numba, the secant method (no exp, log or square root per evaluation) with
  continuation from the previous frequency, which finds one root per frequency where symride also searches
  for every root of a jump (timed with and without that search): Cramer's rule on the 2 x 2 dynamic
  stiffness per trial (issue 11, goal 6: within 2x) and the independent reviewer's, one solve of the
  dynamic stiffness per frequency and a rank-one (Sherman-Morrison) update per trial (issue 25, goal 3:
  no slower); all four timed in one run, call by call interleaved, thread CPU time, medians;
* 60 s of the 2-DOF bounce seat under a 200-sine input: symride's compiled RK4 and Dormand-Prince
  against scipy.integrate.solve_ivp (RK45) with a Python right-hand side doing the same equations
  (same Karnopp friction, orifice, stops), each at the cheapest setting whose seat-acceleration rms
  is within 1e-4 of a reference (RK4, 1/20 of the finest step); goal >= 50x.  And against the peer an
  engineer who cares about speed would build (issue 11): the same right-hand side compiled by numba
  (exact harmonic sum for the base motion), driven by solve_ivp LSODA and RK45 and by odeint, each at
  the loosest rung of the same tolerance ladder within 1e-4 that needs fewer than EVALUATION_CAP
  evaluations (a rung past it is skipped, not charged to the peer), with symride timed again beside each
  peer.  Compile time is reported separately (numba caches it on disk: the second process loads it).
  This section's reference (RK4 at 128 steps a sample) is itself 4.8e-5 off the converged one, and its
  ladder starts at 1e-4: the time domain's measurement against the strongest peers, with a converged
  reference and one ladder from 1e-2 down, is ``bench_timedomain.py`` (docs/performance.md, sections 1
  and 4); this one is kept for the Python right-hand side and scipy's RK45;
* schemes A (Gaussian linearization) and B (integration + Welch) for the longitudinal and bounce seats
  under silsoe_approx, timed (the thesis: 1.1 s against 170 s on a Cyber 170).

Run: python benchmarks/bench_nonlinear.py (the harmonic linearization alone: --only eqlin)
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
from _common import RESULTS, best_of, write_result
from numba import njit
from scipy.integrate import odeint, solve_ivp

import symride
from symride.excitation.timeseries import sine_series, welch
from symride.nonlinear.describing import C_EQ_MAX
from symride.nonlinear.eqlin import NonlinearLinks, harmonic_linearization
from symride.nonlinear.gaussian import gaussian_linearization
from symride.nonlinear.simulate import RK4, DormandPrince, Simulator
from symride.nonlinear.single_link import single_link_terms

FS = 256.0
T_END = 60.0
#: the same tolerance ladder for both integrators; each takes its loosest rung within 1e-4
TOLERANCES = (1e-4, 7e-5, 5e-5, 3e-5, 2e-5, 1e-5, 5e-6, 1e-6)


def python_rhs(sim, w, ca):
    """The kernel's equations in plain Python/numpy (the peer's right-hand side)."""
    n = sim.num.M.shape[0]
    C, K, Cf, Kf, G, G0 = sim._mats
    Minv = sim._Minv
    kinds, links, p1, p2 = sim._kind.tolist(), sim._link.tolist(), sim._p1.tolist(), sim._p2.tolist()
    iw = 1j * w

    def rhs(t, y):
        e = ca * np.exp(iw * t)[:, None]
        a0 = e.sum(axis=0).real
        v0 = (e / iw[:, None]).sum(axis=0).real
        x0 = (e / (iw**2)[:, None]).sum(axis=0).real
        q, qd = y[:n], y[n:]
        gen = -C @ qd - K @ q + Cf @ v0 + Kf @ x0
        d = G @ q - G0 @ x0
        dd = G @ qd - G0 @ v0
        for kind, l, a, b in zip(kinds, links, p1, p2):
            if kind == 2:
                gen -= G[l] * (a * abs(dd[l]) * dd[l])
            elif kind == 3 and abs(d[l]) > b / 2:
                gen -= G[l] * (a * (d[l] - math.copysign(b / 2, d[l])))
        for kind, l, a in zip(kinds, links, p1):
            if kind != 1:
                continue
            if abs(dd[l]) > sim.v_stick:
                f = math.copysign(a, dd[l])
            else:
                f = (G[l] @ (Minv @ gen) - G0[l] @ a0) / (G[l] @ Minv @ G[l])
                f = max(-a, min(a, f))
            gen = gen - G[l] * f
        return np.concatenate([qd, Minv @ gen])

    return rhs


@njit(cache=False)
def _numba_rhs(t, y, n, Minv, C, K, Cf, Kf, G, G0, kinds, links, p1, p2, v_stick, w, ca_re, ca_im):
    m = ca_re.shape[1]
    x0 = np.zeros(m)
    v0 = np.zeros(m)
    a0 = np.zeros(m)
    for k in range(w.size):
        c, s = math.cos(w[k] * t), math.sin(w[k] * t)
        for j in range(m):
            acc = ca_re[k, j] * c - ca_im[k, j] * s
            a0[j] += acc
            v0[j] += (ca_re[k, j] * s + ca_im[k, j] * c) / w[k]
            x0[j] -= acc / (w[k] * w[k])
    q, qd = y[:n], y[n:]
    gen = -C @ qd - K @ q + Cf @ v0 + Kf @ x0
    d = G @ q - G0 @ x0
    dd = G @ qd - G0 @ v0
    for e in range(kinds.size):
        l = links[e]
        if kinds[e] == 2:
            gen -= G[l] * (p1[e] * abs(dd[l]) * dd[l])
        elif kinds[e] == 3 and abs(d[l]) > p2[e] / 2:
            gen -= G[l] * (p1[e] * (d[l] - math.copysign(p2[e] / 2, d[l])))
    for e in range(kinds.size):
        if kinds[e] != 1:
            continue
        l = links[e]
        if abs(dd[l]) > v_stick:
            f = math.copysign(p1[e], dd[l])
        else:
            f = (G[l] @ (Minv @ gen) - G0[l] @ a0) / (G[l] @ (Minv @ G[l]))
            f = max(-p1[e], min(p1[e], f))
        gen = gen - G[l] * f
    out = np.empty(2 * n)
    out[:n] = qd
    out[n:] = Minv @ gen
    return out


@njit(cache=False, error_model="numpy")
def _peer_deflection(U, wq, M, C, K, Cf, Kf, g, g0, F, Cv, Ks, delta, c_max, row):
    """(|link deflection|^2, |row . q|) per unit base displacement of the 2-DOF seat with the link's
    equivalent coefficients at amplitude U, by Cramer's rule on the 2 x 2 dynamic stiffness."""
    c = 8.0 * Cv * wq * U / (3.0 * math.pi)
    if F > 0:
        c += 4.0 * F / (math.pi * wq * U)
    c = min(c, c_max)
    k = 0.0
    if Ks > 0 and U > delta:
        r = delta / U
        k = Ks * (1.0 - (2.0 / math.pi) * (math.asin(r) + r * math.sqrt(1.0 - r * r)))
    s = k + 1j * wq * c
    w2 = wq * wq
    z00 = K[0, 0] - w2 * M[0, 0] + 1j * wq * C[0, 0] + s * g[0] * g[0]
    z01 = K[0, 1] - w2 * M[0, 1] + 1j * wq * C[0, 1] + s * g[0] * g[1]
    z10 = K[1, 0] - w2 * M[1, 0] + 1j * wq * C[1, 0] + s * g[1] * g[0]
    z11 = K[1, 1] - w2 * M[1, 1] + 1j * wq * C[1, 1] + s * g[1] * g[1]
    r0 = Kf[0] + 1j * wq * Cf[0] + s * g[0] * g0
    r1 = Kf[1] + 1j * wq * Cf[1] + s * g[1] * g0
    det = z00 * z11 - z01 * z10
    x0 = (r0 * z11 - z01 * r1) / det
    x1 = (z00 * r1 - z10 * r0) / det
    d = g[0] * x0 + g[1] * x1 - g0
    y = row[0] * x0 + row[1] * x1
    return d.real * d.real + d.imag * d.imag, abs(y)


@njit(cache=False, error_model="numpy")
def _peer_eqlin(w, X0, M, C, K, Cf, Kf, g, g0, F, Cv, Ks, delta, c_max, rtol, row, U_out, locked, Y_out):
    """The peer of harmonic linearization an engineer would hand-write for the 2-DOF bounce seat (issue 11,
    goal 6): per frequency, lock-up where rho(U) = |deflection(U)| / U < 1 at the amplitude where
    friction's equivalent damping reaches c_max; else the secant method on rho^2 - 1 = 0 in U, started
    from the previous frequency's amplitude (continuation), each evaluation Cramer's rule on the 2 x 2
    dynamic stiffness; then the output's modulus.  (A secant in log U on log rho, tried first, takes
    1.5x as long: an exponential and a logarithm per evaluation.)"""
    u_prev = X0[0]
    for q in range(w.size):
        wq = w[q]
        X2 = X0[q] * X0[q]
        floor = 400.0 * F / (math.pi * wq * c_max)
        if F > 0:
            d2 = _peer_deflection(floor, wq, M, C, K, Cf, Kf, g, g0, F, Cv, Ks, delta, c_max, row)[0]
            if d2 * X2 < floor * floor:
                locked[q] = True
                U_out[q] = 0.0
                Y_out[q] = _peer_deflection(floor * 1e-300, wq, M, C, K, Cf, Kf, g, g0, F, Cv, Ks, delta, c_max, row)[1]
                continue
        a = u_prev
        fa = _peer_deflection(a, wq, M, C, K, Cf, Kf, g, g0, F, Cv, Ks, delta, c_max, row)[0] * X2 / (a * a) - 1.0
        b = a * 1.05
        fb = _peer_deflection(b, wq, M, C, K, Cf, Kf, g, g0, F, Cv, Ks, delta, c_max, row)[0] * X2 / (b * b) - 1.0
        for _ in range(100):
            if fb == fa:
                break
            xn = b - fb * (b - a) / (fb - fa)
            if xn <= 0:
                xn = 0.5 * b
            a, fa = b, fb
            b = xn
            fb = _peer_deflection(b, wq, M, C, K, Cf, Kf, g, g0, F, Cv, Ks, delta, c_max, row)[0] * X2 / (b * b) - 1.0
            if abs(b - a) <= rtol * b or abs(fb) <= rtol:
                break
        u_prev = b
        U_out[q] = b
        Y_out[q] = _peer_deflection(b, wq, M, C, K, Cf, Kf, g, g0, F, Cv, Ks, delta, c_max, row)[1]


def _peer_args(num, amplitude, f, output):
    """The 2-DOF bounce seat's arrays as a hand-written script holds them (not timed)."""
    nl = NonlinearLinks(num)
    w = 2 * np.pi * f
    X0 = amplitude / w**2
    row = np.zeros(len(num.coordinates))
    row[num.coordinates.index(output)] = 1.0
    return (
        w,
        X0,
        num.M,
        num.C,
        num.K,
        np.ascontiguousarray(num.Cf[:, 0]),
        np.ascontiguousarray(num.Kf[:, 0]),
        nl.G[0].copy(),
        float(nl.G0[0, 0]),
        *(float(x) for x in single_link_terms(nl)),  # F, Cv, Ks, delta (half the stops' free travel)
        C_EQ_MAX,
        PEER_RTOL,
        row,
    )


#: the peers' tolerance: the secant stops when a step or rho^2 - 1 is within it (symride: rtol 1e-8 in log U)
PEER_RTOL = 1e-8


def peer_eqlin(num, amplitude, f, output):
    """The Cramer peer set up for the 2-DOF bounce seat: a function running :func:`_peer_eqlin` and returning
    (U, locked, |output / base displacement|).  The set-up (arrays of the model, as a hand-written
    script holds them) is not timed; the function allocates its outputs and runs the kernel."""
    args = _peer_args(num, amplitude, f, output)

    def run():
        U, locked, Y = np.zeros(f.size), np.zeros(f.size, dtype=bool), np.zeros(f.size)
        _peer_eqlin(*args, U, locked, Y)
        return U, locked, Y

    return run


@njit(cache=False, error_model="numpy")
def _peer_coefficient(U, wq, F, Cv, Ks, delta, c_max):
    """The link's complex coefficient s = k_eq + i w c_eq at amplitude U (the describing functions)."""
    c = 8.0 * Cv * wq * U / (3.0 * math.pi)
    if F > 0:
        c += 4.0 * F / (math.pi * wq * U)
    c = min(c, c_max)
    k = 0.0
    if Ks > 0 and U > delta:
        r = delta / U
        k = Ks * (1.0 - (2.0 / math.pi) * (math.asin(r) + r * math.sqrt(1.0 - r * r)))
    return k + 1j * wq * c


@njit(cache=False, error_model="numpy")
def _peer_solve(Z, B):
    """Z^-1 B in place (B holds the solution): Gaussian elimination with partial pivoting, complex n x n."""
    n = Z.shape[0]
    for j in range(n):
        p = j
        for i in range(j + 1, n):
            if abs(Z[i, j]) > abs(Z[p, j]):
                p = i
        if p != j:
            for c in range(n):
                Z[j, c], Z[p, c] = Z[p, c], Z[j, c]
            for c in range(B.shape[1]):
                B[j, c], B[p, c] = B[p, c], B[j, c]
        for i in range(j + 1, n):
            f = Z[i, j] / Z[j, j]
            for c in range(j, n):
                Z[i, c] -= f * Z[j, c]
            for c in range(B.shape[1]):
                B[i, c] -= f * B[j, c]
    for j in range(n - 1, -1, -1):
        for c in range(B.shape[1]):
            acc = B[j, c]
            for i in range(j + 1, n):
                acc -= Z[j, i] * B[i, c]
            B[j, c] = acc / Z[j, j]


@njit(cache=False, error_model="numpy")
def _peer_rank_one(w, X0, M, C, K, Cf, Kf, g, g0, F, Cv, Ks, delta, c_max, rtol, row, U_out, locked, Y_out):
    """The reviewer's peer: per frequency the dynamic stiffness without the link's element, Z0 = K - w^2 M +
    i w C, is solved ONCE (for u = Z0^-1 g and x0 = Z0^-1 (Kf + i w Cf)); then every trial coefficient s =
    k_eq + i w c_eq is a rank-one (Sherman-Morrison) update: d = d0 / (1 + s h) with d0 = g.x0 - g0 and
    h = g.u, y = y0 - s d (row.u).  Lock-up, the secant on rho^2 - 1 and the continuation from the previous
    frequency's amplitude as in :func:`_peer_eqlin`."""
    n = g.size
    Z = np.empty((n, n), dtype=np.complex128)
    B = np.empty((n, 2), dtype=np.complex128)
    u_prev = X0[0]
    for q in range(w.size):
        wq = w[q]
        w2 = wq * wq
        for i in range(n):
            for j in range(n):
                Z[i, j] = K[i, j] - w2 * M[i, j] + 1j * wq * C[i, j]
            B[i, 0] = g[i]
            B[i, 1] = Kf[i] + 1j * wq * Cf[i]
        _peer_solve(Z, B)
        h = 0j
        d0 = -g0 + 0j
        ry = 0j
        y0 = 0j
        for i in range(n):
            h += g[i] * B[i, 0]
            d0 += g[i] * B[i, 1]
            ry += row[i] * B[i, 0]
            y0 += row[i] * B[i, 1]
        D2 = (d0.real * d0.real + d0.imag * d0.imag) * X0[q] * X0[q]
        floor = 400.0 * F / (math.pi * wq * c_max)
        if F > 0:
            z = 1.0 + _peer_coefficient(floor, wq, F, Cv, Ks, delta, c_max) * h
            if D2 < floor * floor * (z.real * z.real + z.imag * z.imag):
                locked[q] = True
                U_out[q] = 0.0
                s = _peer_coefficient(floor * 1e-300, wq, F, Cv, Ks, delta, c_max)
                Y_out[q] = abs(y0 - s * (d0 / (1.0 + s * h)) * ry)
                continue
        a = u_prev
        z = 1.0 + _peer_coefficient(a, wq, F, Cv, Ks, delta, c_max) * h
        fa = D2 / (a * a * (z.real * z.real + z.imag * z.imag)) - 1.0
        b = a * 1.05
        z = 1.0 + _peer_coefficient(b, wq, F, Cv, Ks, delta, c_max) * h
        fb = D2 / (b * b * (z.real * z.real + z.imag * z.imag)) - 1.0
        for _ in range(100):
            if fb == fa:
                break
            xn = b - fb * (b - a) / (fb - fa)
            if xn <= 0:
                xn = 0.5 * b
            a, fa = b, fb
            b = xn
            z = 1.0 + _peer_coefficient(b, wq, F, Cv, Ks, delta, c_max) * h
            fb = D2 / (b * b * (z.real * z.real + z.imag * z.imag)) - 1.0
            if abs(b - a) <= rtol * b or abs(fb) <= rtol:
                break
        u_prev = b
        U_out[q] = b
        s = _peer_coefficient(b, wq, F, Cv, Ks, delta, c_max)
        Y_out[q] = abs(y0 - s * (d0 / (1.0 + s * h)) * ry)


def peer_rank_one(num, amplitude, f, output):
    """The rank-one peer set up like :func:`peer_eqlin` (set-up not timed; the run allocates its outputs)."""
    args = _peer_args(num, amplitude, f, output)

    def run():
        U, locked, Y = np.zeros(f.size), np.zeros(f.size, dtype=bool), np.zeros(f.size)
        _peer_rank_one(*args, U, locked, Y)
        return U, locked, Y

    return run


#: evaluations after which a peer's rung counts as pathological (a healthy 60 s run needs about 90 000)
EVALUATION_CAP = 2_000_000


class _TooManyEvaluations(Exception):
    pass


def _capped(fun, cap):
    """*fun* counting its calls, raising :class:`_TooManyEvaluations` past *cap*."""
    calls = [0]

    def counted(t, y):
        calls[0] += 1
        if calls[0] > cap:
            raise _TooManyEvaluations
        return fun(t, y)

    return counted


def compiled_rhs(sim, w, ca):
    """The same equations compiled by numba (the strongest peer's right-hand side)."""
    n = sim.num.M.shape[0]
    C, K, Cf, Kf, G, G0 = (np.ascontiguousarray(x) for x in sim._mats)
    args = (
        n,
        np.ascontiguousarray(sim._Minv),
        C,
        K,
        Cf,
        Kf,
        G,
        G0,
        sim._kind.astype(np.int64),
        sim._link.astype(np.int64),
        sim._p1.astype(float),
        sim._p2.astype(float),
        float(sim.v_stick),
        np.asarray(w, dtype=float),
        np.ascontiguousarray(ca.real),
        np.ascontiguousarray(ca.imag),
    )
    return lambda t, y: _numba_rhs(t, y, *args)


def seat_rms(sim, t, ys, w, ca):
    from symride.nonlinear import kernels

    qdd, *_ = kernels.accelerations(t, ys, *sim._args(w, ca, sim.base_table(t[0], t[-1], w, ca)))
    return float(np.sqrt(np.mean(qdd[:, 0] ** 2)))


#: the harmonic linearization's benchmark: the bounce seat (optimal set) under 2 m/s^2 on z0, output z1
EQLIN_FREQUENCIES = (0.3, 20.0, 500)
EQLIN_AMPLITUDE = 2.0
#: rounds of the interleaved timing: each round times one call of every contender (thread CPU time)
ROUNDS = 400


def _thread_seconds(fn) -> float:
    start = time.thread_time()
    fn()
    return time.thread_time() - start


def _agreement(lin, U_p, locked_p, Y_p, f) -> dict:
    """How a peer's (U, locked, |Y|) compares with symride's result *lin*."""
    single = ~lin.multivalued  # where the amplitude equation has one root both must find it
    sliding = single & ~locked_p
    return {
        "lockup_identical": bool(np.array_equal(locked_p, lin.locked[:, 0] | lin.stick_slip[:, 0])),
        "max_rel_diff_U": float(np.max(np.abs(U_p[sliding] / lin.amplitude_U[sliding, 0] - 1))),
        "max_rel_diff_transmissibility": float(np.max(np.abs(Y_p[single] / np.abs(lin.H[single, 0]) - 1))),
        "peer_on_one_of_the_branches": bool(
            all(
                any(abs(b.U / U_p[q] - 1) < 1e-6 for b in lin.branches_at(f[q]))
                for q in np.flatnonzero(~single)
                if not locked_p[q]
            )
        ),
    }


def eqlin_vs_peer(num, rounds: int = ROUNDS) -> dict:
    """Harmonic linearization at 500 frequencies: symride (with and without the root search) and both
    peers timed in one run, interleaved call by call, thread CPU time, medians; the answers compared."""
    lo, hi, n = EQLIN_FREQUENCIES
    f = np.geomspace(lo, hi, n)
    contenders = {
        "symride": lambda: harmonic_linearization(num, "z0", EQLIN_AMPLITUDE, f, ["z1"]),
        "symride_without_branches": lambda: harmonic_linearization(
            num, "z0", EQLIN_AMPLITUDE, f, ["z1"], _branches=False
        ),
        "cramer_peer": peer_eqlin(num, EQLIN_AMPLITUDE, f, "z1"),
        "rank_one_peer": peer_rank_one(num, EQLIN_AMPLITUDE, f, "z1"),
    }
    for fn in contenders.values():  # compile (or load) and warm up
        fn()
        fn()
    times = {k: [] for k in contenders}
    for _ in range(rounds):
        for k, fn in contenders.items():
            times[k].append(_thread_seconds(fn))
    med = {k: float(np.median(v)) for k, v in times.items()}
    lin = contenders["symride"]()
    peers = {}
    for key, kernel in (("cramer_peer", "_peer_eqlin"), ("rank_one_peer", "_peer_rank_one")):
        peers[key] = {
            "seconds": med[key],
            "symride_over_peer": med["symride"] / med[key],
            "symride_without_branches_over_peer": med["symride_without_branches"] / med[key],
            **_agreement(lin, *contenders[key](), f),
            "settings": {
                "kernel": f"benchmarks/bench_nonlinear.py:{kernel}",
                "compiled": "numba njit, error_model numpy, outputs allocated by the call (timed)",
                "per_frequency_linear_algebra": (
                    "Cramer's rule on the 2 x 2 dynamic stiffness at every trial amplitude"
                    if key == "cramer_peer"
                    else "Z0 = K - w^2 M + i w C solved once (Gaussian elimination, partial pivoting) for "
                    "Z0^-1 g and Z0^-1 (Kf + i w Cf); each trial a rank-one update d = d0 / (1 + s h)"
                ),
                "iteration": "secant on rho^2 - 1 in U, started from the previous frequency's amplitude and 1.05 "
                "times it (continuation); one root per frequency",
                "rtol": PEER_RTOL,
                "lock_up": "rho < 1 at the amplitude where friction's equivalent damping is c_max / 100",
            },
        }
    return {
        "model": "seat_bounce (optimal), base acceleration 2 m/s^2 on z0, output z1",
        "frequencies_hz": {"from": lo, "to": hi, "count": n, "spacing": "geometric"},
        "timing": f"median of {rounds} interleaved rounds (one call of each contender per round), thread CPU time",
        "symride_s": med["symride"],
        "symride_without_branches_s": med["symride_without_branches"],
        "symride_settings": {"rtol": 1e-8, "root_grid": "100 amplitudes a decade, absolute, +-20x the solution"},
        "multivalued_frequencies": int(np.count_nonzero(lin.multivalued)),
        # the Cramer peer's numbers under the keys of earlier results
        "peer_s": med["cramer_peer"],
        "ratio": med["symride"] / med["cramer_peer"],
        "ratio_without_branches": med["symride_without_branches"] / med["cramer_peer"],
        **{
            k: peers["cramer_peer"][k]
            for k in (
                "lockup_identical",
                "max_rel_diff_U",
                "max_rel_diff_transmissibility",
                "peer_on_one_of_the_branches",
            )
        },
        "peers": peers,
    }


def print_eqlin(e: dict) -> None:
    """One paragraph per peer of :func:`eqlin_vs_peer`'s result."""
    print(
        f"harmonic linearization, 2-DOF bounce seat, 500 frequencies ({e['timing']}): symride "
        f"{e['symride_s'] * 1e3:.3f} ms (goal <= 1 ms), without the search for every root of a jump "
        f"{e['symride_without_branches_s'] * 1e3:.3f} ms; {e['multivalued_frequencies']} multivalued frequencies"
    )
    for key, p in e["peers"].items():
        print(
            f"  {key}: {p['seconds'] * 1e3:.3f} ms; symride / peer {p['symride_over_peer']:.2f} "
            f"({p['symride_without_branches_over_peer']:.2f} without the root search); lock-up identical: "
            f"{p['lockup_identical']}, amplitudes within {p['max_rel_diff_U']:.1e}, transmissibility within "
            f"{p['max_rel_diff_transmissibility']:.1e} where single-valued; the peer on one of symride's branches "
            f"where multivalued: {p['peer_on_one_of_the_branches']}"
        )


def main_eqlin() -> None:
    """Only the harmonic linearization's section (``--only eqlin``): its keys of results/nonlinear.json
    updated, the others kept."""
    num = symride.load("seat_bounce").numeric("optimal")
    e = eqlin_vs_peer(num)
    print_eqlin(e)
    path = RESULTS / "nonlinear.json"
    data = json.loads(path.read_text()) if path.exists() else {}
    for k in ("benchmark", "python", "machine", "cpus", "numpy"):
        data.pop(k, None)
    data["eqlin_500_s"] = e["symride_s"]
    data["eqlin_vs_secant_peer"] = e
    data.setdefault("goals", {}).update(EQLIN_GOALS)
    print(f"written {write_result('nonlinear', data)}")


#: goals of the harmonic linearization: <= 1 ms (issue 11), no slower than the rank-one peer (issue 25)
EQLIN_GOALS = {"eqlin_500_s": 1e-3, "eqlin_vs_secant_peer_ratio": 2.0, "eqlin_vs_rank_one_peer_ratio": 1.0}


def main():
    num = symride.load("seat_bounce").numeric("optimal")
    eqlin_peer = eqlin_vs_peer(num)
    t_eqlin = eqlin_peer["symride_s"]

    series = sine_series(
        symride.get_excitation("silsoe_approx"), f_min=0.1, f_max=10.0, n_sines=200, seed=1, axes=["z"]
    )
    sim = Simulator(num)
    w = 2 * math.pi * series.freqs_hz
    ca = np.sum(series.amplitudes[:, 0, :] * np.exp(1j * series.phases[:, 0, :]), axis=1)[:, None]
    t = np.arange(int(T_END * FS) + 1) / FS
    start = time.perf_counter()
    sim.run(t[:3], w, ca, integrator=RK4(1))  # compile or load from cache
    sim.run(t[:3], w, ca, integrator=DormandPrince())
    t_compile = time.perf_counter() - start
    y0 = sim.rigid_start(w, ca)
    ref_sub = 128
    ref = sim.run(t, w, ca, y0, RK4(ref_sub))
    ref_rms = float(np.sqrt(np.mean(ref.qdd[:, 0] ** 2)))

    ours = {}
    for sub in (1, 2, 4, 8, 16, 32):
        r = sim.run(t, w, ca, y0, RK4(sub))
        err = abs(float(np.sqrt(np.mean(r.qdd[:, 0] ** 2))) / ref_rms - 1)
        print(f"  symride RK4, {sub} steps per sample: rms error {err:.1e}")
        if err <= 1e-4:
            ours["rk4"] = (best_of(lambda: sim.run(t, w, ca, y0, RK4(sub)), repeat=3), sub, err)
            break
    for rtol in TOLERANCES:
        r = sim.run(t, w, ca, y0, DormandPrince(rtol=rtol, atol=rtol * 1e-3))
        err = abs(float(np.sqrt(np.mean(r.qdd[:, 0] ** 2))) / ref_rms - 1)
        if err <= 1e-4:
            ours["dopri"] = (
                best_of(lambda: sim.run(t, w, ca, y0, DormandPrince(rtol=rtol, atol=rtol * 1e-3)), repeat=3),
                rtol,
                err,
                r.steps,
            )
            break
    rhs = python_rhs(sim, w, ca)
    peer = None
    for rtol in TOLERANCES:
        start = time.perf_counter()
        sol = solve_ivp(rhs, (0, T_END), y0, method="RK45", t_eval=t, rtol=rtol, atol=rtol * 1e-3)
        elapsed = time.perf_counter() - start
        rms = seat_rms(sim, t, np.ascontiguousarray(sol.y.T), w, ca)
        err = abs(rms / ref_rms - 1)
        print(f"  solve_ivp RK45 rtol {rtol:g}: {elapsed:.2f} s, {sol.nfev} evaluations, rms error {err:.1e}")
        if err <= 1e-4:
            peer = (elapsed, rtol, err, sol.nfev)
            break
    best_ours = min(v[0] for v in ours.values())
    fastest = min(ours, key=lambda k: ours[k][0])
    setting = ours[fastest][1]
    integrator = (
        (lambda: RK4(setting)) if fastest == "rk4" else (lambda: DormandPrince(rtol=setting, atol=setting * 1e-3))
    )

    def ours_now():
        # symride timed again beside each compiled peer: this machine's speed drifts by up to 2x within minutes
        return best_of(lambda: sim.run(t, w, ca, y0, integrator()), repeat=5)

    fast = compiled_rhs(sim, w, ca)
    fast(0.0, y0)  # compile the peer's right-hand side
    assert np.allclose(fast(0.37, y0 + 0.01), rhs(0.37, y0 + 0.01), rtol=1e-9, atol=1e-12)
    compiled_peers = {}
    for label, run in (
        (
            "solve_ivp LSODA",
            lambda r, f: solve_ivp(f, (0, T_END), y0, method="LSODA", t_eval=t, rtol=r, atol=r * 1e-3).y.T,
        ),
        (
            "solve_ivp RK45",
            lambda r, f: solve_ivp(f, (0, T_END), y0, method="RK45", t_eval=t, rtol=r, atol=r * 1e-3).y.T,
        ),
        ("odeint", lambda r, f: odeint(f, y0, t, rtol=r, atol=r * 1e-3, tfirst=True)),
    ):
        pathological = []
        for rtol in TOLERANCES:
            # each rung is first tried with an evaluation cap: LSODA (scipy 1.17) at rtol 1e-4, atol
            # 1e-4 * 1e-3 takes 40 million evaluations (10 minutes) where atol 1e-7, one ulp away, takes
            # 94 000; a rung past the cap is skipped (the peer's best shot is a healthy rung), and the
            # rung taken is timed again without the counting wrapper
            try:
                ys = run(rtol, _capped(fast, EVALUATION_CAP))
            except _TooManyEvaluations:
                pathological.append(rtol)
                print(f"  {label} + numba RHS: rtol {rtol:g} needs more than {EVALUATION_CAP} evaluations, skipped")
                continue
            err = abs(seat_rms(sim, t, np.ascontiguousarray(ys), w, ca) / ref_rms - 1)
            if err <= 1e-4:
                before = ours_now()
                start = time.perf_counter()
                run(rtol, fast)
                elapsed = time.perf_counter() - start
                beside = min(before, ours_now())
                compiled_peers[label] = {
                    "seconds": elapsed,
                    "rtol": rtol,
                    "rms_error": err,
                    "symride_s_beside": beside,
                    "ratio": elapsed / beside,
                    "rungs_skipped_past_the_cap": pathological,
                }
                print(
                    f"  {label} + numba RHS: {elapsed:.3f} s at rtol {rtol:g} (rms error {err:.1e}), symride beside "
                    f"it {beside * 1e3:.1f} ms: {elapsed / beside:.1f}x faster (goal >= 50x)"
                )
                break
        else:
            print(f"  {label} + numba RHS: no rung of the ladder within 1e-4")

    schemes = {}
    silsoe = symride.get_excitation("silsoe_approx")
    for name, axis, out, over in (("seat_longitudinal", "x", "x1", {"dx": 0.4}), ("seat_bounce", "z", "z1", {})):
        n2 = symride.load(name).numeric("optimal", **over)
        fa = np.linspace(0.1, 10.0, 400)
        ta = best_of(lambda: gaussian_linearization(n2, silsoe, [out], fa), repeat=5)
        s2 = sine_series(silsoe, f_min=0.1, f_max=10.0, df=0.01, seed=1, axes=[axis])
        start = time.perf_counter()
        res = Simulator(n2).random(s2, 200.0, 64.0)
        welch(res.history([out]), nperseg=64 * 25)
        tb = time.perf_counter() - start
        schemes[name] = {"scheme_a_s": ta, "scheme_b_s": tb}

    print_eqlin(eqlin_peer)
    print(f"compile (or load from the on-disk cache): {t_compile:.2f} s")
    for k, v in ours.items():
        print(f"symride {k}: {v[0] * 1e3:.1f} ms for 60 s (setting {v[1]:g}, rms error {v[2]:.1e})")
    if peer:
        print(
            f"solve_ivp RK45 + Python RHS: {peer[0]:.2f} s (rtol {peer[1]:g}, rms error {peer[2]:.1e}); "
            f"speed-up {peer[0] / best_ours:.0f}x (goal >= 50x)"
        )
    for k, v in schemes.items():
        print(f"{k}: scheme A {v['scheme_a_s'] * 1e3:.1f} ms, scheme B (200 s simulated) {v['scheme_b_s']:.2f} s")
    path = write_result(
        "nonlinear",
        {
            "eqlin_500_s": t_eqlin,
            "eqlin_vs_secant_peer": eqlin_peer,
            "compile_s": t_compile,
            "symride": {k: {"seconds": v[0], "setting": v[1], "rms_error": v[2]} for k, v in ours.items()},
            "solve_ivp": None
            if peer is None
            else {"seconds": peer[0], "rtol": peer[1], "rms_error": peer[2], "nfev": peer[3]},
            "speedup": None if peer is None else peer[0] / best_ours,
            "schemes": schemes,
            "compiled_rhs_peers": compiled_peers,
            "goals": {**EQLIN_GOALS, "speedup": 50},
        },
    )
    print(f"written {path}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--only", choices=["eqlin"], help="run one section (eqlin: the harmonic linearization against both peers)"
    )
    args = parser.parse_args()
    main_eqlin() if args.only == "eqlin" else main()
