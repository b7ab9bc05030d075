"""Owned caches (symride._derived): one owner per cache, hits, bounds, weak keys, threads, fork, pickles; the
models' caches (compiled functions, modal expansions, nonlinear links) against a 1-DOF model's closed forms."""

import gc
import json
import math
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
import weakref

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from conftest import one_dof_model_text
from symride import codegen, numeric
from symride._derived import DerivedCache
from symride.nonlinear import eqlin
from symride.nonlinear.single_link import reference_damping

M, K, C, F = 80.0, 8000.0, 400.0, 50.0
FREQS = np.geomspace(0.1, 10.0, 60)  # >= 8 frequencies: the modal expansion answers


class Owner:
    """Something to derive values from (hashed by identity, weakly referable)."""


def closed_form(f, m, k, c):
    """z1 / z0 of a mass m on a spring k and damper c to the moving base."""
    w = 2 * np.pi * np.asarray(f)
    return (k + 1j * w * c) / (k - m * w**2 + 1j * w * c)


def load_seat(folder):
    """A fresh 1-DOF seat (mass, spring, damper and a Coulomb slide), loaded from its own file (not the one
    the registry kept from an earlier test)."""
    path = folder / "seat.toml"
    path.write_text(
        one_dof_model_text({"nominal": {"M": M, "K": K, "C": C, "F": F}}, name="cached_seat", friction=True)
    )
    symride.clear_cache()
    return symride.load(str(path))


@pytest.fixture
def seat(tmp_path):
    return load_seat(tmp_path)


# ---------------------------------------------------------------- the cache itself
@pytest.mark.parametrize("key", [None, 3, ("reference", 1), "links"], ids=["none", "int", "tuple", "str"])
def test_a_hit_returns_the_stored_object_and_builds_once(key):
    cache, owner, calls = DerivedCache("test values"), Owner(), []
    first = cache.get(owner, lambda: calls.append(1) or object(), key=key)
    again = cache.get(owner, lambda: calls.append(1) or object(), key=key)
    assert again is first and calls == [1] and (cache.builds, cache.hits) == (1, 1)
    assert cache.peek(owner, key) is first and cache.peek(Owner(), key) is None


def test_keys_of_one_owner_and_owners_are_separate():
    cache, a, b = DerivedCache("test values"), Owner(), Owner()
    values = {(o, k): cache.get(o, object, key=k) for o in (a, b) for k in (0, 1)}
    assert len({id(v) for v in values.values()}) == 4 and cache.builds == 4 and len(cache) == 2


def test_an_entry_goes_with_its_owner():
    cache, owner = DerivedCache("test values"), Owner()
    value = cache.get(owner, Owner)
    ref = weakref.ref(value)
    del owner, value
    gc.collect()
    assert len(cache) == 0 and ref() is None


@pytest.mark.parametrize(
    ("maxsize", "owners"), [(1, 2), (3, 10), (4, 4)], ids=["one-of-two", "three-of-ten", "exactly-full"]
)
def test_the_cache_holds_at_most_maxsize_owners_oldest_out(maxsize, owners):
    cache = DerivedCache("test values", maxsize=maxsize)
    alive = [Owner() for _ in range(owners)]
    for o in alive:
        cache.get(o, object)
    assert len(cache) == min(maxsize, owners)
    assert all(cache.peek(o) is None for o in alive[: owners - maxsize])
    assert all(cache.peek(o) is not None for o in alive[owners - maxsize :])


def test_an_owner_holds_at_most_max_keys_entries_oldest_out():
    cache, owner = DerivedCache("test values", max_keys=2), Owner()
    for key in range(5):
        cache.get(owner, lambda key=key: key, key=key)
    assert [cache.peek(owner, k, "gone") for k in range(5)] == ["gone", "gone", "gone", 3, 4]


def test_replace_puts_a_new_value_in():
    cache, owner = DerivedCache("test values"), Owner()
    cache.get(owner, lambda: "narrow")
    cache.replace(owner, "wide")
    assert cache.get(owner, lambda: "rebuilt") == "wide" and cache.builds == 1


@pytest.mark.parametrize(
    ("maxsize", "max_keys"), [(0, 1), (1, 0), (-5, 10)], ids=["maxsize-0", "max-keys-0", "negative"]
)
def test_bounds_below_one_are_refused_naming_the_cache(maxsize, max_keys):
    with pytest.raises(ValueError, match="cache of my values: maxsize and max_keys must be >= 1"):
        DerivedCache("my values", maxsize=maxsize, max_keys=max_keys)


def test_threads_building_one_entry_at_once_all_get_the_first_stored():
    cache, owner, barrier = DerivedCache("test values"), Owner(), threading.Barrier(4)
    got = []

    def build():
        barrier.wait(timeout=10)  # every thread is inside build(): none found an entry
        return object()

    threads = [threading.Thread(target=lambda: got.append(cache.get(owner, build))) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=20)
    assert len(got) == 4 and all(g is got[0] for g in got) and cache.builds == 4
    assert cache.get(owner, object) is got[0]


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_a_forked_child_is_not_stuck_on_a_lock_another_thread_held():
    cache, owner = DerivedCache("test values"), Owner()
    cache.get(owner, lambda: 1.0)
    held, release = threading.Event(), threading.Event()

    def hold():
        with cache._lock:
            held.set()
            release.wait(timeout=30)

    holder = threading.Thread(target=hold)
    holder.start()
    held.wait(timeout=10)
    try:
        pid = os.fork()
        if pid == 0:  # the child: its copy of the lock was held
            signal.alarm(10)
            os._exit(0 if cache.get(owner, lambda: 2.0) == 1.0 else 3)
        deadline = time.monotonic() + 30
        while (done := os.waitpid(pid, os.WNOHANG))[0] == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        if done[0] == 0:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        assert done[0] == pid and os.waitstatus_to_exitcode(done[1]) == 0
    finally:
        release.set()
        holder.join()


# ---------------------------------------------------------------- the models' caches
def test_a_model_is_compiled_once_and_nothing_is_written_into_it(seat, monkeypatch):
    made = []

    class Counting(codegen.CompiledModel):
        def __init__(self, symbolic):
            made.append(symbolic)
            super().__init__(symbolic)

    monkeypatch.setattr(codegen, "CompiledModel", Counting)
    before = set(vars(seat.symbolic))
    nums = [seat.numeric("nominal"), seat.numeric("nominal", K=9000.0), seat.numeric("nominal")]
    assert made == [seat.symbolic] and codegen.compile_model(seat.symbolic) is codegen.compile_model(seat.symbolic)
    assert not any(isinstance(v, codegen.CompiledModel) for v in vars(seat.symbolic).values())
    assert set(vars(seat.symbolic)) - before <= {
        "M",
        "C",
        "K",
        "Cf",
        "Kf",
        "G",
        "G0",
        "linear_equations",
        "_coefficients",
        "_rates",
        "_kinematic_symbols",
        "_linear_cache",
    }
    assert float(nums[1].K[0, 0]) == 9000.0 and float(nums[2].K[0, 0]) == K


def test_nonlinear_links_are_built_once_per_numeric_model(seat):
    num = seat.numeric("nominal")
    before = eqlin.LINKS.builds
    first = eqlin.nonlinear_links(num)
    assert eqlin.nonlinear_links(num) is first and eqlin.LINKS.builds == before + 1
    assert list(first.lock_force) == [F]  # the friction force that holds the link


def test_compiled_and_derived_values_go_with_their_models(tmp_path):
    seat = load_seat(tmp_path)
    num = seat.numeric("nominal")
    num.frequency_response(FREQS)
    eqlin.nonlinear_links(num)
    refs = [weakref.ref(seat.symbolic), weakref.ref(num)]
    symride.clear_cache()  # the registry's load cache held the model
    del seat, num
    gc.collect()
    assert [r() for r in refs] == [None, None]  # no cached value kept its model alive


@pytest.mark.parametrize(
    ("dc", "dk"),
    [(0.0, 0.0), (250.0, 0.0), (0.0, 3000.0), (600.0, -2000.0), (0.0, 8e5)],
    ids=["nothing-added", "damping", "stiffness", "both", "hundred-times-stiffer"],
)
def test_with_link_coefficients_gives_a_model_with_its_own_results(seat, dc, dk):
    num = seat.numeric("nominal")
    assert_allclose(num.frequency_response(FREQS)[:, 0, 0], closed_form(FREQS, M, K, C), rtol=1e-10)
    c_ref = reference_damping(num)
    links = eqlin.nonlinear_links(num)
    lin = num.with_link_coefficients({"suspension": dc}, {"suspension": dk})
    assert_allclose(lin.frequency_response(FREQS)[:, 0, 0], closed_form(FREQS, M, K + dk, C + dc), rtol=1e-10)
    wide = np.geomspace(0.01, 100.0, 80)  # past the checked range: the expansion is widened
    assert_allclose(lin.frequency_response(wide)[:, 0, 0], closed_form(wide, M, K + dk, C + dc), rtol=1e-10)
    assert numeric.MODAL_BASES.peek(lin) is not numeric.MODAL_BASES.peek(num)
    assert reference_damping(lin) == pytest.approx(0.2 * math.sqrt((K + dk) * M) + 1e-9, rel=1e-14)
    assert c_ref == pytest.approx(0.2 * math.sqrt(K * M) + 1e-9, rel=1e-14)
    assert list(links.names) == ["suspension"] and eqlin.nonlinear_links(lin).names == []
    assert_allclose(num.frequency_response(FREQS)[:, 0, 0], closed_form(FREQS, M, K, C), rtol=1e-10)


def test_pickles_carry_no_cache_and_give_the_same_numbers(seat):
    num = seat.numeric("nominal")
    bare = len(pickle.dumps(num))
    H = num.frequency_response(FREQS)
    num.modes()
    eqlin.nonlinear_links(num)
    reference_damping(num)
    for obj in (num, num.symbolic, seat):
        data = pickle.dumps(obj)
        for name in (b"CompiledModel", b"ModalBasis", b"NonlinearLinks", b"_lambdifygenerated", b"_linear_cache"):
            assert name not in data, (type(obj).__name__, name)
    assert len(pickle.dumps(num)) == bare  # analyses grew nothing that ships
    copy = pickle.loads(pickle.dumps(num))
    assert numeric.MODAL_BASES.peek(copy) is None
    assert np.array_equal(copy.frequency_response(FREQS), H)
    model = pickle.loads(pickle.dumps(seat))
    assert np.array_equal(
        model.numeric("nominal", C=2 * C).frequency_response(FREQS)[:, 0, 0],
        seat.numeric("nominal", C=2 * C).frequency_response(FREQS)[:, 0, 0],
    )


def test_a_pickled_model_runs_in_another_process(seat):
    """What a worker process gets: the pickled model, which it compiles once into its own caches."""
    code = (
        "import json, pickle, sys\nimport numpy as np\nfrom symride import codegen\n"
        "model = pickle.loads(sys.stdin.buffer.read())\n"
        f"H = [model.numeric('nominal', K=k).frequency_response(np.array({FREQS.tolist()!r}))[:, 0, 0]"
        " for k in (8000.0, 12000.0)]\n"
        "print(json.dumps({'builds': codegen.COMPILED.builds, 're': [h.real.tolist() for h in H],"
        " 'im': [h.imag.tolist() for h in H]}))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], input=pickle.dumps(seat), capture_output=True, timeout=120)
    assert proc.returncode == 0, proc.stderr.decode()[-2000:]
    out = json.loads(proc.stdout)
    assert out["builds"] == 1
    for k, re, im in zip((8000.0, 12000.0), out["re"], out["im"]):
        assert np.array_equal(
            np.array(re) + 1j * np.array(im), seat.numeric("nominal", K=k).frequency_response(FREQS)[:, 0, 0]
        )
        assert_allclose(np.array(re) + 1j * np.array(im), closed_form(FREQS, M, k, C), rtol=1e-10)
