"""A restricted parser for expressions in model and data files.

Model files are data: reading one must never run code.  This parser reads
the text with :func:`ast.parse` (which only parses) and builds the SymPy
expression itself from a short list of allowed nodes:

* numbers, and names of known symbols (plus the constant ``pi``),
  including the namespaced names of a composed model's sub-models
  (``cab.z2``: read as the one name ``"cab.z2"``, never as attribute access);
* ``+ - * / **`` and unary ``+ -``; parentheses;
* with ``functions=True`` (the kinematics of a mechanism), calls of the
  smooth functions of :data:`KINEMATIC_FUNCTIONS` by their plain name
  (``sin(theta)``, ``sqrt(L**2 - z**2)``, ``atan2(z, x)``), with their exact
  number of positional arguments.

Anything else (other calls, attributes, subscripts, comparisons, lambdas,
comprehensions, strings...) is refused with :class:`UnsafeExpressionError`
before any evaluation happens.  :func:`sympy.sympify` and :func:`eval` are
never used on file text.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

import ast
import math
import re
import unicodedata
from collections.abc import Mapping

import sympy as sp

from .._io import clip, excerpt
from .._names import did_you_mean
from ..errors import ModelFileError, UnsafeExpressionError

__all__ = [
    "parse_expression",
    "KINEMATIC_FUNCTIONS",
    "MAX_EXPRESSION_LENGTH",
    "MAX_NODES",
    "MAX_DEPTH",
    "MAX_LITERAL",
    "MAX_EXPONENT",
]

#: Longer texts are refused outright (no expression in a model is this long).
MAX_EXPRESSION_LENGTH = 2000
#: most syntax-tree nodes and deepest nesting an expression may have
MAX_NODES = 600
MAX_DEPTH = 60
#: largest number literal; exponents of ** must be literals within +-MAX_EXPONENT
MAX_LITERAL = 1e15
MAX_EXPONENT = 8

_BINOPS = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}
_UNARY = {ast.USub: lambda a: -a, ast.UAdd: lambda a: a}
_CONSTANTS = {"pi": sp.pi}
#: name -> (SymPy function, number of arguments): the calls ``functions=True`` allows, smooth where defined
KINEMATIC_FUNCTIONS = {
    "sin": (sp.sin, 1),
    "cos": (sp.cos, 1),
    "tan": (sp.tan, 1),
    "asin": (sp.asin, 1),
    "acos": (sp.acos, 1),
    "atan": (sp.atan, 1),
    "atan2": (sp.atan2, 2),
    "sqrt": (sp.sqrt, 1),
}
_NAME_PART = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_DESCRIBE = {
    ast.Call: "a function call",
    ast.Attribute: "attribute access",
    ast.Subscript: "subscripting",
    ast.Lambda: "a lambda",
    ast.Compare: "a comparison",
    ast.BoolOp: "a boolean operation",
    ast.IfExp: "a conditional expression",
    ast.NamedExpr: "an assignment expression",
    ast.ListComp: "a comprehension",
    ast.GeneratorExp: "a generator",
    ast.Await: "await",
}


def _describe(node: ast.AST) -> str:
    return _DESCRIBE.get(type(node), f"the construct {type(node).__name__}")


def parse_expression(
    text: str, symbols: Mapping[str, sp.Symbol], *, where: str = "expression", functions: bool = False
) -> sp.Expr:
    """Parse *text* into a SymPy expression over *symbols*, executing nothing.

    Parameters
    ----------
    text : str
        For example ``"z2 + a1*theta2 - (z0 + a1*theta0)"``.
    symbols : mapping of str to sympy.Symbol
        The names the expression may use.
    where : str
        Prefix for error messages (file, line and key).
    functions : bool
        Allow calls of :data:`KINEMATIC_FUNCTIONS` (kinematic expressions of a
        mechanism); any other call is refused all the same.

    Raises
    ------
    UnsafeExpressionError
        The text uses a construct other than arithmetic on names and numbers.
    ModelFileError
        The text is not an expression, or names an unknown symbol (the
        message lists the valid names).

    Examples
    --------
    >>> a, x = sp.symbols("a x")
    >>> parse_expression("2*a*x - x/2", {"a": a, "x": x})
    2*a*x - x/2
    >>> parse_expression("__import__('os')", {})
    Traceback (most recent call last):
    ...
    symride.errors.UnsafeExpressionError: expression: a function call is not allowed in "__import__('os')" ...
    >>> th, L = sp.symbols("th L")
    >>> parse_expression("L*sin(th) + sqrt(L**2)", {"th": th, "L": L}, functions=True)
    L*sin(th) + sqrt(L**2)
    """
    if not isinstance(text, str):
        if isinstance(text, (int, float)) and not isinstance(text, bool):
            return _number(text, where, repr(text))
        raise ModelFileError(
            f"{where}: expected an expression string or a number, got {type(text).__name__} {clip(repr(text), 60)}"
        )
    if len(text) > MAX_EXPRESSION_LENGTH:
        raise ModelFileError(f"{where}: expression longer than {MAX_EXPRESSION_LENGTH} characters ({excerpt(text)})")
    if not text.strip():
        raise ModelFileError(f"{where}: empty expression")
    if not text.isascii():
        # Python's parser folds lookalike letters (fullwidth, mathematical bold) into ASCII names
        bad = next(ch for ch in text if not ch.isascii())
        raise ModelFileError(
            f"{where}: non-ASCII character {bad!r} (U+{ord(bad):04X} "
            f"{unicodedata.name(bad, 'unnamed')}) in {excerpt(text)}: names and operators "
            "must be ASCII"
        )
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ModelFileError(f"{where}: not a valid expression {excerpt(text)}: {exc.msg}") from None
    except (RecursionError, MemoryError):
        raise ModelFileError(f"{where}: expression nested too deeply: {excerpt(text)}") from None
    _check_size(tree, where, text)

    def build(node: ast.AST) -> sp.Expr:
        if isinstance(node, ast.Expression):
            return build(node.body)
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise UnsafeExpressionError(
                    f"{where}: only numbers are allowed as constants, got {clip(repr(node.value), 60)} "
                    f"in {excerpt(text)}"
                )
            return _number(node.value, where, text)
        dotted = _dotted_name(node)
        if (
            dotted is not None
            and "." in dotted
            and dotted not in symbols
            and (not all(_NAME_PART.fullmatch(p) for p in dotted.split(".")) or not any("." in k for k in symbols))
        ):
            dotted = None  # not a namespaced name of a composed model: attribute access, refused below
        if dotted is not None:
            if dotted in symbols:
                return symbols[dotted]
            if dotted in _CONSTANTS:
                return _CONSTANTS[dotted]
            hint = did_you_mean(dotted, [*symbols, *_CONSTANTS])
            raise ModelFileError(
                f"{where}: unknown name {excerpt(dotted, 40)} in {excerpt(text)}{hint} "
                f"(valid: {', '.join(sorted(symbols))})"
            )
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            exponent = _literal(node.right)
            if exponent is None or abs(exponent) > MAX_EXPONENT:
                raise ModelFileError(
                    f"{where}: the exponent of ** must be a number within +-{MAX_EXPONENT}, in {excerpt(text)}"
                )
            base = build(node.left)
            if base.is_number and abs(exponent) > 1 and abs(float(base)) > MAX_LITERAL:
                raise ModelFileError(f"{where}: number too large in {excerpt(text)}")
            return base ** build(node.right)
        if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
            return _BINOPS[type(node.op)](build(node.left), build(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            return _UNARY[type(node.op)](build(node.operand))
        if functions and isinstance(node, ast.Call):
            return call(node)
        if isinstance(node, (ast.BinOp, ast.UnaryOp)):
            raise UnsafeExpressionError(
                f"{where}: operator {type(node.op).__name__} is not allowed in {excerpt(text)} (only + - * / ** are)"
            )
        raise UnsafeExpressionError(
            f"{where}: {_describe(node)} is not allowed in {excerpt(text)} (only numbers, names and + - * / ** are)"
        )

    def call(node: ast.Call) -> sp.Expr:
        name = node.func.id if isinstance(node.func, ast.Name) else None
        if name not in KINEMATIC_FUNCTIONS:
            called = excerpt(name, 40) if name else "an expression"
            raise UnsafeExpressionError(
                f"{where}: calling {called} is not allowed in {excerpt(text)}"
                f"{did_you_mean(name, KINEMATIC_FUNCTIONS) if name else ''} "
                f"(the functions allowed: {', '.join(KINEMATIC_FUNCTIONS)})"
            )
        fn, arity = KINEMATIC_FUNCTIONS[name]
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args) or len(node.args) != arity:
            raise ModelFileError(
                f"{where}: {name} takes {arity} positional argument{'s' if arity > 1 else ''}, in {excerpt(text)}"
            )
        return fn(*[build(a) for a in node.args])

    expr = build(tree)
    if functions and expr.has(sp.I):
        raise ModelFileError(f"{where}: {excerpt(text)} is not real (a square root or inverse sine out of its domain)")
    if expr.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
        raise ModelFileError(f"{where}: {excerpt(text)} is infinite or undefined (a division by zero)")
    if expr.is_number and expr.is_finite and abs(float(expr)) > MAX_LITERAL**2:
        raise ModelFileError(f"{where}: number too large in {excerpt(text)}")
    return expr


def _dotted_name(node: ast.AST) -> str | None:
    """``"cab.z2"`` for the nodes of ``cab.z2`` (a name, or attributes of names only); None otherwise."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name):
        return None
    parts.append(node.id)
    return ".".join(reversed(parts))


def _number(value, where: str, text: str) -> sp.Expr:
    if isinstance(value, float) and not math.isfinite(value):
        raise ModelFileError(f"{where}: number out of range in {excerpt(text)}")
    if abs(value) > MAX_LITERAL:
        raise ModelFileError(
            f"{where}: number {excerpt(str(value), 30)} larger than {MAX_LITERAL:g} in {excerpt(text)}"
        )
    return sp.Integer(value) if isinstance(value, int) else sp.Float(value)


def _literal(node: ast.AST) -> float | None:
    """The value of a number literal, optionally signed or parenthesised; None otherwise."""
    sign = 1
    while isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        sign = -sign if isinstance(node.op, ast.USub) else sign
        node = node.operand
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return sign * node.value if math.isfinite(node.value) and abs(node.value) <= MAX_LITERAL else None
    return None


def _check_size(tree: ast.AST, where: str, text: str) -> None:
    """Refuse trees with more than MAX_NODES nodes or deeper than MAX_DEPTH (walked without recursion)."""
    count = 0
    stack = [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        count += 1
        if depth > MAX_DEPTH:
            raise ModelFileError(f"{where}: expression nested deeper than {MAX_DEPTH} levels: {excerpt(text)}")
        if count > MAX_NODES:
            raise ModelFileError(f"{where}: expression with more than {MAX_NODES} parts: {excerpt(text)}")
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))
