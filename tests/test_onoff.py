"""Semi-active on-off seat (thesis ch. 7): Table 7.1 and the random-input improvement.

Table 7.1's cells are re-run by ``python studies/table_7_1.py [--readings]`` (docs/thesis.md).
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import symride
from symride.excitation.library import get_excitation
from symride.excitation.timeseries import sine_series, welch
from symride.nonlinear.simulate import Simulator

NUM = symride.load("seat_onoff").numeric("optimal")
FN = math.sqrt(7167 / 89.5) / (2 * math.pi)
RATIOS = [0.25, 0.40, 0.50, 0.75, 1.0, 1.4, 1.75, 2.0, 2.5]
PASSIVE = [1.08, 1.17, 1.20, 1.22, 1.16, 1.02, 0.78, 0.64, 0.43]
AMPLITUDE = 4.94  # documented in models/seat_onoff.toml


def test_passive_column_of_table_7_1_is_reproduced():
    sim = Simulator(NUM, "passive")
    t = np.array([sim.harmonic("z0", AMPLITUDE, r * FN, "z1").transmissibility for r in RATIOS])
    assert float(np.sqrt(np.mean((t - PASSIVE) ** 2))) < 0.02


# Table 7.1 as printed, (on-cycle, off-cycle); None is its "--"
TABLE_7_1 = {
    "scheme1": dict(
        zip(
            RATIOS,
            [
                (1.12, None),
                (1.16, None),
                (1.07, 1.04),
                (1.20, 1.06),
                (1.16, 0.93),
                (0.94, 0.58),
                (0.70, 0.38),
                (0.56, 0.29),
                (0.37, 0.18),
            ],
        )
    ),
    "scheme2": dict(
        zip(
            RATIOS,
            [
                (1.04, None),
                (1.01, 1.03),
                (None, 1.20),
                (1.08, 1.62),
                (1.16, 1.14),
                (0.91, 0.59),
                (0.65, 0.37),
                (0.51, 0.30),
                (0.33, 0.19),
            ],
        )
    ),
}
ABOVE = [(law, r, phase) for law in TABLE_7_1 for r in RATIOS if r >= 1.0 for phase in (0, 1)]


def _cell(law, r, **options):
    return Simulator(NUM, law).harmonic("z0", AMPLITUDE, r * FN, "z1", **options)


@pytest.mark.parametrize("law, r, phase", ABOVE, ids=[f"{l}-{r}-{'on' if p == 0 else 'off'}" for l, r, p in ABOVE])
def test_cells_from_resonance_up_match_table_7_1(law, r, phase):
    """From f/fn = 1 up both schemes' on- and off-cycle peaks are the table's within 0.075."""
    resp = _cell(law, r)
    assert resp.converged
    assert (resp.peak_on, resp.peak_off)[phase] == pytest.approx(TABLE_7_1[law][r][phase], abs=0.075)


BELOW_AGREEING = [
    ("scheme2", 0.25, 0, 0.02),
    ("scheme2", 0.75, 1, 0.02),
    ("scheme1", 0.25, 0, 0.03),
    ("scheme1", 0.75, 0, 0.02),
]


@pytest.mark.parametrize(
    "law, r, phase, tol", BELOW_AGREEING, ids=[f"{l}-{r}-{'on' if p == 0 else 'off'}" for l, r, p, _ in BELOW_AGREEING]
)
def test_cells_below_resonance_that_agree(law, r, phase, tol):
    """The below-resonance cells the printed laws reproduce (the others: docs/thesis.md)."""
    resp = _cell(law, r)
    assert (resp.peak_on, resp.peak_off)[phase] == pytest.approx(TABLE_7_1[law][r][phase], abs=tol)


def test_scheme2_is_best_at_the_lowest_ratio():
    """Sect. 7.5.1: scheme II 'performs superior to passive as well as ... scheme I, during extremely low
    frequency excitations' -- at f/fn = 0.25 (1.04 against 1.08 and 1.12 in the table)."""
    t = {law: _cell(law, 0.25).transmissibility for law in ("passive", "scheme1", "scheme2")}
    assert t["scheme2"] < t["passive"] - 0.03 and t["scheme2"] < t["scheme1"] - 0.03


@pytest.mark.parametrize("r", [0.4, 0.5], ids=["0.4", "0.5"])
def test_scheme2_low_ratio_peak_is_the_spring_force_of_a_larger_stroke(r):
    """Why scheme II's cells at f/fn = 0.4-0.5 exceed the table's (and the passive's): the peak sits where
    the relative velocity, hence the damper force, is zero (the off -> on switch), so it is the spring
    force K max|z1 - z0| / M alone, and the stroke grows because the damper is off while the seat moves
    away from equilibrium."""
    resp, passive = _cell("scheme2", r), _cell("passive", r)
    stroke = [np.max(np.abs(p.q[:, 0] - p.x0[:, 0])) for p in (resp.last_period, passive.last_period)]
    assert resp.transmissibility == pytest.approx(7167 * stroke[0] / (89.5 * AMPLITUDE), rel=1e-3)
    assert stroke[0] > 1.2 * stroke[1]


CONVERGENCE = [(law, r) for law in ("scheme1", "scheme2") for r in (0.25, 0.40, 0.50, 0.75)]


@pytest.mark.slow
@pytest.mark.parametrize("law, r", CONVERGENCE, ids=[f"{l}-{r}" for l, r in CONVERGENCE])
def test_low_ratio_cells_are_converged_in_step_and_tolerance(law, r):
    """The cells below resonance do not move with the sampling (4x) or the steady-state tolerance (100x)."""
    coarse, fine = _cell(law, r), _cell(law, r, samples_per_period=1600, tol=1e-5, max_periods=200)
    assert coarse.converged
    for a, b in (
        (coarse.transmissibility, fine.transmissibility),
        (coarse.peak_on, fine.peak_on),
        (coarse.peak_off, fine.peak_off),
    ):
        assert a == pytest.approx(b, abs=2e-3)


def _reference_peak(law: str, r: float, periods: int = 12) -> float:
    """Steady-state peak |z1''| / A by event-located Dormand-Prince 8(5,3) (scipy), restarted at every
    switch of the damper ((z1 - z0)(z1' - z0') changing sign): no switching error, an independent integrator."""
    M, K, C, eps = 89.5, 7167.0, 3000.0, 0.05
    w = 2 * math.pi * r * FN
    T = 2 * math.pi / w

    def switch(t, y, on):  # >= 0 where eq. 7.11 has the damper on
        return -y[0] * y[1]

    def rhs(t, y, on):
        d, v = y
        return [v, -(K * d + (C if on else eps * C) * v * abs(v)) / M - AMPLITUDE * math.sin(w * t)]

    H = 1 / (1 - r * r) - 1 if abs(1 - r * r) > 0.05 else 0.0
    t, y, peak = 0.0, np.array([0.0, -H * AMPLITUDE / w]), 0.0
    while t < periods * T:
        on = True
        if law != "passive":
            after = y + 1e-9 * T * np.array(rhs(t, y, True))  # the state just after a switch decides
            on = switch(t, after, True) >= 0.0
            switch.terminal, switch.direction = True, (-1 if on else 1)  # leaving this state only
        sol = solve_ivp(
            rhs,
            (t, periods * T),
            y,
            method="DOP853",
            rtol=1e-10,
            atol=1e-12,
            args=(on,),
            events=None if law == "passive" else switch,
            dense_output=True,
            max_step=T / 40,
        )
        if sol.t[-1] > (periods - 1) * T:
            ts = np.linspace(max(t, (periods - 1) * T), sol.t[-1], 4000)
            d, v = sol.sol(ts)
            acc = -(K * d + (C if on else eps * C) * v * np.abs(v)) / M
            peak = max(peak, float(np.max(np.abs(acc))))
        t, y = sol.t[-1], sol.y[:, -1].copy()
    return peak / AMPLITUDE


REFERENCE = [("scheme2", r) for r in (0.25, 0.40, 0.50, 0.75, 1.4, 2.0)] + [("passive", r) for r in (0.4, 1.0)]


@pytest.mark.parametrize("law, r", REFERENCE, ids=[f"{l}-{r}" for l, r in REFERENCE])
def test_cells_match_an_independent_event_located_integration(law, r):
    assert _cell(law, r).transmissibility == pytest.approx(_reference_peak(law, r), abs=2e-3)


LAWS = ("passive", "scheme1", "scheme2")


@pytest.mark.parametrize("law", LAWS, ids=LAWS)
def test_quasi_static_limit_is_one(law):
    """f/fn -> 0: the seat follows the floor, |z1''/z0''| -> 1 whatever the damper does (r = 0.05: the
    spring's static term 1/(1 - r^2) = 1.0025)."""
    assert _cell(law, 0.05).transmissibility == pytest.approx(1.0, abs=0.004)


PASSIVE_LIMIT = [(law, r) for law in ("scheme1", "scheme2") for r in (0.4, 0.75, 2.0)]


@pytest.mark.parametrize("law, r", PASSIVE_LIMIT, ids=[f"{l}-{r}" for l, r in PASSIVE_LIMIT])
def test_off_coefficient_equal_to_on_is_the_passive_damper(law, r):
    """C'z = Cz: switching changes nothing, the cells are the passive column's."""
    sim = Simulator(symride.load("seat_onoff").numeric("optimal", off_fraction=1.0), law)
    a = sim.harmonic("z0", AMPLITUDE, r * FN, "z1")
    b = _cell("passive", r)
    assert a.peak == pytest.approx(b.peak, rel=1e-9) and a.first_harmonic == pytest.approx(b.first_harmonic, rel=1e-9)


UNDAMPED = (0.25, 0.5, 0.75, 1.4, 2.0, 2.5)


@pytest.mark.parametrize("r", UNDAMPED, ids=[str(r) for r in UNDAMPED])
def test_vanishing_damper_is_the_undamped_closed_form(r):
    """Cz -> 0: scheme II's seat is the undamped oscillator, |z1''/z0''| = 1 / |1 - r^2|."""
    sim = Simulator(symride.load("seat_onoff").numeric("optimal", Cz=1e-9), "scheme2")
    assert sim.harmonic("z0", AMPLITUDE, r * FN, "z1").transmissibility == pytest.approx(1 / abs(1 - r * r), rel=1e-6)


def test_force_traces_balance():
    """M z1'' + Kz (z1 - z0) + F_d = 0 at every sample (Figs. 7.4-7.15)."""
    resp = Simulator(NUM, "scheme1").harmonic("z0", AMPLITUDE, FN, "z1")
    p = resp.last_period
    inertia = NUM.values["M1"] * p.qdd[:, 0]
    spring = NUM.values["Kz"] * (p.q[:, 0] - p.x0[:, 0])
    damper = p.forces[:, 0]
    np.testing.assert_allclose(inertia + spring + damper, 0.0, atol=1e-9 * np.abs(inertia).max())
    assert p.on.any() and (~p.on).any()


def test_random_input_improvement_near_2_6_hz():
    series = sine_series(get_excitation("silsoe_approx"), f_min=0.1, f_max=10.0, df=0.01, seed=3, axes=["z"])
    ms = {}
    for law in ("passive", "scheme1", "scheme2"):
        r = Simulator(NUM, law).random(series, 150.0, 64.0)
        ms[law] = welch(r.history(["z1"]), nperseg=64 * 25).mean_square("z1", 2.4, 2.8)
    assert 1 - ms["scheme1"] / ms["passive"] > 0.3
    assert ms["scheme2"] < ms["scheme1"]
