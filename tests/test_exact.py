"""Den Hartog's exact friction-isolator solution, and the linearization and integrator against it."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from symride.nonlinear.eqlin import harmonic_linearization
from symride.nonlinear.exact import ExactSolutionError, den_hartog
from symride.nonlinear.simulate import Simulator

M, K, C, A = 90.0, 7000.0, 50.0, 2.0
FN = math.sqrt(K / M) / (2 * math.pi)
RATIOS = [0.5, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0]


def friction_seat(F, c=C):
    b = symride.ModelBuilder("friction_seat")
    b.coordinate("z1")
    b.input("z0")
    b.parameter("m", "mass")
    b.parameter("k", "stiffness")
    b.parameter("c", "damping")
    b.parameter("F", "force")
    b.body("mass", mass="m", translation=["z1"])
    b.link("suspension", "z1 - z0", spring="k", damper="c", coulomb="F")
    b.parameter_set("nominal", {"m": M, "k": K, "c": c, "F": F})
    return symride.Model(b.build()).numeric()


@pytest.mark.parametrize("r", [1.3, 1.7, 2.5, 4.0])
@pytest.mark.parametrize("beta", [0.1, 0.3, 0.5])
def test_undamped_amplitude_is_den_hartogs_closed_form(beta, r):
    """c = 0: U0 / (P0/k) = sqrt(1/(1-r^2)^2 - beta^2 (tan(pi/2r)/r)^2) (Den Hartog 1931, eq. 22)."""
    res = den_hartog(M, K, 0.0, beta * M * A, A, r * FN)
    closed = (M * A / K) * math.sqrt(1 / (1 - r * r) ** 2 - (beta * math.tan(math.pi / (2 * r)) / r) ** 2)
    assert res.regime == "sliding"
    assert_allclose(res.U, closed, rtol=1e-9)


@pytest.mark.parametrize("r", RATIOS)
def test_without_friction_it_is_the_linear_transmissibility(r):
    res = den_hartog(M, K, C, 0.0, A, r * FN)
    w = 2 * math.pi * r * FN
    linear = abs((K + 1j * C * w) / (K - M * w * w + 1j * C * w))
    assert_allclose([res.first_harmonic, res.transmissibility], [linear, linear], rtol=1e-6)


@pytest.mark.parametrize("beta", [1.0, 1.3, 5.0])
def test_locked_when_the_drive_never_exceeds_friction(beta):
    res = den_hartog(M, K, C, beta * M * A, A, FN)
    assert res.regime == "locked" and res.transmissibility == 1.0 and res.U == 0.0


def test_invalid_parameters():
    with pytest.raises(ExactSolutionError, match="out of range"):
        den_hartog(0.0, K, C, 1.0, A, 1.0)


SLIDING = [
    (beta, r)
    for beta in (0.1, 0.3, 0.5, 0.6, 0.7)
    for r in RATIOS
    if den_hartog(M, K, C, beta * M * A, A, r * FN).regime == "sliding"
]


@pytest.mark.parametrize(("beta", "r"), SLIDING, ids=[f"b{b}-r{r}" for b, r in SLIDING])
def test_integration_matches_the_exact_solution(beta, r):
    """Stick-slip integration (Karnopp, RK4): peak within 0.3 %, first harmonic within 1 %."""
    exact = den_hartog(M, K, C, beta * M * A, A, r * FN)
    sim = Simulator(friction_seat(beta * M * A)).harmonic("z0", A, r * FN, "z1")
    assert sim.converged
    assert_allclose(sim.transmissibility, exact.transmissibility, rtol=3e-3)
    assert_allclose(sim.first_harmonic, exact.first_harmonic, rtol=1e-2)


@pytest.mark.parametrize(("beta", "r"), SLIDING, ids=[f"b{b}-r{r}" for b, r in SLIDING])
def test_linearization_against_the_exact_first_harmonic(beta, r):
    """The describing function's error grows with friction: within 2 % at beta = 0.1, 20 % at 0.7."""
    exact = den_hartog(M, K, C, beta * M * A, A, r * FN)
    lin = harmonic_linearization(friction_seat(beta * M * A), "z0", A, [r * FN], ["z1"])
    assert not lin.locked[0, 0] and not lin.stick_slip[0, 0]
    tolerance = 0.02 if beta <= 0.1 else 0.2
    assert_allclose(lin.transmissibility("z1")[0], exact.first_harmonic, rtol=tolerance)


@pytest.mark.parametrize("beta", [0.8, 0.9, 0.97, 1.0, 1.05, 1.5])
def test_linearization_locks_only_where_friction_holds(beta):
    """Lock-up is M A <= F (thesis eq. 4.29); between 4F/pi and F the link sticks and slips."""
    freqs = np.array(RATIOS) * FN
    lin = harmonic_linearization(friction_seat(beta * M * A), "z0", A, freqs, ["z1"])
    regimes = [den_hartog(M, K, C, beta * M * A, A, f).regime for f in freqs]
    assert lin.locked[:, 0].tolist() == [reg == "locked" for reg in regimes]
    if beta < 1.0:
        assert lin.stick_slip[:, 0].all() and "stick-slip" in lin.message
        sim = Simulator(friction_seat(beta * M * A))
        fh = np.array([sim.harmonic("z0", A, f, "z1").first_harmonic for f in freqs[::3]])
        # the rigid response against the stick-slip first harmonic: 15 % just above 4F/pi, 6 % nearer lock-up
        assert_allclose(lin.transmissibility("z1")[::3], fh, rtol=0.15 if beta < 0.85 else 0.06)
