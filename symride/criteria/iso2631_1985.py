"""ISO 2631 (1985): fatigue-decreased proficiency (FDP) boundaries and their use.

Boundaries
----------
The FDP boundary for an exposure duration is a one-third-octave rms
acceleration limit made of straight lines on log-log axes:

* vertical: slope -1/2 below 4 Hz, flat from 4 to 8 Hz, slope +1 above 8 Hz;
* horizontal: flat up to 2 Hz, slope +1 above 2 Hz;

over the band centres 1-80 Hz.  For 1, 4 and 8 h the thesis' Table III.1
(slopes and intercepts of log10 a = m log10 f + b, and of the PSD
equivalent) is authoritative and used as printed.  For the standard's other
durations (24 h, 16 h, 2.5 h, 25 min, 16 min, 1 min) the boundary is the same
shape through the flat level commonly cited for that duration.  Between
tabulated durations the flat level is interpolated linearly in
log(level) against log(duration), the standard's log-time curve drawn
through its tabulated points; durations beyond 24 h or below 1 min are
outside the standard and refused.

The exposure limit is twice the FDP boundary, the reduced-comfort boundary
the FDP boundary divided by 3.15.  The PSD equivalent of a band rms limit is
``S = a^2 / (0.23 f)`` (thesis App. III, eq. III.4).

Assessment
----------
Band rms values come from a PSD by integrating over each band (eq. 3.3);
weighting them by the old weighting (vertical ``0.5 sqrt f`` for 1-4 Hz, 1
for 4-8 Hz, ``8/f`` above; horizontal 1 for 1-2 Hz, ``2/f`` above), which is
the flat level over the boundary's shape, lets every band be compared with
the flat level.  The allowable exposure time of a response is the longest
duration whose boundary no band exceeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import SymrideError
from .bands import third_octave_bands

__all__ = [
    "CriterionError",
    "AXES",
    "BOUNDARIES",
    "DURATIONS_HOURS",
    "FLAT_LEVELS",
    "TABLE_III_1",
    "flat_level",
    "boundary_rms",
    "boundary_psd",
    "old_weighting",
    "band_rms",
    "allowable_exposure",
    "ExposureResult",
    "limits_table",
]


class CriterionError(SymrideError, ValueError):
    """Invalid criterion input: unknown axis or standard, duration out of range."""


AXES = ("vertical", "horizontal")
#: boundary name -> factor on the FDP boundary
BOUNDARIES = {"fdp": 1.0, "exposure": 2.0, "comfort": 1 / 3.15}

#: durations of the standard, hours, and flat levels (vertical 4-8 Hz, horizontal 1-2 Hz), m/s^2 rms
FLAT_LEVELS = {
    24.0: (0.14, 0.10),
    16.0: (0.212, 0.15),
    8.0: (0.315, 0.224),
    4.0: (0.53, 0.355),
    2.5: (0.71, 0.50),
    1.0: (1.18, 0.85),
    25 / 60: (1.8, 1.25),
    16 / 60: (2.12, 1.5),
    1 / 60: (2.8, 2.0),
}
DURATIONS_HOURS = tuple(sorted(FLAT_LEVELS))

#: Thesis Table III.1: (axis, hours) -> segments (f_from, f_to, m, b, psd_slope, psd_intercept);
#: log10 a = m log10 f + b (rms), log10 S = psd_slope log10 f + psd_intercept (PSD equivalent).
#: As printed.  One PSD intercept is a misprint: horizontal 4 h segment 2 reads -0.8533 where
#: 2 b - log10 0.23 = -0.8633; the PSD boundaries here follow the rms columns (eq. III.4).
TABLE_III_1 = {
    ("vertical", 1.0): (
        (1.0, 4.0, -0.5, 0.373, -2.0, 1.3843),
        (4.0, 8.0, 0.0, 0.07188, -1.0, 0.782),
        (8.0, 80.0, 1.0, -0.8312, 1.0, -1.02412),
    ),
    ("vertical", 4.0): (
        (1.0, 4.0, -0.5, 0.0253, -2.0, 0.6889),
        (4.0, 8.0, 0.0, -0.2757, -1.0, 0.08687),
        (8.0, 80.0, 1.0, -1.1788, 1.0, -1.7193),
    ),
    ("vertical", 8.0): (
        (1.0, 4.0, -0.5, -0.20, -2.0, 0.2383),
        (4.0, 8.0, 0.0, -0.5017, -1.0, -0.3651),
        (8.0, 80.0, 1.0, -1.4048, 1.0, -2.1713),
    ),
    ("horizontal", 1.0): ((1.0, 2.0, 0.0, -0.0706, -1.0, 0.497), (2.0, 80.0, 1.0, -0.3716, 1.0, -0.105)),
    ("horizontal", 4.0): ((1.0, 2.0, 0.0, -0.4498, -1.0, -0.2613), (2.0, 80.0, 1.0, -0.7508, 1.0, -0.8533)),
    ("horizontal", 8.0): ((1.0, 2.0, 0.0, -0.65, -1.0, -0.6617), (2.0, 80.0, 1.0, -0.9507, 1.0, -1.2633)),
}


def _check_axis(axis: str) -> int:
    if axis not in AXES:
        raise CriterionError(f"unknown axis {axis!r} for ISO 2631 (1985) (valid: {', '.join(AXES)})")
    return AXES.index(axis)


def _check_hours(hours: float) -> float:
    hours = float(hours)
    lo, hi = DURATIONS_HOURS[0], DURATIONS_HOURS[-1]
    if not math.isfinite(hours) or hours <= 0:
        raise CriterionError(f"exposure duration must be a positive number of hours, got {hours}")
    if not (lo - 1e-12 <= hours <= hi + 1e-12):
        raise CriterionError(f"exposure duration {hours} h is outside ISO 2631 (1985): {lo * 60:.0f} min to {hi:.0f} h")
    return hours


def flat_level(axis: str, hours: float, boundary: str = "fdp") -> float:
    """Flat level of the boundary (vertical 4-8 Hz, horizontal 1-2 Hz), m/s^2 rms.

    Between the standard's durations the level is interpolated linearly in
    log(level) over log(duration).

    Examples
    --------
    >>> flat_level("vertical", 4.0), flat_level("horizontal", 1.0)
    (0.53, 0.85)
    >>> round(flat_level("vertical", 8.0, "exposure"), 3)
    0.63
    """
    col = _check_axis(axis)
    if boundary not in BOUNDARIES:
        raise CriterionError(f"unknown boundary {boundary!r} (valid: {', '.join(BOUNDARIES)})")
    hours = _check_hours(hours)
    ts = np.log(DURATIONS_HOURS)
    levels = np.log([FLAT_LEVELS[t][col] for t in DURATIONS_HOURS])
    if hours in FLAT_LEVELS:
        level = FLAT_LEVELS[hours][col]
    else:
        level = float(np.exp(np.interp(math.log(hours), ts, levels)))
    return level * BOUNDARIES[boundary]


def _shape(axis: str, f: np.ndarray) -> np.ndarray:
    """Boundary over its flat level: 1 on the flat part."""
    if axis == "vertical":
        return np.where(f < 4.0, (f / 4.0) ** -0.5, np.where(f <= 8.0, 1.0, f / 8.0))
    return np.where(f <= 2.0, 1.0, f / 2.0)


def _table_rms(axis: str, hours: float, f: np.ndarray) -> np.ndarray:
    out = np.empty_like(f)
    for lo, hi, m, b, *_ in TABLE_III_1[(axis, hours)]:
        sel = (f >= lo) & (f <= hi)
        out[sel] = 10 ** (m * np.log10(f[sel]) + b)
    return out


def boundary_rms(axis: str, hours: float, freqs, boundary: str = "fdp") -> np.ndarray:
    """Band rms limit (m/s^2) at one-third-octave centre frequencies *freqs* (1-80 Hz).

    For 1, 4 and 8 h the FDP values come from Table III.1 as printed.
    """
    f = np.asarray(freqs, dtype=float)
    if np.any(f < 1.0 - 1e-9) or np.any(f > 80.0 + 1e-9):
        raise CriterionError("ISO 2631 (1985) boundaries are defined from 1 to 80 Hz")
    hours = _check_hours(hours)
    factor = BOUNDARIES.get(boundary)
    if factor is None:
        raise CriterionError(f"unknown boundary {boundary!r} (valid: {', '.join(BOUNDARIES)})")
    _check_axis(axis)
    if (axis, hours) in TABLE_III_1:
        return _table_rms(axis, hours, f) * factor
    return flat_level(axis, hours, boundary) * _shape(axis, f)


def boundary_psd(axis: str, hours: float, freqs, boundary: str = "fdp") -> np.ndarray:
    """PSD equivalent ``a^2 / (0.23 f)`` of the boundary, (m/s^2)^2/Hz (thesis eq. III.4)."""
    f = np.asarray(freqs, dtype=float)
    return boundary_rms(axis, hours, f, boundary) ** 2 / (0.23 * f)


def old_weighting(axis: str, freqs) -> np.ndarray:
    """The 1985 frequency weighting (eq. 3.3's WF): flat level over boundary shape.

    ``axis`` may also be ``"rotational"`` (unweighted, as the thesis does).
    """
    f = np.asarray(freqs, dtype=float)
    if axis == "rotational":
        return np.ones_like(f)
    _check_axis(axis)
    return 1.0 / _shape(axis, f)


def band_rms(freqs_hz, psd, f_min: float = 1.0, f_max: float = 80.0) -> tuple[np.ndarray, np.ndarray]:
    """One-third-octave band rms of a PSD: ``(nominal centres, rms)`` (eq. 3.3 unweighted).

    The PSD samples are integrated (trapezoidal, interpolated at the band
    edges) over each band whose centre lies in ``[f_min, f_max]``.  A band
    not fully covered by the PSD's frequency range has NaN rms.  (A model's
    ride bands are integrated on the model's response instead, independent
    of any grid: :func:`symride.assess_ride`.)
    """
    f = np.asarray(freqs_hz, dtype=float)
    s = np.asarray(psd, dtype=float)
    bands = third_octave_bands(f_min, f_max)
    out = np.full(bands["nominal"].shape, np.nan)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(f))])
    for i, (lo, hi) in enumerate(zip(bands["lower"], bands["upper"])):
        if lo < f[0] - 1e-12 or hi > f[-1] + 1e-12:
            continue
        out[i] = math.sqrt(max(np.interp(hi, f, cum) - np.interp(lo, f, cum), 0.0))
    return bands["nominal"], out


@dataclass(frozen=True)
class ExposureResult:
    """Allowable exposure of a band spectrum under one boundary.

    Attributes
    ----------
    hours : float or None
        Longest duration whose boundary no band exceeds; None when even the
        shortest (1 min) is exceeded.  ``math.inf`` when the 24 h boundary
        is not reached.
    status : {"within", "below_24h_boundary", "exceeds_1min_boundary"}
    limiting_band_hz : float
        Centre of the band closest to (or furthest over) its limit.
    worst_weighted_rms : float
        Largest weighted band rms, m/s^2.
    """

    hours: float | None
    status: str
    limiting_band_hz: float
    worst_weighted_rms: float

    def describe(self) -> str:
        """One line for reports."""
        if self.status == "exceeds_1min_boundary":
            return f"exceeds even the 1 min boundary (band {self.limiting_band_hz:g} Hz)"
        if self.status == "below_24h_boundary":
            return "below the 24 h boundary in every band"
        h = self.hours
        text = f"{h:.2f} h" if h >= 1 else f"{h * 60:.1f} min"
        return f"{text} (limited by the {self.limiting_band_hz:g} Hz band)"


def allowable_exposure(centres_hz, band_rms_values, axis: str, boundary: str = "fdp") -> ExposureResult:
    """Longest duration whose boundary no band exceeds.

    Weighted band rms values are compared with the flat level, which
    decreases with duration; the duration whose flat level equals the worst
    weighted band is found on the log-time curve.  Bands with NaN rms are
    skipped.
    """
    col = _check_axis(axis)
    if boundary not in BOUNDARIES:
        raise CriterionError(f"unknown boundary {boundary!r} (valid: {', '.join(BOUNDARIES)})")
    f = np.asarray(centres_hz, dtype=float)
    weighted = old_weighting(axis, f) * np.asarray(band_rms_values, dtype=float)
    valid = np.isfinite(weighted)
    if not np.any(valid):
        raise CriterionError("no one-third-octave band between 1 and 80 Hz is covered by the spectrum")
    k = int(np.nanargmax(np.where(valid, weighted, -np.inf)))
    worst = float(weighted[k])
    factor = BOUNDARIES[boundary]
    ts = np.array(DURATIONS_HOURS)
    levels = np.array([FLAT_LEVELS[t][col] for t in DURATIONS_HOURS]) * factor
    if worst > levels[0]:
        return ExposureResult(None, "exceeds_1min_boundary", float(f[k]), worst)
    if worst <= levels[-1]:
        return ExposureResult(math.inf, "below_24h_boundary", float(f[k]), worst)
    # levels decrease with duration: interpolate log(hours) against log(level)
    hours = float(np.exp(np.interp(math.log(worst), np.log(levels[::-1]), np.log(ts[::-1]))))
    return ExposureResult(hours, "within", float(f[k]), worst)


def limits_table(axis: str, hours: float, boundary: str = "fdp") -> dict[str, list[float]]:
    """The CLI's ``limits`` document: one-third-octave centres 1-80 Hz, rms and PSD limits."""
    centres = third_octave_bands(1.0, 80.0)["nominal"]
    rms = boundary_rms(axis, hours, centres, boundary)
    return {"center_hz": centres.tolist(), "rms_limit": rms.tolist(), "psd_limit": (rms**2 / (0.23 * centres)).tolist()}
