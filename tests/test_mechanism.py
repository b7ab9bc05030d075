"""Mechanism model files: points, distance links, gravity and reference read from TOML, nothing executed."""

from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from test_mechanics import NAMES, VALUES, scissor

from symride.equilibrium import solve_equilibrium
from symride.errors import ModelFileError
from symride.modelfile.mechanism import parse_mechanism_text

FILE = Path(__file__).parent / "data" / "scissor_mechanism.toml"
TEXT = FILE.read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def from_file():
    return parse_mechanism_text(TEXT, str(FILE))


@pytest.mark.parametrize("what", ["mass_matrix", "forcing", "static_residual"])
def test_the_file_is_the_python_model(from_file, what):
    """The scissor seat read from the file has the equations of the one built in Python (1e-12 at a state)."""
    ours, python = from_file.mechanical, scissor("angle")
    state = list(python.q) + list(python.qd)
    params = [sp.Symbol(n, real=True) for n in NAMES]
    f = sp.lambdify([state, params], getattr(ours, what), "numpy")
    h = sp.lambdify([state, params], getattr(python, what), "numpy")
    x, p = np.array([0.55, 0.8]), np.array([VALUES[n] for n in NAMES])
    assert np.allclose(f(x, p), h(x, p), rtol=1e-12, atol=1e-12)


def test_the_file_sets_solve_to_an_equilibrium(from_file):
    eq = solve_equilibrium(from_file.mechanical, from_file.sets["nominal"].values, bounds={"th": (0.1, 1.2)})
    assert eq.converged, eq.message


def _replace(old: str, new: str) -> str:
    assert old in TEXT, old
    return TEXT.replace(old, new, 1)


BAD_FILES = [
    (
        "code-in-a-position",
        _replace('"b*cos(th)"', "\"__import__('os').system('touch PWNED')\""),
        r"points\.A_b\.position\[0\]: calling an expression is not allowed",
    ),
    ("unknown-function", _replace('"b*cos(th)"', '"b*cosh(th)"'), "calling 'cosh' is not allowed"),
    (
        "unknown-point",
        _replace('to = "A_b"', 'to = "A_c"'),
        r"links.spring.to: unknown point 'A_c'; did you mean A_b\?",
    ),
    (
        "deflection-and-points",
        _replace('to = "A_b"', 'to = "A_b"\ndeflection = "th"'),
        "a link has either a deflection or from and to",
    ),
    ("unknown-key", _replace('free_length = "Lf"', 'free_lenght = "Lf"'), "free_lenght"),
    (
        "gravity-not-an-array",
        _replace('gravity = ["0", "-g"]', 'gravity = "-g"'),
        "gravity: must be an array of expressions",
    ),
    (
        "gravity-dimension",
        _replace('gravity = ["0", "-g"]', 'gravity = ["0", "-L"]'),
        "gravity should be an acceleration",
    ),
    ("reference-unknown", _replace('th = "th0"', 'tth = "th0"'), "reference.tth: is not a coordinate or input"),
    ("ride-not-yet", TEXT + '\n[ride]\noperator = { z = "th" }\n', "a mechanism file has no ride yet"),
    (
        "dead-point-with-the-set",
        _replace("xp = -0.1, zp = 0.25", "xp = 0.0, zp = 0.0"),
        r"sets\.nominal: link 'spring': dead point at th = 0\.4: its deflection does not change",
    ),
    (
        "position-not-a-length",
        _replace('position = ["xp", "zp"]', 'position = ["th", "zp"]'),
        r"points\.P\.position\[0\]: point coordinate should be a translation",
    ),
]


@pytest.mark.parametrize("text, message", [c[1:] for c in BAD_FILES], ids=[c[0] for c in BAD_FILES])
def test_bad_files_are_refused_with_the_place(text, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ModelFileError, match=message) as info:
        parse_mechanism_text(text, "seat.toml")
    assert all(p.startswith("seat.toml:") for p in info.value.problems)
    assert not (tmp_path / "PWNED").exists()


def test_every_problem_of_a_file_at_its_line():
    text = (
        _replace('to = "A_b"', 'to = "A_c"')
        .replace('"b*cos(th)"', '"b*cosh(th)"')
        .replace('gravity = ["0", "-g"]', 'gravity = ["0", "-L"]')
    )
    with pytest.raises(ModelFileError) as info:
        parse_mechanism_text(text, "seat.toml")
    problems = info.value.problems
    assert len(problems) >= 2
    line_of_point = next(i for i, l in enumerate(text.splitlines(), 1) if "cosh" in l)
    assert any(p.startswith(f"seat.toml:{line_of_point}:") and "cosh" in p for p in problems), problems
