"""Shock absorber orifice coefficient from geometry (thesis App. I eq. 12) and the bostrom set."""

import math

import pytest

import symride
from symride.nonlinear.hardware import orifice_coefficient

BOSTROM = dict(
    piston_diameter=0.0254,
    rod_diameter=0.0108,
    piston_orifices=4,
    piston_orifice_diameter=0.00315,
    cylinder_orifices=1,
    cylinder_orifice_diameter=0.003175,
    oil_density=870.0,
    cd_piston=0.7,
    cd_cylinder=0.7,
)


def test_eq_12_as_printed():
    """rho/2 [A_p/(16 Cd1^2) (A_p/A_r1)^2 + A_R/Cd2^2 (A_R/A_r2)^2] for four piston orifices and one."""
    a = lambda d: math.pi * d**2 / 4  # noqa: E731
    Ap, AR, Ar1, Ar2 = a(0.0254), a(0.0108), a(0.00315), a(0.003175)
    printed = 870 / 2 * (Ap / (16 * 0.49) * (Ap / Ar1) ** 2 + AR / 0.49 * (AR / Ar2) ** 2)
    assert orifice_coefficient(**BOSTROM) == pytest.approx(printed, rel=1e-14)


def test_bostrom_set_uses_eq_12_and_table_i_1():
    values = symride.load("seat_bounce").parameter_sets["bostrom"].values
    assert values["Cz"] == pytest.approx(orifice_coefficient(**BOSTROM), abs=0.05)
    assert values["Kz"] == 8700.0 and values["Kc"] == 14800.0 and 111 <= values["Fz"] <= 116


@pytest.mark.parametrize(
    "key, value",
    [("oil_density", 0.0), ("cd_piston", -0.7), ("rod_diameter", 0.03)],
    ids=["density", "discharge", "rod-too-big"],
)
def test_bad_geometry(key, value):
    with pytest.raises(symride.ParameterError):
        orifice_coefficient(**{**BOSTROM, key: value})
