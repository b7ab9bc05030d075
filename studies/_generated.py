"""The command line of a script that writes one generated documentation page (``--check`` compares instead)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from symride._io import write_text_atomic


def page_main(description: str, out: Path, render: Callable[[], str], argv=None) -> int:
    """Write ``render()`` to *out* atomically; with ``--check``, exit 1 when *out* is not current instead."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--check", action="store_true", help=f"exit 1 when {out.parent.name}/{out.name} is not current")
    args = p.parse_args(argv)
    text = render()
    if args.check:
        return 0 if out.read_text(encoding="utf-8") == text else 1
    write_text_atomic(out, text)
    print(f"wrote {out}")
    return 0
