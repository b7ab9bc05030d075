"""Shared fixtures: bundled models loaded once per session; the report cache in a folder of the session."""

import importlib
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

# the suite never reads or fills the user's report cache (subprocesses inherit it)
os.environ["SYMRIDE_CACHE_DIR"] = tempfile.mkdtemp(prefix="symride-test-cache-")

import symride

BUNDLED = [
    "seat_bounce",
    "seat_longitudinal",
    "seat_lateral",
    "seat_pitch",
    "seat_roll",
    "seat_onoff",
    "cab5",
    "cab_seat_bounce",
    "cab_seat_bounce_lateral",
    "cab_seat_bounce_roll",
]
CAB_MODELS = ["cab5", "cab_seat_bounce", "cab_seat_bounce_lateral", "cab_seat_bounce_roll"]


#: the xdist group of the tests that read the bundled report (--dist loadgroup: one worker renders it once)
BUNDLED_REPORT_GROUP = "bundled_report"


@pytest.fixture(scope="session")
def bundled_report(tmp_path_factory) -> Path:
    """``symride report --quiet`` verbatim (the README's quick start), in a new folder: every bundled model
    and the comparison index, rendered once per session.  Its pages fill a report cache of its own
    (``cwd/cache``; :func:`bundled_report_cache` makes it a test's cache, so a later report of bundled models
    with the default recipe takes them from there, as a user's re-run does; the tests that clear or corrupt
    the session's cache cannot touch it).  Tests using it carry
    ``pytest.mark.xdist_group(BUNDLED_REPORT_GROUP)`` and ``pytest.mark.slow``."""
    cwd = tmp_path_factory.mktemp("user")
    env = {**os.environ, "SYMRIDE_CACHE_DIR": str(cwd / "cache")}
    proc = subprocess.run(
        [sys.executable, "-m", "symride", "report", "--quiet"],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=900,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr
    return cwd / "reports" / "output"


@pytest.fixture
def bundled_report_cache(bundled_report, monkeypatch) -> Path:
    """The bundled report's own report cache, made this test's (``SYMRIDE_CACHE_DIR``): a user's re-run."""
    cache = bundled_report.parent.parent / "cache"
    monkeypatch.setenv("SYMRIDE_CACHE_DIR", str(cache))
    return cache


@pytest.fixture(scope="session")
def models():
    """Every bundled model, by name."""
    return {name: symride.load(name) for name in BUNDLED}


def sdof_model_text(m: float, k: float, c: float, names: tuple = ("m", "k", "c")) -> str:
    """A linear SDOF model file on a base (mass m on spring k and damper c), with a [ride] section: the
    analytic reference of several tests.  *names*: the parameters' names (of m, k, c)."""
    nm, nk, nc = names
    return f"""
name = "sdof"
[[coordinates]]
name = "z1"
[[inputs]]
name = "z0"
[parameters]
{nm} = {{ quantity = "mass" }}
{nk} = {{ quantity = "stiffness" }}
{nc} = {{ quantity = "damping" }}
[[bodies]]
name = "mass"
mass = "{nm}"
translation = ["z1"]
[[links]]
name = "spring"
deflection = "z1 - z0"
spring = "{nk}"
damper = "{nc}"
[sets.nominal]
values = {{ {nm} = {m!r}, {nk} = {k!r}, {nc} = {c!r} }}
[ride]
operator = {{ vertical = "z1" }}
floor = {{ vertical = "z0" }}
suspension = ["spring"]
"""


#: the repository's script folders: studies/ (the studies that generate docs pages), tools/ (build tools)
SCRIPT_FOLDERS = ("studies", "tools")


def script_module(name: str):
    """Import one of the repository's scripts (in :data:`SCRIPT_FOLDERS`) as a module."""
    root = Path(__file__).resolve().parents[1]
    folder = next(f for f in SCRIPT_FOLDERS if (root / f / f"{name}.py").is_file())
    sys.path.insert(0, str(root / folder))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.pop(0)


def one_dof_model_text(
    sets: dict[str, dict[str, float]], *, name: str = "one_dof", friction: bool = False, ride: bool = True
) -> str:
    """A model file of a 1-DOF seat: mass M on a spring K and a damper C to the floor (and a Coulomb friction
    slide F with *friction*), with the parameter sets *sets* and (with *ride*) its ride outputs."""
    lines = [
        f'name = "{name}"',
        'title = "Seat on a spring and damper, 1 DOF"',
        'description = "A mass on a linear spring and damper."',
        "",
        "[[coordinates]]",
        'name = "z1"',
        'description = "seat bounce"',
        "",
        "[[inputs]]",
        'name = "z0"',
        'description = "floor bounce"',
        "",
        "[parameters]",
        'M = { quantity = "mass", description = "seat mass" }',
        'K = { quantity = "stiffness", description = "spring" }',
        'C = { quantity = "damping", description = "damper" }',
    ]
    if friction:
        lines.append('F = { quantity = "force", description = "friction force" }')
    lines += [
        "",
        "[[bodies]]",
        'name = "seat"',
        'mass = "M"',
        'translation = ["z1"]',
        "",
        "[[links]]",
        'name = "suspension"',
        'deflection = "z1 - z0"',
        'spring = "K"',
        'damper = "C"',
    ]
    if friction:
        lines.append('coulomb = "F"')
    if ride:
        lines += [
            "",
            "[ride]",
            'operator = { vertical = "z1" }',
            'floor = { vertical = "z0" }',
            'suspension = ["suspension"]',
        ]
    for set_name, values in sets.items():
        lines += ["", f"[sets.{set_name}]", "values = { " + ", ".join(f"{k} = {v!r}" for k, v in values.items()) + " }"]
    return "\n".join(lines) + "\n"


#: the 1-DOF seat of the closed-form peak tests: mass (kg) and natural frequency (Hz)
PEAK_SEAT_M, PEAK_SEAT_FN = 100.0, 2.0


def peak_seat(path: Path, zetas: dict[str, float], **kwargs):
    """The 1-DOF seat of :func:`one_dof_model_text` (M = :data:`PEAK_SEAT_M` on a spring tuned to
    :data:`PEAK_SEAT_FN`), one parameter set per entry of *zetas* (set name -> damping ratio), with a friction
    slide of ``F`` newtons when given, written to *path* and loaded."""
    k = PEAK_SEAT_M * (2 * math.pi * PEAK_SEAT_FN) ** 2
    friction = {"F": kwargs.pop("F")} if "F" in kwargs else {}
    sets = {
        name: {"M": PEAK_SEAT_M, "K": k, "C": 2 * z * math.sqrt(k * PEAK_SEAT_M), **friction}
        for name, z in zetas.items()
    }
    path.write_text(one_dof_model_text(sets, friction=bool(friction), **kwargs))
    return symride.load(str(path))


def transmissibility_peak(zeta: float) -> tuple[float, float]:
    """``(r, |T|)`` at the maximum of the 1-DOF absolute transmissibility
    ``sqrt((1 + (2 zeta r)^2) / ((1 - r^2)^2 + (2 zeta r)^2))``: ``r^2 = 2 / (sqrt(1 + 8 zeta^2) + 1)`` (written so
    it does not cancel at small zeta)."""
    r2 = 2 / (math.sqrt(1 + 8 * zeta**2) + 1)
    return math.sqrt(r2), math.sqrt((1 + 4 * zeta**2 * r2) / ((1 - r2) ** 2 + 4 * zeta**2 * r2))


def deflection_peak(zeta: float) -> tuple[float, float]:
    """``(r, |d / z0|)`` at the maximum of the 1-DOF relative-displacement transmissibility
    ``r^2 / sqrt((1 - r^2)^2 + (2 zeta r)^2)``: ``1 / (2 zeta sqrt(1 - zeta^2))`` at ``r = 1 / sqrt(1 - 2 zeta^2)``."""
    return 1 / math.sqrt(1 - 2 * zeta**2), 1 / (2 * zeta * math.sqrt(1 - zeta**2))


def cab_seat_composition_text(name: str) -> str:
    """A model file composing cab5 and the rigid-operator bounce seat, the seat's inputs tied to the cab's
    operator point (the base that the composition tests add their mistakes to)."""
    return (
        f'name = "{name}"\n[[submodels]]\nname = "cab"\nmodel = "cab5"\n[[submodels]]\nname = "seat"\n'
        'model = "bounce_seat_rigid_operator"\n[[connections]]\n'
        'inputs = ["seat.z0", "seat.theta0", "seat.phi0", "seat.x0", "seat.y0"]\n'
        'to = ["cab.operator_z", "cab.theta2", "cab.phi2", "cab.x2", "cab.y2"]\n'
    )


def two_dof_chain(zeta_cab: float, zeta_seat: float):
    """A cab (500 kg on 5e5 N/m) carrying a seat (90 kg on 1.4e4 N/m), resonances near 2 and 5.3 Hz, the seat
    ``x2`` its operator's vertical axis and ``upper`` its suspension: ``(model, (m1, m2, k1, k2, c1, c2))``."""
    b = symride.ModelBuilder("chain2")
    b.coordinate("x1")
    b.coordinate("x2")
    b.input("z0")
    for p, q in (
        ("m1", "mass"),
        ("m2", "mass"),
        ("k1", "stiffness"),
        ("k2", "stiffness"),
        ("c1", "damping"),
        ("c2", "damping"),
    ):
        b.parameter(p, q)
    b.body("cab", mass="m1", translation=["x1"])
    b.body("seat", mass="m2", translation=["x2"])
    b.link("lower", "x1 - z0", spring="k1", damper="c1")
    b.link("upper", "x2 - x1", spring="k2", damper="c2")
    m1, m2, k1, k2 = 500.0, 90.0, 5.0e5, 1.4e4
    c1, c2 = 2 * zeta_cab * math.sqrt(k1 * m1), 2 * zeta_seat * math.sqrt(k2 * m2)
    b.parameter_set("nominal", {"m1": m1, "m2": m2, "k1": k1, "k2": k2, "c1": c1, "c2": c2})
    b.ride_outputs({"vertical": "x2"}, {}, ["upper"])
    return symride.Model(b.build()), (m1, m2, k1, k2, c1, c2)
