"""The force-law table (symride.laws): registration, the laws added through it, and every layer reading it."""

import math
import sys

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

import symride
from symride.design.sweep import _stop_travels
from symride.errors import ForceLawError, ModelFileError, SymrideError
from symride.laws import (
    FORCE_LAWS,
    LAW_PHYSICS,
    ForceLaw,
    GeneratedPhysics,
    LawPhysics,
    first_harmonic,
    gaussian_expectation,
    law_physics,
    physics_class,
    register_law,
)
from symride.laws.air_spring import P_ATM, AirSpring, static_state
from symride.laws.tabulated import MAX_BYTES, MAX_ROWS, TabulatedLaw
from symride.modelfile.loader import load_model_file, parse_model_text
from symride.nonlinear.eqlin import NonlinearLinks, harmonic_linearization
from symride.nonlinear.gaussian import gaussian_linearization
from symride.nonlinear.simulate import Simulator
from symride.report.builder import write_report
from symride.report.recipe import ReportRecipe
from symride.symbolic.laws import _register_symbolic, force_law_class


def one_dof(
    law_line: str, values: dict, *, extra_params: str = "", linear: str = 'damper = "c"', name: str = "one_dof_law"
) -> str:
    """A mass m on a link carrying *law_line* (and *linear*) to the floor, with the set "optimal"."""
    vals = ", ".join(f"{k} = {v!r}" for k, v in values.items())
    return f"""
name = "{name}"
title = "a mass on one law"
[[coordinates]]
name = "z1"
[[inputs]]
name = "z0"
[parameters]
m = {{ quantity = "mass" }}
c = {{ quantity = "damping" }}
{extra_params}
[[bodies]]
name = "mass"
mass = "m"
translation = ["z1"]
[[links]]
name = "suspension"
deflection = "z1 - z0"
{law_line}
{linear}
[sets.optimal]
values = {{ {vals} }}
[ride]
operator = {{ vertical = "z1" }}
floor = {{ vertical = "z0" }}
suspension = ["suspension"]
"""


CUBIC_PARAMS = 'k = { quantity = "stiffness" }\nk3 = { quantity = "cubic_stiffness" }'


def cubic_model(k3: float, c: float = 150.0, m: float = 100.0, k: float = 4e4):
    return symride.Model(
        parse_model_text(
            one_dof('cubic = { k = "k", k3 = "k3" }', dict(m=m, c=c, k=k, k3=k3), extra_params=CUBIC_PARAMS)
        )
    )


# --------------------------------------------------------------------------- the cubic (Duffing) spring

CUBIC_CASES = [(4e8, 150.0), (-2e6, 150.0), (0.0, 150.0), (4e9, 40.0)]
CUBIC_IDS = ["hardening", "softening", "linear-k3-0", "stiff-light-damping"]


@pytest.mark.parametrize("k3, c", CUBIC_CASES, ids=CUBIC_IDS)
def test_cubic_harmonic_balance_is_duffings_amplitude_equation(k3, c):
    # m u'' + c u' + k u + k3 u^3 = -m A sin(w t): the first harmonic balances when
    # U^2 ((k + 3/4 k3 U^2 - m w^2)^2 + (c w)^2) = (m A)^2  (the closed form of the harmonic balance)
    m, k, A = 100.0, 4e4, 1.5
    num = cubic_model(k3, c).numeric("optimal")
    f = np.geomspace(1.0, 8.0, 60)
    r = harmonic_linearization(num, "z0", A, f, ["z1", "suspension"])
    assert r.status == "converged"
    U, w = r.amplitude_U[:, 0], 2 * np.pi * f
    residual = U * np.sqrt((k + 0.75 * k3 * U**2 - m * w**2) ** 2 + (c * w) ** 2) / (m * A) - 1.0
    assert np.max(np.abs(residual)) < 1e-6
    assert_allclose(r.k_eq[:, 0], k + 0.75 * k3 * U**2, rtol=1e-12)
    assert_allclose(r.c_eq[:, 0], 0.0, atol=1e-9)


@pytest.mark.parametrize(
    "k3, c, A",
    [(-2e7, 200.0, 0.5), (5e7, 300.0, 0.5), (1e8, 400.0, 0.6), (-5e7, 300.0, 0.4)],
    ids=["softening", "hardening", "harder", "softer"],
)
def test_cubic_resonance_lies_on_the_damped_backbone(k3, c, A):
    # the largest amplitude of the harmonic balance is where d/dw of its amplitude equation vanishes:
    # k + 3/4 k3 U^2 - m w^2 = c^2 / (2 m), Duffing's backbone w^2 = (k + 3/4 k3 U^2) / m shifted by the damping;
    # the peak moves off the linear resonance (3.18 Hz) with the sign of k3 (single-valued curves: no jump)
    m, k = 100.0, 4e4
    num = cubic_model(k3, c=c).numeric("optimal")
    f = np.linspace(2.0, 6.0, 4001)
    r = harmonic_linearization(num, "z0", A, f, ["suspension"])
    U = r.amplitude_U[:, 0]
    i = int(np.argmax(U))
    assert np.max(np.abs(np.diff(U))) < 0.01 * U[i]  # no jump on this curve
    peak_hz = math.sqrt((k + 0.75 * k3 * U[i] ** 2 - c**2 / (2 * m)) / m) / (2 * math.pi)
    assert abs(f[i] - peak_hz) <= 1e-3  # the grid's spacing
    assert (f[i] - math.sqrt(k / m) / (2 * math.pi)) * k3 > 0


@pytest.mark.parametrize("k3, c", CUBIC_CASES, ids=CUBIC_IDS)
def test_cubic_gaussian_is_k_plus_3_k3_sigma_squared(k3, c):
    m, k = 100.0, 4e4
    num = cubic_model(k3, c).numeric("optimal")
    f = np.geomspace(0.5, 20.0, 400)
    psd = symride.get_excitation("iso_tractor_class2", f)
    g = gaussian_linearization(num, psd, ["suspension"], f, rtol=1e-10)
    assert g.linearization.converged.all()
    keq = g.linearization.k_eq[0, 0]
    # the deflection variance of the SDOF with k_eq, computed here from its closed-form transfer function
    w = 2 * np.pi * f
    H = 1.0 / (keq - m * w**2 + 1j * c * w)  # deflection per unit base force m a0 / m
    S = psd.auto["vertical"] if "vertical" in psd.auto else next(iter(psd.auto.values()))
    integrand = np.abs(m * H) ** 2 * S
    var = float(np.sum((integrand[1:] + integrand[:-1]) / 2 * np.diff(f)))
    assert keq == pytest.approx(k + 3 * k3 * var, rel=1e-8)


@pytest.mark.parametrize("k3, sigma", [(4e8, 0.01), (-1e7, 0.02), (3e9, 0.001)], ids=["hard", "soft", "small"])
def test_cubic_closed_forms_equal_the_numerical_fallbacks(k3, sigma):
    phys = law_physics(cubic_model(k3).numeric("optimal"), cubic_model(k3).numeric("optimal").nonlinear_laws[0])
    U = np.array([0.0, sigma, 3 * sigma])
    c, k = phys.harmonic(7.0, U)
    c_num, k_num = first_harmonic(phys.force, 7.0, U)
    assert_allclose(k, k_num, rtol=1e-12)
    assert_allclose(c_num, 0.0, atol=1e-6)
    assert phys.gaussian(sigma, 0.1)[1] == pytest.approx(gaussian_expectation(phys.force, sigma, 0.1)[1], rel=1e-12)


def test_cubic_simulation_matches_its_harmonic_linearization_off_resonance():
    # far above resonance the motion is nearly harmonic: the simulated first harmonic of the relative
    # deflection agrees with the describing-function amplitude within a per cent
    num = cubic_model(4e8, c=400.0).numeric("optimal")
    f, A = 9.0, 3.0
    r = harmonic_linearization(num, "z0", A, [f], ["suspension"])
    h = Simulator(num).harmonic("z0", A, f, "suspension", max_periods=60)
    assert h.converged
    # first_harmonic of the output acceleration over A: deflection = acceleration / w^2
    assert h.first_harmonic * A / (2 * np.pi * f) ** 2 == pytest.approx(r.amplitude_U[0, 0], rel=1e-2)


# --------------------------------------------------------------------------- the air spring

AIR = dict(p0=3.0e5, A=0.008, V0=2.0e-3, n=1.3)
AIR_PARAMS = (
    'p0 = { quantity = "pressure" }\nAe = { quantity = "area" }\nV0 = { quantity = "volume" }\n'
    'n = { quantity = "ratio" }'
)


def air_model(**over):
    v = {**AIR, **over}
    return symride.Model(
        parse_model_text(
            one_dof(
                'air_spring = { p0 = "p0", A = "Ae", V0 = "V0", n = "n" }',
                dict(m=90.0, c=300.0, p0=v["p0"], Ae=v["A"], V0=v["V0"], n=v["n"]),
                extra_params=AIR_PARAMS,
            )
        )
    )


def test_air_spring_rest_stiffness_is_n_p0_A2_over_V0():
    num = air_model().numeric("optimal")
    phys = law_physics(num, num.nonlinear_laws[0])
    k0 = AIR["n"] * AIR["p0"] * AIR["A"] ** 2 / AIR["V0"]
    assert phys.rest_stiffness == pytest.approx(k0, rel=1e-15)
    # the symbolic force's slope at rest, and the describing function / Gaussian as the motion vanishes
    d, v = sp.symbols("d v")
    law = AirSpring(**AIR)
    assert float(sp.diff(law.force(d, v), d).subs(d, 0)) == pytest.approx(k0, rel=1e-12)
    assert phys.harmonic(10.0, np.array([1e-7]))[1][0] == pytest.approx(k0, rel=1e-8)
    assert phys.gaussian(1e-7, 1e-5)[1] == pytest.approx(k0, rel=1e-8)


@pytest.mark.parametrize("U", [0.005, 0.02, 0.06], ids=["small", "medium", "large"])
def test_air_spring_describing_function_is_the_first_harmonic_of_the_gas_law(U):
    # the closed form of the first harmonic of A p0 (1 - (1 + a sin)^-n), a = A U / V0, by its binomial series
    # sum_j C(-n, 2j+1) a^(2j+1) E[sin^(2j+2)]: an independent evaluation of the law's quadrature
    num = air_model().numeric("optimal")
    phys = law_physics(num, num.nonlinear_laws[0])
    a, n = AIR["A"] * U / AIR["V0"], AIR["n"]
    series = 0.0
    for j in range(60):
        binom = math.prod(-n - i for i in range(2 * j + 1)) / math.factorial(2 * j + 1)  # C(-n, 2j+1)
        moment = math.comb(2 * j + 2, j + 1) / 4 ** (j + 1)  # mean of sin^(2j+2)
        series += binom * a ** (2 * j + 1) * moment
    k_closed = -AIR["A"] * AIR["p0"] * 2 * series / U
    assert phys.harmonic(5.0, np.array([U]))[1][0] == pytest.approx(k_closed, rel=1e-10)


@pytest.mark.parametrize(
    "load, p_ref, V_ref, A, n",
    [(800.0, 3e5, 1e-3, 0.01, 1.0), (2500.0, 2e5, 3e-3, 0.008, 1.4), (0.0, P_ATM, 1e-3, 0.01, 1.3)],
    ids=["isothermal", "adiabatic", "unloaded-atmospheric"],
)
def test_air_spring_static_state_carries_its_load(load, p_ref, V_ref, A, n):
    s = static_state(load, p_ref, V_ref, A, n)
    assert (s.pressure - P_ATM) * A == pytest.approx(load, abs=1e-9)
    assert s.pressure * s.volume**n == pytest.approx(p_ref * V_ref**n, rel=1e-12)  # the same gas
    assert s.volume == pytest.approx(V_ref + A * s.deflection, rel=1e-12)
    assert s.stiffness == pytest.approx(n * s.pressure * A**2 / s.volume, rel=1e-12)


@pytest.mark.parametrize(
    "args, message",
    [
        ((800.0, -3e5, 1e-3, 0.01, 1.0), "p_ref must be a finite number > 0"),
        ((800.0, 3e5, 1e-3, 0.0, 1.0), "A must be"),
        ((float("nan"), 3e5, 1e-3, 0.01, 1.0), "load must be finite"),
        ((-2000.0, 3e5, 1e-3, 0.01, 1.0), "absolute pressure <= 0"),
        ((800.0, 3e5, float("inf"), 0.01, 1.0), "V_ref must be"),
    ],
    ids=["negative-pressure", "zero-area", "nan-load", "pulling-below-vacuum", "infinite-volume"],
)
def test_air_spring_static_state_refuses_bad_input(args, message):
    with pytest.raises(ForceLawError, match=message):
        static_state(*args)


def test_air_spring_simulated_small_motion_has_its_linear_frequency():
    # small harmonic motion: the simulated deflection amplitude is that of the linear SDOF with k0
    num = air_model().numeric("optimal")
    k0 = AIR["n"] * AIR["p0"] * AIR["A"] ** 2 / AIR["V0"]
    f, A, m, c = 3.0, 0.05, 90.0, 300.0
    w = 2 * np.pi * f
    U_lin = m * A / abs(k0 - m * w**2 + 1j * c * w)
    h = Simulator(num).harmonic("z0", A, f, "suspension", max_periods=80)
    assert h.first_harmonic * A / w**2 == pytest.approx(U_lin, rel=2e-3)


# --------------------------------------------------------------------------- the tabulated law


def table_model(
    tmp_path,
    csv_text: str | bytes | None,
    law_line: str = 'table = { file = "spring.csv" }',
    linear: str = 'damper = "c"',
):
    if csv_text is not None:
        (tmp_path / "spring.csv").write_bytes(csv_text.encode() if isinstance(csv_text, str) else csv_text)
    path = tmp_path / "tab.toml"
    path.write_text(one_dof(law_line, dict(m=80.0, c=400.0), linear=linear))
    return symride.load(str(path))


def linear_table(k: float, lo: float = -0.05, hi: float = 0.05, rows: int = 11) -> str:
    x = np.linspace(lo, hi, rows)
    return "deflection,force\n" + "".join(f"{float(a)!r},{float(k * a)!r}\n" for a in x)


def test_table_of_a_linear_spring_is_that_spring(tmp_path):
    # a table of f = k d: its describing function, Gaussian slope and simulation are the linear spring's,
    # also beyond the table (linear extrapolation)
    k = 3.0e4
    num = table_model(tmp_path, linear_table(k)).numeric("optimal")
    phys = law_physics(num, num.nonlinear_laws[0])
    c_h, k_h = phys.harmonic(6.0, np.array([0.01, 0.2]))  # 0.2 m: far beyond the table
    assert_allclose(k_h, k, rtol=1e-10)
    assert_allclose(c_h, 0.0, atol=1e-8)
    assert phys.gaussian(0.03, 0.5) == pytest.approx((0.0, k), rel=1e-10)
    ref = symride.Model(
        parse_model_text(
            one_dof('spring = "k"', dict(m=80.0, c=400.0, k=k), extra_params='k = { quantity = "stiffness" }')
        )
    )
    a = Simulator(num).harmonic("z0", 2.0, 2.5, "z1", max_periods=40)
    b = Simulator(ref.numeric("optimal")).harmonic("z0", 2.0, 2.5, "z1", max_periods=40)
    assert a.peak == pytest.approx(b.peak, rel=1e-9)


def test_table_is_monotone_through_its_rows_and_its_kernel_agrees(tmp_path):
    # a progressive spring measured at uneven deflections: the PCHIP passes through every row, is monotone
    # between them, is linear with its end slope outside, and the compiled kernel equals the numpy one
    x = np.array([-0.04, -0.03, -0.01, 0.0, 0.005, 0.02, 0.03, 0.045])
    fx = 2e4 * x + 3e7 * x**3
    text = "deflection,force\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(x, fx))
    num = table_model(tmp_path, text).numeric("optimal")
    phys = law_physics(num, num.nonlinear_laws[0])
    assert_allclose(phys.value(x), fx, rtol=1e-14, atol=1e-9)
    fine = np.linspace(x[0], x[-1], 2001)
    assert np.all(np.diff(phys.value(fine)) >= 0)
    slope_end = (phys.value(0.046) - phys.value(0.045)) / 0.001
    assert phys.value(0.2) == pytest.approx(fx[-1] + slope_end * (0.2 - 0.045), rel=1e-6)
    kernel, p = phys.compiled_force(), phys.kernel_params()
    rng = np.random.default_rng(7)
    for d in rng.uniform(-0.08, 0.08, 50):
        assert kernel(d, 0.0, p) == pytest.approx(float(phys.value(d)), rel=1e-12, abs=1e-9)


def test_velocity_table_is_a_damper(tmp_path):
    c = 900.0
    v = np.linspace(-1.0, 1.0, 9)
    text = "velocity,force\n" + "".join(f"{float(a)!r},{float(c * a)!r}\n" for a in v)
    num = table_model(tmp_path, text, linear="").numeric("optimal")
    phys = law_physics(num, num.nonlinear_laws[0])
    assert_allclose(phys.harmonic(2 * np.pi * 2.0, np.array([0.01, 0.03]))[0], c, rtol=1e-10)
    assert phys.gaussian(0.01, 0.2) == pytest.approx((c, 0.0), rel=1e-10)


def test_inline_table_equals_the_file(tmp_path):
    text = linear_table(2e4, rows=5)
    a = table_model(tmp_path, text).numeric("optimal")
    x = np.linspace(-0.05, 0.05, 5)
    inline = f"table = {{ deflection = {list(map(float, x))}, force = {[2e4 * float(t) for t in x]} }}"
    b = symride.Model(parse_model_text(one_dof(inline, dict(m=80.0, c=400.0)))).numeric("optimal")
    pa, pb = (law_physics(n, n.nonlinear_laws[0]) for n in (a, b))
    assert_allclose(pa.kernel_params(), pb.kernel_params(), rtol=1e-15)


BAD_TABLES = [
    ("deflection,force\n0,0\n0.02,10\n0.01,20\n", None, "must increase strictly; it does not at rows [3]"),
    ("deflection,force\n0,0\n0.01,nan\n0.02,20\n", None, "force column is not finite in rows [2]"),
    ("deflection,force\n0,0\n0.01,10\n", None, "needs 3 to"),
    ("stroke,force\n0,0\n0.01,10\n0.02,20\n", None, "the header must be deflection,force"),
    ("deflection,force\n0,0\n0.01,ten\n0.02,20\n", None, "row 2 is not two numbers"),
    ("", None, "the table is empty"),
    (b"deflection,force\n0,0\n0.01,\xff\n0.02,20\n", None, "not UTF-8"),
    (None, 'table = { file = "../outside.csv" }', "outside the model file's folder"),
    (None, 'table = { file = "/etc/passwd" }', "outside the model file's folder"),
    (None, 'table = { file = "missing.csv" }', "not found"),
    ("deflection,force\n" + "0,0\n" * (MAX_BYTES // 4), None, f"larger than {MAX_BYTES} bytes"),
    ("deflection,force\n" + "".join(f"{i},{i}\n" for i in range(MAX_ROWS + 1)), None, f"more than {MAX_ROWS} rows"),
    (None, "table = { deflection = [0.0, 1.0, 2.0], force = [0.0, 1.0] }", "the columns have 3 and 2 values"),
    (None, "table = { force = [0.0, 1.0, 2.0] }", "needs file"),
    (None, 'table = "spring.csv"', "table needs a table with"),
]
BAD_TABLE_IDS = [
    "non-monotone",
    "nan",
    "too-few-rows",
    "bad-header",
    "not-a-number",
    "empty",
    "not-utf8",
    "parent-folder",
    "absolute-outside",
    "missing-file",
    "too-big",
    "too-many-rows",
    "unequal-columns",
    "no-first-column",
    "bare-string",
]


@pytest.mark.parametrize("csv_text, law_line, message", BAD_TABLES, ids=BAD_TABLE_IDS)
def test_bad_tables_are_refused_naming_the_problem(tmp_path, csv_text, law_line, message):
    (tmp_path.parent / "outside.csv").write_text(linear_table(1.0))
    with pytest.raises(ModelFileError, match=message.replace("[", r"\[").replace("]", r"\]")) as exc:
        table_model(tmp_path, csv_text, law_line or 'table = { file = "spring.csv" }')
    assert "links.suspension.table" in str(exc.value)


def test_table_file_needs_a_model_file():
    with pytest.raises(ModelFileError, match="needs a model file to be relative to"):
        parse_model_text(one_dof('table = { file = "spring.csv" }', dict(m=80.0, c=400.0)))


def test_two_tables_with_other_data_are_other_laws():
    a = TabulatedLaw(x=(0.0, 1.0, 2.0), force=(0.0, 1.0, 2.0))
    b = TabulatedLaw(x=(0.0, 1.0, 2.0), force=(0.0, 1.0, 3.0))
    assert a != b and a == TabulatedLaw(x=(0.0, 1.0, 2.0), force=(0.0, 1.0, 2.0))


# --------------------------------------------------------------------------- a law from outside the package


class TanhSpring(ForceLaw):
    """A softening spring ``k a tanh(d / a)`` (stiffness k at rest, force saturating at k a)."""

    kind = "test_tanh_spring"
    coefficients = {"k": ("stiffness", "rotational_stiffness"), "a": ("length", "angle")}

    def force(self, d, v):
        return self.k * self.a * sp.tanh(d / self.a)


register_law(TanhSpring)  # the default physics: everything from the symbolic force


def tanh_model():
    return symride.Model(
        parse_model_text(
            one_dof(
                'test_tanh_spring = { k = "k", a = "a" }',
                dict(m=80.0, c=600.0, k=3e4, a=0.01),
                extra_params='k = { quantity = "stiffness" }\na = { quantity = "length" }',
                name="tanh_seat",
            )
        )
    )


def test_outside_law_runs_through_harmonic_gaussian_and_simulate():
    num = tanh_model().numeric("optimal")
    k, a = 3e4, 0.01
    f = np.geomspace(0.5, 10.0, 40)
    r = harmonic_linearization(num, "z0", 2.0, f, ["z1", "suspension"])
    assert r.status == "converged"
    # softening: the describing function lies below k and matches its own first harmonic
    U = r.amplitude_U[:, 0]
    assert np.all(r.k_eq[:, 0] < k) and np.all(r.k_eq[:, 0] > 0)
    theta = np.linspace(0, 2 * np.pi, 4001)[:-1]
    k_direct = [np.mean(k * a * np.tanh(u * np.sin(theta) / a) * np.sin(theta)) * 2 / u for u in U[::8]]
    assert_allclose(r.k_eq[::8, 0], k_direct, rtol=1e-9)
    g = gaussian_linearization(num, symride.get_excitation("iso_tractor_class2", f), ["z1"], f)
    assert g.linearization.converged.all() and 0 < g.linearization.k_eq[0, 0] < k
    h = Simulator(num).harmonic("z0", 2.0, 6.0, "suspension", max_periods=60)
    assert h.converged
    i = int(np.argmin(np.abs(f - 6.0)))
    r6 = harmonic_linearization(num, "z0", 2.0, [6.0], ["suspension"])
    assert h.first_harmonic * 2.0 / (2 * np.pi * 6.0) ** 2 == pytest.approx(r6.amplitude_U[0, 0], rel=0.03)
    assert U[i] > 0


def test_outside_law_reaches_the_report(tmp_path):
    model = tanh_model()
    index = write_report(
        [model], tmp_path / "r", ReportRecipe(n_freq=30, sets=("optimal",), excitations=()), cache=False
    )
    page = (tmp_path / "r" / "tanh_seat.html").read_text()
    assert index.is_file() and "test_tanh_spring" in page
    ride = symride.assess_ride(model, "iso_tractor_class2", "optimal", n_freq=200)
    assert ride.method != "linear" and not ride.ignored_nonlinear
    assert all(math.isfinite(a.weighted_rms) and a.weighted_rms > 0 for a in ride.axes.values())


# --------------------------------------------------------------------------- registration and refusal


class _NoForce(ForceLaw):
    kind = "test_no_force"


class _Twin(ForceLaw):
    kind = "cubic"

    def force(self, d, v):
        return d


class _BadKind(ForceLaw):
    kind = "not an identifier"

    def force(self, d, v):
        return d


class _AbstractPhysics(LawPhysics):
    pass


class _UnknownQuantity(ForceLaw):
    kind = "test_quintic"
    coefficients = {"k5": ("quintic_stiffness", "quintic_stiffness")}

    def force(self, d, v):
        return self.k5 * d**5


class _Fine(ForceLaw):
    kind = "test_fine_but_bad_physics"

    def force(self, d, v):
        return d


@pytest.mark.parametrize(
    "law, physics, message",
    [
        (_NoForce, GeneratedPhysics, "does not implement force"),
        (_Twin, GeneratedPhysics, "'cubic' is taken by CubicSpring"),
        (TanhSpring, GeneratedPhysics, "registered already"),
        (_BadKind, GeneratedPhysics, "kind must be an identifier"),
        (int, GeneratedPhysics, "must be a ForceLaw subclass"),
        (_Fine, _AbstractPhysics, "_AbstractPhysics does not implement force"),
        (_Fine, dict, "must be a LawPhysics subclass"),
        (
            _UnknownQuantity,
            GeneratedPhysics,
            "coefficient 'k5': unknown quantity 'quintic_stiffness' .valid: acceleration, angle",
        ),
    ],
    ids=[
        "abstract-law",
        "kind-taken",
        "twice",
        "bad-kind",
        "not-a-law",
        "abstract-physics",
        "not-physics",
        "unknown-quantity",
    ],
)
def test_registration_refuses_and_registers_nothing(law, physics, message):
    before = (dict(FORCE_LAWS), dict(LAW_PHYSICS))
    with pytest.raises(ForceLawError, match=message):
        register_law(law, physics)
    assert (dict(FORCE_LAWS), dict(LAW_PHYSICS)) == before


def test_the_symbolic_table_is_read_only():
    with pytest.raises(TypeError):
        FORCE_LAWS["mine"] = TanhSpring


class HalfRegistered(ForceLaw):
    """A law only the symbolic table knows: what adding a law to FORCE_LAWS alone used to be."""

    kind = "test_half_registered"
    coefficients = {"k": ("stiffness", "rotational_stiffness")}

    def force(self, d, v):
        return self.k * d**3


_register_symbolic(HalfRegistered)


def half_model():
    return symride.Model(
        parse_model_text(
            one_dof(
                'test_half_registered = "k"',
                dict(m=80.0, c=600.0, k=3e4),
                extra_params='k = { quantity = "stiffness" }',
            )
        )
    )


def _unknown_text():
    return one_dof('bogus_law = "c"', dict(m=80.0, c=600.0))


LAYERS = {
    "symbolic": lambda: force_law_class("bogus_law", "here"),
    "numeric-table": lambda: physics_class("bogus_law"),
    "builder": lambda: symride.ModelBuilder("x").link("l", "z1", bogus_law="c"),
    "loader": lambda: parse_model_text(_unknown_text()),
    "eqlin-harmonic": lambda: harmonic_linearization(half_model().numeric("optimal"), "z0", 1.0, [2.0]),
    "eqlin-links": lambda: NonlinearLinks(half_model().numeric("optimal")),
    "gaussian": lambda: gaussian_linearization(
        half_model().numeric("optimal"), symride.get_excitation("iso_tractor_class2", [1.0, 2.0]), [], [1.0, 2.0]
    ),
    "simulate": lambda: Simulator(half_model().numeric("optimal")),
    "sweep": lambda: _stop_travels(half_model(), "optimal", {}),
    "ride": lambda: symride.assess_ride(half_model(), "iso_tractor_class2", "optimal", n_freq=50),
}


@pytest.mark.parametrize("layer", list(LAYERS), ids=list(LAYERS))
def test_an_unknown_kind_is_refused_in_every_layer(layer):
    with pytest.raises(SymrideError) as exc:
        LAYERS[layer]()
    text = str(exc.value)
    assert "bogus_law" in text or "test_half_registered" in text
    assert "valid" in text and "cubic" in text  # the valid kinds are listed
    assert isinstance(exc.value, (ValueError, TypeError, LookupError))


def test_a_half_registered_law_names_the_fix():
    with pytest.raises(ForceLawError, match="has no numeric physics \\(register it with symride.laws.register_law"):
        law_physics(half_model().numeric("optimal"), half_model().numeric("optimal").nonlinear_laws[0])


@pytest.mark.parametrize(
    "over, message",
    [({"V0": 0.0}, "V0 must be > 0"), ({"n": 0.0}, "n must be > 0"), ({"p0": -1.0, "A": -2.0}, "2 problems")],
    ids=["no-volume", "no-exponent", "two-at-once"],
)
def test_bad_law_values_are_refused_with_the_link_named(over, message):
    from symride.laws.air_spring import AirSpringPhysics

    with pytest.raises(ForceLawError, match=message) as exc:
        AirSpringPhysics(AirSpring(**AIR), {**AIR, **over}, "link 'seat' air_spring")
    assert "link 'seat' air_spring" in str(exc.value)


def test_a_changed_table_file_is_another_model(tmp_path):
    # the report cache keys a model by its digest: the table's data are part of it, not only the model file
    def digest(k):
        table_model(tmp_path, linear_table(k))
        return load_model_file(tmp_path / "tab.toml").digest

    a, b = digest(2e4), digest(3e4)
    assert a != b and a == digest(2e4)


def test_generated_and_table_kernels_are_cached_per_user_never_in_the_package(tmp_path):
    # a smooth law's generated force and the table's kernel are named by their sources, so the right-hand side
    # that calls them is a module and a disk-cache entry of the per-user cache; nothing is written into the
    # package
    from pathlib import Path

    from symride import _jit

    package = Path(symride.__file__).resolve().parent
    before = {p for p in package.rglob("*") if p.suffix in (".nbi", ".nbc", ".py")}
    sims = [
        Simulator(tanh_model().numeric("optimal")),
        Simulator(table_model(tmp_path, linear_table(2e4)).numeric("optimal")),
    ]
    for sim in sims:
        assert sim._cache_key is not None
        sim.harmonic("z0", 1.0, 3.0, "z1", max_periods=8)
        module = sys.modules[sim.rhs_function(False).dispatcher.py_func.__module__]
        assert Path(module.__file__).parent == _jit.cache_dir() / "rhs"
    assert {p for p in package.rglob("*") if p.suffix in (".nbi", ".nbc", ".py")} == before
    assert sims[0]._cache_key != sims[1]._cache_key


class _OwnKernelPhysics(GeneratedPhysics):
    """A physics with a compiled force of its own but no key: integrated with kernels compiled in the process."""

    def compiled_force(self):
        return super().compiled_force()


class OwnKernelSpring(ForceLaw):
    kind = "test_own_kernel_spring"
    coefficients = {"k": ("stiffness", "rotational_stiffness")}

    def force(self, d, v):
        return self.k * d


register_law(OwnKernelSpring, _OwnKernelPhysics)


def test_a_compiled_force_without_a_key_compiles_in_the_process():
    model = symride.Model(
        parse_model_text(
            one_dof(
                'test_own_kernel_spring = "k"',
                dict(m=80.0, c=600.0, k=3e4),
                extra_params='k = { quantity = "stiffness" }',
            )
        )
    )
    ref = symride.Model(
        parse_model_text(
            one_dof('spring = "k"', dict(m=80.0, c=600.0, k=3e4), extra_params='k = { quantity = "stiffness" }')
        )
    )
    sim = Simulator(model.numeric("optimal"))
    assert sim._cache_key is None  # nothing names its force's code: compiled in this process only
    a = sim.harmonic("z0", 1.0, 3.0, "z1", max_periods=30)
    b = Simulator(ref.numeric("optimal")).harmonic("z0", 1.0, 3.0, "z1", max_periods=30)
    assert a.peak == pytest.approx(b.peak, rel=1e-9)


@pytest.mark.parametrize(
    "name, switched",
    [("seat_onoff", True), ("seat_bounce", False), ("cab5", False)],
    ids=["onoff", "bounce", "linear-cab"],
)
def test_switched_laws_are_the_tables_semi_active_dampers(name, switched):
    from symride.laws import has_switched_law

    assert has_switched_law(symride.load(name).numeric()) is switched


VISCOUS_LAYERS = {
    "simulate": lambda num: Simulator(num),
    "harmonic": lambda num: harmonic_linearization(num, "z0", 1.0, [1.0, 2.0]),
    "gaussian": lambda num: gaussian_linearization(
        num, symride.get_excitation("iso_tractor_class2", [1.0, 2.0]), [], [1.0, 2.0]
    ),
}


@pytest.mark.parametrize("layer", list(VISCOUS_LAYERS), ids=list(VISCOUS_LAYERS))
def test_the_viscous_semi_active_form_is_refused_not_integrated_as_an_orifice(layer):
    # the kernels and both linearizations integrate the orifice form: a viscous one would be another force
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "models" / "seat_onoff.toml").read_text()
    text = re.sub(
        r'Cz = \{ quantity = "orifice"',
        'Cz = { quantity = "damping"',
        text.replace('form = "orifice"', 'form = "viscous"'),
    )
    num = symride.Model(parse_model_text(text, "<onoff>")).numeric("optimal")
    with pytest.raises(ForceLawError, match="'viscous' form of the semi-active damper has no numeric physics"):
        VISCOUS_LAYERS[layer](num)
