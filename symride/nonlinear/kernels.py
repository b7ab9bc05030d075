"""Compiled (numba) right-hand side and integrators for the nonlinear seat models.

The right-hand side is assembled from the numeric model's arrays (M^-1, C,
K, Cf, Kf) and the link tables the symbolic model produced (the geometry
rows G, G0 of every link with nonlinear laws and each law's kind and
coefficients), so it is the same model the linear and linearized paths
use:

    M q'' = -C q' - K q + Cf q0' + Kf q0 - sum_i g_i^T f_i(d_i, d_i')

Base motion is a sum of harmonics per input, evaluated exactly (acceleration,
velocity and displacement).  With many harmonics it is tabulated once on a
grid (by inverse FFT when the harmonics lie on a frequency grid, see
:mod:`symride.nonlinear.simulate`, else by :func:`base_table`'s phasor
recurrence) and evaluated by quintic Hermite interpolation
with the exact derivatives, so each evaluation costs O(inputs), not
O(harmonics); the grid step is chosen for an interpolation error of about
1e-7 of the signal.

Coulomb friction has genuine stick-slip (Karnopp's model): while a link's
relative velocity is within ``v_stick`` of zero, the friction force is the
force that keeps the link's relative acceleration at zero, as long as that
force does not exceed the friction limit; otherwise it slides with the limit
force.  So friction locks a link when the drive cannot overcome it.

A law without a hand-written kernel here (the law table's ``KIND_COMPILED``:
the cubic spring, the air spring, a measured table, a user's law) is called
through its compiled force ``f(d, v, p)`` (:mod:`symride.laws.physics`), all
of a model's chained into one dispatch function (:func:`compiled_laws`) that
the kernels receive; without such laws they receive the integer 0 and are the
shipped, disk-cached kernels.

Semi-active dampers call a control law, a jitted function
``law(v_abs, v_rel, d) -> fraction`` giving the damper coefficient as a
fraction of ``c_on`` (see :mod:`symride.nonlinear.control`); the skyhook law
may return a negative code (-1) meaning "skyhook force ``c_on |v_abs| v_abs``".

Integrators: classical fixed-step RK4, and Dormand-Prince 5(4) with error
control that steps exactly onto the output times.

What a kernel costs to compile on first use (before numba's disk cache has
it) shapes the code: the integrators take every array from their Python
callers (:func:`rk4`, :func:`dopri`, :func:`accelerations`), so no numpy
constructor is compiled and no reference counting is generated
(``_nrt=False``); their stages are one loop with one call of the right-hand
side, which numba inlines (``inline="always"``), so it is typed and optimized
once, inside the integrator, and not also compiled on its own.  A compiled
RK4 used to cost its right-hand side's compilation twice (alone, then again
linked into the integrator) and seven numpy constructors.
"""

from __future__ import annotations

import functools
import hashlib
import math

import numba
import numpy as np
from numba import types
from numba.extending import NativeValue, models, overload, register_model, typeof_impl, unbox

from .._jit import njit
from ..laws.physics import KIND_COMPILED, KIND_COULOMB, KIND_ORIFICE, KIND_SEMI, KIND_STOP

#: the law codes the right-hand side knows (the law table's LawPhysics.kernel_code)
KERNEL_CODES = (KIND_COULOMB, KIND_ORIFICE, KIND_STOP, KIND_SEMI, KIND_COMPILED)

__all__ = ["KIND_COULOMB", "KIND_ORIFICE", "KIND_STOP", "KIND_SEMI", "KIND_COMPILED", "rk4", "dopri",
           "accelerations", "base_motion", "base_table", "compiled_laws"]


@njit(nogil=True, error_model="numpy", inline="always")   # typed inside _rhs: no library of its own
def base_motion(t, w, ca, x0, v0, a0):  # pragma: no cover - compiled
    """Base displacement, velocity, acceleration of every input at time t.

    ``ca[k, j]`` is the complex amplitude of harmonic k (rad/s ``w[k]``) in the
    acceleration of input j: ``a_j = Re sum_k ca[k, j] exp(i w_k t)``.
    """
    m = ca.shape[1]
    for j in range(m):
        x0[j] = 0.0
        v0[j] = 0.0
        a0[j] = 0.0
    for k in range(w.size):
        wk = w[k]
        c = math.cos(wk * t)
        s = math.sin(wk * t)
        for j in range(m):
            re = ca[k, j].real
            im = ca[k, j].imag
            acc = re * c - im * s                 # Re(ca e^{iwt})
            vel = (re * s + im * c) / wk          # Re(ca e^{iwt} / (i w))
            a0[j] += acc
            v0[j] += vel
            x0[j] -= acc / (wk * wk)              # Re(ca e^{iwt} / (i w)^2)


#: built-in control laws by code (passive, skyhook, scheme1, scheme2); see symride.nonlinear.control
LAW_PASSIVE, LAW_SKYHOOK, LAW_SCHEME1, LAW_SCHEME2 = 0, 1, 2, 3


def apply_law(law, v_abs, v_rel, d):
    """Damper fraction from a built-in law code or a user's jitted law (compiled variants below)."""
    raise NotImplementedError  # pragma: no cover - replaced inside compiled code


@overload(apply_law)
def _apply_law_impl(law, v_abs, v_rel, d):  # pragma: no cover - compiled
    if isinstance(law, types.Integer):
        # built-in laws by code: keeps the kernels cacheable on disk
        def impl(law, v_abs, v_rel, d):
            if law == LAW_PASSIVE:
                return 1.0
            if law == LAW_SKYHOOK:
                return -1.0 if v_abs * v_rel > 0.0 else 0.0
            if law == LAW_SCHEME1:
                return 1.0 if v_abs * v_rel >= 0.0 else 0.0
            return 1.0 if v_rel * d <= 0.0 else 0.0
        return impl

    def call(law, v_abs, v_rel, d):
        return law(v_abs, v_rel, d)
    return call


def compiled_force(custom, slot, d, v, p):
    """The force of the compiled law in *slot* (see :func:`compiled_laws`); 0 when *custom* is the integer 0."""
    raise NotImplementedError  # pragma: no cover - replaced inside compiled code


@overload(compiled_force, inline="always")
def _compiled_force_impl(custom, slot, d, v, p):  # pragma: no cover - compiled
    # chosen by the type of *custom*: the integer 0 (no compiled laws, the kernels as shipped and cached on
    # disk) or the dispatch function of the model's compiled laws (a kernel compiled for it in the process)
    if isinstance(custom, types.Integer):
        def none(custom, slot, d, v, p):
            return 0.0
        return none
    if isinstance(custom, LawSetType):
        # a constant of the compiled code, not an argument: the kernel is cached on disk for this set of laws
        dispatch = _LAW_SETS[custom.law_key]

        def constant(custom, slot, d, v, p):
            return dispatch(slot, d, v, p)
        return constant

    def call(custom, slot, d, v, p):
        return custom(slot, d, v, p)
    return call


class LawSet:
    """A model's compiled laws as the kernels receive them: *key* names the laws' forces (a hash of their
    sources), and the kernels compiled for it (once, cached on disk per user) call *dispatch* directly."""

    def __init__(self, key: str, dispatch):
        self.key, self.dispatch = key, dispatch
        _LAW_SETS[key] = dispatch


#: LawSet key -> its dispatch function (read when a kernel is compiled for the set)
_LAW_SETS: dict = {}


class LawSetType(types.Opaque):
    """numba's type of a :class:`LawSet`: one per key, so a kernel compiled for it is its own cache entry."""

    def __init__(self, law_key: str):
        self.law_key = law_key
        super().__init__(name=f"LawSet({law_key})")


@typeof_impl.register(LawSet)
def _typeof_law_set(value, context):
    return LawSetType(value.key)


register_model(LawSetType)(models.OpaqueModel)


@unbox(LawSetType)
def _unbox_law_set(typ, obj, c):  # pragma: no cover - compiled
    return NativeValue(c.context.get_dummy_value())


def _no_law(slot, d, v, p):  # pragma: no cover - compiled
    return 0.0


def _chain(force, rest):
    """``dispatch(slot, d, v, p)``: *force* at slot 0, *rest* at slot - 1 beyond."""
    def dispatch(slot, d, v, p):  # pragma: no cover - compiled
        if slot == 0:
            return force(d, v, p)
        return rest(slot - 1, d, v, p)
    return numba.njit(nogil=True, error_model="numpy")(dispatch)


@functools.cache
def compiled_laws(forces: tuple, keys: tuple | None = None):
    """What the kernels receive for the compiled laws *forces* (numba functions ``f(d, v, p)``, one per
    slot): the integer 0 when there are none, else the forces chained into one jitted
    ``dispatch(slot, d, v, p)``.  With *keys* (one string per force naming its code: its source) a
    :class:`LawSet`: the kernels compile for it once and are cached on disk in the per-user cache
    (:func:`symride._jit.cache_dir`, never the package); without, the dispatch function itself, for which
    the kernels compile in the process."""
    if not forces:
        return 0
    fn = numba.njit(nogil=True, error_model="numpy")(_no_law)
    for force in reversed(forces):
        fn = _chain(force, fn)
    if keys is None:
        return fn
    return LawSet(hashlib.sha256("\0".join(keys).encode()).hexdigest()[:32], fn)


@njit(nogil=True, error_model="numpy")
def base_table(t0, dt, n, w, ca):  # pragma: no cover - compiled
    """Base displacement, velocity, acceleration, jerk and snap of every input on a grid t0 + i dt.

    The harmonics are the inner loop (independent phasor recurrences, which
    vectorize); every 256 points they are re-synchronised with exact cos/sin.
    """
    m = ca.shape[1]
    N = w.size
    X = np.zeros((n, m))
    V = np.zeros((n, m))
    A = np.zeros((n, m))
    J = np.zeros((n, m))
    Sn = np.zeros((n, m))
    sr = np.cos(w * dt)
    si = np.sin(w * dt)
    for j in range(m):
        zr = np.empty(N)
        zi = np.empty(N)
        for i in range(n):
            if i % 256 == 0:
                ti = t0 + i * dt
                for k in range(N):
                    c = math.cos(w[k] * ti)
                    s = math.sin(w[k] * ti)
                    zr[k] = ca[k, j].real * c - ca[k, j].imag * s
                    zi[k] = ca[k, j].real * s + ca[k, j].imag * c
            a = 0.0
            jk = 0.0
            sn = 0.0
            v = 0.0
            x = 0.0
            for k in range(N):
                wk = w[k]
                a += zr[k]
                jk -= wk * zi[k]
                sn -= wk * wk * zr[k]
                v += zi[k] / wk
                x -= zr[k] / (wk * wk)
                r = zr[k] * sr[k] - zi[k] * si[k]
                zi[k] = zr[k] * si[k] + zi[k] * sr[k]
                zr[k] = r
            A[i, j] = a
            J[i, j] = jk
            Sn[i, j] = sn
            V[i, j] = v
            X[i, j] = x
    return X, V, A, J, Sn


@njit(nogil=True, error_model="numpy")
def _hermite5(f0, d0, c0, f1, d1, c1, s, dt):  # pragma: no cover - compiled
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


@njit(nogil=True, error_model="numpy", inline="always")
def _base_table(t, table, x0, v0, a0):  # pragma: no cover - compiled
    """Base motion at t from the table (quintic Hermite with the exact derivatives)."""
    tt0 = table[0, 0, 0]
    dt = table[0, 0, 1]
    u = (t - tt0) / dt
    i = int(u)
    if i < 0:
        i = 0
    if i > table.shape[1] - 3:
        i = table.shape[1] - 3
    s = u - i
    for j in range(x0.size):
        r = 1 + j
        x0[j] = _hermite5(table[r, i, 0], table[r, i, 1], table[r, i, 2], table[r, i + 1, 0], table[r, i + 1, 1],
                          table[r, i + 1, 2], s, dt)
        v0[j] = _hermite5(table[r, i, 1], table[r, i, 2], table[r, i, 3], table[r, i + 1, 1], table[r, i + 1, 2],
                          table[r, i + 1, 3], s, dt)
        a0[j] = _hermite5(table[r, i, 2], table[r, i, 3], table[r, i, 4], table[r, i + 1, 2], table[r, i + 1, 3],
                          table[r, i + 1, 4], s, dt)


def base_at(t, w, ca, table, x0, v0, a0):
    """Base motion at t into x0, v0, a0: from *table*, or the exact harmonic sum when *table* is None."""
    raise NotImplementedError  # pragma: no cover - replaced inside compiled code


@overload(base_at, inline="always")
def _base_at_impl(t, w, ca, table, x0, v0, a0):  # pragma: no cover - compiled
    # chosen by the type of *table* when the kernel is compiled, not by a branch inside it: with the
    # harmonic sum's loop in the same function a table evaluation took 79 ns instead of 19, and the
    # right-hand side 352 ns instead of 178 (measured; Dormand-Prince 60 s 34 -> 19 ms in the kernel);
    # each integrator thus compiles once per kind of input it is used with
    if isinstance(table, types.NoneType):
        def exact(t, w, ca, table, x0, v0, a0):
            base_motion(t, w, ca, x0, v0, a0)
        return exact

    def tabulated(t, w, ca, table, x0, v0, a0):
        _base_table(t, table, x0, v0, a0)
    return tabulated


# No reference counting in the right-hand side (numba's ``_nrt=False``, the flag numba's own string
# helpers use): it allocates nothing and only reads and writes arrays its caller owns.  With the
# runtime on, numba increfs the eleven arrays the law loops use on entry and decrefs them after their
# last use, and LLVM's reference-count pruning cannot pair them across those loops: 22 atomic
# operations an evaluation, 96 of its 174 ns (measured; Dormand-Prince 60 s of the bounce seat
# 19 -> 10 ms in the kernel, results identical).
@njit(nogil=True, error_model="numpy", _nrt=False, inline="always")
def _rhs(t, y, out, n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick, law, forces, x0, v0, a0,
         table):
    # pragma: no cover - compiled
    base_at(t, w, ca, table, x0, v0, a0)
    L = G.shape[0]
    # scratch space in the tail of the forces buffer: gen (n), d, dd, vabs (L each), indexed directly
    # (array slices cost about 40 % of an evaluation here); q = y[:n], q' = y[n:]
    ne = kind.size
    ig, idd = ne, ne + n                          # gen at forces[ig + i]; d at [idd + l], dd at [idd + L + l]
    iv = ne + n + 2 * L                           # vabs at forces[iv + l]
    m = x0.size
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc -= C[i, j] * y[n + j] + K[i, j] * y[j]
        for j in range(m):
            acc += Cf[i, j] * v0[j] + Kf[i, j] * x0[j]
        forces[ig + i] = acc
    for l in range(L):
        s1 = 0.0
        s2 = 0.0
        for i in range(n):
            s1 += G[l, i] * y[i]
            s2 += G[l, i] * y[n + i]
        forces[iv + l] = s2
        for j in range(m):
            s1 -= G0[l, j] * x0[j]
            s2 -= G0[l, j] * v0[j]
        forces[idd + l] = s1
        forces[idd + L + l] = s2
    # smooth nonlinear laws first, Coulomb last (its stuck force balances the rest)
    for e in range(ne):
        l = link[e]
        dl = forces[idd + l]
        vl = forces[idd + L + l]
        f = 0.0
        if kind[e] == KIND_ORIFICE:
            f = p1[e] * abs(vl) * vl
        elif kind[e] == KIND_STOP:
            half = 0.5 * p2[e]
            if dl > half:
                f = p1[e] * (dl - half)
            elif dl < -half:
                f = p1[e] * (dl + half)
        elif kind[e] == KIND_COMPILED:
            f = compiled_force(custom, int(p1[e]), dl, vl, pc[e])
        elif kind[e] == KIND_SEMI:
            va = forces[iv + l]
            frac = apply_law(law, va, vl, dl)
            if frac < 0.0:
                f = p1[e] * abs(va) * va          # skyhook force on the absolute velocity
            else:
                f = p1[e] * (p2[e] + (1.0 - p2[e]) * frac) * abs(vl) * vl
        else:
            continue
        forces[e] = f
        for i in range(n):
            forces[ig + i] -= G[l, i] * f
    for e in range(ne):
        if kind[e] != KIND_COULOMB:
            continue
        l = link[e]
        F = p1[e]
        vl = forces[idd + L + l]
        if abs(vl) > v_stick:
            f = F if vl > 0 else -F
        else:
            # force that keeps the link's relative acceleration zero: A - B f = 0
            A = 0.0
            B = 0.0
            for i in range(n):
                mg = 0.0
                mgen = 0.0
                for j in range(n):
                    mg += Minv[i, j] * G[l, j]
                    mgen += Minv[i, j] * forces[ig + j]
                A += G[l, i] * mgen
                B += G[l, i] * mg
            for j in range(m):
                A -= G0[l, j] * a0[j]
            f = A / B
            if f > F:
                f = F
            elif f < -F:
                f = -F
        forces[e] = f
        for i in range(n):
            forces[ig + i] -= G[l, i] * f
    for i in range(n):
        out[i] = y[n + i]
        acc = 0.0
        for j in range(n):
            acc += Minv[i, j] * forces[ig + j]
        out[n + i] = acc


@njit(nogil=True, error_model="numpy", _nrt=False, inline="always")
def _record(o, forces, x0, v0, a0, fo, bx, bv, ba):  # pragma: no cover - compiled
    """Store the law forces and base motion of the last right-hand-side evaluation in row o."""
    for e in range(fo.shape[1]):
        fo[o, e] = forces[e]
    for j in range(bx.shape[1]):
        bx[o, j] = x0[j]
        bv[o, j] = v0[j]
        ba[o, j] = a0[j]


@njit(nogil=True, error_model="numpy", _nrt=False)   # allocates nothing (see _rhs): the caller does
def _rk4_kernel(y, t0, h, n_steps, every, n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick, law,
                table, ts, ys, qdd, fe, X0, V0, A0, k, tmp, forces, x0, v0, a0):
    # pragma: no cover - compiled
    """Fixed-step RK4 from the state *y* (overwritten) every *every* steps (the first sample is t0), into the
    caller's arrays: times *ts*, states *ys*, q'' *qdd*, element forces *fe*, base *X0*, *V0*, *A0* at the
    samples; the stages *k* (4 rows as long as y), *tmp*, *forces* (zeros, see :func:`_rhs`), *x0*, *v0*,
    *a0* (one per input) are scratch space.

    The samples' accelerations, forces and base motion are the first stage of the step that starts there
    (and one more evaluation at the end), so no second pass over the samples is needed: they equal what
    :func:`accelerations` computes from the sampled states, bit for bit.

    The four stages are one loop with one call of the right-hand side, which is inlined (typed and
    optimized once, in this kernel: compiled on its own as well, and called from four places, it cost
    twice the compile time).
    """
    ts[0] = t0
    for i in range(y.size):          # element loops, not row assignment: no shape-checked copy to compile
        ys[0, i] = y[i]
    t = t0
    out = 1
    s = 1                            # the step being taken (n_steps + 1: the last sample's evaluation)
    st = 0                           # its stage
    while True:
        if st == 0:
            src = y
            tt = t
        else:
            c = h if st == 3 else 0.5 * h
            for i in range(y.size):
                tmp[i] = y[i] + c * k[st - 1, i]
            src = tmp
            tt = t + c
        _rhs(tt, src, k[st], n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick, law, forces, x0, v0,
             a0, table)
        if st == 0 and (s - 1) % every == 0:     # y is sample (s - 1) // every: record its first stage
            o = (s - 1) // every
            for i in range(n):
                qdd[o, i] = k[0, n + i]
            _record(o, forces, x0, v0, a0, fe, X0, V0, A0)
        if s > n_steps:
            break
        st += 1
        if st == 4:
            for i in range(y.size):
                y[i] += h / 6.0 * (k[0, i] + 2.0 * k[1, i] + 2.0 * k[2, i] + k[3, i])
            t = t0 + s * h
            if s % every == 0:
                ts[out] = t
                for i in range(y.size):
                    ys[out, i] = y[i]
                out += 1
            s += 1
            st = 0
            if s > n_steps and n_steps % every != 0:     # the last sample is not one: no evaluation there
                break


def _work(n, m, kind, G):
    """The right-hand side's scratch space: the forces buffer (zeros, see :func:`_rhs`) and the base motion
    x0, v0, a0 of the *m* inputs."""
    return np.zeros(kind.size + n + 3 * G.shape[0]), np.empty(m), np.empty(m), np.empty(m)


def _sampled(n_out, n, m, kind):
    """q'', element forces, base x0, v0, a0 at *n_out* samples (allocated for a kernel to fill)."""
    return np.empty((n_out, n)), np.empty((n_out, kind.size)), *(np.empty((n_out, m)) for _ in range(3))


def rk4(y0, t0, h, n_steps, every, n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick, law, table):
    """Fixed-step RK4 every *every* steps (the first sample is t0): (times, states, q'', element forces, base
    x0, v0, a0) at the samples (see :func:`_rk4_kernel`; the arrays are allocated here, not in compiled code:
    each numpy constructor there is one more overload to compile on first use)."""
    n_out = n_steps // every + 1
    m = ca.shape[1]
    ts, ys = np.empty(n_out), np.empty((n_out, y0.size))
    sampled = _sampled(n_out, n, m, kind)
    _rk4_kernel(np.array(y0, dtype=float), t0, h, n_steps, every, n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1,
                p2, custom, pc, w, ca, v_stick, law, table, ts, ys, *sampled, np.empty((4, y0.size)), np.empty(y0.size),
                *_work(n, m, kind, G))
    return (ts, ys, *sampled)


#: Dormand-Prince continuous extension (4th order): y(t + x h) = y + h sum_i K_i sum_j P[i, j] x^(j+1)
_DP_P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])


#: Dormand-Prince 5(4): the stages' coefficients (row s: stage s from stages 0..s-1; row 6, the 5th-order
#: solution, is the last stage's input: first same as last), their times, and the error weights
_DP_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
])
_DP_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_DP_E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])


@njit(nogil=True, error_model="numpy", _nrt=False)   # allocates nothing (see _rhs): the caller does
def _dopri_kernel(y, t_out, h0, rtol, atol, max_steps, n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca,
                  v_stick, law, table, ys, k, tmp, ynew, forces, x0, v0, a0):
    # pragma: no cover - compiled
    """Dormand-Prince 5(4) with error control from the state *y* (overwritten); outputs by its 4th-order dense
    output into *ys*.

    Steps are not cut at the output times (as scipy's RK45 does): the
    continuous extension gives the states in between.  The stages *k* (7 rows as long as y), *tmp*, *ynew*,
    *forces*, *x0*, *v0*, *a0* are the caller's scratch space.  Returns (steps, status).

    The stages are one loop with one call of the right-hand side, which is inlined (see :func:`_rk4_kernel`).
    """
    A, c, E, P = _DP_A, _DP_C, _DP_E, _DP_P
    size = y.size
    for i in range(size):            # element loops, not row assignment: no shape-checked copy to compile
        ys[0, i] = y[i]
    t = t_out[0]
    t_end = t_out[-1]
    h = h0
    steps = 0
    rejected = False
    o = 1
    first = 0                        # the first stage to evaluate: 0 (at y itself) only in the first step, then
                                     # the last stage of the step before (first same as last)
    while o < t_out.size:
        if steps >= max_steps:
            return steps, 1
        hh = min(h, t_end - t)
        if hh <= 0:
            break
        for st in range(first, 7):
            z = ynew if st == 6 else tmp
            for i in range(size):
                acc = 0.0
                for j in range(st):
                    acc += A[st, j] * k[j, i]
                z[i] = y[i] + hh * acc
            _rhs(t + c[st] * hh, z, k[st], n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick, law,
                 forces, x0, v0, a0, table)
        first = 1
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
            return steps, 2
        if err <= 1.0:
            t_new = t + hh
            # dense output at every output time within (t, t_new]
            while o < t_out.size and t_out[o] <= t_new + 1e-12 * max(1.0, abs(t_new)):
                x = (t_out[o] - t) / hh
                for i in range(size):
                    acc = 0.0
                    xp = x
                    for j in range(4):
                        q = (k[0, i] * P[0, j] + k[2, i] * P[2, j] + k[3, i] * P[3, j] + k[4, i] * P[4, j]
                             + k[5, i] * P[5, j] + k[6, i] * P[6, j])          # (row 1 of P is zero)
                        acc += q * xp
                        xp *= x
                    ys[o, i] = y[i] + hh * acc
                o += 1
            t = t_new
            for i in range(size):
                y[i] = ynew[i]
                k[0, i] = k[6, i]
            fac = min(10.0, 0.9 * err ** -0.2) if err > 0 else 10.0
            if rejected:                 # no growth right after a rejection (as scipy does)
                fac = min(fac, 1.0)
            rejected = False
            if hh >= h * 0.999:
                h = hh * fac
            else:
                h = max(h, hh * fac)
        else:
            h = hh * max(0.2, 0.9 * err ** -0.2)
            rejected = True
    return steps, 0


def dopri(y0, t_out, h0, rtol, atol, max_steps, n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick,
          law, table):
    """Dormand-Prince 5(4) with error control; outputs by its 4th-order dense output: (states, steps,
    status), status 0 (done), 1 (more than *max_steps* steps) or 2 (NaN); see :func:`_dopri_kernel`."""
    size = y0.size
    ys = np.empty((t_out.size, size))
    steps, status = _dopri_kernel(np.array(y0, dtype=float), t_out, h0, rtol, atol, max_steps, n, Minv, C, K, Cf,
                                  Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick, law, table, ys,
                                  np.empty((7, size)), np.empty(size), np.empty(size),
                                  *_work(n, ca.shape[1], kind, G))
    return ys, steps, status


@njit(nogil=True, error_model="numpy", _nrt=False)   # allocates nothing (see _rhs): the caller does
def _accelerations_kernel(ts, ys, n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick, law, table,
                          qdd, fe, X0, V0, A0, y, out, forces, x0, v0, a0):  # pragma: no cover - compiled
    """q'', element forces, base x0, v0, a0 at the sampled states into the caller's arrays (*y*, *out*,
    *forces*, *x0*, *v0*, *a0* scratch space)."""
    for s in range(ts.size):
        for i in range(y.size):      # a copy, not the row view ys[s]
            y[i] = ys[s, i]
        _rhs(ts[s], y, out, n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick, law, forces,
             x0, v0, a0, table)
        for i in range(n):
            qdd[s, i] = out[n + i]
        _record(s, forces, x0, v0, a0, fe, X0, V0, A0)


def accelerations(ts, ys, n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick, law, table):
    """(q'', element forces, base x0, v0, a0) at the sampled states."""
    m = ca.shape[1]
    sampled = _sampled(ts.size, n, m, kind)
    _accelerations_kernel(ts, ys, n, Minv, C, K, Cf, Kf, G, G0, link, kind, p1, p2, custom, pc, w, ca, v_stick, law, table,
                          *sampled, np.empty(ys.shape[1]), np.empty(2 * n), *_work(n, m, kind, G))
    return sampled
