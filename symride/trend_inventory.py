"""The trend inventory of the thesis' Tables 5.1-5.3: which table trends a model must reproduce.

A *trend* is the direction of change of a table's value between two successive rows of one
parameter's block in one column (Kc 10 -> 30 kN/m: bounce 49.0 -> 24.0, down).  Not every printed
trend is evidence of the same weight, so each carries a status:

``contradicted``
    a sentence of the thesis says the opposite direction; the entry stores the sentence verbatim
    (``quote``), its ``section`` and the direction the sentence gives (``text_says``);
``within reading noise``
    the printed change is below :data:`NOISE` (10 %) of the first value: the tables print two or
    three digits read off figures, and such a change is no evidence of a direction;
``firm``
    every other trend.  The firm-trend score
    (:attr:`symride.identify.StudyComparison.firm_trend_agreement`) is the fraction of these a
    model reproduces in the thesis' direction.

The inventory is data (``symride/excitation/data/thesis_trends.toml``, :data:`THESIS_TRENDS`),
read strictly by :func:`load_inventory`: every problem of every entry at once, each status checked
against its rule (a ``within reading noise`` entry whose change is 10 % or more is refused, as is
a ``contradicted`` entry whose ``text_says`` is the table's own direction).
:func:`symride.identify.thesis_trend_inventory` also checks it against the bundled study files
(every trend of the tables present once, with the printed values).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ._io import clip, read_toml_file, toml_entries
from .errors import SymrideError

__all__ = [
    "TrendInventoryError",
    "TrendEntry",
    "load_inventory",
    "direction",
    "relative_change",
    "STATUSES",
    "FIRM",
    "NOISY",
    "CONTRADICTED",
    "NOISE",
    "THESIS_TRENDS",
]

#: the inventory of the thesis' Tables 5.1-5.3
THESIS_TRENDS = Path(__file__).parent / "excitation" / "data" / "thesis_trends.toml"
FIRM, NOISY, CONTRADICTED = "firm", "within reading noise", "contradicted"
#: the statuses of a trend
STATUSES = (FIRM, NOISY, CONTRADICTED)
#: a printed change below this fraction of the first value is within reading noise
NOISE = 0.10
#: the tables an inventory may cover
TABLES = ("5.1", "5.2", "5.3")
_KEYS = {"table", "from", "to", "stated", "status", "section", "quote", "text_says", "note"}
_SECTION = re.compile(r"^[1-8](\.[0-9]{1,2}){0,3}( \([ivx]{1,4}\))?$")
_MAX_QUOTE = 600


class TrendInventoryError(SymrideError, ValueError):
    """A trend inventory is malformed or disagrees with its own rules or with the study files."""


@dataclass(frozen=True)
class TrendEntry:
    """One trend of a table: rows *from* -> *to* (study labels), their printed values, its status."""

    table: str
    from_label: str
    to_label: str
    stated: tuple
    status: str
    section: str | None = None
    quote: str | None = None
    text_says: str | None = None
    note: str | None = None

    @property
    def direction(self) -> str:
        """``up`` or ``down``: the table's direction."""
        return direction(*self.stated)


#: a predicted change smaller than this (relative) is a tie, ``flat``: the linearizations' tolerance, not a direction
FLAT = 1e-6


def direction(a: float, b: float, flat: float = 0.0) -> str:
    """``up`` when *b* > *a*, ``down`` when below, ``flat`` when ``|b / a - 1| <= flat`` (a tie; with the
    default 0, only equality; a table's printed values are never equal within a trend)."""
    if abs(b - a) <= flat * abs(a):
        return "flat"
    return "up" if b > a else "down"


def relative_change(a: float, b: float) -> float:
    """``b / a - 1``, the printed change relative to the first row."""
    return b / a - 1


def _positive(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0


def _entry_problems(e: Mapping) -> list[str]:
    problems = []
    unknown = sorted(set(e) - _KEYS)
    if unknown:
        problems.append(
            f"unknown key(s) {', '.join(clip(repr(k), 30) for k in unknown)} (valid: {', '.join(sorted(_KEYS))})"
        )
    missing = [k for k in ("table", "from", "to", "stated", "status") if k not in e]
    if missing:
        return problems + [f"missing {', '.join(missing)}"]
    for key in ("table", "from", "to", "status", "section", "quote", "text_says", "note"):
        if key in e and not (isinstance(e[key], str) and e[key].strip()):
            problems.append(f"{key} must be a non-empty string, got {clip(repr(e[key]), 60)}")
    if problems:
        return problems
    if e["table"] not in TABLES:
        problems.append(f"table must be one of {', '.join(TABLES)}, got {clip(repr(e['table']), 30)}")
    if e["status"] not in STATUSES:
        problems.append(f"status must be one of {', '.join(map(repr, STATUSES))}, got {clip(repr(e['status']), 40)}")
    stated = e["stated"]
    if not (isinstance(stated, list) and len(stated) == 2 and all(map(_positive, stated))):
        return problems + [f"stated must be [from, to], two positive numbers, got {clip(repr(stated), 60)}"]
    if e["from"] == e["to"]:
        problems.append("from and to name the same row")
    if problems:
        return problems
    change = relative_change(*stated)
    noisy = abs(change) < NOISE
    quoted = [k for k in ("section", "quote", "text_says") if k in e]
    if e["status"] == CONTRADICTED:
        if len(quoted) < 3:
            problems.append(
                "a contradicted trend needs section, quote (the sentence, verbatim) and text_says "
                f"(missing: {', '.join(sorted({'section', 'quote', 'text_says'} - set(quoted)))})"
            )
        else:
            if not _SECTION.match(e["section"]):
                problems.append(
                    f"section must be a thesis section such as '5.4.2' or '5.4.1 (iv)', "
                    f"got {clip(repr(e['section']), 40)}"
                )
            q = e["quote"].strip()
            if len(q) > _MAX_QUOTE or len(q.split()) < 4 or q[-1] not in ".;:)'\"" or q[0].islower():
                problems.append(
                    f"quote must be one sentence of the thesis, verbatim (from its first word, capitalised, "
                    f"to its full stop; 4 words to {_MAX_QUOTE} characters), got {clip(repr(q), 80)}"
                )
            if e["text_says"] not in ("up", "down"):
                problems.append(f"text_says must be 'up' or 'down', got {clip(repr(e['text_says']), 30)}")
            elif e["text_says"] == direction(*stated):
                problems.append(
                    f"text_says {e['text_says']!r} is the table's own direction ({stated[0]:g} -> "
                    f"{stated[1]:g}): the sentence does not contradict it"
                )
    else:
        if quoted:
            problems.append(f"{', '.join(quoted)}: only a contradicted trend quotes the thesis (use note)")
        if e["status"] == NOISY and not noisy:
            problems.append(
                f"status {NOISY!r} but the change {stated[0]:g} -> {stated[1]:g} is "
                f"{100 * change:+.1f} % (noise is below {100 * NOISE:.0f} %)"
            )
        if e["status"] == FIRM and noisy:
            problems.append(
                f"status {FIRM!r} but the change {stated[0]:g} -> {stated[1]:g} is "
                f"{100 * change:+.1f} %, within reading noise (below {100 * NOISE:.0f} %)"
            )
    return problems


def load_inventory(path: str | Path = THESIS_TRENDS) -> tuple[TrendEntry, ...]:
    """Read a trend inventory: ``[[trends]]`` of table, from, to, stated, status (and section, quote,
    text_says for a contradicted trend; an optional note).

    Raises
    ------
    TrendInventoryError
        Every problem of every entry at once: unknown or missing keys, wrong types, a status that its
        rule refuses, a quote missing or not a sentence, a trend listed twice.

    Examples
    --------
    >>> inv = load_inventory()
    >>> len(inv), sum(e.status == FIRM for e in inv)
    (71, 59)
    """
    path = Path(path)
    data = read_toml_file(path, "trend inventory", TrendInventoryError, max_bytes=1024 * 1024)
    entries = toml_entries(
        data,
        "trends",
        path,
        TrendInventoryError,
        fields="table, from, to, stated, status",
        what="trends",
        holds="an inventory",
    )
    out, problems, seen = [], [], {}
    for i, e in enumerate(entries, 1):
        where = f"{path}: trend {i}"
        if not isinstance(e, Mapping):
            problems.append(f"{where}: a trend must be a table ([[trends]]), got {clip(repr(e), 40)}")
            continue
        found = _entry_problems(e)
        if found:
            problems += [f"{where}: {p}" for p in found]
            continue
        key = (e["from"], e["to"])
        if key in seen:
            problems.append(f"{where}: {clip(e['from'], 40)} -> {clip(e['to'], 40)} is also trend {seen[key]}")
            continue
        seen[key] = i
        out.append(
            TrendEntry(
                e["table"],
                e["from"],
                e["to"],
                (float(e["stated"][0]), float(e["stated"][1])),
                e["status"],
                e.get("section"),
                e.get("quote"),
                e.get("text_says"),
                e.get("note"),
            )
        )
    if problems:
        raise TrendInventoryError(problems)
    return tuple(out)
