"""The derived matrices against the thesis' printed equations.

Appendix II(i) (cab5) must be reproduced exactly; Appendix II(ii) (Model I)
exactly except the documented scan faults; the seat models against the
equations of chapters 2 and 4.  Source: Rakheja (1983), Appendix II and
eq. 2.1-2.2, 2.16-2.17, 4.44.
"""

import math

import numpy as np
import pytest
import scipy.linalg
import sympy as sp

import symride

S = {
    name: sp.Symbol(name, real=True)
    for name in (
        "Mc Ithc Iphc h2 a1 a2 b1 b2 K1 K2 K3 K4 K5 K6 C1 C2 C3 C4 C5 C6 M0 Iths Iphs h1 a3 b3 K7 C7 "
        "Ms Kc Cc Kz Mg J Kth Ke alpha1 alpha2 Jph Jf Kph beta"
    ).split()
}
globals().update(S)


def _same(a, b) -> list:
    """Entries (i, j) where a and b differ (simplify(a - b) != 0)."""
    a, b = sp.Matrix(a), sp.Matrix(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    return [(i, j) for i in range(a.rows) for j in range(a.cols) if sp.simplify(a[i, j] - b[i, j]) != 0]


def _cab_stiffness(k):
    """Appendix II(i) K (or C with k = C1..C6) as printed."""
    k1, k2, k3, k4, k5, k6 = k
    return sp.Matrix(
        [
            [k1 + k2 + k3 + k4, a1 * (k1 + k4) - a2 * (k2 + k3), b1 * (k1 + k2) - b2 * (k3 + k4), 0, 0],
            [
                a1 * (k1 + k4) - a2 * (k2 + k3),
                a1**2 * (k1 + k4) + a2**2 * (k2 + k3),
                b1 * (k1 * a1 - k2 * a2) + b2 * (k3 * a2 - k4 * a1),
                0,
                0,
            ],
            [
                b1 * (k1 + k2) - b2 * (k3 + k4),
                b1 * (k1 * a1 - k2 * a2) + b2 * (k3 * a2 - k4 * a1),
                b1**2 * (k1 + k2) + b2**2 * (k3 + k4),
                0,
                0,
            ],
            [0, 0, 0, k5, 0],
            [0, 0, 0, 0, k6],
        ]
    )


APP_II_I = {
    "M": sp.Matrix(
        [
            [Mc, 0, 0, 0, 0],
            [0, Ithc + Mc * h2**2, 0, 0, Mc * h2],
            [0, 0, Iphc + Mc * h2**2, Mc * h2, 0],
            [0, 0, Mc * h2, Mc, 0],
            [0, Mc * h2, 0, 0, Mc],
        ]
    ),
    "K": _cab_stiffness((K1, K2, K3, K4, K5, K6)),
    "C": _cab_stiffness((C1, C2, C3, C4, C5, C6)),
}
APP_II_I["Kf"] = APP_II_I["K"]  # [Kp] = [K]
APP_II_I["Cf"] = APP_II_I["C"]  # [Cp] = [C]


@pytest.mark.parametrize("name", ["M", "C", "K", "Cf", "Kf"])
def test_cab5_equals_appendix_ii_i_exactly(models, name):
    assert _same(getattr(models["cab5"], name), APP_II_I[name]) == []


def _model_i_printed():
    """Appendix II(ii) as printed, faults included; I_thth printed I^C_thth + ... read with the
    text's definition I_thth = I^C + I^S (the print's superscript C is the scan's)."""
    n = 6
    M = sp.zeros(n)
    M[0, 0] = Mc
    M[1, 1] = Ithc + Iths + M0 * h1**2 + Mc * h2**2
    M[1, 4] = M[4, 1] = M0 * h1 + Mc * h2
    M[2, 2] = Iphc  # scan fault: lacks Iphs and the h^2 terms
    M[2, 3] = M[3, 2] = M0 * h1 + Mc * h2
    M[3, 3] = M0 + Mc
    M[4, 4] = M0 + Mc
    M[5, 5] = M0

    def with_seat(k, k7, roll_roll=None):
        base = _cab_stiffness(k)
        out = sp.zeros(n)
        out[:5, :5] = base
        out[0, 0] += k7
        out[0, 1] += -a3 * k7
        out[1, 0] += -a3 * k7
        out[0, 2] += b3 * k7
        out[2, 0] += b3 * k7
        out[1, 1] += a3**2 * k7
        out[1, 2] += -b3 * a3 * k7
        out[2, 1] += -b3 * a3 * k7
        out[2, 2] += b3**2 * k7
        out[0, 5] = out[5, 0] = -k7
        out[1, 5] = out[5, 1] = a3 * k7
        out[2, 5] = out[5, 2] = -b3 * k7
        out[5, 5] = k7
        if roll_roll is not None:
            out[2, 2] = roll_roll
        return out

    K = with_seat((K1, K2, K3, K4, K5, K6), K7)
    # scan fault: the printed C has K entries in the roll-roll place
    C = with_seat((C1, C2, C3, C4, C5, C6), C7, roll_roll=b1**2 * (K1 + K2) + b2**2 * (K3 + K4) + b3**2 * K7)
    Kf = sp.zeros(n, 5)
    Kf[:5, :] = APP_II_I["Kf"]
    Cf = sp.zeros(n, 5)
    Cf[:5, :] = APP_II_I["Cf"]
    return {"M": M, "K": K, "C": C, "Kf": Kf, "Cf": Cf}


MODEL_I_FAULTS = {"M": [(2, 2)], "C": [(2, 2)], "K": [], "Kf": [], "Cf": []}


@pytest.mark.parametrize("name", ["M", "C", "K", "Cf", "Kf"])
def test_model_i_equals_appendix_ii_ii_except_scan_faults(models, name):
    printed = _model_i_printed()[name]
    assert _same(getattr(models["cab_seat_bounce"], name), printed) == MODEL_I_FAULTS[name]


def test_model_i_faulty_entries_are_the_physical_ones(models):
    m = models["cab_seat_bounce"]
    assert sp.simplify(m.M[2, 2] - (Iphc + Iphs + Mc * h2**2 + M0 * h1**2)) == 0
    assert sp.simplify(m.C[2, 2] - (b1**2 * (C1 + C2) + b2**2 * (C3 + C4) + b3**2 * C7)) == 0


def test_seat_bounce_equals_eq_2_1_2_2(models):
    m = models["seat_bounce"]
    assert _same(m.M, sp.diag(M0, Ms)) == []
    assert _same(m.K, sp.Matrix([[Kc, -Kc], [-Kc, Kc + Kz]])) == []
    assert _same(m.C, sp.Matrix([[Cc, -Cc], [-Cc, Cc]])) == []
    assert _same(m.Kf, sp.Matrix([[0], [Kz]])) == []


def _eq_4_44(ke):
    """Eq. 4.44's K and Kf with the end supports' stiffness *ke* in place of the printed Ke."""
    K = sp.Matrix(
        [
            [Kc, -Kc, 0, 0],
            [-Kc, Kz + Kc, -Kz, -alpha2 * Kz],
            [0, -Kz, ke + Kth + Kz, -alpha1 * Kth + alpha2 * Kz + alpha2 * ke],
            [
                0,
                -alpha2 * Kz,
                alpha2 * Kz - alpha1 * Kth + alpha2 * ke,
                alpha2**2 * Kz + alpha1**2 * Kth + alpha2**2 * ke,
            ],
        ]
    )
    Kf = sp.Matrix(
        [
            [0, 0],
            [0, 0],
            [Kth + ke, -alpha1 * Kth + alpha2 * ke],
            [-alpha1 * Kth + alpha2 * ke, alpha1**2 * Kth + alpha2**2 * ke],
        ]
    )
    return K, Kf


@pytest.mark.parametrize(
    "name, ke", [("seat_pitch", 2 * Ke), ("seat_pitch_eq213", Ke)], ids=["per-support-2Ke", "eq213-as-printed"]
)
def test_seat_pitch_equals_eq_4_44(name, ke):
    """Eq. 4.44 as printed (one term Ke: both supports together, seat_pitch_eq213) and with Ke read per
    support, as seat_roll reads it (two supports: 2 Ke, the bundled seat_pitch)."""
    m = symride.load(name)
    K, Kf = _eq_4_44(ke)
    assert _same(m.M, sp.diag(M0, Ms, Mg, J)) == []
    assert _same(m.K, K) == []
    assert _same(m.Kf, Kf) == []


def test_seat_roll_eq217_reading_equals_eq_2_16_2_17():
    m = symride.load("seat_roll_eq217")
    assert _same(m.M, sp.diag(Jph, Jf)) == []
    assert _same(m.K, sp.Matrix([[Kph, -Kph], [-Kph, Kph + Ke * beta**2]])) == []
    assert _same(m.Kf, sp.Matrix([[0], [Ke * beta**2]])) == []


def test_seat_roll_counts_both_end_supports(models):
    """The adopted reading: eq. 2.16-2.17 with two supports at +-beta (2 Ke beta^2, seat_roll's notes)."""
    m = models["seat_roll"]
    assert _same(m.M, sp.diag(Jph, Jf)) == []
    assert _same(m.K, sp.Matrix([[Kph, -Kph], [-Kph, Kph + 2 * Ke * beta**2]])) == []
    assert _same(m.Kf, sp.Matrix([[0], [2 * Ke * beta**2]])) == []


def test_seat_pitch_nonlinear_forces_follow_eq_2_12_to_2_14(models):
    """Q_nl rows: eq. 2.12 +(Fc + Fd) on zs; 2.13 -(Fc + Fd) + Fd_theta on zg;
    2.14 -alpha2 (Fc + Fd) - alpha1 Fd_theta on theta1 (all on the left-hand side)."""
    m = models["seat_pitch"]
    r = {n: sp.Symbol(n + "'", real=True) for n in ("zs", "zg", "theta1", "z0", "theta0")}
    Fz, Cz, Cth = (sp.Symbol(n, real=True) for n in ("Fz", "Cz", "Cth"))
    u = r["zs"] - r["zg"] - alpha2 * r["theta1"]
    v = r["zg"] - r["z0"] - alpha1 * (r["theta1"] - r["theta0"])
    f_bounce = Fz * sp.sign(u) + Cz * sp.Abs(u) * u
    f_pitch = Cth * sp.Abs(v) * v
    lhs_terms = [0, f_bounce, -f_bounce + f_pitch, -alpha2 * f_bounce - alpha1 * f_pitch]
    q_nl = m.symbolic.nonlinear_forces
    for row, expected in enumerate(lhs_terms):
        assert sp.simplify(-q_nl[row] - expected) == 0, row


def test_model_iii_mass_matrix_equals_print_for_its_kinematics(models):
    """Appendix II(iv) M, with h3 = 0 and h4 = h1 (Table II.1: y1 = y2 + h1 phi1)."""
    m = models["cab_seat_bounce_roll"]
    h3, h4 = sp.Symbol("h3", real=True), sp.Symbol("h4", real=True)
    printed = sp.Matrix(
        [
            [Mc, 0, 0, 0, 0, 0, 0],
            [0, Mc * h2**2 + M0 * h1**2 + Ithc + Iths, 0, 0, Mc * h2 + M0 * h1, 0, 0],
            [0, 0, Mc * h2**2 + Iphc, Mc * h2, 0, 0, 0],
            [0, 0, Mc * h2, M0 + Mc, 0, 0, M0 * h1],
            [0, Mc * h2 + M0 * h1, 0, 0, M0 + Mc, 0, 0],
            [0, 0, 0, 0, 0, M0, 0],
            [0, 0, 0, M0 * h1, 0, 0, M0 * h1**2 + Iphs],
        ]
    )
    assert _same(m.M.subs({h3: 0, h4: h1}), printed) == []


def test_model_iii_stiffness_equals_print_but_one_sign(models):
    m = models["cab_seat_bounce_roll"]
    K9 = sp.Symbol("K9", real=True)
    printed = sp.zeros(7)
    printed[:5, :5] = _cab_stiffness((K1, K2, K3, K4, K5, K6))
    printed[0, 0] += K7
    printed[2, 2] += b3**2 * K7 + K9
    printed[1, 2] += -a3 * b3 * K7
    printed[2, 1] += -a3 * b3 * K7
    printed[2, 0] = b1 * (K1 + K2) + b2 * (K3 + K4)  # as printed (sign fault)
    printed[0, 5] = printed[5, 0] = -K7
    printed[1, 5] = printed[5, 1] = a3 * K7
    printed[2, 5] = printed[5, 2] = -b3 * K7
    printed[5, 5] = K7
    printed[2, 6] = printed[6, 2] = -K9
    printed[6, 6] = K9
    derived = m.K.subs({a3: 0, b3: 0})
    assert _same(derived, printed.subs({a3: 0, b3: 0})) == [(2, 0)]


@pytest.mark.parametrize("h3", [0.0, 0.2, 0.5])
def test_model_iii_operator_is_one_rigid_body_for_any_pivot_height(models, h3):
    """With no relative roll the operator's cg moves as at height h1, laterally as longitudinally."""
    m = models["cab_seat_bounce_roll"]
    num = m.numeric("optimal", h3=h3, h1=0.8)
    a, b = num.output_rows(["operator_y", "operator_x"])
    q = num.coordinates
    assert a[0, q.index("phi1")] + a[0, q.index("phi2")] == pytest.approx(0.8)  # phi1 = phi2: arm h1
    assert a[1, q.index("theta2")] == pytest.approx(0.8)


# --------------------------------------------------------------------------- the Ke reading (issue 23)
# Ke is one end support in both rotational models: 2 Ke in pitch, 2 Ke beta^2 in roll.  The rotational
# resonances at the Table 6.3 optima, computed by hand from Table 2.2 and Table 6.3 (not from the
# derivation), against the model's modes and the response peaks the text states (Fig. 6.12: roll 0.55 Hz,
# Fig. 6.18: pitch 0.65 Hz).
_T22 = dict(
    M0=85.0,
    Ms=4.5,
    Mg=10.0,
    Jth0=9.36,
    Jths=0.12,
    Jtho=0.06,
    Jthi=0.04,
    Jph0=6.41,
    Jphs=0.08,
    Jphi=0.025,
    Jf=0.04,
    h0=0.335,
    hs=0.15,
    alpha1=0.15,
    alpha2=0.09,
    beta=0.10,
)
_T63 = dict(Kc=12000.0, Kz=6023.0, Kth=3090.0, Ke=8974.0, Kph=4370.0)


def _roll_hz(supports: int) -> float:
    """Eq. 2.16-2.17 undamped, 2 DOF in closed form: the lower root of
    w^4 - (a + b) w^2 + Kph k / (Jph Jf) = 0, a = Kph / Jph, b = (Kph + k) / Jf, k = supports Ke beta^2."""
    v = {**_T22, **_T63}
    jph = v["Jph0"] + v["Jphi"] + v["Jphs"] + v["M0"] * v["h0"] ** 2 + v["Ms"] * v["hs"] ** 2  # eq. 2.18
    k = supports * v["Ke"] * v["beta"] ** 2
    a, b, det = v["Kph"] / jph, (v["Kph"] + k) / v["Jf"], v["Kph"] * k / (jph * v["Jf"])
    w2 = ((a + b) - math.sqrt((a + b) ** 2 - 4 * det)) / 2
    return math.sqrt(w2) / (2 * math.pi)


def _pitch_hz(supports: int, operator_inertia: bool) -> float:
    """Eq. 2.11-2.14 undamped (eq. 4.44's K with supports x Ke), the mode whose energy is mostly pitch."""
    v = {**_T22, **_T63}
    j = (
        v["Jtho"]
        + v["Jthi"]
        + v["Jths"]
        + v["M0"] * v["h0"] ** 2
        + v["Ms"] * v["hs"] ** 2
        + (v["Jth0"] if operator_inertia else 0.0)
    )
    ke, kz, kth, kc, a1, a2 = supports * v["Ke"], v["Kz"], v["Kth"], v["Kc"], v["alpha1"], v["alpha2"]
    K = np.array(
        [
            [kc, -kc, 0, 0],
            [-kc, kz + kc, -kz, -a2 * kz],
            [0, -kz, ke + kth + kz, -a1 * kth + a2 * kz + a2 * ke],
            [0, -a2 * kz, a2 * kz - a1 * kth + a2 * ke, a2**2 * kz + a1**2 * kth + a2**2 * ke],
        ]
    )
    M = np.diag([v["M0"], v["Ms"], v["Mg"], j])
    w2, shapes = scipy.linalg.eigh(K, M)
    share = shapes[3] ** 2 * j / np.einsum("ik,ij,jk->k", shapes, M, shapes)
    return float(np.sqrt(w2[np.argmax(share)]) / (2 * np.pi))


# model, coordinate, hand-computed resonance (Hz), relative tolerance of the model against it
KE_READINGS = [
    ("seat_roll", "phi1", _roll_hz(2), 2e-3),
    ("seat_roll_eq217", "phi1", _roll_hz(1), 2e-3),
    ("seat_pitch", "theta1", _pitch_hz(2, True), 2e-3),
    ("seat_pitch_eq213", "theta1", _pitch_hz(1, True), 2e-3),
    ("seat_pitch_eq215", "theta1", _pitch_hz(2, False), 2e-3),
]


@pytest.mark.parametrize("name, coordinate, hand_hz, rtol", KE_READINGS, ids=[c[0] for c in KE_READINGS])
def test_rotational_resonance_equals_the_hand_computation(name, coordinate, hand_hz, rtol):
    """The model's mode (light cushion damping Cc only: the damped natural frequency differs from the
    undamped one by far less than 0.2 %) against the closed form of its reading."""
    mode = next(m for m in symride.load(name).numeric("optimal").modes() if m.coordinate == coordinate)
    assert mode.frequency_hz == pytest.approx(hand_hz, rel=rtol)


def test_hand_computation_matches_the_printed_numbers():
    """The numbers quoted in seat_pitch's ke_reading notes and docs/thesis.md."""
    assert [round(_roll_hz(2), 3), round(_roll_hz(1), 3)] == [0.519, 0.371]
    assert [
        round(_pitch_hz(2, True), 3),
        round(_pitch_hz(1, True), 3),
        round(_pitch_hz(2, False), 3),
        round(_pitch_hz(1, False), 3),
    ] == [0.445, 0.413, 0.618, 0.568]


@pytest.mark.parametrize("operator_inertia", [True, False], ids=["J-with-operator", "J-as-eq215-prints"])
def test_per_support_reading_is_closer_to_figs_6_12_and_6_18_in_both_models(operator_inertia):
    """Evidence for the adopted reading, over both models at once and under either pitch inertia: the
    per-support Ke (2 Ke, 2 Ke beta^2) is closer to the stated resonances than both supports together."""

    def error(supports):
        return (abs(math.log(_roll_hz(supports) / 0.55)), abs(math.log(_pitch_hz(supports, operator_inertia) / 0.65)))

    per_support, together = error(2), error(1)
    assert per_support[0] < together[0] and per_support[1] < together[1]
