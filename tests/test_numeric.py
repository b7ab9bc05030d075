"""The numeric model: values, validation, symmetric positive-definite M."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from conftest import BUNDLED
from symride.errors import NumericModelError, ParameterError, UnknownParameterError
from symride.numeric import NumericModel


@pytest.mark.parametrize("name", BUNDLED)
@pytest.mark.parametrize("set_name", ["nominal", "optimal"])
def test_bundled_sets_give_symmetric_matrices_and_spd_mass(models, name, set_name):
    num = models[name].numeric(set_name)
    for key in ("M", "C", "K"):
        mat = getattr(num, key)
        assert_allclose(mat, mat.T, rtol=0, atol=1e-12 * max(np.abs(mat).max(), 1.0), err_msg=key)
    assert np.linalg.eigvalsh(num.M).min() > 0
    assert np.linalg.eigvalsh(num.K).min() >= -1e-9 * np.abs(num.K).max()
    assert np.linalg.eigvalsh(num.C).min() >= -1e-9 * max(np.abs(num.C).max(), 1.0)


def test_contract_api(models):
    model = models["cab5"]
    assert [str(s) for s in model.coordinates] == ["z2", "theta2", "phi2", "y2", "x2"]
    assert [str(s) for s in model.inputs] == ["z0", "theta0", "phi0", "y0", "x0"]
    num = model.numeric("optimal", K1=9000.0)
    assert num.values["K1"] == 9000.0
    assert num.K[0, 0] == pytest.approx(9000.0 + 3 * 8000.0)
    assert num.frequency_response([1.0]).shape == (1, 5, 5)


def test_derived_parameter_is_computed(models):
    num = models["seat_pitch"].numeric("optimal")
    v = num.values
    expected = v["Jth0"] + v["Jtho"] + v["Jthi"] + v["Jths"] + v["M0"] * v["h0"] ** 2 + v["Ms"] * v["hs"] ** 2
    assert num.values["J"] == pytest.approx(expected, rel=1e-14)
    assert num.M[3, 3] == pytest.approx(expected, rel=1e-14)


def test_unknown_parameter_lists_valid_names(models):
    with pytest.raises(UnknownParameterError, match=r"unknown parameter\(s\) NoSuch.*valid: Mc, Ithc"):
        models["cab5"].numeric("optimal", NoSuch=1.0)
    assert issubclass(UnknownParameterError, TypeError) and issubclass(UnknownParameterError, ValueError)


def test_derived_parameter_cannot_be_overridden(models):
    with pytest.raises(UnknownParameterError, match="J derived"):
        models["seat_pitch"].numeric("optimal", J=3.0)


def test_unknown_set(models):
    with pytest.raises(ParameterError, match=r"no parameter set 'best'.*valid: optimal, nominal"):
        models["cab5"].numeric("best")


@pytest.mark.parametrize(
    "override, message",
    [
        ({"Mc": 0.0}, "Mc must be > 0"),
        ({"Ithc": -1.0}, "Ithc must be > 0"),
        ({"K1": math.nan}, "K1 must be a finite number"),
        ({"C2": math.inf}, "C2 must be a finite number"),
        ({"K3": -5.0}, "K3 must be >= 0"),
    ],
    ids=["zero-mass", "negative-inertia", "nan", "inf", "negative-stiffness"],
)
def test_bad_values_are_rejected(models, override, message):
    with pytest.raises(ParameterError, match=message):
        models["cab5"].numeric("optimal", **override)


def test_all_bad_values_reported_together(models):
    with pytest.raises(ParameterError) as info:
        models["cab5"].numeric("optimal", Mc=0.0, K1=math.nan)
    assert len(info.value.problems) == 2


def test_fraction_rule(models):
    with pytest.raises(ParameterError, match=r"off_fraction must lie in \[0, 1\]"):
        models["seat_onoff"].numeric("optimal", off_fraction=1.5)


def singular_mass_model():
    b = symride.ModelBuilder("lever")
    b.coordinate("x1")
    b.coordinate("x2")
    b.input("x0")
    b.parameter("m", "mass")
    b.parameter("r", "ratio")
    b.parameter("k", "stiffness")
    b.body("beam", mass="m", translation=["x1 - r*x2"])
    b.link("mount1", "x1 - x0", spring="k")
    b.link("mount2", "x2 - x0", spring="k")
    b.parameter_set("nominal", {"m": 10.0, "r": 2.0, "k": 1000.0})
    return symride.Model(b.build())


def test_singular_mass_matrix_is_a_clear_error():
    with pytest.raises(NumericModelError, match=r"mass matrix is singular.*involves x1, x2"):
        singular_mass_model().numeric()


def test_numeric_arrays_are_read_only(models):
    num = models["cab5"].numeric("optimal")
    with pytest.raises(ValueError):
        num.M[0, 0] = 1.0


def test_nonlinear_laws_carry_their_coefficients(models):
    num = models["seat_bounce"].numeric("optimal")
    laws = {(l.link, l.kind): l.values for l in num.nonlinear_laws}
    assert laws == {
        ("suspension", "coulomb"): {"F": 38.0},
        ("suspension", "orifice"): {"Cv": 400.0},
        ("suspension", "stop"): {"Ks": 50000.0, "travel": 0.10},
    }
    assert_allclose(num.G, [[1.0, -1.0], [0.0, 1.0]])
    assert_allclose(num.G0, [[0.0], [1.0]])


# ---------------------------------------------------------------- issue 22: parameter values are plain numbers
@pytest.mark.parametrize(
    "value",
    [True, False, np.bool_(True), "85", b"85", [85.0], (85.0,), None, 85 + 0j, np.array([85.0])],
    ids=["True", "False", "numpy-bool", "text", "bytes", "list", "tuple", "None", "complex", "array"],
)
def test_numeric_overrides_must_be_plain_numbers(models, value):
    with pytest.raises(ParameterError, match=r"M0=.*must be finite numbers, not booleans or text"):
        models["seat_bounce"].numeric("optimal", M0=value)


@pytest.mark.parametrize("value", [True, "85", [85.0], None], ids=["True", "text", "list", "None"])
def test_numeric_model_values_must_be_plain_numbers(models, value):
    model = models["seat_bounce"]
    values = {**model.values("optimal"), "M0": value}
    with pytest.raises(ParameterError, match=r"M0: value must be a plain number \(not a boolean or text\)"):
        NumericModel(model.symbolic, values)


@pytest.mark.parametrize(
    "value",
    [85, 85.0, np.float32(85.0), np.int64(85), np.float64(85.0)],
    ids=["int", "float", "float32", "int64", "float64"],
)
def test_numeric_overrides_take_real_numbers(models, value):
    num = models["seat_bounce"].numeric("optimal", M0=value)
    assert num.values["M0"] == 85.0 and type(num.values["M0"]) is float


@pytest.mark.parametrize(
    "skew, refused",
    [(0.0, False), (0.5e-12, False), (2e-12, True), (1e-3, True)],
    ids=["symmetric", "within-rounding", "just-beyond", "asymmetric"],
)
def test_an_asymmetric_mass_matrix_is_refused(skew, refused):
    # the check is |M - M^T| <= 1e-12 of M's largest entry, entry by entry (what np.allclose(rtol=0) tested)
    class Fake:
        name, coordinates = "fake", ["a", "b"]
        M = np.array([[2.0, 0.5], [0.5 + skew * 2.0, 1.0]])

    if refused:
        with pytest.raises(NumericModelError, match="mass matrix is not symmetric"):
            NumericModel._check_mass_matrix(Fake())
    else:
        NumericModel._check_mass_matrix(Fake())
