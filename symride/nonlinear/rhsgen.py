"""A model's own right-hand side: the source of a numba function with only its non-zero terms.

The time-domain equations of a numeric model are

    q'' = -M^-1 C q' - M^-1 K q + M^-1 Cf q0' + M^-1 Kf q0 - sum_e (M^-1 g_e^T) f_e(d_e, d_e')

with ``d_e = g_e q - g0_e q0`` the deflection of the link that carries law ``e``.
Its cost grows with the number of links and non-zero couplings (O(nnz)), not with n^2, and nothing is
dispatched on a law's kind when the code runs: :func:`generate` folds the constant products (``M^-1 C``,
``M^-1 K``, ``M^-1 Cf``, ``M^-1 Kf``, ``M^-1 g^T`` of every nonlinear link, and ``1 / (g M^-1 g^T)`` for the
stuck force of Coulomb friction) and writes Python with one product per non-zero entry and every law's force
inlined.  A small model's linear part is written out term by term; a large one's (more than
:data:`UNROLL_TERMS` products) is one loop over its non-zeros in compressed rows, so that the source, and the
time numba takes to compile it, stays small (straight-line code of 450 lines, an 80-mass chain, took seconds
to compile).

What the source depends on is the model's structure only: which entries are
non-zero (exact zeros of the mass matrix's coupling are kept exact, see
:func:`structural_inverse`), which are exactly +1 or -1 (written without a
product), the laws' kinds, the base motion's kind (tabulated or the exact
harmonic sum) and a built-in control law's code.  The values are read from a
coefficient vector *c* that :func:`generate` returns beside the source, so
every parameter set of a model (a sweep, an optimisation) shares one compiled
function; the source's hash is its cache key (:func:`symride.nonlinear.kernels.model_rhs`).

The source is made from integers, floats and this module's templates only (no
name or text of a model file reaches it), and compiled with numba by
:func:`symride.nonlinear.kernels.model_rhs`.  It is a module: its one function is::

    rhs(t, y, out, c, b, s)

each array a pointer to its first float (:data:`symride.nonlinear.kernels.RHS_SIG`): *y* the state
``[q, q']``, *out* its derivative (written), *c* the coefficients (then the compiled laws' numbers, a row
per law from ``PC``), *b* the base motion (:func:`symride.nonlinear.kernels.base_data`), *s* the scratch
(written: each law's force, then the base x0, v0, a0 at *t*).  A compiled law's force is the function
``law_<slot>`` and a user's control law the function ``control`` of the module's namespace (given when it is
compiled).
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence

import numpy as np

from ..laws.physics import KIND_COMPILED, KIND_COULOMB, KIND_ORIFICE, KIND_SEMI, KIND_STOP

__all__ = ["GENERATOR_VERSION", "MODE_FREE", "MODE_PLAIN", "RhsSource", "event_slots", "generate", "structural_inverse"]

#: changes whenever the templates change meaning (part of every source, so of every cache key)
GENERATOR_VERSION = 2

#: the mode that lets a law choose its branch (as the plain right-hand side does) and record the choice
MODE_FREE = 2.0
#: the mode that lets a law choose its branch at every evaluation, as the plain right-hand side does (its
#: choice written where the next mode goes, its switching function never negative)
MODE_PLAIN = 3.0


def event_slots(n_laws: int, m: int) -> int:
    """Where the event slots start in the scratch of the mode-locked right-hand side: after the law forces and
    the base motion (``max(n_laws, 1) + 3 m``); then each law's mode, its switching function and the mode it
    would switch to (three rows of *n_laws*)."""
    return max(n_laws, 1) + 3 * m


#: most Gauss-Seidel sweeps over several friction links' stuck forces
MAX_SWEEPS = 100

_ARGS = "t, y, out, c, b, s"
#: the law kinds with modes in the mode-locked right-hand side
_MODED = (KIND_COULOMB, KIND_ORIFICE, KIND_STOP)
#: most products of the linear part written out term by term (beyond: a loop over the non-zeros)
UNROLL_TERMS = 96


class RhsSource:
    """The generated source, its coefficient vector and its key (a hash of the source)."""

    def __init__(self, source: str, coefficients: np.ndarray, n: int, n_laws: int, terms: int):
        self.source = source
        self._terms = terms
        self.coefficients = np.ascontiguousarray(coefficients, dtype=float)
        self.n = n
        self.n_laws = n_laws
        self.key = hashlib.sha256(source.encode()).hexdigest()[:32]

    @property
    def terms(self) -> int:
        """Number of the coefficients the code reads but the stick band and the compiled laws' numbers: one a
        product, a measure of its cost per evaluation."""
        return self._terms


def _components(M: np.ndarray) -> list[list[int]]:
    """The coordinates coupled through the mass matrix, in groups (the connected components of its graph)."""
    n = M.shape[0]
    seen = [False] * n
    groups = []
    for s in range(n):
        if seen[s]:
            continue
        stack, group = [s], []
        seen[s] = True
        while stack:
            i = stack.pop()
            group.append(i)
            for j in np.flatnonzero(M[i]):
                if not seen[j]:
                    seen[j] = True
                    stack.append(int(j))
        groups.append(sorted(group))
    return groups


def structural_inverse(M: np.ndarray) -> np.ndarray:
    """M^-1 with the entries between uncoupled coordinates exactly zero (block by block), so products with
    it keep the sparsity of the model (a diagonal mass matrix stays diagonal, not 1e-17 noise)."""
    M = np.asarray(M, dtype=float)
    Minv = np.zeros_like(M)
    for group in _components(M):
        ix = np.ix_(group, group)
        Minv[ix] = np.linalg.inv(M[ix])
    return Minv


def _structural(Minv: np.ndarray, A: np.ndarray) -> np.ndarray:
    """``Minv @ A`` with the entries that are structurally zero (no path through the non-zeros) exactly 0."""
    P = Minv @ A
    pattern = (Minv != 0).astype(float) @ (A != 0).astype(float)
    P[pattern == 0] = 0.0
    return P


class _Writer:
    """Collects coefficients and writes sums of products as source."""

    def __init__(self):
        self.c: list[float] = []

    def coef(self, value: float) -> str:
        self.c.append(float(value))
        return f"c[{len(self.c) - 1}]"

    def sum(self, terms: Sequence[tuple[float, str]], sign: float = 1.0) -> str:
        """``sum(value * name)`` for the non-zero values: +-1 without a product."""
        parts = []
        for value, name in terms:
            v = sign * float(value)
            if v == 0.0:
                continue
            if v == 1.0:
                parts.append(f"+ {name}")
            elif v == -1.0:
                parts.append(f"- {name}")
            else:
                parts.append(f"+ {self.coef(v)} * {name}")
        if not parts:
            return "0.0"
        text = " ".join(parts)
        return text[2:] if text.startswith("+ ") else "-" + text[2:]


def generate(
    M: np.ndarray,
    C: np.ndarray,
    K: np.ndarray,
    Cf: np.ndarray,
    Kf: np.ndarray,
    G: np.ndarray,
    G0: np.ndarray,
    link: Sequence[int],
    kind: Sequence[int],
    p1: Sequence[float],
    p2: Sequence[float],
    *,
    tabulated: bool = True,
    control: int | None = 0,
    v_stick: float = 1e-4,
    pc: np.ndarray | None = None,
    unroll: int | None = None,
    events: bool = False,
) -> RhsSource:
    """The right-hand side of ``M q'' = -C q' - K q + Cf q0' + Kf q0 - sum_e g_e^T f_e`` as module source.

    Parameters
    ----------
    M, C, K : (n, n) arrays
    Cf, Kf : (n, m) arrays
        The numeric model's matrices (:class:`symride.numeric.NumericModel`).
    G, G0 : (L, n), (L, m) arrays
        The geometry rows of the links (deflection ``G q - G0 q0``).
    link : sequence of int
        The link (row of *G*) of each nonlinear law.
    kind : sequence of int
        Each law's kernel code (:mod:`symride.laws.physics`).
    p1, p2 : sequences of float
        Each law's two kernel numbers (a compiled law: its slot in ``p1``; its force is the function
        ``law_<slot>(d, v, p)`` of the module's namespace, its numbers ``p`` row ``e`` of *pc*).
    tabulated : bool
        The base motion from the table (:func:`~symride.nonlinear.kernels.base_from_table`), else the exact
        harmonic sum (:func:`~symride.nonlinear.kernels.base_from_sum`).
    control : int or None
        The semi-active dampers' control law: a built-in law's code (a constant of the source), or None for
        the function ``control`` of the module's namespace.
    v_stick : float
        The Karnopp stick band of Coulomb friction.
    pc : (laws, k) array, optional
        The compiled laws' numbers, a row per law (appended to the coefficients).
    unroll : int, optional
        Most products of the linear part written out term by term (default :data:`UNROLL_TERMS`); a larger
        linear part is a loop over its non-zeros (compressed rows, the indices constants of the module), so
        the source, and its compile time, stay small for a large model.
    events : bool
        The mode-locked right-hand side of event location (:func:`symride.nonlinear.kernels.dopri_events`):
        each Coulomb friction, stop and orifice law computes the branch of its mode, read from the scratch
        (:func:`event_slots`), rather than choosing it, so that the function is smooth within a step; it
        writes each law's switching function (positive while its mode holds) and the mode it would switch to.
        Mode :data:`MODE_FREE` means "choose as the plain right-hand side does, and record the choice" (the
        start), :data:`MODE_PLAIN` "choose at every evaluation" (a step taken as the plain integrator takes it;
        the choice is written where the next mode goes).

    Returns
    -------
    RhsSource

    Examples
    --------
    A 2 kg mass on an 8 N/m spring and an orifice damper (3 N s^2/m^2) to the base, ``q'' = -4 q + 4 x0 - 0.5 f``
    with ``f = 3 |r| r``; the first coefficient is the stick band:

    >>> import numpy as np
    >>> src = generate(np.eye(1) * 2.0, np.zeros((1, 1)), np.eye(1) * 8.0, np.zeros((1, 1)),
    ...                np.eye(1) * 8.0, np.eye(1), np.eye(1), [0], [KIND_ORIFICE], [3.0], [0.0])
    >>> src.terms, src.coefficients.tolist()
    (4, [0.0001, -4.0, 4.0, 3.0, -0.5])
    """
    M = np.asarray(M, dtype=float)
    n = M.shape[0]
    m = np.asarray(Kf).shape[1]
    G = np.asarray(G, dtype=float)
    G0 = np.asarray(G0, dtype=float)
    Minv = structural_inverse(M)
    # the linear part: [-M^-1 K, -M^-1 C] on the state, [M^-1 Kf, M^-1 Cf] on the base motion
    A = np.hstack([-_structural(Minv, np.asarray(K, dtype=float)), -_structural(Minv, np.asarray(C, dtype=float))])
    B = np.hstack([_structural(Minv, np.asarray(Kf, dtype=float)), _structural(Minv, np.asarray(Cf, dtype=float))])
    w = _Writer()
    q = [f"q{i}" for i in range(n)]
    u = [f"u{i}" for i in range(n)]
    base_names = [f"X{j}" for j in range(m)] + [f"V{j}" for j in range(m)]
    loop = int(np.count_nonzero(A)) > (UNROLL_TERMS if unroll is None else unroll)
    pcv = np.zeros((0, 0)) if pc is None else np.ascontiguousarray(pc, dtype=float)
    width = pcv.shape[1] if pcv.ndim == 2 else 0
    header = [
        f"# symride generated right-hand side, generator {GENERATOR_VERSION}: {n} coordinates, {m} inputs, "
        f"{len(kind)} laws, {'tabulated' if tabulated else 'exact'} base motion"
        f"{', modes locked (events)' if events else ''}",
        "import numpy as np",
        "",
        "from symride.nonlinear.kernels import apply_law, base_from_sum, base_from_table, offset",
        "",
    ]
    lines = [f"def rhs({_ARGS}):"]
    so = max(len(kind), 1)  # the scratch: the law forces, then x0, v0, a0 (kernels.scratch_size)
    mo = event_slots(len(kind), m)  # events: each law's mode, its switching function, the mode it switches to
    ph, nx = mo + len(kind), mo + 2 * len(kind)
    lines.append(f"    base_from_{'table' if tabulated else 'sum'}(t, b, s, {so}, {m})")
    lines += [f"    {q[i]} = y[{i}]" for i in range(n)]
    lines += [f"    {u[i]} = y[{n + i}]" for i in range(n)]
    lines += [f"    X{j} = s[{so + j}]\n    V{j} = s[{so + m + j}]" for j in range(m)]
    stick = w.coef(v_stick)
    # the linear part of every acceleration, into acc[i]: a local (term by term) or out[n + i] (the loop)
    if loop:
        rows, cols = np.nonzero(A)
        first = len(w.c)
        w.c.extend(A[rows, cols].tolist())
        rowptr = np.searchsorted(rows, np.arange(n + 1))
        header += [
            f"ROWS = np.array({rowptr.tolist()}, dtype=np.int64)",
            f"COLS = np.array({cols.tolist()}, dtype=np.int64)",
            "",
        ]
        lines += [
            f"    for i in range({n}):",
            "        acc = 0.0",
            "        for k in range(ROWS[i], ROWS[i + 1]):",
            f"            acc += c[{first} + k] * y[COLS[k]]",
            f"        out[{n} + i] = acc",
        ]
        acc = [f"out[{n + i}]" for i in range(n)]
        for i in range(n):
            base = w.sum([(B[i, j], base_names[j]) for j in range(2 * m)])
            if base != "0.0":
                lines.append(f"    {acc[i]} += {base}")
    else:
        acc = [f"qa{i}" for i in range(n)]
        for i in range(n):
            terms = [(A[i, j], (q + u)[j]) for j in range(2 * n)] + [(B[i, j], base_names[j]) for j in range(2 * m)]
            lines.append(f"    {acc[i]} = {w.sum(terms)}")
    # the deflection, its rate and (semi-active) the absolute rate of every link a law sits on
    used = sorted(set(int(l) for l in link))
    semi_links = {int(l) for l, k in zip(link, kind) if k == KIND_SEMI}
    for l in used:
        g = [(G[l, i], q[i]) for i in range(n)] + [(-G0[l, j], f"X{j}") for j in range(m)]
        gv = [(G[l, i], u[i]) for i in range(n)] + [(-G0[l, j], f"V{j}") for j in range(m)]
        lines.append(f"    d{l} = {w.sum(g)}")
        lines.append(f"    r{l} = {w.sum(gv)}")
        if l in semi_links:
            lines.append(f"    s{l} = {w.sum([(G[l, i], u[i]) for i in range(n)])}")

    def mg_of(l):
        """M^-1 g^T of link l, structurally zero entries exactly 0."""
        mg = Minv @ G[l]
        mg[[i for i in range(n) if not np.any((Minv[i] != 0) & (G[l] != 0))]] = 0.0
        return mg

    def apply(e, l, pad="    ", sign=-1.0):
        """The force f<e> of link l into the accelerations (sign -1: applied; +1: taken out again)."""
        mg = mg_of(l)
        return [f"{pad}{acc[i]} += {w.sum([(sign * mg[i], f'f{e}')])}" for i in range(n) if mg[i] != 0.0]

    law = str(int(control)) if control is not None else "control"
    # the smooth laws, in order; their forces enter the accelerations
    for e, k in enumerate(kind):
        k, l = int(k), int(link[e])
        if k == KIND_COULOMB:
            continue
        if k == KIND_ORIFICE and events:
            # the sign of the relative velocity locked: C m r^2 (|r| r is not smooth enough at r = 0 for 5th order)
            lines += [
                f"    md{e} = s[{mo + e}]",
                f"    nx{e} = 1.0 if r{l} >= 0.0 else -1.0",
                f"    if md{e} >= {MODE_FREE}:",
                f"        if md{e} == {MODE_FREE}:",
                f"            s[{mo + e}] = nx{e}",
                f"        md{e} = nx{e}",
                f"    f{e} = {w.coef(p1[e])} * md{e} * r{l} * r{l}",
                f"    s[{ph + e}] = md{e} * r{l}",
                f"    s[{nx + e}] = nx{e}",
            ]
        elif k == KIND_ORIFICE:
            lines.append(f"    f{e} = {w.coef(p1[e])} * abs(r{l}) * r{l}")
        elif k == KIND_STOP and events:
            # the contact locked: free, on the upper or the lower stop; its switching function the clearance
            half = w.coef(0.5 * float(p2[e]))
            kk = w.coef(p1[e])
            lines += [
                f"    md{e} = s[{mo + e}]",
                f"    nx{e} = 1.0 if d{l} > {half} else (-1.0 if d{l} < -{half} else 0.0)",
                f"    if md{e} >= {MODE_FREE}:",
                f"        if md{e} == {MODE_FREE}:",
                f"            s[{mo + e}] = nx{e}",
                f"        md{e} = nx{e}",
                f"    if md{e} > 0.5:",
                f"        f{e} = {kk} * (d{l} - {half})",
                f"        s[{ph + e}] = d{l} - {half}",
                f"    elif md{e} < -0.5:",
                f"        f{e} = {kk} * (d{l} + {half})",
                f"        s[{ph + e}] = -(d{l} + {half})",
                "    else:",
                f"        f{e} = 0.0",
                f"        s[{ph + e}] = {half} - abs(d{l})",
                f"    s[{nx + e}] = nx{e}",
            ]
        elif k == KIND_STOP:
            half = w.coef(0.5 * float(p2[e]))
            kk = w.coef(p1[e])
            lines += [
                f"    f{e} = 0.0",
                f"    if d{l} > {half}:",
                f"        f{e} = {kk} * (d{l} - {half})",
                f"    elif d{l} < -{half}:",
                f"        f{e} = {kk} * (d{l} + {half})",
            ]
        elif k == KIND_COMPILED:
            lines.append(f"    f{e} = law_{int(p1[e])}(d{l}, r{l}, offset(c, PC + {e * width}))")
        elif k == KIND_SEMI:
            cmax, cmin = w.coef(p1[e]), w.coef(p2[e])
            lines += [
                f"    frac = apply_law({law}, s{l}, r{l}, d{l})",
                "    if frac < 0.0:",
                f"        f{e} = {cmax} * abs(s{l}) * s{l}",
                "    else:",
                f"        f{e} = {cmax} * ({cmin} + (1.0 - {cmin}) * frac) * abs(r{l}) * r{l}",
            ]
        else:  # pragma: no cover - the simulator refuses unknown kernel codes first
            raise ValueError(f"no generated code for kernel code {k}")
        lines.append(f"    s[{e}] = f{e}")
        lines += apply(e, l)
    # Coulomb friction last: a stuck link's force is the one that keeps its relative acceleration zero given all
    # the other forces, within the friction limit (Karnopp).  With several friction links their stuck forces
    # depend on each other: projected Gauss-Seidel sweeps (each law in turn, the others' latest forces held)
    # until no force changes by more than 1e-13 of the largest limit (at most MAX_SWEEPS sweeps); one link
    # needs one pass
    coulomb = [e for e, k in enumerate(kind) if k == KIND_COULOMB]
    several = len(coulomb) > 1
    pad = "        " if several else "    "
    body = []
    for e in coulomb:
        l = int(link[e])
        F = w.coef(p1[e])
        gm = G[l] @ Minv @ G[l]
        inv = w.coef(1.0 / gm if gm != 0 else np.inf)
        rel_text = w.sum([(G[l, i], acc[i]) for i in range(n)])
        base_text = w.sum([(G0[l, j], f"s[{so + 2 * m + j}]") for j in range(m)])
        if several:  # this law's force of the previous sweep out of the accelerations
            body += apply(e, l, pad, +1.0)
            body.append(f"{pad}old = f{e}")
        if events:
            # the branch locked: sliding at +F or -F, or stuck (the force that keeps the relative acceleration
            # zero, sg); free (the start): Karnopp's choice, recorded.  The switching function: sliding holds while
            # the link is outside the stick band or the stuck force is beyond the limit on its side, stuck while
            # the stuck force is within the limit; a mode that ends switches to stuck if |sg| <= F, else to
            # sliding with the sign of sg (the side the force drives the link to)
            body += [
                f"{pad}sg{e} = (({rel_text}) - ({base_text})) * {inv}",
                f"{pad}mm{e} = md{e}",
                f"{pad}if mm{e} >= {MODE_FREE}:",
                f"{pad}    if abs(r{l}) > {stick}:",
                f"{pad}        mm{e} = 1.0 if r{l} > 0 else -1.0",
                f"{pad}    elif sg{e} > {F}:",
                f"{pad}        mm{e} = 1.0",
                f"{pad}    elif sg{e} < -{F}:",
                f"{pad}        mm{e} = -1.0",
                f"{pad}    else:",
                f"{pad}        mm{e} = 0.0",
                f"{pad}if mm{e} > 0.5:",
                f"{pad}    f{e} = {F}",
                f"{pad}    s[{ph + e}] = max(r{l} - {stick}, sg{e} - {F})",
                f"{pad}elif mm{e} < -0.5:",
                f"{pad}    f{e} = -{F}",
                f"{pad}    s[{ph + e}] = max(-(r{l} + {stick}), -(sg{e} + {F}))",
                f"{pad}else:",
                f"{pad}    f{e} = sg{e}",
                f"{pad}    s[{ph + e}] = {F} - abs(sg{e})",
                f"{pad}if md{e} == {MODE_PLAIN}:",
                f"{pad}    s[{nx + e}] = mm{e}",
                f"{pad}else:",
                f"{pad}    s[{nx + e}] = 0.0 if abs(sg{e}) <= {F} else (1.0 if sg{e} > 0 else -1.0)",
            ]
        else:
            body += [
                f"{pad}if abs(r{l}) > {stick}:",
                f"{pad}    f{e} = {F} if r{l} > 0 else -{F}",
                f"{pad}else:",
                f"{pad}    f{e} = (({rel_text}) - ({base_text})) * {inv}",
                f"{pad}    if f{e} > {F}:",
                f"{pad}        f{e} = {F}",
                f"{pad}    elif f{e} < -{F}:",
                f"{pad}        f{e} = -{F}",
            ]
        body += apply(e, l, pad)
        if several:
            body.append(f"{pad}change = max(change, abs(f{e} - old))")
    if events:
        lines += [f"    md{e} = s[{mo + e}]" for e in coulomb]
    if several:
        limit = w.coef(1e-13 * max(abs(float(p1[e])) for e in coulomb))
        lines += [f"    f{e} = 0.0" for e in coulomb]
        lines += [f"    for sweep in range({MAX_SWEEPS}):", "        change = 0.0", *body]
        lines += [f"        if change <= {limit}:", "            break"]
    else:
        lines += body
    lines += [f"    s[{e}] = f{e}" for e in coulomb]
    if events:  # the free modes' choice recorded (after the sweeps: each sweep chose afresh)
        lines += [f"    if md{e} == {MODE_FREE}:\n        s[{mo + e}] = mm{e}" for e in coulomb]
        # the laws without modes (smooth, or switched by a control law): never a switch
        lines += [f"    s[{ph + e}] = 1.0" for e, k in enumerate(kind) if int(k) not in _MODED]
    lines += [f"    out[{i}] = {u[i]}" for i in range(n)]
    if not loop:
        lines += [f"    out[{n + i}] = {acc[i]}" for i in range(n)]
    # the compiled laws' numbers after the coefficients
    coefficients = np.concatenate([np.array(w.c, dtype=float), pcv.reshape(-1)])
    header.append(f"PC = {len(w.c)}")
    source = "\n".join(header + ["", ""] + lines) + "\n"
    return RhsSource(source, coefficients, n, len(kind), len(w.c) - 1)
