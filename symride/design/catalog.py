"""The bundled design problems listed from their files, without their models.

A problem is validated against its model when it is loaded (:func:`symride.design.problems.load_problem`:
the model derived with SymPy, its parameters, outputs and operator axes checked).  Listing the bundled
problems needs none of that: their files are read as data, and what a listing shows (name, model, title,
variables, objective kind, constraints, dependencies) comes from the same rules the loader applies, which
live here: the references between files (:func:`resolve_ref`), a constraint's target and its label.  So
``symride problems`` imports neither SymPy nor numba.  ``tests/test_problems.py`` checks every listing against
the loaded problem.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from .._io import read_user_file
from ..errors import SymrideError

__all__ = [
    "PROBLEMS_DIR",
    "RIDE_TARGET",
    "SPECTRUM_CONSTRAINTS",
    "ProblemSummary",
    "bundled_problems",
    "bundled_problem_summaries",
    "constraint_label",
    "constraint_target",
    "path_like",
    "resolve_ref",
]

#: folder of the bundled problem files
PROBLEMS_DIR = Path(__file__).parent / "problems"
#: the target of a constraint on a criterion of the whole ride (``vector_sum``, ``comfort``)
RIDE_TARGET = "ride"
#: the constraints on spectra (of a link, an output, an operator axis or a mode); the others are criteria
SPECTRUM_CONSTRAINTS = ("peak_psd", "peak_travel_psd", "rms_travel", "natural_frequency")


def bundled_problems() -> list[str]:
    """Names of the bundled problems, sorted.

    Examples
    --------
    >>> "bounce_seat" in bundled_problems()
    True
    """
    return sorted(p.stem for p in PROBLEMS_DIR.glob("*.toml"))


def path_like(ref: str) -> bool:
    """Whether a model or problem reference is a file path (``.toml``, or with a folder), not a bundled name."""
    return ref.endswith(".toml") or "/" in ref or "\\" in ref


def resolve_ref(ref: str, source: str) -> str:
    """A file reference of a problem file, relative to that file's folder (bundled names stay as they are).

    Examples
    --------
    >>> resolve_ref("seat_bounce", "/work/p/a.toml"), resolve_ref("m.toml", "/work/p/a.toml")
    ('seat_bounce', '/work/p/m.toml')
    """
    if not path_like(ref) or source.startswith("<") or Path(ref).is_absolute():
        return ref
    return str(Path(source).parent.absolute() / ref)


def constraint_target(entry: Mapping, kind: str) -> str | None:
    """What a constraint entry of a problem file reads: its link, coordinate, output or operator axis; for a
    criterion of the table (not a spectrum) its operator axis or :data:`RIDE_TARGET`."""
    if kind not in SPECTRUM_CONSTRAINTS:
        return entry.get("axis") or RIDE_TARGET
    return entry.get("link") or entry.get("coordinate") or entry.get("output") or entry.get("axis")


def constraint_label(kind, target, max=None, min=None, max_floor_ratio=None, floor_axis=None) -> str:
    """A constraint as listings and messages show it: ``kind(target) <= max`` (and ``>= min``, ``<= r x the
    floor's``).

    Examples
    --------
    >>> constraint_label("rms_travel", "suspension", max=0.012)
    'rms_travel(suspension) <= 0.012'
    """
    bound = " and ".join(x for x in (f">= {min:g}" if min is not None else "",
                                     f"<= {max:g}" if max is not None else "",
                                     f"<= {max_floor_ratio:g} x the floor's" + (f" {floor_axis}" if floor_axis else "")
                                     if max_floor_ratio else "") if x)  # fmt: skip
    return f"{kind}({target}) {bound}"


@dataclass(frozen=True)
class ProblemSummary:
    """What a listing shows of a bundled problem (the fields of the loaded problem of the same name)."""

    name: str
    model: str
    title: str
    thesis: str
    variables: dict
    objective: str
    constraints: list
    depends_on: list
    thesis_optimum: dict


def bundled_problem_summaries() -> list[ProblemSummary]:
    """A :class:`ProblemSummary` of every bundled problem, read from its file (nothing derived).

    Raises
    ------
    SymrideError
        A bundled file that is not TOML (the package is damaged).
    """
    out = []
    for name in bundled_problems():
        path = PROBLEMS_DIR / f"{name}.toml"
        text = read_user_file(path, "problem file", SymrideError, max_bytes=256 * 1024)
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise SymrideError(f"{path}: not valid TOML: {exc}") from None
        source = str(path)
        cons = []
        for c in data.get("constraints", []):
            kind = str(c.get("kind"))
            cons.append(constraint_label(kind, constraint_target(c, kind), c.get("max"), c.get("min"),
                                         c.get("max_floor_ratio"), c.get("floor")))  # fmt: skip
        equal = data.get("equal", {})
        out.append(
            ProblemSummary(
                name=str(data["name"]),
                model=resolve_ref(str(data["model"]), source),
                title=str(data.get("title", "")),
                thesis=str(data.get("thesis", "")),
                variables={k: [float(lo), float(hi)] for k, (lo, hi) in data["variables"].items()},
                objective=str(data["objective"]["kind"]),
                constraints=cons,
                depends_on=[resolve_ref(v["problem"], source) for v in equal.values() if isinstance(v, Mapping)],
                thesis_optimum={k: float(v) for k, v in data.get("thesis_optimum", {}).items()},
            )
        )
    return out
