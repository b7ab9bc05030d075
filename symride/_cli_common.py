"""What every ``symride`` command shares: the input error, JSON output, common options."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Sequence

import numpy as np

from ._io import clip, excerpt, json_safe
from .errors import SymrideError

__all__ = ["CLIError"]


class CLIError(SymrideError, ValueError):
    """Invalid command-line input."""


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serializable: {type(value).__name__}")


def _emit(data) -> None:
    sys.stdout.write(json.dumps(json_safe(data), default=_json_default, indent=1) + "\n")


#: a plain decimal number (``85``, ``-1.5e3``): not ``True``, ``1_000``, ``0x10`` or ``inf``
_PLAIN_NUMBER = re.compile(r"\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\s*", re.ASCII)


def _parse_sets(items: Sequence[str] | None) -> dict[str, float]:
    out = {}
    for item in items or []:
        if "=" not in item:
            raise CLIError(f"--set expects NAME=VALUE, got {excerpt(item)}")
        name, text = item.split("=", 1)
        if text.strip().lower().lstrip("+-") in ("inf", "infinity", "nan"):
            raise CLIError(f"--set {clip(name)}: value must be finite, got {excerpt(text)}")
        if not _PLAIN_NUMBER.fullmatch(text):
            raise CLIError(
                f"--set {clip(name)}: value must be a plain number in SI units (digits, '.', an "
                f"exponent; not a boolean or a word), got {excerpt(text)}"
            )
        value = float(text)
        if not math.isfinite(value):
            raise CLIError(f"--set {clip(name)}: value must be finite, got {excerpt(text)}")
        out[name.strip()] = value
    return out


def _parse_options(items: Sequence[str] | None) -> dict:
    """``--option KEY=VALUE`` pairs: numbers as floats, anything else as text (a name or a path)."""
    out: dict = {}
    for item in items or []:
        if "=" not in item:
            raise CLIError(f"--option expects KEY=VALUE, got {excerpt(item)}")
        key, text = (x.strip() for x in item.split("=", 1))
        try:
            value = float(text)
        except ValueError:
            value = text
        if isinstance(value, float) and not math.isfinite(value):
            raise CLIError(f"--option {clip(key)}: value must be finite, got {excerpt(text)}")
        out[key] = value
    return out


_JSON_HELP = "print the result as JSON on stdout (the keys are in docs/cli.md)"


def _add_params(p):
    p.add_argument("--params", default="nominal", metavar="SET", help="parameter set (default: nominal)")
    p.add_argument(
        "--set",
        action="append",
        metavar="NAME=VALUE",
        help="override a parameter with a plain number in SI units (repeatable)",
    )


def _add_json(p):
    p.add_argument("--json", action="store_true", help=_JSON_HELP)


def _sub(sub, name, help, examples):
    return sub.add_parser(
        name,
        help=help,
        description=help[0].upper() + help[1:] + ".",
        epilog="examples:\n" + "\n".join(f"  {e}" for e in examples),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
