"""Equations of motion as LaTeX and MathML.

Symbols print under their display names (``phif`` as :math:`\\phi_f`, a
rate as a dotted symbol).  Two forms: the matrix form
``M q'' + C q' + K q = Cf q0' + Kf q0 + Q_nl`` with every matrix written
out, and one scalar equation per coordinate.  MathML uses SymPy's
presentation printer, extended to draw dots over rate symbols.

Identifiers
-----------
A name (or a display name's base, subscript or superscript) prints as one
identifier: a Greek letter's name as the letter (``theta2`` as
:math:`\\theta_2`, ``phiphi`` as two), one letter in italics, and a name
of several letters (``cs``, ``zb``, ``Kst``) upright as one word, LaTeX
``\\mathrm{cs}`` and MathML ``<mi>cs</mi>``, so the product of ``cs`` and
``zb`` never reads as ``cszb``: factors are separated by a thin space
(``\\,``) in LaTeX and by an invisible times (U+2062) in MathML.  A rate's
dot sits over the whole name (``\\dot{\\mathrm{zb}}``), and MathML's
minus is the minus sign U+2212, not a hyphen.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

import importlib
import re
import xml.dom.minidom
from functools import cache
from html.entities import html5

import sympy as sp
from sympy.printing.conventions import split_super_sub
from sympy.printing.latex import LatexPrinter
from sympy.printing.mathml import MathMLPresentationPrinter, greek_unicode

from .system import SymbolicModel

__all__ = [
    "display_map",
    "latex",
    "latex_matrix_form",
    "latex_equations",
    "latex_document",
    "mathml",
    "mathml_equations",
    "mathml_matrix_form",
    "mathml_derived",
    "mathml_width",
    "broken_equation",
    "MAX_EQUATION_EM",
]

_DOTS = {0: "", 1: "dot", 2: "ddot"}
_ENTITY = re.compile(r"&([A-Za-z][A-Za-z0-9]*);")
_RAW_RELATION = re.compile(r"<mo>(<=|>=|<|>)</mo>")
#: SymPy's LaTeX tables of Greek letters, other named symbols and modifiers (``dot``, ``hat``...)
_SYMPY_LATEX = importlib.import_module("sympy.printing.latex")
#: between factors in LaTeX: a thin space, so two upright names never run together
_LATEX_TIMES = r" \, "
#: the minus sign, U+2212 (a hyphen in <mo> is not one)
_MINUS = "<mo>&#8722;</mo>"
_HYPHEN_MO = re.compile(r"<mo>-</mo>")
_NEGATIVE_MN = re.compile(r"<mn>-")
#: Greek names whose letter is drawn as a Latin one (capital Mu is M, omicron is o): printed as the name
#: itself, so an unsprung mass ``Mu`` never reads as ``M``
_LOOKALIKE = frozenset(
    name
    for name in {*greek_unicode, *(g.capitalize() for g in _SYMPY_LATEX.greek_letters_set), "omicron"}
    if re.fullmatch(r"\\mathrm\{[A-Za-z]\}|[A-Za-z]", _SYMPY_LATEX.translate(name))
)
_GREEK = sorted({*_SYMPY_LATEX.greek_letters_set, *greek_unicode} - _LOOKALIKE, key=len, reverse=True)


@cache
def _greek_run(text: str) -> tuple[str, ...] | None:
    """*text* as a run of Greek letter names (``phiphi`` -> ``("phi", "phi")``), or None."""
    if not text:
        return ()
    for name in _GREEK:
        if text.startswith(name) or (
            text[0].isupper() and name.capitalize() not in _LOOKALIKE and text.startswith(name.capitalize())
        ):
            rest = _greek_run(text[len(name) :])
            if rest is not None:
                return (text[: len(name)],) + rest
    return None


def _latex_text(text: str) -> str:
    """One identifier (a base, subscript or superscript of a name) in LaTeX (see the module notes)."""
    if not text or text.isdigit():
        return text
    lower = text.lower()
    if text in _LOOKALIKE:
        return rf"\mathrm{{{text}}}"
    if (
        text in _SYMPY_LATEX.tex_greek_dictionary
        or lower in _SYMPY_LATEX.greek_letters_set
        or text in _SYMPY_LATEX.other_symbols
    ):
        return _SYMPY_LATEX.translate(text)
    for key in sorted(_SYMPY_LATEX.modifier_dict, key=len, reverse=True):  # zbdot: the rate of zb
        if lower.endswith(key) and len(text) > len(key):
            return _SYMPY_LATEX.modifier_dict[key](_latex_text(text[: -len(key)]))
    run = _greek_run(text)
    if run:
        return "".join(_SYMPY_LATEX.translate(letter) for letter in run)
    return text if len(text) == 1 else rf"\mathrm{{{text}}}"


class _Latex(LatexPrinter):
    """SymPy's LaTeX printer with names printed as whole identifiers and factors a thin space apart."""

    def __init__(self, settings=None):
        super().__init__({"mul_symbol": _LATEX_TIMES, **(settings or {})})

    def _print_Symbol(self, expr: sp.Symbol, style="plain") -> str:
        if expr in self._settings["symbol_names"] or "{" in expr.name:
            return super()._print_Symbol(expr, style)
        base, supers, subs = split_super_sub(expr.name)
        tex = _latex_text(base)
        if style == "bold":
            tex = rf"\mathbf{{{tex}}}"
        if supers:
            tex += "^{%s}" % " ".join(_latex_text(x) for x in supers)
        if subs:
            tex += "_{%s}" % " ".join(_latex_text(x) for x in subs)
        return tex


def latex(expr: sp.Basic) -> str:
    """LaTeX of *expr* with names as whole identifiers (module notes).

    Examples
    --------
    >>> cs, zb = sp.symbols("cs zb")
    >>> print(latex(cs * zb), latex(sp.Symbol("zbdot")), latex(sp.Symbol("theta_2")), latex(sp.sign(zb)))
    \\mathrm{cs} \\, \\mathrm{zb} \\dot{\\mathrm{zb}} \\theta_{2} \\operatorname{sign}{\\left(\\mathrm{zb} \\right)}
    """
    return _Latex().doprint(expr)


def _display_symbol(display: str, dots: int) -> sp.Symbol:
    """A symbol whose name SymPy's printers split into base, dots and subscripts."""
    base, sups, subs = split_super_sub(display)
    name = base + _DOTS[dots]
    if subs:
        name += "_" + "_".join(subs)
    if sups:
        name += "^" + "^".join(sups)
    return sp.Symbol(name, real=True)


def display_map(model: SymbolicModel) -> dict[sp.Symbol, sp.Symbol]:
    """Map each model symbol (and rate) to the symbol it prints as."""
    mapping: dict[sp.Symbol, sp.Symbol] = {}
    for c in model.coordinates + model.inputs:
        disp = c.display or c.name
        mapping[c.symbol] = _display_symbol(disp, 0)
        mapping[c.rate] = _display_symbol(disp, 1)
        mapping[c.accel] = _display_symbol(disp, 2)
    for p in model.parameters:
        if p.display:
            mapping[p.symbol] = sp.Symbol(p.display, real=True)
    return mapping


class _DotMathML(MathMLPresentationPrinter):
    """Presentation MathML that draws ``xdot`` / ``xddot`` bases with accents, a run of Greek names as the
    letters, and piecewise laws as cases."""

    def _identifier(self, text: str):
        """One identifier: ``<mi>cs</mi>``, ``<mi>&#966;</mi>``, or a row of letters for ``phiphi``."""
        run = None if text in greek_unicode else _greek_run(text)
        if run and len(run) > 1:
            mrow = self.dom.createElement("mrow")
            for letter in run:
                mrow.appendChild(self._identifier(letter))
            return mrow
        mi = self.dom.createElement("mi")
        mi.appendChild(self.dom.createTextNode(text if text in _LOOKALIKE else greek_unicode.get(text, text)))
        return mi

    def _print_Piecewise(self, expr):
        """``{ value if condition; ... otherwise }`` as a brace and a two-column table."""
        mrow = self.dom.createElement("mrow")
        brace = self.dom.createElement("mo")
        brace.setAttribute("stretchy", "true")
        brace.appendChild(self.dom.createTextNode("{"))
        mrow.appendChild(brace)
        table = self.dom.createElement("mtable")
        table.setAttribute("columnalign", "left left")
        for value, cond in expr.args:
            tr = self.dom.createElement("mtr")
            td = self.dom.createElement("mtd")
            td.appendChild(self._print(value))
            tr.appendChild(td)
            td = self.dom.createElement("mtd")
            text = self.dom.createElement("mtext")
            text.appendChild(self.dom.createTextNode("otherwise" if cond == sp.true else "if\u00a0"))
            td.appendChild(text)
            if cond != sp.true:
                td.appendChild(self._print(cond))
            tr.appendChild(td)
            table.appendChild(tr)
        mrow.appendChild(table)
        return mrow

    def _print_Symbol(self, sym, style="plain"):
        base, sups, subs = split_super_sub(sym.name)
        accent = None
        for suffix, mark in (("ddot", "\u00a8"), ("dot", "\u02d9")):
            if base.endswith(suffix) and len(base) > len(suffix):
                base, accent = base[: -len(suffix)], mark
                break
        node = self._identifier(base)
        if accent is not None:
            mover = self.dom.createElement("mover")
            mover.setAttribute("accent", "true")
            mover.appendChild(node)
            mo = self.dom.createElement("mo")
            mo.appendChild(self.dom.createTextNode(accent))
            mover.appendChild(mo)
            node = mover

        def row(items):
            if len(items) == 1 and accent is None:  # SymPy's layout; a dotted symbol's scripts in a row
                return self._identifier(items[0])
            mrow = self.dom.createElement("mrow")
            for i, item in enumerate(items):
                if i:
                    sep = self.dom.createElement("mo")
                    sep.appendChild(self.dom.createTextNode(" "))
                    mrow.appendChild(sep)
                mrow.appendChild(self._identifier(item))
            return mrow

        if subs and sups:
            script = self.dom.createElement("msubsup")
            parts = (node, row(subs), row(sups))
        elif subs:
            script = self.dom.createElement("msub")
            parts = (node, row(subs))
        elif sups:
            script = self.dom.createElement("msup")
            parts = (node, row(sups))
        else:
            script, parts = node, ()
        for part in parts:
            script.appendChild(part)
        if style == "bold":
            script.setAttribute("mathvariant", "bold")
        return script


def mathml(expr: sp.Basic, display: bool = False) -> str:
    """Presentation MathML of *expr*, wrapped in a ``<math>`` element.

    Examples
    --------
    >>> mathml(sp.Symbol("zdot_1"))
    '<math><msub><mover accent="true"><mi>z</mi><mo>&#729;</mo></mover><mrow><mi>1</mi></mrow></msub></math>'
    """
    body = _mathml_body(expr)
    attr = ' display="block"' if display else ""
    return f"<math{attr}>{body}</math>"


def _mathml_body(expr: sp.Basic) -> str:
    """Presentation MathML of *expr* without the ``<math>`` wrapper, XML-safe."""
    body = _DotMathML({"mat_delim": "[", "mul_symbol": None}).doprint(expr)
    # numeric character references: valid in HTML and in plain XML alike
    body = _ENTITY.sub(
        lambda m: f"&#{ord(html5[m.group(1) + ';'][0])};" if m.group(1) + ";" in html5 else m.group(0), body
    )
    # the minus sign, not a hyphen: <mo>-</mo>, and <mn>-1.5</mn> as <mo>&#8722;</mo><mn>1.5</mn>
    body = _NEGATIVE_MN.sub(_MINUS + "<mn>", _HYPHEN_MO.sub(_MINUS, body))
    # SymPy's printer leaves relational operators unescaped (<mo><</mo>)
    return _RAW_RELATION.sub(lambda m: "<mo>" + m.group(1).replace("<", "&lt;").replace(">", "&gt;") + "</mo>", body)


def _vector(symbols, mapping) -> sp.Matrix:
    return sp.Matrix([mapping.get(s, s) for s in symbols])


def _scalar_terms(model: SymbolicModel, mapping):
    """Per coordinate: left terms [(coef, symbol)], nonlinear summands, right terms.

    Left: M q'' + C q' + K q in that order; right: Cf q0' + Kf q0.  Zero
    coefficients are dropped; coefficients are factored for reading.
    """
    rows = []
    for i in range(model.dof):
        lhs = []
        for mat, syms in ((model.M, model.qdd), (model.C, model.qd), (model.K, model.q)):
            lhs += [
                (sp.factor_terms(mat[i, j]).xreplace(mapping), mapping[s]) for j, s in enumerate(syms) if mat[i, j] != 0
            ]
        rhs = []
        for mat, syms in ((model.Cf, model.q0d), (model.Kf, model.q0)):
            rhs += [
                (sp.factor_terms(mat[i, j]).xreplace(mapping), mapping[s]) for j, s in enumerate(syms) if mat[i, j] != 0
            ]
        nl = list(
            sp.Add.make_args(
                sp.expand(
                    (-model.nonlinear_forces[i]).xreplace(mapping),
                    mul=False,
                    power_exp=False,
                    log=False,
                    multinomial=False,
                )
            )
        )
        nl = [t for t in nl if t != 0]
        rows.append((lhs, nl, rhs))
    return rows


def _signed(coef: sp.Expr) -> tuple[bool, sp.Expr]:
    return (True, -coef) if coef.could_extract_minus_sign() else (False, coef)


def _latex_side(terms, nonlinear=()) -> str:
    parts = []
    items = [(c, s) for c, s in terms] + [(t, None) for t in nonlinear]
    for k, (coef, sym) in enumerate(items):
        neg, c = _signed(coef)
        if sym is None:
            body = latex(c)
        elif c == 1:
            body = latex(sym)
        else:
            ctex = latex(c)
            body = (rf"\left({ctex}\right)" if isinstance(c, sp.Add) else ctex) + _LATEX_TIMES + latex(sym)
        parts.append(("- " if neg else ("+ " if k else "")) + body)
    return " ".join(parts) if parts else "0"


def _mathml_side(terms, nonlinear=()) -> str:
    times = "<mo>&#8290;</mo>"
    parts = []
    items = [(c, s) for c, s in terms] + [(t, None) for t in nonlinear]
    for k, (coef, sym) in enumerate(items):
        neg, c = _signed(coef)
        if sym is None:
            body = _mathml_body(c)
        elif c == 1:
            body = _mathml_body(sym)
        else:
            cxml = _mathml_body(c)
            if isinstance(c, sp.Add):
                cxml = f"<mrow><mo>(</mo>{cxml}<mo>)</mo></mrow>"
            body = f"<mrow>{cxml}{times}{_mathml_body(sym)}</mrow>"
        if neg:
            parts.append(_MINUS)
        elif k:
            parts.append("<mo>+</mo>")
        parts.append(body)
    return "<mrow>" + "".join(parts) + "</mrow>" if parts else "<mn>0</mn>"


def latex_equations(model: SymbolicModel) -> list[str]:
    """One LaTeX equation per coordinate: inertia, damping, stiffness and nonlinear
    terms on the left, the input terms on the right."""
    mapping = display_map(model)
    return [f"{_latex_side(lhs, nl)} = {_latex_side(rhs)}" for lhs, nl, rhs in _scalar_terms(model, mapping)]


def _matrix_terms(model: SymbolicModel, mapping):
    names = [("M", model.M, model.qdd), ("C", model.C, model.qd), ("K", model.K, model.q)]
    forced = [("C_f", model.Cf, model.q0d), ("K_f", model.Kf, model.q0)]
    return names, forced


def latex_matrix_form(model: SymbolicModel) -> str:
    """``M q'' + C q' + K q = Cf q0' + Kf q0 (+ Q_nl)`` with every matrix written out."""
    mapping = display_map(model)
    lhs_terms, rhs_terms = _matrix_terms(model, mapping)
    lhs = " + ".join(latex(mat.xreplace(mapping)) + latex(_vector(v, mapping)) for _, mat, v in lhs_terms)
    rhs_parts = [
        latex(mat.xreplace(mapping)) + latex(_vector(v, mapping))
        for _, mat, v in rhs_terms
        if mat.shape[1] and any(e != 0 for e in mat)
    ]
    if any(e != 0 for e in model.nonlinear_forces):
        rhs_parts.append(latex(model.nonlinear_forces.xreplace(mapping)))
    return lhs + " = " + (" + ".join(rhs_parts) if rhs_parts else "0")


def latex_document(model: SymbolicModel) -> str:
    """A LaTeX fragment: the matrix form and the scalar equations (``align*``)."""
    lines = [
        f"% symride: equations of motion of {model.name} ({model.title})",
        "\\begin{equation*}",
        latex_matrix_form(model),
        "\\end{equation*}",
        "\\begin{align*}",
    ]
    eqs = latex_equations(model)
    lines.append(" \\\\\n".join(e.replace(" = ", " &= ", 1) for e in eqs))
    lines.append("\\end{align*}")
    if model.derived_parameters:
        mapping = display_map(model)
        lines.append("\\begin{align*}")
        lines.append(
            " \\\\\n".join(
                f"{latex(p.symbol.xreplace(mapping))} &= {latex(p.expr.xreplace(mapping))}"
                for p in model.derived_parameters
            )
        )
        lines.append("\\end{align*}")
    return "\n".join(lines) + "\n"


def mathml_equations(model: SymbolicModel) -> list[str]:
    """One MathML block per coordinate's equation of motion (broken into rows when long:
    :func:`broken_equation`)."""
    mapping = display_map(model)
    return [
        f'<math display="block">{broken_equation(_mathml_side(lhs, nl), _mathml_side(rhs))}</math>'
        for lhs, nl, rhs in _scalar_terms(model, mapping)
    ]


def mathml_matrix_form(model: SymbolicModel) -> dict[str, str]:
    """MathML of each matrix (``M``, ``C``, ``K``, ``Cf``, ``Kf``) under its name."""
    mapping = display_map(model)
    return {name: mathml(getattr(model, name).xreplace(mapping), display=True) for name in ("M", "C", "K", "Cf", "Kf")}


def mathml_derived(model: SymbolicModel) -> list[str]:
    """MathML of each derived parameter's definition."""
    mapping = display_map(model)
    return [
        mathml(sp.Eq(p.symbol.xreplace(mapping), p.expr.xreplace(mapping), evaluate=False), display=True)
        for p in model.derived_parameters
    ]


# ------------------------------------------------------------------ long equations
# Browsers do not break MathML lines (Chromium implements MathML Core, which has no linebreaking), so a long
# equation of motion is broken here: at its top-level + and - signs, into rows of an aligned table, each row
# at most MAX_EQUATION_EM wide by the estimate of mathml_width.

#: a display equation estimated wider than this (em of the math font) is broken into rows; the printed
#: A4 page's content box holds about 48 em of the report's math, a 1280 px desktop page about 66 em
MAX_EQUATION_EM = 40.0
#: estimated advance of an operator's text and its spacing, em (binary and relational operators get
#: MathML's medium and thick spaces on both sides)
_OPERATOR_EM = {
    "+": 1.22,
    "-": 1.22,
    "\u2212": 1.22,
    "=": 1.33,
    "<": 1.33,
    ">": 1.33,
    "\u2264": 1.33,
    "\u2265": 1.33,
    "(": 0.39,
    ")": 0.39,
    "[": 0.28,
    "]": 0.28,
    "{": 0.5,
    "}": 0.5,
    "\u2062": 0.0,
    "\u2061": 0.0,
    ",": 0.45,
    " ": 0.25,
}
#: padding of a table column (MathML Core's mtd: 0.4 em each side, and rounding), em
_COLUMN_PAD = 1.0
#: width of a script relative to its base (MathML's scriptsizemultiplier 0.71, and the script's spacing)
_SCRIPT = 0.8


def _text(node) -> str:
    return "".join(c.data for c in node.childNodes if c.nodeType == c.TEXT_NODE)


def _em(node) -> float:
    """Estimated width of a presentation-MathML element, in em of its font."""
    if node.nodeType == node.TEXT_NODE:
        return 0.0
    tag = node.tagName
    kids = [c for c in node.childNodes if c.nodeType == c.ELEMENT_NODE]
    if tag in ("mi", "mn", "mtext"):
        text = _text(node)
        return 0.6 * len(text) + (0.1 if tag == "mi" and len(text) == 1 else 0.0)
    if tag == "mo":
        text = _text(node)
        return sum(_OPERATOR_EM.get(ch, 0.78) for ch in text)
    if tag == "mspace":
        return (
            float(node.getAttribute("width").removesuffix("em") or 0)
            if node.getAttribute("width").endswith("em")
            else 0.0
        )
    if tag == "mfrac":
        return max((_em(k) for k in kids), default=0.0) + 0.24
    if tag in ("msub", "msup") and len(kids) == 2:
        return _em(kids[0]) + _SCRIPT * _em(kids[1]) + 0.05
    if tag == "msubsup" and len(kids) == 3:
        return _em(kids[0]) + _SCRIPT * max(_em(kids[1]), _em(kids[2])) + 0.05
    if tag in ("mover", "munder", "munderover") and kids:
        return max([_em(kids[0])] + [_SCRIPT * _em(k) for k in kids[1:]])
    if tag in ("msqrt", "mroot"):
        return 1.0 + sum(_em(k) for k in kids)
    if tag == "mtable":
        rows = [[c for c in r.childNodes if c.nodeType == c.ELEMENT_NODE] for r in kids]
        columns = max((len(r) for r in rows), default=0)
        widths = [max((_em(r[j]) for r in rows if j < len(r)), default=0.0) for j in range(columns)]
        return sum(widths) + _COLUMN_PAD * columns
    if tag == "mfenced":
        return 0.8 + sum(_em(k) for k in kids) + 0.45 * max(len(kids) - 1, 0)
    return sum(_em(k) for k in kids)


def _parse(markup: str):
    """A presentation-MathML fragment (symride's own, XML-safe) as a DOM element."""
    return xml.dom.minidom.parseString(f"<mrow>{markup}</mrow>").documentElement


def mathml_width(markup: str) -> float:
    """Estimated width of a presentation-MathML fragment (or a whole ``<math>`` element), em.

    A rough typesetter's estimate from glyph counts (letters and digits about 0.6 em, operators with their
    spacing, scripts at 80 %, a fraction as wide as its wider part, 1 em of padding per table column),
    good to about 10 %: enough to decide where a long equation must be broken.

    Examples
    --------
    >>> round(mathml_width("<mi>x</mi><mo>+</mo><mn>1</mn>"), 2)
    2.52
    """
    return _em(_parse(markup))


def _xml(node) -> str:
    """A DOM node as markup, every non-ASCII character as a numeric reference (as :func:`mathml` writes them)."""
    return re.sub(r"[^\x00-\x7f]", lambda m: f"&#{ord(m.group())};", node.toxml())


def _summands(side) -> list[list]:
    """The top-level summands of one side: lists of nodes, each but the first starting with its + or -."""
    nodes = [c for c in side.childNodes if c.nodeType == c.ELEMENT_NODE]
    if side.tagName == "mrow" and len(nodes) == 1 and nodes[0].tagName == "mrow":
        return _summands(nodes[0])
    pieces: list[list] = []
    for node in nodes:
        sign = node.tagName == "mo" and _text(node).strip() in ("+", "-", "\u2212")
        if sign or not pieces:
            pieces.append([node])
        else:
            pieces[-1].append(node)
    return pieces


def _rows(pieces: list[list], budget: float, first: float) -> list[list]:
    """Greedy rows of summands: each row as wide as *budget* allows (the first row has *first* em less)."""
    rows: list[list] = []
    width = first
    for piece in pieces:
        w = sum(_em(n) for n in piece)
        if rows and width + w > budget and rows[-1]:
            rows.append([])
            width = 0.0
        if not rows:
            rows.append([])
        rows[-1].append(piece)
        width += w
    return rows


def broken_equation(lhs: str, rhs: str, max_em: float = MAX_EQUATION_EM) -> str:
    """The MathML body of ``lhs = rhs`` (each side a presentation-MathML fragment), broken into rows when long.

    An equation estimated (:func:`mathml_width`) at most *max_em* wide stays one row.  A longer one becomes
    a left-aligned ``mtable``: the left side in rows of whole summands (each continuation row indented,
    starting with its + or -), then ``=`` and the right side the same way.  A single summand wider than the
    budget keeps its own row (it is not split inside).

    Examples
    --------
    >>> broken_equation("<mi>x</mi>", "<mn>0</mn>")
    '<mrow><mi>x</mi><mo>=</mo><mn>0</mn></mrow>'
    """
    left, right = _parse(lhs), _parse(rhs)
    if _em(left) + _OPERATOR_EM["="] + _em(right) <= max_em:
        return f"<mrow>{lhs}<mo>=</mo>{rhs}</mrow>"
    indent, room = 2.0, max_em - _COLUMN_PAD
    lines = []
    for k, row in enumerate(_rows(_summands(left), room - indent, 0.0)):
        lines.append((indent if k else 0.0, "", row))
    for k, row in enumerate(_rows(_summands(right), room - indent, _OPERATOR_EM["="])):
        lines.append((indent, "<mo>=</mo>" if k == 0 else "", row))
    cells = []
    for pad, relation, row in lines:
        space = f'<mspace width="{pad:g}em"/>' if pad else ""
        body = "".join(_xml(n) for piece in row for n in piece)
        cells.append(f'<mtr><mtd style="text-align: left">{space}{relation}{body}</mtd></mtr>')
    return f'<mtable columnalign="left" displaystyle="true">{"".join(cells)}</mtable>'
