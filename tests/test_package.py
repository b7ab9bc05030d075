"""The package's interface: its lazy API stubs (symride/__init__.pyi and the subpackages') as static tools read
them and as the import resolves them; what ``import symride`` and the listing commands load; a plain install."""

from __future__ import annotations

import ast
import importlib
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import symride

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "symride"
#: the packages whose names come from a stub, and the stub's path
STUBS = {
    "symride": PACKAGE / "__init__.pyi",
    "symride.criteria": PACKAGE / "criteria" / "__init__.pyi",
    "symride.design": PACKAGE / "design" / "__init__.pyi",
}
#: what no listing command and not ``import symride`` may load (real modules, not lazy_loader placeholders)
HEAVY = (
    "sympy",
    "scipy.stats",
    "scipy.signal",
    "scipy.optimize",
    "numba",
    "matplotlib",
    "control",
    "dask",
    "distributed",
    "jinja2",
)


def stub_entries(package: str) -> list[tuple[str, str | None, str]]:
    """``(module, name, alias)`` of each name a stub imports, read from its syntax tree (as a type checker
    reads it); *module* is relative to the package, None for ``from . import submodule``."""
    tree = ast.parse(STUBS[package].read_text(encoding="utf-8"))
    out = []
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            out += [(node.module, a.name, a.asname) for a in node.names]
        elif not (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)):
            out.append(("<not an import>", ast.dump(node)[:60], None))
    return out


def defined_names(path: Path) -> set[str]:
    """The names a module's source binds at its top level (what a static tool finds there)."""
    names = set()
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.Assign):
            names |= {t.id for t in node.targets if isinstance(t, ast.Name)}
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names |= {(a.asname or a.name).split(".")[0] for a in node.names}
    return names


def module_path(package: str, module: str | None, name: str) -> Path:
    """The source file a stub entry points at (a submodule's own file for ``from . import name``)."""
    base = PACKAGE.joinpath(*package.split(".")[1:])
    parts = (module.split(".") if module else []) + ([] if module else [name])
    target = base.joinpath(*parts)
    return target.with_suffix(".py") if target.with_suffix(".py").is_file() else target / "__init__.py"


ENTRIES = [(pkg, mod, name, alias) for pkg in STUBS for mod, name, alias in stub_entries(pkg)]
ENTRY_IDS = [f"{pkg}:{name}" for pkg, _, name, _ in ENTRIES]


@pytest.mark.parametrize(("package", "module", "name", "alias"), ENTRIES, ids=ENTRY_IDS)
def test_each_stub_entry_is_an_explicit_reexport_of_a_name_its_module_defines(package, module, name, alias):
    """Static tools see the name: ``from .mod import name as name`` (the form type checkers take as a
    re-export), and *mod*'s source binds *name* (or is the submodule *name*), read without importing it."""
    assert module != "<not an import>", f"{STUBS[package].name} of {package}: only imports belong in it ({name})"
    assert alias == name, f"{package}: write 'from .{module or ''} import {name} as {name}' (explicit re-export)"
    path = module_path(package, module, name)
    assert path.is_file(), f"{package}: {module or name} has no source file {path}"
    if module is not None:
        assert name in defined_names(path) or (path.parent / name).with_suffix(".py").is_file(), (
            f"{package}: {path.relative_to(ROOT)} defines no {name}"
        )


@pytest.mark.parametrize("package", list(STUBS), ids=list(STUBS))
def test_a_stub_names_each_name_once_and_is_the_packages_all(package):
    names = [name for _, name, _ in stub_entries(package)]
    assert len(names) == len(set(names)), sorted(n for n in names if names.count(n) > 1)
    pkg = importlib.import_module(package)
    assert sorted(pkg.__all__) == sorted(names) and sorted(dir(pkg)) == sorted(names)


@pytest.mark.parametrize(("package", "module", "name", "alias"), ENTRIES, ids=ENTRY_IDS)
def test_each_name_resolves_to_the_object_its_module_defines(package, module, name, alias):
    got = getattr(importlib.import_module(package), name)
    want = importlib.import_module(f"{package}.{module or name}")
    assert got is (getattr(want, name) if module else want)


def test_an_unknown_name_is_an_attribute_error_naming_it():
    with pytest.raises(AttributeError, match="nosuch"):
        symride.nosuch  # noqa: B018


def test_every_public_name_is_in_the_stub():
    """The stub is the one list: a name exported only by hand (bound in __init__.py) would bypass it."""
    bound = defined_names(PACKAGE / "__init__.py") - {"lazy_loader", "__getattr__", "__dir__", "__all__"}
    assert bound <= {"__version__"}, bound
    assert set(symride.__all__) == {name for _, name, _ in stub_entries("symride")}


def run_fresh(code: str, *args: str, timeout: float = 180) -> str:
    proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


#: prints the HEAVY modules really imported (a lazy_loader placeholder is not an import)
LOADED = (
    "import sys\n"
    f"real = [m for m in {HEAVY!r} if m in sys.modules and type(sys.modules[m]).__name__ != '_LazyModule']\n"
    "print('LOADED:' + ','.join(real))\n"
)


def loaded(out: str) -> list[str]:
    line = next(l for l in out.splitlines() if l.startswith("LOADED:"))
    return [m for m in line[len("LOADED:") :].split(",") if m]


def test_import_symride_loads_nothing_heavy():
    assert loaded(run_fresh("import symride\nsymride.__all__\n" + LOADED)) == []


@pytest.mark.parametrize(
    "command",
    [
        ["--version"],
        ["--help"],
        ["models"],
        ["models", "--json"],
        ["models", "--help"],
        ["problems", "--help"],
        ["sweep", "--help"],
        ["optimize", "--help"],
        ["identify", "--help"],
        ["report", "--help"],
        ["ride", "--help"],
        ["harmonic", "--help"],
        ["limits", "--hours", "4"],
    ],
    ids=[
        "version",
        "help",
        "models",
        "models-json",
        "models-help",
        "problems-help",
        "sweep-help",
        "optimize-help",
        "identify-help",
        "report-help",
        "ride-help",
        "harmonic-help",
        "limits",
    ],
)
def test_listing_and_help_commands_load_nothing_heavy(command):
    code = (
        "import contextlib, io\nfrom symride.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    try:\n        main({command!r})\n    except SystemExit:\n        pass\n" + LOADED
    )
    assert loaded(run_fresh(code)) == []


def test_listing_the_problems_leaves_the_optimiser_out():
    """``symride problems`` reads the problems' files (no model derived: no SymPy, no numba), and loads
    neither the optimiser's scipy.stats (0.2-2 s) nor an executor's dask; the design package imports its
    modules on first use."""
    code = (
        "import contextlib, io\nfrom symride.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n    main(['problems', '--json'])\n" + LOADED
    )
    got = loaded(run_fresh(code))
    assert not {"sympy", "numba", "scipy.stats", "dask", "distributed", "matplotlib", "jinja2"} & set(got), got


@pytest.mark.parametrize("order", ["module-first", "function-first", "from-import"], ids=lambda o: o)
def test_a_design_function_named_like_its_module_stays_the_function(order):
    """``symride.design.sweep`` and ``.optimize`` are the functions, whichever is imported first."""
    first = {
        "module-first": "import symride.design.sweep, symride.design.optimize\n",
        "function-first": "import symride.design\nsymride.design.sweep, symride.design.optimize\n"
        "import symride.design.sweep, symride.design.optimize\n",
        "from-import": "from symride.design.sweep import MAX_VALUES\nfrom symride.design.optimize import "
        "MAX_DEPENDENCY_DEPTH\n",
    }[order]
    code = first + (
        "import inspect, symride.design as d\nfrom symride.design import sweep, optimize\n"
        "print(inspect.isfunction(d.sweep), inspect.isfunction(d.optimize), sweep is d.sweep,"
        " optimize is d.optimize, inspect.ismodule(__import__('sys').modules['symride.design.sweep']))"
    )
    assert run_fresh(code).split() == ["True"] * 5


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The package built as a wheel and installed plainly (not editable) into a folder of its own."""
    where = tmp_path_factory.mktemp("plain")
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
            str(where / "dist"),
            str(ROOT),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    wheel = next((where / "dist").glob("symride-*.whl"))
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "--no-index",
            "-q",
            "--target",
            str(where / "site"),
            str(wheel),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return wheel, where / "site"


def test_a_plain_install_resolves_the_api_from_its_stubs(installed):
    """Run from the installed copy (outside the source tree): the stubs it reads at import are its own (the
    wheel's list of them: tests/test_registry.py)."""
    wheel, site = installed
    # a wheel with compiled kernels is not pure: its files are under symride-VERSION.data/purelib/
    names = {re.sub(r"^[^/]+\.data/purelib/", "", n) for n in zipfile.ZipFile(wheel).namelist()}
    assert {str(stub.relative_to(ROOT)) for stub in STUBS.values()} <= names
    code = (
        "import sys\nsys.path.insert(0, sys.argv[1])\nimport symride\n"
        "assert symride.__file__.startswith(sys.argv[1]), symride.__file__\n"
        "for n in symride.__all__:\n    getattr(symride, n)\n"
        "num = symride.load('seat_onoff').numeric('optimal')\n"
        "print(len(symride.__all__), symride.iso2631_1985.__name__, symride.design.sweep.__name__,"
        " round(num.modes()[0].frequency_hz, 6))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code, str(site)], capture_output=True, text=True, timeout=300, cwd=str(site.parent)
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    count, iso, sweep, f1 = proc.stdout.split()
    assert (int(count), iso, sweep) == (len(symride.__all__), "symride.criteria.iso2631_1985", "sweep")
    assert float(f1) == pytest.approx((7167.0 / 89.5) ** 0.5 / (2 * 3.141592653589793), abs=1e-6)
