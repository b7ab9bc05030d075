"""A model's own right-hand side: the source of a numba function with only its non-zero terms.

The time-domain equations of a numeric model are

    q'' = -M^-1 C q' - M^-1 K q + M^-1 Cf q0' + M^-1 Kf q0 - sum_e (M^-1 g_e^T) f_e(d_e, d_e')

with ``d_e = g_e q - g0_e q0`` the deflection of the link that carries law ``e``.
:func:`generate` folds the constant products (``M^-1 C``, ``M^-1 K``, ``M^-1 Cf``,
``M^-1 Kf``, ``M^-1 g^T`` of every nonlinear link, and ``1 / (g M^-1 g^T)`` for
the stuck force of Coulomb friction) and writes straight-line Python with one
term per non-zero entry and every law's force inlined: its cost grows with the
number of links and non-zero couplings (O(nnz)), not with n^2, and nothing is
dispatched on a law's kind when the code runs.

What the source depends on is the model's structure only: which entries are
non-zero (exact zeros of the mass matrix's coupling are kept exact, see
:func:`_structural`), which are exactly +1 or -1 (written without a product),
and the laws' kinds.  The values are read from a coefficient vector *c* that
:func:`generate` returns beside the source, so every parameter set of a model
(a sweep, an optimisation) shares one compiled kernel; the source's hash is
the kernel's cache key (:mod:`symride.nonlinear.kernels`).

The source is made from integers, floats and this module's templates only
(no name or text of a model file reaches it), and compiled with numba by
:mod:`symride.nonlinear.kernels`.

The generated function is::

    rhs(t, y, out, c, custom, pc, w, ca, v_stick, law, forces, x0, v0, a0, table)

*y* the state ``[q, q']``, *out* its derivative (written), *c* the coefficients,
*custom* and *pc* the compiled laws' dispatch and numbers (see
:func:`symride.nonlinear.kernels.compiled_laws`), *w*, *ca* the base harmonics
or *table* their tabulation, *v_stick* the Karnopp band, *law* the
semi-active dampers' control law, *forces* (one per law, written: the force of
each), *x0*, *v0*, *a0* the base motion at *t* (written).
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence

import numpy as np

from ..laws.physics import KIND_COMPILED, KIND_COULOMB, KIND_ORIFICE, KIND_SEMI, KIND_STOP

__all__ = ["GENERATOR_VERSION", "RhsSource", "generate", "structural_inverse"]

#: changes whenever the templates change meaning (part of every source, so of every cache key)
GENERATOR_VERSION = 1

#: most Gauss-Seidel sweeps over several friction links' stuck forces
MAX_SWEEPS = 100

_ARGS = "t, y, out, c, custom, pc, w, ca, v_stick, law, forces, x0, v0, a0, table"


class RhsSource:
    """The generated source, its coefficient vector and its key (a hash of the source)."""

    def __init__(self, source: str, coefficients: np.ndarray, n: int, n_laws: int):
        self.source = source
        self.coefficients = np.ascontiguousarray(coefficients, dtype=float)
        self.n = n
        self.n_laws = n_laws
        self.key = hashlib.sha256(source.encode()).hexdigest()[:32]

    @property
    def terms(self) -> int:
        """Number of coefficient products in the source (a measure of its cost per evaluation)."""
        return self.source.count("c[")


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
) -> RhsSource:
    """The right-hand side of ``M q'' = -C q' - K q + Cf q0' + Kf q0 - sum_e g_e^T f_e`` as source.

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
        Each law's two kernel numbers (a compiled law: its slot in ``p1``).

    Returns
    -------
    RhsSource

    Examples
    --------
    A mass on a spring and an orifice damper to the base:

    >>> import numpy as np
    >>> src = generate(np.eye(1) * 2.0, np.zeros((1, 1)), np.eye(1) * 8.0, np.zeros((1, 1)),
    ...                np.eye(1) * 8.0, np.eye(1), np.eye(1), [0], [KIND_ORIFICE], [3.0], [0.0])
    >>> src.terms, src.coefficients.tolist()
    (3, [-4.0, 4.0, 3.0])
    """
    M = np.asarray(M, dtype=float)
    n = M.shape[0]
    m = np.asarray(Kf).shape[1]
    G = np.asarray(G, dtype=float)
    G0 = np.asarray(G0, dtype=float)
    Minv = structural_inverse(M)
    AK = _structural(Minv, np.asarray(K, dtype=float))
    AC = _structural(Minv, np.asarray(C, dtype=float))
    BK = _structural(Minv, np.asarray(Kf, dtype=float))
    BC = _structural(Minv, np.asarray(Cf, dtype=float))
    w = _Writer()
    q = [f"q{i}" for i in range(n)]
    u = [f"u{i}" for i in range(n)]
    lines = [
        f"# symride generated right-hand side, generator {GENERATOR_VERSION}: {n} coordinates, "
        f"{m} inputs, {len(kind)} laws",
        f"def rhs({_ARGS}):",
        "    base_at(t, w, ca, table, x0, v0, a0)",
    ]
    lines += [f"    {q[i]} = y[{i}]" for i in range(n)]
    lines += [f"    {u[i]} = y[{n + i}]" for i in range(n)]
    lines += [f"    X{j} = x0[{j}]\n    V{j} = v0[{j}]" for j in range(m)]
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
    # the linear part of every acceleration
    acc = []
    for i in range(n):
        terms = [(AK[i, j], q[j]) for j in range(n)] + [(AC[i, j], u[j]) for j in range(n)]
        terms = [(-v, x) for v, x in terms]
        terms += [(BK[i, j], f"X{j}") for j in range(m)] + [(BC[i, j], f"V{j}") for j in range(m)]
        acc.append(terms)

    def mg_of(l):
        """M^-1 g^T of link l, structurally zero entries exactly 0."""
        mg = Minv @ G[l]
        mg[[i for i in range(n) if not np.any((Minv[i] != 0) & (G[l] != 0))]] = 0.0
        return mg

    # the smooth laws, in order; their forces enter the accelerations
    for e, k in enumerate(kind):
        k, l = int(k), int(link[e])
        if k == KIND_COULOMB:
            continue
        if k == KIND_ORIFICE:
            lines.append(f"    f{e} = {w.coef(p1[e])} * abs(r{l}) * r{l}")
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
            lines.append(f"    f{e} = compiled_force(custom, {int(p1[e])}, d{l}, r{l}, pc[{e}])")
        elif k == KIND_SEMI:
            cmax, cmin = w.coef(p1[e]), w.coef(p2[e])
            lines += [
                f"    frac = apply_law(law, s{l}, r{l}, d{l})",
                "    if frac < 0.0:",
                f"        f{e} = {cmax} * abs(s{l}) * s{l}",
                "    else:",
                f"        f{e} = {cmax} * ({cmin} + (1.0 - {cmin}) * frac) * abs(r{l}) * r{l}",
            ]
        else:  # pragma: no cover - the simulator refuses unknown kernel codes first
            raise ValueError(f"no generated code for kernel code {k}")
        lines.append(f"    forces[{e}] = f{e}")
        mg = mg_of(l)
        for i in range(n):
            if mg[i] != 0.0:
                acc[i].append((-mg[i], f"f{e}"))
    # Coulomb friction last: a stuck link's force is the one that keeps its relative acceleration zero given all
    # the other forces, within the friction limit (Karnopp).  With several friction links their stuck forces
    # depend on each other: projected Gauss-Seidel sweeps (each law in turn, the others' latest forces held)
    # until no force changes by more than 1e-13 of the largest limit (at most MAX_SWEEPS sweeps); one link
    # needs one pass
    coulomb = [e for e, k in enumerate(kind) if k == KIND_COULOMB]
    if coulomb:
        lines += [f"    qa{i} = {w.sum(acc[i])}" for i in range(n)]
        acc = [[(1.0, f"qa{i}")] for i in range(n)]
        several = len(coulomb) > 1
        pad = "        " if several else "    "
        body = []
        for e in coulomb:
            l = int(link[e])
            F = w.coef(p1[e])
            gm = G[l] @ Minv @ G[l]
            inv = w.coef(1.0 / gm if gm != 0 else np.inf)
            rel_text = w.sum([(G[l, i], f"qa{i}") for i in range(n)])
            base_text = w.sum([(G0[l, j], f"a0[{j}]") for j in range(m)])
            mg = mg_of(l)
            if several:  # this law's force of the previous sweep out of the accelerations
                body += [f"{pad}qa{i} = qa{i} + ({w.sum([(mg[i], f'f{e}')])})" for i in range(n) if mg[i] != 0.0]
                body.append(f"{pad}old = f{e}")
            body += [
                f"{pad}if abs(r{l}) > v_stick:",
                f"{pad}    f{e} = {F} if r{l} > 0 else -{F}",
                f"{pad}else:",
                f"{pad}    f{e} = (({rel_text}) - ({base_text})) * {inv}",
                f"{pad}    if f{e} > {F}:",
                f"{pad}        f{e} = {F}",
                f"{pad}    elif f{e} < -{F}:",
                f"{pad}        f{e} = -{F}",
            ]
            body += [f"{pad}qa{i} = qa{i} + ({w.sum([(-mg[i], f'f{e}')])})" for i in range(n) if mg[i] != 0.0]
            if several:
                body.append(f"{pad}change = max(change, abs(f{e} - old))")
        if several:
            limit = w.coef(1e-13 * max(abs(float(p1[e])) for e in coulomb))
            lines += [f"    f{e} = 0.0" for e in coulomb]
            lines += [
                f"    for sweep in range({MAX_SWEEPS}):",
                "        change = 0.0",
                *body,
                f"        if change <= {limit}:",
                "            break",
            ]
        else:
            lines += body
        lines += [f"    forces[{e}] = f{e}" for e in coulomb]
    lines += [f"    out[{i}] = {u[i]}" for i in range(n)]
    lines += [f"    out[{n + i}] = {w.sum(acc[i])}" for i in range(n)]
    return RhsSource("\n".join(lines) + "\n", np.array(w.c, dtype=float), n, len(kind))
