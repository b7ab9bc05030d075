"""Prototype: Dormand-Prince with event location and restart at the right-hand side's switches (issue 25, goal 1).

The measurement that decided to build :mod:`symride.nonlinear.events` (which supersedes it: the product's
numbers are ``bench_timedomain.py``'s); kept so the decision can be re-run: ``python proto_events.py [seconds]``.

The bounce seat's hand-written right-hand side of bench_timedomain.py, mode-locked: during a step the friction
force is one branch (+F, -F or the stuck force), the stop one branch (free, upper, lower) and the orifice one sign,
so every stage sees a smooth function.  After each accepted step the switching functions (continuous, positive
while the mode is valid) are checked at its end; a negative one is located on the step's dense output (Illinois),
the step re-taken to end there, the modes switched and the integration restarted (first same as last dropped).

Prints, per rung: attempts, events, evaluations, rms-value and waveform error against the converged reference,
beside the current (no events) numba Dormand-Prince of bench_timedomain.py.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from bench_timedomain import (
    _A,
    _C,
    _E,
    _P,
    ATOL_PER_RTOL,
    FS,
    I_CC,
    I_CZ,
    I_FZ,
    I_HALF,
    I_KC,
    I_KS,
    I_KZ,
    I_M0,
    I_MS,
    I_VSTICK,
    LADDER,
    REF_RTOL,
    Problem,
    _base_tabulated,
    dopri_peer,
    errors,
    sampled_tab,
    symride_run,
)
from numba import njit


@njit(inline="always")
def modal(t, z1, zs, z1d, zsd, p, mf, mst, mo):  # pragma: no cover - compiled
    """Accelerations and the switch quantities (v, d, sigma) with the modes locked."""
    x0, v0, a0 = _base_tabulated(t, p)
    fc = p[I_KC] * (z1 - zs) + p[I_CC] * (z1d - zsd)
    d = zs - x0
    v = zsd - v0
    if mo == 0:
        g = fc - p[I_KZ] * d - p[I_CZ] * abs(v) * v
    else:
        g = fc - p[I_KZ] * d - p[I_CZ] * mo * v * v
    half = p[I_HALF]
    if mst == 1:
        g -= p[I_KS] * (d - half)
    elif mst == -1:
        g -= p[I_KS] * (d + half)
    sigma = g - p[I_MS] * a0
    F = p[I_FZ]
    if mf == 1:
        f = F
    elif mf == -1:
        f = -F
    else:
        f = sigma
    return -fc / p[I_M0], (g - f) / p[I_MS], v, d, sigma


@njit(inline="always")
def phis(v, d, sigma, p, mf, mst, mo):  # pragma: no cover - compiled
    """The switching functions of the current modes: positive while each mode is valid."""
    F = p[I_FZ]
    vs = p[I_VSTICK]
    half = p[I_HALF]
    if mf == 1:
        pf = max(v - vs, sigma - F)
    elif mf == -1:
        pf = max(-(v + vs), -(sigma + F))
    else:
        pf = F - abs(sigma)
    if mst == 1:
        ps = d - half
    elif mst == -1:
        ps = -(d + half)
    else:
        ps = half - abs(d)
    po = 1.0 if mo == 0 else mo * v
    return pf, ps, po


@njit(inline="always")
def start_modes(v, d, sigma, p, orifice):  # pragma: no cover - compiled
    """The modes the (unlocked) right-hand side picks at this state."""
    F = p[I_FZ]
    vs = p[I_VSTICK]
    half = p[I_HALF]
    if v > vs:
        nf = 1
    elif v < -vs:
        nf = -1
    elif sigma > F:
        nf = 1
    elif sigma < -F:
        nf = -1
    else:
        nf = 0
    ns = 1 if d > half else (-1 if d < -half else 0)
    no = 0 if not orifice else (1 if v >= 0 else -1)
    return nf, ns, no


@njit(inline="always")
def natural(v, d, sigma, p, mf, mst, mo, orifice):  # pragma: no cover - compiled
    """The modes past a switch: each mode kept while valid (its switching function >= 0); a friction mode that is
    not: stuck while |sigma| <= F, else sliding with the sign of sigma (the direction the clipped force drives the
    link); a stop or the orifice: by the sign of the deflection or the velocity."""
    F = p[I_FZ]
    half = p[I_HALF]
    pf, ps, po = phis(v, d, sigma, p, mf, mst, mo)
    nf, ns, no = mf, mst, mo
    if pf < 0:
        nf = 0 if abs(sigma) <= F else (1 if sigma > 0 else -1)
    if ps < 0:
        ns = 1 if d > half else (-1 if d < -half else 0)
    if po < 0:
        no = 1 if v >= 0 else -1
    return nf, ns, no


@njit(inline="always")
def _dense(y, dn, x, z):  # pragma: no cover - compiled
    for i in range(4):
        z[i] = y[i] + x * (dn[0, i] + x * (dn[1, i] + x * (dn[2, i] + x * dn[3, i])))


@njit(inline="always")
def _phi_at(t, hh, x, y, dn, z, p, mf, mst, mo, which):  # pragma: no cover - compiled
    _dense(y, dn, x, z)
    _, _, v, d, sg = modal(t + x * hh, z[0], z[1], z[2], z[3], p, mf, mst, mo)
    pf, ps, po = phis(v, d, sg, p, mf, mst, mo)
    return pf if which == 0 else (ps if which == 1 else po)


@njit
def dopri_events(y0, t_out, h0, rtol, atol, max_steps, p, orifice, stats, interior=True):  # pragma: no cover - compiled
    """Dormand-Prince 5(4), symride's controller, modes locked within a step, events located and restarted.

    stats: [attempts, events, evaluations, located-on-start switches, max straddle (s)]."""
    A, c, E, P = _A, _C, _E, _P
    ys = np.empty((t_out.size, 4))
    acc1 = np.empty(t_out.size)
    k = np.empty((7, 4))
    dn = np.empty((4, 4))
    y = y0.copy()
    z = np.empty(4)
    ynew = np.empty(4)
    zz = np.empty(4)
    phst = np.ones((7, 3))
    ys[0] = y
    t = t_out[0]
    t_end = t_out[-1]
    h = h0
    steps = 0
    evals = 0
    events = 0
    rejected = False
    o = 1
    first = 0
    # the start's modes: the natural ones
    _, _, v, d, sg = modal(t, y[0], y[1], y[2], y[3], p, 0, 0, 0)
    mf, mst, mo = start_modes(v, d, sg, p, orifice)
    _, _, v, d, sg = modal(t, y[0], y[1], y[2], y[3], p, 0, mst, mo)
    mf, mst, mo = start_modes(v, d, sg, p, orifice)
    acc1[0] = modal(t, y[0], y[1], y[2], y[3], p, mf, mst, mo)[0]
    target = -1.0  # a located switch's time: the step being re-taken ends there
    nmf, nst, nmo = mf, mst, mo
    while o < t_out.size:
        if steps >= max_steps:
            stats[0] = steps
            stats[1] = events
            stats[2] = evals
            stats[4] = t
            return ys, acc1, -1
        if target > 0:
            hh = target - t
        else:
            hh = min(h, t_end - t)
        if hh <= 0:
            break
        sv = 0.0
        sd = 0.0
        ss = 0.0
        for st in range(first, 7):
            for i in range(4):
                acc = 0.0
                for j in range(st):
                    acc += A[st, j] * k[j, i]
                z[i] = y[i] + hh * acc
            a1, a2, sv, sd, ss = modal(t + c[st] * hh, z[0], z[1], z[2], z[3], p, mf, mst, mo)
            evals += 1
            q0, q1, q2 = phis(sv, sd, ss, p, mf, mst, mo)
            phst[st, 0] = q0
            phst[st, 1] = q1
            phst[st, 2] = q2
            k[st, 0] = z[2]
            k[st, 1] = z[3]
            k[st, 2] = a1
            k[st, 3] = a2
            if st == 6:
                for i in range(4):
                    ynew[i] = z[i]
        first = 1
        err = 0.0
        for i in range(4):
            ei = 0.0
            for j in range(7):
                ei += E[j] * k[j, i]
            sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
            err += (hh * ei / sc) ** 2
        err = math.sqrt(err / 4)
        steps += 1
        if err > 1.0:
            h = hh * max(0.2, 0.9 * err**-0.2)
            rejected = True
            target = -1.0
            continue
        for i in range(4):
            for j in range(4):
                dn[j, i] = hh * (
                    k[0, i] * P[0, j]
                    + k[2, i] * P[2, j]
                    + k[3, i] * P[3, j]
                    + k[4, i] * P[4, j]
                    + k[5, i] * P[5, j]
                    + k[6, i] * P[6, j]
                )
        switched = False
        if target > 0:
            # the re-taken step ends at the switch: switch the modes located
            mf, mst, mo = nmf, nst, nmo
            switched = True
            target = -1.0
        else:
            neg = False
            for st in range(1, 7):
                for which in range(3):
                    if phst[st, which] < 0 and (st == 6 or interior):
                        neg = True
            if neg:
                # locate the earliest switch on the dense output (Illinois), bracket [0, 1] in x
                xr_best = 2.0
                for which in range(3):
                    xb = 2.0
                    fb = 0.0
                    for st in range(1, 7):
                        if phst[st, which] < 0 and (st == 6 or interior):
                            if st == 6:
                                xb, fb = 1.0, phst[6, which]
                                break
                            fm = _phi_at(t, hh, c[st], y, dn, zz, p, mf, mst, mo, which)
                            evals += 1
                            if fm < 0:
                                xb, fb = c[st], fm
                                break
                    if xb > 1.0:
                        continue
                    xa = 0.0
                    fa = _phi_at(t, hh, 0.0, y, dn, zz, p, mf, mst, mo, which)
                    evals += 1
                    if fa <= 0:
                        xb = 0.0
                    else:
                        side = 0
                        for it in range(60):
                            xm = (xa * fb - xb * fa) / (fb - fa)
                            fm = _phi_at(t, hh, xm, y, dn, zz, p, mf, mst, mo, which)
                            evals += 1
                            if fm < 0:
                                xb, fb = xm, fm
                                if side == -1:
                                    fa *= 0.5
                                side = -1
                            else:
                                xa, fa = xm, fm
                                if side == 1:
                                    fb *= 0.5
                                side = 1
                            if (xb - xa) * hh < 1e-12 * max(1.0, abs(t)):
                                break
                    if xb < xr_best:
                        xr_best = xb
                if xr_best > 1.0:
                    neg = False
            if neg:
                # the modes just past the switch: at the bracket's right end
                _dense(y, dn, xr_best, zz)
                _, _, v, d, sg = modal(t + xr_best * hh, zz[0], zz[1], zz[2], zz[3], p, mf, mst, mo)
                evals += 1
                nmf, nst, nmo = natural(v, d, sg, p, mf, mst, mo, orifice)
                events += 1
                if xr_best * hh <= 1e-12 * max(1.0, abs(t)):
                    # at the step's start: switch now, no step (the state is the start's)
                    stats[3] += 1
                    mf, mst, mo = nmf, nst, nmo
                    first = 0
                    k[0, 0] = 0.0
                    # re-evaluate the first stage in the new modes
                    a1, a2, _, _, _ = modal(t, y[0], y[1], y[2], y[3], p, mf, mst, mo)
                    evals += 1
                    k[0, 0] = y[2]
                    k[0, 1] = y[3]
                    k[0, 2] = a1
                    k[0, 3] = a2
                    first = 1
                    continue
                target = t + xr_best * hh
                continue  # re-take the step to the switch (k[0] still valid)
        t_new = t + hh
        while o < t_out.size and t_out[o] <= t_new + 1e-12 * max(1.0, abs(t_new)):
            x = (t_out[o] - t) / hh
            for i in range(4):
                ys[o, i] = y[i] + x * (dn[0, i] + x * (dn[1, i] + x * (dn[2, i] + x * dn[3, i])))
            acc1[o] = modal(t_out[o], ys[o, 0], ys[o, 1], ys[o, 2], ys[o, 3], p, mf, mst, mo)[0]
            o += 1
        t = t_new
        for i in range(4):
            y[i] = ynew[i]
            k[0, i] = k[6, i]
        if switched:
            a1, a2, _, _, _ = modal(t, y[0], y[1], y[2], y[3], p, mf, mst, mo)
            evals += 1
            k[0, 0] = y[2]
            k[0, 1] = y[3]
            k[0, 2] = a1
            k[0, 3] = a2
            # the step after a switch: no longer than the one before it (it ended early)
            continue
        fac = min(10.0, 0.9 * err**-0.2) if err > 0 else 10.0
        if rejected:
            fac = min(fac, 1.0)
        rejected = False
        if hh >= h * 0.999:
            h = hh * fac
        else:
            h = max(h, hh * fac)
    stats[0] = steps
    stats[1] = events
    stats[2] = evals
    return ys, acc1, steps


def main():
    """Per rung: the plain hand-written Dormand-Prince (steps, errors, ms); the prototype with switches checked
    at the step ends (attempts, switches, evaluations, errors, ms), and with the orifice's sign not a mode."""
    t_end = float(sys.argv[1]) if len(sys.argv) > 1 else 60.0
    pb = Problem(t_end)
    pb.set_cap(20 * pb.cap)
    ref, _ = symride_run(pb, REF_RTOL)
    p = pb.data_tabulated()
    stats = np.zeros(5)
    dopri_events(pb.y0, pb.t[:3], 1 / FS, 1e-3, 1e-6, 100, p, True, stats, False)
    dopri_peer(pb.y0, pb.t[:3], 1 / FS, 1e-3, 1e-6, 100, p)
    print(
        f"{'rtol':>7s} | {'plain steps':>11s} {'rms err':>9s} {'wave':>9s} {'ms':>6s} | {'attempts':>8s} "
        f"{'events':>6s} {'evals':>7s} {'rms err':>9s} {'wave':>9s} {'ms':>6s} | no orifice mode: attempts, rms"
    )
    for rtol in LADDER:
        atol = rtol * ATOL_PER_RTOL
        t0 = time.thread_time()
        ys, steps = dopri_peer(pb.y0, pb.t, 1 / FS, rtol, atol, 10**7, p)
        e0 = errors(sampled_tab(pb.t, ys, p), ref)
        tp = time.thread_time() - t0
        stats[:] = 0
        t0 = time.thread_time()
        _, acc, _ = dopri_events(pb.y0, pb.t, 1 / FS, rtol, atol, 10**7, p, True, stats, False)
        te = time.thread_time() - t0
        e1 = errors(acc, ref)
        st2 = np.zeros(5)
        _, acc2, _ = dopri_events(pb.y0, pb.t, 1 / FS, rtol, atol, 10**7, p, False, st2, False)
        e2 = errors(acc2, ref)
        print(
            f"{rtol:7.0e} | {steps:11d} {e0['rms_value']:9.2e} {e0['waveform']:9.2e} {tp * 1e3:6.1f} | "
            f"{int(stats[0]):8d} {int(stats[1]):6d} {int(stats[2]):7d} {e1['rms_value']:9.2e} "
            f"{e1['waveform']:9.2e} {te * 1e3:6.1f} | {int(st2[0]):6d} {e2['rms_value']:9.2e}",
            flush=True,
        )


if __name__ == "__main__":
    main()
