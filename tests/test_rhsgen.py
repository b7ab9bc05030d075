"""The generated right-hand side (symride.nonlinear.rhsgen) against an independent build of the same equations.

The reference below is written from the equations of motion, dense and in numpy:
``M q'' = -C q' - K q + Cf q0' + Kf q0 - sum_e g_e^T f_e``, each law's force from its kernel numbers, the
Coulomb laws last, the stuck ones together: the forces that keep their links' relative accelerations zero,
each within its limit (a box-constrained least-squares problem, solved by scipy).  The generated code folds M^-1 into the constants, keeps only non-zero terms and inlines
the laws; the two must agree at random states to rounding.
"""

import math
import re

import numba
import numpy as np
import pytest
from scipy.optimize import lsq_linear

import symride
from symride.laws.physics import KIND_COMPILED, KIND_COULOMB, KIND_ORIFICE, KIND_SEMI, KIND_STOP
from symride.nonlinear import kernels, rhsgen
from symride.nonlinear.simulate import Simulator


def reference_rhs(sim, t, y, x0, v0, a0, frac=1.0):
    """q' and q'' from the numeric model's dense matrices (numpy; base motion given; a semi-active damper
    at the fraction *frac* of its on coefficient)."""
    num = sim.num
    n = num.M.shape[0]
    q, qd = y[:n], y[n:]
    gen = -num.C @ qd - num.K @ q + num.Cf @ v0 + num.Kf @ x0
    G, G0 = num.G, num.G0
    forces = np.zeros(sim._kind.size)
    order = [e for e, k in enumerate(sim._kind) if k != KIND_COULOMB] + [
        e for e, k in enumerate(sim._kind) if k == KIND_COULOMB
    ]
    Minv = np.linalg.inv(num.M)
    stuck = []
    for e in order:
        k, l, p1, p2 = sim._kind[e], sim._link[e], sim._p1[e], sim._p2[e]
        d = G[l] @ q - G0[l] @ x0
        v = G[l] @ qd - G0[l] @ v0
        if k == KIND_ORIFICE:
            f = p1 * abs(v) * v
        elif k == KIND_STOP:
            f = p1 * (d - p2 / 2) if d > p2 / 2 else p1 * (d + p2 / 2) if d < -p2 / 2 else 0.0
        elif k == KIND_SEMI:
            f = p1 * (p2 + (1 - p2) * frac) * abs(v) * v
        elif k == KIND_COMPILED:
            f = sim.physics[e].compiled_force()(d, v, sim._pc[e])
        elif abs(v) > sim.v_stick:
            f = math.copysign(p1, v)
        else:
            stuck.append(e)
            continue
        forces[e] = f
        gen = gen - G[l] * f
    if stuck:
        # the stuck forces together: the relative accelerations of the links held at zero where the force is
        # within its limit, the force at its limit where not; for A = G M^-1 G^T (positive definite) that is
        # the box-constrained least squares min |L^T f - L^-1 b| (A = L L^T), solved by scipy
        Gs = G[sim._link[stuck]]
        A = Gs @ Minv @ Gs.T
        b = Gs @ Minv @ gen - G0[sim._link[stuck]] @ a0
        L = np.linalg.cholesky(A)
        limit = sim._p1[stuck]
        f = lsq_linear(L.T, np.linalg.solve(L, b), bounds=(-limit, limit), tol=1e-15, method="bvls").x
        forces[stuck] = f
        gen = gen - Gs.T @ f
    return np.concatenate([qd, np.linalg.solve(num.M, gen)]), forces


def generated_rhs(sim, t, y, w, ca):
    """The compiled right-hand side at (t, y), through the kernels' acceleration pass: q' and q'', the law
    forces and the base motion."""
    qdd, forces, X0, V0, A0 = kernels.accelerations(np.array([t]), y[None, :], *sim._args(w, ca, None))
    n = sim.num.M.shape[0]
    return np.concatenate([y[n:], qdd[0]]), forces[0], X0[0], V0[0], A0[0]


def two_friction_links():
    """Two masses, each on a spring, a friction link and a stop: two Coulomb laws on coupled coordinates."""
    b = symride.ModelBuilder("two_friction")
    for c in ("x1", "x2"):
        b.coordinate(c)
    b.input("z0")
    for p, q in (
        ("m", "mass"),
        ("k", "stiffness"),
        ("F", "force"),
        ("Cv", "orifice"),
        ("Ks", "stiffness"),
        ("s", "length"),
    ):
        b.parameter(p, q)
    b.body("lower", mass="m", translation=["x1"])
    b.body("upper", mass="m", translation=["x2"])
    b.link("a", "x1 - z0", spring="k", coulomb="F", stop={"Ks": "Ks", "travel": "s"})
    b.link("b", "x2 - x1", spring="k", coulomb="F", orifice="Cv")
    b.parameter_set("nominal", {"m": 40.0, "k": 2.0e4, "F": 30.0, "Cv": 300.0, "Ks": 1.0e5, "s": 0.04})
    return symride.Model(b.build())


MODELS = ["seat_bounce", "seat_lateral", "seat_longitudinal", "seat_onoff", "seat_pitch", "seat_roll"]


def _state(sim, rng, stuck):
    n = sim.num.M.shape[0]
    y = rng.normal(size=2 * n) * np.r_[np.full(n, 0.03), np.full(n, 0.3)]
    if stuck:  # every friction link inside its stick band: the stuck force
        for e in np.flatnonzero(sim._kind == KIND_COULOMB):
            g = sim.num.G[sim._link[e]]
            y[n:] -= g * (g @ y[n:]) / (g @ g)
    return y


@pytest.mark.parametrize("stuck", [False, True], ids=["sliding", "stuck"])
@pytest.mark.parametrize("name", MODELS + ["two_friction"], ids=MODELS + ["two_friction"])
def test_generated_equals_the_dense_equations(name, stuck):
    num = two_friction_links().numeric() if name == "two_friction" else symride.load(name).numeric()
    sim = Simulator(num)
    rng = np.random.default_rng(17)
    w = np.array([2 * np.pi * 1.3, 2 * np.pi * 4.1])
    ca = rng.normal(size=(2, len(num.inputs))) + 1j * rng.normal(size=(2, len(num.inputs)))
    for t in rng.uniform(0, 5, size=8):
        y = _state(sim, rng, stuck)
        out, forces, x0, v0, a0 = generated_rhs(sim, t, y, w, ca)
        ref, ref_forces = reference_rhs(sim, t, y, x0, v0, a0)
        scale = np.max(np.abs(ref)) + np.max(np.abs(ref_forces))
        np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(forces, ref_forces, rtol=0, atol=1e-12 * scale)


def test_a_stuck_link_has_zero_relative_acceleration():
    """Both friction links stuck and within their limits: their relative accelerations are zero."""
    sim = Simulator(two_friction_links().numeric())
    n = 2
    y = np.zeros(4)
    w = np.array([2 * np.pi * 2.0])
    ca = np.array([[0.01 + 0j]])  # a small drive (spring forces about 1 N, friction 30 N): the friction holds
    out, forces, x0, v0, a0 = generated_rhs(sim, 0.0, y, w, ca)
    G, G0 = sim.num.G, sim.num.G0
    for e in np.flatnonzero(sim._kind == KIND_COULOMB):
        l = sim._link[e]
        assert abs(forces[e]) < sim._p1[e]
        assert abs(G[l] @ out[n:] - G0[l] @ a0) < 1e-10 * np.max(np.abs(out))  # the sweeps stop at 1e-13 F


@pytest.mark.parametrize("tabulated", [True, False], ids=["tabulated", "harmonic-sum"])
def test_parameter_sets_share_the_compiled_code(tabulated):
    model = symride.load("seat_bounce")
    a, b = Simulator(model.numeric("optimal")), Simulator(model.numeric("nominal"))
    assert a.rhs_source(tabulated).source == b.rhs_source(tabulated).source
    assert a.rhs_function(tabulated) is b.rhs_function(tabulated)
    assert not np.array_equal(a.rhs_source(tabulated).coefficients, b.rhs_source(tabulated).coefficients)


def chain(n: int, friction: bool = True):
    """n masses in a row on springs and dampers, the first on the base, a friction link and a stop on the end
    links."""
    b = symride.ModelBuilder(f"chain{n}")
    for i in range(n):
        b.coordinate(f"x{i}")
    b.input("u0")
    for p, q in (
        ("m", "mass"),
        ("k", "stiffness"),
        ("c", "damping"),
        ("F", "force"),
        ("Ks", "stiffness"),
        ("s", "length"),
    ):
        b.parameter(p, q)
    for i in range(n):
        b.body(f"b{i}", mass="m", translation=[f"x{i}"])
    laws = {"coulomb": "F", "stop": {"Ks": "Ks", "travel": "s"}} if friction else {}
    b.link("end0", "x0 - u0", spring="k", damper="c", **laws)
    for i in range(1, n):
        b.link(f"l{i}", f"x{i} - x{i - 1}", spring="k", damper="c", **(laws if i == n - 1 else {}))
    b.parameter_set("nominal", {"m": 10.0, "k": 4.0e5, "c": 400.0, "F": 20.0, "Ks": 1e6, "s": 0.01})
    return symride.Model(b.build())


@pytest.mark.parametrize("friction", [True, False], ids=["with-laws", "linear"])
def test_terms_grow_with_the_links_not_the_square(friction):
    """A banded chain: the generated code's products grow linearly with its size (O(nnz)), not as n^2."""
    terms = {n: Simulator(chain(n, friction).numeric()).rhs_source().terms for n in (10, 20, 40)}
    assert terms[40] - terms[20] == 2 * (terms[20] - terms[10])  # a n + b
    if not friction:  # K and C tridiagonal (3n - 2 entries each) over a diagonal M, the base on x0 (2)
        assert terms == {n: 2 * (3 * n - 2) + 2 for n in (10, 20, 40)}


def test_structural_inverse_keeps_uncoupled_entries_exactly_zero():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(3, 3))
    M = np.zeros((5, 5))
    M[:3, :3] = A @ A.T + 3 * np.eye(3)
    M[3, 3], M[4, 4] = 2.0, 7.0
    inv = rhsgen.structural_inverse(M)
    np.testing.assert_allclose(inv, np.linalg.inv(M), rtol=0, atol=1e-14)
    assert np.all(inv[:3, 3:] == 0) and np.all(inv[3:, :3] == 0) and inv[3, 4] == 0 and inv[4, 3] == 0


def test_the_source_is_made_of_indices_and_numbers_only():
    """No text of a model file reaches the generated source: names are the generator's own."""
    model = two_friction_links()
    sim = Simulator(model.numeric())
    words = set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", sim.rhs_source().source))
    own = {
        "import",
        "numpy",
        "as",
        "np",
        "from",
        "symride",
        "nonlinear",
        "kernels",
        "apply_law",
        "base_from_sum",
        "base_from_table",
        "offset",
        "PC",
        "def",
        "rhs",
        "abs",
        "if",
        "elif",
        "else",
        "frac",
        "t",
        "y",
        "out",
        "c",
        "b",
        "s",
        "old",
        "change",
        "sweep",
        "for",
        "in",
        "range",
        "max",
        "break",
        "generated",
        "right",
        "hand",
        "side",
        "generator",
        "coordinates",
        "inputs",
        "laws",
        "tabulated",
        "base",
        "motion",
    }
    assert {x for x in words if not re.fullmatch(r"(q|u|X|V|d|r|s|f|qa)\d+", x)} <= own


def test_the_integrators_take_only_a_right_hand_side_of_their_signature():
    """The integrators are compiled once, for functions of kernels.RHS_SIG: anything else is refused, not
    compiled for."""
    wrong = numba.njit(numba.types.void(numba.types.float64))(lambda t: None)
    with pytest.raises(TypeError, match="compilation disabled"):
        kernels.dopri(
            np.zeros(2),
            np.linspace(0, 1, 3),
            0.1,
            1e-6,
            1e-9,
            10,
            1,
            0,
            wrong,
            np.zeros(1),
            np.ones(1),
            np.ones((1, 1), dtype=complex),
            None,
        )


@pytest.mark.parametrize("size", [4, 80], ids=["written-out", "loop"])
def test_a_large_linear_part_is_a_loop_and_equals_the_written_out_one(size):
    """Past UNROLL_TERMS products the linear part is a loop over its non-zeros: same numbers."""
    sim = Simulator(chain(size).numeric())
    source = sim.rhs_source(False)
    assert ("for k in range(ROWS[i], ROWS[i + 1])" in source.source) == (size == 80)
    rng = np.random.default_rng(29)
    w = np.array([2 * np.pi * 1.7])
    ca = np.array([[0.8 + 0.3j]])
    y = rng.normal(size=2 * size) * 0.01
    out, forces, x0, v0, a0 = generated_rhs(sim, 0.37, y, w, ca)
    ref, ref_forces = reference_rhs(sim, 0.37, y, x0, v0, a0)
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))
    np.testing.assert_allclose(forces, ref_forces, rtol=0, atol=1e-12 * np.max(np.abs(ref_forces)))
