"""Random excitation: linearized PSDs (scheme A) against integrated PSDs (scheme B), Fig. 4.18-4.20."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import integrate, optimize

import symride
from symride.excitation.library import excitation_spectrum, get_excitation
from symride.excitation.spectrum import PSD
from symride.excitation.timeseries import sine_series, welch
from symride.nonlinear.eqlin import _base_deflections, _receptance_with, nonlinear_links
from symride.nonlinear.gaussian import gaussian_linearization, stochastic_linearization
from symride.nonlinear.simulate import Simulator

SILSOE = get_excitation("silsoe_approx")
F = np.linspace(0.1, 10.0, 400)


def scheme_b(num, axis, output, seed=1, duration=200.0):
    series = sine_series(SILSOE, f_min=0.1, f_max=10.0, df=0.01, seed=seed, axes=[axis])
    result = Simulator(num).random(series, duration, 64.0)
    return welch(result.history([output]), nperseg=64 * 25), result


@pytest.mark.parametrize(
    "name, axis, output, overrides",
    [("seat_bounce", "z", "z1", {}), ("seat_longitudinal", "x", "x1", {"dx": 0.4})],
    ids=["bounce", "longitudinal-free-travel"],
)
def test_gaussian_linearization_against_integration(name, axis, output, overrides):
    """Overall mean square within 6 %, the band holding most of the power within 12 %."""
    num = symride.load(name).numeric("optimal", **overrides)
    a = gaussian_linearization(num, SILSOE, [output], F)
    b, _ = scheme_b(num, axis, output)
    for lo, hi, tol in ((0.3, 8.0, 0.06), (1.5, 3.5, 0.12)):
        sel = (F >= lo) & (F <= hi)
        assert np.trapezoid(a.psd[output][sel], F[sel]) == pytest.approx(b.mean_square(output, lo, hi), rel=tol)


def test_longitudinal_isolator_reaches_its_stops_under_silsoe():
    """With the assumed 100 mm travel the isolator hits the stops: the integrated response carries stop
    impacts (broadband power above 3.5 Hz) that no Gaussian linearization reproduces."""
    num = symride.load("seat_longitudinal").numeric("optimal")
    b, result = scheme_b(num, "x", "x1")
    assert np.max(np.abs(result.output("isolator", "displacement"))) > 0.05
    a = gaussian_linearization(num, SILSOE, ["x1"], F)
    sel = (F >= 3.5) & (F <= 8.0)
    assert b.mean_square("x1", 3.5, 8.0) > 10 * np.trapezoid(a.psd["x1"][sel], F[sel])


def test_per_harmonic_linearization_depends_on_the_harmonic_spacing():
    """Eq. 4.32-4.34 linearize each harmonic at sqrt(2 S df): small df locks the friction."""
    num = symride.load("seat_bounce").numeric("optimal")
    fine = stochastic_linearization(num, SILSOE, "z0", ["z1"], f_min=0.1, f_max=10.0, df=0.01)
    coarse = stochastic_linearization(num, SILSOE, "z0", ["z1"], f_min=0.1, f_max=10.0, df=0.5)
    assert fine.linearization.locked.mean() > coarse.linearization.locked.mean()
    assert fine.mean_square("z1", 1.5, 3.5) > 2 * coarse.mean_square("z1", 1.5, 3.5)


def test_gaussian_linearization_is_seeded_free_and_converges():
    num = symride.load("seat_pitch").numeric("optimal")
    r = gaussian_linearization(num, SILSOE, ["z1", "theta1"], F)
    assert r.linearization.status == "converged" and np.all(r.linearization.c_eq > 0)


@pytest.mark.parametrize("quantity", ["displacement", "velocity"])
def test_link_spectra_are_of_the_quantity_asked_for(quantity):
    """A link's PSD is of its relative motion; displacement = acceleration / w^4, velocity / w^2."""
    num = symride.load("seat_bounce").numeric("optimal")
    psd = symride.get_excitation("silsoe_approx")
    f = np.geomspace(0.5, 10.0, 200)
    acc = symride.gaussian_linearization(num, psd, ["suspension", "z1"], f)
    other = symride.gaussian_linearization(num, psd, ["suspension", "z1"], f, quantity=quantity)
    power = {"displacement": 4, "velocity": 2}[quantity]
    assert_allclose(other.psd["suspension"], acc.psd["suspension"] / (2 * np.pi * f) ** power, rtol=1e-10)
    assert acc.units == {"suspension": "(m/s^2)^2/Hz", "z1": "(m/s^2)^2/Hz"}
    assert other.units["suspension"] == {"displacement": "m^2/Hz", "velocity": "(m/s)^2/Hz"}[quantity]
    if quantity == "displacement":  # the ride assessment's relative displacement is the same spectrum
        ride = symride.assess_ride(symride.load("seat_bounce"), psd, "optimal", method="eqlin", n_freq=200)
        f_r, d_r = ride.relative_displacement["suspension"][:2]
        again = symride.gaussian_linearization(
            num, psd, ["suspension"], f_r, quantity="displacement", spectrum=excitation_spectrum(psd)
        )  # the ride's variances
        assert_allclose(again.psd["suspension"], d_r, rtol=1e-6)


GAUSSIAN_CASES = [
    ("seat_bounce", "optimal", {}),
    ("seat_bounce", "nominal", {}),
    ("seat_lateral", "nominal", {"Cy": 200.0}),
    ("seat_longitudinal", "optimal", {}),
    ("seat_onoff", "optimal", {}),
]


@pytest.mark.parametrize(
    ("name", "set_name", "overrides"),
    GAUSSIAN_CASES,
    ids=["bounce-optimal", "bounce-nominal", "lateral-Cy200", "longitudinal", "onoff"],
)
def test_gaussian_linearization_reaches_its_fixed_point(name, set_name, overrides):
    """The returned coefficient is the expected slope of the link's force at the returned response:
    F sqrt(2/pi)/sigma_v + 2 sqrt(2/pi) (Cv + c_on) sigma_v, sigma_v computed independently from the
    linearized model's relative-velocity PSD, within 100 iterations.  The lateral seat with Cy = 200 is
    the case the damped iteration (before Anderson mixing) left unconverged after 200 iterations (peak PSD
    13.9 against 18.7 converged; 600 s of integration give 16-21)."""
    num = symride.load(name).numeric(set_name, **overrides)
    f = np.geomspace(0.2, 20, 300)
    psd = get_excitation("silsoe_approx")
    lin = gaussian_linearization(num, psd, [], f).linearization
    assert lin.converged.all() and lin.iterations <= 100
    c, k = dict(zip(lin.links, lin.c_eq[0])), dict(zip(lin.links, lin.k_eq[0]))
    linear = num.with_link_coefficients(c, k)
    v = linear.output_psd(f, psd.input_matrix(num.inputs, f), list(c), quantity="velocity")
    for link in c:
        sigma_v = np.sqrt(np.trapezoid(v.psd(link), f))
        laws = {l.kind: l.values for l in num.nonlinear_laws if l.link == link}
        expected = (
            laws.get("coulomb", {}).get("F", 0.0) * np.sqrt(2 / np.pi) / sigma_v
            + 2
            * np.sqrt(2 / np.pi)
            * (laws.get("orifice", {}).get("Cv", 0.0) + laws.get("semiactive", {}).get("c_on", 0.0))
            * sigma_v
        )
        assert_allclose(c[link], expected, rtol=1e-4, err_msg=link)


def test_a_steep_fixed_point_the_mixing_misses_is_solved_directly():
    """The lateral seat with no viscous damper, light friction and its stops (a point lateral_seat_1's search
    visits): Anderson mixing wanders for 200 iterations, the direct solve of y = g(y) lands on the fixed
    point, checked against the slope of the friction force at the linearized model's own response."""
    num = symride.load("seat_lateral").numeric("optimal", Fy=4.568697275676988, Cy=0.0, Ky=6399.837000069997)
    f = np.geomspace(0.1, 20.0, 240)
    psd = get_excitation("thesis_fit")
    lin = gaussian_linearization(num, psd, [], f).linearization
    assert lin.converged.all() and lin.iterations > 200
    c, k = dict(zip(lin.links, lin.c_eq[0])), dict(zip(lin.links, lin.k_eq[0]))
    linear = num.with_link_coefficients(c, k)
    v = linear.output_psd(f, psd.input_matrix(num.inputs, f), ["isolator"], quantity="velocity")
    assert_allclose(
        c["isolator"], 4.568697275676988 * np.sqrt(2 / np.pi) / np.sqrt(np.trapezoid(v.psd("isolator"), f)), rtol=1e-5
    )


@pytest.mark.parametrize("name", ["seat_pitch", "tractor_cab_seat"], ids=["two-links", "one-link-four-inputs"])
def test_link_deflections_by_the_push_through_identity_equal_the_full_solve(name):
    """The Gaussian iteration's deflections, from the base model's solve and an L x L one per frequency,
    equal those of the full receptance with the links' coefficients added (seeded random coefficients)."""
    num = symride.load(name).numeric()
    nl = nonlinear_links(num)
    rng = np.random.default_rng(7)
    L = len(nl.links)
    c, k = rng.uniform(50.0, 2000.0, L), rng.uniform(0.0, 5e4, L)
    f = np.geomspace(0.2, 20.0, 50)
    w = 2 * np.pi * f
    A, D0 = _base_deflections(num, nl.G, nl.G0, w)
    D = np.linalg.solve(np.eye(L)[None] + A * (k + 1j * w[:, None] * c)[:, None, :], D0)
    H = _receptance_with(num, nl.G, nl.G0, np.broadcast_to(c, (f.size, L)), np.broadcast_to(k, (f.size, L)), w)
    expected = (np.einsum("li,fij->flj", nl.G, H) - nl.G0[None]) / (-(w**2))[:, None, None]
    assert_allclose(D, expected, rtol=1e-9, atol=1e-12 * np.abs(expected).max())


def test_a_model_without_nonlinear_links_linearizes_to_itself(models):
    num = models["cab5"].numeric("nominal")
    f = np.geomspace(0.2, 20.0, 100)
    psd = get_excitation("iso_tractor_class2")
    g = gaussian_linearization(num, psd, ["operator_z"], f)
    assert g.linearization.converged.all() and g.linearization.links == []
    linear = num.output_psd(f, psd.input_matrix(num.inputs, f), ["operator_z"], cross=False).psd("operator_z")
    assert_allclose(g.psd["operator_z"], linear, rtol=1e-12)


# ------------------------------------------ issue 22: Gaussian variances that do not depend on the grid


def _friction_seat(F):
    b = symride.ModelBuilder("friction_sdof")
    b.coordinate("z1")
    b.input("z0")
    b.parameter("M", "mass")
    b.parameter("K", "stiffness")
    b.parameter("F", "force")
    b.body("seat", mass="M", translation=["z1"])
    b.link("suspension", "z1 - z0", spring="K", coulomb="F")
    b.parameter_set("nominal", {"M": 100.0, "K": 100.0 * (2 * np.pi * 2.0) ** 2, "F": F})
    return symride.Model(b.build()).numeric("nominal")


@pytest.mark.parametrize("zeta", [0.002, 0.02, 0.2], ids=["zeta-0.002", "zeta-0.02", "zeta-0.2"])
@pytest.mark.parametrize("n_freq", [50, 2000], ids=["50-points", "2000-points"])
def test_gaussian_friction_coefficient_is_the_closed_form_on_any_grid(zeta, n_freq):
    """A mass on a spring and a Coulomb slide F under white base acceleration S_a (one-sided, per Hz): over
    all frequencies the linearized model's relative velocity variance is S_a m / (4 c), so the fixed point
    c = F sqrt(2/pi) / sigma_v is c = 8 F^2 / (pi S_a m); F is chosen for the damping ratio zeta.  Over the
    band 0.05-80 Hz the reference is the same fixed point with the band-limited variance (scipy quad, brentq)."""
    m, fn, S_a, lo, hi = 100.0, 2.0, 0.01, 0.05, 80.0
    wn = 2 * np.pi * fn
    c_inf = 2 * zeta * m * wn
    F = np.sqrt(c_inf * np.pi * S_a * m / 8)

    def var_v(c):
        def psd(fr):
            w = 2 * np.pi * fr
            return S_a * w**2 / ((wn**2 - w**2) ** 2 + (c * w / m) ** 2)

        return sum(integrate.quad(psd, a, b, epsabs=0, epsrel=1e-12, limit=500)[0] for a, b in [(lo, fn), (fn, hi)])

    c_band = optimize.brentq(
        lambda c: c - F * np.sqrt(2 / np.pi) / np.sqrt(var_v(c)), 0.5 * c_inf, 2 * c_inf, xtol=1e-12 * c_inf
    )
    assert abs(c_band / c_inf - 1) < 0.01  # the band keeps the closed form's value
    num = _friction_seat(F)
    flat = PSD(np.array([lo, hi]), {"z": np.full(2, S_a)}, {"z": "(m/s^2)^2/Hz"}, name="flat")
    f = np.geomspace(lo, hi, n_freq)
    lin = gaussian_linearization(num, flat.at(f), [], f, spectrum=excitation_spectrum(flat)).linearization
    assert lin.converged.all()
    assert_allclose(lin.c_eq[0, 0], c_band, rtol=1e-5)


def test_gaussian_variances_on_the_grid_alone_miss_a_lightly_damped_peak():
    """The check above can fail: the trapezoidal rule on 50 points misses the zeta 0.002 peak."""
    m, S_a, c = 100.0, 0.01, 2 * 0.002 * 100.0 * 2 * np.pi * 2.0
    num = _friction_seat(np.sqrt(c * np.pi * S_a * m / 8))
    flat = PSD(np.array([0.05, 80.0]), {"z": np.full(2, S_a)}, {"z": "(m/s^2)^2/Hz"}, name="flat")
    f = np.geomspace(0.05, 80.0, 50)
    lin = gaussian_linearization(num, flat.at(f), [], f).linearization
    assert abs(lin.c_eq[0, 0] / c - 1) > 0.1


@pytest.mark.parametrize(
    ("model", "set_name", "excitation"),
    [
        ("seat_roll", "nominal_reading_a", "silsoe_approx"),
        ("seat_roll", "nominal", "silsoe_approx"),
        ("seat_bounce", "optimal", "iso_tractor_class2"),
        ("seat_onoff", "nominal", "silsoe_approx"),
    ],
    ids=["seat_roll-reading-a", "seat_roll", "seat_bounce", "seat_onoff"],
)
def test_eqlin_ride_does_not_depend_on_n_freq(model, set_name, excitation):
    """seat_roll's linearized roll mode is damped at about 0.0005: its roll rms was 21.4, 9.31 and 11.2 on
    400, 1000 and 5000 points."""
    m = symride.load(model)
    coarse, fine = (symride.assess_ride(m, excitation, set_name, n_freq=n) for n in (50, 5000))
    assert coarse.method == fine.method == "eqlin"
    for axis in coarse.axes:
        assert_allclose(coarse.axes[axis].rms, fine.axes[axis].rms, rtol=1e-5)
        assert_allclose(coarse.axes[axis].weighted_rms, fine.axes[axis].weighted_rms, rtol=1e-5)


@pytest.mark.parametrize(
    "name", ["StochasticResult", "stochastic_linearization", "gaussian_linearization", "gaussian_linearized_model"]
)
def test_the_moved_names_still_resolve_from_eqlin(name):
    """The Gaussian linearization moved to symride.nonlinear.gaussian; the old module path still gives it."""
    from symride.nonlinear import eqlin, gaussian

    assert getattr(eqlin, name) is getattr(gaussian, name)
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        eqlin.nothing_here  # noqa: B018
