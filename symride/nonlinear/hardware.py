"""Seat hardware: the orifice coefficient of a shock absorber from its geometry (thesis App. I).

Flow through ``n1`` piston orifices (area ``A_r1`` each, discharge
coefficient ``Cd1``) and ``n2`` cylinder orifices (``A_r2``, ``Cd2``) gives
pressure drops proportional to the squared piston velocity; with the gas
column neglected, ``F_d = C_z u'^2`` with (eq. 12, written for any number
of orifices; the thesis has n1 = 4, n2 = 1, hence its 16):

    C_z = rho/2 [ A_p/(n1^2 Cd1^2) (A_p/A_r1)^2 + A_R/(n2^2 Cd2^2) (A_R/A_r2)^2 ]
"""

from __future__ import annotations

import math

from ..errors import ParameterError

__all__ = ["orifice_coefficient"]


def orifice_coefficient(
    *,
    piston_diameter: float,
    rod_diameter: float,
    piston_orifices: int,
    piston_orifice_diameter: float,
    cylinder_orifices: int,
    cylinder_orifice_diameter: float,
    oil_density: float,
    cd_piston: float,
    cd_cylinder: float,
) -> float:
    """Velocity-squared coefficient ``C_z`` (N s^2/m^2) of a shock absorber, SI inputs (eq. 12).

    Parameters
    ----------
    piston_diameter, rod_diameter : float
        Diameters of the piston and its rod (m).
    piston_orifices, cylinder_orifices : int
        Numbers of orifices in the piston and in the cylinder's foot valve.
    piston_orifice_diameter, cylinder_orifice_diameter : float
        Their diameters (m).
    oil_density : float
        Density of the oil (kg/m^3).
    cd_piston, cd_cylinder : float
        Discharge coefficients of the piston and cylinder orifices.

    Examples
    --------
    The Bostrom damper of Table I.2, oil 870 kg/m^3, discharge coefficients 0.7:

    >>> round(orifice_coefficient(piston_diameter=0.0254, rod_diameter=0.0108, piston_orifices=4,
    ...       piston_orifice_diameter=0.00315, cylinder_orifices=1, cylinder_orifice_diameter=0.003175,
    ...       oil_density=870.0, cd_piston=0.7, cd_cylinder=0.7), 1)
    129.7
    """
    values = dict(
        piston_diameter=piston_diameter,
        rod_diameter=rod_diameter,
        piston_orifice_diameter=piston_orifice_diameter,
        cylinder_orifice_diameter=cylinder_orifice_diameter,
        oil_density=oil_density,
        cd_piston=cd_piston,
        cd_cylinder=cd_cylinder,
        piston_orifices=piston_orifices,
        cylinder_orifices=cylinder_orifices,
    )
    bad = [f"{k} must be > 0, got {v}" for k, v in values.items() if not (v > 0 and math.isfinite(v))]
    if rod_diameter >= piston_diameter:
        bad.append(f"rod diameter {rod_diameter} must be smaller than the piston diameter {piston_diameter}")
    if bad:
        raise ParameterError(bad)
    area = lambda d: math.pi * d**2 / 4  # noqa: E731
    A_p, A_R = area(piston_diameter), area(rod_diameter)
    A_r1, A_r2 = area(piston_orifice_diameter), area(cylinder_orifice_diameter)
    term1 = A_p / (piston_orifices**2 * cd_piston**2) * (A_p / A_r1) ** 2
    term2 = A_R / (cylinder_orifices**2 * cd_cylinder**2) * (A_R / A_r2) ** 2
    return oil_density / 2 * (term1 + term2)
