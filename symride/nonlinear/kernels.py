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


@njit(nogil=True, error_model="numpy", inline="always")   # typed inside the right-hand side: no library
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
    if isinstance(custom, KeyedType):
        # a constant of the compiled code, not an argument: the kernel is cached on disk for this set of laws
        dispatch = _KEYED[custom.code_key]

        def constant(custom, slot, d, v, p):
            return dispatch(slot, d, v, p)
        return constant

    def call(custom, slot, d, v, p):
        return custom(slot, d, v, p)
    return call


class Keyed:
    """A jitted function the kernels receive as an argument and compile in as a constant: *key* names its code
    (a hash of its source), and the kernels compiled for it (once, cached on disk per user, or shipped) call
    *fn* directly, inlined."""

    def __init__(self, key: str, fn):
        self.key, self.fn = key, fn
        _KEYED[key] = fn


class LawSet(Keyed):
    """A model's compiled laws as the kernels receive them (see :func:`compiled_laws`)."""


class ModelRhs(Keyed):
    """A model's generated right-hand side (:mod:`symride.nonlinear.rhsgen`) as the kernels receive it."""


#: Keyed key -> its function (read when a kernel is compiled for it)
_KEYED: dict = {}


class KeyedType(types.Opaque):
    """numba's type of a :class:`Keyed`: one per key, so a kernel compiled for it is its own cache entry."""

    def __init__(self, key: str):
        self.code_key = key
        super().__init__(name=f"Keyed({key})")


@typeof_impl.register(LawSet)
@typeof_impl.register(ModelRhs)
def _typeof_keyed(value, context):
    return KeyedType(value.key)


register_model(KeyedType)(models.OpaqueModel)


@unbox(KeyedType)
def _unbox_keyed(typ, obj, c):  # pragma: no cover - compiled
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
    return LawSet("laws-" + hashlib.sha256("\0".join(keys).encode()).hexdigest()[:32], fn)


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


@njit(nogil=True, error_model="numpy", _nrt=False)
def tile_periodic(period, f0, t0, dt, table):  # pragma: no cover - compiled
    """``table[1 + j, i, p] = Re(period[i % N, p m + j] exp(2 pi i f0 (t0 + i dt)))``: one period of N samples
    of each input's five derivatives (columns ``p m + j``) tiled over the table's rows and multiplied by the
    carrier, in one pass (the carrier by a phasor recurrence, re-synchronised with exact cos/sin every 256
    rows)."""
    N = period.shape[0]
    m = table.shape[0] - 1
    n = table.shape[1]
    sr = math.cos(2 * math.pi * f0 * dt)
    si = math.sin(2 * math.pi * f0 * dt)
    cr = 1.0
    ci = 0.0
    for i in range(n):
        if i % 256 == 0:
            ph = 2 * math.pi * f0 * (t0 + i * dt)
            cr = math.cos(ph)
            ci = math.sin(ph)
        r = i % N
        for p in range(5):
            for j in range(m):
                z = period[r, p * m + j]
                table[1 + j, i, p] = z.real * cr - z.imag * ci
        tr = cr * sr - ci * si
        ci = cr * si + ci * sr
        cr = tr


@njit(nogil=True, error_model="numpy", inline="always")
def _base_table(t, table, x0, v0, a0):  # pragma: no cover - compiled
    """Base motion at t from the table (quintic Hermite with the exact derivatives; the basis is computed once
    for the three)."""
    dt = table[0, 0, 1]
    u = (t - table[0, 0, 0]) * table[0, 0, 2]     # (t - t0) / dt, by the stored 1 / dt: no division
    i = int(u)
    if i < 0:
        i = 0
    if i > table.shape[1] - 3:
        i = table.shape[1] - 3
    s = u - i
    s2 = s * s
    s3 = s2 * s
    r1 = 1.0 - s
    r2 = r1 * r1
    h5 = s3 * (10.0 + s * (-15.0 + 6.0 * s))      # the quintic Hermite basis, factored
    h0 = 1.0 - h5
    h1 = s * r2 * r1 * (1.0 + 3.0 * s) * dt
    h2 = 0.5 * s2 * r2 * r1 * dt * dt
    h3 = 0.5 * s3 * r2 * dt * dt
    h4 = -s3 * r1 * (4.0 - 3.0 * s) * dt
    for j in range(x0.size):
        r = 1 + j
        f0, f1, f2, f3, f4 = table[r, i, 0], table[r, i, 1], table[r, i, 2], table[r, i, 3], table[r, i, 4]
        g0, g1, g2, g3, g4 = (table[r, i + 1, 0], table[r, i + 1, 1], table[r, i + 1, 2], table[r, i + 1, 3],
                              table[r, i + 1, 4])
        x0[j] = h0 * f0 + h1 * f1 + h2 * f2 + h3 * g2 + h4 * g1 + h5 * g0
        v0[j] = h0 * f1 + h1 * f2 + h2 * f3 + h3 * g3 + h4 * g2 + h5 * g1
        a0[j] = h0 * f2 + h1 * f3 + h2 * f4 + h3 * g4 + h4 * g3 + h5 * g2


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


def call_rhs(gen, t, y, out, coef, custom, pc, w, ca, v_stick, law, forces, x0, v0, a0, table):
    """The model's right-hand side *gen* (a :class:`ModelRhs`) at (t, y) into *out*, its law forces into
    *forces*, the base motion into x0, v0, a0 (see :mod:`symride.nonlinear.rhsgen` for the arguments)."""
    raise NotImplementedError  # pragma: no cover - replaced inside compiled code


@overload(call_rhs, inline="always")
def _call_rhs_impl(gen, t, y, out, coef, custom, pc, w, ca, v_stick, law, forces, x0, v0, a0, table):
    # pragma: no cover - compiled
    if not isinstance(gen, KeyedType):
        return None
    fn = _KEYED[gen.code_key]   # a constant of the kernel: compiled in, inlined

    def impl(gen, t, y, out, coef, custom, pc, w, ca, v_stick, law, forces, x0, v0, a0, table):
        fn(t, y, out, coef, custom, pc, w, ca, v_stick, law, forces, x0, v0, a0, table)
    return impl


def model_rhs(source) -> ModelRhs:
    """The generated source (:class:`symride.nonlinear.rhsgen.RhsSource`) as a function the kernels take.

    The source is compiled with no reference counting (numba's ``_nrt=False``, the flag numba's own string
    helpers use): it allocates nothing and only reads and writes arrays its caller owns (with the runtime on,
    numba increfs the arrays on entry and decrefs them after their last use: 22 atomic operations an evaluation
    of the former table-driven right-hand side, 96 of its 174 ns).  It is inlined into each integrator (typed
    and optimized there); nothing of it is compiled when the integrator comes from a cache.
    """
    fn = _RHS_FUNCTIONS.get(source.key)
    if fn is None:
        namespace = {"base_at": base_at, "apply_law": apply_law, "compiled_force": compiled_force}
        exec(compile(source.source, f"<symride rhs {source.key}>", "exec"), namespace)  # noqa: S102 - our own source
        fn = numba.njit(nogil=True, error_model="numpy", _nrt=False, inline="always")(namespace["rhs"])
        _RHS_FUNCTIONS[source.key] = fn
    return ModelRhs(source.key, fn)


#: source key -> its jitted function (one per model structure in a process)
_RHS_FUNCTIONS: dict = {}


@njit(nogil=True, error_model="numpy", _nrt=False, inline="always")
def _record(o, forces, x0, v0, a0, fo, bx, bv, ba):  # pragma: no cover - compiled
    """Store the law forces and base motion of the last right-hand-side evaluation in row o."""
    for e in range(fo.shape[1]):
        fo[o, e] = forces[e]
    for j in range(bx.shape[1]):
        bx[o, j] = x0[j]
        bv[o, j] = v0[j]
        ba[o, j] = a0[j]


@njit(nogil=True, error_model="numpy", _nrt=False)   # allocates nothing (see model_rhs): the caller does
def _rk4_kernel(y, t0, h, n_steps, every, n, gen, coef, custom, pc, w, ca, v_stick, law,
                table, ts, ys, qdd, fe, X0, V0, A0, k, tmp, forces, x0, v0, a0):
    # pragma: no cover - compiled
    """Fixed-step RK4 from the state *y* (overwritten) every *every* steps (the first sample is t0), into the
    caller's arrays: times *ts*, states *ys*, q'' *qdd*, element forces *fe*, base *X0*, *V0*, *A0* at the
    samples; the stages *k* (4 rows as long as y), *tmp*, *forces* (one per law), *x0*, *v0*,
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
        call_rhs(gen, tt, src, k[st], coef, custom, pc, w, ca, v_stick, law, forces, x0, v0, a0, table)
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


def _work(m, n_laws):
    """The right-hand side's scratch space: the law forces (one per law, at least one) and the base motion
    x0, v0, a0 of the *m* inputs."""
    return np.zeros(max(n_laws, 1)), np.empty(m), np.empty(m), np.empty(m)


def _sampled(n_out, n, m, n_laws):
    """q'', element forces, base x0, v0, a0 at *n_out* samples (allocated for a kernel to fill)."""
    return np.empty((n_out, n)), np.empty((n_out, n_laws)), *(np.empty((n_out, m)) for _ in range(3))


def rk4(y0, t0, h, n_steps, every, n, n_laws, gen, coef, custom, pc, w, ca, v_stick, law, table):
    """Fixed-step RK4 every *every* steps (the first sample is t0): (times, states, q'', element forces, base
    x0, v0, a0) at the samples (see :func:`_rk4_kernel`; the arrays are allocated here, not in compiled code:
    each numpy constructor there is one more overload to compile on first use)."""
    n_out = n_steps // every + 1
    m = ca.shape[1]
    ts, ys = np.empty(n_out), np.empty((n_out, y0.size))
    sampled = _sampled(n_out, n, m, n_laws)
    _rk4_kernel(np.array(y0, dtype=float), t0, h, n_steps, every, n, gen, coef, custom, pc, w, ca, v_stick, law, table,
                ts, ys, *sampled, np.empty((4, y0.size)), np.empty(y0.size), *_work(m, n_laws))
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


@njit(nogil=True, error_model="numpy", _nrt=False)   # allocates nothing (see model_rhs): the caller does
def _dopri_kernel(y, t_out, h0, rtol, atol, max_steps, n, gen, coef, custom, pc, w, ca, v_stick, law, table, ys, k, tmp, ynew, dense, forces, x0, v0, a0):
    # pragma: no cover - compiled
    """Dormand-Prince 5(4) with error control from the state *y* (overwritten); outputs by its 4th-order dense
    output into *ys*.

    Steps are not cut at the output times (as scipy's RK45 does): the
    continuous extension gives the states in between.  The stages *k* (7 rows as long as y), *tmp*, *ynew*,
    *dense* (4 rows), *forces*, *x0*, *v0*, *a0* are the caller's scratch space.  Returns (steps, status).

    The stages are one loop with one call of the right-hand side, which is inlined (see :func:`_rk4_kernel`).
    """
    A, cs, E, P = _DP_A, _DP_C, _DP_E, _DP_P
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
            call_rhs(gen, t + cs[st] * hh, z, k[st], coef, custom, pc, w, ca, v_stick, law, forces, x0, v0, a0, table)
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
            if o < t_out.size and t_out[o] <= t_new + 1e-12 * max(1.0, abs(t_new)):
                # the interpolant's coefficients once for the step (row 1 of P is zero), then each output time
                for i in range(size):
                    for j in range(4):
                        dense[j, i] = hh * (k[0, i] * P[0, j] + k[2, i] * P[2, j] + k[3, i] * P[3, j]
                                            + k[4, i] * P[4, j] + k[5, i] * P[5, j] + k[6, i] * P[6, j])
            while o < t_out.size and t_out[o] <= t_new + 1e-12 * max(1.0, abs(t_new)):
                x = (t_out[o] - t) / hh
                for i in range(size):
                    ys[o, i] = y[i] + x * (dense[0, i] + x * (dense[1, i] + x * (dense[2, i] + x * dense[3, i])))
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


def dopri(y0, t_out, h0, rtol, atol, max_steps, n, n_laws, gen, coef, custom, pc, w, ca, v_stick, law, table):
    """Dormand-Prince 5(4) with error control; outputs by its 4th-order dense output: (states, steps,
    status), status 0 (done), 1 (more than *max_steps* steps) or 2 (NaN); see :func:`_dopri_kernel`."""
    size = y0.size
    ys = np.empty((t_out.size, size))
    steps, status = _dopri_kernel(np.array(y0, dtype=float), t_out, h0, rtol, atol, max_steps, n, gen, coef, custom,
                                  pc, w, ca, v_stick, law, table, ys, np.empty((7, size)), np.empty(size),
                                  np.empty(size), np.empty((4, size)), *_work(ca.shape[1], n_laws))
    return ys, steps, status


@njit(nogil=True, error_model="numpy", _nrt=False)   # allocates nothing (see model_rhs): the caller does
def _accelerations_kernel(ts, ys, n, gen, coef, custom, pc, w, ca, v_stick, law, table,
                          qdd, fe, X0, V0, A0, y, out, forces, x0, v0, a0):  # pragma: no cover - compiled
    """q'', element forces, base x0, v0, a0 at the sampled states into the caller's arrays (*y*, *out*,
    *forces*, *x0*, *v0*, *a0* scratch space)."""
    for s in range(ts.size):
        for i in range(y.size):      # a copy, not the row view ys[s]
            y[i] = ys[s, i]
        call_rhs(gen, ts[s], y, out, coef, custom, pc, w, ca, v_stick, law, forces, x0, v0, a0, table)
        for i in range(n):
            qdd[s, i] = out[n + i]
        _record(s, forces, x0, v0, a0, fe, X0, V0, A0)


def accelerations(ts, ys, n, n_laws, gen, coef, custom, pc, w, ca, v_stick, law, table):
    """(q'', element forces, base x0, v0, a0) at the sampled states."""
    m = ca.shape[1]
    sampled = _sampled(ts.size, n, m, n_laws)
    _accelerations_kernel(ts, ys, n, gen, coef, custom, pc, w, ca, v_stick, law, table,
                          *sampled, np.empty(ys.shape[1]), np.empty(2 * n), *_work(m, n_laws))
    return sampled
