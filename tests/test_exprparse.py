"""The restricted expression parser: arithmetic on known names, nothing executed."""

import pytest
import sympy as sp

from symride.errors import ModelFileError, UnsafeExpressionError
from symride.modelfile.exprparse import parse_expression

a, b, x = sp.symbols("a b x", real=True)
NAMES = {"a": a, "b": b, "x": x}


@pytest.mark.parametrize(
    "text, expected",
    [
        ("a*x", a * x),
        ("x - (a + b)/2", x - (a + b) / 2),
        ("-a**2 + +b", -(a**2) + b),
        ("2.5e3*x", sp.Float(2500) * x),
        ("pi*a", sp.pi * a),
        ("((x))", x),
    ],
    ids=["product", "parentheses", "unary-power", "float", "pi", "nested-parens"],
)
def test_parses_arithmetic(text, expected):
    assert parse_expression(text, NAMES) == expected


@pytest.mark.parametrize(
    "text, what",
    [
        ("__import__('os').system('touch PWNED')", "function call"),
        ("x.real", "attribute access"),
        ("x[0]", "subscripting"),
        ("(lambda: 1)()", "function call"),
        ("a if b else x", "conditional"),
        ("a < b", "comparison"),
        ("'text'", "only numbers"),
        ("a % b", "operator Mod"),
        ("[x for x in ()]", "comprehension"),
        ("True", "only numbers"),
    ],
    ids=[
        "import-call",
        "attribute",
        "subscript",
        "lambda",
        "ifexp",
        "compare",
        "string",
        "mod",
        "comprehension",
        "bool",
    ],
)
def test_refuses_code(text, what, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(UnsafeExpressionError, match=what):
        parse_expression(text, NAMES)
    assert not (tmp_path / "PWNED").exists()


def test_import_statement_is_a_syntax_error_not_run():
    with pytest.raises(ModelFileError, match="not a valid expression"):
        parse_expression("import os", NAMES)


def test_unknown_name_lists_valid_names():
    with pytest.raises(ModelFileError, match=r"unknown name 'zz'.*valid: a, b, x"):
        parse_expression("zz + x", NAMES, where="links.seat.deflection")


@pytest.mark.parametrize("text", ["", "   ", "x +", "a" * 3000], ids=["empty", "blank", "dangling", "too-long"])
def test_malformed(text):
    with pytest.raises(ModelFileError):
        parse_expression(text, NAMES)


def test_number_values_pass_through():
    assert parse_expression(3, NAMES) == 3 and parse_expression(0.5, NAMES) == sp.Float(0.5)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("10**10**10", "exponent of \\*\\* must be a number"),
        ("a**a", "exponent of \\*\\* must be a number"),
        ("a**100", "within \\+-8"),
        ("+".join(["a"] * 1000), "longer than|nested deeper|more than"),
        ("-" * 1500 + "a", "nested deeper"),
        ("9" * 30, "larger than 1e\\+15"),
        ("1e400", "out of range"),
        ("a/0", "division by zero"),
        ("0/0", "division by zero"),
        ("\uff41", "non-ASCII character .* FULLWIDTH LATIN SMALL LETTER A"),
        ("\U0001d41a*x", "MATHEMATICAL BOLD SMALL A"),
        ("ab", "did you mean"),
    ],
    ids=[
        "tower",
        "symbolic-exponent",
        "big-exponent",
        "flat-chain",
        "unary-chain",
        "huge-int",
        "huge-float",
        "div-zero",
        "zero-over-zero",
        "fullwidth",
        "math-bold",
        "did-you-mean",
    ],
)
def test_bounded_and_explained(text, message):
    with pytest.raises(ModelFileError, match=message):
        parse_expression(text, NAMES)


def test_error_messages_quote_a_short_excerpt():
    with pytest.raises(ModelFileError) as info:
        parse_expression("a+" * 900 + "zz", NAMES)
    assert len(str(info.value)) < 300


KINEMATIC = [
    ("sin", "a*sin(x)", a * sp.sin(x)),
    ("sqrt-of-squares", "sqrt((a - x)**2 + b**2)", sp.sqrt((a - x) ** 2 + b**2)),
    ("asin-ratio", "asin(x/a)", sp.asin(x / a)),
    ("atan2", "atan2(b, a - x)", sp.atan2(b, a - x)),
    ("nested", "cos(asin(x/a))", sp.cos(sp.asin(x / a))),
]


@pytest.mark.parametrize("text, expected", [c[1:] for c in KINEMATIC], ids=[c[0] for c in KINEMATIC])
def test_kinematic_functions_when_allowed(text, expected):
    assert parse_expression(text, NAMES, functions=True) == expected


def test_kinematic_functions_are_refused_by_default():
    with pytest.raises(UnsafeExpressionError, match="a function call is not allowed"):
        parse_expression("sin(x)", NAMES)


HOSTILE_CALLS = [
    ("import", "__import__('os').system('touch PWNED')", UnsafeExpressionError, "calling an expression is not allowed"),
    ("eval", "eval('1')", UnsafeExpressionError, r"calling 'eval' is not allowed .*\(the functions allowed: sin, cos"),
    ("close-name", "sinh(x)", UnsafeExpressionError, "did you mean sin"),
    ("attribute-call", "sp.sin(x)", UnsafeExpressionError, "calling an expression is not allowed"),
    ("a-symbol-called", "a(x)", UnsafeExpressionError, "calling 'a' is not allowed"),
    ("keyword", "sin(x=a)", ModelFileError, "sin takes 1 positional argument"),
    ("arity", "atan2(a)", ModelFileError, "atan2 takes 2 positional arguments"),
    ("starred", "sin(*a)", ModelFileError, "sin takes 1 positional argument"),
    ("string-argument", "sin('x')", UnsafeExpressionError, "only numbers are allowed"),
    ("not-real", "sqrt(-1)*a", ModelFileError, "is not real"),
]


@pytest.mark.parametrize("text, error, message", [c[1:] for c in HOSTILE_CALLS], ids=[c[0] for c in HOSTILE_CALLS])
def test_kinematic_functions_refuse_everything_else(text, error, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(error, match=message):
        parse_expression(text, NAMES, functions=True)
    assert not (tmp_path / "PWNED").exists()
