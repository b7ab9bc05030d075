"""Write docs/api.md, the Python API reference, from the docstrings of everything ``symride`` exports.

Usage::

    python tools/api_reference.py          # rewrites docs/api.md
    python tools/api_reference.py --check  # exit 1 if docs/api.md is stale

Each name of ``symride.__all__`` gets its signature and its docstring
(numpydoc sections kept as they are), a class also its public methods and
properties (``NumericModel.modes``, ``.response``, ``.output_psd``,
``.state_space``...), grouped by the module that defines it,
in the order of the pipeline.  The output depends only on the code, so the
test suite checks that the committed file is current (``tests/test_docs.py``).
"""

from __future__ import annotations

import argparse
import inspect
import sys
from pathlib import Path

import symride

OUT = Path(__file__).resolve().parents[1] / "docs" / "api.md"
#: module groups in pipeline order: (title, module prefixes)
GROUPS = (
    (
        "Models: loading, building, the symbolic layer",
        ("symride.registry", "symride.model", "symride.modelfile", "symride.symbolic", "symride.codegen"),
    ),
    ("Numeric model and linear analysis", ("symride.numeric", "symride.analysis")),
    ("Excitations", ("symride.excitation",)),
    ("Nonlinear analysis", ("symride.nonlinear", "symride.harmonic")),
    ("Ride criteria and assessment", ("symride.criteria", "symride.ride")),
    ("Input identification", ("symride.identify",)),
    ("Design: sweeps, problems, optimisation", ("symride.design",)),
    ("Reports", ("symride.report",)),
    ("Errors and utilities", ("symride.errors", "symride._jit", "symride")),
)


def _module_of(obj) -> str:
    if inspect.ismodule(obj):
        return obj.__name__
    return getattr(obj, "__module__", None) or "symride"


def _signature(name: str, obj) -> str:
    if inspect.isclass(obj) or inspect.isfunction(obj) or inspect.ismethod(obj):
        try:
            return f"{name}{inspect.signature(obj)}"
        except (TypeError, ValueError):
            return name
    return name


def _doc(obj) -> str:
    if inspect.isclass(obj) or inspect.isfunction(obj) or inspect.ismodule(obj):
        return inspect.getdoc(obj) or ""
    return ""  # data (tables of names): their type and content say it


def _entry(name: str, obj) -> str:
    kind = (
        "module"
        if inspect.ismodule(obj)
        else "class"
        if inspect.isclass(obj)
        else "function"
        if callable(obj)
        else type(obj).__name__
    )
    lines = [f"### `{name}`", "", f"*{kind}*, `{_module_of(obj)}`", ""]
    if kind in ("class", "function"):
        lines += ["```text", _signature(name, obj), "```", ""]
    elif kind == "dict":
        lines += [f"Keys: {', '.join(f'`{k}`' for k in obj)}", ""]
    doc = _doc(obj)
    if doc:
        lines += ["```text", doc.replace("```", "'''"), "```", ""]
    if kind == "class":
        for method, member in _methods(obj):
            lines += [f"#### `{name}.{method}`", "", "```text", _signature(method, member), "```", ""]
            if inspect.getdoc(member):
                lines += ["```text", inspect.getdoc(member).replace("```", "'''"), "```", ""]
    return "\n".join(lines)


def _methods(cls) -> list[tuple[str, object]]:
    """The public methods and properties a class defines itself (not those it inherits), in source order."""
    out = []
    for method, member in vars(cls).items():
        if method.startswith("_"):
            continue
        if isinstance(member, (staticmethod, classmethod)):
            member = member.__func__
        if inspect.isfunction(member) or isinstance(member, property):
            out.append((method, member.fget if isinstance(member, property) else member))
    return out


def render() -> str:
    """The text of docs/api.md."""
    names = [n for n in symride.__all__ if not n.startswith("_")]
    objects = {n: getattr(symride, n) for n in names}
    out = [
        "# Python API reference",
        "",
        "Generated from the docstrings by `tools/api_reference.py` (do not edit by hand; the test suite",
        "checks it is current).  Everything here is importable from `symride` directly",
        "(`symride.load`, `symride.assess_ride`, ...); heavy modules are imported on first use.",
        "",
        f"symride {symride.__version__}: {len(names)} names.",
        "",
    ]
    placed = set()
    for title, prefixes in GROUPS:
        members = [
            n
            for n in names
            if n not in placed
            and any(_module_of(objects[n]) == p or _module_of(objects[n]).startswith(p + ".") for p in prefixes)
        ]
        if not members:
            continue
        out += [f"## {title}", ""]
        for n in sorted(members, key=lambda n: (_module_of(objects[n]), n.lower())):
            out.append(_entry(n, objects[n]))
            placed.add(n)
    rest = [n for n in names if n not in placed]
    if rest:
        out += ["## Other", ""] + [_entry(n, objects[n]) for n in sorted(rest)]
    return "\n".join(out).rstrip() + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="write docs/api.md from the docstrings")
    parser.add_argument("--check", action="store_true", help="exit 1 if docs/api.md is not current")
    args = parser.parse_args(argv)
    text = render()
    if args.check:
        current = OUT.read_text(encoding="utf-8") if OUT.exists() else ""
        if current != text:
            print("docs/api.md is stale: run python tools/api_reference.py", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text, encoding="utf-8")
    print(f"wrote {OUT} ({len(text)} characters)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
