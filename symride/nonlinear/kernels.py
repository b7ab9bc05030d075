"""Compiled (numba) integrators for the nonlinear models, and the compilation of their right-hand sides.

The right-hand side is each model's own (:mod:`symride.nonlinear.rhsgen`):
generated from the numeric model's arrays and its link tables (the geometry
rows G, G0 of every link with nonlinear laws and each law's kind and
coefficients), so it is the same model the linear and linearized paths use:

    M q'' = -C q' - K q + Cf q0' + Kf q0 - sum_i g_i^T f_i(d_i, d_i')

with only its non-zero terms, M^-1 folded into the constants and the laws
inlined.  :func:`model_rhs` compiles it (once per model structure and user:
its module and code go to the per-user cache).  The integrators (:func:`rk4`,
:func:`dopri`, :func:`accelerations`) take it as a first-class function of the
signature :data:`RHS_SIG`, so they are compiled once for every model (and
shipped compiled with the wheel), and a new model compiles only its small
right-hand side.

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
through its compiled force ``f(d, v, p)`` (:mod:`symride.laws.physics`), a
function the generated right-hand side calls by name.

Semi-active dampers call a control law, a jitted function
``law(v_abs, v_rel, d) -> fraction`` giving the damper coefficient as a
fraction of ``c_on`` (see :mod:`symride.nonlinear.control`); the skyhook law
may return a negative code (-1) meaning "skyhook force ``c_on |v_abs| v_abs``".

Integrators: classical fixed-step RK4, and Dormand-Prince 5(4) with error
control that steps exactly onto the output times.

What a kernel costs to compile on first use (before numba's disk cache has
it) shapes the code: the integrators take every array from their Python
callers, so no numpy constructor is compiled and no reference counting is
generated (``_nrt=False``), and each is compiled for one signature only
(:func:`_compiled`).  The right-hand side used to be inlined into each
integrator: every model structure then compiled three integrators, 3-10 s,
where now it compiles one function of a few lines, 0.2-0.5 s.
"""

from __future__ import annotations

import hashlib
import math
import sys
from types import ModuleType as types_module

import numba
import numpy as np
from numba import types
from numba.core import cgutils
from numba.core.types.function_type import WrapperAddressProtocol
from numba.extending import intrinsic, overload

from .. import _jit
from .._io import write_text_atomic
from .._jit import njit
from ..laws.physics import KIND_COMPILED, KIND_COULOMB, KIND_ORIFICE, KIND_SEMI, KIND_STOP

#: the law codes the right-hand side knows (the law table's LawPhysics.kernel_code)
KERNEL_CODES = (KIND_COULOMB, KIND_ORIFICE, KIND_STOP, KIND_SEMI, KIND_COMPILED)

__all__ = ["KIND_COULOMB", "KIND_ORIFICE", "KIND_STOP", "KIND_SEMI", "KIND_COMPILED", "RHS_SIG", "model_rhs", "rk4",
           "dopri", "accelerations", "base_data", "base_from_sum", "base_from_table", "base_table", "scratch_size",
           "tile_periodic"]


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


#: the generated right-hand side's signature (see :mod:`symride.nonlinear.rhsgen`):
#: ``rhs(t, y, out, c, b, s)``, every array a pointer to its first float: the state, its derivative (written),
#: the coefficients, the base motion (:func:`base_data`) and the scratch (the law forces and the base motion at
#: t, written; :func:`scratch_size`).  The integrators take it as a first-class function (numba's
#: FunctionType), so they are compiled once for every model, and the pointers keep the call cheap (arrays
#: passed by value are seven words or more each: three times the cost of the call)
_P = types.CPointer(types.float64)
RHS_SIG = types.void(types.float64, _P, _P, _P, _P, _P)
RHS_TYPE = types.FunctionType(RHS_SIG)
_f8, _i8 = types.float64, types.int64
_A1, _A2 = types.float64[::1], types.float64[:, ::1]


@intrinsic
def ptr(typingctx, arr):  # pragma: no cover - compiled
    """A pointer to the first element of a C-contiguous float64 array."""
    def codegen(context, builder, signature, args):
        return context.make_array(signature.args[0])(context, builder, args[0]).data
    return _P(arr), codegen


@intrinsic
def row(typingctx, arr, i):  # pragma: no cover - compiled
    """A pointer to row *i* of a C-contiguous 2-D float64 array."""
    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        stride = builder.extract_value(ary.strides, 0)
        base = builder.ptrtoint(ary.data, cgutils.intp_t)
        return builder.inttoptr(builder.add(base, builder.mul(args[1], stride)), ary.data.type)
    return _P(arr, i), codegen


@intrinsic
def offset(typingctx, p, k):  # pragma: no cover - compiled
    """The pointer *p* advanced by *k* floats."""
    def codegen(context, builder, signature, args):
        return builder.gep(args[0], [args[1]])
    return _P(p, k), codegen


@njit(nogil=True, error_model="numpy", _nrt=False, inline="always")
def base_from_table(t, b, s, o, m):  # pragma: no cover - compiled
    """Base x0, v0, a0 of the *m* inputs at t into ``s[o:o + 3m]`` from the table *b*
    (:meth:`symride.nonlinear.simulate.Simulator.base_table`, flat): quintic Hermite with the exact
    derivatives, the basis computed once for the three, and no division (the table holds 1 / dt)."""
    dt = b[1]
    n = int(b[3])
    u = (t - b[0]) * b[2]
    i = int(u)
    if i < 0:
        i = 0
    if i > n - 3:
        i = n - 3
    x = u - i
    x2 = x * x
    x3 = x2 * x
    r1 = 1.0 - x
    r2 = r1 * r1
    h5 = x3 * (10.0 + x * (-15.0 + 6.0 * x))      # the quintic Hermite basis, factored
    h0 = 1.0 - h5
    h1 = x * r2 * r1 * (1.0 + 3.0 * x) * dt
    h2 = 0.5 * x2 * r2 * r1 * dt * dt
    h3 = 0.5 * x3 * r2 * dt * dt
    h4 = -x3 * r1 * (4.0 - 3.0 * x) * dt
    for j in range(m):
        f = ((1 + j) * n + i) * 5
        g = f + 5
        s[o + j] = h0 * b[f] + h1 * b[f + 1] + h2 * b[f + 2] + h3 * b[g + 2] + h4 * b[g + 1] + h5 * b[g]
        s[o + m + j] = h0 * b[f + 1] + h1 * b[f + 2] + h2 * b[f + 3] + h3 * b[g + 3] + h4 * b[g + 2] + h5 * b[g + 1]
        s[o + 2 * m + j] = (h0 * b[f + 2] + h1 * b[f + 3] + h2 * b[f + 4] + h3 * b[g + 4] + h4 * b[g + 3]
                            + h5 * b[g + 2])


@njit(nogil=True, error_model="numpy", _nrt=False, inline="always")
def base_from_sum(t, b, s, o, m):  # pragma: no cover - compiled
    """Base x0, v0, a0 of the *m* inputs at t into ``s[o:o + 3m]``, the exact sum of the harmonics *b*
    (:func:`base_data`: their number K, the rad/s, then each (harmonic, input)'s complex acceleration
    amplitude as two floats): ``a_j = Re sum_k ca[k, j] exp(i w_k t)``."""
    K = int(b[0])
    for j in range(m):
        s[o + j] = 0.0
        s[o + m + j] = 0.0
        s[o + 2 * m + j] = 0.0
    for k in range(K):
        wk = b[1 + k]
        c = math.cos(wk * t)
        sn = math.sin(wk * t)
        for j in range(m):
            re = b[1 + K + 2 * (k * m + j)]
            im = b[2 + K + 2 * (k * m + j)]
            acc = re * c - im * sn                # Re(ca e^{iwt})
            s[o + 2 * m + j] += acc
            s[o + m + j] += (re * sn + im * c) / wk   # Re(ca e^{iwt} / (i w))
            s[o + j] -= acc / (wk * wk)             # Re(ca e^{iwt} / (i w)^2)


def base_data(w, ca, table) -> np.ndarray:
    """The base motion as the right-hand side reads it: the table flat (its header row holds t0, dt, 1/dt and
    its number of rows), or the harmonics ``[K, w_1..w_K, Re ca[0, 0], Im ca[0, 0], ...]``."""
    if table is not None:
        return np.ascontiguousarray(table, dtype=float).reshape(-1)
    w = np.asarray(w, dtype=float).reshape(-1)
    ca = np.ascontiguousarray(ca, dtype=complex)
    return np.concatenate([[float(w.size)], w, ca.view(float).reshape(-1)])


def scratch_size(n_laws: int, m: int) -> int:
    """The scratch the right-hand side writes: one force per law (at least one slot), then x0, v0, a0."""
    return max(n_laws, 1) + 3 * m


def model_rhs(source, names: dict | None = None, key: str | None = None):
    """The generated source (:class:`symride.nonlinear.rhsgen.RhsSource`) compiled for :data:`RHS_SIG`.

    *names* are the functions the source calls by name (``law_<slot>``, ``control``).  With *key* (a string
    naming what *names* are: their sources' hashes) the module is written into the per-user cache
    (:func:`symride._jit.cache_dir`, never the package), ``rhs_<hash>.py``, and its compiled code cached
    beside it, so another process loads it instead of compiling; the hash covers the source, *key* and the
    kernel modules the source calls (:func:`symride._jit.kernel_source_stamp`).  Without *key* (a user's
    control law, a law with no source to name it) it is compiled in this process only.  One compiled
    function per hash and process.

    No reference counting in it (numba's ``_nrt=False``, the flag numba's own string helpers use): it
    allocates nothing and only reads and writes arrays its caller owns (with the runtime on, numba increfs
    the arrays on entry and decrefs them after their last use: 22 atomic operations an evaluation of the
    former table-driven right-hand side, 96 of its 174 ns).
    """
    names = dict(names or {})
    digest = hashlib.sha256(
        "\0".join([source.source, key or "", _jit.kernel_source_stamp()]).encode()
    ).hexdigest()[:32]
    memo = (digest, None if key is not None else tuple((k, id(v)) for k, v in sorted(names.items())))
    fn = _RHS_FUNCTIONS.get(memo)
    if fn is not None:
        return fn
    options = dict(nogil=True, error_model="numpy", _nrt=False)
    module = _rhs_module(source.source, digest, names) if key is not None else None
    if module is None:
        namespace = dict(names)
        exec(compile(source.source, f"<symride rhs {digest}>", "exec"), namespace)  # noqa: S102 - our own source
        fn = numba.njit(**options)(namespace["rhs"])
    else:
        fn = njit(**options)(module.rhs)
    fn.compile(RHS_SIG)
    rhs = CompiledRhs(fn)
    _RHS_FUNCTIONS[memo] = rhs
    return rhs


class CompiledRhs(WrapperAddressProtocol):
    """A compiled right-hand side as the integrators take it: a first-class function of :data:`RHS_SIG` whose
    address is found once (numba's wrapper-address protocol), not on every call of an integrator (a numba
    function passed as such is looked up again each time: 0.3-0.4 ms a call)."""

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        cres = dispatcher.get_compile_result(RHS_SIG)
        self._address = cres.library.get_pointer_to_function(cres.fndesc.llvm_cfunc_wrapper_name)

    def __wrapper_address__(self) -> int:
        return self._address

    def signature(self):
        return RHS_SIG


#: (hash, names) -> compiled right-hand side, in this process
_RHS_FUNCTIONS: dict = {}


def _rhs_module(text: str, digest: str, names: dict):
    """The source as a module file in the per-user cache (written once, atomically), imported with *names* in
    its namespace; None when the cache folder cannot be written."""
    folder = _jit.cache_dir() / "rhs"
    path = folder / f"rhs_{digest}.py"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            write_text_atomic(path, text)
    except OSError:
        return None
    name = f"symride_rhs_{digest}"
    if name in sys.modules:
        return sys.modules[name]
    module = types_module(name)
    module.__file__ = str(path)
    module.__dict__.update(names)
    sys.modules[name] = module  # numba's cached code names its module: it must be importable by that name
    try:  # compiled from the text written, under the file's name (numba's cache locates the file): no .pyc
        exec(compile(text, str(path), "exec"), module.__dict__)  # noqa: S102 - our own source
    except BaseException:
        del sys.modules[name]
        raise
    return module


@njit(nogil=True, error_model="numpy", _nrt=False, inline="always")
def _record(o, scratch, fo, bx, bv, ba):  # pragma: no cover - compiled
    """Store the law forces and base motion of the last right-hand-side evaluation (in *scratch*) in row o."""
    L = scratch.size - 3 * bx.shape[1]
    m = bx.shape[1]
    for e in range(fo.shape[1]):
        fo[o, e] = scratch[e]
    for j in range(m):
        bx[o, j] = scratch[L + j]
        bv[o, j] = scratch[L + m + j]
        ba[o, j] = scratch[L + 2 * m + j]


@njit(nogil=True, error_model="numpy", _nrt=False)   # allocates nothing: the caller does
def _rk4_kernel(y, t0, h, n_steps, every, n, rhs, coef, base, scratch, ts, ys, qdd, fe, X0, V0, A0, k, tmp):
    # pragma: no cover - compiled
    """Fixed-step RK4 from the state *y* (overwritten) every *every* steps (the first sample is t0), into the
    caller's arrays: times *ts*, states *ys*, q'' *qdd*, element forces *fe*, base *X0*, *V0*, *A0* at the
    samples; the stages *k* (4 rows as long as y), *tmp* and *scratch* (:func:`scratch_size`) are scratch
    space.

    The samples' accelerations, forces and base motion are the first stage of the step that starts there
    (and one more evaluation at the end), so no second pass over the samples is needed: they equal what
    :func:`accelerations` computes from the sampled states, bit for bit.
    """
    ts[0] = t0
    for i in range(y.size):          # element loops, not row assignment: no shape-checked copy to compile
        ys[0, i] = y[i]
    t = t0
    out = 1
    s = 1                            # the step being taken (n_steps + 1: the last sample's evaluation)
    st = 0                           # its stage
    pc, pb, ps = ptr(coef), ptr(base), ptr(scratch)
    while True:
        if st == 0:
            src = ptr(y)
            tt = t
        else:
            c = h if st == 3 else 0.5 * h
            for i in range(y.size):
                tmp[i] = y[i] + c * k[st - 1, i]
            src = ptr(tmp)
            tt = t + c
        rhs(tt, src, row(k, st), pc, pb, ps)
        if st == 0 and (s - 1) % every == 0:     # y is sample (s - 1) // every: record its first stage
            o = (s - 1) // every
            for i in range(n):
                qdd[o, i] = k[0, n + i]
            _record(o, scratch, fe, X0, V0, A0)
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


def _sampled(n_out, n, m, n_laws):
    """q'', element forces, base x0, v0, a0 at *n_out* samples (allocated for a kernel to fill)."""
    return np.empty((n_out, n)), np.empty((n_out, n_laws)), *(np.empty((n_out, m)) for _ in range(3))


def _compiled(kernel, sig):
    """*kernel* compiled (or loaded from a cache) for *sig* alone, on first use (numba's ``signatures``
    property costs 0.2 ms: a set says it)."""
    if kernel not in _READY:
        kernel.compile(sig)
        kernel.disable_compile()
        _READY.add(kernel)
    return kernel


#: the kernels compiled for their signature in this process
_READY: set = set()


_RK4_SIG = types.void(_A1, _f8, _f8, _i8, _i8, _i8, RHS_TYPE, _A1, _A1, _A1, _A1, _A2, _A2, _A2, _A2, _A2, _A2, _A2,
                      _A1)


def rk4(y0, t0, h, n_steps, every, n, n_laws, rhs, coef, w, ca, table):
    """Fixed-step RK4 every *every* steps (the first sample is t0): (times, states, q'', element forces, base
    x0, v0, a0) at the samples (see :func:`_rk4_kernel`; the arrays are allocated here, not in compiled code:
    each numpy constructor there is one more overload to compile on first use)."""
    n_out = n_steps // every + 1
    m = ca.shape[1]
    ts, ys = np.empty(n_out), np.empty((n_out, y0.size))
    sampled = _sampled(n_out, n, m, n_laws)
    _compiled(_rk4_kernel, _RK4_SIG)(
        np.array(y0, dtype=float), float(t0), float(h), int(n_steps), int(every), int(n), rhs,
        np.ascontiguousarray(coef, dtype=float), base_data(w, ca, table), np.zeros(scratch_size(n_laws, m)), ts, ys,
        *sampled, np.empty((4, y0.size)), np.empty(y0.size))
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


@njit(nogil=True, error_model="numpy", _nrt=False)   # allocates nothing: the caller does
def _dopri_kernel(y, t_out, h0, rtol, atol, max_steps, rhs, coef, base, scratch, ys, k, tmp, ynew, dense):
    # pragma: no cover - compiled
    """Dormand-Prince 5(4) with error control from the state *y* (overwritten); outputs by its 4th-order dense
    output into *ys*.

    Steps are not cut at the output times (as scipy's RK45 does): the
    continuous extension gives the states in between.  The stages *k* (7 rows as long as y), *tmp*, *ynew*,
    *dense* (4 rows) and *scratch* (:func:`scratch_size`) are the caller's scratch space.  Returns (steps,
    status).
    """
    A, cs, E, P = _DP_A, _DP_C, _DP_E, _DP_P
    pc, pb, ps = ptr(coef), ptr(base), ptr(scratch)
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
            rhs(t + cs[st] * hh, ptr(z), row(k, st), pc, pb, ps)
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


_DOPRI_SIG = types.UniTuple(_i8, 2)(_A1, _A1, _f8, _f8, _f8, _i8, RHS_TYPE, _A1, _A1, _A1, _A2, _A2, _A1, _A1, _A2)


def dopri(y0, t_out, h0, rtol, atol, max_steps, n, n_laws, rhs, coef, w, ca, table):
    """Dormand-Prince 5(4) with error control; outputs by its 4th-order dense output: (states, steps,
    status), status 0 (done), 1 (more than *max_steps* steps) or 2 (NaN); see :func:`_dopri_kernel`."""
    size = y0.size
    t_out = np.ascontiguousarray(t_out, dtype=float)
    ys = np.empty((t_out.size, size))
    steps, status = _compiled(_dopri_kernel, _DOPRI_SIG)(
        np.array(y0, dtype=float), t_out, float(h0), float(rtol), float(atol), int(max_steps), rhs,
        np.ascontiguousarray(coef, dtype=float), base_data(w, ca, table), np.zeros(scratch_size(n_laws, ca.shape[1])),
        ys, np.empty((7, size)), np.empty(size), np.empty(size), np.empty((4, size)))
    return ys, steps, status


@njit(nogil=True, error_model="numpy", _nrt=False)   # allocates nothing: the caller does
def _accelerations_kernel(ts, ys, n, rhs, coef, base, scratch, qdd, fe, X0, V0, A0, y, out):
    # pragma: no cover - compiled
    """q'', element forces, base x0, v0, a0 at the sampled states into the caller's arrays (*y*, *out*,
    *scratch* scratch space)."""
    pc, pb, ps = ptr(coef), ptr(base), ptr(scratch)
    for s in range(ts.size):
        for i in range(y.size):      # a copy, not the row view ys[s]
            y[i] = ys[s, i]
        rhs(ts[s], ptr(y), ptr(out), pc, pb, ps)
        for i in range(n):
            qdd[s, i] = out[n + i]
        _record(s, scratch, fe, X0, V0, A0)


_ACCELERATIONS_SIG = types.void(_A1, _A2, _i8, RHS_TYPE, _A1, _A1, _A1, _A2, _A2, _A2, _A2, _A2, _A1, _A1)


def accelerations(ts, ys, n, n_laws, rhs, coef, w, ca, table):
    """(q'', element forces, base x0, v0, a0) at the sampled states."""
    m = ca.shape[1]
    sampled = _sampled(ts.size, n, m, n_laws)
    _compiled(_accelerations_kernel, _ACCELERATIONS_SIG)(
        np.ascontiguousarray(ts, dtype=float), np.ascontiguousarray(ys, dtype=float), int(n), rhs,
        np.ascontiguousarray(coef, dtype=float), base_data(w, ca, table), np.zeros(scratch_size(n_laws, m)),
        *sampled, np.empty(ys.shape[1]), np.empty(2 * n))
    return sampled
