"""Names and display names: what may name a symbol, a model or a file, and what may reach LaTeX/MathML.

Plain Python with no dependencies, so file listing and the loaders can use
it without importing SymPy.
"""

from __future__ import annotations

import difflib
import keyword
import re
from collections.abc import Iterable

__all__ = [
    "valid_name",
    "valid_qualified_name",
    "qualify",
    "valid_display",
    "did_you_mean",
    "name_problem",
    "MAX_NAME_LENGTH",
    "MAX_QUALIFIED_LENGTH",
    "NAME_RULE",
]

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_DISPLAY = re.compile(r"[A-Za-z][A-Za-z0-9]{0,23}(?:[_^][A-Za-z0-9]{1,24}){0,4}")
#: longest name of a symbol, body, link, output or model
MAX_NAME_LENGTH = 64
#: longest namespaced name (``chain.cab.z2``) of a composed model
MAX_QUALIFIED_LENGTH = 160
#: the identifier rule, as error messages state it
NAME_RULE = (
    f"ASCII letters, digits and '_', starting with a letter, not a Python keyword, at most {MAX_NAME_LENGTH} characters"
)


def valid_name(name: str) -> bool:
    """Whether *name* can name a symbol: an ASCII identifier, not a keyword.

    Examples
    --------
    >>> valid_name("K1"), valid_name("1K"), valid_name("lambda")
    (True, False, False)
    """
    return (
        isinstance(name, str)
        and bool(_NAME.fullmatch(name))
        and not keyword.iskeyword(name)
        and len(name) <= MAX_NAME_LENGTH
    )


def valid_qualified_name(name: str) -> bool:
    """Whether *name* is a plain name or a namespaced one, ``seat.z1`` (sub-models of a composed model).

    Examples
    --------
    >>> valid_qualified_name("seat.z1"), valid_qualified_name("cab..z2"), valid_qualified_name("z2")
    (True, False, True)
    """
    return (
        isinstance(name, str)
        and len(name) <= MAX_QUALIFIED_LENGTH
        and all(valid_name(part) for part in name.split("."))
    )


def qualify(prefix: str, name: str) -> str:
    """The namespaced name of sub-model *prefix*'s *name*.

    Examples
    --------
    >>> qualify("seat", "K7")
    'seat.K7'
    """
    return f"{prefix}.{name}"


def valid_display(display: str) -> bool:
    """Whether *display* is a display name: a SymPy-style name with ``_`` subscripts and ``^`` superscripts.

    Display names reach LaTeX and MathML, so nothing else is accepted.

    Examples
    --------
    >>> valid_display("K_s^z"), valid_display("phi_f"), valid_display("<b>K</b>")
    (True, True, False)
    """
    return isinstance(display, str) and bool(_DISPLAY.fullmatch(display))


def name_problem(name, what: str) -> str | None:
    """Why *name* cannot name a *what* (``"parameter set"``), or None when it can (:func:`valid_name`).

    The one identifier rule of models, model files and recipes, stated in
    every message (:data:`NAME_RULE`); the name is quoted and cut short, so
    markup or control characters in it are shown, never interpreted.

    Examples
    --------
    >>> name_problem("optimal", "parameter set") is None
    True
    >>> print(name_problem("=cmd|' /C calc'!A0", "parameter set"))
    parameter set name "=cmd|' /C calc'!A0" is not a valid name (ASCII letters, digits and '_', starting with a letter, not a Python keyword, at most 64 characters)
    """
    if valid_name(name):
        return None
    shown = (
        repr(name[:60] + ("..." if len(name) > 60 else ""))
        if isinstance(name, str)
        else f"{type(name).__name__} {repr(name)[:60]}"
    )
    return f"{what} name {shown} is not a valid name ({NAME_RULE})"


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """``"; did you mean X?"`` for the closest of *choices* to a misspelt *name*, or ``""``.

    Letter case is ignored (a name differing only in case is the one
    suggestion), and names of up to three characters need only one
    character in common of two (``zr`` -> ``z0``).

    Examples
    --------
    >>> did_you_mean("Kzz", ["Kz", "Cz", "M0"])
    '; did you mean Kz?'
    >>> did_you_mean("zr", ["z0", "theta0"])
    '; did you mean z0?'
    >>> did_you_mean("kz", ["Kz", "Cz"])
    '; did you mean Kz?'
    >>> did_you_mean("zzzz", ["Kz"])
    ''
    """
    name = str(name)[:100]
    by_lower: dict[str, list[str]] = {}
    for choice in dict.fromkeys(str(c) for c in choices):
        by_lower.setdefault(choice.lower(), []).append(choice)
    close = (
        [name.lower()]
        if name.lower() in by_lower
        else difflib.get_close_matches(name.lower(), list(by_lower), n=3, cutoff=0.5 if len(name) <= 3 else 0.6)
    )
    found = [c for lower in close for c in by_lower[lower]][:3]
    return f"; did you mean {' or '.join(found)}?" if found else ""
