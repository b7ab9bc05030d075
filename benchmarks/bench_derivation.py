"""Derivation of the 7-DOF models: symride vs sympy.physics.mechanics.LagrangesMethod.

Both derive M, C, K, Cf, Kf from the same kinetic, potential and
dissipation energies: symride from its model file (parse, validate,
Lagrange), LagrangesMethod from a Lagrangian in dynamicsymbols built from
the same bodies and links (dissipation added as dD/dq'), the matrices then
taken as Jacobians of its equations.  The two results are checked equal.
Also: a second ``symride.load`` of the same model (cache hit); and an 80-DOF chain (the one of
bench_psd.py) built and derived, and compiled (goals < 0.5 s each), against LagrangesMethod on it.

Run: python benchmarks/bench_derivation.py
"""

from __future__ import annotations

import time

import sympy as sp
from _common import write_result
from sympy.physics import mechanics as me

import symride
from symride.modelfile.loader import bundled_dir, parse_model_text

MODELS = ["cab_seat_bounce_lateral", "cab_seat_bounce_roll"]


def derive_symride(text: str, source: str):
    spec = parse_model_text(text, source)
    sym = spec.symbolic
    return [sym.M, sym.C, sym.K, sym.Cf, sym.Kf]


def derive_mechanics(sym):
    """The same derivation through LagrangesMethod, from symride's bodies and links."""
    t = me.dynamicsymbols._t
    q = me.dynamicsymbols(" ".join(c.name for c in sym.coordinates))
    q0 = me.dynamicsymbols(" ".join(c.name for c in sym.inputs))
    q = list(q) if isinstance(q, (list, tuple)) else [q]
    q0 = list(q0) if isinstance(q0, (list, tuple)) else [q0]
    to_dyn = dict(zip(sym.q + sym.q0, q + q0))
    T = 0
    for body in sym.bodies:
        for inertia, x in body.kinematic_terms():
            T += inertia * sp.diff(x.xreplace(to_dyn), t) ** 2 / 2
    V, D = 0, 0
    for link in sym.links:
        d = link.deflection.xreplace(to_dyn)
        for law in link.linear_laws:
            if law.kind == "spring":
                V += law.k * d**2 / 2
            else:
                D += law.c * sp.diff(d, t) ** 2 / 2
    lm = me.LagrangesMethod(T - V, q)
    lm.form_lagranges_equations()
    eom = lm.eom + sp.Matrix([sp.diff(D, sp.diff(qi, t)) for qi in q])
    qd = [sp.diff(x, t) for x in q]
    q0d = [sp.diff(x, t) for x in q0]
    # LagrangesMethod's own mass matrix, and the rest by Jacobians of its equations
    M = lm.mass_matrix
    return [M, eom.jacobian(qd), eom.jacobian(q), -eom.jacobian(q0d), -eom.jacobian(q0)], (q, q0, qd, q0d)


def main():
    rows = []
    for name in MODELS:
        path = bundled_dir() / f"{name}.toml"
        text = path.read_text()
        start = time.perf_counter()
        ours = derive_symride(text, str(path))
        t_ours = time.perf_counter() - start
        sym = parse_model_text(text, str(path)).symbolic
        start = time.perf_counter()
        theirs, _ = derive_mechanics(sym)
        t_mech = time.perf_counter() - start
        # the two derivations must agree
        for a, b in zip(ours, theirs):
            assert sp.simplify(sp.Matrix(a) - sp.Matrix(b)) == sp.zeros(*a.shape), name
        symride.clear_cache()
        start = time.perf_counter()
        symride.load(name).symbolic.M
        t_first = time.perf_counter() - start
        start = time.perf_counter()
        symride.load(name).symbolic.M
        t_second = time.perf_counter() - start
        rows.append(
            {
                "model": name,
                "symride_s": t_ours,
                "lagranges_method_s": t_mech,
                "ratio": t_ours / t_mech,
                "first_load_s": t_first,
                "second_load_s": t_second,
            }
        )
        print(
            f"{name}: symride {t_ours * 1e3:.1f} ms, LagrangesMethod {t_mech * 1e3:.1f} ms, "
            f"ratio {t_ours / t_mech:.3f} (goal <= 0.2); load {t_first * 1e3:.1f} ms, "
            f"second load {t_second * 1e6:.1f} us"
        )
    from _common import chain

    chain(10).numeric()  # imports and sympy's caches warm, as in a session
    start = time.perf_counter()
    big = chain(80)
    sym = big.symbolic
    ours = [sym.M, sym.C, sym.K, sym.Cf, sym.Kf]
    t_chain = time.perf_counter() - start
    start = time.perf_counter()
    big.numeric()
    t_compile = time.perf_counter() - start
    start = time.perf_counter()
    theirs, _ = derive_mechanics(sym)
    t_chain_mech = time.perf_counter() - start
    for a, b in zip(ours, theirs):
        assert sp.expand(sp.Matrix(a) - sp.Matrix(b)) == sp.zeros(*a.shape), "chain80"
    chain80 = {
        "build_and_derive_s": t_chain,
        "compile_s": t_compile,
        "lagranges_method_s": t_chain_mech,
        "ratio": t_chain / t_chain_mech,
        "goal_s": 0.5,
    }
    print(
        f"80-DOF chain: build and derive {t_chain * 1e3:.0f} ms, compile {t_compile * 1e3:.0f} ms (goals < 500 ms), "
        f"LagrangesMethod {t_chain_mech:.1f} s"
    )
    path = write_result("derivation", {"goal_ratio": 0.2, "rows": rows, "chain80": chain80})
    print(f"written {path}")


if __name__ == "__main__":
    main()
