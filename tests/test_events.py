"""Dormand-Prince with event location (symride.nonlinear.events) against closed forms and the plain integrator.

The closed form: a mass on a spring and a Coulomb friction link to a fixed base, released from rest,
``m x'' = -k x - f`` with Karnopp's friction of stick band ``v_s``: while it slides the friction is ``+-F``
and the motion an arc of a harmonic oscillation about ``-+F/k``; it switches where the speed falls back to
``v_s`` (not at zero: the band), to sliding the other way while the spring force ``k |x|`` exceeds ``F``,
else it sticks (the relative acceleration held at zero: the mass creeps at ``+-v_s``).  Every switch time and
the displacement at every time follow from the arcs (:func:`coulomb_free`).
"""

from __future__ import annotations

import math
import re

import numba
import numpy as np
import pytest
from test_rhsgen import MODELS, _state, generated_rhs, two_friction_links

import symride
from symride.laws.physics import KIND_COULOMB, KIND_ORIFICE, KIND_STOP
from symride.nonlinear import events, kernels
from symride.nonlinear.simulate import DormandPrince, SimulationError, Simulator

M, K, F = 1.0, (2 * math.pi) ** 2, 0.4  # 1 Hz; the friction's offset F / k = 0.0101 m


def oscillator(v_stick):
    """The mass on a spring and a friction link to the base (numeric model, simulator)."""
    b = symride.ModelBuilder("coulomb_oscillator")
    b.coordinate("x")
    b.input("z0")
    for p, q in (("m", "mass"), ("k", "stiffness"), ("F", "force")):
        b.parameter(p, q)
    b.body("mass", mass="m", translation=["x"])
    b.link("a", "x - z0", spring="k", coulomb="F")
    b.parameter_set("nominal", {"m": M, "k": K, "F": F})
    num = symride.Model(b.build()).numeric()
    return num, Simulator(num, v_stick=v_stick)


def coulomb_free(x0, vs, t):
    """The switch times and x(t) of the oscillator released from rest at x0 (module notes)."""
    w = math.sqrt(K / M)
    sigma = -K * x0  # the force that would hold it: the spring's
    mode = 0 if abs(sigma) <= F else (1 if sigma > 0 else -1)
    tc, xc, vc = 0.0, x0, 0.0
    arcs, switches = [], []
    while mode != 0:
        c = -mode * F / K  # the centre of the arc: friction force mode * F
        R = math.hypot(xc - c, vc / w)
        psi0 = math.atan2(-vc / w, xc - c)  # x = c + R cos(psi), v = -R w sin(psi)
        end = (math.pi if mode == -1 else 2 * math.pi) - math.asin(vs / (R * w))
        arcs.append((tc, c, R, psi0))
        tc += (end - psi0) / w
        xc, vc = c + R * math.cos(end), -R * w * math.sin(end)
        switches.append(tc)
        sigma = -K * xc
        mode = 0 if abs(sigma) <= F else (1 if sigma > 0 else -1)
    x = np.empty(t.size)
    for i, ti in enumerate(t):
        if ti >= tc:  # stuck: the speed held at the band's edge
            x[i] = xc + vc * (ti - tc)
            continue
        t0, c, R, psi0 = [a for a in arcs if a[0] <= ti][-1]
        x[i] = c + R * math.cos(psi0 + w * (ti - t0))
    return np.array(switches), x


X0 = 0.093
T = np.arange(0, 3.0 * 256 + 1) / 256.0
ZERO_BASE = (np.array([1.0]), np.zeros((1, 1), dtype=complex))


def _run(sim, rtol, step_log=0, **kw):
    w, ca = ZERO_BASE
    return events.dopri_events(
        np.array([X0, 0.0]),
        T,
        1 / 256,
        rtol,
        rtol * 1e-3,
        10**6,
        *sim._args(w, ca, None, events=True),
        step_log=step_log,
        inner=events.inner_stages(sim._kind),
        **kw,
    )


@pytest.mark.parametrize("v_stick", [1e-3, 1e-4], ids=["band-1e-3", "band-1e-4"])
@pytest.mark.parametrize("rtol", [1e-6, 1e-9], ids=["rtol-1e-6", "rtol-1e-9"])
def test_switch_times_are_the_closed_forms(v_stick, rtol):
    """Four reversals, then the stick: each located where the arcs say, to 1e-6 s at rtol 1e-6 (the dense
    output's error over the speed's slope; measured 3e-8 to 2e-7 s) and 1e-9 s at 1e-9 (measured 8e-11 s)."""
    _, sim = oscillator(v_stick)
    exact, _ = coulomb_free(X0, v_stick, T)
    assert exact.size == 5
    run = _run(sim, rtol)
    assert run.status == 0
    assert run.switches == exact.size
    np.testing.assert_allclose(run.switch_times, exact, rtol=0, atol=1e-6 if rtol > 1e-8 else 1e-9)
    assert np.all(run.switch_laws == 0)


@pytest.mark.parametrize("rtol", [1e-4, 1e-7], ids=["rtol-1e-4", "rtol-1e-7"])
def test_no_accepted_step_straddles_a_switch(rtol):
    """Every switch of the closed form is the end of an accepted step (to the location's accuracy), and no
    accepted step's interior holds one."""
    _, sim = oscillator(1e-3)
    exact, _ = coulomb_free(X0, 1e-3, T)
    run = _run(sim, rtol, step_log=100_000)
    ends = np.concatenate([[0.0], run.step_ends])
    assert ends.size - 1 < 100_000 and ends[-1] == T[-1]
    tol = 1e-4 if rtol > 1e-6 else 1e-6
    for ts in exact:
        i = np.searchsorted(ends, ts)
        gap = min(abs(ends[i] - ts), abs(ends[i - 1] - ts))
        assert gap < tol, f"switch at {ts:.6f} s is {gap:.2e} s inside a step"
    assert np.all(np.diff(ends) > 0)


def test_error_falls_as_rtol():
    """The displacement's error against the closed form falls as rtol^1 (slope 0.85-1.3 from 1e-4 to 1e-9:
    the method's order kept through the switches), in under 0.7 of the plain integrator's steps at every rtol
    (measured 0.30-0.59: the plain one finds each switch by rejected steps)."""
    _, sim = oscillator(1e-3)
    _, x = coulomb_free(X0, 1e-3, T)
    rtols = np.array([1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9])
    runs = [_run(sim, r) for r in rtols]
    errs = np.array([np.max(np.abs(r.ys[:, 0] - x)) for r in runs])
    slope = np.polyfit(np.log(rtols), np.log(errs), 1)[0]
    assert 0.85 <= slope <= 1.3, (slope, errs)
    assert errs[-1] < 1e-9
    w, ca = ZERO_BASE
    plain = [
        kernels.dopri(np.array([X0, 0.0]), T, 1 / 256, r, r * 1e-3, 10**6, *sim._args(w, ca, None))[1] for r in rtols
    ]
    assert all(r.steps < 0.7 * p for r, p in zip(runs, plain)), ([r.steps for r in runs], plain)


@pytest.mark.parametrize("stuck", [False, True], ids=["sliding", "stuck"])
@pytest.mark.parametrize("name", MODELS + ["two_friction"], ids=MODELS + ["two_friction"])
def test_the_modes_it_chooses_give_the_plain_right_hand_side(name, stuck):
    """The mode-locked right-hand side with every mode free (it chooses as the plain one does, and records
    the choice) equals the plain right-hand side at random states; locked in the modes it recorded it gives
    the same again."""
    num = two_friction_links().numeric() if name == "two_friction" else symride.load(name).numeric()
    sim = Simulator(num)
    rng = np.random.default_rng(23)
    w = np.array([2 * np.pi * 1.3, 2 * np.pi * 4.1])
    ca = rng.normal(size=(2, len(num.inputs))) + 1j * rng.normal(size=(2, len(num.inputs)))
    n, L, m = num.M.shape[0], sim._kind.size, len(num.inputs)
    rhs = sim.rhs_function(False, events=True)
    coef = sim.rhs_source(False, events=True).coefficients
    base = kernels.base_data(w, ca, None)
    mo = events.event_slots(L, m)
    for t in rng.uniform(0, 5, size=6):
        y = _state(sim, rng, stuck)
        ref, ref_forces, *_ = generated_rhs(sim, t, y, w, ca)
        s = np.zeros(events.events_scratch_size(L, m))
        s[mo : mo + L] = events.MODE_FREE
        out = np.empty(2 * n)
        _call(rhs, t, y, out, coef, base, s)
        scale = np.max(np.abs(ref)) + np.max(np.abs(ref_forces))
        np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(s[:L], ref_forces, rtol=0, atol=1e-12 * scale)
        moded = np.isin(sim._kind, (KIND_COULOMB, KIND_ORIFICE, KIND_STOP))
        assert np.all(np.isin(s[mo : mo + L][moded], (-1.0, 0.0, 1.0)))
        assert np.all(s[mo : mo + L][~moded] == events.MODE_FREE)  # no modes: never locked
        assert np.all(s[mo + L : mo + 2 * L] >= 0)  # every chosen mode holds where it was chosen
        again = np.empty(2 * n)
        _call(rhs, t, y, again, coef, base, s)
        np.testing.assert_allclose(again, out, rtol=0, atol=1e-12 * scale)


@numba.njit
def _call(rhs, t, y, out, c, b, s):  # pragma: no cover - compiled
    rhs(t, kernels.ptr(y), kernels.ptr(out), kernels.ptr(c), kernels.ptr(b), kernels.ptr(s))


def _plain_and_events(num, rtol, duration, control="passive", reference=True):
    """A converged plain run (rtol 1e-11, or None), the run with events and the plain run at *rtol* under 12
    random-phase harmonics (0.5-8 Hz), and the events' bookkeeping."""
    sim = Simulator(num, control)
    rng = np.random.default_rng(5)
    f = np.linspace(0.5, 8.0, 12)
    w = 2 * np.pi * f
    ca = np.zeros((f.size, len(num.inputs)), dtype=complex)
    ca[:, 0] = 2.0 * np.exp(2j * np.pi * rng.uniform(size=f.size)) / np.sqrt(f.size)
    t = np.arange(int(duration * 256) + 1) / 256.0
    ref = sim.run(t, w, ca, integrator=DormandPrince(rtol=1e-11, atol=1e-14, events=False)) if reference else None
    integ = DormandPrince(rtol=rtol, atol=rtol * 1e-3, events=True)
    got = sim.run(t, w, ca, integrator=integ)
    plain = sim.run(t, w, ca, integrator=DormandPrince(rtol=rtol, atol=rtol * 1e-3, events=False))
    return ref, got, plain, integ.last_run


def _rms_error(a, ref):
    return float(np.sqrt(np.mean((a - ref) ** 2)) / np.sqrt(np.mean(ref**2)))


@pytest.mark.parametrize(
    "name, over",
    [
        ("seat_bounce", {}),
        ("seat_bounce", {"dz": 0.012}),
        ("seat_longitudinal", {}),
        ("seat_lateral", {}),
        ("seat_pitch", {}),
        ("two_friction", {}),
    ],
    ids=[
        "seat_bounce",
        "seat_bounce-tight-stops",
        "seat_longitudinal",
        "seat_lateral",
        "seat_pitch",
        "two-friction-links",
    ],
)
def test_events_meet_the_converged_run_more_closely_than_plain(name, over):
    """Stick-slip, stops hit hard, two coupled friction links, an orifice at rest at the (rigid) start, 8 s:
    at rtol 1e-7 the accelerations with events are within 1e-5 of a converged plain run (rtol 1e-11; the two
    agree to 1e-8 at that rtol), at least three times closer than the plain run at the same rtol, in fewer
    step attempts."""
    num = two_friction_links().numeric() if name == "two_friction" else symride.load(name).numeric(**over)
    ref, got, plain, run = _plain_and_events(num, 1e-7, 8.0)
    assert run.status == 0 and run.switches > 0
    err, err_plain = _rms_error(got.qdd, ref.qdd), _rms_error(plain.qdd, ref.qdd)
    assert err < 1e-5
    assert err < err_plain / 3
    assert got.steps < plain.steps


def test_laws_without_modes_take_the_plain_steps():
    """A semi-active damper under skyhook control has no modes (its switches are left to the error control,
    as without events): with events the steps and the samples are the plain integrator's."""
    num = symride.load("seat_onoff").numeric()
    assert Simulator(num).laws == ["suspension.semiactive"]
    _, got, plain, run = _plain_and_events(num, 1e-6, 2.0, control="skyhook", reference=False)
    assert run.switches == 0
    assert got.steps == plain.steps
    for a, b in ((got.q, plain.q), (got.qdd, plain.qdd), (got.forces, plain.forces)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.max(np.abs(b)))


@pytest.mark.parametrize(
    "zeroed, watched",
    [({"Fz": 0.0, "Cz": 0.0, "Ksz": 0.0}, set()), ({"Fz": 0.0}, {"suspension.orifice", "suspension.stop"})],
    ids=["every-law-zero", "friction-zero"],
)
def test_laws_without_force_are_not_watched(zeroed, watched):
    """A law whose coefficient is zero exerts no force: its switches are not located (it chooses its branch at
    every evaluation).  With every law zero the run is the plain integrator's, bit for bit; with the friction
    zero no switch is the friction's."""
    num = symride.load("seat_bounce").numeric("optimal", **zeroed)
    sim = Simulator(num)
    flags = events.inner_stages(sim._kind, sim._p1)
    assert {law for law, f in zip(sim.laws, flags) if f >= 0} == watched
    _, got, plain, run = _plain_and_events(num, 1e-6, 4.0, reference=False)
    if not watched:
        assert run.switches == 0 and got.steps == plain.steps
        np.testing.assert_array_equal(got.qdd, plain.qdd)
    else:
        friction = sim.laws.index("suspension.coulomb")
        assert run.switches > 0 and friction not in set(run.switch_laws[: run.switches].tolist())


def test_events_must_be_a_bool():
    with pytest.raises(SimulationError, match="events must be True or False, got 'yes'"):
        DormandPrince(events="yes")


@pytest.mark.parametrize("name", ["two_friction", "seat_bounce", "seat_onoff"], ids=["two-friction", "bounce", "onoff"])
def test_the_mode_locked_source_is_made_of_indices_and_numbers_only(name):
    """No text of a model file reaches the mode-locked source either: beside the plain source's names only the
    generator's own (modes, switching functions, stuck forces) with law indices."""
    num = two_friction_links().numeric() if name == "two_friction" else symride.load(name).numeric()
    source = Simulator(num).rhs_source(events=True).source
    plain = Simulator(num).rhs_source().source
    words = set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", source)) - set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", plain))
    assert {x for x in words if not re.fullmatch(r"(md|mm|nx|sg)\d+", x)} <= {"modes", "locked", "events", "max", "abs"}
    assert "modes locked (events)" in source.splitlines()[0]
