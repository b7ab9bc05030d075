"""Dormand-Prince 5(4) with event location: no step straddles a switch of the right-hand side.

The nonlinear laws make the right-hand side non-smooth: Coulomb friction's force jumps where a link enters
its stick band and its slope breaks where it starts to slide, a stop's force breaks at contact, an orifice
damper's ``|v| v`` has a jump in its second derivative at ``v = 0``.  A step that straddles such a switch
sees the jump in its error estimate (it is rejected, the step shrinks to the switch by trial and error) and,
accepted, carries an error of lower order: with stick-slip friction plain Dormand-Prince's error falls only
about as ``rtol^0.7``.

Here the right-hand side is the mode-locked one of :mod:`symride.nonlinear.rhsgen` (``events=True``): during
a step each friction, stop and orifice law keeps one branch (its *mode*: sliding at +F or -F or stuck; free
or on the upper or lower stop; the sign of the velocity), so every stage sees a smooth function, and each law
writes a *switching function*, positive while its mode holds (the relative velocity past the stick band or
the stuck force past the limit, the stuck force within it, the clearance, the velocity).  After each
accepted step the switching functions at its end are checked (they come with the last stage's evaluation,
no extra cost); a negative one is located on the step's 4th-order dense output by the Illinois method
(a bracket shorter than 1e-12 of the time or 1e-3 rtol of the step), the step is re-taken to end
there (so the 5th-order solution and its error control hold up to the switch), the modes are switched (a
friction mode that ends goes to stuck while the stuck force is within the limit, else to sliding with its
sign; a stop or the orifice by the sign of the deflection or the velocity) and the integration restarts
with a fresh first stage (first same as last dropped).  Friction's and the stops' functions are checked
at the step's inner stages too (:func:`inner_stages`), so a short slip or a brief contact inside a step is
seen.  The step size is the controller's proposal before the switch.

The samples (the dense output at the output times) get their accelerations, forces and base motion from
one evaluation each in the modes of their step, so a sample in a stuck phase has the stuck force even where
the relative velocity sits at the band's edge.

A switch found at the very start of a step (a mode that does not hold where it was chosen: which side of a
switch a state lies on is rounding there, the orifice's at a rigid start, a velocity at the band's edge)
switches that law there to the mode its function names past the start; a second one at the same start is
not restarted at: the next step is taken as the plain integrator takes it (every law choosing its branch at
every evaluation, under error control) and the choices at its end are the modes after it, so no run of
switches at one time can form.  Semi-active dampers and compiled laws have no modes: their switches
are left to the error control, as without events.
"""

from __future__ import annotations

import math

import numpy as np
from numba import types

from .._jit import njit
from ..laws.physics import KIND_COULOMB, KIND_ORIFICE, KIND_STOP
from .kernels import _DP_A, _DP_C, _DP_E, _DP_P, RHS_TYPE, _compiled, _sampled, base_data, ptr, row
from .rhsgen import MODE_FREE, MODE_PLAIN, event_slots

__all__ = ["SWITCH_LOG", "EventRun", "dopri_events", "events_scratch_size", "inner_stages"]

#: most switches whose time and law are kept (more are counted)
SWITCH_LOG = 100_000
#: the bracket of a located switch, relative to max(1, |t|) ...
LOCATE_TOL = 1e-12
#: ... or to the step times rtol, when that is longer
LOCATE_RTOL = 1e-3


def events_scratch_size(n_laws: int, m: int) -> int:
    """The scratch of the mode-locked right-hand side: the law forces, the base motion, then each law's mode,
    switching function and next mode (:func:`symride.nonlinear.rhsgen.event_slots`)."""
    return event_slots(n_laws, m) + 3 * n_laws


@njit(nogil=True, error_model="numpy", _nrt=False, inline="always")
def _sample(o, t, z, n, m, so, rhs, pc, pb, ps, scratch, out, ys, qdd, fe, X0, V0, A0):  # pragma: no cover
    """Sample o: the state *z* and one evaluation at it (q'', the law forces, the base motion)."""
    for i in range(z.size):
        ys[o, i] = z[i]
    rhs(t, ptr(z), ptr(out), pc, pb, ps)
    for i in range(n):
        qdd[o, i] = out[n + i]
    for e in range(fe.shape[1]):
        fe[o, e] = scratch[e]
    for j in range(m):
        X0[o, j] = scratch[so + j]
        V0[o, j] = scratch[so + m + j]
        A0[o, j] = scratch[so + 2 * m + j]


@njit(nogil=True, error_model="numpy", _nrt=False, inline="always")
def _dense_at(y, dense, x, z):  # pragma: no cover - compiled
    for i in range(y.size):
        z[i] = y[i] + x * (dense[0, i] + x * (dense[1, i] + x * (dense[2, i] + x * dense[3, i])))


@njit(nogil=True, error_model="numpy", _nrt=False)  # allocates nothing: the caller does
def _events_kernel(
    y,
    t_out,
    h0,
    rtol,
    atol,
    max_steps,
    rhs,
    coef,
    base,
    scratch,
    n,
    m,
    n_laws,
    inner,
    ys,
    qdd,
    fe,
    X0,
    V0,
    A0,
    k,
    tmp,
    ynew,
    dense,
    z,
    out,
    phi0,
    phi1,
    pending,
    first_neg,
    t_sw,
    law_sw,
    t_acc,
    stats,
):
    # pragma: no cover - compiled
    """Dormand-Prince 5(4) with event location from the state *y* (overwritten), see the module notes.

    Outputs: the states *ys*, q'' *qdd*, law forces *fe*, base *X0*, *V0*, *A0* at the times *t_out*; the first
    switches' times *t_sw* and laws *law_sw*, the first accepted steps' end times *t_acc* (as many as they
    hold); *stats*: step attempts, switches, status (0 done, 1 more than *max_steps* steps, 2 NaN),
    evaluations, accepted steps.  The rest is scratch space.
    """
    A, cs, E, P = _DP_A, _DP_C, _DP_E, _DP_P
    pc, pb, ps = ptr(coef), ptr(base), ptr(scratch)
    size = y.size
    L = n_laws
    so = max(L, 1)
    mo = so + 3 * m
    ph = mo + L
    nx = mo + 2 * L
    for e in range(L):
        scratch[mo + e] = MODE_PLAIN if inner[e] < 0 else MODE_FREE  # (inner < 0: a law not watched)
    t = t_out[0]
    t_end = t_out[-1]
    rhs(t, ptr(y), row(k, 0), pc, pb, ps)  # the start: every law chooses its mode and records it
    evals = 1
    for i in range(size):
        z[i] = y[i]
    _sample(0, t, z, n, m, so, rhs, pc, pb, ps, scratch, out, ys, qdd, fe, X0, V0, A0)
    evals += 1
    h = h0
    steps = 0
    accepted = 0
    events = 0
    status = 0
    rejected = False
    plain = False  # a step taken as the plain integrator takes it
    stall = 0  # switches at the start of the step being taken
    far = 1.0
    target = -1.0  # a located switch: the step being re-taken ends there
    first_law = -1
    o = 1
    while o < t_out.size:
        if steps >= max_steps:
            status = 1
            break
        hh = target - t if target > 0 else min(h, t_end - t)
        if hh <= 0:
            break
        for e in range(L):
            first_neg[e] = 7
        for st in range(1, 7):
            zz = ynew if st == 6 else tmp
            for i in range(size):
                acc = 0.0
                for j in range(st):
                    acc += A[st, j] * k[j, i]
                zz[i] = y[i] + hh * acc
            rhs(t + cs[st] * hh, ptr(zz), row(k, st), pc, pb, ps)
            for e in range(L):  # the first stage at which each switching function is negative
                if scratch[ph + e] < 0 and first_neg[e] == 7:
                    first_neg[e] = st
        evals += 6
        err = 0.0
        for i in range(size):
            ei = 0.0
            for j in range(7):
                ei += E[j] * k[j, i]
            ei *= hh
            sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
            err += (ei / sc) ** 2
        err = math.sqrt(err / size)
        steps += 1
        if not (err == err):
            status = 2
            break
        if err > 1.0:
            h = hh * max(0.2, 0.9 * err**-0.2)
            rejected = True
            target = -1.0
            continue
        for i in range(size):
            for j in range(4):
                dense[j, i] = hh * (
                    k[0, i] * P[0, j]
                    + k[2, i] * P[2, j]
                    + k[3, i] * P[3, j]
                    + k[4, i] * P[4, j]
                    + k[5, i] * P[5, j]
                    + k[6, i] * P[6, j]
                )
        switch = target > 0
        if not switch and not plain:
            # the switching functions at the step's end: from its last stage's evaluation
            crossed = False
            for e in range(L):
                phi1[e] = scratch[ph + e]
                if inner[e] >= 0 and (phi1[e] < 0 or (inner[e] > 0 and first_neg[e] < 7)):
                    crossed = True
            if crossed:
                rhs(t, ptr(y), ptr(out), pc, pb, ps)  # and at its start (the modes are the step's)
                evals += 1
                for e in range(L):
                    phi0[e] = scratch[ph + e]
                best = 2.0
                # the bracket: 1e-12 of the time, or 1e-3 of rtol of the step when that is longer (a switch
                # located that late moves the state by about the jump of the rate times the delay: 1e-3 of rtol)
                tol = max(LOCATE_TOL * max(1.0, abs(t)) / hh, LOCATE_RTOL * rtol)
                for e in range(L):
                    if inner[e] < 0:
                        continue
                    xa, xb, fa, fb = 0.0, 1.0, phi0[e], phi1[e]
                    st = first_neg[e]
                    if inner[e] > 0 and st < 6:
                        # negative at an inner stage: a switch and maybe a switch back within the step; the
                        # bracket ends at that stage's time where the dense output confirms it
                        _dense_at(y, dense, cs[st], z)
                        rhs(t + cs[st] * hh, ptr(z), ptr(out), pc, pb, ps)
                        evals += 1
                        if scratch[ph + e] < 0:
                            xb, fb = cs[st], scratch[ph + e]
                    if not fb < 0:
                        continue
                    xfar = xb  # where it is negative: past the switch
                    if fa <= 0:
                        xb = 0.0
                    side = 0
                    while xb - xa > tol and xa < best:  # Illinois on the dense output
                        xm = (xa * fb - xb * fa) / (fb - fa)
                        if not (xa < xm < xb):
                            xm = 0.5 * (xa + xb)
                        _dense_at(y, dense, xm, z)
                        rhs(t + xm * hh, ptr(z), ptr(out), pc, pb, ps)
                        evals += 1
                        fm = scratch[ph + e]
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
                    if xb < best:
                        best = xb
                        first_law = e
                        far = xfar if fa <= 0 else xb
                crossed = best <= 1.0  # else an inner stage's state only (off the dense output)
            if crossed:
                # the modes just past the switch (at the bracket's far end): a law whose function is negative there
                # switches to the mode it names, the others keep theirs
                _dense_at(y, dense, best, z)
                rhs(t + best * hh, ptr(z), ptr(out), pc, pb, ps)
                evals += 1
                for e in range(L):
                    pending[e] = scratch[nx + e] if scratch[ph + e] < 0 else scratch[mo + e]
                if events < t_sw.size:
                    law_sw[events] = first_law
                events += 1
                if best * hh <= LOCATE_TOL * max(1.0, abs(t)):
                    # at the step's start (a mode that does not hold where it was chosen: which side of the switch
                    # the start lies on is rounding): the law switches there to the mode its function names where
                    # it is negative; if that does not hold either, the next step is taken as the plain integrator
                    # takes it, every law choosing its branch at every evaluation, and its end's choices are the
                    # modes after it
                    if events - 1 < t_sw.size:
                        t_sw[events - 1] = t
                    stats[5] += 1
                    if stall == 0:
                        _dense_at(y, dense, far, z)
                        rhs(t + far * hh, ptr(z), ptr(out), pc, pb, ps)
                        evals += 1
                        nxt = scratch[nx + first_law] if scratch[ph + first_law] < 0 else scratch[mo + first_law]
                        scratch[mo + first_law] = nxt
                        stall = 1
                    else:
                        for e in range(L):
                            scratch[mo + e] = MODE_PLAIN
                        plain = True
                    rhs(t, ptr(y), row(k, 0), pc, pb, ps)
                    evals += 1
                    continue
                target = t + best * hh
                continue  # re-take the step to the switch (its first stage holds)
        if plain:  # the choices at the step's end (its last stage)
            for e in range(L):
                pending[e] = scratch[nx + e]
        t_new = t + hh
        while o < t_out.size and t_out[o] <= t_new + 1e-12 * max(1.0, abs(t_new)):
            _dense_at(y, dense, (t_out[o] - t) / hh, z)
            _sample(o, t_out[o], z, n, m, so, rhs, pc, pb, ps, scratch, out, ys, qdd, fe, X0, V0, A0)
            evals += 1
            o += 1
        t = t_new
        for i in range(size):
            y[i] = ynew[i]
        if accepted < t_acc.size:
            t_acc[accepted] = t
        accepted += 1
        stall = 0
        if plain:  # locked in the choices at the end: the last stage holds
            for e in range(L):
                scratch[mo + e] = MODE_PLAIN if inner[e] < 0 else pending[e]
            plain = False
        if switch:
            if events - 1 < t_sw.size:
                t_sw[events - 1] = t
            for e in range(L):
                scratch[mo + e] = MODE_PLAIN if inner[e] < 0 else pending[e]
            rhs(t, ptr(y), row(k, 0), pc, pb, ps)  # a fresh first stage in the new modes
            evals += 1
            target = -1.0
            continue  # the step size: the proposal before the switch
        for i in range(size):
            k[0, i] = k[6, i]
        fac = min(10.0, 0.9 * err**-0.2) if err > 0 else 10.0
        if rejected:  # no growth right after a rejection (as scipy does)
            fac = min(fac, 1.0)
        rejected = False
        if hh >= h * 0.999:
            h = hh * fac
        else:
            h = max(h, hh * fac)
    stats[0] = steps
    stats[1] = events
    stats[2] = status
    stats[3] = evals
    stats[4] = accepted


_A1, _A2, _I1 = types.float64[::1], types.float64[:, ::1], types.int64[::1]
_f8, _i8 = types.float64, types.int64
_EVENTS_SIG = types.void(
    _A1,
    _A1,
    _f8,
    _f8,
    _f8,
    _i8,
    RHS_TYPE,
    _A1,
    _A1,
    _A1,
    _i8,
    _i8,
    _i8,
    _A1,  # ... inner
    _A2,
    _A2,
    _A2,
    _A2,
    _A2,
    _A2,
    _A2,
    _A1,
    _A1,
    _A2,
    _A1,
    _A1,  # ys, qdd, fe, X0, V0, A0, k, tmp, ynew, dense, z, out
    _A1,
    _A1,
    _A1,
    _I1,
    _A1,
    _I1,
    _A1,
    _I1,
)  # phi0, phi1, pending, first_neg, t_sw, law_sw, t_acc, stats


class EventRun:
    """What :func:`dopri_events` returns: the states and sampled quantities, and its bookkeeping.

    Attributes
    ----------
    ys : (N, 2n) states at the output times
    sampled : tuple
        q'', law forces, base x0, v0, a0 at the output times
    steps : int
        Step attempts (re-taken steps to a switch included)
    switches : int
        Switches located
    switch_times, switch_laws : arrays
        The first :data:`SWITCH_LOG` switches: their times and the law (index) whose function changed first
    step_ends : array
        The first accepted steps' end times (as many as asked for)
    evaluations : int
        Right-hand-side evaluations, the samples' included
    status : int
        0 done, 1 more than ``max_steps`` steps, 2 the solution became NaN
    """

    def __init__(self, ys, sampled, stats, t_sw, law_sw, t_acc):
        self.ys = ys
        self.sampled = sampled
        self.steps, self.switches, self.status, self.evaluations, accepted, self.at_start = (int(v) for v in stats)
        logged = min(self.switches, t_sw.size)
        self.switch_times = t_sw[:logged]
        self.switch_laws = law_sw[:logged]
        self.step_ends = t_acc[: min(accepted, t_acc.size)]


def inner_stages(kinds, forces=None) -> np.ndarray:
    """Which laws' switching functions are checked at a step's inner stages as well as at its end (1.0): friction
    and stops, whose switches can come and go within a step (a short slip, a brief contact).  An orifice's is
    checked at the end only (0.0): its switch (``v = 0``) breaks the second derivative only, and at its root the
    velocity's sign is rounding, so its inner stages would switch it back and forth.

    With *forces* (each law's force coefficient: friction's F, the orifice's C, the stops' stiffness), a law
    whose coefficient is zero is not watched at all (-1.0): it exerts no force, so its switches change nothing,
    and it chooses its branch at every evaluation (a seat with its friction set to zero would otherwise be
    restarted at every reversal of the link's velocity: up to half as many steps again)."""
    flags = [1.0 if int(k) in (KIND_COULOMB, KIND_STOP) else 0.0 for k in kinds]
    if forces is not None:
        modal = (KIND_COULOMB, KIND_STOP, KIND_ORIFICE)
        flags = [-1.0 if int(k) in modal and float(c) == 0.0 else f for f, k, c in zip(flags, kinds, forces)]
    return np.array(flags or [0.0])


def _inner(inner, n_laws):
    """Which laws' switching functions are checked at the inner stages too (1.0) or at the step's end only."""
    if inner is None:
        return np.zeros(max(n_laws, 1))
    return np.ascontiguousarray(np.resize(np.asarray(inner, dtype=float), max(n_laws, 1)))


def dopri_events(
    y0, t_out, h0, rtol, atol, max_steps, n, n_laws, rhs, coef, w, ca, table, step_log: int = 0, inner=None
) -> EventRun:
    """Dormand-Prince 5(4) with event location (module notes).

    Parameters
    ----------
    y0 : (2n,) array
        The start state ``[q, q']``.
    t_out : (N,) array
        The output times, increasing; the first is the start.
    h0, rtol, atol : float
        The first step's size, the relative and absolute tolerances.
    max_steps : int
        Most step attempts (then the status is 1).
    n, n_laws : int
        Coordinates and nonlinear laws of the model.
    rhs, coef : compiled right-hand side, array
        The mode-locked right-hand side and its coefficients
        (:meth:`symride.nonlinear.simulate.Simulator.rhs_function` and ``rhs_source`` with ``events=True``).
    w, ca, table
        The base motion: harmonics (rad/s, complex acceleration amplitudes per input) and their table or None
        (:func:`symride.nonlinear.kernels.base_data`).
    step_log : int
        How many accepted steps' end times to keep (:attr:`EventRun.step_ends`).
    inner : sequence of float, optional
        Per law, 1.0 to check its switching function at a step's inner stages as well as at its end, 0.0 at its
        end only, -1.0 not at all (a law without force: it chooses its branch at every evaluation;
        :func:`inner_stages`); default: at the end only.

    Returns
    -------
    EventRun
    """
    size = y0.size
    t_out = np.ascontiguousarray(t_out, dtype=float)
    m = ca.shape[1]
    ys = np.empty((t_out.size, size))
    sampled = _sampled(t_out.size, n, m, n_laws)
    stats = np.zeros(6, dtype=np.int64)
    t_sw, law_sw, t_acc = np.empty(SWITCH_LOG), np.full(SWITCH_LOG, -1, dtype=np.int64), np.empty(int(step_log))
    L = max(n_laws, 1)
    _compiled(_events_kernel, _EVENTS_SIG)(
        np.array(y0, dtype=float),
        t_out,
        float(h0),
        float(rtol),
        float(atol),
        int(max_steps),
        rhs,
        np.ascontiguousarray(coef, dtype=float),
        base_data(w, ca, table),
        np.zeros(events_scratch_size(n_laws, m)),
        int(n),
        int(m),
        int(n_laws),
        _inner(inner, n_laws),
        ys,
        *sampled,
        np.empty((7, size)),
        np.empty(size),
        np.empty(size),
        np.empty((4, size)),
        np.empty(size),
        np.empty(size),
        np.empty(L),
        np.empty(L),
        np.empty(L),
        np.empty(L, dtype=np.int64),
        t_sw,
        law_sw,
        t_acc,
        stats,
    )
    return EventRun(ys, sampled, stats, t_sw, law_sw, t_acc)
