"""Time domain against the strongest peers, with honest accuracy bookkeeping (issue 25, goals 1 and 4).

The problem: 60 s of the 2-DOF bounce seat ``seat_bounce`` (set ``optimal``) under the 200-sine
``silsoe_approx`` base input of ``bench_nonlinear.py`` (0.1-10 Hz, seed 1), started moving rigidly with the
base; the output is the operator's (seat) acceleration ``z1''`` sampled at 256 Hz.

Accuracy, as ``bench_nonlinear.py`` defines it: the *relative error of the rms value* of that output,
``|rms(a) / rms(a_ref) - 1|`` (dimensionless; target 1e-4).  The stricter *waveform* error
``rms(a - a_ref) / rms(a_ref)`` is recorded beside it for every run (``--metric waveform`` charges the
methods by it instead).

* The reference is converged: symride's Dormand-Prince at rtol 1e-10 (atol 1e-13), checked against
  symride itself at 1e-11, an independent integrator on the same equations (numbalsoda's DOP853 at 1e-10,
  and scipy's DOP853 at 1e-10), and the same equations with the base motion summed exactly (200
  harmonics per evaluation) instead of tabulated; the old reference (RK4, 128 steps per sample) is
  measured against it.
* Every method runs the same tolerance ladder (:data:`LADDER`, rtol 1e-2 down to 1e-6, atol = rtol *
  :data:`ATOL_PER_RTOL` for all), and is charged at its *cheapest* passing rung (the passing rung whose run
  takes the least time, not the loosest); a rung needing more than :data:`EVALUATION_CAP` right-hand-side
  evaluations is stopped, skipped and reported.
* The peers integrate the same equations as symride's kernels (``symride.nonlinear.kernels._rhs``:
  Karnopp stick-slip friction with the same ``v_stick``, whose stuck force keeps the link's relative
  acceleration zero; the orifice damper ``Cz |v| v``; the elastic end stops beyond half the travel) with a
  right-hand side hand-written for this model, and get the base motion the way symride does: the table of
  ``Simulator.base_table`` (x, v, a, jerk, snap on a grid) with the same quintic Hermite interpolation.
  Each builds its table and computes the sampled accelerations (one right-hand side per sample) inside
  its timed run, as symride's ``Simulator.run`` does.  The peers: numbalsoda LSODA and DOP853 with a numba
  ``cfunc`` right-hand side (no Python per step), a hand-written numba Dormand-Prince 5(4) with symride's
  step controller and dense output, scipy's odeint and solve_ivp LSODA with a lean numba right-hand side
  (one array argument).
* Timing: one process, thread CPU time, interleaved rounds (symride, peer, symride, peer, ...), medians;
  each ratio is the median of the per-round ratios time / symride.  Compile times are measured
  separately and excluded.

symride is driven through its API only (``Simulator(num).run(t, w, ca, y0, DormandPrince(...))``), so the
benchmark measures whatever implementation is installed.  The baseline every ratio divides by is symride's
Dormand-Prince with event location (``DormandPrince(events=True)``: the friction, stop and orifice switches
located and restarted at, :mod:`symride.nonlinear.events`); the same integrator without it is on the ladder
and timed against the baseline like a peer.

Run: python benchmarks/bench_timedomain.py [--rounds 7] [--quick] [--metric rms|waveform]
(``--quick``: 10 s simulated, four rungs, one round, nothing written; ``--metric waveform`` writes
``results/timedomain_waveform.json``.)  numbalsoda is optional
(``pip install ".[bench]"``); without it those two peers are reported missing.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
from _common import write_result
from numba import cfunc, njit, types
from scipy.integrate import odeint, solve_ivp

import symride
from symride.errors import SymrideError
from symride.excitation.timeseries import sine_series
from symride.nonlinear.simulate import RK4, DormandPrince, Simulator

try:
    import numbalsoda
except ImportError:  # the optional peer (the bench extra)
    numbalsoda = None

FS = 256.0
T_END = 60.0
TARGET = 1e-4
#: runs whose least thread CPU time charges a passing rung (the cheapest rung's selection: on a loaded machine
#: two runs let the noise pick a rung with 50 % more steps)
SELECTION_RUNS = 3
#: the one tolerance ladder every method runs, loosest first
LADDER = (1e-2, 5e-3, 2e-3, 1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6)
QUICK_LADDER = (1e-2, 1e-3, 1e-4, 1e-5)
#: atol = rtol * ATOL_PER_RTOL for every method (the states are metres and m/s of order 1e-2)
ATOL_PER_RTOL = 1e-3
#: the reference's tolerance (atol scaled the same way)
REF_RTOL = 1e-10
#: right-hand-side evaluations after which a rung is stopped and skipped (a healthy 60 s run needs ~1e5; symride
#: and the hand-written Dormand-Prince get a sixth of it in steps); scaled with the duration simulated
EVALUATION_CAP = 1_000_000

#: LSODA's and odeint's limit of steps within one output interval (1/256 s: more means steps under 4e-8 s; with
#: the default 10 000 numbalsoda's LSODA fails at rtol 1e-5, with millions it can loop without evaluating when
#: t + h == t); numbalsoda's DOP853 counts its mxstep over the whole run: it gets the evaluation cap
MXSTEP = 100_000

# ------------------------------------------------------------------ the peers' data array
# p[0] evaluations so far, p[1] the cap, then the model's numbers, then the base motion
I_COUNT, I_CAP, I_M0, I_MS, I_KC, I_CC, I_KZ, I_FZ, I_CZ, I_KS, I_HALF, I_VSTICK, I_T0, I_DT, I_N = range(15)
OFF = 15  # the table: 5 numbers (x, v, a, jerk, snap) per grid point; or the harmonics: w, Re ca, Im ca


@njit(inline="always")
def _h5(f0, d0, c0, f1, d1, c1, s, dt):  # pragma: no cover - compiled
    """Quintic Hermite interpolation from values, first and second derivatives at both ends."""
    s2 = s * s
    s3 = s2 * s
    s4 = s3 * s
    s5 = s4 * s
    h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h1 = s - 6 * s3 + 8 * s4 - 3 * s5
    h2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5
    h3 = 0.5 * s3 - s4 + 0.5 * s5
    h4 = -4 * s3 + 7 * s4 - 3 * s5
    h5 = 10 * s3 - 15 * s4 + 6 * s5
    return h0 * f0 + h1 * dt * d0 + h2 * dt * dt * c0 + h3 * dt * dt * c1 + h4 * dt * d1 + h5 * f1


@njit(inline="always")
def _base_tabulated(t, p):  # pragma: no cover - compiled
    """Base x, v, a at t from the table in p (as symride's kernels interpolate theirs)."""
    dt = p[I_DT]
    u = (t - p[I_T0]) / dt
    i = int(u)
    if i < 0:
        i = 0
    last = int(p[I_N]) - 3
    if i > last:
        i = last
    s = u - i
    b = OFF + 5 * i
    e = b + 5
    x = _h5(p[b], p[b + 1], p[b + 2], p[e], p[e + 1], p[e + 2], s, dt)
    v = _h5(p[b + 1], p[b + 2], p[b + 3], p[e + 1], p[e + 2], p[e + 3], s, dt)
    a = _h5(p[b + 2], p[b + 3], p[b + 4], p[e + 2], p[e + 3], p[e + 4], s, dt)
    return x, v, a


@njit(inline="always")
def _base_exact(t, p):  # pragma: no cover - compiled
    """Base x, v, a at t summed exactly over the harmonics in p (a = Re sum ca e^{i w t})."""
    x = 0.0
    v = 0.0
    a = 0.0
    for k in range(int(p[I_N])):
        wk = p[OFF + 3 * k]
        re = p[OFF + 3 * k + 1]
        im = p[OFF + 3 * k + 2]
        c = math.cos(wk * t)
        s = math.sin(wk * t)
        acc = re * c - im * s
        a += acc
        v += (re * s + im * c) / wk
        x -= acc / (wk * wk)
    return x, v, a


def _make_model(base):
    """The bounce seat's accelerations (z1'', zs'') at t, hand-written: the cushion (Kc, Cc) between z1 and
    zs; the suspension on zs - z0: spring Kz, orifice Cz |v| v, end stops Ks beyond half the travel, and
    Karnopp friction Fz (within v_stick of zero relative velocity the force that keeps the relative
    acceleration zero, clipped to Fz), applied last as symride's kernels do."""

    @njit(inline="always")
    def model(t, z1, zs, z1d, zsd, p):  # pragma: no cover - compiled
        x0, v0, a0 = base(t, p)
        fc = p[I_KC] * (z1 - zs) + p[I_CC] * (z1d - zsd)
        d = zs - x0
        v = zsd - v0
        g = fc - p[I_KZ] * d - p[I_CZ] * abs(v) * v
        half = p[I_HALF]
        if d > half:
            g -= p[I_KS] * (d - half)
        elif d < -half:
            g -= p[I_KS] * (d + half)
        F = p[I_FZ]
        if abs(v) > p[I_VSTICK]:
            f = F if v > 0 else -F
        else:
            f = g - p[I_MS] * a0
            if f > F:
                f = F
            elif f < -F:
                f = -F
        return -fc / p[I_M0], (g - f) / p[I_MS]

    return model


def _make_rhs(model):
    """``rhs(t, y, p) -> y'`` (an array: the lean right-hand side scipy's odeint and solve_ivp call), and
    the same as the body of a numbalsoda ``cfunc``; both count their evaluations in p[0] and return zeros
    past the cap in p[1] (the integrator then finishes at once and the rung is reported skipped)."""

    @njit
    def rhs(t, y, p):  # pragma: no cover - compiled
        out = np.zeros(4)
        p[I_COUNT] += 1.0
        if p[I_COUNT] > p[I_CAP]:
            return out
        a1, a2 = model(t, y[0], y[1], y[2], y[3], p)
        out[0] = y[2]
        out[1] = y[3]
        out[2] = a1
        out[3] = a2
        return out

    def body(t, u, du, p):  # pragma: no cover - compiled
        p[I_COUNT] += 1.0
        if p[I_COUNT] > p[I_CAP]:
            for i in range(4):
                du[i] = 0.0
            return
        a1, a2 = model(t, u[0], u[1], u[2], u[3], p)
        du[0] = u[2]
        du[1] = u[3]
        du[2] = a1
        du[3] = a2

    @njit
    def sampled(t, ys, p):  # pragma: no cover - compiled
        """z1'' at the sampled states (one evaluation per sample, as symride's accelerations pass)."""
        out = np.empty(t.size)
        for s in range(t.size):
            out[s] = model(t[s], ys[s, 0], ys[s, 1], ys[s, 2], ys[s, 3], p)[0]
        return out

    return rhs, body, sampled


_model_tab = _make_model(_base_tabulated)
_model_exact = _make_model(_base_exact)
rhs_tab, _body_tab, sampled_tab = _make_rhs(_model_tab)
rhs_exact, _, sampled_exact = _make_rhs(_model_exact)

CFUNC_SIG = types.void(
    types.double, types.CPointer(types.double), types.CPointer(types.double), types.CPointer(types.double)
)

# ------------------------------------------------------------------ a hand-written Dormand-Prince
#: Dormand-Prince 5(4) (Hairer's DOPRI5): stages, nodes, error weights, dense output (4th order)
_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
        [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
    ]
)
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])
_P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)


def _make_dopri(model):
    """:func:`dopri_peer` with *model*'s right-hand side inlined."""

    @njit
    def dopri(y0, t_out, h0, rtol, atol, max_steps, p):  # pragma: no cover - compiled
        return _dopri(model, y0, t_out, h0, rtol, atol, max_steps, p)

    return dopri


@njit(inline="always")
def _dopri(model, y0, t_out, h0, rtol, atol, max_steps, p):  # pragma: no cover - compiled
    """Dormand-Prince 5(4) with symride's controller (rms error norm over the states, scale atol + rtol
    max(|y|, |y_new|), factor min(10, 0.9 err^-1/5), no growth right after a rejection, first same as last),
    its 4th-order dense output at the output times, and the hand-written right-hand side inlined: the
    sampled states and the number of steps (-1 past max_steps)."""
    A, c, E, P = _A, _C, _E, _P
    ys = np.empty((t_out.size, 4))
    k = np.empty((7, 4))
    y = y0.copy()
    z = np.empty(4)
    ynew = np.empty(4)
    ys[0] = y
    t = t_out[0]
    t_end = t_out[-1]
    h = h0
    steps = 0
    rejected = False
    o = 1
    first = 0
    while o < t_out.size:
        if steps >= max_steps:
            return ys, -1
        hh = min(h, t_end - t)
        if hh <= 0:
            break
        for st in range(first, 7):
            for i in range(4):
                acc = 0.0
                for j in range(st):
                    acc += A[st, j] * k[j, i]
                z[i] = y[i] + hh * acc
            a1, a2 = model(t + c[st] * hh, z[0], z[1], z[2], z[3], p)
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
        if err <= 1.0:
            t_new = t + hh
            while o < t_out.size and t_out[o] <= t_new + 1e-12 * max(1.0, abs(t_new)):
                x = (t_out[o] - t) / hh
                for i in range(4):
                    acc = 0.0
                    xp = x
                    for j in range(4):
                        acc += (
                            k[0, i] * P[0, j]
                            + k[2, i] * P[2, j]
                            + k[3, i] * P[3, j]
                            + k[4, i] * P[4, j]
                            + k[5, i] * P[5, j]
                            + k[6, i] * P[6, j]
                        ) * xp
                        xp *= x
                    ys[o, i] = y[i] + hh * acc
                o += 1
            t = t_new
            for i in range(4):
                y[i] = ynew[i]
                k[0, i] = k[6, i]
            fac = min(10.0, 0.9 * err**-0.2) if err > 0 else 10.0
            if rejected:
                fac = min(fac, 1.0)
            rejected = False
            if hh >= h * 0.999:
                h = hh * fac
            else:
                h = max(h, hh * fac)
        else:
            h = hh * max(0.2, 0.9 * err**-0.2)
            rejected = True
    return ys, steps


dopri_peer = _make_dopri(_model_tab)
dopri_peer_exact = _make_dopri(_model_exact)

# ------------------------------------------------------------------ set-up


class Problem:
    """The benchmark's problem: the model, its base input, the sample times and the start state."""

    def __init__(self, t_end: float):
        self.num = symride.load("seat_bounce").numeric("optimal")
        series = sine_series(
            symride.get_excitation("silsoe_approx"), f_min=0.1, f_max=10.0, n_sines=200, seed=1, axes=["z"]
        )
        self.sim = Simulator(self.num)
        self.w = 2 * math.pi * series.freqs_hz
        self.ca = np.sum(series.amplitudes[:, 0, :] * np.exp(1j * series.phases[:, 0, :]), axis=1)[:, None]
        self.t = np.arange(int(round(t_end * FS)) + 1) / FS
        self.y0 = self.sim.rigid_start(self.w, self.ca)
        v = self.num.values
        # the hand-written right-hand side assumes this structure: check it against symride's tables
        M, C, K, Kf = self.num.M, self.num.C, self.num.K, self.num.Kf
        expect = (
            np.diag([v["M0"], v["Ms"]]),
            np.array([[v["Cc"], -v["Cc"]], [-v["Cc"], v["Cc"]]]),
            np.array([[v["Kc"], -v["Kc"]], [-v["Kc"], v["Kc"] + v["Kz"]]]),
            np.array([[0.0], [v["Kz"]]]),
        )
        for got, want in zip((M, C, K, Kf), expect):
            np.testing.assert_allclose(got, want, rtol=1e-14, atol=0)
        assert not np.any(self.num.Cf)
        assert [(l.link, l.kind) for l in self.num.nonlinear_laws] == [
            ("suspension", "coulomb"),
            ("suspension", "orifice"),
            ("suspension", "stop"),
        ]
        head = np.zeros(OFF)
        head[[I_M0, I_MS, I_KC, I_CC, I_KZ, I_FZ, I_CZ, I_KS]] = [
            v["M0"],
            v["Ms"],
            v["Kc"],
            v["Cc"],
            v["Kz"],
            v["Fz"],
            v["Cz"],
            v["Ksz"],
        ]
        head[I_HALF] = 0.5 * v["dz"]
        head[I_VSTICK] = self.sim.v_stick
        self.head = head
        self.set_cap(int(EVALUATION_CAP * t_end / T_END))

    def set_cap(self, cap: int) -> None:
        """The evaluation cap every method gets (symride's and the hand-written Dormand-Prince's a sixth in steps)."""
        self.cap = cap
        self.head[I_CAP] = cap

    def data_tabulated(self) -> np.ndarray:
        """The peers' data array with the base table symride's Simulator.run builds for these times."""
        table = Simulator.base_table(self.t[0], self.t[-1], self.w, self.ca)
        p = np.empty(OFF + 5 * table.shape[1])
        p[:OFF] = self.head
        p[I_T0], p[I_DT], p[I_N] = table[0, 0, 0], table[0, 0, 1], table.shape[1]
        p[OFF:] = table[1].ravel()
        return p

    def data_exact(self) -> np.ndarray:
        """The peers' data array with the harmonics themselves (the base summed exactly per evaluation)."""
        p = np.empty(OFF + 3 * self.w.size)
        p[:OFF] = self.head
        p[I_N] = self.w.size
        p[OFF:] = np.column_stack([self.w, self.ca[:, 0].real, self.ca[:, 0].imag]).ravel()
        return p


def errors(a: np.ndarray, ref: np.ndarray) -> dict:
    """The relative error of the rms value (bench_nonlinear.py's accuracy) and the waveform's rms error
    relative to the reference's rms."""
    r = math.sqrt(float(np.mean(ref**2)))
    return {
        "rms_value": abs(math.sqrt(float(np.mean(a**2))) / r - 1),
        "waveform": math.sqrt(float(np.mean((a - ref) ** 2))) / r,
    }


class Skipped(Exception):
    """A rung past the evaluation cap."""


def _thread_timed(fn):
    start = time.thread_time()
    out = fn()
    return time.thread_time() - start, out


# ------------------------------------------------------------------ the methods
# each: run(rtol) -> (z1'' at the samples, evaluations or steps); raises Skipped past the cap


def symride_run(pb: Problem, rtol: float, atol: float | None = None, trial: bool = False, events: bool = False):
    """symride's Dormand-Prince through its API; *events*: with event location at the switches
    (``DormandPrince(events=True)``, :mod:`symride.nonlinear.events`)."""
    integ = DormandPrince(
        rtol=rtol, atol=rtol * ATOL_PER_RTOL if atol is None else atol, max_steps=pb.cap // 6, events=events
    )
    try:
        r = pb.sim.run(pb.t, pb.w, pb.ca, pb.y0, integ)
    except SymrideError as exc:
        raise Skipped(str(exc)) from None
    info = {"steps": int(r.steps)}
    if events:
        run = integ.last_run
        info.update(switches=run.switches, evaluations=run.evaluations)
    return r.qdd[:, 0], info


#: the method every peer's time is divided by (the one beside it in each interleaved round)
SYMRIDE = "symride Dormand-Prince, events"
#: symride's Dormand-Prince without event location: timed against the baseline like a peer
SYMRIDE_PLAIN = "symride Dormand-Prince (no events)"


def _counted(p):
    n = int(p[I_COUNT])
    if n > p[I_CAP]:
        raise Skipped(f"more than {int(p[I_CAP])} evaluations")
    return {"evaluations": n}


def numbalsoda_method(pb: Problem, solver: str, cf, exact: bool = False):
    fn = getattr(numbalsoda, solver)
    sampled = sampled_exact if exact else sampled_tab

    def run(rtol, atol=None, trial=False):
        p = pb.data_exact() if exact else pb.data_tabulated()
        usol, ok = fn(
            cf.address,
            pb.y0,
            pb.t,
            data=p,
            rtol=rtol,
            atol=rtol * ATOL_PER_RTOL if atol is None else atol,
            mxstep=MXSTEP if solver == "lsoda" else pb.cap,
        )
        info = _counted(p)
        if not ok:
            raise Skipped(f"numbalsoda {solver} failed")
        p[I_COUNT] = 0.0
        return sampled(pb.t, usol, p), info

    return run


def dopri_peer_method(pb: Problem, exact: bool = False):
    dopri, sampled = (dopri_peer_exact, sampled_exact) if exact else (dopri_peer, sampled_tab)

    def run(rtol, atol=None, trial=False):
        p = pb.data_exact() if exact else pb.data_tabulated()
        ys, steps = dopri(pb.y0, pb.t, 1.0 / FS, rtol, rtol * ATOL_PER_RTOL if atol is None else atol, pb.cap // 6, p)
        if steps < 0:
            raise Skipped(f"more than {pb.cap // 6} steps")
        return sampled(pb.t, ys, p), {"steps": int(steps)}

    return run


def _guarded(rhs, p):
    """*rhs* raising :class:`Skipped` past the evaluation cap (a Python check per call: for the trial run of a
    rung only; LSODA behind odeint otherwise went on for minutes past the cap with zero derivatives)."""

    def fun(t, y, p):
        out = rhs(t, y, p)
        if p[I_COUNT] > p[I_CAP]:
            raise Skipped(f"more than {int(p[I_CAP])} evaluations")
        return out

    return fun


def odeint_method(pb: Problem):
    def run(rtol, atol=None, trial=False):
        p = pb.data_tabulated()
        atol = rtol * ATOL_PER_RTOL if atol is None else atol
        ys, out = odeint(
            _guarded(rhs_tab, p) if trial else rhs_tab,
            pb.y0,
            pb.t,
            args=(p,),
            rtol=rtol,
            atol=atol,
            tfirst=True,
            mxstep=MXSTEP,
            full_output=True,
        )
        info = _counted(p)
        if out["message"] != "Integration successful.":
            raise Skipped(f"odeint: {out['message']}")
        return sampled_tab(pb.t, ys, p), info

    return run


def solve_ivp_method(pb: Problem, method: str, exact: bool = False):
    rhs, sampled = (rhs_exact, sampled_exact) if exact else (rhs_tab, sampled_tab)

    def run(rtol, atol=None, trial=False):
        p = pb.data_exact() if exact else pb.data_tabulated()
        atol = rtol * ATOL_PER_RTOL if atol is None else atol
        sol = solve_ivp(
            _guarded(rhs, p) if trial else rhs,
            (pb.t[0], pb.t[-1]),
            pb.y0,
            method=method,
            t_eval=pb.t,
            args=(p,),
            rtol=rtol,
            atol=atol,
        )
        info = _counted(p)
        if sol.status != 0:
            raise Skipped(f"solve_ivp {method}: {sol.message}")
        return sampled(pb.t, np.ascontiguousarray(sol.y.T), p), info

    return run


#: the peers' settings, as recorded in the results file
SETTINGS = {
    SYMRIDE: "symride.nonlinear.simulate.DormandPrince(rtol, atol = rtol * 1e-3, events=True) through "
    "Simulator.run: the friction, stop and orifice switches located on the dense output and restarted at "
    "(symride.nonlinear.events); the baseline every ratio divides by",
    SYMRIDE_PLAIN: "DormandPrince(rtol, atol = rtol * 1e-3) without event location (the integrator before "
    "issue 25's events), timed against the baseline like a peer",
    "numbalsoda LSODA": "numbalsoda.lsoda, numba cfunc right-hand side (data array: the model's numbers and the "
    "base table), t_eval = the 256 Hz samples, rtol, atol = rtol * 1e-3, mxstep 100000 (per output interval)",
    "numbalsoda DOP853": "numbalsoda.dop853, the same cfunc, t_eval = the 256 Hz samples, rtol, atol = rtol * 1e-3, "
    "mxstep = the evaluation cap (its mxstep counts the whole run)",
    "numba Dormand-Prince": "a hand-written numba Dormand-Prince 5(4): symride's controller and 4th-order dense "
    "output, the hand-written right-hand side inlined; first step 1/256 s, rtol, atol = rtol * 1e-3",
    "odeint": "scipy.integrate.odeint(tfirst=True, mxstep=100000) calling a numba njit rhs(t, y, p) "
    "(one array argument, table-interpolated base), rtol, atol = rtol * 1e-3",
    "solve_ivp LSODA": "scipy.integrate.solve_ivp(method='LSODA', t_eval = the samples, args=(p,)) calling the same "
    "numba rhs, rtol, atol = rtol * 1e-3",
}


def ladder(name, run, ref, rungs, metric):
    """Every rung of *run*: its errors (a trial run, with the evaluation cap) and, when it passes, its time: the
    min of :data:`SELECTION_RUNS` more runs' thread CPU time."""
    rows = []
    for rtol in rungs:
        try:
            elapsed, (a, info) = _thread_timed(lambda: run(rtol, trial=True))
        except Skipped as exc:
            print(f"  {name:22s} rtol {rtol:7.0e}: skipped ({exc})")
            rows.append({"rtol": rtol, "skipped": str(exc)})
            continue
        err = errors(a, ref)
        passes = err[metric] <= TARGET
        if passes:
            elapsed = min(_thread_timed(lambda: run(rtol))[0] for _ in range(SELECTION_RUNS))
        rows.append({"rtol": rtol, **err, "passes": passes, "seconds": elapsed, **info})
        print(
            f"  {name:22s} rtol {rtol:7.0e}: rms-value error {err['rms_value']:.2e}, waveform {err['waveform']:.2e}"
            f"{'  passes' if passes else ''}  {elapsed * 1e3:8.1f} ms  {info}"
        )
    return rows


def cheapest(rows, metric=None):
    ok = [r for r in rows if "skipped" not in r and (r["passes"] if metric is None else r[metric] <= TARGET)]
    return min(ok, key=lambda r: r["seconds"]) if ok else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=7, help="interleaved timing rounds (default 7)")
    ap.add_argument("--quick", action="store_true", help="smoke run: 10 s simulated, 4 rungs, 1 round, no file")
    ap.add_argument(
        "--metric",
        choices=("rms_value", "waveform"),
        default="rms_value",
        help="the error a rung must keep within 1e-4 (default: the rms value's, as bench_nonlinear.py)",
    )
    args = ap.parse_args()
    rounds = 1 if args.quick else args.rounds
    rungs = QUICK_LADDER if args.quick else LADDER
    pb = Problem(10.0 if args.quick else T_END)
    metric = args.metric

    # ---------------------------------------------------------- compile (excluded from every timing)
    compile_s = {}
    t0 = time.perf_counter()
    symride_run(pb, 1e-3)
    compile_s["symride (first run: compile or load from the disk cache)"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    symride_run(pb, 1e-3, events=True)
    compile_s["symride with events (first run: compile or load from the disk cache)"] = time.perf_counter() - t0
    p = pb.data_tabulated()
    for label, fn in (
        ("numba rhs (tabulated base)", lambda: rhs_tab(0.0, pb.y0, p)),
        ("numba rhs (exact base)", lambda: rhs_exact(0.0, pb.y0, pb.data_exact())),
        (
            "sampled accelerations",
            lambda: (
                sampled_tab(pb.t[:3], np.zeros((3, 4)), p),
                sampled_exact(pb.t[:3], np.zeros((3, 4)), pb.data_exact()),
            ),
        ),
        ("numba Dormand-Prince", lambda: dopri_peer(pb.y0, pb.t[:3], 1 / FS, 1e-3, 1e-6, 100, p)),
        (
            "numba Dormand-Prince (exact base)",
            lambda: dopri_peer_exact(pb.y0, pb.t[:3], 1 / FS, 1e-3, 1e-6, 100, pb.data_exact()),
        ),
    ):
        t0 = time.perf_counter()
        fn()
        compile_s[label] = time.perf_counter() - t0
    t0 = time.perf_counter()
    cf_tab = cfunc(CFUNC_SIG)(_make_cfunc_body(_body_tab))
    compile_s["cfunc right-hand side"] = time.perf_counter() - t0
    if numbalsoda is not None:
        for solver in ("lsoda", "dop853"):
            t0 = time.perf_counter()
            numbalsoda_method(pb, solver, cf_tab)(1e-3)
            compile_s[f"numbalsoda {solver} driver (numba)"] = time.perf_counter() - t0

    # same equations: the peers' right-hand side against symride's accelerations at its own states
    r = pb.sim.run(pb.t, pb.w, pb.ca, pb.y0, DormandPrince(rtol=1e-6, atol=1e-9, events=False))
    ys = np.column_stack([r.q, r.qd])
    same = float(np.max(np.abs(sampled_tab(pb.t, ys, pb.data_tabulated()) - r.qdd[:, 0])) / np.max(np.abs(r.qdd[:, 0])))
    same_exact = float(
        np.max(np.abs(sampled_exact(pb.t, ys, pb.data_exact()) - r.qdd[:, 0])) / np.max(np.abs(r.qdd[:, 0]))
    )
    print(
        f"the peers' right-hand side vs symride's accelerations at the same states: max relative difference "
        f"{same:.1e} (tabulated base), {same_exact:.1e} (exact base)"
    )
    assert same < 1e-10, "the peers' equations are not symride's (has the base table's layout changed?)"

    # ---------------------------------------------------------- the converged reference
    print(f"reference: symride Dormand-Prince rtol {REF_RTOL:g}, atol {REF_RTOL * ATOL_PER_RTOL:g}")
    ladder_cap = pb.cap
    pb.set_cap(20 * ladder_cap)  # the reference and its checks run tight tolerances: no cap in their way
    t_ref, (ref, ref_info) = _thread_timed(lambda: symride_run(pb, REF_RTOL))
    checks = {}
    candidates = [
        ("symride Dormand-Prince rtol 1e-11", lambda: symride_run(pb, REF_RTOL / 10)),
        ("symride Dormand-Prince rtol 1e-9", lambda: symride_run(pb, REF_RTOL * 10)),
        ("symride Dormand-Prince with events rtol 1e-10", lambda: symride_run(pb, REF_RTOL, events=True)),
    ]
    if numbalsoda is not None:
        candidates += [
            (
                "numbalsoda DOP853 rtol 1e-10 (same equations, tabulated base)",
                lambda: numbalsoda_method(pb, "dop853", cf_tab)(REF_RTOL),
            )
        ]
    # the base table's part: symride's scheme (the hand-written Dormand-Prince) with the base summed exactly
    candidates += [
        (
            "numba Dormand-Prince rtol 1e-10, base summed exactly (200 harmonics)",
            lambda: dopri_peer_method(pb, exact=True)(REF_RTOL),
        )
    ]
    if not args.quick:
        candidates += [
            (
                "scipy solve_ivp DOP853 rtol 1e-10 (same equations, tabulated base)",
                lambda: solve_ivp_method(pb, "DOP853")(REF_RTOL),
            )
        ]
    candidates += [
        (
            "symride RK4, 128 steps per sample (the old reference)",
            lambda: (pb.sim.run(pb.t, pb.w, pb.ca, pb.y0, RK4(128)).qdd[:, 0], {}),
        )
    ]
    for label, fn in candidates:
        try:
            elapsed, (a, info) = _thread_timed(fn)
        except Skipped as exc:
            checks[label] = {"skipped": str(exc)}
            print(f"  {label}: skipped ({exc})")
            continue
        checks[label] = {**errors(a, ref), "seconds": elapsed, **info}
        c = checks[label]
        print(f"  {label}: rms-value difference {c['rms_value']:.1e}, waveform {c['waveform']:.1e} ({elapsed:.2f} s)")

    pb.set_cap(ladder_cap)

    # ---------------------------------------------------------- every method on the ladder
    methods = {
        SYMRIDE: lambda rtol, atol=None, trial=False: symride_run(pb, rtol, atol, events=True),
        SYMRIDE_PLAIN: lambda rtol, atol=None, trial=False: symride_run(pb, rtol, atol),
    }
    if numbalsoda is not None:
        methods["numbalsoda LSODA"] = numbalsoda_method(pb, "lsoda", cf_tab)
        methods["numbalsoda DOP853"] = numbalsoda_method(pb, "dop853", cf_tab)
    methods["numba Dormand-Prince"] = dopri_peer_method(pb)
    methods["odeint"] = odeint_method(pb)
    methods["solve_ivp LSODA"] = solve_ivp_method(pb, "LSODA")
    print(f"ladder (target: {metric} error <= {TARGET:g}; atol = rtol * {ATOL_PER_RTOL:g})")
    rows = {name: ladder(name, run, ref, rungs, metric) for name, run in methods.items()}
    chosen = {name: cheapest(r) for name, r in rows.items()}
    other = "waveform" if metric == "rms_value" else "rms_value"
    chosen_other = {name: cheapest(r, other) for name, r in rows.items()}

    # ---------------------------------------------------------- interleaved timing at the cheapest rungs
    sym = chosen[SYMRIDE]
    timing = {}
    if sym is None:
        print("symride: no rung passes; nothing to time")
    else:
        for name, run in methods.items():
            if name == SYMRIDE or chosen[name] is None:
                continue
            rt = chosen[name]["rtol"]
            ts, tp = [], []
            for _ in range(rounds):
                ts.append(_thread_timed(lambda: symride_run(pb, sym["rtol"], events=True))[0])
                tp.append(_thread_timed(lambda: run(rt))[0])
            ratios = [b / a for a, b in zip(ts, tp)]
            timing[name] = {
                "rtol": rt,
                "peer_s": statistics.median(tp),
                "symride_s": statistics.median(ts),
                "ratio": statistics.median(ratios),
                "ratios": ratios,
            }
            tn = timing[name]
            print(
                f"  {name:22s} at rtol {rt:g}: {tn['peer_s'] * 1e3:8.1f} ms, symride (rtol {sym['rtol']:g}) "
                f"{tn['symride_s'] * 1e3:6.1f} ms beside it: {tn['ratio']:.2f}x symride's time"
            )

    # symride's tolerance for a given error: the loosest rung from which every tighter rung meets it
    sym_rows = [r for r in rows[SYMRIDE] if "skipped" not in r]
    advice = {}
    for target in (1e-2, 1e-3, 1e-4, 1e-5):
        for m in ("rms_value", "waveform"):
            ok = [r["rtol"] for i, r in enumerate(sym_rows) if all(s[m] <= target for s in sym_rows[i:])]
            advice[f"{m} <= {target:g}"] = ok[0] if ok else None
    print(f"{SYMRIDE}: the loosest rtol from which every tighter rung meets the error:")
    for k, v in advice.items():
        print(f"  {k}: {v}")

    if args.quick:
        print("(quick run: nothing written)")
        return
    path = write_result(
        "timedomain" if metric == "rms_value" else "timedomain_waveform",
        {
            "problem": "seat_bounce (optimal), 60 s, 200-sine silsoe_approx base (0.1-10 Hz, seed 1), rigid start; "
            "output z1'' at 256 Hz",
            "metric": metric,
            "metrics": {
                "rms_value": "|rms(a) / rms(a_ref) - 1| (bench_nonlinear.py's accuracy)",
                "waveform": "rms(a - a_ref) / rms(a_ref)",
            },
            "target": TARGET,
            "ladder": list(rungs),
            "atol_per_rtol": ATOL_PER_RTOL,
            "evaluation_cap": EVALUATION_CAP,
            "base_motion": "the peers: symride's Simulator.base_table (inverse FFT on a grid, x, v, a, jerk, snap), "
            "quintic Hermite interpolation as symride's kernels; built inside each timed run",
            "same_equations_max_rel_diff": {"tabulated": same, "exact_base": same_exact},
            "reference": {
                "method": f"symride Dormand-Prince rtol {REF_RTOL:g} atol {REF_RTOL * ATOL_PER_RTOL:g}",
                "seconds": t_ref,
                **ref_info,
                "checks": checks,
            },
            "compile_s": compile_s,
            "settings": SETTINGS,
            "rungs": rows,
            "cheapest_passing_rung": chosen,
            f"cheapest_passing_rung_by_{other}": chosen_other,
            "rounds": rounds,
            "timing": timing,
            "symride_rtol_for_error": advice,
            "goals": {
                "numbalsoda LSODA ratio (time / symride) at least": 2.0,
                "numba Dormand-Prince ratio (time / symride) at least": 1 / 1.2,
            },
        },
    )
    print(f"written {path}")


def _make_cfunc_body(body):
    """*body* (t, u, du, p) as a function numba's cfunc can compile (its model inlined)."""
    jb = njit(inline="always")(body)

    def f(t, u, du, p):  # pragma: no cover - compiled
        jb(t, u, du, p)

    return f


if __name__ == "__main__":
    main()
