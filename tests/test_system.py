"""The symbolic model: construction-time validation and Lagrange's equations."""

import pytest
import sympy as sp
from sympy.physics import mechanics as me

from symride.errors import ModelError
from symride.symbolic import (
    Body,
    Coordinate,
    CoulombFriction,
    LimitStop,
    Link,
    OrificeDamper,
    Parameter,
    SemiActiveDamper,
    Spring,
    SymbolicModel,
    ViscousDamper,
)

m1, m2, k1, k2, c1, F, Cv, Ks, d, off = (
    sp.Symbol(n, real=True) for n in ("m1", "m2", "k1", "k2", "c1", "F", "Cv", "Ks", "d", "off")
)
x1, x2, x0 = (sp.Symbol(n, real=True) for n in ("x1", "x2", "x0"))
PARAMS = [
    Parameter("m1", "mass"),
    Parameter("m2", "mass"),
    Parameter("k1", "stiffness"),
    Parameter("k2", "stiffness"),
    Parameter("c1", "damping"),
    Parameter("F", "force"),
    Parameter("Cv", "orifice"),
    Parameter("Ks", "stiffness"),
    Parameter("d", "travel"),
    Parameter("off", "fraction"),
]
COORDS = [Coordinate("x1"), Coordinate("x2")]
INPUTS = [Coordinate("x0")]


def two_dof(bodies=None, links=None, **kw):
    bodies = bodies or [Body("a", mass=m1, translation=[x1]), Body("b", mass=m2, translation=[x2])]
    links = links or [
        Link("lower", x1 - x0, [Spring(k=k1), ViscousDamper(c=c1)]),
        Link("upper", x2 - x1, [Spring(k=k2)]),
    ]
    return SymbolicModel(
        "two",
        kw.pop("coordinates", COORDS),
        kw.pop("inputs", INPUTS),
        kw.pop("parameters", PARAMS),
        bodies,
        links,
        **kw,
    )


def test_two_dof_chain_matrices():
    model = two_dof()
    assert model.M == sp.diag(m1, m2)
    assert model.K == sp.Matrix([[k1 + k2, -k2], [-k2, k2]])
    assert model.C == sp.Matrix([[c1, 0], [0, 0]])
    assert model.Kf == sp.Matrix([[k1], [0]]) and model.Cf == sp.Matrix([[c1], [0]])


def test_matrices_are_symmetric_for_every_bundled_model(models):
    for model in models.values():
        for name in ("M", "C", "K"):
            mat = getattr(model, name)
            assert sp.simplify(mat - mat.T) == sp.zeros(*mat.shape), (model.name, name)


@pytest.mark.parametrize("name", ["cab_seat_bounce_roll", "seat_pitch", "seat_roll"])
def test_termwise_lagrange_equals_differentiating_the_energies(models, name):
    sym = models[name].symbolic
    accel = dict(zip(sym.qd, sym.qdd))
    rows = [
        sp.diff(sym.T, qdi).xreplace(accel) + sp.diff(sym.D, qdi) + sp.diff(sym.V, qi) for qi, qdi in zip(sym.q, sym.qd)
    ]
    assert sp.expand(sp.Matrix(rows) - sym.linear_equations) == sp.zeros(sym.dof, 1)
    jac = sp.Matrix(rows).jacobian(list(sym.q))
    assert sp.expand(jac - sym.K) == sp.zeros(sym.dof, sym.dof)


def test_energy_functions_reproduce_the_matrices():
    model = two_dof()
    qd = sp.Matrix(model.qd)
    assert sp.expand(model.T - (qd.T * model.M * qd)[0] / 2) == 0
    assert (
        sp.expand(
            model.D
            - (sp.Matrix([model.qd[0] - model.q0d[0]]).T * sp.Matrix([[c1]]) * sp.Matrix([model.qd[0] - model.q0d[0]]))[
                0
            ]
            / 2
        )
        == 0
    )


def test_lagrange_agrees_with_sympy_mechanics_lagranges_method():
    """Same derivation through sympy.physics.mechanics on a coupled 2-DOF (pitch-bounce) model."""
    z, th = me.dynamicsymbols("z th")
    z0 = me.dynamicsymbols("z0")
    m, J, ka, kb, ca, a, b = sp.symbols("m J ka kb ca a b", real=True)
    t = me.dynamicsymbols._t
    zd, thd = z.diff(t), th.diff(t)
    d1 = z + a * th - z0
    d2 = z - b * th - z0
    L = m * zd**2 / 2 + J * thd**2 / 2 - ka * d1**2 / 2 - kb * d2**2 / 2
    lm = me.LagrangesMethod(L, [z, th], forcelist=None, frame=None)
    lm.form_lagranges_equations()
    # dissipation by hand: -dD/dq'
    D = ca * d1.diff(t) ** 2 / 2
    eqs = lm.eom + sp.Matrix([D.diff(zd), D.diff(thd)])
    ours = SymbolicModel(
        "pb",
        [Coordinate("z"), Coordinate("th", "rotation")],
        [Coordinate("z0")],
        [
            Parameter(n, q)
            for n, q in (
                ("m", "mass"),
                ("J", "inertia"),
                ("ka", "stiffness"),
                ("kb", "stiffness"),
                ("ca", "damping"),
                ("a", "length"),
                ("b", "length"),
            )
        ],
        [
            Body(
                "body",
                mass=sp.Symbol("m", real=True),
                translation=[sp.Symbol("z", real=True)],
                rotation=[(sp.Symbol("J", real=True), sp.Symbol("th", real=True))],
            )
        ],
        [
            Link(
                "front",
                sp.Symbol("z", real=True)
                + sp.Symbol("a", real=True) * sp.Symbol("th", real=True)
                - sp.Symbol("z0", real=True),
                [Spring(k=sp.Symbol("ka", real=True)), ViscousDamper(c=sp.Symbol("ca", real=True))],
            ),
            Link(
                "rear",
                sp.Symbol("z", real=True)
                - sp.Symbol("b", real=True) * sp.Symbol("th", real=True)
                - sp.Symbol("z0", real=True),
                [Spring(k=sp.Symbol("kb", real=True))],
            ),
        ],
    )
    to_ours = {
        z.diff(t, 2): ours.qdd[0],
        th.diff(t, 2): ours.qdd[1],
        zd: ours.qd[0],
        thd: ours.qd[1],
        z0.diff(t): ours.q0d[0],
        z: ours.q[0],
        th: ours.q[1],
        z0: ours.q0[0],
    }
    sym = {s: sp.Symbol(s.name, real=True) for s in (m, J, ka, kb, ca, a, b)}
    theirs = eqs.subs(to_ours).xreplace(sym)
    assert sp.simplify(theirs - ours.linear_equations) == sp.zeros(2, 1)


def test_nonlinear_laws_enter_as_generalized_forces_only():
    model = two_dof(
        links=[
            Link(
                "lower", x1 - x0, [Spring(k=k1), CoulombFriction(F=F), OrificeDamper(Cv=Cv), LimitStop(Ks=Ks, travel=d)]
            ),
            Link("upper", x2 - x1, [Spring(k=k2), SemiActiveDamper(c_on=Cv, off_fraction=off)]),
        ]
    )
    assert model.C == sp.zeros(2)
    kinds = [(l.name, law.kind) for l, law in model.nonlinear_elements]
    assert kinds == [("lower", "coulomb"), ("lower", "orifice"), ("lower", "stop"), ("upper", "semiactive")]
    v = model.qd[0] - model.q0d[0]
    f_lower = F * sp.sign(v) + Cv * sp.Abs(v) * v + LimitStop(Ks=Ks, travel=d).force(x1 - x0, v)
    u = sp.Symbol("u", real=True)
    f_upper = Cv * u * sp.Abs(model.qd[1] - model.qd[0]) * (model.qd[1] - model.qd[0])
    assert sp.simplify(model.nonlinear_forces[0] - (-f_lower + f_upper)) == 0
    assert sp.simplify(model.nonlinear_forces[1] - (-f_upper)) == 0


def test_limit_stop_force_law():
    law = LimitStop(Ks=Ks, travel=d)
    dd = sp.Symbol("dd", real=True)
    f = law.force(dd, 0)
    assert f.subs({Ks: 1000, d: 0.1, dd: 0.04}) == 0
    assert sp.nsimplify(f.subs({Ks: 1000, d: 0.1, dd: 0.07})) == 20
    assert sp.nsimplify(f.subs({Ks: 1000, d: 0.1, dd: -0.07})) == -20


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"links": [Link("lower", x1 - sp.Symbol("y9", real=True), [Spring(k=k1)])]}, "unknown symbol"),
        ({"links": [Link("lower", x1 * x2, [Spring(k=k1)])]}, "not linear"),
        ({"links": [Link("lower", sp.sin(x1), [Spring(k=k1)])]}, "not linear"),
        ({"links": [Link("lower", x1 - x1, [Spring(k=k1)])]}, "identically zero"),
        ({"links": [Link("lower", x1 - x0 + k1, [Spring(k=k1)])]}, "constant term"),
        ({"links": [Link("lower", x1 - x0, [])]}, "no force law"),
        ({"links": [Link("lower", x1 - x0, [Spring(k=x1)])]}, "coefficient may use parameters only"),
        ({"links": [Link("lower", x1 - x0, [Spring(k=c1)])]}, "should be a stiffness"),
        ({"bodies": [Body("a", mass=m1, translation=[x1])]}, "x2: has no inertia"),
        (
            {"bodies": [Body("a", mass=m1, translation=[x1 - x0]), Body("b", mass=m2, translation=[x2])]},
            "in coordinates or, prescribed, in inputs only",
        ),
        ({"coordinates": [Coordinate("x1"), Coordinate("x1")]}, "duplicate name"),
        ({"parameters": PARAMS + [Parameter("m1", "mass")]}, "duplicate name"),
        ({"parameters": PARAMS + [Parameter("bad name", "mass")]}, "not a valid name"),
        (
            {
                "parameters": PARAMS
                + [
                    Parameter("J1", "inertia", expr=sp.Symbol("J2", real=True)),
                    Parameter("J2", "inertia", expr=sp.Symbol("J1", real=True)),
                ]
            },
            "cycle",
        ),
        ({"coordinates": [Coordinate("x1", "angle"), Coordinate("x2")]}, "'translation' or 'rotation'"),
    ],
    ids=[
        "unknown-symbol",
        "bilinear",
        "sine",
        "zero",
        "offset",
        "no-law",
        "coordinate-coefficient",
        "wrong-quantity",
        "no-inertia",
        "body-moves-with-input",
        "duplicate-coordinate",
        "duplicate-parameter",
        "bad-name",
        "derived-cycle",
        "coordinate-quantity",
    ],
)
def test_invalid_models_are_rejected(kwargs, message):
    with pytest.raises(ModelError, match=message):
        two_dof(**kwargs)


def test_all_problems_reported_together():
    with pytest.raises(ModelError) as info:
        two_dof(links=[Link("lower", x1 * x2, [Spring(k=k1)]), Link("upper", x2 - x2, [Spring(k=c1)])])
    assert len(info.value.problems) == 3
    assert [loc[:2] for loc in info.value.locations] == [("links", "lower"), ("links", "upper"), ("links", "upper")]
