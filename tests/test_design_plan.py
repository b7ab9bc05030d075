"""The design problems' evaluation plan (symride.design.plan) against the general path it stands in for.

The general path (an evaluator with ``plan = None``) is the reference: the plan must give the same objective,
constraints, maxima' frequencies, convergence and warnings to rounding, on seeded random designs in each
covered problem's box, and the same Hooke-Jeeves optimum; what it does not cover falls back to that path.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from symride.analysis import peaks
from symride.design import kernels, optimize
from symride.design import plan as plan_module
from symride.design import problems as problems_module
from symride.design.plan import EvaluationPlan, _modes, plan_for
from symride.design.problems import ProblemEvaluator, load_problem, problem_from_data

#: relative difference allowed between the plan and the general path: rounding (bounce_seat: below 1e-13 over
#: its Hooke-Jeeves path and 50 random designs, benchmarks/results/design.json)
RTOL = 1e-10
#: ... and for a maximum on a near-undamped mode (the roll isolator's, damping ratio ~2e-4: flagged unbounded),
#: which grows as 1 / zeta^2, so the rounding of zeta (eps |lambda| absolute, eps / zeta relative) is amplified:
#: measured up to 6.5e-11
RTOL_UNBOUNDED = 1e-8
#: problems the plan covers (one link with nonlinear laws, maxima and rss objectives) and designs per problem
COVERED = ["bounce_seat", "lateral_seat_1", "lateral_seat_2", "longitudinal_seat", "roll_isolator"]
DESIGNS = 4


def _pair(name):
    p = load_problem(name)
    fast, general = ProblemEvaluator(p), ProblemEvaluator(p)
    general.plan = None
    return p, fast, general


def _random_designs(p, n, seed):
    rng = np.random.default_rng(seed)
    return [{v: float(lo + (hi - lo) * rng.random()) for v, (lo, hi) in p.variables.items()} for _ in range(n)]


def _assert_same(a, b):
    rtol = RTOL_UNBOUNDED if b.unbounded else RTOL
    assert a.objective == pytest.approx(b.objective, rel=rtol, abs=0)
    assert a.converged == b.converged
    assert a.warnings == b.warnings
    assert a.feasible == b.feasible
    assert a.values == b.values
    if b.objective_frequency is not None:
        assert a.objective_frequency == pytest.approx(b.objective_frequency, rel=1e-6)
    assert len(a.constraints) == len(b.constraints)
    for ca, cb in zip(a.constraints, b.constraints):
        assert set(ca) == set(cb)
        assert ca["label"] == cb["label"] and ca["max"] == cb["max"] and ca["min"] == cb["min"]
        assert ca["value"] == pytest.approx(cb["value"], rel=rtol, abs=0)
        assert ca["g"] == pytest.approx(cb["g"], rel=rtol, abs=1e-12)
        assert ca["unbounded"] == cb["unbounded"]
        # the maximum's abscissa: the zoom stops at 1e-4 of its bracket, so it is found to that, not rounding
        assert ca["frequency_hz"] == pytest.approx(cb["frequency_hz"], rel=1e-6)


@pytest.mark.parametrize("name", COVERED, ids=COVERED)
def test_covered_problems_get_a_plan(name):
    assert isinstance(ProblemEvaluator(load_problem(name)).plan, EvaluationPlan)


@pytest.mark.parametrize("name", COVERED, ids=COVERED)
def test_plan_equals_the_general_path_on_random_designs(name):
    p, fast, general = _pair(name)
    designs = _random_designs(p, DESIGNS, seed=sum(map(ord, name)))
    if set(p.variables) <= set(p.thesis_optimum):
        designs.append({v: p.thesis_optimum[v] for v in p.variables})
    for x in designs:
        values = {**fast.fixed, **x}
        assert fast.plan(values) is not None, x  # evaluated by the plan, not by the fallback
        _assert_same(fast(x), general(x))


@pytest.mark.parametrize(
    "corner", ["low", "high", "no_friction_no_damper"], ids=["low corner", "high corner", "Fz = Cz = 0"]
)
def test_plan_equals_the_general_path_at_the_corners_of_the_bounce_seat_box(corner):
    p, fast, general = _pair("bounce_seat")
    x = {v: (lo if corner != "high" else hi) for v, (lo, hi) in p.variables.items()}
    if corner == "no_friction_no_damper":
        x = {**x, "Kc": 20000.0, "Kz": 8000.0}
    _assert_same(fast(x), general(x))


def test_hooke_jeeves_takes_the_same_path_with_and_without_the_plan(monkeypatch):
    fast = optimize("bounce_seat")
    monkeypatch.setattr(problems_module, "plan_for", lambda ev: None)
    general = optimize("bounce_seat")
    assert fast.evaluations == general.evaluations
    assert dict(fast.optimum) == dict(general.optimum)
    assert fast.objective == pytest.approx(general.objective, rel=RTOL, abs=0)
    assert fast.feasible == general.feasible


def _seat_problem(**changes):
    data = {
        "name": "seat_variant",
        "model": "seat_bounce",
        "set": "optimal",
        "variables": {"Kz": [5000.0, 12000.0], "Cz": [0.0, 500.0]},
        "objective": {"kind": "rss_iso", "axis": "vertical", "band": [1.0, 3.0]},
        "constraints": [{"kind": "peak_travel_psd", "link": "suspension", "band": [0.1, 20.0], "max": 2.7778e-4}],
    }
    data.update(changes)
    return problem_from_data(data)


@pytest.mark.parametrize(
    "changes",
    [
        {"constraints": [{"kind": "rms_travel", "link": "suspension", "max": 0.02}]},
        {"objective": {"kind": "weighted_rms", "axis": "vertical"}},
        {"method": "linear"},
        {"constraints": [{"kind": "natural_frequency", "coordinate": "z1", "min": 1.0}]},
    ],
    ids=["an integral constraint", "a criterion objective", "the linear method", "a natural frequency"],
)
def test_problems_the_plan_does_not_cover_get_none_and_the_general_path(changes):
    p = _seat_problem(**changes)
    ev = ProblemEvaluator(p)
    assert ev.plan is None
    assert math.isfinite(ev({"Kz": 7167.0, "Cz": 400.0}).objective)


@pytest.mark.parametrize("name", ["cab5_roll", "cab5_lateral"], ids=["cab5_roll", "cab5_lateral"])
def test_a_linear_model_gets_no_plan(name):
    assert plan_for(ProblemEvaluator(load_problem(name))) is None


def test_a_design_with_an_overdamped_mode_is_the_plan_s_and_equals_the_general_path():
    # a cushion damped far past critical: the operator's mode is a pair of real roots, a mode without a
    # resonance, which no panel or seed reads
    p = _seat_problem(equal={"Cc": 2.0e5})
    fast, general = ProblemEvaluator(p), ProblemEvaluator(p)
    general.plan = None
    x = {"Kz": 7167.0, "Cz": 400.0}
    assert fast.plan({**fast.fixed, **x}) is not None
    _assert_same(fast(x), general(x))


def test_an_undamped_design_falls_back_to_the_general_path():
    # no cushion damping, no friction, no damper: the linearized seat is undamped (its travel PSD peak is
    # infinite); the plan leaves it to the general path, which says so
    p = _seat_problem(equal={"Cc": 0.0}, variables={"Kz": [5000.0, 12000.0], "Cz": [0.0, 500.0], "Fz": [0.0, 40.0]})
    ev = ProblemEvaluator(p)
    x = {"Kz": 7167.0, "Cz": 0.0, "Fz": 0.0}
    assert ev.plan is not None and ev.plan({**ev.fixed, **x}) is None
    e = ev(x)
    assert e.constraints[0]["value"] == math.inf and e.unbounded and not e.converged


@pytest.mark.parametrize(
    ("m", "c", "k", "fn", "zeta"),
    [(1.0, 1.0, 4.0, 2.0 / (2 * math.pi), 0.25), (2.0, 0.4, 50.0, 5.0 / (2 * math.pi), 0.02)],
    ids=["zeta 0.25", "zeta 0.02"],
)
def test_modes_of_a_one_dof_oscillator_are_its_closed_form(m, c, k, fn, zeta):
    ((f, z),) = _modes(np.array([[m]]), np.array([[c]]), np.array([[k]]))
    assert f == pytest.approx(fn, rel=1e-13) and z == pytest.approx(zeta, rel=1e-13)


def test_an_overdamped_mode_has_no_resonance():
    assert _modes(np.array([[1.0]]), np.array([[2.1]]), np.array([[1.0]])) == []


@pytest.mark.parametrize(("c", "k"), [(0.0, 1.0), (0.0, 0.0), (1.0, 0.0)], ids=["undamped", "rigid", "damped rigid"])
def test_modes_leave_other_roots_to_the_general_path(c, k):
    assert _modes(np.array([[1.0]]), np.array([[c]]), np.array([[k]])) is None


@pytest.mark.parametrize("n", [2, 3], ids=["Cramer 2x2", "elimination 3x3"])
def test_output_responses_equal_a_dense_solve(n):
    rng = np.random.default_rng(n)
    M = np.diag(rng.uniform(1, 5, n))
    C, K = (lambda a: a @ a.T)(rng.normal(size=(n, n))), (lambda a: a @ a.T + n * np.eye(n))(rng.normal(size=(n, n)))
    Cf, Kf = rng.normal(size=(n, 2)), rng.normal(size=(n, 2))
    rows_q, rows_q0 = rng.normal(size=(3, n)), rng.normal(size=(3, 2))
    w = np.geomspace(0.1, 30, 50)
    H = np.empty((w.size, 3, 2), dtype=complex)
    assert kernels.output_responses(
        M, C, K, Cf, Kf, rows_q, rows_q0, w, np.empty((n, n), complex), np.empty((n, 2), complex), H
    )
    Z = K[None] - (w**2)[:, None, None] * M[None] + 1j * w[:, None, None] * C[None]
    X = np.linalg.solve(Z, Kf[None] + 1j * w[:, None, None] * Cf[None])
    np.testing.assert_allclose(H, np.einsum("oi,fij->foj", rows_q, X) + rows_q0[None], rtol=1e-12, atol=1e-14)


def test_a_singular_dynamic_stiffness_is_reported_not_divided_by():
    M, C, K = np.eye(2), np.zeros((2, 2)), np.diag([1.0, 4.0])
    H = np.empty((1, 1, 1), dtype=complex)
    ok = kernels.output_responses(
        M,
        C,
        K,
        np.zeros((2, 1)),
        np.ones((2, 1)),
        np.ones((1, 2)),
        np.zeros((1, 1)),
        np.array([1.0]),
        np.empty((2, 2), complex),
        np.empty((2, 1), complex),
        H,
    )
    assert not ok


@pytest.mark.parametrize(
    "design",
    [
        {"Kc": 12000.0, "Kz": 7167.0, "Fz": 38.0, "Cz": 400.0},
        {"Kc": 30000.0, "Kz": 5000.0, "Fz": 0.0, "Cz": 500.0},
        {"Kc": 10000.0, "Kz": 12000.0, "Fz": 40.0, "Cz": 0.0},
    ],
    ids=["thesis design", "no friction", "no damper"],
)
def test_compiled_fixed_point_takes_the_general_iteration_s_steps(design, monkeypatch):
    ev = ProblemEvaluator(load_problem("bounce_seat"))
    num = ev.model.numeric("optimal", **design)
    nl = plan_module.NonlinearLinks(num)
    w, A, q0 = ev.plan._link_terms(num, nl.G, nl.G0, ev.f, ev.plan.S_grid)
    compiled = ev.plan._fixed_point(nl, A, q0, w, ev.plan.trap, None)
    monkeypatch.setattr(plan_module, "_compiled_laws", lambda nl: None)  # the general path's iteration
    general = ev.plan._fixed_point(nl, A, q0, w, ev.plan.trap, None)
    assert compiled[3] and general[3] and compiled[4] == general[4]  # converged, in as many iterations
    for a, b in zip(compiled[:3], general[:3]):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=0)


def test_band_maximum_takes_a_zoom_and_counts_its_evaluations():
    fn, z = 1.0, 1e-3

    def H2(f):
        return (1 + (2 * z * f / fn) ** 2) / ((1 - (f / fn) ** 2) ** 2 + (2 * z * f / fn) ** 2)

    g = np.geomspace(0.1, 10, 300)
    plain = peaks.band_maximum(H2, (0.1, 10), grid=g, values=H2(g), modes=[(fn, z)])
    seen = []

    def zoom(brackets, xtol):  # the default zoom, run by the caller, which counts its own evaluations
        def evaluate(f):
            seen.append(np.size(f))
            return H2(np.asarray(f))

        found = peaks._zoom(evaluate, brackets, xtol)
        return found, sum(seen)

    own = peaks.band_maximum(H2, (0.1, 10), grid=g, values=H2(g), modes=[(fn, z)], zoom=zoom)
    assert (own.value, own.frequency, own.evaluations) == (plain.value, plain.frequency, plain.evaluations)
    # the closed form: |T|^2 of base excitation peaks at r^2 = (sqrt(1 + 8 zeta^2) - 1) / (4 zeta^2)
    r = math.sqrt((math.sqrt(1 + 8 * z * z) - 1) / (4 * z * z))
    assert own.value == pytest.approx(H2(r * fn), rel=1e-9) and own.frequency == pytest.approx(r * fn, rel=1e-6)
