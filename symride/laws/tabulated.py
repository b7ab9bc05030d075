"""A measured force law: a monotone spline through a table of force against deflection (or velocity).

The table is data: a CSV file (or inline lists in the model file) with a
header naming its two columns, ``deflection,force`` for a spring-like law
(m and N; rad and N m on a rotational link) or ``velocity,force`` for a
damper (m/s and N).  The force is the piecewise-cubic Hermite interpolant of
Fritsch and Carlson (scipy's ``PchipInterpolator``): it passes through every
row, has a continuous slope, and is monotone wherever the data are, so a
measured spring that never softens between two readings does not in the
model either (a cubic spline can overshoot between points).  **Outside the
table the force is extended linearly** with the interpolant's slope at the
end row: state the measured range, and do not trust results whose
deflections leave it.

Rules for the data (every problem is reported at once, rows counted after
the header, blank lines skipped): at least
:data:`MIN_ROWS` and at most :data:`MAX_ROWS` rows, finite numbers, the first
column strictly increasing; a file of at most :data:`MAX_BYTES` bytes, UTF-8,
named relative to the model file and inside its folder.

Symbolically the force is an opaque function ``F_<link>(d)`` (or of ``d'``):
the table is measured data, not an expression, and a piecewise polynomial of
hundreds of pieces would say nothing in the model's equations; the numeric
layers own the interpolant.

* Harmonic and Gaussian: the numerical first harmonic and the Gaussian
  expectation (:mod:`symride.laws.physics`), the latter by Gauss-Legendre
  panels between the table's rows (the interpolant's kinks in curvature).
* Compiled force: a hand-written kernel (the cubic Hermite pieces with the
  PCHIP slopes, binary search), cached on disk like symride's other kernels.

Model file: ``table = { file = "seat_spring.csv" }`` (or ``table = { deflection =
[...], force = [...] }``) in a ``[[links]]`` entry.
"""

from __future__ import annotations

import csv
import functools
import hashlib
import inspect
import io
import math
from pathlib import Path

import lazy_loader
import numpy as np
import sympy as sp

from .._io import clip
from ..errors import ForceLawError
from ..symbolic.laws import ForceLaw
from .physics import LawPhysics
from .table import register_law

interpolate = lazy_loader.load("scipy.interpolate", suppress_warning=True)
_jit = lazy_loader.load("symride._jit", suppress_warning=True)

__all__ = ["TabulatedLaw", "TabulatedPhysics", "read_force_table", "MIN_ROWS", "MAX_ROWS", "MAX_BYTES", "VARIABLES"]

#: the rows a table needs at least (two make a line: use a spring), and may have at most
MIN_ROWS = 3
MAX_ROWS = 10_000
#: the largest table file read, bytes
MAX_BYTES = 1_000_000
#: the first column's name -> the variable the force depends on
VARIABLES = {"deflection": "d", "velocity": "v"}


def _check_rows(x, f, where: str) -> list[str]:
    problems = []
    if not MIN_ROWS <= len(x) <= MAX_ROWS:
        problems.append(f"{where}: needs {MIN_ROWS} to {MAX_ROWS} rows, got {len(x)}")
    if len(x) != len(f):
        problems.append(f"{where}: the columns have {len(x)} and {len(f)} values")
    for name, column in (("first", x), ("force", f)):
        bad = [i + 1 for i, value in enumerate(column) if not math.isfinite(value)]
        if bad:
            problems.append(f"{where}: the {name} column is not finite in rows {bad[:10]}")
    if not problems:
        bad = [i + 2 for i in range(len(x) - 1) if not x[i + 1] > x[i]]
        if bad:
            problems.append(f"{where}: the first column must increase strictly; it does not at rows {bad[:10]}")
    return problems


def read_force_table(text: str, where: str) -> tuple[str, tuple[float, ...], tuple[float, ...]]:
    """``(variable, x, f)`` from CSV *text* with a header ``deflection,force`` or ``velocity,force``.

    Raises :class:`~symride.errors.ForceLawError` listing every problem (*where* names the table).

    Examples
    --------
    >>> read_force_table("deflection,force\\n-0.01,-100\\n0,0\\n0.02,300\\n", "t.csv")
    ('d', (-0.01, 0.0, 0.02), (-100.0, 0.0, 300.0))
    """
    rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    if not rows:
        raise ForceLawError(f"{where}: the table is empty (it needs a header deflection,force or velocity,force)")
    header = [c.strip().lower() for c in rows[0]]
    if len(header) != 2 or header[0] not in VARIABLES or header[1] not in ("force", "torque"):
        raise ForceLawError(
            f"{where}: the header must be deflection,force or velocity,force (torque for a "
            f"rotational link), got {clip(','.join(rows[0]), 60)}"
        )
    problems, x, f = [], [], []
    for i, row in enumerate(rows[1 : MAX_ROWS + 2], start=1):
        try:
            if len(row) != 2:
                raise ValueError
            x.append(float(row[0]))
            f.append(float(row[1]))
        except ValueError:
            problems.append(f"{where}: row {i} is not two numbers: {clip(','.join(row), 60)}")
    if len(rows) - 1 > MAX_ROWS:
        problems.append(f"{where}: more than {MAX_ROWS} rows")
    problems += _check_rows(x, f, where) if not problems else []
    if problems:
        raise ForceLawError(problems)
    return VARIABLES[header[0]], tuple(x), tuple(f)


def _table_file(name, source: str) -> Path:
    if not isinstance(name, str) or not name.strip():
        raise ForceLawError(f"table file must be a file name, got {clip(repr(name), 60)}")
    if source.startswith("<"):
        raise ForceLawError(
            f"table file {clip(name, 60)!r} needs a model file to be relative to (the model is "
            "text without a file: give the table as deflection/velocity and force lists)"
        )
    folder = Path(source).resolve().parent
    path = (folder / name).resolve()
    if not path.is_relative_to(folder):
        raise ForceLawError(f"table file {clip(name, 60)!r} is outside the model file's folder {folder}")
    if not path.is_file():
        raise ForceLawError(f"table file {clip(name, 60)!r} not found in {folder}")
    if path.stat().st_size > MAX_BYTES:
        raise ForceLawError(f"table file {clip(name, 60)!r} is larger than {MAX_BYTES} bytes")
    return path


class TabulatedLaw(ForceLaw):
    """Force through a measured table (module notes): ``F_<name>(d)`` or ``F_<name>(d')``.

    Parameters
    ----------
    x, force : sequence of float
        The table: deflections (or velocities), strictly increasing, and forces.
    variable : ``"d"`` or ``"v"``
        What the first column is: the deflection or its rate.
    name : str
        The name of the opaque function in the equations.

    Examples
    --------
    >>> d, v = sp.symbols("d v")
    >>> TabulatedLaw(x=(-1.0, 0.0, 1.0), force=(-2.0, 0.0, 3.0), name="seat").force(d, v)
    F_seat(d)
    """

    kind = "table"
    options = ("file", "deflection", "velocity", "force")
    coefficients = {}

    def __init__(self, x=(), force=(), variable: str = "d", name: str = "table"):
        super().__init__()
        if variable not in ("d", "v"):
            raise ForceLawError(f"a force table's variable must be 'd' or 'v', got {clip(repr(variable), 60)}")
        try:
            self.x, self.table_force = tuple(float(a) for a in x), tuple(float(a) for a in force)
        except (TypeError, ValueError):
            raise ForceLawError(f"table {name}: the columns must be numbers") from None
        problems = _check_rows(self.x, self.table_force, f"table {name}")
        if problems:
            raise ForceLawError(problems)
        self.variable = variable
        self.name = name if name.isidentifier() else "table"
        self.options_values = {"x": self.x, "force": self.table_force, "variable": variable, "name": self.name}

    @classmethod
    def model_file_options(cls, options, *, link, source):
        """Read ``file`` (relative to the model file, inside its folder) or the inline lists."""
        where = f"link {link!r} table"
        if "file" in options:
            extra = sorted(set(options) - {"file"})
            if extra:
                raise ForceLawError(f"{where}: give a file or the lists, not both (also {extra})")
            path = _table_file(options["file"], source)
            try:
                text = path.read_text(encoding="utf-8")
            except UnicodeDecodeError:
                raise ForceLawError(f"{where}: {path.name} is not UTF-8 text") from None
            variable, x, f = read_force_table(text, f"{where} {path.name}")
        else:
            given = [k for k in VARIABLES if k in options]
            if len(given) != 1 or "force" not in options:
                raise ForceLawError(f'{where}: needs file = "...csv", or force and one of deflection, velocity')
            x, f = options[given[0]], options["force"]
            if not (isinstance(x, list) and isinstance(f, list)) or any(
                isinstance(a, bool) or not isinstance(a, (int, float)) for a in x + f
            ):
                raise ForceLawError(f"{where}: {given[0]} and force must be lists of numbers")
            variable = VARIABLES[given[0]]
        return {"x": x, "force": f, "variable": variable, "name": f"F_{link}" if link.isidentifier() else "F_table"}

    def force(self, d, v):
        return sp.Function(self.name if self.name.startswith("F_") else f"F_{self.name}")(
            d if self.variable == "d" else v
        )

    def __eq__(self, other):
        return type(self) is type(other) and self.options_values == other.options_values

    def __hash__(self):
        return hash((self.kind, self.x, self.table_force, self.variable))


def _pchip_force_py(d, v, p):  # pragma: no cover - compiled
    """The table's force: ``p = [variable (0 d, 1 v), n, x (n), f (n), slopes (n)]``; cubic Hermite pieces,
    linear beyond the ends."""
    x0 = d if p[0] == 0.0 else v
    n = int(p[1])
    ix, jf, js = 2, 2 + n, 2 + 2 * n
    if x0 <= p[ix]:
        return p[jf] + p[js] * (x0 - p[ix])
    if x0 >= p[ix + n - 1]:
        return p[jf + n - 1] + p[js + n - 1] * (x0 - p[ix + n - 1])
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if p[ix + mid] <= x0:
            lo = mid
        else:
            hi = mid
    h = p[ix + hi] - p[ix + lo]
    t = (x0 - p[ix + lo]) / h
    t2 = t * t
    t3 = t2 * t
    return (
        (2 * t3 - 3 * t2 + 1) * p[jf + lo]
        + (t3 - 2 * t2 + t) * h * p[js + lo]
        + (-2 * t3 + 3 * t2) * p[jf + hi]
        + (t3 - t2) * h * p[js + hi]
    )


#: what names the kernel's code (its source's hash): the integrators compiled around it are cached on disk
_PCHIP_SOURCE = hashlib.sha256(inspect.getsource(_pchip_force_py).encode()).hexdigest()[:16]


@functools.cache
def _pchip_force():
    return _jit.njit(nogil=True, error_model="numpy")(_pchip_force_py)


class TabulatedPhysics(LawPhysics):
    """The table's PCHIP interpolant, linear beyond its ends (module notes)."""

    def __init__(self, law, values, where=""):
        super().__init__(law, values, where)
        self._x = np.array(law.x)
        self._spline = interpolate.PchipInterpolator(self._x, np.array(law.table_force), extrapolate=False)
        self._ends = self._spline(self._x[[0, -1]]), self._spline.derivative()(self._x[[0, -1]])
        self._slopes = self._spline.derivative()(self._x)

    def value(self, x):
        """The force at *x* (deflections or velocities, as the table's first column)."""
        x = np.asarray(x, dtype=float)
        (f0, f1), (s0, s1) = self._ends
        lo, hi = self._x[0], self._x[-1]
        inside = self._spline(np.clip(x, lo, hi))
        return np.where(x < lo, f0 + s0 * (x - lo), np.where(x > hi, f1 + s1 * (x - hi), inside))

    def force(self, d, v):
        d, v = np.broadcast_arrays(np.asarray(d, dtype=float), np.asarray(v, dtype=float))
        return self.value(d if self.law.variable == "d" else v)

    def gaussian(self, sigma_d, sigma_v):
        """``E[f x] / sigma^2`` by 8-point Gauss-Legendre panels at most sigma wide, split at the table's rows,
        within 10 sigma (beyond, the Gaussian weighs less than 1e-22)."""
        sigma = max(float(sigma_d if self.law.variable == "d" else sigma_v), 1e-150)
        edges = np.unique(
            np.concatenate([np.arange(-10, 11) * sigma, self._x[(self._x > -10 * sigma) & (self._x < 10 * sigma)]])
        )
        t, wt = np.polynomial.legendre.leggauss(8)
        mid, half = (edges[1:] + edges[:-1]) / 2, (edges[1:] - edges[:-1]) / 2
        x = (mid[:, None] + half[:, None] * t[None, :]).ravel()
        w = (half[:, None] * wt[None, :]).ravel()
        pdf = np.exp(-0.5 * (x / sigma) ** 2) / (sigma * math.sqrt(2 * math.pi))
        slope = float(np.sum(w * pdf * self.value(x) * x)) / sigma**2
        return (0.0, slope) if self.law.variable == "d" else (slope, 0.0)

    @property
    def stiffness_scale(self):
        return float(np.max(np.abs(self._slopes))) if self.law.variable == "d" else 0.0

    @property
    def stiffness_bound(self):
        return self.stiffness_scale

    def kernel_params(self):
        return np.concatenate(
            [
                [0.0 if self.law.variable == "d" else 1.0, float(self._x.size)],
                self._x,
                np.array(self.law.table_force),
                self._slopes,
            ]
        )

    def compiled_force(self):
        return _pchip_force()

    def compiled_force_key(self):
        return f"{__name__}._pchip_force_py {_PCHIP_SOURCE}"


register_law(TabulatedLaw, TabulatedPhysics)
