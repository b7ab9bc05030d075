"""Nonlinear kinematics: points, distance links, and the validation of smooth kinematic expressions."""

import math

import pytest
import sympy as sp

from symride.errors import ModelError
from symride.symbolic import Body, Coordinate, CoulombFriction, Link, Output, Parameter, Spring, ViscousDamper
from symride.symbolic.kinematics import DistanceLink, Point, distance, nonsmooth_parts, rate_of
from symride.symbolic.mechanics import MechanicalModel

th, x, x0 = (sp.Symbol(n, real=True) for n in ("th", "x", "x0"))
L, a, k, c, m, J, g, Lf, F = (sp.Symbol(n, real=True) for n in ("L", "a", "k", "c", "m", "J", "g", "Lf", "F"))
PARAMS = [
    Parameter("L", "length"),
    Parameter("a", "length"),
    Parameter("k", "stiffness"),
    Parameter("c", "damping"),
    Parameter("m", "mass"),
    Parameter("J", "inertia"),
    Parameter("g", "acceleration"),
    Parameter("Lf", "length"),
    Parameter("F", "force"),
]


def lever(**kw):
    """A lever of length L turning by th about a fixed pivot, a spring from the fixed point (a, 0) to its tip."""
    tip = Point("tip", (L * sp.cos(th), L * sp.sin(th)))
    base = Point("base", (a, 0))
    args = dict(
        coordinates=[Coordinate("th", "rotation")],
        inputs=[],
        parameters=PARAMS,
        bodies=[Body("lever", mass=m, translation=[L / 2 * sp.cos(th), L / 2 * sp.sin(th)], rotation=[(J, th)])],
        links=[DistanceLink("spring", base, tip, [Spring(k=k), ViscousDamper(c=c)])],
        gravity=[0, -g],
        reference={"th": sp.pi / 4},
    )
    args.update(kw)
    return MechanicalModel(
        "lever",
        args.pop("coordinates"),
        args.pop("inputs"),
        args.pop("parameters"),
        args.pop("bodies"),
        args.pop("links"),
        **args,
    )


def test_distance_is_the_euclidean_norm():
    d = distance(Point("a", (1, 2, 3)), Point("b", (1 + x, 2, 3)))
    assert sp.simplify(d - sp.Abs(x)) == 0


def test_distance_refuses_points_of_different_spaces():
    with pytest.raises(ValueError, match="not in the same space"):
        distance(Point("a", (0, 0)), Point("b", (0, 0, 1)))


@pytest.mark.parametrize("position", ["x", 3.0, ()], ids=["text", "number", "empty"])
def test_point_refuses_a_position_that_is_not_a_sequence_of_expressions(position):
    with pytest.raises(TypeError, match="point 'p'"):
        Point("p", position)


def test_distance_link_without_free_length_is_unstressed_at_the_reference():
    model = lever()
    spring = model.links[0]
    assert sp.simplify(spring.deflection.xreplace({th: sp.pi / 4})) == 0
    assert "Lf" not in str(spring.deflection)


def test_distance_link_with_a_free_length_carries_an_explicit_preload():
    base, tip = Point("base", (a, 0)), Point("tip", (L * sp.cos(th), L * sp.sin(th)))
    model = lever(links=[DistanceLink("spring", base, tip, [Spring(k=k)], free_length=Lf)])
    at_ref = sp.simplify(model.links[0].deflection.xreplace({th: sp.pi / 4}))
    assert sp.simplify(at_ref - (sp.sqrt((L * sp.sqrt(2) / 2 - a) ** 2 + L**2 / 2) - Lf)) == 0


def test_rate_is_the_chain_rule():
    w = sp.Symbol("w", real=True)
    assert sp.simplify(rate_of(sp.sqrt(L**2 - x**2), {x: w}) + x * w / sp.sqrt(L**2 - x**2)) == 0


def test_nonsmooth_parts_are_found_inside_expressions():
    assert nonsmooth_parts(sp.sin(sp.Abs(x)) + sp.Max(x, 0)) == [sp.Abs(x), sp.Max(0, x)]


BAD = [
    (
        "unknown-symbol-with-hint",
        dict(bodies=[Body("lever", mass=m, translation=[sp.Symbol("LL", real=True) * sp.cos(th)])], gravity=[]),
        r"bodies\.lever\.translation\[0\]: unknown symbol\(s\) LL; did you mean L or Lf\?",
    ),
    (
        "not-smooth",
        dict(bodies=[Body("lever", mass=m, translation=[L * sp.Abs(sp.sin(th))])], gravity=[]),
        r"is not smooth in the coordinates \(Abs\(sin\(th\)\)\)",
    ),
    (
        "trig-of-a-length",
        dict(bodies=[Body("lever", mass=m, translation=[L * sp.sin(L)])], gravity=[]),
        r"translation\[0\]: .*takes sin of m",
    ),
    (
        "translation-not-a-length",
        dict(bodies=[Body("lever", mass=m, translation=[sp.cos(th)])], gravity=[]),
        r"translation should be a translation \(m\), but cos\(th\)",
    ),
    (
        "point-not-a-length",
        dict(links=[DistanceLink("spring", Point("base", (a, 0)), Point("tip", (th, L)), [Spring(k=k)])]),
        r"points\.tip\.position\[0\]: point coordinate should be a translation",
    ),
    (
        "free-length-not-a-length",
        dict(
            links=[
                DistanceLink(
                    "spring", Point("base", (a, 0)), Point("tip", (L * sp.cos(th), L)), [Spring(k=k)], free_length=k
                )
            ]
        ),
        r"links\.spring\.free_length: free length should be a length",
    ),
    (
        "law-coefficient-dimension",
        dict(links=[DistanceLink("spring", Point("base", (a, 0)), Point("tip", (L * sp.cos(th), L)), [Spring(k=c)])]),
        r"spring coefficient k on this translational link should be a stiffness",
    ),
    (
        "deflection-neither-length-nor-angle",
        dict(links=[Link("spring", k * th, [Spring(k=k)])]),
        r"deflection: .* is neither a length \(m\) nor an angle",
    ),
    (
        "gravity-axes",
        dict(bodies=[Body("lever", mass=m, translation=[L * sp.sin(th)])]),
        r"has 1 translation component\(s\) but gravity has 2",
    ),
    ("gravity-not-an-acceleration", dict(gravity=[0, -L]), r"gravity\.1: gravity should be an acceleration"),
    (
        "reference-unknown-coordinate",
        dict(reference={"tth": 0.3}),
        r"reference\.tth: is not a coordinate or input; did you mean th\? \(valid: th\)",
    ),
    (
        "mixed-motion",
        dict(
            inputs=[Coordinate("x0")], bodies=[Body("lever", mass=m, translation=[L * sp.cos(th) + x0, L])], gravity=[]
        ),
        r"moves with input\(s\) x0 and coordinate\(s\) th",
    ),
    (
        "points-of-different-spaces",
        dict(
            links=[DistanceLink("spring", Point("base", (a, 0, 0)), Point("tip", (L * sp.cos(th), L)), [Spring(k=k)])]
        ),
        r"points have different numbers of components",
    ),
    (
        "same-name-different-points",
        dict(
            links=[
                DistanceLink("s1", Point("p", (a, 0)), Point("tip", (L * sp.cos(th), L)), [Spring(k=k)]),
                DistanceLink("s2", Point("p", (0, a)), Point("tip", (L * sp.cos(th), L)), [Spring(k=k)]),
            ]
        ),
        r"point 'p' differs from the point of that name",
    ),
    (
        "coincident-points",
        dict(
            links=[
                DistanceLink(
                    "spring",
                    Point("base", (L * sp.cos(sp.pi / 4), L * sp.sin(sp.pi / 4))),
                    Point("tip", (L * sp.cos(th), L * sp.sin(th))),
                    [Spring(k=k)],
                )
            ]
        ),
        r"links\.spring: its points 'base' and 'tip' coincide at the reference configuration",
    ),
    (
        "dead-point",
        dict(
            links=[
                DistanceLink(
                    "spring", Point("base", (0, 0)), Point("tip", (L * sp.cos(th), L * sp.sin(th))), [Spring(k=k)]
                )
            ]
        ),
        r"links\.spring: dead point: the deflection does not change to first order",
    ),
    (
        "no-inertia-at-reference",
        dict(
            bodies=[Body("lever", mass=m, translation=[L * (th - sp.sin(th)), L * (1 - sp.cos(th))])],
            links=[Link("spring", L * th, [Spring(k=k)])],
            reference={"th": 0},
            gravity=[],
        ),
        r"coordinates\.th: has no inertia at the reference configuration",
    ),
    (
        "not-moving-link",
        dict(links=[DistanceLink("spring", Point("base", (a, 0)), Point("tip", (L, L)), [Spring(k=k)])]),
        r"deflection: does not move with the coordinates or inputs",
    ),
    ("output-not-smooth", dict(outputs=[Output("height", sp.sign(th) * L)]), r"outputs\.height: is not smooth"),
]


@pytest.mark.parametrize("kwargs, message", [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_each_problem_is_named_with_its_location(kwargs, message):
    with pytest.raises(ModelError, match=message):
        lever(**kwargs)


def test_every_problem_is_collected_into_one_error():
    with pytest.raises(ModelError) as info:
        lever(
            bodies=[Body("lever", mass=m, translation=[sp.Symbol("LL", real=True) * sp.cos(th), sp.Abs(th) * L])],
            gravity=[0, -L],
            reference={"theta": 0},
        )
    text = str(info.value)
    assert "unknown symbol(s) LL" in text and "is not smooth" in text
    assert "gravity should be an acceleration" in text and "reference.theta" in text
    assert len(info.value.locations) >= 4


def test_nonlinear_laws_stay_nonlinear_forces_along_the_deflection():
    """A Coulomb law on a distance link: Q_nl = -(dl/dth) F sgn(dl/dt), and no part of it in the tangent K."""
    tip, base = Point("tip", (L * sp.cos(th), L * sp.sin(th))), Point("base", (a, 0))
    model = lever(links=[DistanceLink("strut", base, tip, [Spring(k=k), CoulombFriction(F=F)])], gravity=[])
    length = distance(base, tip)
    dl = sp.diff(length, th)
    rate = model.coordinates[0].rate
    assert sp.simplify(model.nonlinear_forces[0] + dl * F * sp.sign(dl * rate)) == 0
    assert not model.tangent().K.has(F)
    assert sp.simplify(model.tangent().G[0, 0] - dl.xreplace({th: sp.pi / 4})) == 0


GEOMETRY = [
    ("regular", {"th": 0.7}, None),
    ("coincident", {"th": 0.0}, "its points coincide"),
    ("dead-point", {"th": math.pi}, "dead point at th = 3.14159"),
]


@pytest.mark.parametrize("at, message", [c[1:] for c in GEOMETRY], ids=[c[0] for c in GEOMETRY])
def test_geometry_problems_at_a_configuration(at, message):
    """The spring from the fixed point (L, 0) to the tip: its points meet at th = 0, and at th = pi the
    spring lies along the lever (dl/dth = 0): a dead point."""
    model = lever(
        links=[
            DistanceLink("spring", Point("base", (L, 0)), Point("tip", (L * sp.cos(th), L * sp.sin(th))), [Spring(k=k)])
        ]
    )
    problems = model.geometry_problems(
        {"L": 0.4, "a": 0.1, "k": 1e4, "c": 1.0, "m": 2.0, "J": 0.05, "g": 9.81, "Lf": 0.3, "F": 10.0}, at
    )
    if message is None:
        assert problems == []
    else:
        assert any(message in p for p in problems), problems
