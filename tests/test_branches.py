"""Multi-valued responses: every root of the amplitude equation, its stability, and sweeps that land on them."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from symride.cli import main
from symride.nonlinear import single_link
from symride.nonlinear.eqlin import NonlinearLinks, _receptance_with, harmonic_linearization, harmonic_maximum
from symride.nonlinear.simulate import Simulator

pytestmark = pytest.mark.slow  # scans of every root of the amplitude equation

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
        assert min(abs(reported - t[0]), abs(reported - t[2])) < 1e-6 * reported  # the solver's root is stable
    assert "several amplitudes (a jump)" in lin.message


def test_every_branch_reproduces_its_own_amplitude(seat, lin):
    """U = Phi(U): the linearized model at a branch's coefficients has that branch's link amplitude."""
    nl = NonlinearLinks(seat)
    for b in lin.branches:
        w = np.array([2 * np.pi * b.freq_hz])
        c, k = nl.harmonic(0, w, np.array([b.U]))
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
        assert_allclose(down[f], low, rtol=0.12)  # the lower branch: describing-function error ~ 10 %
        assert_allclose(up[f], high, rtol=0.3)  # the upper one, at resonance: ~ 25 %


def test_harmonic_command_reports_the_jump(capsys):
    code = main(
        [
            "harmonic",
            "seat_bounce",
            "--input",
            "z0",
            "--output",
            "z1",
            "--freqs",
            "1.3,1.38,1.6",
            "--amplitude",
            "2",
            "--params",
            "optimal",
            "--json",
        ]
    )
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["multivalued"] == [False, True, False]
    assert [b["stable"] for b in data["branches"]] == [True, False, True]
    assert all(b["frequency_hz"] == 1.38 for b in data["branches"])


def test_plot_draws_the_branches(lin):
    labels = [line.get_label() for line in lin.plot(["z1"]).axes[0].get_lines()]
    assert "z1: stable branches (jump)" in labels and "z1: unstable branch" in labels


def _upper(num, g):
    """The largest stable transmissibility z1 / z0 at each of *g* (the upper branch where there are several)."""
    r = harmonic_linearization(num, "z0", A, np.atleast_1d(g), ["z1"])
    v = r.transmissibility("z1").copy()
    for b in r.branches:
        if b.stable:
            k = np.flatnonzero(r.freqs_hz == b.freq_hz)
            v[k] = np.maximum(v[k], b.transmissibility["z1"])
    return v


@pytest.mark.parametrize("f", [1.9236098403172133, 1.925, 1.932143244735462], ids=["1.9236", "1.925", "1.9321"])
@pytest.mark.parametrize("company", [(), (1.5, 2.5), (0.1, 20.0)], ids=["alone", "1.5-2.5", "0.1-20"])
def test_a_frequency_finds_the_same_roots_whatever_the_other_frequencies(f, company):
    """Near the fold of the nominal bounce seat's stop jump (1.92-1.94 Hz at 2 m/s^2) the upper and middle
    roots are a few per cent apart in amplitude; the root scan's amplitudes are the same absolute grid at
    every frequency, so a frequency's branches do not depend on its neighbours in the call (they did: at
    1.9236 Hz alone the upper branch was missed, with 1.5 and 2.5 Hz it was found)."""
    num = symride.load("seat_bounce").numeric("nominal")
    alone = _upper(num, [f])[0]
    g = np.sort(np.r_[company, f])
    assert _upper(num, g)[np.searchsorted(g, f)] == pytest.approx(alone, rel=1e-12)


def test_the_upper_branch_maximum_is_the_dense_scans():
    """The upper branch's maximum (harmonic_maximum, branch="upper") against a dense independent scan of
    the upper-branch curve, 4001 frequencies over 1.90-1.94 Hz: the same value to 1e-6 (the scan's own
    spacing, 1e-5 Hz, bounds what it can resolve: 1e-8 relative at this curvature)."""
    num = symride.load("seat_bounce").numeric("nominal")
    r = harmonic_linearization(num, "z0", A, np.geomspace(0.1, 20, 60), ["z1"])
    peak = harmonic_maximum(num, r, "z1", branch="upper")
    g = np.linspace(1.90, 1.94, 4001)
    dense = _upper(num, g)
    assert peak.value == pytest.approx(float(dense.max()), rel=1e-6)
    assert peak.value >= float(dense.max()) * (1 - 1e-9)
    assert peak.frequency == pytest.approx(float(g[np.argmax(dense)]), abs=2e-5)


def test_the_root_scan_is_converged(monkeypatch):
    """The upper branch's maximum with the root scan's amplitudes four times denser: unchanged to 1e-9 (at
    25 a decade the branch ended 0.02 Hz early and its maximum read 10.3977 for 10.40905)."""
    num = symride.load("seat_bounce").numeric("nominal")
    g = np.geomspace(0.1, 20, 60)
    peak = harmonic_maximum(num, harmonic_linearization(num, "z0", A, g, ["z1"]), "z1", branch="upper")
    monkeypatch.setattr(single_link, "ROOT_GRID", 4 * single_link.ROOT_GRID)
    dense = harmonic_maximum(num, harmonic_linearization(num, "z0", A, g, ["z1"]), "z1", branch="upper")
    assert peak.value == pytest.approx(dense.value, rel=1e-9)
