"""Nonlinear mechanics: Lagrange's equations of mechanisms, static equilibrium, tangent linearization."""

import functools
import math

import numpy as np
import pytest
import sympy as sp
from sympy.physics import mechanics as me

import symride
from symride import registry
from symride.equilibrium import solve_equilibrium
from symride.errors import ModelError
from symride.symbolic import Body, Coordinate, Link, Parameter, Spring, ViscousDamper
from symride.symbolic.kinematics import DistanceLink, Point
from symride.symbolic.mechanics import MechanicalModel

EVERY_MODEL = registry.bundled_models() + registry.reading_models() + registry.part_models() + registry.chain_models()


@pytest.fixture(scope="module", params=EVERY_MODEL, ids=EVERY_MODEL)
def linear_pair(request):
    """A bundled model's SymbolicModel and its MechanicalModel tangent at the reference configuration."""
    sm = symride.load(request.param).symbolic
    return sm, MechanicalModel.from_symbolic(sm).tangent()


@pytest.mark.parametrize("matrix", ["M", "C", "K", "Cf", "Kf", "G", "G0"])
def test_linear_models_are_unchanged(linear_pair, matrix):
    """Every bundled model (linear kinematics, no gravity): the tangent model at q = 0 is its matrices, exactly."""
    sm, tangent = linear_pair
    diff = getattr(tangent, matrix) - getattr(sm, matrix)
    assert diff.shape == getattr(sm, matrix).shape
    assert all(sp.expand(e) == 0 for e in diff), (sm.name, matrix)


# ----------------------------------------------------------------------------- the scissor seat
# A planar scissor seat in the axes (x, z), z up.  Arm A is pivoted on the base at the origin and
# carries the seat on a roller at its top end (L cos th, L sin th); arm B is pivoted under the seat at
# x = 0 and rolls on the base at (L cos th, 0).  Both arms (mass ma, centroid inertia Ja) have their
# centroids at the crossing (L/2 cos th, L/2 sin th) and turn by +th and -th.  The seat rises to
# z = L sin th.  A spring (k, free length Lf: a preloaded tension spring) runs from the fixed point
# P = (xp, zp) to arm A at distance b from its pivot; a damper (c) from Q = (xq, zq) to arm B at
# distance e from the seat pivot.  Seat mass ms; the operator (mo) rides on the seat or, in the
# "cushion" variant, on a cushion (kc, cc) with its own coordinate zc.
NAMES = "L b xp zp e xq zq k Lf c ms mo ma Ja g kc cc th0 h0".split()
(L, b, xp, zp, e, xq, zq, k, Lf, c, ms, mo, ma, Ja, g, kc, cc, th0, h0) = (sp.Symbol(n, real=True) for n in NAMES)
QUANTITY = dict(
    L="length",
    b="length",
    xp="length",
    zp="length",
    e="length",
    xq="length",
    zq="length",
    k="stiffness",
    Lf="length",
    c="damping",
    ms="mass",
    mo="mass",
    ma="mass",
    Ja="inertia",
    g="acceleration",
    kc="stiffness",
    cc="damping",
    th0="angle",
    h0="length",
)
VALUES = dict(
    L=0.5,
    b=0.35,
    xp=-0.1,
    zp=0.25,
    e=0.3,
    xq=0.55,
    zq=0.02,
    k=20000.0,
    Lf=0.3,
    c=900.0,
    ms=30.0,
    mo=80.0,
    ma=4.0,
    Ja=0.09,
    g=9.81,
    kc=60000.0,
    cc=1200.0,
    th0=0.4,
    h0=0.5 * math.sin(0.4),
)


def scissor(variant: str) -> MechanicalModel:
    """The scissor seat in the angle (coordinate th) or height (coordinate z, th = asin(z/L)) form."""
    if variant.startswith("angle"):
        q = Coordinate("th", "rotation")
        th = q.symbol
        cos, sin, reference = sp.cos(th), sp.sin(th), {"th": th0}
    else:
        q = Coordinate("z")
        th = sp.asin(q.symbol / L)
        cos, sin, reference = sp.sqrt(1 - (q.symbol / L) ** 2), q.symbol / L, {"z": h0}
    coords = [q]
    P, Q = Point("P", (xp, zp)), Point("Q", (xq, zq))
    on_a = Point("A_b", (b * cos, b * sin))
    on_b = Point("B_e", (e * cos, L * sin - e * sin))
    bodies = [
        Body("arm_a", mass=ma, translation=[L / 2 * cos, L / 2 * sin], rotation=[(Ja, th)]),
        Body("arm_b", mass=ma, translation=[L / 2 * cos, L / 2 * sin], rotation=[(Ja, -th)]),
        Body("seat", mass=ms, translation=[0, L * sin]),
    ]
    links = [
        DistanceLink("spring", P, on_a, [Spring(k=k)], free_length=Lf),
        DistanceLink("damper", Q, on_b, [ViscousDamper(c=c)]),
    ]
    if variant.endswith("cushion"):
        zc = Coordinate("zc")
        coords.append(zc)
        bodies.append(Body("operator", mass=mo, translation=[0, L * sin + zc.symbol]))
        links.append(Link("cushion", zc.symbol, [Spring(k=kc), ViscousDamper(c=cc)]))
    else:
        bodies.append(Body("operator", mass=mo, translation=[0, L * sin]))
    params = [Parameter(n, QUANTITY[n]) for n in NAMES]
    return MechanicalModel("scissor", coords, [], params, bodies, links, gravity=[0, -g], reference=reference)


def lagranges_method(variant: str):
    """M(q) and the forcing of the same seat from sympy.physics.mechanics (points, frames, force vectors)."""
    t = me.dynamicsymbols._t
    th = me.dynamicsymbols("th")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    qs = [th]
    if variant.endswith("cushion"):
        zc = me.dynamicsymbols("zc")
        qs.append(zc)

    def point(name, x, z):
        pt = O.locatenew(name, x * N.x + z * N.y)
        pt.set_vel(N, pt.pos_from(O).dt(N))
        return pt

    cross = point("G", L / 2 * sp.cos(th), L / 2 * sp.sin(th))
    seat = point("S", 0, L * sp.sin(th))
    A = N.orientnew("A", "Axis", [th, N.z])
    B = N.orientnew("B", "Axis", [-th, N.z])
    arm_a = me.RigidBody("arm_a", cross, A, ma, (me.inertia(A, 0, 0, Ja), cross))
    arm_b = me.RigidBody("arm_b", cross, B, ma, (me.inertia(B, 0, 0, Ja), cross))
    bodies = [arm_a, arm_b, me.Particle("seat", seat, ms)]
    forces = [(cross, -2 * ma * g * N.y), (seat, -ms * g * N.y)]
    if variant.endswith("cushion"):
        op = point("Op", 0, L * sp.sin(th) + zc)
        f_cushion = kc * zc + cc * zc.diff(t)
        forces += [(op, -mo * g * N.y - f_cushion * N.y), (seat, f_cushion * N.y)]
        bodies.append(me.Particle("operator", op, mo))
    else:
        forces.append((seat, -mo * g * N.y))
        bodies.append(me.Particle("operator", seat, mo))
    a_b = point("Ab", b * sp.cos(th), b * sp.sin(th))
    r = a_b.pos_from(O) - (xp * N.x + zp * N.y)
    length = r.magnitude()
    forces.append((a_b, -k * (length - Lf) * r.normalize()))
    b_e = point("Be", e * sp.cos(th), L * sp.sin(th) - e * sp.sin(th))
    rd = b_e.pos_from(O) - (xq * N.x + zq * N.y)
    forces.append((b_e, -c * rd.magnitude().diff(t) * rd.normalize()))
    lm = me.LagrangesMethod(me.Lagrangian(N, *bodies), qs, forcelist=forces, frame=N)
    lm.form_lagranges_equations()
    return qs, lm.mass_matrix, lm.forcing


VARIANTS = ["angle", "angle-cushion"]


@functools.cache
def compiled_pair(variant):
    """Our M(q), forcing and LagrangesMethod's, compiled in (state, parameters)."""
    model = scissor(variant)
    qs, M_lm, F_lm = lagranges_method(variant)
    t = me.dynamicsymbols._t
    sub = {}
    for qi, c in zip(qs, model.coordinates):
        sub[qi.diff(t)] = c.rate
        sub[qi] = c.symbol
    M_lm, F_lm = (me.msubs(x, sub) for x in (M_lm, F_lm))
    state = list(model.q) + list(model.qd)
    params = [sp.Symbol(n, real=True) for n in NAMES]
    ours = sp.lambdify([state, params], [model.mass_matrix, model.forcing], "numpy")
    theirs = sp.lambdify([state, params], [M_lm, F_lm], "numpy")
    return model.dof, ours, theirs


@pytest.mark.parametrize("seed", [1, 2, 3], ids=["seed1", "seed2", "seed3"])
@pytest.mark.parametrize("variant", VARIANTS, ids=VARIANTS)
def test_scissor_equations_match_lagranges_method(variant, seed):
    """M(q) and the forcing equal sympy.physics.mechanics' at a random state and parameter set (1e-12)."""
    dof, ours, theirs = compiled_pair(variant)
    rng = np.random.default_rng(seed)
    p = np.array([VALUES[n] for n in NAMES]) * rng.uniform(0.8, 1.2, len(NAMES))
    x = np.concatenate([rng.uniform(0.2, 1.1, 1), rng.uniform(-0.05, 0.05, dof - 1), rng.normal(0, 2, dof)])
    (M1, F1), (M2, F2) = ours(x, p), theirs(x, p)
    assert np.max(np.abs(np.asarray(F2))) > 1.0  # the state loads the seat: a real comparison
    assert np.allclose(M1, M2, rtol=1e-12, atol=1e-12 * np.max(np.abs(M2)))
    assert np.allclose(F1, F2, rtol=1e-12, atol=1e-12 * np.max(np.abs(F2)))


def seat_load(z):
    """Closed form by virtual work: the seat's load (N, seat and operator) that holds it at height z.

    (ms + mo) g dz + 2 ma g d(z/2) + k (l - Lf) dl = 0 for a virtual dz, with l the spring's length:
    l = |A_b - P|, dl/dth = b (xp sin th - zp cos th) / l, dz/dth = L cos th.
    """
    v = VALUES
    th = np.arcsin(z / v["L"])
    ax, az = v["b"] * np.cos(th), v["b"] * np.sin(th)
    length = np.hypot(ax - v["xp"], az - v["zp"])
    dl = v["b"] * (v["xp"] * np.sin(th) - v["zp"] * np.cos(th)) / length
    return -v["k"] * (length - v["Lf"]) * dl / (v["L"] * np.cos(th)) - v["ma"] * v["g"]


HEIGHTS = [0.12, 0.19, 0.27, 0.36]
SCISSOR_1DOF = ["angle", "height"]


@pytest.mark.parametrize("z", HEIGHTS, ids=[f"z{h}" for h in HEIGHTS])
def test_scissor_on_a_cushion_carries_the_same_load(z):
    """With the operator on a cushion (2 DOF), the target height trades the arm angle for the operator's
    mass while the cushion coordinate stays free: the seat load is the same closed form, and the cushion
    is compressed by the operator's weight, zc = -mo g / kc (1e-10)."""
    model = scissor("angle-cushion")
    eq = solve_equilibrium(model, VALUES, target={"th": math.asin(z / VALUES["L"])}, adjust=["mo"])
    assert eq.converged, eq.message
    assert (VALUES["ms"] + eq.adjusted["mo"]) * VALUES["g"] == pytest.approx(seat_load(z), rel=1e-10)
    assert eq.coordinates["zc"] == pytest.approx(-eq.adjusted["mo"] * VALUES["g"] / VALUES["kc"], rel=1e-10)


@pytest.mark.parametrize("z", HEIGHTS, ids=[f"z{h}" for h in HEIGHTS])
@pytest.mark.parametrize("variant", SCISSOR_1DOF, ids=SCISSOR_1DOF)
def test_scissor_load_deflection_curve_by_virtual_work(variant, z):
    """The operator's mass found (adjusted) for the seat at height z matches the closed-form load (1e-10)."""
    model = scissor(variant)
    target = {"th": math.asin(z / VALUES["L"])} if variant == "angle" else {"z": z}
    eq = solve_equilibrium(model, VALUES, target=target, adjust=["mo"])
    assert eq.converged, eq.message
    load = (VALUES["ms"] + eq.adjusted["mo"]) * VALUES["g"]
    assert load == pytest.approx(seat_load(z), rel=1e-10)


@pytest.mark.parametrize("z", HEIGHTS, ids=[f"z{h}" for h in HEIGHTS])
@pytest.mark.parametrize("variant", SCISSOR_1DOF, ids=SCISSOR_1DOF)
def test_scissor_tangent_stiffness_is_the_slope_of_the_curve(variant, z):
    """Tangent K at the equilibrium, per metre of seat travel, equals -dF/dz of the closed form (1e-6)."""
    model = scissor(variant)
    target = {"th": math.asin(z / VALUES["L"])} if variant == "angle" else {"z": z}
    eq = solve_equilibrium(model, VALUES, target=target, adjust=["mo"])
    values = {**VALUES, "mo": eq.adjusted["mo"]}
    subs = {sp.Symbol(n, real=True): v for n, v in values.items()}
    K = float(model.tangent(at=target).K[0, 0].xreplace(subs))
    dz = VALUES["L"] * math.cos(target["th"]) if variant == "angle" else 1.0  # dz/dq
    h = 1e-5
    slope = -(seat_load(z + h) - seat_load(z - h)) / (2 * h)
    assert K / dz**2 == pytest.approx(slope, rel=1e-6)


@pytest.mark.parametrize("variant", VARIANTS + ["height"], ids=VARIANTS + ["height"])
def test_equilibrium_residual_vanishes_at_the_solved_operating_point(variant):
    """Newton from the reference configuration: the residual, evaluated independently, is zero there."""
    model = scissor(variant)
    eq = solve_equilibrium(model, VALUES)
    assert eq.converged, eq.message
    subs = {sp.Symbol(n, real=True): v for n, v in VALUES.items()}
    subs.update({c.symbol: eq.coordinates[c.name] for c in model.coordinates})
    residual = [float(r.xreplace(subs)) for r in model.static_residual]
    weight = (VALUES["ms"] + VALUES["mo"]) * VALUES["g"]
    assert max(abs(r) for r in residual) < 1e-9 * weight
    assert "static equilibrium at" in eq.message


def test_ride_height_adjustment_by_the_free_length_puts_the_seat_at_mid_travel():
    """Adjusting the spring's free length for the seat at mid-travel: the closed form of the geometry (1e-10)."""
    model = scissor("height")
    mid = 0.5 * (0.12 + 0.36)
    eq = solve_equilibrium(model, VALUES, target={"z": mid}, adjust=["Lf"])
    assert eq.converged, eq.message
    v = VALUES
    th = math.asin(mid / v["L"])
    ax, az = v["b"] * math.cos(th), v["b"] * math.sin(th)
    length = math.hypot(ax - v["xp"], az - v["zp"])
    dl = v["b"] * (v["xp"] * math.sin(th) - v["zp"] * math.cos(th)) / length
    weight = (v["ms"] + v["mo"] + v["ma"]) * v["g"]
    # k (l - Lf) dl/dth + W L cos th = 0
    assert eq.adjusted["Lf"] == pytest.approx(length + weight * v["L"] * math.cos(th) / (v["k"] * dl), rel=1e-10)
    assert eq.coordinates["z"] == mid


OVERLOADS = [("heavy-operator", {"mo": 2000.0}), ("weak-spring", {"k": 500.0})]


@pytest.mark.parametrize("change", [c[1] for c in OVERLOADS], ids=[c[0] for c in OVERLOADS])
def test_no_equilibrium_within_the_travel_is_a_result_with_a_message(change):
    """A load the spring cannot carry within the travel: status 'no-equilibrium', the travel named."""
    model = scissor("angle")
    eq = solve_equilibrium(model, {**VALUES, **change}, bounds={"th": (0.2, 0.8)})
    assert eq.status == "no-equilibrium"
    assert "th in [0.2, 0.8]" in eq.message


BAD_CALLS = [
    ("unknown-parameter", dict(values={**VALUES, "kk": 1.0}), "unknown parameter 'kk'"),
    ("missing-parameter", dict(values={n: v for n, v in VALUES.items() if n != "k"}), "parameter 'k' has no value"),
    ("bounds-of-nothing", dict(values=VALUES, bounds={"zz": (0, 1)}), "'zz' is not a coordinate"),
]


@pytest.mark.parametrize("kwargs, message", [c[1:] for c in BAD_CALLS], ids=[c[0] for c in BAD_CALLS])
def test_equilibrium_refuses_invalid_input(kwargs, message):
    from symride.errors import ParameterError

    with pytest.raises(ParameterError, match=message):
        solve_equilibrium(scissor("angle"), kwargs.pop("values"), **kwargs)


BAD_PROBLEMS = [
    (
        "target-not-a-coordinate",
        dict(target={"thh": 0.3}, adjust=["mo"]),
        "target 'thh' is not a coordinate.*did you mean th",
    ),
    ("adjust-unknown", dict(target={"th": 0.3}, adjust=["m0"]), "adjusted 'm0' is not a primary parameter"),
    ("unpaired", dict(target={"th": 0.3}, adjust=[]), "1 target.* need as many adjusted parameters, got 0"),
    ("adjust-without-effect", dict(target={"th": 0.3}, adjust=["c"]), "adjusted parameter c does not enter"),
]


@pytest.mark.parametrize("kwargs, message", [c[1:] for c in BAD_PROBLEMS], ids=[c[0] for c in BAD_PROBLEMS])
def test_equilibrium_problem_names_what_is_wrong(kwargs, message):
    with pytest.raises(ModelError, match=message):
        scissor("angle").equilibrium(**kwargs)


# ------------------------------------------------------------- an inclined spring on a sliding mass
# A mass slides along x; a spring of reference length Lc runs from the fixed origin to the mass at the
# angle alpha to the slide, with free length Lf, so it carries the tension P = k (Lc - Lf) at x = 0.
# Its tangent stiffness along the slide is k cos^2(alpha) + (P / Lc) sin^2(alpha).
INCLINED = [
    ("flat-unloaded", 0.0, 0.0),
    ("30deg-tension", math.radians(30), 0.04),
    ("60deg-compression", math.radians(60), -0.05),
    ("90deg-tension", math.radians(89.9), 0.03),
    ("120deg-tension", math.radians(120), 0.02),
]


def inclined_spring(with_input: bool = False) -> MechanicalModel:
    x, al, Lc, kk, Lff, m, cd = (sp.Symbol(n, real=True) for n in ("x", "alpha", "Lc", "k", "Lf", "m", "c"))
    inputs = [Coordinate("x0")] if with_input else []
    anchor = Point("anchor", (sp.Symbol("x0", real=True) if with_input else 0, 0))
    mass = Point("mass", (Lc * sp.cos(al) + x, Lc * sp.sin(al)))
    params = [
        Parameter("alpha", "angle"),
        Parameter("Lc", "length"),
        Parameter("k", "stiffness"),
        Parameter("Lf", "length"),
        Parameter("m", "mass"),
        Parameter("c", "damping"),
    ]
    return MechanicalModel(
        "inclined",
        [Coordinate("x")],
        inputs,
        params,
        [Body("slider", mass=m, translation=[x])],
        [DistanceLink("spring", anchor, mass, [Spring(k=kk), ViscousDamper(c=cd)], free_length=Lff)],
    )


@pytest.mark.parametrize("alpha, stretch", [c[1:] for c in INCLINED], ids=[c[0] for c in INCLINED])
def test_tangent_stiffness_of_a_preloaded_inclined_spring_has_the_geometric_term(alpha, stretch):
    model = inclined_spring(with_input=True)
    v = {"alpha": alpha, "Lc": 0.25, "k": 15000.0, "Lf": 0.25 - stretch, "m": 10.0, "c": 700.0}
    subs = {sp.Symbol(n, real=True): val for n, val in v.items()}
    tangent = model.tangent()
    K = float(tangent.K[0, 0].xreplace(subs))
    P = v["k"] * stretch
    closed = v["k"] * math.cos(alpha) ** 2 + P / v["Lc"] * math.sin(alpha) ** 2
    assert K == pytest.approx(closed, rel=1e-12, abs=1e-9 * v["k"])
    # the anchor moving along the slide deflects the spring as the mass moving back: Kf = K
    assert float(tangent.Kf[0, 0].xreplace(subs)) == pytest.approx(closed, rel=1e-12, abs=1e-9 * v["k"])
    # a damper along the same line has no geometric term at rest: C = Cf = c cos^2(alpha)
    for name in ("C", "Cf"):
        assert float(getattr(tangent, name)[0, 0].xreplace(subs)) == pytest.approx(
            v["c"] * math.cos(alpha) ** 2, rel=1e-12, abs=1e-9 * v["c"]
        )
    # and the preload is a static force on the mass at the reference: P cos(alpha) along the slide
    at_rest = {**subs, sp.Symbol("x", real=True): 0.0}
    assert float(model.static_residual[0].xreplace(at_rest)) == pytest.approx(P * math.cos(alpha), rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("seed", [4, 5], ids=["seed4", "seed5"])
@pytest.mark.parametrize("variant", VARIANTS + ["height"], ids=VARIANTS + ["height"])
def test_power_balance_of_the_equations(variant, seed):
    """Along the equations' motion (base at rest), d(T + V)/dt = -2 D: the inertia, gravity, spring and
    damper terms are the energies' own (a derivation error breaks it), at a random state (1e-10)."""
    model = scissor(variant)
    state = list(model.q) + list(model.qd)
    params = [sp.Symbol(n, real=True) for n in NAMES]
    energy = model.kinetic_energy + model.potential_energy
    grad_q = [sp.diff(energy, s) for s in model.q]
    grad_v = [sp.diff(energy, s) for s in model.qd]
    f = sp.lambdify([state, params], [model.mass_matrix, model.forcing, grad_q, grad_v, model.dissipation], "numpy")
    rng = np.random.default_rng(seed)
    p = np.array([VALUES[n] for n in NAMES]) * rng.uniform(0.8, 1.2, len(NAMES))
    first = rng.uniform(0.2, 1.1) if variant.startswith("angle") else rng.uniform(0.1, 0.4)
    x = np.concatenate([[first], rng.uniform(-0.05, 0.05, model.dof - 1), rng.normal(0, 2, model.dof)])
    M, F, gq, gv, D = f(x, p)
    qdd = np.linalg.solve(np.asarray(M, dtype=float), np.asarray(F, dtype=float).reshape(-1))
    power = np.dot(np.asarray(gq, dtype=float), x[model.dof :]) + np.dot(np.asarray(gv, dtype=float), qdd)
    scale = np.abs(np.asarray(gq, dtype=float) * x[model.dof :]).sum() + 2 * abs(D)
    assert abs(D) > 0 and abs(power + 2 * D) < 1e-10 * scale


@pytest.mark.parametrize("variant", VARIANTS + ["height"], ids=VARIANTS + ["height"])
def test_equilibrium_started_at_the_solution_stays_there(variant):
    """From the solved point (forces of kN, a residual at their rounding level), Newton converges at once."""
    model = scissor(variant)
    first = solve_equilibrium(model, VALUES)
    again = solve_equilibrium(model, VALUES, guess=first.coordinates)
    assert again.converged and again.iterations <= 1, again.message
    assert again.coordinates == pytest.approx(first.coordinates, rel=1e-12, abs=1e-15)
