"""The four cab models against an independent numeric build of the same kinematics.

The test writes the kinematics of SPEC sections 2-3 directly as numeric
velocity and deflection vectors (no SymPy, no Lagrange) and forms
M = sum m r r^T, K = sum k g g^T, Kf = sum k g g0^T (C, Cf alike), then
compares with the symbolic derivation evaluated at random parameters.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from conftest import CAB_MODELS

CAB = ["z2", "theta2", "phi2", "y2", "x2"]
INPUTS = ["z0", "theta0", "phi0", "y0", "x0"]
EXTRA = {
    "cab5": [],
    "cab_seat_bounce": ["z1"],
    "cab_seat_bounce_lateral": ["z1", "y1"],
    "cab_seat_bounce_roll": ["z1", "phi1"],
}


def _random_values(model, rng):
    out = {}
    for p in model.symbolic.primary_parameters:
        base = model.parameter_sets["optimal"].values[p.name]
        if p.quantity == "length":
            out[p.name] = rng.uniform(-0.6, 0.6) if p.name in ("a3", "b3", "h3") else rng.uniform(0.2, 1.0)
        else:
            out[p.name] = base * rng.uniform(0.5, 2.0) if base else rng.uniform(10.0, 1000.0)
    return out


def independent_matrices(name, p):
    coords = CAB + EXTRA[name]
    n, m = len(coords), len(INPUTS)
    e = {c: np.eye(n)[i] for i, c in enumerate(coords)}
    u = {c: np.eye(m)[i] for i, c in enumerate(INPUTS)}
    kinetic = [
        (p["Mc"], e["z2"]),
        (p["Mc"], e["x2"] + p["h2"] * e["theta2"]),
        (p["Mc"], e["y2"] + p["h2"] * e["phi2"]),
        (p["Ithc"], e["theta2"]),
        (p["Iphc"], e["phi2"]),
    ]
    links = []
    for k, c, l, w in (
        (p["K1"], p["C1"], p["a1"], p["b1"]),
        (p["K2"], p["C2"], -p["a2"], p["b1"]),
        (p["K3"], p["C3"], -p["a2"], -p["b2"]),
        (p["K4"], p["C4"], p["a1"], -p["b2"]),
    ):
        links.append((k, c, e["z2"] + l * e["theta2"] + w * e["phi2"], u["z0"] + l * u["theta0"] + w * u["phi0"]))
    links.append((p["K5"], p["C5"], e["y2"], u["y0"]))
    links.append((p["K6"], p["C6"], e["x2"], u["x0"]))
    zero_in = np.zeros(m)
    if name != "cab5":
        seat_floor = e["z2"] - p["a3"] * e["theta2"] + p["b3"] * e["phi2"]
        links.append((p["K7"], p["C7"], e["z1"] - seat_floor, zero_in))
        kinetic += [(p["M0"], e["z1"]), (p["M0"], e["x2"] + p["h1"] * e["theta2"]), (p["Iths"], e["theta2"])]
    if name == "cab_seat_bounce":
        kinetic += [(p["M0"], e["y2"] + p["h1"] * e["phi2"]), (p["Iphs"], e["phi2"])]
    elif name == "cab_seat_bounce_lateral":
        kinetic += [(p["M0"], e["y1"]), (p["Iphs"], e["phi2"])]
        links.append((p["K8"], p["C8"], e["y1"] - e["y2"] - p["h1"] * e["phi2"], zero_in))
    elif name == "cab_seat_bounce_roll":
        h4 = p["h1"] - p["h3"]  # cg above the roll pivot, at the height h1
        kinetic += [(p["M0"], e["y2"] + p["h3"] * e["phi2"] + h4 * e["phi1"]), (p["Iphs"], e["phi1"])]
        links.append((p["K9"], p["C9"], e["phi1"] - e["phi2"], zero_in))
    M = sum(mass * np.outer(r, r) for mass, r in kinetic)
    K = sum(k * np.outer(g, g) for k, _, g, _ in links)
    C = sum(c * np.outer(g, g) for _, c, g, _ in links)
    Kf = sum(k * np.outer(g, g0) for k, _, g, g0 in links)
    Cf = sum(c * np.outer(g, g0) for _, c, g, g0 in links)
    return {"M": M, "C": C, "K": K, "Cf": Cf, "Kf": Kf}


@pytest.mark.parametrize("seed", [1, 2, 3], ids=lambda s: f"seed{s}")
@pytest.mark.parametrize("name", CAB_MODELS)
def test_symbolic_equals_independent_numeric_build(models, name, seed):
    model = models[name]
    values = _random_values(model, np.random.default_rng(seed))
    num = model.numeric("optimal", **values)
    assert num.coordinates == CAB + EXTRA[name]
    expected = independent_matrices(name, values)
    for key in ("M", "C", "K", "Cf", "Kf"):
        assert_allclose(getattr(num, key), expected[key], rtol=1e-12, atol=1e-9, err_msg=key)
