"""The plain PSD data file: frequency column, one column per axis, units in the header.

Format (``*.psd``, text, UTF-8)::

    # symride-psd 1
    # name: my_tractor
    # description: cab floor, ploughed field, 8 km/h
    # provenance: measured 2026-05-04, accelerometer S/N 1234
    # units: Hz, (m/s^2)^2/Hz, (m/s^2)^2/Hz, (rad/s^2)^2/Hz, -, -
    f, z, x, theta, Re(z,theta), Im(z,theta)
    0.50, 0.012, 0.020, 0.0011, 0.0001, -0.00002
    ...

* Lines starting with ``#`` are the header (``# key: value``; ``name``,
  ``description`` and ``provenance`` may repeat and are joined) or comments.
* The first other line names the columns, comma-separated: ``f`` first
  (Hz, strictly increasing), then axes, then optional cross-spectra as
  ``Re(a,b)`` and ``Im(a,b)`` pairs (``S_ab``; ``S_ba`` is its conjugate).
* ``# units:`` gives one unit per column: ``Hz``, then a unit of
  :data:`~symride.excitation.spectrum.PSD_UNITS` per axis (``g^2/Hz`` is
  converted to SI); cross-spectrum columns take ``-`` (the units of their
  axes).
* Every data row has one number per column.
* Bounds: frequencies ``0 <= f <= 1e5`` Hz (:data:`~symride.excitation.spectrum.MAX_FREQUENCY`);
  PSD values 0 or between ``1e-30`` (:data:`MIN_POSITIVE_PSD`: a subnormal
  number is a typing or export error, write 0 for no power) and ``1e12`` in SI
  units (:data:`~symride.excitation.spectrum.MAX_PSD`; ``1e12 / 9.80665^2`` in
  ``g^2/Hz``); cross-spectrum parts within the same bound.

Reading never executes anything; every problem is reported with file, line
and column.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from .._io import clip, excerpt, read_user_file, write_text_atomic
from .spectrum import MAX_FREQUENCY, MAX_PSD, PSD, PSD_UNITS, ExcitationError

__all__ = ["read_psd_file", "parse_psd_text", "write_psd_file", "MIN_POSITIVE_PSD"]

#: the smallest positive PSD value a file may hold (in its own unit): smaller ones are refused, not rounded
MIN_POSITIVE_PSD = 1e-30

_CROSS = re.compile(r"^(Re|Im)\(\s*([A-Za-z][A-Za-z0-9_]*)\s*,\s*([A-Za-z][A-Za-z0-9_]*)\s*\)$")
_AXIS = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_SPLIT_COLUMNS = re.compile(r",(?![^(]*\))")  # commas outside parentheses
_HEADER_KEYS = {"name", "description", "provenance", "units"}


def parse_psd_text(text: str, source: str = "<string>") -> PSD:
    """Parse the text of a PSD data file (see the module notes)."""
    problems: list[str] = []
    header: dict[str, list[str]] = {}
    units_line = None
    columns: list[str] | None = None
    rows: list[tuple[int, list[str]]] = []
    text = text.removeprefix("\ufeff")  # a byte-order mark, as spreadsheets write
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            body = line[1:].strip()
            if ":" in body:
                key, value = (x.strip() for x in body.split(":", 1))
                if key.lower() in _HEADER_KEYS:
                    header.setdefault(key.lower(), []).append(value)
                    if key.lower() == "units":
                        units_line = number
            continue
        if columns is None:
            columns = [c.strip() for c in _SPLIT_COLUMNS.split(line)]
            columns_line = number
            continue
        rows.append((number, [c.strip() for c in line.split(",")]))
    where = f"{source}"
    if columns is None:
        raise ExcitationError(f"{where}: no column line (expected 'f, axis1, axis2, ...')")
    if columns[0] != "f":
        problems.append(
            f"{where}:{columns_line}: the first column must be 'f' (frequency, Hz), got {excerpt(columns[0], 30)}"
        )
    axes, cross = [], []
    for c in columns[1:]:
        m = _CROSS.match(c)
        if m:
            cross.append((c, m.group(1), m.group(2), m.group(3)))
        elif _AXIS.match(c):
            axes.append(c)
        else:
            problems.append(
                f"{where}:{columns_line}: column {excerpt(c, 30)} is neither an axis name nor Re(a,b)/Im(a,b)"
            )
    if len(set(columns)) != len(columns):
        problems.append(f"{where}:{columns_line}: duplicate column names")
    if not axes:
        problems.append(f"{where}:{columns_line}: no axis column")
    units = None
    if "units" not in header:
        problems.append(
            f"{where}: missing '# units:' header line (one unit per column: Hz, then e.g. {', '.join(PSD_UNITS)})"
        )
    else:
        units = [u.strip() for u in header["units"][-1].split(",")]
        if len(units) != len(columns):
            problems.append(f"{where}:{units_line}: {len(units)} units for {len(columns)} columns")
            units = None
        else:
            if units[0] != "Hz":
                problems.append(f"{where}:{units_line}: frequency unit must be 'Hz', got {excerpt(units[0], 30)}")
            for c, u in zip(columns[1:], units[1:]):
                if _CROSS.match(c):
                    if u != "-":
                        problems.append(f"{where}:{units_line}: cross-spectrum column {c} takes unit '-', got {u!r}")
                elif u not in PSD_UNITS:
                    problems.append(
                        f"{where}:{units_line}: column {clip(c)}: unknown unit {excerpt(u, 30)} "
                        f"(valid: {', '.join(PSD_UNITS)})"
                    )
    for _, kind, a, b in cross:
        for axis in (a, b):
            if axis not in axes:
                problems.append(
                    f"{where}:{columns_line}: cross-spectrum names unknown axis {axis!r} (axes: {', '.join(axes)})"
                )
        partner = f"{'Im' if kind == 'Re' else 'Re'}({a},{b})"
        if partner not in [c.replace(" ", "") for c, *_ in cross]:
            problems.append(f"{where}:{columns_line}: {kind}({a},{b}) needs its {partner} column")
    data = np.full((len(rows), len(columns)), np.nan)
    for r, (number, cells) in enumerate(rows):
        if len(cells) != len(columns):
            problems.append(
                f"{where}:{number}: {len(cells)} values for {len(columns)} columns "
                f"({'missing' if len(cells) < len(columns) else 'extra'} column)"
            )
            continue
        for c, cell in enumerate(cells):
            try:
                value = float(cell)
            except ValueError:
                problems.append(f"{where}:{number}: column {clip(columns[c])}: not a number: {excerpt(cell, 30)}")
                continue
            col = f"{where}:{number}: column {clip(columns[c])}"
            if not math.isfinite(value):
                problems.append(f"{col}: {clip(cell)} is not finite")
            elif value < 0 and (c == 0 or columns[c] in axes):
                what = "frequency" if c == 0 else "PSD value"
                problems.append(f"{col}: negative {what} {clip(cell)}")
            elif c == 0 and value > MAX_FREQUENCY:
                problems.append(
                    f"{col}: frequency {clip(cell)} Hz is above {MAX_FREQUENCY:g} Hz (valid: 0 to {MAX_FREQUENCY:g} Hz)"
                )
            elif c > 0 and units is not None and value != 0:
                limit = MAX_PSD / PSD_UNITS[units[c]][0] if units[c] in PSD_UNITS else MAX_PSD
                if abs(value) > limit:
                    problems.append(
                        f"{col}: {clip(cell)} is above the largest accepted PSD value {limit:.6g} "
                        f"{units[c] if units[c] != '-' else ''}".rstrip()
                        + f" (valid: 0, or {MIN_POSITIVE_PSD:g} to {limit:.6g})"
                    )
                elif abs(value) < MIN_POSITIVE_PSD and columns[c] in axes:
                    problems.append(
                        f"{col}: {clip(cell)} is below the smallest accepted nonzero PSD value "
                        f"{MIN_POSITIVE_PSD:g} (write 0 for no power)"
                    )
            data[r, c] = value
    if len(rows) < 2:
        problems.append(f"{where}: need at least 2 data rows, got {len(rows)}")
    f = data[:, 0]
    for r in range(1, len(rows)):
        if np.isfinite(f[r]) and np.isfinite(f[r - 1]) and f[r] <= f[r - 1]:
            problems.append(f"{where}:{rows[r][0]}: frequencies must increase strictly: {f[r]:g} after {f[r - 1]:g}")
    if problems:
        raise ExcitationError(problems)
    idx = {c: i for i, c in enumerate(columns)}
    auto = {a: data[:, idx[a]] for a in axes}
    cross_spectra = {}
    for c, kind, a, b in cross:
        if kind == "Re":
            im = next(cc for cc, k2, a2, b2 in cross if k2 == "Im" and (a2, b2) == (a, b))
            cross_spectra[(a, b)] = data[:, idx[c]] + 1j * data[:, idx[im]]
    unit_map = dict(zip(columns[1:], units[1:]))
    try:
        return PSD(
            f,
            auto,
            {a: unit_map[a] for a in axes},
            cross_spectra,
            name=" ".join(header.get("name", [Path(source).stem])),
            description=" ".join(header.get("description", [])),
            provenance=" ".join(header.get("provenance", [])),
        )
    except ExcitationError as exc:
        raise ExcitationError([f"{where}: {p}" for p in exc.problems]) from None


def read_psd_file(path: str | Path) -> PSD:
    """Read a PSD data file.

    Parameters
    ----------
    path : str or pathlib.Path
        The data file (format: the module notes).

    Raises
    ------
    ExcitationError
        Unreadable file or any format problem, each with file and line.
    """
    path = Path(path)
    return parse_psd_text(read_user_file(path, "PSD file", ExcitationError), str(path))


def _one_line(text) -> str:
    """*text* as one header line: every line break (as ``str.splitlines`` sees them) and control character
    becomes a space, so a name or description cannot add lines (rows, units) to the file it is written in.

    Examples
    --------
    >>> _one_line("floor\\n1, 2\\r\\n# units: g\\u2028x\\x00")
    'floor 1, 2 # units: g x '
    """
    return "".join(
        " " if (c.isspace() and c != " ") or not c.isprintable() else c for c in " ".join(str(text).splitlines())
    )


def write_psd_file(psd: PSD, path: str | Path) -> Path:
    """Write *psd* in the data-file format, atomically (SI units); returns the path written.

    Parameters
    ----------
    psd : PSD
        The spectra to write.
    path : str or pathlib.Path
        The file to write."""
    path = Path(path)
    lines = ["# symride-psd 1", f"# name: {_one_line(psd.name)}"]
    if psd.description:
        lines.append(f"# description: {_one_line(psd.description)}")
    if psd.provenance:
        lines.append(f"# provenance: {_one_line(psd.provenance)}")
    cross_cols = []
    for a, b in psd.cross:
        cross_cols += [f"Re({a},{b})", f"Im({a},{b})"]
    lines.append("# units: " + ", ".join(["Hz"] + [psd.units[a] for a in psd.axes] + ["-"] * len(cross_cols)))
    lines.append(", ".join(["f"] + psd.axes + cross_cols))
    for i, f in enumerate(psd.freqs_hz):
        values = [f] + [psd.auto[a][i] for a in psd.axes]
        for v in psd.cross.values():
            values += [v[i].real, v[i].imag]
        lines.append(", ".join(f"{x:.9g}" for x in values))
    return write_text_atomic(path, "\n".join(lines) + "\n")
