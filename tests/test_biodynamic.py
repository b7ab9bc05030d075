"""Biodynamic operators: the 4-DOF body against an independent build and the thesis, and on the bundled seat."""

import json
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from symride.cli import main

pytestmark = pytest.mark.slow  # integrations and the biodynamic chains' reports

ROOT = Path(__file__).resolve().parents[1]
BODY = "operator_vertical_4dof"
#: the published parameters (Boileau and Rakheja 1998), seat surface to head
MASSES = (12.78, 8.62, 28.49, 5.31)
STIFFNESS = (90000.0, 162800.0, 183000.0, 310000.0)
DAMPING = (2064.0, 4585.0, 4750.0, 400.0)
F = np.geomspace(0.3, 20.0, 120)


@pytest.fixture(scope="module")
def body():
    return symride.load(BODY)


def _chain_response(f, m, k, c):
    """Apparent mass and seat-to-head transmissibility of masses in series on Kelvin-Voigt links, by the
    dynamic stiffness seen from each link's foot, top down (no matrices: an independent build)."""
    w = 2 * np.pi * np.asarray(f)
    above = np.zeros_like(w, dtype=complex)  # dynamic stiffness above the top mass
    ratios = []
    for mi, ki, ci in reversed(list(zip(m, k, c))):
        load = -(w**2) * mi + above  # force to move this mass's node per unit motion
        z = ki + 1j * w * ci
        ratios.append(z / (z + load))  # node motion per unit motion of the link's foot
        above = z * load / (z + load)
    return -above / w**2, np.prod(ratios, axis=0)


def test_the_published_parameters_are_the_nominal_set(body):
    values = body.parameter_sets["nominal"].values
    names = [f"{p}{i}" for p in "mkc" for i in range(1, 5)]
    assert_allclose([values[n] for n in names], [*MASSES, *STIFFNESS, *DAMPING], rtol=0)
    assert values["s"] == 1.0


def test_apparent_mass_and_head_transmissibility_equal_an_independent_build(body):
    num = body.numeric("nominal")
    r = symride.driving_point(num, "z0", F)
    am, stht = _chain_response(F, MASSES, STIFFNESS, DAMPING)
    assert_allclose(r.apparent_mass, am, rtol=1e-9)
    assert_allclose(num.frequency_response(F, ["z4"])[:, 0, 0], stht, rtol=1e-9)
    assert_allclose(r.impedance, 1j * 2 * np.pi * F * am, rtol=1e-9)


def test_the_body_is_rigid_at_low_frequency(body):
    num = body.numeric("nominal")
    r = symride.driving_point(num, "z0", [0.01])
    assert_allclose(r.static_mass, sum(MASSES), rtol=1e-12)
    assert_allclose(abs(r.apparent_mass[0]), sum(MASSES), rtol=1e-4)
    assert_allclose(abs(num.transmissibility([0.01], "z4", "z0")[0]), 1.0, rtol=1e-4)


def test_scaling_the_body_keeps_its_normalized_response(body):
    one, scaled = body.numeric("nominal"), body.numeric("nominal", s=1.5)
    r1, r2 = symride.driving_point(one, "z0", F), symride.driving_point(scaled, "z0", F)
    assert_allclose(r2.static_mass, 1.5 * sum(MASSES), rtol=1e-12)
    assert_allclose(r2.normalized(), r1.normalized(), rtol=1e-10)
    assert_allclose(scaled.transmissibility(F, "z4", "z0"), one.transmissibility(F, "z4", "z0"), rtol=1e-10)
    assert_allclose([m.frequency_hz for m in scaled.modes()], [m.frequency_hz for m in one.modes()], rtol=1e-10)


@pytest.mark.parametrize("response", ["apparent_mass", "seat_to_head"])
def test_the_first_seated_resonance_lies_where_the_thesis_table_1_6_puts_it(body, response):
    # Table 1.6: first seated resonances 5 Hz (Coermann), 4.5 Hz (Suggs), 4-6 Hz (Payne)
    num = body.numeric("nominal")
    f = np.linspace(1.0, 12.0, 1101)
    if response == "apparent_mass":
        curve = np.abs(symride.driving_point(num, "z0", f).apparent_mass)
    else:
        curve = np.abs(num.transmissibility(f, "z4", "z0"))
    assert 4.0 <= f[np.argmax(curve)] <= 6.0


@pytest.mark.parametrize("fixed", [0.0, 0.1], ids=["all-moving", "a-tenth-fixed"])
def test_the_apparent_mass_follows_the_mean_of_sixty_subjects(body, fixed):
    # Fairley and Griffin (1989): the mean normalized apparent mass of 60 seated subjects is represented by a
    # single-degree-of-freedom model, f0 = 5 Hz, damping ratio 0.475, with a mass fixed to the seat whose share
    # the handbook does not give; the fitted body stays within 20 % of it over 0.5-10 Hz for a share up to 10 %
    f = np.linspace(0.5, 10.0, 400)
    normalized = symride.driving_point(body.numeric("nominal"), "z0", f).normalized()
    mean = np.abs(symride.sdof_apparent_mass(f, 5.0, 0.475, fixed))
    assert np.max(np.abs(normalized / mean - 1)) <= 0.2


def test_the_rigid_mass_assumption_departs_below_the_thesis_4_5_hz(body):
    # the thesis keeps its operator rigid "up to 4.5 Hz" (Coermann's impedance); the fitted body's apparent
    # mass leaves 10 % of its static value well below that, and 50 % near it
    r = symride.driving_point(body.numeric("nominal"), "z0", np.linspace(0.2, 20.0, 991))
    assert 1.0 < r.rigid_up_to(0.1) < 2.5
    assert 3.0 < r.rigid_up_to(0.5) < 4.5


def test_the_composed_seat_carries_the_rigid_operators_static_load(models):
    rigid = models["seat_bounce"].numeric("optimal")
    bio = symride.load("seat_bounce_4dof").numeric("optimal")
    assert_allclose(np.trace(bio.M), np.trace(rigid.M), rtol=1e-12)
    assert bio.coordinates[:2] == ["seat.z1", "seat.zs"]


def test_the_composed_seat_equals_its_matrices_assembled_by_hand():
    num = symride.load("seat_bounce_4dof").numeric("optimal")
    v = num.values
    s = v["operator.s"]
    m = [v["seat.M0"], v["seat.Ms"], *(s * x for x in MASSES)]
    # coordinates: cushion top, suspension mass, pelvis, lower torso, upper torso, head
    springs = [
        (0, 1, v["seat.Kc"]),
        (0, 2, s * STIFFNESS[0]),
        (2, 3, s * STIFFNESS[1]),
        (3, 4, s * STIFFNESS[2]),
        (4, 5, s * STIFFNESS[3]),
    ]
    dampers = [
        (0, 1, v["seat.Cc"]),
        (0, 2, s * DAMPING[0]),
        (2, 3, s * DAMPING[1]),
        (3, 4, s * DAMPING[2]),
        (4, 5, s * DAMPING[3]),
    ]

    def assemble(pairs, ground):
        A = np.zeros((6, 6))
        for i, j, x in pairs:
            A[[i, j], [i, j]] += x
            A[i, j] -= x
            A[j, i] -= x
        A[1, 1] += ground
        return A

    order = [
        num.coordinates.index(n)
        for n in ["seat.z1", "seat.zs", "operator.z1", "operator.z2", "operator.z3", "operator.z4"]
    ]
    P = np.ix_(order, order)
    assert_allclose(num.M[P], np.diag(m), rtol=1e-12)
    assert_allclose(num.K[P], assemble(springs, v["seat.Kz"]), rtol=1e-12)
    assert_allclose(num.C[P], assemble(dampers, 0.0), rtol=1e-12, atol=1e-9)


def test_ride_reports_the_head_of_a_biodynamic_operator_and_no_head_for_a_rigid_one(models):
    bio = symride.assess_ride(symride.load("seat_bounce_4dof"), "iso_tractor_class2", "optimal", n_freq=200)
    rigid = symride.assess_ride(models["seat_bounce"], "iso_tractor_class2", "optimal", n_freq=200)
    assert list(bio.head) == ["vertical"] and rigid.head == {}
    assert bio.head["vertical"].output == "operator.z4"
    assert bio.as_dict()["head"]["vertical"]["weighted_rms_1997"] == bio.head["vertical"].weighted_rms
    # the head moves more than the seat surface in the 2-6 Hz band the tractor excites (STHT > 1 there);
    # the health assessment reads the seat surface only
    assert bio.head["vertical"].weighted_rms > bio.axes["vertical"].weighted_rms
    assert bio.vector_sum == pytest.approx(bio.axes["vertical"].weighted_rms)


def test_the_cli_prints_and_writes_the_head(capsys):
    assert main(["ride", "seat_bounce_4dof", "--excitation", "iso_tractor_class2", "--params", "optimal"]) == 0
    text = capsys.readouterr().out
    assert "head vertical operator.z4" in text
    assert main(["ride", "seat_bounce_4dof", "--excitation", "iso_tractor_class2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["head"]["vertical"]["output"] == "operator.z4"
    assert data["head"]["vertical"]["weighted_rms_1997"] > 0


def test_a_head_naming_an_unknown_output_is_refused_with_the_valid_names(tmp_path):
    text = (ROOT / "models" / "chains" / "seat_bounce_4dof.toml").read_text(encoding="utf-8")
    bad = tmp_path / "bad.toml"
    bad.write_text(
        text.replace('head = { vertical = "operator.z4" }', 'head = { vertical = "operator.z9" }'), encoding="utf-8"
    )
    with pytest.raises(symride.ModelError, match=r"ride\.head\.vertical.*unknown output 'operator\.z9'.*operator\.z4"):
        symride.load(bad)


def test_linearization_and_integration_agree_on_the_principal_bands():
    """The Gaussian linearization of the seat with the body against 300 s of time integration: the 2-3.15 Hz
    bands that carry the class 2 input agree within 10 %; the friction harmonics above 5 Hz are the
    integration's alone."""
    model = symride.load("seat_bounce_4dof")
    lin = symride.assess_ride(model, "iso_tractor_class2", "optimal", n_freq=400).axes["vertical"]
    sim = symride.assess_ride(model, "iso_tractor_class2", "optimal", method="simulate", duration=300.0, seed=1).axes[
        "vertical"
    ]
    principal = (lin.band_centres_hz >= 2.0) & (lin.band_centres_hz <= 3.15)
    assert_allclose(sim.band_rms[principal], lin.band_rms[principal], rtol=0.1)
