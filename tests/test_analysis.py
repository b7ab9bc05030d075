"""Linear analysis against closed forms, invariants and python-control."""

import dataclasses
import math

import control
import numpy as np
import pytest
import scipy.linalg as la
from matplotlib.figure import Figure
from numpy.testing import assert_allclose
from threadpoolctl import threadpool_info

import symride
from conftest import BUNDLED, CAB_MODELS, PEAK_SEAT_FN, deflection_peak, peak_seat, transmissibility_peak, two_dof_chain
from symride._blas import single_thread
from symride.analysis import quadrature as quad_mod
from symride.analysis.frequency import FrequencyResponse, apply_outputs, receptance
from symride.analysis.modes import compute_modes
from symride.analysis.peaks import NEAR_UNDAMPED


def sdof(m=100.0, k=4.0e4, c=400.0):
    b = symride.ModelBuilder("sdof")
    b.coordinate("x")
    b.input("x0")
    b.parameter("m", "mass")
    b.parameter("k", "stiffness")
    b.parameter("c", "damping")
    b.body("mass", mass="m", translation=["x"])
    b.link("mount", "x - x0", spring="k", damper="c")
    b.parameter_set("nominal", {"m": m, "k": k, "c": c})
    return symride.Model(b.build())


@pytest.mark.parametrize("zeta", [0.05, 0.3, 1.5], ids=["light", "moderate", "overdamped"])
@pytest.mark.parametrize("r", [0.1, 0.7, 1.0, 1.4142, 3.0], ids=lambda r: f"r{r}")
def test_sdof_transmissibility_closed_form(zeta, r):
    m, k = 100.0, 4.0e4
    wn = math.sqrt(k / m)
    num = sdof(m, k, 2 * zeta * math.sqrt(k * m)).numeric()
    expected = math.sqrt((1 + (2 * zeta * r) ** 2) / ((1 - r**2) ** 2 + (2 * zeta * r) ** 2))
    t = num.transmissibility([r * wn / (2 * math.pi)], "x", "x0")[0]
    assert t == pytest.approx(expected, rel=1e-12)


def test_two_dof_chain_eigenvalues_closed_form():
    """Undamped chain m-k-m-k (fixed base): w^2 = (k/m)(3 -+ sqrt 5)/2."""
    m, k = 2.0, 800.0
    M = np.diag([m, m])
    K = np.array([[2 * k, -k], [-k, k]])
    modes = compute_modes(M, np.zeros((2, 2)), K, ["x1", "x2"])
    expected = np.sqrt(k / m * np.array([(3 - math.sqrt(5)) / 2, (3 + math.sqrt(5)) / 2])) / (2 * math.pi)
    assert_allclose(modes.frequencies_hz, expected, rtol=1e-12)
    assert_allclose(modes.damping_ratios, [0.0, 0.0], atol=1e-12)
    # the low mode moves both masses in phase with the top mass more: shape (1, (1+sqrt5)/2)
    shape = modes[0].shape / modes[0].shape[0]
    assert_allclose(shape.real, [1.0, (1 + math.sqrt(5)) / 2], rtol=1e-10)


def test_overdamped_roots_pair_into_one_mode():
    modes = compute_modes([[1.0]], [[8.0]], [[4.0]], ["x"])  # zeta = 2, wn = 2
    assert len(modes) == 1 and modes[0].kind == "overdamped"
    assert modes[0].damping_ratio == pytest.approx(2.0, rel=1e-12)
    assert modes[0].frequency_hz * 2 * math.pi == pytest.approx(2.0, rel=1e-12)


def test_mixed_over_and_underdamped_modes():
    M = np.diag([1.0, 1.0])
    C = np.diag([0.2, 20.0])
    K = np.diag([4.0, 9.0])
    modes = compute_modes(M, C, K, ["a", "b"])
    by_coord = {m.coordinate: m for m in modes}
    assert by_coord["a"].kind == "underdamped" and by_coord["a"].damping_ratio == pytest.approx(0.05)
    assert by_coord["b"].kind == "overdamped" and by_coord["b"].damping_ratio == pytest.approx(20 / 6)
    assert by_coord["b"].frequency_hz * 2 * math.pi == pytest.approx(3.0)


def test_rigid_mode_without_spring():
    modes = compute_modes([[2.0]], [[4.0]], [[0.0]], ["x"])
    assert modes[0].kind == "rigid" and modes[0].frequency_hz == 0.0 and math.isnan(modes[0].damping_ratio)


THESIS_642 = {"phi2": (0.40, 0.30), "theta2": (0.45, 0.19), "y2": (1.01, 0.83), "z2": (1.10, 0.78), "x2": (1.32, 0.45)}


def test_cab5_optimal_modes_against_thesis_sect_6_4_2(models):
    """Thesis: roll 0.4, pitch 0.45, lateral 1.01, bounce 1.1, longitudinal 1.32 Hz; see model notes."""
    modes = models["cab5"].numeric("optimal").modes()
    assert [m.coordinate for m in modes] == ["phi2", "theta2", "y2", "z2", "x2"]
    for m in modes:
        f, _ = THESIS_642[m.coordinate]
        assert m.frequency_hz == pytest.approx(f, rel=0.04), m.coordinate
    # the bounce mode is pure: zeta = 4 C / (2 sqrt(4 K Mc))
    bounce = [m for m in modes if m.coordinate == "z2"][0]
    assert bounce.damping_ratio == pytest.approx(4 * 2000 / (2 * math.sqrt(4 * 8000 * 681.82)), rel=1e-10)


@pytest.mark.parametrize("name", BUNDLED)
def test_no_link_deflects_quasi_statically(models, name):
    """At f -> 0 the whole system follows the base: every link deflection vanishes, |T| -> 1."""
    num = models[name].numeric("optimal")
    H0 = num.frequency_response([1e-4])[0]
    assert_allclose(num.G @ H0 - num.G0, 0.0, atol=1e-6)


@pytest.mark.parametrize("name", CAB_MODELS)
def test_cab_coordinates_follow_their_inputs_at_low_frequency(models, name):
    num = models[name].numeric("optimal")
    H = num.frequency_response([1e-3, 1e-2])
    assert_allclose(np.abs(H[:, :5, :]), np.broadcast_to(np.eye(5), (2, 5, 5)), atol=2e-3)


@pytest.mark.parametrize("name", CAB_MODELS + ["seat_pitch", "seat_bounce"])
def test_statespace_frf_equals_direct_solve(models, name):
    num = models[name].numeric("optimal")
    freqs = np.geomspace(0.05, 30.0, 60)
    ss = num.state_space()
    assert ss.input_labels == num.inputs and ss.output_labels == num.coordinates
    resp = control.frequency_response(ss, 2 * np.pi * freqs)
    H_ss = np.moveaxis(np.asarray(resp.complex), -1, 0).reshape(len(freqs), ss.noutputs, ss.ninputs)
    H = num.frequency_response(freqs)
    scale = np.abs(H).max()
    assert_allclose(H_ss, H, rtol=1e-9, atol=1e-12 * scale)
    w = 2 * np.pi * freqs
    direct = np.stack([np.linalg.solve(num.K - wi**2 * num.M + 1j * wi * num.C, num.Kf + 1j * wi * num.Cf) for wi in w])
    assert_allclose(H, direct, rtol=1e-10, atol=1e-12 * scale)


@pytest.mark.parametrize("name", BUNDLED)
def test_modal_and_direct_receptance_agree(models, name):
    num = models[name].numeric("optimal")
    f = np.geomspace(0.01, 50.0, 300)
    args = (num.M, num.C, num.K, num.Cf, num.Kf, f)
    direct = receptance(*args, method="direct")
    assert_allclose(receptance(*args, method="modal"), direct, rtol=1e-9, atol=1e-11 * np.abs(direct).max())
    assert_allclose(receptance(*args), direct, rtol=1e-9, atol=1e-11 * np.abs(direct).max())


def test_defective_state_matrix_falls_back_to_direct():
    """Critical damping (zeta = 1) makes the state matrix defective."""
    f = np.geomspace(0.1, 10, 20)
    args = ([[1.0]], [[4.0]], [[4.0]], [[4.0]], [[4.0]], f)
    with pytest.raises(np.linalg.LinAlgError, match="defective"):
        receptance(*args, method="modal")
    assert_allclose(receptance(*args), receptance(*args, method="direct"), rtol=1e-14)


def test_statespace_velocity_outputs(models):
    num = models["cab_seat_bounce"].numeric("optimal")
    ss = num.state_space(rates=True)
    f = np.array([0.7, 2.0])
    resp = control.frequency_response(ss, 2 * np.pi * f)
    H_ss = np.moveaxis(np.asarray(resp.complex), -1, 0)
    H = num.frequency_response(f)
    assert_allclose(H_ss[:, 6:, :], (2j * np.pi * f)[:, None, None] * H, rtol=1e-9)


def test_output_maps(models):
    num = models["cab5"].numeric("optimal")
    f = np.geomspace(0.1, 10, 7)
    H = num.frequency_response(f, ["operator_y", "y2", "phi2", "mount1"])
    assert_allclose(H[:, 0], H[:, 1] + num.values["h1"] * H[:, 2], rtol=1e-12)
    Hq = num.frequency_response(f)
    g, g0 = num.G[0], num.G0[0]
    assert_allclose(H[:, 3], np.einsum("j,fjk->fk", g, Hq) - g0, rtol=1e-10, atol=1e-12)
    with pytest.raises(KeyError, match="valid: z2, theta2"):
        num.frequency_response(f, ["nowhere"])


@pytest.mark.slow
def test_relative_displacement_mean_square_under_white_base_acceleration():
    """E[u^2] = S_a m^2 / (4 k c) for one-sided white base-acceleration PSD S_a (per Hz)."""
    m, k, c, S_a = 100.0, 4.0e4, 400.0, 0.3
    num = sdof(m, k, c).numeric()
    f = np.linspace(1e-3, 300.0, 300_000)
    psd = num.output_psd(f, np.full((f.size, 1), S_a), ["mount"], quantity="displacement")
    assert psd.units == ["m^2/Hz"]
    assert psd.mean_square("mount") == pytest.approx(S_a * m**2 / (4 * k * c), rel=2e-4)


def test_coherent_inputs_use_the_cross_spectra(models):
    num = models["cab5"].numeric("optimal")
    f = np.geomspace(0.2, 5.0, 40)
    v = np.array([1.0, 0.3, -0.2j, 0.5, 0.1])
    S0 = 2.0
    S_in = S0 * np.einsum("i,j->ij", v, v.conj())[None].repeat(f.size, axis=0)
    psd = num.output_psd(f, S_in, ["z2", "operator_y"])
    H = num.frequency_response(f, ["z2", "operator_y"])
    expected = S0 * np.abs(H @ v) ** 2
    assert_allclose(psd.psd("z2"), expected[:, 0], rtol=1e-12)
    assert_allclose(psd.psd("operator_y"), expected[:, 1], rtol=1e-12)
    # operator_y responds to y0 and phi0 together: their cross-spectrum matters
    uncorrelated = num.output_psd(f, S0 * np.abs(v) ** 2 * np.ones((f.size, 5)), ["operator_y"])
    assert np.max(np.abs(uncorrelated.psd("operator_y") / psd.psd("operator_y") - 1)) > 0.05


@pytest.mark.parametrize(
    "bad, message",
    [(np.full((3, 1), -1.0), ">= 0"), (np.full((3, 1), np.nan), "NaN"), (np.ones((3, 2)), "shape")],
    ids=["negative", "nan", "shape"],
)
def test_bad_input_spectra(bad, message):
    num = sdof().numeric()
    with pytest.raises(ValueError, match=message):
        num.output_psd([1.0, 2.0, 3.0], bad)


def test_displacement_spectrum_from_acceleration_needs_positive_frequencies():
    with pytest.raises(ValueError, match="above 0 Hz"):
        sdof().numeric().output_psd([0.0, 1.0], np.ones((2, 1)), quantity="displacement")


def test_receptance_names_a_singular_frequency():
    with pytest.raises(np.linalg.LinAlgError, match="singular at 1 Hz"):
        receptance([[1.0]], [[0.0]], [[(2 * np.pi) ** 2]], [[0.0]], [[1.0]], [1.0])


def test_result_objects_plot(models):
    num = models["cab_seat_bounce"].numeric("optimal")
    resp = num.response(np.geomspace(0.1, 10, 50), ["z1", "z2"])
    assert isinstance(resp.plot([("z1", "z0"), ("z2", "z0")]), Figure)
    assert resp.peak("z1", "z0")[1] > 1.0
    assert isinstance(num.modes().plot(), Figure)
    psd = num.output_psd(resp.freqs_hz, np.ones((50, 5)), ["z1"])
    assert isinstance(psd.plot(), Figure)


# ---------------------------------------------------------- extreme values: scaled eigenproblem, stated range
@pytest.mark.parametrize(
    ("m", "k"),
    [(1e-6, 1e12), (1e9, 1e-3), (1.0, 1.0), (1e-6, 1e-3)],
    ids=["stiff-light", "soft-heavy", "unit", "soft-light"],
)
def test_sdof_modes_at_the_ends_of_the_value_range(m, k):
    zeta = 0.1
    mode = sdof(m=m, k=k, c=2 * zeta * math.sqrt(k * m)).numeric().modes()[0]
    assert mode.kind == "underdamped"
    assert_allclose(mode.frequency_hz, math.sqrt(k / m) / (2 * math.pi), rtol=1e-10)
    assert_allclose(mode.damping_ratio, zeta, rtol=1e-9)


def test_widely_spread_chain_matches_the_generalized_eigenproblem():
    M = np.diag([1e-3, 1.0, 1e3])
    K = np.array([[2e6, -1e6, 0.0], [-1e6, 1.0e6 + 1e3, -1e3], [0.0, -1e3, 1e3 + 10.0]])
    modes = compute_modes(M, np.zeros((3, 3)), K, ["a", "b", "c"])
    expected = np.sqrt(la.eigh(K, M, eigvals_only=True)) / (2 * np.pi)
    assert_allclose(modes.frequencies_hz, np.sort(expected), rtol=1e-9)
    assert [m.kind for m in modes] == ["undamped"] * 3 and np.all(modes.damping_ratios == 0.0)


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("k", 1e150, "magnitude <= 1e\\+12"),
        ("k", 1e300, "magnitude <= 1e\\+12"),
        ("m", 1e-15, ">= 1e-06"),
        ("m", 1e-300, ">= 1e-06"),
        ("c", -1.0, ">= 0"),
    ],
    ids=["k-1e150", "k-1e300", "m-1e-15", "m-1e-300", "c-negative"],
)
def test_values_outside_the_stated_range_are_refused(name, value, message):
    with pytest.raises(symride.ParameterError, match=message):
        sdof().numeric(**{name: value})


@pytest.mark.parametrize("n_out, n_in", [(1, 1), (7, 5), (20, 3)], ids=["1x1", "7x5", "20x3"])
def test_auto_spectra_kernel_is_the_diagonal_of_the_full_product(n_out, n_in):
    from symride.analysis.spectra import output_auto_psd, output_psd

    rng = np.random.default_rng(11)
    H = rng.normal(size=(50, n_out, n_in)) + 1j * rng.normal(size=(50, n_out, n_in))
    A = rng.normal(size=(50, n_in, n_in)) + 1j * rng.normal(size=(50, n_in, n_in))
    S = A @ np.conj(np.swapaxes(A, 1, 2))
    full = output_psd(H, S)
    np.testing.assert_allclose(output_auto_psd(H, S), np.diagonal(full, axis1=1, axis2=2).real, rtol=1e-12)


def test_output_psd_without_cross_spectra_gives_the_same_auto_spectra():
    num = symride.load("cab_seat_bounce_lateral").numeric("optimal")
    f = np.geomspace(0.1, 20.0, 200)
    S_in = np.ones((f.size, len(num.inputs)))
    full = num.output_psd(f, S_in, ["z1", "operator_y", "seat"])
    auto = num.output_psd(f, S_in, ["z1", "operator_y", "seat"], cross=False)
    assert auto.S is None and full.S.shape == (200, 3, 3)
    for o in ("z1", "operator_y", "seat"):
        np.testing.assert_allclose(auto.psd(o), full.psd(o), rtol=1e-12)
    np.testing.assert_allclose(full.cross("z1", "seat"), np.conj(full.cross("seat", "z1")), rtol=1e-12)
    with pytest.raises(ValueError, match="only the auto-spectra"):
        auto.cross("z1", "seat")


@pytest.mark.parametrize("name", BUNDLED)
def test_cached_modal_expansion_equals_the_direct_solve(name):
    num = symride.load(name).numeric("optimal")
    f = np.geomspace(0.01, 100.0, 400)
    direct = receptance(num.M, num.C, num.K, num.Cf, num.Kf, f, method="direct")
    assert_allclose(num.frequency_response(f), direct, rtol=0, atol=1e-9 * np.abs(direct).max())


def test_one_expansion_per_numeric_model_and_none_shared_with_a_linearized_copy():
    num = symride.load("cab_seat_bounce").numeric("optimal")
    basis = num.modal_basis()
    assert basis is not None and num.modal_basis() is basis
    f = np.geomspace(0.1, 20.0, 100)
    stiffer = num.with_link_coefficients(damping={"seat": 500.0}, stiffness={"seat": 2000.0})
    assert stiffer.modal_basis() is not basis
    direct = receptance(stiffer.M, stiffer.C, stiffer.K, stiffer.Cf, stiffer.Kf, f, method="direct")
    assert_allclose(stiffer.frequency_response(f), direct, rtol=0, atol=1e-9 * np.abs(direct).max())
    assert not np.allclose(stiffer.frequency_response(f), num.frequency_response(f))


def test_grids_beyond_the_checked_range_are_checked_too():
    num = symride.load("seat_bounce").numeric("optimal")
    lo, hi = num.modal_basis().checked
    f = np.geomspace(lo / 2 / np.pi / 100, hi / 2 / np.pi * 100, 50)
    direct = receptance(num.M, num.C, num.K, num.Cf, num.Kf, f, method="direct")
    assert_allclose(num.frequency_response(f), direct, rtol=1e-8)


@pytest.mark.parametrize("name", BUNDLED)
def test_modal_outputs_equal_the_direct_solve_mapped_to_outputs(name):
    """Output rows folded into the modal coefficients (with the inputs' own rows b.q0) = a.H + b."""
    num = symride.load(name).numeric("optimal")
    outputs = list(num._output_index)
    f = np.geomspace(0.05, 50.0, 300)
    rows = num.output_rows(outputs)
    assert np.any(rows[1]), "some output (a link deflection) reads an input directly"
    direct = apply_outputs(receptance(num.M, num.C, num.K, num.Cf, num.Kf, f, method="direct"), *rows)
    assert_allclose(num.frequency_response(f, outputs), direct, rtol=0, atol=1e-9 * np.abs(direct).max())


@pytest.mark.parametrize("zeta", [1.5, 4.0], ids=["overdamped", "heavily-overdamped"])
def test_real_eigenvalues_in_the_modal_expansion_closed_form(zeta):
    """An overdamped SDOF has two real eigenvalues: the modal path (>= 8 frequencies) keeps them apart."""
    m, k = 100.0, 4.0e4
    num = sdof(m, k, 2 * zeta * math.sqrt(k * m)).numeric()
    basis = num.modal_basis()
    assert basis is not None and np.all(basis.eigenvalues.imag == 0) and basis.finite
    r = np.geomspace(0.01, 100.0, 64)
    f = r * math.sqrt(k / m) / (2 * np.pi)
    expected = np.sqrt((1 + (2 * zeta * r) ** 2) / ((1 - r**2) ** 2 + (2 * zeta * r) ** 2))
    assert_allclose(np.abs(num.frequency_response(f)[:, 0, 0]), expected, rtol=1e-10)


def test_an_undamped_resonance_on_a_modal_grid_is_named():
    """No damping: the resolvent is unbounded (finite is False) and the direct solve names the frequency."""
    num = sdof(1.0, (2 * np.pi) ** 2, 0.0).numeric()
    basis = num.modal_basis()
    assert basis is not None and not basis.finite
    with pytest.raises(np.linalg.LinAlgError, match="singular at 1 Hz"):
        num.frequency_response(np.linspace(0.0, 2.0, 9))
    T = np.abs(num.frequency_response(np.linspace(0.05, 1.95, 20))[:, 0, 0])
    r = np.linspace(0.05, 1.95, 20)
    assert_allclose(T, 1 / np.abs(1 - r**2), rtol=1e-9)


def test_the_block_product_over_the_structural_zeros_equals_the_dense_one():
    """cab_seat_bounce_lateral decouples (bounce, pitch-longitudinal, roll-lateral): most of its output-input
    pairs and modes are apart, and the receptance's product that skips them equals the dense one and the direct
    solve."""
    num = symride.load("cab_seat_bounce_lateral").numeric("optimal")
    f = np.geomspace(0.05, 50.0, 400)
    basis = num.modal_basis()
    zero_rows, parts = basis._Q_blocks
    assert len(parts) == 3 and zero_rows.size == 23
    dense = dataclasses.replace(basis)
    object.__setattr__(dense, "_Q_blocks", None)
    w = 2 * np.pi * f
    got, want = basis.response(w), dense.response(w)
    assert_allclose(got, want, rtol=0, atol=1e-13 * np.abs(want).max())
    direct = receptance(num.M, num.C, num.K, num.Cf, num.Kf, f, method="direct")
    assert_allclose(got, direct, rtol=0, atol=1e-9 * np.abs(direct).max())


def test_a_wider_grid_checked_once_widens_the_checked_range():
    num = symride.load("seat_bounce").numeric("optimal")
    lo, hi = num.modal_basis().checked
    f = np.geomspace(lo / 2 / np.pi / 100, hi / 2 / np.pi * 100, 50)
    num.frequency_response(f)
    lo2, hi2 = num.modal_basis().checked
    assert lo2 == pytest.approx(2 * np.pi * f[0], rel=1e-12) and hi2 == pytest.approx(2 * np.pi * f[-1], rel=1e-12)


def test_single_thread_pins_blas_and_restores_it():
    before = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
    with single_thread():
        np.ones((3, 3)) @ np.ones(3)
        inside = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
    assert set(inside[:1]) == {1}
    assert [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"] == before


# ---------------------------------------------------------------- issue 22: overdamped is not rigid
ZETAS = [1e-4, 1e-2, 0.5, 0.99, 1.01, 2.0, 1e3, 1e6, 1e9, 5e11, 1e12]


@pytest.mark.parametrize("zeta", ZETAS, ids=[f"zeta{z:g}" for z in ZETAS])
@pytest.mark.parametrize(("m", "k"), [(1.0, 1.0), (50.0, 2.0e4)], ids=["unit", "seat"])
def test_sdof_modes_closed_form_across_the_damping_range(zeta, m, k):
    """w_n = sqrt(k/m) and zeta = c / (2 sqrt(k m)) at every damping; the real roots of an overdamped one
    are -zeta w_n -+ w_n sqrt(zeta^2 - 1) (for zeta 1e12 that is -c/m and -k/c, 24 decades apart)."""
    c = 2 * zeta * math.sqrt(k * m)
    modes = compute_modes([[m]], [[c]], [[k]], ["x"])
    wn = math.sqrt(k / m)
    assert len(modes) == 1
    mode = modes[0]
    assert mode.kind == ("underdamped" if zeta < 1 else "overdamped")
    tol = 1e-7 if abs(zeta - 1) < 0.05 else 1e-10  # near critical damping the roots are ill-conditioned
    assert mode.frequency_hz == pytest.approx(wn / (2 * math.pi), rel=tol)
    assert mode.damping_ratio == pytest.approx(zeta, rel=tol)
    if zeta > 1:
        root = wn * math.sqrt(zeta**2 - 1)
        fast, slow = -zeta * wn - root, -(wn**2) / (zeta * wn + root)  # slow written without cancellation
        assert sorted(l.real for l in mode.eigenvalues) == pytest.approx([fast, slow], rel=1e-10)


@pytest.mark.parametrize("zeta1", ZETAS, ids=[f"zeta{z:g}" for z in ZETAS])
@pytest.mark.parametrize("kind", ["stiffness", "mass"], ids=["C-beta-K", "C-alpha-M"])
def test_two_dof_proportional_damping_closed_form_across_the_damping_range(zeta1, kind):
    """C = beta K: zeta_i = beta w_i / 2; C = alpha M: zeta_i = alpha / (2 w_i), w_i from eigh(K, M)."""
    M = np.diag([2.0, 1.0])
    K = np.array([[3.5e3, -1.0e3], [-1.0e3, 1.0e3]])  # w2 / w1 = 2.17: no mode at critical
    w = np.sqrt(la.eigh(K, M, eigvals_only=True))
    if kind == "stiffness":
        beta = 2 * zeta1 / w[0]
        C, zetas = beta * K, beta * w / 2
    else:
        alpha = 2 * zeta1 * w[0]
        C, zetas = alpha * M, alpha / (2 * w)
    modes = compute_modes(M, C, K, ["a", "b"])
    got = sorted((m.frequency_hz * 2 * math.pi, m.damping_ratio, m.kind) for m in modes)
    assert [g[2] for g in got] == ["underdamped" if z < 1 else "overdamped" for z in zetas]
    tol = 1e-6 if np.any(np.abs(zetas - 1) < 0.05) else 1e-9
    assert_allclose([g[0] for g in got], w, rtol=tol)
    assert_allclose([g[1] for g in got], zetas, rtol=tol)


@pytest.mark.parametrize("gamma", [0.0, 1e-3, 10.0, 1e9], ids=["undamped", "light", "overdamped", "extreme"])
def test_a_free_floating_pair_has_one_rigid_mode_and_one_elastic(gamma):
    """Two masses joined by k (and c = gamma k), nothing to ground: one rigid mode whatever the damping and
    one mode at w^2 = k (1/m1 + 1/m2), zeta = gamma w / 2."""
    m1, m2, k = 1.0, 3.0, 400.0
    M = np.diag([m1, m2])
    K = k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    modes = compute_modes(M, gamma * K, K, ["a", "b"])
    w = math.sqrt(k * (1 / m1 + 1 / m2))
    kinds = sorted(m.kind for m in modes)
    zeta = gamma * w / 2
    elastic = "undamped" if gamma == 0 else ("underdamped" if zeta < 1 else "overdamped")
    assert kinds == sorted(["rigid", elastic])
    rigid = next(m for m in modes if m.kind == "rigid")
    other = next(m for m in modes if m.kind != "rigid")
    assert rigid.frequency_hz == 0.0 and math.isnan(rigid.damping_ratio)
    assert other.frequency_hz * 2 * math.pi == pytest.approx(w, rel=1e-9)
    assert other.damping_ratio == pytest.approx(zeta, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("c", [0.0, 4.0, 1e12], ids=["undamped", "damped", "extreme"])
def test_a_free_mass_is_rigid_at_any_damping(c):
    """K = 0: rigid (frequency 0, NaN damping), the decay root -c/m kept with it."""
    modes = compute_modes([[2.0]], [[c]], [[0.0]], ["x"])
    assert [m.kind for m in modes] == ["rigid"] and modes[0].frequency_hz == 0.0
    assert sorted(l.real for l in modes[0].eigenvalues) == pytest.approx([-c / 2, 0.0], abs=1e-9 * max(c, 1))


def test_a_heavily_damped_legal_model_reports_its_overdamped_mode():
    """The issue's example through a model: m 1, k 1, c 1e12 (legal values) -> 0.159 Hz, zeta 5e11."""
    mode = sdof(m=1.0, k=1.0, c=1e12).numeric().modes()[0]
    assert mode.kind == "overdamped"
    assert mode.frequency_hz == pytest.approx(1 / (2 * math.pi), rel=1e-10)
    assert mode.damping_ratio == pytest.approx(5e11, rel=1e-10)


# ------------------------------------ issue 22: output-PSD mean squares do not depend on the grid
PSD_ZETAS = [0.001, 0.003, 0.01, 0.1, 0.5]


@pytest.mark.parametrize("n", [50, 5000], ids=["grid50", "grid5000"])
@pytest.mark.parametrize("zeta", PSD_ZETAS, ids=[f"zeta{z:g}" for z in PSD_ZETAS])
def test_output_psd_mean_square_closed_form_on_any_grid(zeta, n):
    """White base acceleration S_a (one-sided, per Hz): E[u^2] = S_a / (8 zeta w_n^3) over 0-inf; on the
    grid's range lo-hi the tails (quad, smooth) come off."""
    from scipy.integrate import quad

    m, k, S_a = 100.0, 4.0e4, 0.3
    wn = math.sqrt(k / m)
    c = 2 * zeta * math.sqrt(k * m)
    num = sdof(m, k, c).numeric()
    f = np.linspace(1e-2, 300.0, n)
    psd = num.output_psd(f, np.full((f.size, 1), S_a), ["mount"], quantity="displacement")

    def h2(x):
        w = 2 * math.pi * x
        return S_a / ((wn**2 - w**2) ** 2 + (2 * zeta * wn * w) ** 2)

    expected = S_a / (8 * zeta * wn**3) - quad(h2, 0, f[0], epsrel=1e-12)[0] - quad(h2, f[-1], np.inf, epsrel=1e-12)[0]
    value, error = psd.integral("mount")
    assert value == pytest.approx(expected, rel=1e-7)
    assert 0 <= error <= 1e-6 * value
    assert psd.rms("mount") == pytest.approx(math.sqrt(expected), rel=1e-7)


@pytest.mark.slow
def test_output_psd_band_integral_and_coherent_inputs_match_a_dense_grid(models):
    """cab5 under five coherent inputs: the quadrature on a 40-point grid equals the trapezoidal rule on
    400 000 points of the same (interpolated) input, over a band and over the whole range."""
    num = models["cab5"].numeric("optimal")
    f = np.geomspace(0.2, 5.0, 40)
    v = np.array([1.0, 0.3, -0.2j, 0.5, 0.1])
    S_in = (np.einsum("i,j->ij", v, v.conj())[None] * (f**-1.0)[:, None, None]).astype(complex)
    psd = num.output_psd(f, S_in, ["z2", "theta2"], cross=False)
    dense = np.geomspace(0.2, 5.0, 400_000)
    from symride.analysis.spectra import interpolate_cross_spectra

    ref = num.output_psd(dense, interpolate_cross_spectra(f, S_in, dense), ["z2", "theta2"], cross=False)
    band = np.geomspace(1.0, 2.0, 200_000)
    ref_band = num.output_psd(band, interpolate_cross_spectra(f, S_in, band), ["z2", "theta2"], cross=False)
    for out in ("z2", "theta2"):
        assert psd.mean_square(out) == pytest.approx(np.trapezoid(ref.psd(out), dense), rel=1e-6)
        assert psd.integral(out, 1.0, 2.0)[0] == pytest.approx(np.trapezoid(ref_band.psd(out), band), rel=1e-6)


def test_spectra_given_as_arrays_integrate_their_samples_with_an_error_estimate():
    from symride.analysis.spectra import PSDResponse

    f = np.linspace(0.0, 2.0, 201)
    r = PSDResponse(f, None, ["y"], "acceleration", ["(m/s^2)^2/Hz"], auto=(f**2)[:, None])
    value, error = r.integral("y")
    assert value == pytest.approx(8 / 3, rel=1e-4) and 0 < error < 1e-4
    with pytest.raises(KeyError, match="valid: y"):
        r.integral("nope")


# ------------------------------------------------------------- the quadrature itself


@pytest.mark.parametrize("width", [1e-6, 1e-4, 1e-2, 1.0], ids=["w1e-6", "w1e-4", "w1e-2", "w1"])
def test_quadrature_integrates_a_lorentzian_of_any_width(width):
    """integral_a^b w^2 / ((f - 2)^2 + w^2) df = w (atan((b - 2)/w) - atan((a - 2)/w)), peak given as a mode."""
    a, b = 0.05, 80.0
    q = quad_mod.integrate(
        lambda f: width**2 / ((f - 2.0) ** 2 + width**2),
        quad_mod.resonance_edges(a, b, [(2.0 / math.sqrt(1 - (width / 2) ** 2), width / 2)]),
    )
    exact = width * (math.atan((b - 2) / width) - math.atan((a - 2) / width))
    v, e = q.over()
    assert q.converged and v[0] == pytest.approx(exact, rel=1e-9) and e[0] <= 1e-6 * v[0]


def test_quadrature_respects_breakpoints_and_reports_segments():
    """A step at 3 Hz given as a breakpoint is integrated exactly; the integral over [1, 3] is a sum of panels."""
    step = lambda f: np.where(f < 3.0, 1.0, 5.0)  # noqa: E731
    q = quad_mod.integrate(step, quad_mod.resonance_edges(1.0, 10.0, breakpoints=[3.0]), segments=[(1.0, 3.0)])
    assert q.over()[0][0] == pytest.approx(2.0 + 35.0, rel=1e-12)
    assert q.over(1.0, 3.0)[0][0] == pytest.approx(2.0, rel=1e-12)
    with pytest.raises(ValueError, match="not a panel edge"):
        q.over(1.0, 2.9)


def test_quadrature_out_of_budget_says_so():
    """An undamped resonance (1/(f - pi)^2, a divergent integral) needs endless bisection: the budget ends
    it, converged False, the error reported."""
    pole = lambda f: 1.0 / (f - math.pi) ** 2  # noqa: E731
    q = quad_mod.integrate(pole, [1.0, 10.0], max_nodes=2_000)
    assert not q.converged and q.n_nodes <= 2_000 and q.over()[1][0] > 0


@pytest.mark.parametrize(
    ("edges", "rtol"),
    [([1.0], 1e-6), ([2.0, 1.0], 1e-6), ([1.0, np.inf], 1e-6), ([1.0, 2.0], 0.0)],
    ids=["one-edge", "decreasing", "infinite", "rtol-zero"],
)
def test_quadrature_refuses_bad_panels(edges, rtol):
    with pytest.raises(ValueError):
        quad_mod.integrate(lambda f: f, edges, rtol=rtol)


# ------------------------------------------- issue 23: a response's peak is the curve's, not a grid sample
PEAK_ZETAS = {"moderate": 0.2, "light": 0.02, "low": 1.5e-3, "near_undamped": 1e-4}


@pytest.fixture(scope="module")
def peak_seats(tmp_path_factory):
    return peak_seat(tmp_path_factory.mktemp("peaks") / "peak_seat.toml", PEAK_ZETAS)


@pytest.mark.parametrize("n", [50, 5000], ids=["50pts", "5000pts"])
@pytest.mark.parametrize("set_name", list(PEAK_ZETAS), ids=list(PEAK_ZETAS))
@pytest.mark.parametrize(
    "output, closed",
    [("z1", transmissibility_peak), ("suspension", deflection_peak)],
    ids=["absolute", "relative-displacement"],
)
def test_frequency_response_maximum_is_the_closed_form(peak_seats, set_name, output, closed, n):
    """|z1 / z0| peaks at sqrt((1 + 4 zeta^2 r^2) / ((1 - r^2)^2 + 4 zeta^2 r^2)), the deflection |d / z0| at
    1 / (2 zeta sqrt(1 - zeta^2)); the grid read 50 points gave was 6 % (zeta 0.02) to 99.8 % (1e-4) low."""
    zeta = PEAK_ZETAS[set_name]
    resp = peak_seats.numeric(set_name).response(np.geomspace(0.1, 20.0, n), [output])
    peak = resp.maximum(output, "z0")
    r, value = closed(zeta)
    assert peak.value == pytest.approx(value, rel=1e-6)
    assert peak.frequency == pytest.approx(r * PEAK_SEAT_FN, rel=1e-4)  # a flat top: the value is what is sharp
    assert resp.peak(output, "z0") == (peak.frequency, peak.value)
    assert float(np.max(resp.transmissibility(output, "z0"))) <= peak.value * (1 + 1e-12)
    assert peak.unbounded == (zeta < NEAR_UNDAMPED)
    assert ("near-undamped mode (2 Hz" in peak.warning) == (zeta < NEAR_UNDAMPED)


@pytest.mark.parametrize("band", [(0.5, 1.5), (2.5, 10.0)], ids=["below-resonance", "above-resonance"])
def test_frequency_response_maximum_on_a_band_edge(peak_seats, band):
    """Away from the resonance the largest |z1 / z0| over a band is at its edge nearest the resonance."""
    resp = peak_seats.numeric("light").response(np.geomspace(0.1, 20.0, 50), ["z1"])
    peak = resp.maximum("z1", "z0", band)
    edge = band[1] if band[1] < PEAK_SEAT_FN else band[0]
    assert peak.frequency == pytest.approx(edge, rel=1e-9)
    assert peak.value == pytest.approx(
        float(peak_seats.numeric("light").transmissibility([edge], "z1", "z0")[0]), rel=1e-12
    )


@pytest.mark.parametrize("n", [50, 5000], ids=["50pts", "5000pts"])
def test_frequency_response_maximum_on_an_undamped_mode_is_infinite(tmp_path, n):
    """No damping: the curve has a pole at 2 Hz; the maximum is infinite there and flagged, whatever the grid."""
    model = peak_seat(tmp_path / "undamped.toml", {"undamped": 0.0})
    peak = model.numeric("undamped").response(np.geomspace(0.1, 20.0, n), ["z1"]).maximum("z1", "z0")
    assert peak.value == math.inf and peak.unbounded
    assert peak.frequency == pytest.approx(PEAK_SEAT_FN, rel=1e-9)


def test_frequency_response_without_a_model_reads_its_grid():
    """A response built from arrays alone has nothing to evaluate between its points: its grid's largest sample."""
    f = np.array([1.0, 2.0, 3.0])
    resp = FrequencyResponse(f, np.array([1.0, 5.0, 2.0]).reshape(3, 1, 1), ["z1"], ["z0"])
    peak = resp.maximum("z1", "z0")
    assert (peak.value, peak.frequency, peak.sampled) == (5.0, 2.0, 5.0)


@pytest.mark.parametrize("n", [50, 5000], ids=["50pts", "5000pts"])
@pytest.mark.parametrize(
    "zetas", [(0.05, 0.002), (0.002, 0.05), (0.3, 0.3)], ids=["light-seat", "light-cab", "both-damped"]
)
@pytest.mark.parametrize("output", ["x1", "x2", "upper"], ids=["cab", "seat", "seat-travel"])
def test_two_mode_maximum_against_a_dense_scan(zetas, output, n):
    """Two resonances, either the larger: the maximum is a dense scan's (1e-6 apart in f around both
    resonances, itself within 1e-7 of the curve's maximum) to 1e-6."""
    num = two_dof_chain(*zetas)[0].numeric("nominal")
    peak = num.response(np.geomspace(0.1, 20.0, n), [output]).maximum(output, "z0")
    fd = [m.damped_frequency_hz for m in num.modes()]
    scan = np.concatenate([np.geomspace(f * 0.9, f * 1.1, 200_001) for f in fd])
    dense = float(np.max(num.transmissibility(scan, output, "z0")))
    assert peak.value == pytest.approx(dense, rel=1e-6)
    assert peak.sampled <= peak.value


@pytest.mark.parametrize("which", ["H", "S", "both"], ids=["H-read-only", "S-read-only", "both-read-only"])
def test_sandwich_kernels_take_read_only_arrays_without_another_signature(which):
    """A read-only input (a design's kept input matrices) is another numba type: the wrappers hand the kernels
    writeable copies, so the one shipped signature serves them (a new one would compile on first use)."""
    from symride.analysis import kernels as k

    rng = np.random.default_rng(4)
    H = rng.normal(size=(5, 2, 3)) + 1j * rng.normal(size=(5, 2, 3))
    A = rng.normal(size=(5, 3, 3)) + 1j * rng.normal(size=(5, 3, 3))
    S = A @ np.conj(np.swapaxes(A, 1, 2))
    want_full = H @ S @ np.conj(np.swapaxes(H, 1, 2))
    want_diag = np.einsum("fii->fi", want_full).real
    for a in [H] if which == "H" else [S] if which == "S" else [H, S]:
        a.flags.writeable = False
    np.testing.assert_allclose(k.hermitian_sandwich(H, S), want_full, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(k.sandwich_diagonal(H, S), want_diag, rtol=1e-12, atol=1e-12)
    for kernel in (k._sandwich, k._sandwich_diag):
        assert all(t.mutable for sig in kernel.signatures for t in sig)  # no read-only type compiled
