"""Nonlinear seats: describing functions, linearization against integration, energy balance, stick-slip."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from symride import numeric
from symride.analysis.frequency import receptance
from symride.excitation.timeseries import sine_series, welch
from symride.nonlinear import single_link
from symride.nonlinear.control import ControlLawError, control_law
from symride.nonlinear.describing import coulomb_c_eq, coulomb_energy, orifice_c_eq, orifice_energy, stop_k_eq
from symride.nonlinear.eqlin import LinearizationError, NonlinearLinks, harmonic_linearization
from symride.nonlinear.simulate import RK4, DormandPrince, SimulationError, Simulator
from symride.nonlinear.single_link import reference_damping, reference_solutions


def cycle(fn, U, w, n=200_001):
    """Energy dissipated per cycle, integral of f(u, u') u' dt for u = U sin(w t)."""
    t = np.linspace(0, 2 * math.pi / w, n)
    u, v = U * np.sin(w * t), U * w * np.cos(w * t)
    return np.trapezoid(fn(u, v) * v, t)


@pytest.mark.parametrize("U, w", [(0.01, 3.0), (0.05, 9.0), (0.002, 20.0)], ids=["a", "b", "c"])
def test_energy_per_cycle_coulomb_and_orifice(U, w):
    F, Cv = 38.0, 400.0
    assert cycle(lambda u, v: F * np.sign(v), U, w) == pytest.approx(coulomb_energy(F, U), rel=1e-4)
    assert cycle(lambda u, v: Cv * np.abs(v) * v, U, w) == pytest.approx(orifice_energy(Cv, w, U), rel=1e-6)
    # the equivalent viscous dampers dissipate the same: pi c w U^2
    assert math.pi * coulomb_c_eq(F, w, U) * w * U**2 == pytest.approx(4 * F * U, rel=1e-12)
    assert math.pi * orifice_c_eq(Cv, w, U) * w * U**2 == pytest.approx(8 / 3 * Cv * w**2 * U**3, rel=1e-12)


@pytest.mark.parametrize("U", [0.04, 0.06, 0.1, 0.5], ids=lambda u: f"U{u}")
def test_stop_describing_function_is_the_first_harmonic(U):
    Ks, travel = 5e4, 0.1
    th = np.linspace(0, 2 * math.pi, 400_001)
    d = U * np.sin(th)
    f = np.where(np.abs(d) > travel / 2, Ks * (d - travel / 2 * np.sign(d)), 0.0)
    first = 2 * np.trapezoid(f * np.sin(th), th) / (2 * math.pi)
    assert stop_k_eq(Ks, travel, U) * U == pytest.approx(first, rel=1e-6, abs=1e-9)


# Figs. 4.1-4.6 (longitudinal isolator: amplitude, friction, orifice), 4.7-4.13 (bounce seat), 4.14-4.17
# (rotational).  Tolerances: 6 % where the drive dominates friction; 10 % where friction dominates (drive
# within ~4.5 times the friction force): the describing function assumes a harmonic deflection, which
# stick-slip distorts.  Measured worst cases: 4 % and 9 %; seat_pitch's bounce at 4 Hz 11.4 % (friction-dominated
# above the bounce resonance since its end supports count both supports, 2 Ke: issue 23).
CASES = [
    ("seat_longitudinal", "x0", "x1", 0.5, {}, 0.10),
    ("seat_longitudinal", "x0", "x1", 2.0, {}, 0.06),
    ("seat_longitudinal", "x0", "x1", 1.0, {"Fx": 5.0}, 0.06),
    ("seat_longitudinal", "x0", "x1", 1.0, {"Fx": 40.0}, 0.10),
    ("seat_longitudinal", "x0", "x1", 1.0, {"Cx": 800.0}, 0.06),
    ("seat_bounce", "z0", "z1", 1.0, {}, 0.08),
    ("seat_bounce", "z0", "z1", 3.0, {}, 0.10),
    ("seat_bounce", "z0", "z1", 2.0, {"Fz": 10.0}, 0.08),
    ("seat_pitch", "z0", "z1", 2.0, {}, 0.12),
    ("seat_pitch", "theta0", "theta1", 2.0, {}, 0.08),
    ("seat_roll", "phi0", "phi1", 2.0, {}, 0.06),
]


@pytest.mark.parametrize(
    "name, inp, out, amplitude, overrides, tol",
    CASES,
    ids=[f"{c[0]}-{c[2]}-A{c[3]}-{'-'.join(f'{k}{v:g}' for k, v in c[4].items()) or 'opt'}" for c in CASES],
)
def test_linearized_against_integrated_transmissibility(name, inp, out, amplitude, overrides, tol):
    """First-harmonic transmissibility of the integrated model vs the linearized one (and its stops off:
    the amplitudes keep the deflection inside the travel)."""
    num = symride.load(name).numeric("optimal", **overrides)
    freqs = [0.6, 1.0, 1.5, 2.5, 4.0]
    lin = harmonic_linearization(num, inp, amplitude, freqs, [out])
    assert lin.status == "converged", lin.message
    sim = Simulator(num)
    integ = np.array([sim.harmonic(inp, amplitude, f, out).first_harmonic for f in freqs])
    assert_allclose(integ, lin.transmissibility(out), rtol=tol)


def test_friction_locks_the_isolator_in_the_simulation_too():
    """M A = 8.95 N < F = 20 N: the seat sticks to the floor; linearization and integration agree."""
    num = symride.load("seat_longitudinal").numeric("optimal")
    lin = harmonic_linearization(num, "x0", 0.1, [1.0], ["x1"])
    assert lin.locked[0, 0]
    r = Simulator(num).harmonic("x0", 0.1, 1.0, "x1")
    rel_velocity = r.last_period.output("isolator", "velocity")
    assert np.max(np.abs(rel_velocity)) < 2e-4  # within the stick band
    assert r.transmissibility == pytest.approx(1.0, rel=1e-3)


def test_stick_slip_appears_between_lock_and_sliding():
    """Drive just above friction: part of each cycle stuck, part sliding (thesis Fig. 6.5 lock-up)."""
    num = symride.load("seat_longitudinal").numeric("optimal")
    r = Simulator(num).harmonic("x0", 0.4, 0.5, "x1")
    v = np.abs(r.last_period.output("isolator", "velocity"))
    stuck = np.mean(v < 1e-4)
    assert 0.05 < stuck < 0.95


def test_energy_balance_of_a_simulation():
    """Work by the base = change of kinetic + potential energy + dissipated energy (all laws)."""
    num = symride.load("seat_bounce").numeric("optimal")
    sim = Simulator(num)
    T, n = 2.0, 8000
    t = np.linspace(0, T, n + 1)
    w = np.array([2 * math.pi * 1.3, 2 * math.pi * 2.7])
    ca = np.array([[-3.0j], [1.5 + 0.5j]])
    r = sim.run(t, w, ca, integrator=RK4(8))
    d = r.q @ num.G.T - r.x0 @ num.G0.T  # link deflections (cushion, suspension)
    dd = r.qd @ num.G.T - r.v0 @ num.G0.T
    k_lin = np.array([num.values["Kc"], num.values["Kz"]])
    c_lin = np.array([num.values["Cc"], 0.0])
    f_lin = d * k_lin + dd * c_lin
    f_nl = np.zeros_like(d)
    for e, name in enumerate(r.laws):
        f_nl[:, 1 if name.startswith("suspension") else 0] += r.forces[:, e]
    f_total = f_lin + f_nl
    p_in = -np.einsum("tl,lj,tj->t", f_total, num.G0, r.v0)
    stop = next(l for l in num.nonlinear_laws if l.kind == "stop").values
    excess = np.maximum(np.abs(d[:, 1]) - stop["travel"] / 2, 0)
    energy = 0.5 * np.einsum("ti,ij,tj->t", r.qd, num.M, r.qd) + 0.5 * (d**2 @ k_lin) + 0.5 * stop["Ks"] * excess**2
    stop_force = next(e for e, nm in enumerate(r.laws) if nm.endswith("stop"))
    p_diss = (c_lin * dd**2).sum(axis=1) + (f_nl[:, 1] - r.forces[:, stop_force]) * dd[:, 1]
    work_in = np.trapezoid(p_in, t)
    dissipated = np.trapezoid(p_diss, t)
    assert work_in == pytest.approx(energy[-1] - energy[0] + dissipated, rel=2e-3)
    assert dissipated > 0


@pytest.mark.slow
def test_adaptive_and_fixed_step_agree():
    num = symride.load("seat_bounce").numeric("optimal")
    sim = Simulator(num)
    t = np.linspace(0, 3, 601)
    w = np.array([2 * math.pi * 1.1])
    ca = np.array([[-2.0j]])
    a = sim.run(t, w, ca, integrator=RK4(16)).output("z1")
    b = sim.run(t, w, ca, integrator=DormandPrince(rtol=1e-9, atol=1e-12)).output("z1")
    assert_allclose(a, b, atol=2e-3 * np.abs(a).max())


def test_the_fixed_step_covers_a_heavily_damped_fast_mode():
    """The biodynamic operator's 2 kg cushion top on the stiff, well-damped buttock tissue decays at ~1800 1/s,
    six times its undamped frequency: the step follows that rate, and halving it changes the seat surface's
    spectrum by less than 1 % (with the undamped bound alone RK4 ran past its stability limit, w h = 3.2: it
    diverged on this input, and on a denser sine series filled 5-30 Hz with 0.1-0.16 m/s^2 of chatter per
    band)."""
    num = symride.load("seat_bounce_4dof").numeric("optimal")
    sim = Simulator(num)
    n = num.M.shape[0]
    state = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(num.M, num.K), -np.linalg.solve(num.M, num.C)]])
    assert sim.omega_max == pytest.approx(np.abs(np.linalg.eigvals(state)).max(), rel=1e-3)  # stops barely move it
    series = sine_series(
        symride.get_excitation("iso_tractor_class2"), f_min=0.3, f_max=20.0, df=0.05, seed=1, axes=["z"]
    )
    fs, sub = 64.0, sim.substeps_for(64.0)
    f = np.geomspace(1.0, 20.0, 100)
    psd = [
        welch(sim.random(series, 60.0, fs, integrator=RK4(s)).history(["seat.z1"]), nperseg=int(fs * 20))
        .at(f)
        .auto["seat.z1"]
        for s in (sub, 2 * sub)
    ]
    assert_allclose(psd[0], psd[1], atol=0.01 * psd[1].max())


def test_step_too_large_is_refused():
    sim = Simulator(symride.load("seat_bounce").numeric("optimal"))
    with pytest.raises(SimulationError, match=r"too large for the fixed-step integrator.*use h <="):
        sim.run(np.linspace(0, 1, 11), np.array([6.0]), np.array([[-1j]]), integrator=RK4(1))


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda s: s.harmonic("z0", 0.0, 1.0, "z1"), SimulationError, "amplitude must be"),
        (lambda s: s.harmonic("z0", -1.0, 1.0, "z1"), SimulationError, "amplitude must be"),
        (lambda s: s.harmonic("z0", 1.0, 0.0, "z1"), SimulationError, "frequency must be"),
        (lambda s: s.harmonic("q0", 1.0, 1.0, "z1"), SimulationError, "valid: z0"),
    ],
    ids=["zero-amplitude", "negative-amplitude", "zero-frequency", "unknown-input"],
)
def test_bad_simulation_input(call, error, message):
    with pytest.raises(error, match=message):
        call(Simulator(symride.load("seat_onoff").numeric("optimal")))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"amplitude": 0.0, "freqs_hz": [1.0]}, "amplitude must be"),
        ({"amplitude": 1.0, "freqs_hz": [0.0, 1.0]}, "> 0 Hz"),
        ({"amplitude": 1.0, "freqs_hz": [-2.0]}, "> 0 Hz"),
    ],
    ids=["amplitude", "zero-frequency", "negative-frequency"],
)
def test_bad_linearization_input(kwargs, message):
    num = symride.load("seat_bounce").numeric("optimal")
    with pytest.raises(LinearizationError, match=message):
        harmonic_linearization(num, "z0", kwargs["amplitude"], kwargs["freqs_hz"])


def test_stop_travel_must_be_positive():
    with pytest.raises(symride.ParameterError, match="dz must be > 0"):
        symride.load("seat_bounce").numeric("optimal", dz=0.0)
    with pytest.raises(symride.ParameterError, match="dz must be > 0"):
        symride.load("seat_bounce").numeric("optimal", dz=-0.1)


def test_unknown_control_law_lists_the_valid_ones():
    with pytest.raises(ControlLawError, match="valid: passive, skyhook, scheme1, scheme2"):
        control_law("groundhook")
    with pytest.raises(ControlLawError):
        Simulator(symride.load("seat_onoff").numeric("optimal"), "groundhook")


@pytest.mark.parametrize(
    "law, v_abs, v_rel, d, on",
    [
        ("scheme1", 1.0, 0.5, 0.0, True),
        ("scheme1", 1.0, -0.5, 0.0, False),
        ("scheme2", 0.0, 0.5, -0.1, True),
        ("scheme2", 0.0, 0.5, 0.1, False),
        ("skyhook", -1.0, -0.2, 0.0, True),
        ("skyhook", -1.0, 0.2, 0.0, False),
        ("passive", 1.0, -1.0, 1.0, True),
    ],
    ids=["s1-on", "s1-off", "s2-on", "s2-off", "sky-on", "sky-off", "passive"],
)
def test_control_laws_follow_eq_7_5_7_10_7_11(law, v_abs, v_rel, d, on):
    assert control_law(law).is_on(v_abs, v_rel, d) is on


@pytest.mark.parametrize(
    "name, inp, out, amplitude",
    [
        ("seat_bounce", "z0", "z1", 2.0),
        ("seat_onoff", "z0", "z1", 4.94),
        ("seat_bounce", "z0", "z1", 15.0),
        ("seat_longitudinal", "x0", "x1", 0.5),
        ("seat_longitudinal", "x0", "x1", 0.1),
    ],
    ids=["bounce", "onoff-undamped-linear-part", "bounce-stops", "longitudinal", "longitudinal-locked"],
)
def test_single_link_kernel_equals_the_general_solver(name, inp, out, amplitude):
    num = symride.load(name).numeric("optimal")
    f = np.append(np.geomspace(0.3, 20, 120), math.sqrt(7167 / 89.5) / (2 * math.pi))  # + onoff's f_n exactly
    fast = harmonic_linearization(num, inp, amplitude, f, [out])
    general = harmonic_linearization(num, inp, amplitude, f, [out], _force_general=True)
    assert fast.status == general.status == "converged"
    assert_allclose(fast.transmissibility(out), general.transmissibility(out), rtol=1e-6)
    assert (fast.locked == general.locked).all()


SINGLE_LINK = [
    ("seat_bounce", "z0", 2.0),
    ("seat_onoff", "z0", 4.94),
    ("seat_bounce", "z0", 15.0),
    ("seat_longitudinal", "x0", 0.5),
    ("seat_longitudinal", "x0", 0.1),
]
SINGLE_LINK_IDS = ["bounce", "onoff-undamped-linear-part", "bounce-stops", "longitudinal", "longitudinal-locked"]


@pytest.mark.parametrize("name, inp, amplitude", SINGLE_LINK, ids=SINGLE_LINK_IDS)
def test_single_link_kernel_coefficients_equal_the_describing_functions(name, inp, amplitude):
    # the kernel returns c_eq, k_eq at its solution: the same as the numpy describing functions there
    num = symride.load(name).numeric("optimal")
    f = np.geomspace(0.3, 20, 200)
    r = harmonic_linearization(num, inp, amplitude, f)
    c, k = NonlinearLinks(num).harmonic(0, 2 * np.pi * f, np.where(r.locked[:, 0], 0.0, r.amplitude_U[:, 0]))
    assert_allclose(r.c_eq[:, 0], c, rtol=1e-14)
    assert_allclose(r.k_eq[:, 0], k, rtol=1e-14, atol=1e-12)


@pytest.mark.parametrize(
    "name, inp",
    [("seat_bounce", "z0"), ("seat_onoff", "z0"), ("seat_longitudinal", "x0")],
    ids=["bounce", "onoff", "longitudinal"],
)
def test_reference_system_by_its_modal_expansion_equals_the_direct_solve(name, inp):
    num = symride.load(name).numeric("optimal")
    nl, j = NonlinearLinks(num), num.inputs.index(inp)
    c_ref = reference_damping(num)
    g, g0 = nl.G[0], nl.G0[0, j]
    f = np.geomspace(0.05, 80, 300)
    fast = reference_solutions(num, g, g0, j, c_ref, 2 * np.pi * f)
    ref = receptance(
        num.M,
        num.C + c_ref * np.outer(g, g),
        num.K,
        np.stack([np.zeros_like(g), num.Cf[:, j] + c_ref * g * g0], axis=1),
        np.stack([g, num.Kf[:, j]], axis=1),
        f,
        method="direct",
    )
    assert_allclose(fast, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
    basis = single_link.REFERENCES.peek(num, j)[1]  # built once, kept for the model
    assert basis is not None and basis.checked[0] <= 2 * np.pi * 0.05 and basis.checked[1] >= 2 * np.pi * 80
    copy = num.with_link_coefficients({})  # another model: starts without it
    assert single_link.REFERENCES.peek(copy, j) is None and numeric.MODAL_BASES.peek(copy) is None


@pytest.mark.parametrize("step", [1, 60], ids=["modal-expansion", "direct-solve-5-frequencies"])
def test_reference_solutions_seen_through_rows_are_those_rows_of_the_coordinates(step):
    num = symride.load("seat_bounce").numeric("optimal")
    nl = NonlinearLinks(num)
    g, g0, c_ref = nl.G[0], nl.G0[0, 0], reference_damping(num)
    w = 2 * np.pi * np.geomspace(0.05, 80, 300)[::step]
    rows = np.random.default_rng(3).normal(size=(3, g.size))
    want = np.einsum("ri,fij->frj", rows, reference_solutions(num, g, g0, 0, c_ref, w))
    assert_allclose(
        reference_solutions(num, g, g0, 0, c_ref, w, rows), want, rtol=1e-12, atol=1e-12 * np.abs(want).max()
    )


@pytest.mark.slow
def test_users_add_their_own_control_law():
    """A user's jitted law (here 'always off') runs in the compiled kernels."""
    import numba

    from symride.nonlinear.control import CONTROL_LAWS, register_control_law

    @numba.njit
    def always_off(v_abs, v_rel, d):
        return 0.0

    law = register_control_law("always_off", always_off, "test law")
    try:
        num = symride.load("seat_onoff").numeric("optimal")
        off = Simulator(num, law).harmonic("z0", 4.94, 3.5, "z1")  # f/fn = 2.5: damping matters
        passive = Simulator(num, "passive").harmonic("z0", 4.94, 3.5, "z1")
        assert not off.last_period.on.any()
        assert off.transmissibility != pytest.approx(passive.transmissibility, rel=0.05)
    finally:
        CONTROL_LAWS.pop("always_off")


def test_three_paths_agree_on_a_linear_model():
    """No nonlinear law: linear FRF, equivalent linearization and integrated first harmonic coincide."""
    num = symride.load("cab5").numeric("optimal")
    f = [0.5, 1.0, 2.0]
    linear = num.transmissibility(f, "z2", "z0")
    eq = harmonic_linearization(num, "z0", 1.0, f, ["z2"]).transmissibility("z2")
    sim = Simulator(num)
    integ = np.array([sim.harmonic("z0", 1.0, x, "z2").first_harmonic for x in f])
    assert_allclose(eq, linear, rtol=1e-12)
    assert_allclose(integ, linear, rtol=1e-6)


def test_harmonic_simulation_refuses_frequencies_it_cannot_finish():
    sim = Simulator(symride.load("seat_bounce").numeric("optimal"))
    with pytest.raises(SimulationError, match="too low to simulate.*use frequencies >="):
        sim.harmonic("z0", 1.0, 1e-5, "z1")


def test_random_simulation_bounds_the_work():
    num = symride.load("seat_bounce").numeric("optimal")
    series = symride.sine_series(
        symride.get_excitation("silsoe_approx"), f_min=0.5, f_max=10.0, df=0.1, seed=1, axes=["z"]
    )
    with pytest.raises(SimulationError, match="integration steps"):
        Simulator(num).random(series, 1e7, 64.0)


@pytest.mark.parametrize("freq", [0.8, 1.5, 3.0])
def test_displacement_amplitude_is_acceleration_times_w_squared(freq):
    num = symride.load("seat_bounce").numeric("optimal")
    X = 0.01
    A = X * (2 * math.pi * freq) ** 2
    by_x = harmonic_linearization(num, "z0", X, [freq], ["z1"], amplitude_kind="displacement")
    by_a = harmonic_linearization(num, "z0", A, [freq], ["z1"])
    assert_allclose(by_x.transmissibility("z1"), by_a.transmissibility("z1"), rtol=1e-12)
    sim = Simulator(num)
    hx = sim.harmonic("z0", X, freq, "z1", amplitude_kind="displacement")
    assert hx.amplitude == pytest.approx(A, rel=1e-12)


def test_unknown_amplitude_kind():
    num = symride.load("seat_bounce").numeric("optimal")
    with pytest.raises(LinearizationError, match="valid: acceleration, displacement"):
        harmonic_linearization(num, "z0", 1.0, [1.0], amplitude_kind="velocity")


@pytest.mark.slow
@pytest.mark.parametrize("model", ["seat_bounce", "seat_onoff"])
def test_rk4_samples_equal_the_acceleration_pass_bit_for_bit(model):
    """RK4 records accelerations, law forces and base motion at its samples from its own first stages."""
    from symride.nonlinear import kernels

    num = symride.load(model).numeric("optimal")
    sim = Simulator(num)
    rng = np.random.default_rng(5)
    w = 2 * np.pi * np.linspace(0.5, 6.0, 12)  # 12 harmonics: the tabulated base motion
    ca = (rng.normal(size=(w.size, 1)) + 1j * rng.normal(size=(w.size, 1))) * 0.8
    t = np.arange(641) / 64.0
    r = sim.run(t, w, ca, None, RK4(4))
    ys = np.hstack([r.q, r.qd])
    qdd, fe, X0, V0, A0 = kernels.accelerations(t, ys, *sim._args(w, ca, sim.base_table(t[0], t[-1], w, ca)))
    assert np.array_equal(qdd, r.qdd) and np.array_equal(fe, r.forces)
    assert np.array_equal(X0, r.x0) and np.array_equal(V0, r.v0) and np.array_equal(A0, r.a0)
    assert np.any(fe != 0)


@pytest.mark.slow
@pytest.mark.parametrize(
    "f0, inputs", [(0.055, 1), (0.3, 2), (0.0, 1)], ids=["sine-series-grid", "two-inputs", "from-0"]
)
def test_base_table_by_fft_equals_the_harmonic_sum(f0, inputs):
    """Harmonics on a grid f0 + k df: the table is one inverse FFT per derivative, tiled, times a carrier."""
    from symride.nonlinear import kernels
    from symride.nonlinear.simulate import _base_table_fft, _uniform_grid

    rng = np.random.default_rng(11)
    f = f0 + np.arange(1, 400) * 0.02
    w = 2 * np.pi * f
    ca = rng.normal(size=(f.size, inputs)) + 1j * rng.normal(size=(f.size, inputs))
    grid = _uniform_grid(w)
    assert grid is not None
    table, dt = _base_table_fft(1.5, 31.5, w, ca, grid, 0.4 / w.max())
    assert dt <= 0.4 / w.max() and table[0, 0, 0] == 1.5 - dt and table[0, 0, 1] == dt
    ref = kernels.base_table(1.5 - dt, dt, table.shape[1], w, ca)
    for p, want in enumerate(ref):  # x, v, a, jerk, snap of every input
        assert_allclose(table[1:, :, p].T, want, rtol=0, atol=1e-11 * np.abs(want).max())


def test_base_table_off_a_grid_uses_the_harmonic_sum():
    from symride.nonlinear.simulate import _uniform_grid

    assert _uniform_grid(2 * np.pi * np.array([0.5, 0.7, 1.33])) is None  # 1.33 is not 0.5 + k 0.2
    assert _uniform_grid(2 * np.pi * np.array([0.5, 0.7, 1.3])) is not None  # gaps are fine: k = 0, 1, 4


@pytest.mark.parametrize("model", ["seat_bounce", "cab_seat_bounce_lateral"])
def test_rigid_start_is_the_base_motion_at_t0_carried_rigidly(model):
    """The initial state (summed by numpy) is the compiled harmonic sum's base motion at t = 0, carried by
    the static deflection shapes: K q = Kf x0 and K q' = Kf v0."""
    from symride.nonlinear import kernels

    num = symride.load(model).numeric("optimal")
    sim = Simulator(num)
    rng = np.random.default_rng(8)
    m, n = num.Kf.shape[1], num.M.shape[0]
    w = 2 * np.pi * rng.uniform(0.3, 12.0, size=40)
    ca = rng.normal(size=(w.size, m)) + 1j * rng.normal(size=(w.size, m))
    scratch = np.zeros(kernels.scratch_size(0, m))
    kernels.base_from_sum(0.0, kernels.base_data(w, ca, None), scratch, 1, m)  # compiled, as the kernels sum
    x0, v0 = scratch[1 : 1 + m], scratch[1 + m : 1 + 2 * m]
    y0 = sim.rigid_start(w, ca)
    assert_allclose(num.K @ y0[:n], num.Kf @ x0, rtol=1e-10, atol=1e-12 * np.abs(num.Kf).max())
    assert_allclose(num.K @ y0[n:], num.Kf @ v0, rtol=1e-10, atol=1e-12 * np.abs(num.Kf).max())
