"""Driving-point apparent mass and impedance: analytic SDOF, Newton cross-check, refusals."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from symride.analysis.driving_point import DrivingPointError, driving_point, sdof_apparent_mass


def _chain(masses, k=(6e4, 3e4), c=(800.0, 300.0)):
    """Masses stacked on springs from a base input x0 (absolute vertical coordinates)."""
    b = symride.ModelBuilder("stack")
    values = {}
    for i, m in enumerate(masses):
        b.coordinate(f"x{i}")
        b.parameter(f"m{i}", "mass")
        b.parameter(f"k{i}", "stiffness")
        b.parameter(f"c{i}", "damping")
        b.body(f"b{i}", mass=f"m{i}", translation=[f"x{i}"])
        below = "x0in" if i == 0 else f"x{i - 1}"
        b.link(f"l{i}", f"x{i} - {below}", spring=f"k{i}", damper=f"c{i}")
        values.update({f"m{i}": m, f"k{i}": k[i], f"c{i}": c[i]})
    b.input("x0in")
    b.parameter_set("nominal", values)
    return symride.Model(b.build()).numeric()


F = np.geomspace(0.2, 30.0, 300)


def test_sdof_apparent_mass_and_impedance_are_the_closed_forms():
    num = _chain([80.0], k=(8e4,), c=(1200.0,))
    r = driving_point(num, "x0in", F)
    w = 2 * math.pi * F
    expected = 80.0 * (8e4 + 1j * w * 1200.0) / (8e4 - 80.0 * w**2 + 1j * w * 1200.0)
    assert_allclose(r.apparent_mass, expected, rtol=1e-10)
    assert_allclose(r.impedance, 1j * w * expected, rtol=1e-10)
    assert_allclose(r.static_mass, 80.0, rtol=1e-9)


def test_apparent_mass_equals_newtons_sum_of_the_masses_accelerations():
    """Two paths: link forces at the base, and sum m_i a_i / a0 (vertical stack, absolute coordinates)."""
    num = _chain([40.0, 25.0])
    r = driving_point(num, "x0in", F)
    H = num.frequency_response(F)[:, :, 0]
    assert_allclose(r.apparent_mass, H @ np.diag(num.M), rtol=1e-9)
    assert_allclose(r.static_mass, 65.0, rtol=1e-9)


def test_rigid_up_to_follows_the_resonance():
    """Undamped SDOF: |M| / m = 1 / (1 - r^2) leaves 1 +- 0.1 at r = sqrt(1 - 1/1.1) = 0.3015."""
    num = _chain([80.0], k=(8e4,), c=(0.0,))
    fn = math.sqrt(8e4 / 80.0) / (2 * math.pi)
    f = np.linspace(0.05, 0.9 * fn, 4000)
    r = driving_point(num, "x0in", f)
    assert abs(r.rigid_up_to(0.1) - math.sqrt(1 - 1 / 1.1) * fn) < 2 * (f[1] - f[0])


def test_cab_carries_its_mass_at_the_chassis():
    r = driving_point(symride.load("cab5").numeric("optimal"), "z0", F)
    assert_allclose(r.static_mass, 681.82, rtol=1e-8)
    assert np.max(np.abs(r.apparent_mass)) > 681.82  # amplified near the bounce resonance


@pytest.mark.parametrize(
    "model, input, message",
    [
        ("cab5", "q0", "has no input 'q0'"),
        ("seat_bounce", "z0", "nonlinear law"),
        ("bounce_seat_rigid_operator", "x0", "moves with x0 itself"),
    ],
    ids=["unknown-input", "nonlinear-link", "prescribed-body"],
)
def test_refusals_name_the_reason(model, input, message):
    with pytest.raises(DrivingPointError, match=message):
        driving_point(symride.load(model).numeric("optimal"), input, F)


def test_frequencies_must_be_positive():
    with pytest.raises(DrivingPointError, match="> 0 Hz"):
        driving_point(symride.load("cab5").numeric("optimal"), "z0", [0.0, 1.0])


def test_plot_has_labelled_axes():
    fig = driving_point(_chain([80.0], k=(8e4,), c=(1e3,)), "x0in", F).plot()
    ax = fig.axes[0]
    assert ax.get_xlabel() == "frequency (Hz)" and "kg" in ax.get_ylabel()


@pytest.mark.parametrize("fixed", [0.0, 0.25], ids=["all-on-the-spring", "a-quarter-fixed"])
def test_the_sdof_form_is_the_driving_point_of_a_mass_on_a_spring_and_damper(fixed):
    m, f0, zeta = 80.0, 5.0, 0.475
    k = m * (2 * math.pi * f0) ** 2
    num = _chain([m], k=(k,), c=(2 * zeta * math.sqrt(k * m),))
    moving = driving_point(num, "x0in", F).apparent_mass / m
    assert_allclose(sdof_apparent_mass(F, f0, zeta, fixed), fixed + (1 - fixed) * moving, rtol=1e-12)
    assert_allclose(sdof_apparent_mass([0.0], f0, zeta, fixed), [1.0], rtol=1e-15)


@pytest.mark.parametrize(
    "args", [(0.0, 0.5, 0.0), (5.0, -0.1, 0.0), (5.0, 0.5, 1.0)], ids=["f0", "damping", "fraction"]
)
def test_the_sdof_form_refuses_bad_parameters(args):
    with pytest.raises(DrivingPointError, match="f0 > 0"):
        sdof_apparent_mass([1.0], *args)


def test_plot_shades_a_target_band():
    r = driving_point(_chain([80.0], k=(8e4,), c=(1e3,)), "x0in", F)
    fig = r.plot(band=(F, 0.8 * np.abs(r.apparent_mass), 1.2 * np.abs(r.apparent_mass), "target"))
    assert fig.axes[0].collections and "target" in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
