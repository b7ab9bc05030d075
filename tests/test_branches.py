"""Multi-valued responses: every root of the amplitude equation, its stability, and sweeps that land on them."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from symride.cli import main
from symride.nonlinear.eqlin import NonlinearLinks, _coefficients, _receptance_with, harmonic_linearization
from symride.nonlinear.simulate import Simulator

pytestmark = pytest.mark.slow   # scans of every root of the amplitude equation

A = 2.0
JUMP = np.linspace(1.30, 1.50, 21)


@pytest.fixture(scope="module")
def seat():
    return symride.load("seat_bounce").numeric("optimal")


@pytest.fixture(scope="module")
def lin(seat):
    return harmonic_linearization(seat, "z0", A, JUMP, ["z1", "suspension"])


def test_the_friction_softened_resonance_has_three_roots(lin):
    multi = lin.freqs_hz[lin.multivalued]
    assert multi.size >= 3 and 1.35 < multi.min() and multi.max() < 1.46
    for f in multi:
        branches = sorted(lin.branches_at(f), key=lambda b: b.U)
        assert [b.stable for b in branches] == [True, False, True]
        t = [b.transmissibility["z1"] for b in branches]
        assert t[0] < t[1] < t[2]
        reported = lin.transmissibility("z1")[np.searchsorted(lin.freqs_hz, f)]
        assert min(abs(reported - t[0]), abs(reported - t[2])) < 1e-6 * reported   # the solver's root is stable
    assert "several amplitudes (a jump)" in lin.message


def test_every_branch_reproduces_its_own_amplitude(seat, lin):
    """U = Phi(U): the linearized model at a branch's coefficients has that branch's link amplitude."""
    nl = NonlinearLinks(seat)
    for b in lin.branches:
        w = np.array([2 * np.pi * b.freq_hz])
        c, k = _coefficients(nl, 0, w, np.array([b.U]), True)
        H = _receptance_with(seat, nl.G, nl.G0, c[:, None], k[:, None], w)[0, :, 0]
        deflection = abs(nl.G[0] @ H - nl.G0[0, 0]) * A / w[0] ** 2
        assert_allclose(deflection, b.U, rtol=1e-6)


def test_the_answer_no_longer_depends_on_the_frequency_grid(seat):
    coarse = harmonic_linearization(seat, "z0", A, [1.2, 1.38, 1.6], ["z1"])
    fine = harmonic_linearization(seat, "z0", A, np.r_[np.linspace(1.2, 1.37, 30), 1.38], ["z1"])
    a, b = coarse.branches_at(1.38), fine.branches_at(1.38)
    assert len(a) == len(b) == 3
    assert_allclose([x.transmissibility["z1"] for x in a], [x.transmissibility["z1"] for x in b], rtol=1e-6)


def test_sweeps_up_and_down_land_on_the_two_stable_branches(seat, lin):
    """Integration (stick-slip friction) from each side: up stays high, down stays low, across the jump."""
    sim = Simulator(seat)
    freqs = np.linspace(1.30, 1.40, 6)
    up = {round(r.freq_hz, 6): r.first_harmonic for r in sim.sweep("z0", A, freqs, "z1")}
    down = {round(r.freq_hz, 6): r.first_harmonic for r in sim.sweep("z0", A, freqs[::-1], "z1")}
    hysteresis = [f for f in up if up[f] > 1.5 * down[f]]
    assert hysteresis, "no hysteresis between the sweeps"
    for f in hysteresis:
        branches = sorted(lin.branches_at(JUMP[np.argmin(abs(JUMP - f))]), key=lambda b: b.U)
        if len(branches) != 3:
            continue
        low, high = branches[0].transmissibility["z1"], branches[2].transmissibility["z1"]
        assert abs(down[f] - low) < abs(down[f] - high) and abs(up[f] - high) < abs(up[f] - low)
        assert_allclose(down[f], low, rtol=0.12)     # the lower branch: describing-function error ~ 10 %
        assert_allclose(up[f], high, rtol=0.3)       # the upper one, at resonance: ~ 25 %


def test_harmonic_command_reports_the_jump(capsys):
    code = main(["harmonic", "seat_bounce", "--input", "z0", "--output", "z1", "--freqs", "1.3,1.38,1.6",
                 "--amplitude", "2", "--params", "optimal", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["multivalued"] == [False, True, False]
    assert [b["stable"] for b in data["branches"]] == [True, False, True]
    assert all(b["frequency_hz"] == 1.38 for b in data["branches"])


def test_plot_draws_the_branches(lin):
    labels = [line.get_label() for line in lin.plot(["z1"]).axes[0].get_lines()]
    assert "z1: stable branches (jump)" in labels and "z1: unstable branch" in labels
