"""Power spectral densities of excitations: per-axis auto-spectra, optional cross-spectra.

A :class:`PSD` holds one-sided spectra (per Hz) on a strictly increasing
frequency grid for named axes (``z`` bounce, ``x`` longitudinal, ``y``
lateral, ``theta`` pitch, ``phi`` roll, or any names), with the unit of each
axis, and optionally complex cross-spectra between pairs of axes.

Interpolation
-------------
:meth:`PSD.at` evaluates the spectra on another grid: auto-spectra by
linear interpolation of ``log S`` against ``log f`` (exact for the power
laws that spectra follow), falling back to linear interpolation in a
segment where a value is zero; cross-spectra by interpolating the real
and imaginary parts of their coherency ``S_ab / sqrt(S_aa S_bb)`` linearly
in ``log f`` and scaling it by the interpolated auto-spectra, so coherence
stays at most 1 (a pure delay keeps coherence 1 only where the grid resolves
its phase: give a terrain excitation its analysis grid directly).  Outside the data's frequency
range the spectra are zero (``outside="zero"``, the default: an excitation
has no power where it was not measured), or held at the end values
(``"hold"``), or refused (``"error"``).

A model's inputs map to axes by name: input ``z0`` takes axis ``z``,
``theta0`` axis ``theta`` (the trailing ``0`` dropped); inputs without an
axis get no excitation.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .. import plotting
from .._names import did_you_mean
from ..analysis import quadrature
from ..errors import SymrideError

__all__ = [
    "ExcitationError",
    "PSD",
    "PSD_UNITS",
    "MAX_PSD",
    "MAX_FREQUENCY",
    "axis_of_input",
    "interpolate_auto",
    "interpolate_coherency",
    "undriven_inputs",
]


class ExcitationError(SymrideError, ValueError):
    """Invalid excitation data: shapes, values, units, names."""


#: the largest PSD value accepted, SI units (an acceleration PSD of 1e12 (m/s^2)^2/Hz is already far beyond any
#: vehicle; the bound keeps every integral of a response finite)
MAX_PSD = 1e12
#: the highest frequency accepted, Hz
MAX_FREQUENCY = 1e5

#: accepted PSD units -> factor to SI, and the quantity they measure
PSD_UNITS: dict[str, tuple[float, str]] = {
    "(m/s^2)^2/Hz": (1.0, "acceleration"),
    "g^2/Hz": (9.80665**2, "acceleration"),
    "(rad/s^2)^2/Hz": (1.0, "acceleration"),
    "(m/s)^2/Hz": (1.0, "velocity"),
    "(rad/s)^2/Hz": (1.0, "velocity"),
    "m^2/Hz": (1.0, "displacement"),
    "rad^2/Hz": (1.0, "displacement"),
}


def interpolate_auto(f: np.ndarray, v: np.ndarray, g) -> np.ndarray:
    """An auto-spectrum *v* tabulated on *f* (strictly increasing) at frequencies *g*: linear in
    ``log S`` against ``log f`` (exact for power laws), linear where a segment has a zero value or
    starts at 0 Hz; held at the end values outside *f*.

    Examples
    --------
    >>> interpolate_auto(np.array([1.0, 4.0]), np.array([1.0, 16.0]), [2.0]).round(12).tolist()
    [4.0]
    """
    f = np.asarray(f, dtype=float)
    v = np.asarray(v, dtype=float)
    gc = np.clip(np.asarray(g, dtype=float), f[0], f[-1])
    if f.size == 1:
        return np.full(gc.shape, float(v[0]))
    if np.all(v > 0) and f[0] > 0:
        return np.exp(np.interp(np.log(gc), np.log(f), np.log(v)))
    out = np.interp(gc, f, v)
    i = np.searchsorted(f, gc, side="right").clip(1, f.size - 1)
    lo, hi = v[i - 1], v[i]
    ok = (lo > 0) & (hi > 0) & (f[i - 1] > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (np.log(gc) - np.log(f[i - 1])) / (np.log(f[i]) - np.log(f[i - 1]))
        loglog = np.exp(np.log(lo) + t * (np.log(hi) - np.log(lo)))
    return np.where(ok, loglog, out)


def interpolate_coherency(f: np.ndarray, v: np.ndarray, g) -> np.ndarray:
    """A complex coherency *v* (cross-spectrum over the root of the auto-spectra, in the unit disc)
    tabulated on *f* at frequencies *g*: real and imaginary parts linear in ``log f`` (held outside *f*)."""
    f = np.asarray(f, dtype=float)
    x = np.log(np.maximum(f, 1e-12))
    gx = np.log(np.maximum(np.clip(np.asarray(g, dtype=float), f[0], f[-1]), 1e-12))
    return np.interp(gx, x, v.real) + 1j * np.interp(gx, x, v.imag)


def axis_of_input(name: str) -> str:
    """Axis a model input takes its excitation from (``"theta0"`` -> ``"theta"``)."""
    return name[:-1] if name.endswith("0") and len(name) > 1 else name


def undriven_inputs(excitation: str, axes: Sequence[str], inputs: Sequence[str]) -> str:
    """Why an excitation with *axes* drives none of a model's *inputs*, and how inputs are named for it.

    An input named like no axis (``zr`` without the trailing ``0``, ``z_0``,
    ``Z0``) gets the closest name this excitation drives as a suggestion.

    Examples
    --------
    >>> print(undriven_inputs("iso_tractor_class2", ["z"], ["zr"]))  # doctest: +NORMALIZE_WHITESPACE
    iso_tractor_class2 (axes z) drives none of the inputs zr: an input takes the axis its name gives
    before a trailing 0 (z0 takes axis z, theta0 axis theta), so this excitation drives an input named z0;
    did you mean z0 for zr?
    >>> print(undriven_inputs("thesis_fit", ["z"], ["y0"]))  # doctest: +NORMALIZE_WHITESPACE
    thesis_fit (axes z) drives none of the inputs y0: they take axis y, and an input takes the axis its
    name gives before a trailing 0 (z0 takes axis z, theta0 axis theta)
    """
    expected = [f"{axis}0" for axis in axes]
    rule = "an input takes the axis its name gives before a trailing 0 (z0 takes axis z, theta0 axis theta)"
    head = f"{excitation} (axes {', '.join(axes)}) drives none of the inputs {', '.join(inputs)}"
    # named like no axis: no trailing 0 (zr), or not a lowercase axis name before it (z_0, Z0)
    unnamed = [
        name for name in inputs if axis_of_input(name) == name or not re.fullmatch(r"[a-z]+", axis_of_input(name))
    ]
    if not unnamed:
        taken = list(dict.fromkeys(axis_of_input(name) for name in inputs))
        return f"{head}: they take {'axis' if len(taken) == 1 else 'axes'} {', '.join(taken)}, and {rule}"
    hint = next((f"{h[:-1]} for {name}?" for name in unnamed for h in [did_you_mean(name, expected)] if h), "")
    return f"{head}: {rule}, so this excitation drives an input named {' or '.join(expected)}{hint}"


@dataclass(frozen=True)
class PSD:
    """One-sided power spectral densities of named axes.

    Parameters
    ----------
    freqs_hz : (n,) array
        Strictly increasing, >= 0.
    auto : mapping of axis name to (n,) array
        Auto-spectra, >= 0, finite, in *units*.
    units : mapping of axis name to str
        Keys of :data:`PSD_UNITS`; values are converted to SI on construction.
    cross : mapping of (axis, axis) to (n,) complex array, optional
        Cross-spectra ``S_ab``; ``S_ba`` is its conjugate.  Coherence must
        not exceed 1.
    name, description, provenance : str

    Raises
    ------
    ExcitationError
        Every problem found: non-increasing or negative frequencies, or
        above :data:`MAX_FREQUENCY`; NaN, negative values or values above
        :data:`MAX_PSD` (SI); unknown units or axes, shape mismatches,
        coherence above 1.

    Examples
    --------
    >>> p = PSD([1.0, 2.0, 4.0], {"z": [1.0, 4.0, 16.0]}, {"z": "(m/s^2)^2/Hz"})
    >>> p.at([3.0]).auto["z"].round(6).tolist()
    [9.0]
    """

    freqs_hz: np.ndarray
    auto: Mapping[str, np.ndarray]
    units: Mapping[str, str]
    cross: Mapping[tuple[str, str], np.ndarray] = field(default_factory=dict)
    name: str = ""
    description: str = ""
    provenance: str = ""
    quantity: str = field(init=False, default="acceleration")

    def __post_init__(self):
        problems = []
        f = np.asarray(self.freqs_hz, dtype=float).reshape(-1)
        if f.size < 1:
            problems.append("no frequencies")
        elif not np.all(np.isfinite(f)):
            problems.append("frequencies contain NaN or inf")
        elif np.any(np.diff(f) <= 0):
            i = int(np.argmax(np.diff(f) <= 0))
            problems.append(f"frequencies must increase strictly: {f[i]} is followed by {f[i + 1]} (row {i + 2})")
        elif f[0] < 0:
            problems.append(f"frequencies must be >= 0, got {f[0]}")
        elif f[-1] > MAX_FREQUENCY:
            problems.append(f"frequencies must be at most {MAX_FREQUENCY:g} Hz, got {f[-1]:g}")
        auto, units, quantities = {}, {}, set()
        if not self.auto:
            problems.append("no axis")
        for axis, values in self.auto.items():
            unit = self.units.get(axis)
            if unit not in PSD_UNITS:
                problems.append(f"axis {axis!r}: unknown unit {unit!r} (valid: {', '.join(PSD_UNITS)})")
                continue
            scale, quantity = PSD_UNITS[unit]
            quantities.add(quantity)
            v = np.asarray(values, dtype=float).reshape(-1)
            if v.shape != f.shape:
                problems.append(f"axis {axis!r}: {v.size} values for {f.size} frequencies")
                continue
            if not np.all(np.isfinite(v)):
                problems.append(f"axis {axis!r}: NaN or inf at {f[~np.isfinite(v)][:3]} Hz")
            elif np.any(v < 0):
                problems.append(f"axis {axis!r}: negative PSD at {f[v < 0][:3]} Hz")
            with np.errstate(over="ignore", invalid="ignore"):
                scaled = v * scale
            if np.all(np.isfinite(v)) and not np.all(np.isfinite(scaled)):
                problems.append(
                    f"axis {axis!r}: values overflow when converted from {unit} to SI (largest {np.max(v):.3g})"
                )
            elif np.all(np.isfinite(scaled)) and np.any(scaled > MAX_PSD):
                problems.append(
                    f"axis {axis!r}: PSD {np.max(v):.3g} {unit} at {f[int(np.argmax(v))]:g} Hz is above "
                    f"the largest accepted, {MAX_PSD:g} in SI units"
                )
            auto[axis] = scaled
            units[axis] = (
                "(rad/s^2)^2/Hz"
                if unit == "(rad/s^2)^2/Hz"
                else ("(m/s^2)^2/Hz" if quantity == "acceleration" else unit)
            )
        if len(quantities) > 1:
            problems.append(f"axes mix quantities {sorted(quantities)}: one PSD holds one quantity")
        cross = {}
        for key, values in self.cross.items():
            if not (isinstance(key, tuple) and len(key) == 2):
                problems.append(f"cross-spectrum key must be a pair of axes, got {key!r}")
                continue
            a, b = key
            if a not in auto or b not in auto or a == b:
                problems.append(f"cross-spectrum {a!r}, {b!r}: needs two different axes with auto-spectra")
                continue
            v = np.asarray(values, dtype=complex).reshape(-1)
            if v.shape != f.shape or not np.all(np.isfinite(v)):
                problems.append(f"cross-spectrum {a!r}, {b!r}: wrong length or non-finite values")
                continue
            sa = np.sqrt(PSD_UNITS[self.units[a]][0] * PSD_UNITS[self.units[b]][0])
            v = v * sa
            bound = np.sqrt(auto[a] * auto[b])
            bad = np.abs(v) > bound * (1 + 1e-9) + 1e-300
            if np.any(bad):
                problems.append(f"cross-spectrum {a!r}, {b!r}: coherence above 1 at {f[bad][:3]} Hz")
            cross[(a, b)] = v
        if problems:
            raise ExcitationError([f"PSD {self.name or '(unnamed)'}: {p}" for p in problems])
        object.__setattr__(self, "freqs_hz", f)
        object.__setattr__(self, "auto", auto)
        object.__setattr__(self, "units", units)
        object.__setattr__(self, "cross", cross)
        object.__setattr__(self, "quantity", quantities.pop() if quantities else "acceleration")
        for arr in (f, *auto.values(), *cross.values()):
            arr.setflags(write=False)

    # ---------------------------------------------------------------- access
    @property
    def axes(self) -> list[str]:
        """Axis names."""
        return list(self.auto)

    @property
    def f_min(self) -> float:
        """Lowest frequency of the data, Hz."""
        return float(self.freqs_hz[0])

    @property
    def f_max(self) -> float:
        """Highest frequency of the data, Hz."""
        return float(self.freqs_hz[-1])

    def cross_spectrum(self, a: str, b: str) -> np.ndarray:
        """``S_ab`` on the data grid (zero when not given; ``S_aa`` for a == b)."""
        if a == b:
            return self.auto[a].astype(complex)
        if (a, b) in self.cross:
            return self.cross[(a, b)]
        if (b, a) in self.cross:
            return np.conj(self.cross[(b, a)])
        return np.zeros(self.freqs_hz.shape, dtype=complex)

    # ---------------------------------------------------------- interpolation
    def at(self, freqs_hz, outside: str = "zero") -> PSD:
        """The spectra on another frequency grid (see the module notes)."""
        if outside not in ("zero", "hold", "error"):
            raise ExcitationError(f"outside must be 'zero', 'hold' or 'error', got {outside!r}")
        g = np.asarray(freqs_hz, dtype=float).reshape(-1)
        f = self.freqs_hz
        inside = (g >= f[0] - 1e-12) & (g <= f[-1] + 1e-12)
        if outside == "error" and not np.all(inside):
            raise ExcitationError(f"PSD {self.name}: frequencies outside its range {f[0]:g}-{f[-1]:g} Hz")
        auto = {a: self._interp_auto(v, g, inside, outside, a) for a, v in self.auto.items()}
        cross = {}
        for (a, b), v in self.cross.items():
            # interpolate the complex coherency S_ab / sqrt(S_aa S_bb), which stays in the unit disc,
            # and scale it by the interpolated auto-spectra: coherence never exceeds 1 on the new grid
            denominator = np.sqrt(self.auto[a] * self.auto[b])
            with np.errstate(divide="ignore", invalid="ignore"):
                coherency = np.where(denominator > 0, v / denominator, 0.0)
            cross[(a, b)] = self._interp_cross(coherency, g, inside, outside) * np.sqrt(auto[a] * auto[b])
        if not (
            np.all(np.isfinite(g))
            and (g.size < 2 or np.all(np.diff(g) > 0))
            and (g.size == 0 or g[0] >= 0)
            and g.size
            and g[-1] <= MAX_FREQUENCY
        ):
            # a grid the constructor would refuse: rebuild, so its error names the problem
            return PSD(g, auto, {a: self.units[a] for a in auto}, cross, self.name, self.description, self.provenance)
        return self._derived(g, auto, cross)

    def _derived(self, freqs_hz: np.ndarray, auto: dict, cross: dict) -> PSD:
        """A PSD with this one's units, quantity and names, of spectra computed from its valid ones on a valid
        grid (interpolated: log-log between non-negative values, the cross-spectra through their coherency, so
        coherence stays at most 1) -- valid by construction, so not validated again (the validation costs
        more than the interpolation, and a design evaluation interpolates a spectrum tens of thousands of
        times)."""
        out = object.__new__(PSD)
        for name, value in (
            ("freqs_hz", freqs_hz),
            ("auto", auto),
            ("units", dict(self.units)),
            ("cross", cross),
            ("name", self.name),
            ("description", self.description),
            ("provenance", self.provenance),
            ("quantity", self.quantity),
        ):
            object.__setattr__(out, name, value)
        for arr in (freqs_hz, *auto.values(), *cross.values()):
            arr.setflags(write=False)
        return out

    @cached_property
    def _log_tables(self) -> tuple[np.ndarray, dict]:
        """``log f`` and, per axis whose values are all positive (on a grid starting above 0 Hz), ``log S``:
        the log-log interpolation's tables, computed once per PSD (a design evaluation interpolates one
        spectrum tens of thousands of times)."""
        f = self.freqs_hz
        if f.size < 2 or not f[0] > 0:
            return np.zeros(0), {}
        return np.log(f), {a: np.log(v) for a, v in self.auto.items() if np.all(v > 0)}

    def _interp_auto(self, v, g, inside, outside, axis=None):
        logf, logv = self._log_tables
        if axis in logv:
            f = self.freqs_hz
            out = np.exp(np.interp(np.log(np.clip(g, f[0], f[-1])), logf, logv[axis]))
        else:
            out = interpolate_auto(self.freqs_hz, v, g)
        if outside == "zero":
            out = np.where(inside, out, 0.0)
        return out

    def _interp_cross(self, v, g, inside, outside):
        out = interpolate_coherency(self.freqs_hz, v, g)
        if outside == "zero":
            out = np.where(inside, out, 0.0)
        return out

    def as_acceleration(self) -> PSD:
        """The same excitation as acceleration spectra: ``(2 pi f)^4`` times a displacement PSD,
        ``(2 pi f)^2`` times a velocity PSD (cross-spectra alike); itself when it is one already.

        Examples
        --------
        >>> d = PSD([1.0], {"z": [1.0]}, {"z": "m^2/Hz"}).as_acceleration()
        >>> d.units["z"], round(float(d.auto["z"][0]), 6)
        ('(m/s^2)^2/Hz', 1558.545457)
        """
        order = {"acceleration": 0, "velocity": 1, "displacement": 2}[self.quantity]
        if order == 0:
            return self
        gain = (2 * np.pi * self.freqs_hz) ** (2 * order)
        units = {
            a: "(rad/s^2)^2/Hz" if u.startswith("rad") or u.startswith("(rad") else "(m/s^2)^2/Hz"
            for a, u in self.units.items()
        }
        return PSD(
            self.freqs_hz,
            {a: v * gain for a, v in self.auto.items()},
            units,
            {k: v * gain for k, v in self.cross.items()},
            self.name,
            self.description,
            self.provenance,
        )

    # ---------------------------------------------------------------- models
    def input_matrix(self, inputs: Sequence[str], freqs_hz=None) -> np.ndarray:
        """Cross-spectral matrix ``(n_freq, m, m)`` for model inputs (see :func:`axis_of_input`).

        On the data grid, or interpolated to *freqs_hz*.
        """
        psd = self if freqs_hz is None else self.at(freqs_hz)
        axes = [axis_of_input(i) for i in inputs]
        n = psd.freqs_hz.size
        S = np.zeros((n, len(axes), len(axes)), dtype=complex)
        for i, a in enumerate(axes):
            for j, b in enumerate(axes):
                if a in psd.auto and b in psd.auto:
                    S[:, i, j] = psd.cross_spectrum(a, b)
        return S

    def mean_square(self, axis: str, f_min: float | None = None, f_max: float | None = None) -> float:
        """Integral of one auto-spectrum over the data or ``[f_min, f_max]`` (clipped to the data).

        The integral of the spectrum as :meth:`at` interpolates it (log-log between the data points,
        the function a model response sees), by adaptive Gauss-Kronrod quadrature with the data points
        as panel edges (:mod:`symride.analysis.quadrature`, relative error 1e-6), not the trapezoidal
        rule on the samples.

        Examples
        --------
        >>> p = PSD([1.0, 4.0], {"z": [1.0, 16.0]}, {"z": "(m/s^2)^2/Hz"})   # S = f^2 between the points
        >>> round(p.mean_square("z"), 9)
        21.0
        """
        if axis not in self.auto:
            raise ExcitationError(f"PSD {self.name}: no axis {axis!r} (valid: {', '.join(self.axes)})")
        f, v = self.freqs_hz, self.auto[axis]
        lo = float(f[0]) if f_min is None else max(float(f_min), float(f[0]))
        hi = float(f[-1]) if f_max is None else min(float(f_max), float(f[-1]))
        if not hi > lo:
            return 0.0
        inner = f[(f > lo) & (f < hi)]
        edges = np.unique(np.concatenate([[lo, hi], inner]))
        q = quadrature.integrate(lambda g: interpolate_auto(f, v, g), edges)
        return float(q.over()[0][0])

    def rms(self, axis: str, f_min: float | None = None, f_max: float | None = None) -> float:
        """Root mean square of one axis over the data or ``[f_min, f_max]``."""
        return float(np.sqrt(max(self.mean_square(axis, f_min, f_max), 0.0)))

    def plot(self, axes: Sequence[str] | None = None, ax=None):
        """Log-log auto-spectra; returns the figure."""
        return plotting.plot_excitation(self, list(axes or self.axes), ax=ax)

    def __repr__(self):
        return f"<PSD {self.name!r}: axes {', '.join(self.axes)}, {self.f_min:g}-{self.f_max:g} Hz>"
