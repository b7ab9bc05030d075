"""The numbers of every bundled model's nonlinear laws, unchanged by the law table (issue 24 A).

``tests/data/law_numbers.json`` was recorded by :func:`nonlinear_numbers` (``python tests/test_law_numbers.py
--record``) on the code before the force laws moved into the law table (commit 4482ab0): the harmonic
linearization (compiled single-link kernel and the general path) at three amplitudes, the Gaussian
linearization, and the fixed-step and adaptive simulations of each bundled model with nonlinear laws, two
with their stops made tight so that the stops' equivalent stiffness is exercised.  Every number must agree
within 1e-12 of its array's scale, but the adaptive (Dormand-Prince, rtol 1e-7) samples: within
:data:`DOPRI_RTOL`.  Those samples are only as accurate as the integrator: against a converged run
(rtol 1e-12) they are off by up to 1.8e-5 of their scale (the longitudinal seat's stick-slip; 7.6e-6 the
bouncing seat's) as accelerations, the recorded ones and today's alike, and their accepted steps depend on the last bits of
the right-hand side and the error estimates (the CPU level a kernel was compiled for, the order of the
generated right-hand side's sums).  The generated right-hand side moved them by 6.2e-6 of their scale, less
than their own error; a wrong force or a wrong coefficient moves them by far more than 5e-5.  They are the
coordinate's displacement, recorded with the code before the generated right-hand side (commit af1d948):
a switching damper's acceleration jumps where it switches, so an acceleration sample at a switching instant
is either value (the skyhook's sample at 0.8 s: 1.57 or -5.10 m/s^2 as the last bits fall), while the
displacement is continuous there.
"""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import symride
from symride.nonlinear.eqlin import harmonic_linearization
from symride.nonlinear.gaussian import gaussian_linearization
from symride.nonlinear.simulate import DormandPrince, Simulator

DATA = Path(__file__).parent / "data" / "law_numbers.json"
MODELS = ["seat_bounce", "seat_lateral", "seat_longitudinal", "seat_onoff", "seat_pitch", "seat_roll"]
#: the adaptive integrator's samples: their own accuracy at rtol 1e-7 (see the module notes)
DOPRI_RTOL = 5e-5
CASES = [(n, {}) for n in MODELS] + [("seat_bounce", {"dz": 0.012}), ("seat_lateral", {"dy": 0.012})]


def case_id(name, over):
    return name + "".join(f"_{k}={v}" for k, v in over.items())


def nonlinear_numbers(name: str, over: dict) -> dict:
    """Harmonic, Gaussian and simulated numbers of one bundled model (with parameter overrides *over*)."""
    num = symride.load(name).numeric(**over)
    inp, coord, link = num.inputs[0], num.coordinates[0], num.nonlinear_laws[0].link
    rec = {}
    f = np.geomspace(0.3, 20.0, 40)
    for amp in (0.3, 2.0, 8.0):
        for key, general in (("harmonic", False), ("general", True)):
            r = harmonic_linearization(num, inp, amp, f, [coord, link], _force_general=general)
            rec[f"{key}_{amp}"] = {
                "H": np.abs(r.H).ravel().tolist(),
                "U": r.amplitude_U.ravel().tolist(),
                "c": r.c_eq.ravel().tolist(),
                "k": r.k_eq.ravel().tolist(),
            }
    fg = np.geomspace(0.5, 20.0, 200)
    g = gaussian_linearization(num, symride.get_excitation("iso_tractor_class2", fg), [coord, link], fg)
    rec["gaussian"] = {
        "ms": [float(np.trapezoid(g.psd[o], fg)) for o in (coord, link)],
        "c": g.linearization.c_eq[0].tolist(),
        "k": g.linearization.k_eq[0].tolist(),
    }
    for control in ["passive", "scheme1", "skyhook"] if name == "seat_onoff" else ["passive"]:
        sim = Simulator(num, control)
        h = sim.harmonic(inp, 2.0, 1.7, coord, samples_per_period=200, max_periods=12)
        w = 2 * np.pi * np.array([0.9, 1.7, 3.1])
        ca = np.zeros((3, len(num.inputs)), dtype=complex)
        ca[:, 0] = [3.0, -2.0j, 1.0 + 1.0j]
        t = np.arange(801) / 200.0
        res = sim.run(t, w, ca)
        res2 = sim.run(t[:201], w, ca, integrator=DormandPrince())
        rec[f"simulate_{control}"] = {
            "peak": [h.peak],
            "first": [h.first_harmonic],
            "rms": [float(np.sqrt(np.mean(res.output(coord) ** 2)))],
            "rms_link": [float(np.sqrt(np.mean(res.output(link, "displacement") ** 2)))],
            "forces": res.forces[::50].ravel().tolist(),
            "dopri": res2.output(coord, "displacement")[::20].tolist(),
        }
    return rec


@pytest.fixture(scope="module")
def recorded():
    return json.loads(DATA.read_text())


@pytest.mark.parametrize("name, over", CASES, ids=[case_id(*c) for c in CASES])
def test_numbers_unchanged(recorded, name, over):
    expected = recorded[case_id(name, over)]
    got = nonlinear_numbers(name, over)
    assert sorted(got) == sorted(expected)
    for key, fields in expected.items():
        for field, values in fields.items():
            values = np.asarray(values, dtype=float)
            scale = float(np.max(np.abs(values), initial=0.0))
            rtol = DOPRI_RTOL if field == "dopri" else 1e-12
            np.testing.assert_allclose(
                got[key][field], values, rtol=rtol, atol=rtol * scale, err_msg=f"{case_id(name, over)} {key}.{field}"
            )


if __name__ == "__main__" and sys.argv[1:] == ["--record"]:
    DATA.write_text(json.dumps({case_id(*c): nonlinear_numbers(*c) for c in CASES}, indent=0) + "\n")
