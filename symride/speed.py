"""Ride over vehicle speed: one ride assessment per speed of a speed-dependent excitation.

A terrain excitation (``terrain_iso8608_*``, ``iso8608_*``) depends on the
vehicle's speed: the temporal spectrum ``Gd(f/v)/v`` moves up in frequency
and grows as the vehicle goes faster, and the delay between the axles
shrinks.  :func:`ride_over_speed` assesses the ride at each speed (ISO
2631-1:1997 weighted rms per axis, the health vector sum and its verdict,
the 1985 exposure) and returns a :class:`SpeedRide`; the numeric model is
built once and every speed reuses it.

Examples
--------
>>> from symride import load
>>> sweep = ride_over_speed(load("tractor_class2"), "terrain_iso8608_d", [1.0, 2.0, 4.0], n_freq=200)
>>> bool(sweep.weighted_rms("vertical")[2] > sweep.weighted_rms("vertical")[0])
True
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from . import plotting
from .excitation.library import EXCITATIONS
from .excitation.terrain import MAX_SPEED, MIN_SPEED, check_speed
from .model import Model
from .nonlinear.methods import SPECTRAL_METHODS, method_problem
from .ride import RideAssessment, RideError, assess_ride, parameter_values

__all__ = ["SpeedRide", "ride_over_speed", "MAX_SPEEDS", "UnknownAxisError", "check_speed"]

#: most speeds one call assesses
MAX_SPEEDS = 200


class UnknownAxisError(RideError, KeyError):
    """An axis the assessments do not have (a KeyError too, as a mapping lookup); its text is the message."""

    __str__ = Exception.__str__


@dataclass(frozen=True)
class SpeedRide:
    """Ride assessments of one model at several speeds.

    Attributes
    ----------
    model, excitation, parameter_set : str
    speeds : (k,) array
        m/s, as given.
    assessments : list of RideAssessment
        One per speed.
    """

    model: str
    excitation: str
    parameter_set: str
    speeds: np.ndarray
    assessments: list

    def weighted_rms(self, axis: str) -> np.ndarray:
        """ISO 2631-1:1997 weighted rms of *axis* at each speed (m/s^2 or rad/s^2)."""
        axes = self.assessments[0].axes
        if axis not in axes:
            raise UnknownAxisError(f"no ride axis {axis!r} (valid: {', '.join(axes)})")
        return np.array([a.axes[axis].weighted_rms for a in self.assessments])

    def head_weighted_rms(self, axis: str = "vertical") -> np.ndarray:
        """Weighted rms at the head of a biodynamic operator (``[ride] head``) along *axis*, at each speed."""
        head = self.assessments[0].head
        if axis not in head:
            raise UnknownAxisError(f"no head axis {axis!r} (the model's head axes: {', '.join(head) or 'none'})")
        return np.array([a.head[axis].weighted_rms for a in self.assessments])

    @property
    def vector_sum(self) -> np.ndarray:
        """Seated health vector sum at each speed (NaN without translational axes)."""
        return np.array([math.nan if a.vector_sum is None else a.vector_sum for a in self.assessments])

    @property
    def axes(self) -> list[str]:
        """The assessed axes."""
        return list(self.assessments[0].axes)

    def as_dict(self) -> dict:
        """The ``symride ride --speeds ... --json`` document."""
        return {
            "model": self.model,
            "excitation": self.excitation,
            "parameter_set": self.parameter_set,
            "speeds_m_s": [float(v) for v in self.speeds],
            "assessments": [a.as_dict() for a in self.assessments],
        }

    def plot(self):
        """Weighted rms per axis and the health vector sum against speed; returns the figure."""
        return plotting.plot_speed_ride(self)


#: keywords of :func:`ride_over_speed` besides the parameter values
SPEED_KEYWORDS = ("hours", "method", "n_freq", "excitation_options", "params")


def ride_over_speed(
    model: Model,
    excitation: str,
    speeds: Sequence[float],
    set: str | None = None,
    /,
    *,
    params: Mapping[str, float] | None = None,
    hours: float = 8.0,
    method: str = "auto",
    n_freq: int = 1000,
    excitation_options: Mapping | None = None,
    **overrides,
) -> SpeedRide:
    """Assess *model*'s ride under *excitation* at each of *speeds* (m/s).

    Parameters
    ----------
    model : Model
    excitation : str
        A named excitation with a ``speed`` option (``symride excitations``).
    speeds : sequence of float
        1 to :data:`MAX_SPEEDS` speeds, each from ``MIN_SPEED`` to ``MAX_SPEED`` (0.1 to 30 m/s; see
        :func:`symride.excitation.terrain.check_speed`).
    set : parameter set (default ``"nominal"``)
    params : parameter values over the set's, ``{name: value}`` (as :func:`~symride.ride.assess_ride`)
    hours, method, n_freq
        As :func:`~symride.ride.assess_ride` (``method="simulate"`` is refused:
        one integration per speed belongs in a batch study).
    excitation_options : other options of the excitation (``coherence``...)
    **overrides : parameter values as keywords: deprecated, use *params*
        (:func:`~symride.ride.parameter_values`)

    Raises
    ------
    RideError
        Unknown excitation, one without a speed option, bad speeds or method; a parameter value that
        collides with a keyword.
    """
    values = parameter_values(model, params, overrides, "ride_over_speed", SPEED_KEYWORDS)
    source = EXCITATIONS.get(excitation)
    if source is None:
        raise RideError(f"unknown excitation {excitation!r} (valid: {', '.join(EXCITATIONS)})")
    if "speed" not in source.options:
        with_speed = [n for n, s in EXCITATIONS.items() if "speed" in s.options]
        raise RideError(
            f"excitation {excitation!r} does not depend on speed (excitations that do: {', '.join(with_speed)})"
        )
    v = np.asarray(speeds, dtype=float).reshape(-1)
    if not 1 <= v.size <= MAX_SPEEDS:
        raise RideError(f"give 1 to {MAX_SPEEDS} speeds, got {v.size}")
    bad = [float(x) for x in v if not (math.isfinite(x) and MIN_SPEED <= x <= MAX_SPEED)]
    if bad:
        raise RideError(
            f"speeds must lie in [{MIN_SPEED:g}, {MAX_SPEED:g}] m/s ({MIN_SPEED * 3.6:g} to "
            f"{MAX_SPEED * 3.6:g} km/h, an off-road vehicle's range; symride.excitation.terrain."
            f"check_speed), got {bad[:5]}"
        )
    if method_problem(method, SPECTRAL_METHODS):
        raise RideError(
            f"ride_over_speed takes method {', '.join(SPECTRAL_METHODS)}, got {str(method)[:40]!r}; "
            "integrate speeds one at a time with assess_ride(..., method='simulate')"
        )
    options = dict(excitation_options or {})
    if "speed" in options:
        raise RideError("the speed is set by speeds, not by excitation_options")
    out: list[RideAssessment] = [
        assess_ride(
            model,
            excitation,
            set,
            hours=hours,
            method=method,
            n_freq=n_freq,
            excitation_options={**options, "speed": float(x)},
            params=values,
        )
        for x in v
    ]
    return SpeedRide(model.name, excitation, out[0].parameter_set, v, out)
