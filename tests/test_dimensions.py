"""Dimensions of model expressions: every coefficient, mass, deflection and derived parameter is checked."""

import pytest
import sympy as sp

import symride
from symride.symbolic.dimensions import (
    QUANTITY_DIMENSIONS,
    DimensionError,
    describe,
    dimension_of,
    dimension_of_quantity,
)
from symride.symbolic.quantities import QUANTITIES


def test_every_quantity_has_a_dimension_matching_its_unit():
    assert set(QUANTITY_DIMENSIONS) == set(QUANTITIES)
    units = {
        "kg": {"mass": 1},
        "N/m": {"mass": 1, "time": -2},
        "N s/m": {"mass": 1, "time": -1},
        "N s^2/m^2": {"mass": 1, "length": -1},
        "N": {"mass": 1, "length": 1, "time": -2},
        "N m": {"mass": 1, "length": 2, "time": -2},
        "m": {"length": 1},
        "kg m^2": {"mass": 1, "length": 2},
        "N m/rad": {"mass": 1, "length": 2, "time": -2},
        "N m s/rad": {"mass": 1, "length": 2, "time": -1},
        "N m s^2/rad^2": {"mass": 1, "length": 2},
        "rad": {},
        "1": {},
        "N/m^3": {"mass": 1, "length": -2, "time": -2},
        "N m/rad^3": {"mass": 1, "length": 2, "time": -2},
        "Pa": {"mass": 1, "length": -1, "time": -2},
        "m^2": {"length": 2},
        "m^3": {"length": 3},
        "m/s^2": {"length": 1, "time": -2},
    }
    for name, q in QUANTITIES.items():
        assert dimension_of_quantity(name) == units[q.unit], name


def test_products_powers_and_sums():
    k, b, m = sp.symbols("k b m")
    dims = {k: dimension_of_quantity("stiffness"), b: dimension_of_quantity("length"), m: dimension_of_quantity("mass")}
    assert dimension_of(k * b**2, dims) == dimension_of_quantity("rotational_stiffness")
    assert dimension_of(m * b**2 + m * b * b, dims) == dimension_of_quantity("inertia")
    assert dimension_of(sp.sqrt(k * m), dims) == dimension_of_quantity("damping")
    with pytest.raises(DimensionError, match="adds"):
        dimension_of(k + m, dims)
    with pytest.raises(DimensionError, match="pure number"):
        dimension_of(k + 1, dims)
    with pytest.raises(DimensionError, match="symbolic power"):
        dimension_of(k**b, dims)
    assert describe(dimension_of_quantity("damping")) == "kg/s"


@pytest.mark.parametrize("name", symride.bundled_models())
def test_bundled_models_are_dimensionally_consistent(name):
    symride.load(name)  # validation includes the dimension checks


def _seat(**links):
    b = symride.ModelBuilder("s")
    b.coordinate("z1")
    b.coordinate("th", "rotation")
    b.input("z0")
    for n, q in [
        ("M", "mass"),
        ("J", "inertia"),
        ("K", "stiffness"),
        ("C", "damping"),
        ("a", "length"),
        ("Kt", "rotational_stiffness"),
    ]:
        b.parameter(n, q)
    b.body("seat", mass="M", translation=["z1"], rotation=[["J", "th"]])
    for name, (defl, laws) in links.items():
        b.link(name, defl, **laws)
    b.parameter_set("nominal", {"M": 90.0, "J": 5.0, "K": 8000.0, "C": 300.0, "a": 0.2, "Kt": 100.0})
    return b


@pytest.mark.parametrize(
    ("links", "message"),
    [
        (
            {"l": ("z1 - z0", {"spring": "K", "damper": "K*0.05"})},
            r"damper coefficient c .* should be a damping "
            r"\(N s/m\), but 0\.05\*K is a stiffness \(N/m\)",
        ),
        ({"l": ("z1 - z0", {"spring": "K*a"})}, r"should be a stiffness \(N/m\), but K\*a is a force \(N\)"),
        ({"l": ("z1 - z0 + a*th", {"spring": "K + M"})}, r"adds .* \(K\) to kg \(M\)"),
        ({"l": ("th", {"spring": "K"})}, r"should be a rotational stiffness"),
        ({"l": ("z1 - z0*a", {"spring": "K"})}, r"adds m \(z1\) to m\^2 \(a\*z0\)|not dimensionally consistent"),
    ],
    ids=["damper-as-stiffness", "force-as-stiffness", "sum-of-unlike", "rotational", "deflection"],
)
def test_wrong_dimensions_are_refused(links, message):
    with pytest.raises(symride.ModelError, match=message):
        _seat(th=("th", {"spring": "Kt"}), **links).build()


def test_right_dimensions_pass():
    _seat(l=("z1 - z0 + a*th", {"spring": "K", "damper": "C*1.5"}), t=("th", {"spring": "K*a**2"})).build()


KINEMATIC_FUNCTIONS = [
    ("sin-of-angle", lambda th, b: b * sp.sin(th), {"length": 1}),
    ("sqrt-of-squares", lambda th, b: sp.sqrt(b**2 + (b * sp.cos(th)) ** 2), {"length": 1}),
    ("asin-of-ratio", lambda th, b: sp.asin(b / (2 * b)), {}),
    ("atan2-of-lengths", lambda th, b: sp.atan2(b * sp.sin(th), b), {}),
]


@pytest.mark.parametrize(
    "build, expected", [c[1:] for c in KINEMATIC_FUNCTIONS], ids=[c[0] for c in KINEMATIC_FUNCTIONS]
)
def test_elementary_functions_of_kinematics(build, expected):
    th, b = sp.symbols("th b")
    dims = {th: dimension_of_quantity("angle"), b: dimension_of_quantity("length")}
    assert dimension_of(build(th, b), dims) == expected


BAD_FUNCTIONS = [
    ("sin-of-length", lambda th, b: sp.sin(b), "takes sin of m"),
    ("atan2-length-over-angle", lambda th, b: sp.atan2(b, th), "takes atan2 of m"),
]


@pytest.mark.parametrize("build, message", [c[1:] for c in BAD_FUNCTIONS], ids=[c[0] for c in BAD_FUNCTIONS])
def test_elementary_functions_refuse_dimensioned_arguments(build, message):
    th, b = sp.symbols("th b")
    dims = {th: dimension_of_quantity("angle"), b: dimension_of_quantity("length")}
    with pytest.raises(DimensionError, match=message):
        dimension_of(build(th, b), dims)
