"""The compiled-code cache: per-user folder, never the package, corruption rebuilt, read-only tolerated."""

import json
import os
import shutil
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import numba
import numpy as np
import pytest

import symride
from conftest import script_module
from symride import _jit

KERNEL = textwrap.dedent("""
    import warnings, sys
    warnings.simplefilter("always")
    from symride._jit import njit

    @njit(nogil=True)
    def triple(x):
        return 3.0 * x

    print(triple(2.0), triple.stats.cache_hits.get(triple.signatures[0], 0) if triple.signatures else 0)
""")


def _run(script: Path, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture()
def kernel(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    script = src / "kern.py"
    script.write_text(KERNEL)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    return script, env, tmp_path / "cache" / "symride" / "numba"


@pytest.mark.slow
def test_cache_goes_to_user_folder_not_beside_source(kernel):
    script, env, folder = kernel
    first = _run(script, env)
    assert first.returncode == 0, first.stderr
    assert first.stdout.split() == ["6.0", "0"]
    assert list(folder.rglob("*.nbi")), "no index written to the user cache folder"
    assert not list(script.parent.rglob("*.nbi")), "numba wrote beside the source file"
    second = _run(script, env)
    assert second.stdout.split() == ["6.0", "1"], second.stderr  # loaded from the cache


@pytest.mark.slow
def test_numba_cache_dir_is_respected(kernel, tmp_path):
    script, env, folder = kernel
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "mine")
    assert _run(script, env).returncode == 0
    assert list((tmp_path / "mine" / "symride").rglob("*.nbi"))
    assert not folder.exists()


@pytest.mark.slow
@pytest.mark.parametrize(
    ("which", "garbage"),
    [("nbi", b""), ("nbi", b"\x80\x04garbage"), ("nbc", b"not a pickle at all" * 10)],
    ids=["empty-index", "garbage-index", "garbage-data"],
)
def test_corrupted_entry_is_rebuilt(kernel, garbage, which):
    script, env, folder = kernel
    assert _run(script, env).returncode == 0
    files = list(folder.rglob(f"*.{which}"))
    assert files
    for path in files:
        path.write_bytes(garbage)
    again = _run(script, env)
    assert again.returncode == 0, again.stderr
    assert again.stdout.split()[0] == "6.0"
    third = _run(script, env)  # rebuilt: a clean hit, no warning
    assert third.returncode == 0 and third.stdout.split() == ["6.0", "1"], third.stderr
    assert "discarded" not in third.stderr


@pytest.mark.slow
def test_truncated_data_file_is_rebuilt(kernel):
    script, env, folder = kernel
    assert _run(script, env).returncode == 0
    for path in folder.rglob("*.nbc"):
        path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    again = _run(script, env)
    assert again.returncode == 0, again.stderr
    assert "discarded a corrupted compiled-code cache entry" in again.stderr
    assert again.stdout.split()[0] == "6.0"


@pytest.mark.slow
@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders; the unwritable case uses /proc")
def test_read_only_cache_folder_compiles_in_memory(kernel, tmp_path):  # pragma: no cover - non-root only
    script, env, _ = kernel
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(stat.S_IRUSR | stat.S_IXUSR)
    env["XDG_CACHE_HOME"] = str(ro)
    result = _run(script, env)
    assert result.returncode == 0, result.stderr


@pytest.mark.slow
def test_unwritable_cache_folder_compiles_in_memory(kernel):
    script, env, _ = kernel
    env["XDG_CACHE_HOME"] = "/proc/symride-cannot-write-here"  # unwritable even for root
    env["HOME"] = "/proc/symride-no-home"
    result = _run(script, env)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["6.0", "0"]


@pytest.mark.slow
def test_import_with_unwritable_cache_and_source(tmp_path):
    """``import symride`` and a compiled kernel work with nowhere to write."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(XDG_CACHE_HOME="/proc/nowhere", HOME="/proc/nowhere")
    code = (
        "import numpy as np, symride\n"
        "from symride.analysis.kernels import hermitian_sandwich\n"
        "H = np.ones((2, 1, 1), complex); S = np.ones((2, 1, 1), complex)\n"
        "print(hermitian_sandwich(H, S).real.sum())"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300, cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "2.0"


def test_package_kernels_use_the_user_cache():
    from symride.nonlinear import kernels

    path = kernels._rk4_kernel._cache.cache_path
    if path is None:  # pragma: no cover - no writable cache folder on this machine
        pytest.skip("no writable cache folder")
    package = Path(symride.__file__).resolve().parent
    assert package not in Path(path).resolve().parents
    assert Path(path).resolve().is_relative_to(_jit.cache_dir().resolve())


# --- the shipped kernels (symride/_kernelcache, built by tools/kernel_cache.py) ----------------------------


@pytest.mark.parametrize(
    ("change", "reason"),
    [
        (None, None),
        ("missing", "no shipped kernels in"),
        ("garbage", "an unreadable manifest.json"),
        ("numba", "the shipped kernels were built for numba 0.0.1"),
        ("python", "the shipped kernels were built for python 2.7"),
        ("sources", "the shipped kernels were built from other kernel modules"),
    ],
    ids=["current", "missing", "garbage-manifest", "other-numba", "other-python", "other-sources"],
)
def test_why_shipped_kernels_are_not_used(tmp_path, monkeypatch, change, reason):
    """Stale or missing shipped kernels are a reason (they compile into the per-user cache), never an error."""
    monkeypatch.setattr(_jit, "runs_shipped_kernels", lambda: True)
    record = {**_jit.environment(), "sources": _jit.kernel_source_stamp()}
    if change in ("numba", "python", "sources"):
        record[change] = {"numba": "0.0.1", "python": "2.7", "sources": "0" * 64}[change]
    if change != "missing":
        (tmp_path / _jit.SHIPPED_MANIFEST).write_text("[1, 2]" if change == "garbage" else json.dumps(record))
    why = _jit.shipped_kernels_unusable(tmp_path)
    assert why is None if reason is None else reason in why


def test_kernel_sources_are_every_module_with_compiled_code():
    package = Path(symride.__file__).resolve().parent
    compiled = sorted(
        str(p.relative_to(package))
        for p in package.rglob("*.py")
        if "_jit import njit" in p.read_text(encoding="utf-8")
    )
    assert compiled == sorted(_jit.KERNEL_SOURCES)


@pytest.mark.parametrize(
    ("name", "features"),
    [(None, None), ("x86-64-v3", None), ("znver3", "")],
    ids=["this-machine", "level-with-this-machines-features", "other-cpu"],
)
def test_building_the_shipped_kernels_requires_the_shipped_cpu_level(monkeypatch, name, features):
    monkeypatch.setattr(numba.config, "CPU_NAME", name)
    monkeypatch.setattr(numba.config, "CPU_FEATURES", features)
    with pytest.raises(RuntimeError, match=f"are {name!r}, {features!r}, not 'x86-64-v3', ''"):
        _jit._building_cache(_jit.kernel_source_stamp)


def test_shipped_kernels_need_every_feature_of_their_cpu_level(monkeypatch):
    _jit.runs_shipped_kernels.cache_clear()
    monkeypatch.setattr(numba.core.codegen, "get_host_cpu_features", lambda: "+avx,-avx2,+fma,+sse4.2")
    monkeypatch.setattr(_jit.platform, "machine", lambda: "x86_64")
    try:
        assert _jit.runs_shipped_kernels() is False
        assert _jit._shipped_cache(_jit.kernel_source_stamp) is None
        every = ",".join(f"+{f}" for f in sorted(_jit.SHIPPED_FEATURES)) + ",-avx512f"
        monkeypatch.setattr(numba.core.codegen, "get_host_cpu_features", lambda: every)
        _jit.runs_shipped_kernels.cache_clear()
        assert _jit.runs_shipped_kernels() is True
    finally:
        _jit.runs_shipped_kernels.cache_clear()


#: the harmonic simulation command in process, printing its JSON, the package's kernels numba compiled and the
#: generated right-hand sides it compiled (the model's own, never shipped: compiled once into the per-user cache)
_COUNT_COMPILES = textwrap.dedent("""
    import contextlib, io, json, sys
    from numba.core import event
    compiled = []
    class Listener(event.Listener):
        def on_start(self, ev):
            compiled.append(ev.data["dispatcher"].py_func.__module__)
        def on_end(self, ev):
            pass
    event.register("numba:compile", Listener())
    {setup}
    from symride.cli import main
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main(["harmonic", "seat_bounce", "--input", "z0", "--output", "z1", "--freqs", "1.5,3",
                       "--amplitude", "2", "--method", "simulate", "--json"])
    print(json.dumps({{"status": status, "result": json.loads(out.getvalue()),
                      "compiled": sorted(set(m for m in compiled if m.startswith("symride."))),
                      "generated": sorted(set(m for m in compiled if m.startswith("symride_rhs_")))}}))
""")


def _simulate_in_fresh_cache(tmp_path, setup: str = "", **env_extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "SYMRIDE_SHIPPED_KERNELS")}
    env.update(XDG_CACHE_HOME=str(tmp_path / "cache"), **env_extra)
    tmp_path.mkdir(exist_ok=True)
    result = subprocess.run(
        [sys.executable, "-c", _COUNT_COMPILES.format(setup=setup)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    return {**json.loads(result.stdout.splitlines()[-1]), "stderr": result.stderr}


#: what the shipped-kernel tests run: the commands reaching every kernel they load, swap or corrupt
_TEST_WORKLOAD = [
    [
        "harmonic",
        "seat_bounce",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        "1.5,3",
        "--amplitude",
        "2",
        "--method",
        "simulate",
        "--json",
    ],
    *(
        [
            "harmonic",
            "seat_onoff",
            "--input",
            "z0",
            "--output",
            "z1",
            "--freqs",
            "2",
            "--amplitude",
            "2",
            "--method",
            "simulate",
            "--control",
            law,
        ]
        for law in ("passive", "skyhook", "scheme1", "scheme2")
    ),
    ["ride", "seat_bounce", "--excitation", "iso_tractor_class2", "--method", "eqlin"],
]


@pytest.fixture(scope="module")
def shipped_built(tmp_path_factory) -> Path:
    """Shipped kernels built as a wheel build does (tools/kernel_cache.py on this source tree), in a temporary
    folder: the repository has none (they are build products), and the tests must not depend on a wheel."""
    if not _jit.runs_shipped_kernels():
        pytest.skip(f"this CPU lacks features of {_jit.SHIPPED_CPU}: the shipped kernels are not used here")
    target = tmp_path_factory.mktemp("shipped") / "_kernelcache"
    script_module("kernel_cache").build(target, workload=_TEST_WORKLOAD, api=True)
    assert _jit.shipped_kernels_unusable(target) is None
    return target


@pytest.fixture()
def shipped_usable(shipped_built):
    return shipped_built


#: the tests of the shipped kernels run on one xdist worker, so the module's build (a wheel build's kernel
#: compilation, the slowest fixture of the suite) is made once, not once per worker
SHIPPED_GROUP = pytest.mark.xdist_group("shipped-kernels")


def _one(folder: Path, pattern: str) -> Path:
    """The one file of *folder* matching *pattern* (a kernel's file name carries its line number)."""
    found = sorted(folder.glob(pattern))
    assert len(found) == 1, (pattern, found)
    return found[0]


@SHIPPED_GROUP
@pytest.mark.slow
def test_fresh_cache_loads_the_shipped_kernels_and_writes_nothing_into_them(tmp_path, shipped_usable):
    before = {p: p.stat().st_mtime_ns for p in shipped_usable.rglob("*")}
    setup = f"import symride._jit as j, pathlib; j.SHIPPED_DIR = pathlib.Path({str(shipped_usable)!r})"
    shipped = _simulate_in_fresh_cache(tmp_path / "a", setup)
    assert shipped["status"] == 0 and shipped["compiled"] == []
    assert len(shipped["generated"]) == 1  # the bouncing seat's right-hand side (one sine: the harmonic sum)
    compiled = _simulate_in_fresh_cache(tmp_path / "b", setup, SYMRIDE_SHIPPED_KERNELS="0")
    assert "symride.nonlinear.kernels" in compiled["compiled"]
    # the CPU level's code and this CPU's compile of the same kernels give the same response
    np.testing.assert_allclose(
        shipped["result"]["transmissibility"], compiled["result"]["transmissibility"], rtol=1e-12
    )
    assert {p: p.stat().st_mtime_ns for p in shipped_usable.rglob("*")} == before


@SHIPPED_GROUP
@pytest.mark.slow
def test_unreadable_shipped_kernel_is_skipped_and_compiled(tmp_path, shipped_usable):
    copy = tmp_path / "shipped"
    shutil.copytree(shipped_usable, copy)
    for path in copy.rglob("kernels._rk4_kernel-*.nbc"):
        path.write_bytes(b"not a pickle at all" * 10)
    setup = f"import symride._jit as j, pathlib; j.SHIPPED_DIR = pathlib.Path({str(copy)!r})"
    run = _simulate_in_fresh_cache(tmp_path, setup)
    assert run["status"] == 0
    assert "skipped the shipped compiled kernel" in run["stderr"]
    assert run["compiled"] == ["symride.nonlinear.kernels"]  # that kernel alone, the others loaded


# ---------------------------------------------------------------- issue 22: swapped entries, the switch
#: call kernels of the package with the shipped kernels read from a copy; print their results as JSON
_CALL_KERNELS = textwrap.dedent("""
    import json, pathlib, warnings
    import numpy as np
    warnings.simplefilter("always")
    import symride._jit as j
    j.SHIPPED_DIR = pathlib.Path({shipped!r})
    from symride.nonlinear import control
    from symride.analysis import kernels
    H = np.arange(8.0).reshape(2, 2, 2) + 1j
    S = np.ones((2, 2, 2)) + 0j
    print(json.dumps({{"skyhook": control._skyhook(1.0, 1.0, 0.0), "passive": control._passive(1.0, 1.0, 0.0),
                      "scheme1": control._scheme1(1.0, -1.0, 1.0), "scheme2": control._scheme2(1.0, -1.0, 1.0),
                      "sandwich": np.asarray(kernels._sandwich_diag(H, S)).real.tolist()}}))
""")


def _call_kernels(tmp_path, shipped: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "SYMRIDE_SHIPPED_KERNELS")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    result = subprocess.run(
        [sys.executable, "-c", _CALL_KERNELS.format(shipped=str(shipped))],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    return {**json.loads(result.stdout.splitlines()[-1]), "stderr": result.stderr}


def _swap(a: Path, b: Path) -> None:
    tmp = a.with_name(a.name + ".swap")
    a.rename(tmp)
    b.rename(a)
    tmp.rename(b)


#: what the kernels return, compiled from their source
_EXPECTED = {"skyhook": -1.0, "passive": 1.0, "scheme1": 0.0, "scheme2": 1.0}


@SHIPPED_GROUP
@pytest.mark.slow
@pytest.mark.parametrize(
    "how, first, second, refused",
    [
        (
            "swap",
            "nonlinear/control._passive-*.1.nbc",
            "nonlinear/control._skyhook-*.1.nbc",
            "holds the code of symride.nonlinear.control._passive",
        ),
        (
            "swap",
            "nonlinear/control._scheme1-*.1.nbc",
            "nonlinear/control._scheme2-*.1.nbc",
            "holds the code of symride.nonlinear.control._scheme2",
        ),
        (
            "copy",
            "nonlinear/control._passive-*.1.nbc",
            "nonlinear/control._skyhook-*.1.nbc",
            "holds the code of symride.nonlinear.control._passive",
        ),
        (
            "copy",
            "analysis/kernels._sandwich_diag-*.1.nbc",
            "nonlinear/control._skyhook-*.1.nbc",
            "holds the code of symride.analysis.kernels._sandwich_diag",
        ),
        ("swap", "nonlinear/control._passive-*.nbi", "nonlinear/control._skyhook-*.nbi", None),
        ("copy", "nonlinear/control._scheme1-*.nbi", "nonlinear/control._scheme2-*.nbi", None),
    ],
    ids=[
        "same-signature-data",
        "other-result-data",
        "renamed-copy-data",
        "other-module-data",
        "swapped-index",
        "renamed-copy-index",
    ],
)
def test_swapped_shipped_kernels_are_skipped_and_compiled(tmp_path, shipped_usable, how, first, second, refused):
    copy = tmp_path / "shipped"
    shutil.copytree(shipped_usable, copy)
    a, b = _one(copy, first), _one(copy, second)
    if how == "swap":
        _swap(a, b)
    else:
        shutil.copyfile(a, b)
    run = _call_kernels(tmp_path, copy)
    assert {k: run[k] for k in _EXPECTED} == _EXPECTED  # each function's own code, never another's
    H, S = np.arange(8.0).reshape(2, 2, 2) + 1j, np.ones((2, 2, 2)) + 0j  # Re(h S h^H) row by row
    np.testing.assert_allclose(
        run["sandwich"], np.einsum("faj,faj->fa", np.einsum("fai,fij->faj", H, S), H.conj()).real, rtol=1e-14
    )
    assert "TypeError" not in run["stderr"]
    if refused:
        assert "skipped the shipped compiled kernel" in run["stderr"] and refused in run["stderr"]


TWO_KERNELS = textwrap.dedent("""
    import warnings
    warnings.simplefilter("always")
    from symride._jit import njit

    @njit()
    def triple(x):
        return 3.0 * x

    @njit()
    def halve(x):
        return 0.5 * x

    @njit()
    def scale(x, y):
        return x * y

    print(triple(2.0), halve(2.0), scale(2.0, 5.0))
""")


@pytest.mark.slow
@pytest.mark.parametrize(
    "first, second", [("triple", "halve"), ("triple", "scale")], ids=["same-signature", "other-signature"]
)
def test_swapped_user_cache_entries_are_discarded_and_rebuilt(tmp_path, first, second):
    src = tmp_path / "src"
    src.mkdir()
    script = src / "two.py"
    script.write_text(TWO_KERNELS)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    assert _run(script, env).stdout.split() == ["6.0", "1.0", "10.0"]
    data = {p.name.split(".")[1].split("-")[0]: p for p in (tmp_path / "cache").rglob("*.nbc")}
    _swap(data[first], data[second])
    again = _run(script, env)
    assert again.returncode == 0, again.stderr
    assert again.stdout.split() == ["6.0", "1.0", "10.0"]  # each function's own code
    assert "discarded a corrupted compiled-code cache entry" in again.stderr and "holds the code of" in again.stderr
    third = _run(script, env)  # rebuilt: clean hits
    assert third.stdout.split() == ["6.0", "1.0", "10.0"] and "discarded" not in third.stderr


@SHIPPED_GROUP
@pytest.mark.slow
def test_swapped_shipped_kernels_of_other_signatures_do_not_crash_a_command(tmp_path, shipped_usable):
    """Two kernels of different argument lists swapped (31 and 35 arguments): the command runs."""
    copy = tmp_path / "shipped"
    shutil.copytree(shipped_usable, copy)
    _swap(next(copy.rglob("kernels._rk4_kernel-*.1.nbc")), next(copy.rglob("kernels._dopri_kernel-*.1.nbc")))
    setup = f"import symride._jit as j, pathlib; j.SHIPPED_DIR = pathlib.Path({str(copy)!r})"
    run = _simulate_in_fresh_cache(tmp_path, setup)
    assert run["status"] == 0 and len(run["result"]["transmissibility"]) == 2
    assert "skipped the shipped compiled kernel" in run["stderr"] and "TypeError" not in run["stderr"]
    assert run["compiled"] == ["symride.nonlinear.kernels"]


@pytest.mark.parametrize(
    "value, enabled",
    [
        ("0", False),
        ("false", False),
        ("FALSE", False),
        ("no", False),
        ("Off", False),
        (" off ", False),
        ("1", True),
        ("true", True),
        ("YES", True),
        ("on", True),
        ("", True),
        (None, True),
    ],
    ids=["0", "false", "FALSE", "no", "Off", "spaced-off", "1", "true", "YES", "on", "empty", "unset"],
)
def test_shipped_kernels_switch(monkeypatch, recwarn, value, enabled):
    if value is None:
        monkeypatch.delenv("SYMRIDE_SHIPPED_KERNELS", raising=False)
    else:
        monkeypatch.setenv("SYMRIDE_SHIPPED_KERNELS", value)
    _jit.shipped_kernels_enabled.cache_clear()
    try:
        assert _jit.shipped_kernels_enabled() is enabled
        if not enabled:
            assert _jit._shipped_cache(_jit.kernel_source_stamp) is None
    finally:
        _jit.shipped_kernels_enabled.cache_clear()
    assert not [w for w in recwarn if "SYMRIDE_SHIPPED_KERNELS" in str(w.message)]


@pytest.mark.parametrize(
    "value", ["2", "offf", "disable", "nope", "0.0", "of f"], ids=["2", "offf", "disable", "nope", "0.0", "of-f"]
)
def test_shipped_kernels_switch_warns_on_anything_else(monkeypatch, value):
    monkeypatch.setenv("SYMRIDE_SHIPPED_KERNELS", value)
    _jit.shipped_kernels_enabled.cache_clear()
    try:
        with pytest.warns(
            RuntimeWarning,
            match=r"SYMRIDE_SHIPPED_KERNELS=.* is not a switch: 0, false, no, off "
            r"turn the shipped kernels off",
        ):
            assert _jit.shipped_kernels_enabled() is True
    finally:
        _jit.shipped_kernels_enabled.cache_clear()


# ---------------------------------------------------------------- issue 22: clear_jit_cache deletes only its own files
def _plant_jit_cache(tmp_path: Path) -> tuple[Path, Path]:
    """A NUMBA_CACHE_DIR holding symride's entries beside a user's own files and a planted link."""
    root = tmp_path / "numba-cache"
    cache = root / "symride" / "numba"
    sub = cache / _jit._UserCacheLocator.get_suitable_cache_subpath(
        str(Path(_jit.__file__).parent / "analysis" / "kernels.py")
    )
    sub.mkdir(parents=True)
    (sub / "kernels._sandwich-18.py311.nbi").write_bytes(b"index")
    (sub / "kernels._sandwich-18.py311.1.nbc").write_bytes(b"code")
    (sub / "notes.txt").write_text("the user's")
    (cache / "mine").mkdir()
    (cache / "mine" / "keep.nbi").write_bytes(b"not in a numba sub-folder")
    (cache / "results.json").write_text("{}")
    (cache / "rhs").mkdir()
    (cache / "rhs" / ("rhs_" + "ab" * 16 + ".py")).write_text("# a generated right-hand side")
    (cache / "rhs" / "rhs_mine.py").write_text("# the user's, not one symride writes")
    outside = tmp_path / "outside_0123456789012345678901234567890123456789"
    outside.mkdir()
    (outside / "precious.nbi").write_bytes(b"outside the cache")
    (cache / outside.name).symlink_to(outside, target_is_directory=True)
    return cache, outside


def test_clear_jit_cache_deletes_only_numba_files_in_its_sub_folders(tmp_path, monkeypatch):
    cache, outside = _plant_jit_cache(tmp_path)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba-cache"))
    assert _jit.cache_dir() == cache
    _jit.clear_jit_cache()
    left = sorted(str(p.relative_to(cache)) for p in cache.rglob("*"))
    sub = next(p for p in cache.iterdir() if p.name.startswith("analysis_"))
    assert not list(sub.glob("*.nb[ic]"))
    assert (sub / "notes.txt").read_text() == "the user's"
    assert (cache / "mine" / "keep.nbi").exists() and (cache / "results.json").exists()
    assert (outside / "precious.nbi").exists() and (cache / outside.name).is_symlink()
    assert left == sorted(
        [
            sub.name,
            f"{sub.name}/notes.txt",
            "mine",
            "mine/keep.nbi",
            outside.name,
            "results.json",
            "rhs",
            "rhs/rhs_mine.py",
        ]
    )


def test_clear_jit_cache_removes_its_folder_when_only_its_entries_were_there(tmp_path, monkeypatch):
    cache, _ = _plant_jit_cache(tmp_path)
    for extra in [cache / "mine" / "keep.nbi", cache / "results.json"]:
        extra.unlink()
    (cache / "mine").rmdir()
    next(cache.glob("analysis_*/notes.txt")).unlink()
    next(p for p in cache.iterdir() if p.is_symlink()).unlink()
    (cache / "rhs" / "rhs_mine.py").unlink()
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba-cache"))
    _jit.clear_jit_cache()
    assert not cache.exists() and cache.parent.exists()


def test_clear_jit_cache_does_not_follow_a_linked_cache_folder(tmp_path, monkeypatch):
    target = tmp_path / "elsewhere"
    sub = target / ("analysis_" + "0" * 40)
    sub.mkdir(parents=True)
    (sub / "k.nbi").write_bytes(b"x")
    (tmp_path / "nc" / "symride").mkdir(parents=True)
    (tmp_path / "nc" / "symride" / "numba").symlink_to(target, target_is_directory=True)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "nc"))
    _jit.clear_jit_cache()
    assert (sub / "k.nbi").exists()
