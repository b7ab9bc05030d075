"""Sphinx configuration of the API reference: HTML pages generated from the docstrings (numpydoc).

Build it (CI does, warnings as errors)::

    python -m pip install -e ".[docs]"
    python -m sphinx -W --keep-going -b html docs/api docs/_build/api

The reference lists every name of ``symride.__all__``, a class with its public methods and properties,
grouped as ``tools/api_reference.py`` groups ``docs/api.md`` (the same reference as markdown, read on
GitHub): ``reference.rst`` is written here from ``symride.__all__`` at each build, so nothing exported is
left out and nothing is listed by hand.  The markdown guides in ``docs/`` are not part of this build.
"""

from __future__ import annotations

import inspect
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import api_reference  # noqa: E402  (the grouping of docs/api.md: one place)

import symride  # noqa: E402

project = "symride"
author = "symride developers"
release = version = symride.__version__
copyright = "symride developers, MIT licence"

extensions = ["sphinx.ext.autodoc", "numpydoc"]
root_doc = "index"
exclude_patterns = ["_build"]
html_theme = "alabaster"
html_static_path: list[str] = []
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the signature line shows them as written; numpydoc has the types
numpydoc_show_class_members = False  # members are documented by autodoc's :members:, not summary tables
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
suppress_warnings = ["ref.python"]  # `symride.X` and its defining module's name both resolve: not ambiguous


def _directive(name: str, obj) -> list[str]:
    """The autodoc directive documenting ``symride.<name>``."""
    if inspect.isclass(obj):
        return [f".. autoclass:: symride.{name}", "   :members:", "   :no-inherited-members:", ""]
    if inspect.isfunction(obj) or inspect.isbuiltin(obj):
        return [f".. autofunction:: symride.{name}", ""]
    if inspect.ismodule(obj):
        return [f".. automodule:: {obj.__name__}", "   :no-index:", ""]
    return [f".. autodata:: symride.{name}", "   :no-value:", ""]


def write_reference() -> str:
    """The text of ``reference.rst``: every public name of ``symride.__all__`` in docs/api.md's groups."""
    names = [n for n in symride.__all__ if not n.startswith("_")]
    objects = {n: getattr(symride, n) for n in names}
    out = [
        "Reference",
        "=========",
        "",
        f"symride {symride.__version__}: {len(names)} names, each importable from ``symride`` directly.",
        "",
    ]
    placed: set[str] = set()
    for title, prefixes in (*api_reference.GROUPS, ("Other", ("",))):
        members = [
            n
            for n in names
            if n not in placed and any(api_reference._module_of(objects[n]).startswith(p) for p in prefixes)
        ]
        if not members:
            continue
        out += [title, "-" * len(title), ""]
        for n in sorted(members, key=lambda n: (api_reference._module_of(objects[n]), n.lower())):
            out += _directive(n, objects[n])
            placed.add(n)
    return "\n".join(out)


def setup(app) -> None:
    """Sphinx's hook: write ``reference.rst`` (ignored by git) before the sources are read."""
    text = write_reference()
    target = HERE / "reference.rst"
    if not target.exists() or target.read_text(encoding="utf-8") != text:
        target.write_text(text, encoding="utf-8")
