"""Wheel inputs from a terrain profile: delay between axles, coherence between tracks.

A vehicle crossing a terrain at speed ``v`` sees at each wheel the
elevation of its track.  The terrain is described by the spatial PSD of
one track's elevation, ``Gd(n)`` in m^3 (m^2 per cycle/m) against the
spatial frequency ``n`` in cycles/m: an ISO 8608 class (``Gd(n0) (n/n0)^-w``
with ``n0 = 0.1`` cycle/m, the class's geometric mean, over 0.011-2.83
cycles/m) or a profile file in elevation or slope units.

At speed ``v`` a track's elevation has the temporal PSD ``G(f) = Gd(f/v)/v``
(m^2/Hz).  Wheels on one track see the same profile, the rear one later by
``tau = L/v`` (``L`` the distance between the axles); wheels on two tracks
a distance ``B`` apart see profiles whose cross-spectrum is
``rho(n, B) Gd(n)``, with ``rho`` from a coherence model.  With the
wheel at longitudinal position ``x`` (forward positive), its input is the
track's profile ``x/v`` ahead in time, so the one-sided cross-spectrum of
wheels ``a`` and ``b`` (``S_ab = E[X_a conj(X_b)]``, the convention of
:class:`~symride.excitation.spectrum.PSD`) is

    S_ab(f) = rho_ab(f/v) G(f) exp(i 2 pi f (x_a - x_b) / v),

with ``rho = 1`` on the same track.  Accelerations are ``(2 pi f)^4`` times
the displacement spectra (:func:`wheel_inputs`).

Coherence models (:data:`COHERENCE_MODELS`, a name -> class table; add your
own by subclassing :class:`CoherenceModel`):

* ``"isotropic"``: the terrain is a homogeneous isotropic random surface
  (Dodds and Robson, J. Sound Vib. 31 (1973) 175-183).  For a single-track
  PSD ``Gd = C n^-w`` its two-dimensional spectrum is ``~ kappa^-(w+1)``
  and the ratio of the cross- to the auto-spectrum of parallel tracks is
  ``rho(n, B) = 2^(1-nu) / Gamma(nu) x^nu K_nu(x)``, ``nu = w/2``,
  ``x = 2 pi n B`` (``K_nu`` the modified Bessel function of the second
  kind; ``x K_1(x)`` for ``w = 2``).  Real: no phase between the tracks.
  The closed form is that of the unbounded power law, applied over the
  class's range; for a profile file ``w`` is the least-squares log-log slope
  of its ``Gd`` unless given.
* ``"none"``: the tracks are uncorrelated (``rho = 0``), as the thesis
  assumes (sect. 3.3: "the cross correlation between the pair of tracks
  ... has been neglected").
* ``"full"``: both tracks have the same profile (``rho = 1``, no roll input).

Numpy and SciPy only (special functions).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import lazy_loader
import numpy as np

from .._io import excerpt, read_user_file
from .spectrum import PSD, ExcitationError

special = lazy_loader.load("scipy.special", suppress_warning=True)  # imported on first use

__all__ = [
    "TerrainProfile",
    "CoherenceModel",
    "IsotropicCoherence",
    "UncorrelatedTracks",
    "IdenticalTracks",
    "COHERENCE_MODELS",
    "Wheel",
    "wheel_inputs",
    "read_terrain_file",
    "parse_terrain_text",
    "ISO8608_GD_N0",
    "ISO8608_N_RANGE",
    "TERRAIN_UNITS",
    "MAX_SPEED",
    "MIN_SPEED",
    "check_speed",
    "TERRAIN_N_RANGE",
    "TERRAIN_MAX_VALUE",
    "TERRAIN_MIN_VALUE",
    "TERRAIN_MAX_ROWS",
]

#: ISO 8608 class geometric means of Gd(n0), m^3, n0 = 0.1 cycle/m (class A 16e-6 ... H 262144e-6)
ISO8608_GD_N0 = {c: 2.0 ** (2 * k + 4) * 1e-6 for k, c in enumerate("ABCDEFGH")}
#: spatial frequency range of the ISO 8608 classes, cycles/m
ISO8608_N_RANGE = (0.011, 2.83)
#: units of a terrain profile file's second column -> what it holds
TERRAIN_UNITS = {"m^3": "elevation", "m^2/(cycle/m)": "elevation", "1/(cycle/m)": "slope"}
#: fastest vehicle speed accepted, m/s: 108 km/h, above the fastest tractors (JCB Fastrac, Fendt 1000 Vario:
#: 60-70 km/h on the road) and the off-road trucks and utility vehicles that ride ISO 8608 surfaces
MAX_SPEED = 30.0
#: slowest vehicle speed accepted, m/s (0.36 km/h): below it the ISO 8608 band (0.011-2.83 cycles/m) falls
#: under 0.28 Hz, below every suspension mode, and a temporal PSD Gd(f/v)/v is all outside the class's band
MIN_SPEED = 0.1


def check_speed(speed, what: str = "speed") -> float:
    """*speed* (m/s) as a float when it is a finite number from :data:`MIN_SPEED` to :data:`MAX_SPEED`.

    The one check of a vehicle speed: road and terrain excitations, ``ride_over_speed`` and the CLI's
    ``--speed`` / ``--speeds`` use it.

    Raises
    ------
    ExcitationError
        Naming *what*, the range (m/s and km/h) and the value given.

    Examples
    --------
    >>> check_speed(12 / 3.6) == 12 / 3.6
    True
    >>> check_speed(float("nan"))
    Traceback (most recent call last):
    ...
    symride.excitation.spectrum.ExcitationError: speed must be a finite number from 0.1 to 30 m/s (0.36 to 108 km/h, an off-road vehicle's range), got nan
    """
    if (
        isinstance(speed, bool)
        or not isinstance(speed, (int, float, np.floating, np.integer))
        or not (math.isfinite(speed) and MIN_SPEED <= speed <= MAX_SPEED)
    ):
        raise ExcitationError(
            f"{what} must be a finite number from {MIN_SPEED:g} to {MAX_SPEED:g} m/s "
            f"({MIN_SPEED * 3.6:g} to {MAX_SPEED * 3.6:g} km/h, an off-road vehicle's range), "
            f"got {str(speed)[:40]}"
        )
    return float(speed)


#: spatial frequencies a terrain file may hold, cycles/m (wavelengths 10 km to 1 mm)
TERRAIN_N_RANGE = (1e-4, 1e3)
#: the largest elevation PSD Gd (m^3) and slope PSD Gs (1/(cycle/m)) a terrain file may hold; positive values
#: below TERRAIN_MIN_VALUE are refused as subnormal typing or export errors (write 0 for none)
TERRAIN_MAX_VALUE = 1e6
TERRAIN_MIN_VALUE = 1e-30
#: the most data rows of a terrain file
TERRAIN_MAX_ROWS = 100_000


@dataclass(frozen=True)
class TerrainProfile:
    """The elevation PSD of one track, ``Gd(n)`` in m^3 against ``n`` in cycles/m.

    Parameters
    ----------
    n : (k,) array
        Spatial frequencies, cycles/m, strictly increasing and > 0.
    gd : (k,) array
        Elevation PSD, m^3 (m^2 per cycle/m), >= 0 and finite.
    waviness : float, optional
        Exponent ``w`` of ``Gd ~ n^-w`` used by the isotropic coherence;
        estimated from the data (least squares in log-log) when not given.
    name, provenance : str

    Examples
    --------
    >>> p = TerrainProfile.iso8608("C")
    >>> float(p.elevation([0.1])[0])
    0.000256
    """

    n: np.ndarray
    gd: np.ndarray
    waviness: float | None = None
    name: str = ""
    provenance: str = ""

    def __post_init__(self):
        n = np.asarray(self.n, dtype=float).reshape(-1)
        gd = np.asarray(self.gd, dtype=float).reshape(-1)
        problems = []
        if n.size < 2 or n.shape != gd.shape:
            problems.append(
                f"needs at least 2 spatial frequencies and one Gd per frequency, got {n.size} and {gd.size}"
            )
        elif not (np.all(np.isfinite(n)) and np.all(np.isfinite(gd))):
            problems.append("NaN or inf in the data")
        elif n[0] <= 0 or np.any(np.diff(n) <= 0):
            problems.append("spatial frequencies must be > 0 and increase strictly")
        elif np.any(gd < 0):
            problems.append(f"negative Gd at n = {n[gd < 0][:3]} cycles/m")
        w = self.waviness
        if not problems and w is None:
            ok = gd > 0
            if ok.sum() < 2:
                problems.append("fewer than two positive values: the waviness cannot be estimated")
            else:
                w = -float(np.polyfit(np.log(n[ok]), np.log(gd[ok]), 1)[0])
        if w is not None and not (0.5 <= w <= 5.0):
            problems.append(f"waviness must lie in [0.5, 5] (ISO 8608: 2), got {w:.4g}")
        if problems:
            raise ExcitationError([f"terrain profile {self.name or '(unnamed)'}: {p}" for p in problems])
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "gd", gd)
        object.__setattr__(self, "waviness", float(w))
        for arr in (n, gd):
            arr.setflags(write=False)

    @classmethod
    def iso8608(cls, road_class: str, waviness: float = 2.0, n_range: tuple = ISO8608_N_RANGE) -> TerrainProfile:
        """An ISO 8608 class (``"A"`` ... ``"H"``): ``Gd(n0) (n/n0)^-w`` at its geometric mean."""
        key = str(road_class).upper()
        if key not in ISO8608_GD_N0:
            raise ExcitationError(
                f"unknown ISO 8608 class {excerpt(str(road_class), 10)} (valid: {', '.join(ISO8608_GD_N0)})"
            )
        n = np.geomspace(n_range[0], n_range[1], 400)
        return cls(
            n,
            ISO8608_GD_N0[key] * (n / 0.1) ** -waviness,
            waviness,
            f"ISO 8608 class {key}",
            f"ISO 8608: Gd(0.1) = {ISO8608_GD_N0[key]:.6g} m^3 (class {key} geometric mean), "
            f"waviness {waviness:g}, {n_range[0]:g}-{n_range[1]:g} cycles/m",
        )

    def elevation(self, n) -> np.ndarray:
        """``Gd`` at spatial frequencies *n* (log-log interpolation; zero outside the data)."""
        n = np.asarray(n, dtype=float)
        inside = (n >= self.n[0] * (1 - 1e-12)) & (n <= self.n[-1] * (1 + 1e-12))
        nc = np.clip(n, self.n[0], self.n[-1])
        if np.all(self.gd > 0):
            out = np.exp(np.interp(np.log(nc), np.log(self.n), np.log(self.gd)))
        else:
            out = np.interp(nc, self.n, self.gd)
        return np.where(inside, out, 0.0)

    def temporal(self, f, speed: float) -> np.ndarray:
        """Temporal elevation PSD ``G(f) = Gd(f/v)/v`` (m^2/Hz) at speed *speed* (m/s)."""
        return self.elevation(np.asarray(f, dtype=float) / speed) / speed


class CoherenceModel:
    """Base class of track coherence models: the ratio of cross- to auto-spectrum of parallel tracks.

    Subclasses set ``name`` and ``description`` and implement :meth:`ratio`;
    add one to :data:`COHERENCE_MODELS` to make it selectable by name.
    """

    name = ""
    description = ""

    def ratio(self, n, separation: float, profile: TerrainProfile) -> np.ndarray:
        """``rho(n, B)``: real, in [-1, 1], 1 at zero separation."""
        raise NotImplementedError


class IsotropicCoherence(CoherenceModel):
    """Homogeneous isotropic surface (Dodds and Robson 1973): ``2^(1-nu)/Gamma(nu) x^nu K_nu(x)``."""

    name = "isotropic"
    description = "homogeneous isotropic surface (Dodds and Robson 1973), closed form for Gd ~ n^-w"

    def ratio(self, n, separation, profile):
        nu = profile.waviness / 2.0
        x = 2 * math.pi * np.asarray(n, dtype=float) * float(separation)
        out = np.ones_like(x)
        pos = x > 0
        xp = x[pos]
        # x^nu K_nu(x) with the exponentially scaled kve (no underflow of K_nu for large x)
        out[pos] = 2.0 ** (1 - nu) / math.gamma(nu) * np.exp(nu * np.log(xp) - xp) * special.kve(nu, xp)
        return out


class UncorrelatedTracks(CoherenceModel):
    """Left and right tracks uncorrelated: the thesis' assumption (sect. 3.3)."""

    name = "none"
    description = "tracks uncorrelated (the thesis' assumption, sect. 3.3)"

    def ratio(self, n, separation, profile):
        n = np.asarray(n, dtype=float)
        return np.ones_like(n) if separation == 0 else np.zeros_like(n)


class IdenticalTracks(CoherenceModel):
    """Both tracks carry the same profile: no roll input."""

    name = "full"
    description = "both tracks identical (no roll input)"

    def ratio(self, n, separation, profile):
        return np.ones_like(np.asarray(n, dtype=float))


#: coherence model name -> class
COHERENCE_MODELS: dict[str, type[CoherenceModel]] = {
    cls.name: cls for cls in (IsotropicCoherence, UncorrelatedTracks, IdenticalTracks)
}


@dataclass(frozen=True)
class Wheel:
    """A wheel's contact point: longitudinal position *x* (forward +, m) and lateral *y* (left +, m)."""

    axis: str
    x: float
    y: float


def _coherence(model: str | CoherenceModel) -> CoherenceModel:
    if isinstance(model, CoherenceModel):
        return model
    if model not in COHERENCE_MODELS:
        raise ExcitationError(
            f"unknown coherence model {excerpt(str(model), 30)} (valid: {', '.join(COHERENCE_MODELS)})"
        )
    return COHERENCE_MODELS[model]()


def wheel_inputs(
    profile: TerrainProfile,
    wheels: Sequence[Wheel],
    speed: float,
    freqs_hz,
    *,
    coherence: str | CoherenceModel = "isotropic",
    quantity: str = "acceleration",
    name: str = "",
) -> PSD:
    """Auto- and cross-spectra of the wheels' vertical inputs at *speed* (see the module notes).

    Parameters
    ----------
    profile : TerrainProfile
        One track's elevation PSD (both tracks alike).
    wheels : sequence of Wheel
        Contact points; the PSD's axes are their names (input ``zfl0`` takes
        axis ``zfl``).  Wheels with the same ``y`` share a track.
    speed : float
        m/s, from MIN_SPEED to MAX_SPEED (:func:`check_speed`).
    freqs_hz : array
        Temporal frequencies, Hz, > 0 and increasing.
    coherence : str or CoherenceModel
        Key of :data:`COHERENCE_MODELS` or a model.
    quantity : {"acceleration", "displacement"}

    Returns
    -------
    PSD
        With ``cross`` for every pair of wheels.

    Examples
    --------
    >>> wheels = [Wheel("zf", 1.0, 0.0), Wheel("zr", -1.59, 0.0)]
    >>> psd = wheel_inputs(TerrainProfile.iso8608("C"), wheels, 3.0, [1.0], quantity="displacement")
    >>> bool(np.isclose(abs(psd.cross[("zf", "zr")][0]), psd.auto["zf"][0]))
    True
    """
    speed = check_speed(speed)
    if quantity not in ("acceleration", "displacement"):
        raise ExcitationError(f"quantity must be 'acceleration' or 'displacement', got {quantity!r}")
    names = [w.axis for w in wheels]
    if not wheels or len(set(names)) != len(names):
        raise ExcitationError(f"wheels need distinct axis names, got {names}")
    model = _coherence(coherence)
    f = np.asarray(freqs_hz, dtype=float).reshape(-1)
    if f.size == 0 or np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise ExcitationError("frequencies must be > 0 and increase strictly")
    G = profile.temporal(f, speed)
    if quantity == "acceleration":
        G = G * (2 * math.pi * f) ** 4
    n = f / speed
    auto = {w.axis: G for w in wheels}
    cross = {}
    for i, a in enumerate(wheels):
        for b in wheels[i + 1 :]:
            rho = model.ratio(n, abs(a.y - b.y), profile)
            cross[(a.axis, b.axis)] = rho * G * np.exp(2j * math.pi * f * (a.x - b.x) / speed)
    unit = "(m/s^2)^2/Hz" if quantity == "acceleration" else "m^2/Hz"
    label = name or f"terrain {profile.name} at {speed * 3.6:.3g} km/h"
    return PSD(
        f,
        auto,
        {w.axis: unit for w in wheels},
        cross,
        name=label,
        description=f"{profile.name} at {speed * 3.6:.3g} km/h, wheels {', '.join(names)}, coherence "
        f"{model.name}: {model.description}",
        provenance=profile.provenance,
    )


def read_terrain_file(path: str | Path) -> TerrainProfile:
    """Read a terrain profile file: the elevation or slope PSD of one track.

    Format (text, UTF-8)::

        # symride-terrain 1
        # name: ploughed field, Silsoe
        # provenance: profilometer, 2026-04-12
        # units: cycle/m, m^3          (or 1/(cycle/m) for a slope PSD)
        n, Gd
        0.05, 2.1e-3
        ...

    A slope PSD ``Gs(n)`` (rad^2 per cycle/m) is converted with
    ``Gd = Gs / (2 pi n)^2``.  Every problem is reported with file and line.

    Bounds, checked as the file is read: spatial frequencies within
    :data:`TERRAIN_N_RANGE` (1e-4 to 1e3 cycles/m) and strictly increasing;
    values 0 or within ``TERRAIN_MIN_VALUE`` to ``TERRAIN_MAX_VALUE`` (1e-30
    to 1e6, in the file's unit); at most :data:`TERRAIN_MAX_ROWS` rows.
    """
    path = Path(path)
    text = read_user_file(path, "terrain profile file", ExcitationError)
    return parse_terrain_text(text, str(path))


def parse_terrain_text(text: str, source: str = "<string>") -> TerrainProfile:
    """Parse the text of a terrain profile file (see :func:`read_terrain_file`)."""
    header: dict[str, str] = {}
    problems: list[str] = []
    rows: list[tuple[float, float]] = []
    columns_seen = False
    for number, raw in enumerate(text.removeprefix("\ufeff").splitlines(), 1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            key, _, value = line[1:].partition(":")
            if value:
                header[key.strip().lower()] = value.strip()
            continue
        if not columns_seen:
            columns_seen = True
            cols = [c.strip() for c in line.split(",")]
            if len(cols) != 2 or cols[0] != "n":
                problems.append(
                    f"{source}:{number}: the column line must be 'n, Gd' (or 'n, Gs'), got {excerpt(line, 40)}"
                )
            continue
        cells = [c.strip() for c in line.split(",")]
        if len(cells) != 2:
            problems.append(f"{source}:{number}: expected 2 numbers, got {len(cells)}")
            continue
        if len(rows) >= TERRAIN_MAX_ROWS:
            problems.append(
                f"{source}:{number}: more than {TERRAIN_MAX_ROWS} data rows (valid: 2 to {TERRAIN_MAX_ROWS})"
            )
            break
        try:
            n_value, value = float(cells[0]), float(cells[1])
        except ValueError:
            problems.append(f"{source}:{number}: not a number in {excerpt(line, 40)}")
            continue
        problems += _row_problems(source, number, cells, n_value, value, rows[-1][0] if rows else None)
        rows.append((n_value, value))
    units = [u.strip() for u in header.get("units", "").split(",")]
    if len(units) != 2 or units[0] not in ("cycle/m", "cycles/m") or units[1] not in TERRAIN_UNITS:
        problems.append(
            f"{source}: '# units:' must be 'cycle/m, <unit>' with unit one of "
            f"{', '.join(TERRAIN_UNITS)}, got {excerpt(header.get('units', '(none)'), 40)}"
        )
    if not problems and len(rows) < 2:
        problems.append(f"{source}: {len(rows)} data row{'s' if len(rows) != 1 else ''} (valid: at least 2)")
    if problems:
        raise ExcitationError(problems)
    n = np.array([r[0] for r in rows])
    values = np.array([r[1] for r in rows])
    if TERRAIN_UNITS[units[1]] == "slope":
        with np.errstate(divide="ignore", invalid="ignore"):
            values = values / (2 * math.pi * n) ** 2
    try:
        return TerrainProfile(
            n, values, None, header.get("name", Path(source).stem), header.get("provenance", f"terrain file {source}")
        )
    except ExcitationError as exc:
        raise ExcitationError([f"{source}: {p}" for p in exc.problems]) from None


def _row_problems(
    source: str, number: int, cells: list[str], n: float, value: float, previous: float | None
) -> list[str]:
    """What is wrong with one data row ``n, value`` of a terrain file (line *number*), each naming the
    file, line, field and the valid range."""
    out = []
    lo, hi = TERRAIN_N_RANGE
    if not math.isfinite(n) or not (lo <= n <= hi):
        out.append(f"{source}:{number}: field n: {excerpt(cells[0], 30)} cycles/m is outside {lo:g} to {hi:g} cycles/m")
    elif previous is not None and math.isfinite(previous) and n <= previous:
        out.append(f"{source}:{number}: field n: {n:g} after {previous:g}: spatial frequencies must increase strictly")
    valid = f"valid: 0, or {TERRAIN_MIN_VALUE:g} to {TERRAIN_MAX_VALUE:g} in the file's unit"
    if math.isfinite(value) and value < 0:
        out.append(f"{source}:{number}: field Gd/Gs: negative Gd/Gs {excerpt(cells[1], 30)} ({valid})")
    elif not math.isfinite(value) or value > TERRAIN_MAX_VALUE or 0 < value < TERRAIN_MIN_VALUE:
        out.append(f"{source}:{number}: field Gd/Gs: {excerpt(cells[1], 30)} is out of range ({valid})")
    return out
