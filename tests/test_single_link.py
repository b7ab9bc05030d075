"""The single-link harmonic linearization's rank-one structure and its compiled kernels (issue 25, goal 3).

The kernels' answers are checked against independent computations: the rank-one (Sherman-Morrison) update
against the full solve of the dynamic stiffness with the link's element in it, the compiled modal expansion
against numpy's, the interleaved Illinois iterations against one frequency at a time, the root scan's
shortcut (monotone below the stops) against sampling every grid point, and each refined root
against the bisection it replaced.
"""

import functools
import math
import pickle

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import symride
from symride.nonlinear import single_link
from symride.nonlinear.branches import Branch, Branches
from symride.nonlinear.describing import C_EQ_MAX
from symride.nonlinear.eqlin import NonlinearLinks, harmonic_linearization, nonlinear_links
from symride.nonlinear.single_link import reference_damping, reference_solutions

#: every bundled model with one nonlinear link (two with tight stops: jumps at more frequencies)
MODELS = [
    ("seat_bounce", {}),
    ("seat_lateral", {}),
    ("seat_longitudinal", {}),
    ("seat_onoff", {}),
    ("seat_roll", {}),
    ("seat_bounce", {"dz": 0.012}),
    ("seat_lateral", {"dy": 0.012}),
]
MODEL_IDS = [n + "".join(f"-{k}{v}" for k, v in o.items()) for n, o in MODELS]


def _num(name, over):
    return symride.load(name).numeric(**over)


def _full_solve(num, j, w, c, k, rows):
    """rows . x with (K + k g g^T - w^2 M + i w (C + c g g^T)) x = Kf + k g g0 + i w (Cf + c g g0): the dynamic
    stiffness with the link's element, solved directly (no reference system, no update)."""
    nl = NonlinearLinks(num)
    g, g0 = nl.G[0], nl.G0[0, j]
    Z = num.K + k * np.outer(g, g) - w * w * num.M + 1j * w * (num.C + c * np.outer(g, g))
    R = num.Kf[:, j] + k * g * g0 + 1j * w * (num.Cf[:, j] + c * g * g0)
    x = np.linalg.solve(Z, R)
    return rows @ x, g @ x - g0


@pytest.mark.parametrize("name, over", MODELS, ids=MODEL_IDS)
def test_rank_one_update_equals_the_full_solve(name, over):
    # random frequencies and trial coefficients (damping up to 20x the reference's, stiffness up to 3x the
    # largest diagonal stiffness): the update from the reference system equals the direct solve
    num = _num(name, over)
    nl, j = nonlinear_links(num), 0
    g, g0 = nl.G[0], float(nl.G0[0, j])
    rng = np.random.default_rng(20251220)
    f = np.sort(rng.uniform(0.2, 25.0, 40))
    w = 2 * np.pi * f
    c_ref = reference_damping(num)
    c = rng.uniform(0.0, 20 * c_ref, f.size)
    k = rng.uniform(0.0, 3 * float(np.max(np.diag(num.K))), f.size)
    rows, rows0 = num.output_rows(num.coordinates)
    P = np.ascontiguousarray(reference_solutions(num, g, g0, j, c_ref, w, np.vstack([g[None, :], rows])))
    Y = np.empty((f.size, rows.shape[0]), dtype=complex)
    single_link._link_outputs(w, P, g0, c_ref, np.ascontiguousarray(rows0[:, j]), np.arange(f.size), c, k, Y)
    for q in range(f.size):
        y, d = _full_solve(num, j, w[q], c[q], k[q], rows)
        assert_allclose(Y[q], y + rows0[:, j], rtol=1e-12, atol=1e-12 * np.abs(y).max(), err_msg=f"{f[q]} Hz")
        # the deflection: (b - g0) / (1 + sigma a), sigma = i w (c - c_ref) + k
        sigma = 1j * w[q] * (c[q] - c_ref) + k[q]
        assert (P[q, 0, 1] - g0) / (1 + sigma * P[q, 0, 0]) == pytest.approx(d, rel=1e-12)


@pytest.mark.parametrize("name, over", MODELS[:5], ids=MODEL_IDS[:5])
def test_compiled_modal_expansion_equals_numpys(name, over):
    num = _num(name, over)
    harmonic_linearization(num, num.inputs[0], 1.0, [1.0, 2.0])  # builds the reference system's expansion
    basis = single_link.REFERENCES.peek(num, 0)[1]
    assert basis is not None
    w = 2 * np.pi * np.geomspace(0.05, 80, 301)
    rows = np.vstack([nonlinear_links(num).G[0][None, :], num.output_rows(num.coordinates)[0]])
    ref = basis.response(w, rows)
    assert_allclose(single_link.modal_rows(basis, w, rows), ref, rtol=0, atol=1e-14 * np.abs(ref).max())


def _kernel(num, amplitude, f, lanes):
    """The one-root kernel's outputs with *lanes* frequencies interleaved."""
    nl = nonlinear_links(num)
    g, g0 = nl.G[0], float(nl.G0[0, 0])
    w = 2 * np.pi * f
    c_ref = reference_damping(num)
    P = reference_solutions(num, g, g0, 0, c_ref, w, g[None, :])
    a = P[:, 0, 0]
    numer = np.abs(P[:, 0, 1] - g0) * amplitude / w**2
    out = np.zeros((3, f.size))
    flags = np.zeros((3, f.size), dtype=bool)
    flags[2] = True
    iters = single_link._single_link_kernel(
        w, a.real.copy(), a.imag.copy(), numer, *nl.single_link_terms, C_EQ_MAX, 1e-8, 200, c_ref,
        out[0], flags[0], flags[1], flags[2], out[1], out[2], np.empty((5, f.size)), np.empty(lanes, dtype=np.int64),
    )  # fmt: skip
    return out, flags, iters


@pytest.mark.parametrize("lanes", [2, 4, 7], ids=lambda n: f"{n}-lanes")
@pytest.mark.parametrize("name, over", MODELS, ids=MODEL_IDS)
def test_interleaved_illinois_takes_the_steps_of_one_frequency_alone(name, over, lanes):
    # the same arithmetic in the same order per frequency: bit for bit the results of one lane
    num = _num(name, over)
    f = np.geomspace(0.3, 20.0, 157)
    for amplitude in (0.3, 2.0, 8.0):
        one = _kernel(num, amplitude, f, 1)
        many = _kernel(num, amplitude, f, lanes)
        assert_array_equal(many[0], one[0])
        assert_array_equal(many[1], one[1])
        assert many[2] == one[2]


def _every_root_unpruned(monkeypatch):
    monkeypatch.setattr(single_link, "_every_root", functools.partial(single_link._every_root, prune=False))


@pytest.mark.parametrize("amplitude", [0.3, 2.0, 8.0, 15.0], ids=lambda a: f"A{a}")
@pytest.mark.parametrize("name, over", MODELS, ids=MODEL_IDS)
def test_pruned_root_scan_finds_what_sampling_every_point_finds(monkeypatch, name, over, amplitude):
    # the shortcut (below the stops: monotone, two samples or none) counts the same changes as the grid
    # sampled at every point, so the same roots, bit for bit
    num = _num(name, over)
    f = np.geomspace(0.3, 20.0, 400)
    fast = harmonic_linearization(num, num.inputs[0], amplitude, f)
    with monkeypatch.context() as m:
        _every_root_unpruned(m)
        every = harmonic_linearization(num, num.inputs[0], amplitude, f)
    assert [(b.freq_hz, b.U, b.stable) for b in fast.branches] == [(b.freq_hz, b.U, b.stable) for b in every.branches]
    assert [b.transmissibility for b in fast.branches] == [b.transmissibility for b in every.branches]


#: (model, overrides, amplitude, at least this many frequencies with a jump among 400 from 0.3 to 20 Hz)
JUMPS = [
    ("seat_bounce", {}, 2.0, 15),
    ("seat_bounce", {}, 8.0, 3),
    ("seat_longitudinal", {}, 2.0, 20),
    ("seat_bounce", {"dz": 0.012}, 0.3, 20),
    ("seat_lateral", {"dy": 0.012}, 2.0, 8),
]
JUMP_IDS = [f"{n}{''.join(f'-{k}{v}' for k, v in o.items())}-A{a}" for n, o, a, _ in JUMPS]


@pytest.mark.parametrize("name, over, amplitude, at_least", JUMPS, ids=JUMP_IDS)
def test_the_models_have_jumps_for_the_scan_to_find(name, over, amplitude, at_least):
    # (so that the comparisons compare roots, not empty lists): three roots at each such frequency
    num = _num(name, over)
    r = harmonic_linearization(num, num.inputs[0], amplitude, np.geomspace(0.3, 20.0, 400))
    assert np.count_nonzero(r.multivalued) >= at_least
    assert all(len(r.branches_at(fq)) == 3 for fq in r.freqs_hz[r.multivalued])


def _bisection(ua, ub, wq, ar, ai, n2, laws, c_ref, iterations=45):
    """The refinement before issue 25: bisection in log U on the sign of numer^2 - U^2 |1 + z a|^2."""
    ms = single_link._modulus_sq.py_func
    above_a = n2 > ua * ua * ms(ua, wq, ar, ai, *laws, c_ref)
    for _ in range(iterations):
        um = math.sqrt(ua * ub)
        if (n2 > um * um * ms(um, wq, ar, ai, *laws, c_ref)) == above_a:
            ua = um
        else:
            ub = um
    return math.sqrt(ua * ub)


@pytest.mark.parametrize("name, over, amplitude, at_least", JUMPS, ids=JUMP_IDS)
def test_each_root_is_the_one_bisection_finds(monkeypatch, name, over, amplitude, at_least):
    # Illinois to the last bits and 45 bisections in log U from the same grid interval: the same crossing
    num = _num(name, over)
    f = np.geomspace(0.3, 20.0, 400)
    seen = []
    refine = single_link._refine

    def spy(ua, ub, wq, ar, ai, n2, F, Cv, Ks, delta, c_max, c_ref, iterations):
        u = refine.py_func(ua, ub, wq, ar, ai, n2, F, Cv, Ks, delta, c_max, c_ref, iterations)
        seen.append((u, _bisection(ua, ub, wq, ar, ai, n2, (F, Cv, Ks, delta, c_max), c_ref)))
        return u

    monkeypatch.setattr(single_link, "_refine", spy)
    # the roots kernel run as Python (its py_func), so that it calls the spy
    monkeypatch.setattr(single_link, "_single_link_roots", single_link._single_link_roots.py_func)
    monkeypatch.setattr(single_link, "_scan", single_link._scan.py_func)
    monkeypatch.setattr(single_link, "_sample", single_link._sample.py_func)
    r = harmonic_linearization(num, num.inputs[0], amplitude, f)
    assert len(seen) == len(r.branches) >= 3 * at_least
    for u, b in seen:
        assert u == pytest.approx(b, rel=1e-13)


#: made-up reference receptances: a passive one (Im a <= -w c_ref |a|^2), one that would make energy
NON_PASSIVE = [(1e-5, 5e-6), (-3e-6, 2e-6)]


@pytest.mark.parametrize("name, over", MODELS, ids=MODEL_IDS)
def test_monotone_below_the_stops_holds_where_claimed(name, over):
    # where the certificate says U^2 |1 + z a|^2 cannot decrease, it does not on a dense grid from u_first
    # (no stop engaged, below the cap); it holds at every frequency of a passive model
    num = _num(name, over)
    nl = nonlinear_links(num)
    F, Cv, Ks, delta = nl.single_link_terms
    f = np.geomspace(0.3, 20.0, 60)
    w = 2 * np.pi * f
    c_ref = reference_damping(num)
    g, g0 = nl.G[0], float(nl.G0[0, 0])
    a = reference_solutions(num, g, g0, 0, c_ref, w, g[None, :])[:, 0, 0]
    for q in range(f.size):
        u_first = 1e-6
        assert single_link._monotone_below_stops.py_func(w[q], a[q].real, a[q].imag, F, Cv, c_ref, u_first)
        u = np.geomspace(u_first, min(delta, 1.0), 4000)
        m = np.array([single_link._modulus_sq.py_func(x, w[q], a[q].real, a[q].imag, F, Cv, 0.0, math.inf,
                                                      C_EQ_MAX, c_ref) for x in u])  # fmt: skip
        gu = u * u * m
        assert np.all(np.diff(gu) >= -1e-12 * gu[1:]), f"{f[q]} Hz"


@pytest.mark.parametrize("a_re, a_im", NON_PASSIVE, ids=["energy-making-a", "energy-making-b"])
def test_monotone_below_the_stops_is_refused_where_it_fails(a_re, a_im):
    # a receptance with Im a > 0 (a system that makes energy): U^2 |1 + z a|^2 dips, and the certificate
    # must say so rather than let the scan skip the dip
    F, Cv, c_ref, wq = 38.0, 400.0, 500.0, 2 * np.pi * 1.3
    u = np.geomspace(1e-5, 0.05, 20000)
    m = np.array([single_link._modulus_sq.py_func(x, wq, a_re, a_im, F, Cv, 0.0, math.inf, C_EQ_MAX, c_ref)
                  for x in u])  # fmt: skip
    dips = bool(np.any(np.diff(u * u * m) < 0))
    assert dips
    assert not single_link._monotone_below_stops.py_func(wq, a_re, a_im, F, Cv, c_ref, 1e-5)


#: frequency grids (Hz) in the order a session might use them: the reference expansion is built on the first,
#: checked again and widened by the wider ones, and the plan's folded rows must follow it
GRID_ORDERS = {
    "narrow-then-wide": [(0.5, 5.0, 40), (0.1, 30.0, 60), (0.5, 5.0, 40)],
    "wide-first": [(0.1, 30.0, 60), (0.5, 5.0, 40)],
    "few-frequencies": [(1.0, 2.0, 3), (0.5, 5.0, 40)],
}


@pytest.mark.parametrize("order", list(GRID_ORDERS), ids=list(GRID_ORDERS))
@pytest.mark.parametrize("name, over", MODELS[:3], ids=MODEL_IDS[:3])
def test_the_plans_reference_is_reference_solutions_bit_for_bit(name, over, order):
    # the plan folds its rows into the reference expansion once; after the expansion is widened (a copy with a
    # wider checked range) it folds them again: at every step the same numbers as reference_solutions
    num = _num(name, over)
    nl = nonlinear_links(num)
    outputs = num.coordinates[:1]
    plan = single_link.single_link_plan(num, nl, 0, outputs, nl.single_link_terms)
    assert single_link.single_link_plan(num, nl, 0, outputs, nl.single_link_terms) is plan  # built once
    for lo, hi, n in GRID_ORDERS[order]:
        w = 2 * np.pi * np.geomspace(lo, hi, n)
        got = plan.reference(num, w)
        want = reference_solutions(num, plan.g, plan.g0, 0, plan.c_ref, w, plan.rows)
        assert got.flags.c_contiguous
        assert_array_equal(got, want)


def test_a_plan_for_an_unknown_output_is_refused_and_not_kept():
    num = _num("seat_bounce", {})
    with pytest.raises(KeyError, match="no output 'nope'"):
        harmonic_linearization(num, "z0", 2.0, [1.0, 2.0], ["nope"])
    assert single_link.PLANS.peek(num, (0, "nope")) is None
    assert harmonic_linearization(num, "z0", 2.0, [1.0, 2.0], ["z1"]).status == "converged"


@pytest.mark.parametrize("outputs", [["z1"], ["z1", "zs"], None], ids=["z1", "z1-zs", "coordinates"])
def test_each_set_of_outputs_has_its_own_plan_with_the_same_link_answer(outputs):
    # the outputs select rows only: the link's amplitudes are those of any other choice, bit for bit, and the
    # outputs those of the general path (its full solve at the solved coefficients) to rounding
    num = _num("seat_bounce", {})
    f = np.geomspace(0.3, 20, 120)
    ref = harmonic_linearization(num, "z0", 2.0, f, ["z1"])
    got = harmonic_linearization(num, "z0", 2.0, f, outputs)
    assert_array_equal(got.amplitude_U, ref.amplitude_U)
    names = outputs or num.coordinates
    for q in (5, 60, 110):
        c, k = float(got.c_eq[q, 0]), float(got.k_eq[q, 0])
        at = num.with_link_coefficients({got.links[0]: c}, {got.links[0]: k})
        H = at.frequency_response([f[q]], names)[0, :, num.inputs.index("z0")]
        assert_allclose(np.abs(got.H[q]), np.abs(H), rtol=1e-10, err_msg=f"{f[q]} Hz")


def test_jumps_are_flagged_on_an_unsorted_grid_as_on_the_sorted_one():
    # each frequency's amplitudes do not depend on the others (nor on their order), and neither do the flags
    num = _num("seat_bounce", {})
    f = np.geomspace(0.3, 20, 300)
    order = np.random.default_rng(7).permutation(f.size)
    ref = harmonic_linearization(num, "z0", 2.0, f, ["z1"])
    got = harmonic_linearization(num, "z0", 2.0, f[order], ["z1"])
    assert ref.multivalued.sum() >= 3
    assert_array_equal(got.multivalued, ref.multivalued[order])
    assert_array_equal(got.amplitude_U, ref.amplitude_U[order])
    assert sorted((b.freq_hz, b.U) for b in got.branches) == sorted((b.freq_hz, b.U) for b in ref.branches)


def test_branches_are_made_on_first_use_and_equal_their_tuple():
    num = _num("seat_bounce", {})
    r = harmonic_linearization(num, "z0", 2.0, np.geomspace(0.3, 20, 300), ["z1", "zs"])
    b = r.branches
    assert isinstance(b, Branches) and b._made is None
    n = len(b)
    assert n >= 3 and b._made is None and r.multivalued.sum() * 3 == n and b._made is None  # counted, not made
    made = tuple(b)
    assert all(isinstance(x, Branch) for x in made) and b == made and b == list(made) and b[0] is made[0]
    assert set(made[0].transmissibility) == {"z1", "zs"} and isinstance(made[0].U, float)
    back = pickle.loads(pickle.dumps(b))
    assert back == made and back is not b
    assert Branches(np.empty(0), np.empty(0), np.empty(0, bool), np.empty((0, 1)), ["z1"]) == ()
