"""Every public function's signature and its numpydoc Parameters section agree (as python-control's
tests/docstrings_test.py): each parameter in the signature is documented, each documented one exists."""

import inspect
import re

import pytest

import symride

#: a numpydoc section header: a title line underlined with dashes
_SECTION = re.compile(r"^([A-Z][A-Za-z ]+)\n-{3,}\n", re.M)
#: a parameter line of a Parameters section (unindented): ``name : type``, ``a, b : float``, ``**options``
_PARAM_LINE = re.compile(r"^(\*{0,2}[A-Za-z_]\w*(?:\s*,\s*\*{0,2}[A-Za-z_]\w*)*)\s*(?::.*)?$")
#: the sections whose entries are parameters of the call
_PARAMETER_SECTIONS = ("Parameters", "Other Parameters")


def documented_parameters(doc: str) -> list[str] | None:
    """The names the Parameters (and Other Parameters) sections of a numpydoc docstring document, in order,
    stars kept (``**options``); None when the docstring has neither section."""
    text = inspect.cleandoc(doc) + "\n"
    heads = list(_SECTION.finditer(text))
    found = None
    for i, head in enumerate(heads):
        if head.group(1).strip() not in _PARAMETER_SECTIONS:
            continue
        found = [] if found is None else found
        body = text[head.end() : heads[i + 1].start() if i + 1 < len(heads) else len(text)]
        for line in body.splitlines():
            if line and not line[0].isspace():
                match = _PARAM_LINE.match(line.rstrip())
                if match:
                    found += [name.strip() for name in match.group(1).split(",")]
    return found


def signature_parameters(func) -> list[str]:
    """The parameters of *func* as a docstring names them (``*args``, ``**kwargs`` with their stars)."""
    out = []
    for p in inspect.signature(func).parameters.values():
        if p.name in ("self", "cls") or p.name.startswith("_"):  # private keywords are not documented
            continue
        stars = "*" if p.kind is p.VAR_POSITIONAL else "**" if p.kind is p.VAR_KEYWORD else ""
        out.append(stars + p.name)
    return out


@pytest.mark.parametrize(
    ("doc", "expected"),
    [
        (
            "Sum.\n\nParameters\n----------\nx : float\n    The first.\ny, z : int\n    Others.\n**options\n    More.\n\n"
            "Returns\n-------\nfloat\n",
            ["x", "y", "z", "**options"],
        ),
        ("No parameters.\n\nReturns\n-------\nint\n", None),
        (
            "Two sections.\n\nParameters\n----------\na : int\n\nOther Parameters\n----------------\nb\n    B.\n",
            ["a", "b"],
        ),
        ("Indented text is no parameter.\n\nParameters\n----------\na : int\n    b : not a parameter\n", ["a"]),
    ],
    ids=["names-types-stars", "no-section", "other-parameters", "indented-description"],
)
def test_documented_parameters_reads_numpydoc(doc, expected):
    assert documented_parameters(doc) == expected


#: the functions symride exports
FUNCTIONS = sorted(n for n in symride.__all__ if not n.startswith("_") and inspect.isfunction(getattr(symride, n)))
#: the classes whose methods are the analysis users call on a model (the other classes' methods: results'
#: accessors and plots, documented by their summaries for now)
METHOD_CLASSES = ("Model", "NumericModel")
METHODS = sorted(
    f"{c}.{name}"
    for c in METHOD_CLASSES
    for name, member in vars(getattr(symride, c)).items()
    if not name.startswith("_") and inspect.isfunction(member)
)


def _check(func, where: str) -> None:
    doc = inspect.getdoc(func) or ""
    assert doc, f"{where} has no docstring"
    in_signature = signature_parameters(func)
    documented = documented_parameters(doc)
    if documented is None:
        assert not in_signature, f"{where}{inspect.signature(func)} documents no Parameters section"
        return
    strip = {name.lstrip("*"): name for name in documented}
    missing = [p for p in in_signature if p.lstrip("*") not in strip]
    extra = [d for d in documented if d.lstrip("*") not in {p.lstrip("*") for p in in_signature}]
    assert not missing and not extra, (
        f"{where}: parameters not documented {missing}, documented but not in the signature {extra}"
    )


@pytest.mark.parametrize("name", FUNCTIONS)
def test_function_docstring_matches_its_signature(name):
    _check(getattr(symride, name), f"symride.{name}")


@pytest.mark.parametrize("name", METHODS)
def test_method_docstring_matches_its_signature(name):
    cls, method = name.split(".")
    _check(getattr(getattr(symride, cls), method), f"symride.{name}")


def test_the_users_methods_are_checked():
    """The methods once missing from the reference (NumericModel's) are among those checked."""
    assert {
        "NumericModel.modes",
        "NumericModel.response",
        "NumericModel.output_psd",
        "NumericModel.state_space",
    } <= set(METHODS)
