"""Loading: bundled names, caching, explicit Python model files, packaged data."""

import os
import re
import subprocess
import sys
import textwrap
import tomllib
import zipfile
from pathlib import Path

import pytest

import symride
from conftest import BUNDLED
from symride.errors import ModelError, ModelNotFoundError

ROOT = Path(__file__).resolve().parents[1]


def test_bundled_names():
    assert symride.bundled_models() == sorted(BUNDLED)


def test_reading_variants_load_by_name_and_stay_out_of_the_bundled_list():
    readings = symride.reading_models()
    assert readings == ["seat_pitch_eq213", "seat_pitch_eq215", "seat_roll_eq217", "seat_roll_support_damper"]
    assert not set(readings) & set(symride.bundled_models())
    for name in readings:
        model = symride.load(name)
        assert model.name == name and model.spec.ride["operator"]


def test_unknown_model_lists_bundled_models_and_readings():
    with pytest.raises(ModelNotFoundError, match="reading variants: seat_pitch_eq213"):
        symride.load("seat_rol_eq217")


def test_second_load_is_cached():
    assert symride.load("cab_seat_bounce_lateral") is symride.load("cab_seat_bounce_lateral")


def test_load_refuses_python_files(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("raise SystemExit('ran')\n")
    with pytest.raises(ModelNotFoundError, match="load_python"):
        symride.load(path)


def test_load_python_runs_the_users_builder(tmp_path):
    path = tmp_path / "my_seat.py"
    path.write_text(
        textwrap.dedent("""
        import symride

        def build():
            b = symride.ModelBuilder("my_seat")
            b.coordinate("z1"); b.input("z0")
            b.parameter("M", "mass"); b.parameter("K", "stiffness"); b.parameter("C", "damping")
            b.body("seat", mass="M", translation=["z1"])
            b.link("suspension", "z1 - z0", spring="K", damper="C")
            b.parameter_set("nominal", {"M": 90.0, "K": 8000.0, "C": 600.0})
            return b
    """)
    )
    model = symride.load_python(path)
    assert model.name == "my_seat" and float(model.numeric().K[0, 0]) == 8000.0


def test_load_python_needs_build(tmp_path):
    path = tmp_path / "empty.py"
    path.write_text("x = 1\n")
    with pytest.raises(ModelError, match=r"must define build\(\)"):
        symride.load_python(path)


@pytest.mark.slow
def test_wheel_carries_the_bundled_models(tmp_path):
    """A plain (non-editable) install gets the model files as package data; a wheel built without compiled
    kernels (SYMRIDE_BUILD_KERNELS=0; .ci/run checks a plain install that has them) is pure Python."""
    env = dict(os.environ, SYMRIDE_BUILD_KERNELS="0")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(ROOT),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    wheel = next(tmp_path.glob("symride-*.whl"))
    assert wheel.name.endswith("-py3-none-any.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert not [n for n in names if "_kernelcache" in n]
    for model in BUNDLED:
        assert f"symride/bundled/{model}.toml" in names
    for model in symride.reading_models():
        assert f"symride/bundled/readings/{model}.toml" in names
    for data in ("thesis_table_5_3.toml", "thesis_statements.toml", "thesis_fit.psd"):
        assert f"symride/excitation/data/{data}" in names
    assert "symride/report/templates/model.html" in names
    # the lazy API stubs, read at import (lazy_loader.attach_stub), and the PEP 561 marker (tests/test_package.py
    # runs a plain install of such a wheel)
    for stub in (
        "symride/__init__.pyi",
        "symride/criteria/__init__.pyi",
        "symride/design/__init__.pyi",
        "symride/py.typed",
    ):
        assert stub in names, stub


def _requirement_names(specs: list[str]) -> dict[str, str]:
    return {re.split(r"[<>=!~\[ ;]", s, maxsplit=1)[0].lower().replace("_", "-"): s for s in specs}


def test_every_subpackage_is_packaged():
    """Every folder of the package with an __init__.py is in [tool.setuptools] packages (a new one left out
    installs as nothing: the plain install fails to import it)."""
    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    listed = set(data["tool"]["setuptools"]["packages"])
    found = {
        "symride." + p.parent.relative_to(ROOT / "symride").as_posix().replace("/", ".")
        for p in (ROOT / "symride").rglob("__init__.py")
        if p.parent != ROOT / "symride"
    }
    assert found <= listed, sorted(found - listed)


def test_the_build_has_the_dependencies_the_kernel_build_runs():
    """setup.py compiles the shipped kernels by running the package: [build-system] requires every runtime
    dependency, with the same bounds."""
    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    build = _requirement_names(data["build-system"]["requires"])
    runtime = _requirement_names(data["project"]["dependencies"])
    assert {name: build.get(name) for name in runtime} == runtime


#: what a build or a run makes: compiled kernels, byte code, wheels, build folders, egg-info, reports written
_BUILD_PRODUCT = re.compile(
    r"\.(nbi|nbc|pyc|whl)$|(^|/)(build|dist|__pycache__|[^/]*\.egg-info)/|"
    r"^symride/_kernelcache/|^reports/output/|^docs/_build/|^docs/api/reference\.rst$"
)


@pytest.mark.parametrize(
    ("path", "product"),
    [
        ("symride/_kernelcache/manifest.json", True),
        ("symride/nonlinear/kernels._rk4.py311.nbi", True),
        ("build/lib/symride/__init__.py", True),
        ("symride.egg-info/PKG-INFO", True),
        ("reports/output/index.html", True),
        ("docs/api/reference.rst", True),
        ("reports/default.toml", False),
        ("tools/kernel_cache.py", False),
        ("docs/api/conf.py", False),
        ("studies/results/thesis_fit.json", False),
    ],
    ids=[
        "kernel-manifest",
        "kernel-index",
        "build",
        "egg-info",
        "report-output",
        "generated-rst",
        "recipe",
        "tool",
        "sphinx-conf",
        "study-result",
    ],
)
def test_build_products_are_recognised(path, product):
    assert bool(_BUILD_PRODUCT.search(path)) is product


def test_no_build_product_is_tracked():
    """Build products stay out of git (the kernels are built with the wheel; .gitignore ignores the rest)."""
    proc = subprocess.run(["git", "-C", str(ROOT), "ls-files"], capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip("not a git checkout")
    assert [f for f in proc.stdout.splitlines() if _BUILD_PRODUCT.search(f)] == []
