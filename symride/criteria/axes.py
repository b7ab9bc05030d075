"""The operator's ride axes, declared once: what each is assessed against and which excitation drives it.

A model file's ``[ride]`` section names the output of each axis it has
(``operator``, ``floor``, ``head``: :data:`~symride.modelfile.spec.RIDE_POINTS`);
the ride assessment, the design problems, the identification studies, the
sweeps' plots and the model-file checks read the axes from :data:`RIDE_AXES`.

For each axis (thesis Table II.1 for the operator's horizontal motion, which
includes the cab rotation):

* ``criterion``: the ISO 2631 (1985) boundary it is held against,
  ``vertical`` or ``horizontal``, or ``rotational`` (no 1985 boundary; the
  thesis assesses the rotations unweighted);
* ``weighting``: the ISO 2631-1:1997 frequency weighting of its weighted rms
  (Wk vertical, Wd horizontal, We rotational);
* ``health_axis``: its axis in the seated health vector sum (``x``, ``y``,
  ``z`` with factors 1.4, 1.4, 1.0), ``None`` for a rotation;
* ``excitation_axis``: the excitation axis of the floor motion along it
  (``z``, ``x``, ``y``, ``theta`` pitch, ``phi`` roll: an input ``z0`` takes
  axis ``z``, :func:`~symride.excitation.spectrum.axis_of_input`).

No numpy here: the model-file layer (SymPy only) reads the names.
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = [
    "RideAxis",
    "RIDE_AXES",
    "RIDE_AXIS_NAMES",
    "TRANSLATIONAL_AXES",
    "EXCITATION_AXES",
    "ROTATIONAL_EXCITATION_AXES",
    "is_rotational",
]


class RideAxis(NamedTuple):
    """What one ride axis is assessed against (see the module notes); a tuple
    ``(criterion, weighting, health_axis, excitation_axis)``."""

    criterion: str
    weighting: str
    health_axis: str | None
    excitation_axis: str


#: ride axis -> :class:`RideAxis`
RIDE_AXES = {
    "vertical": RideAxis("vertical", "Wk", "z", "z"),
    "longitudinal": RideAxis("horizontal", "Wd", "x", "x"),
    "lateral": RideAxis("horizontal", "Wd", "y", "y"),
    "pitch": RideAxis("rotational", "We", None, "theta"),
    "roll": RideAxis("rotational", "We", None, "phi"),
}
#: the ride axes a model file's [ride] section may name
RIDE_AXIS_NAMES = tuple(RIDE_AXES)
#: the axes with an ISO 2631 (1985) boundary and a health factor (the translations)
TRANSLATIONAL_AXES = tuple(a for a, x in RIDE_AXES.items() if x.criterion != "rotational")
#: the floor excitation's axes, in the ride axes' order (a five-axis cab-floor spectrum's)
EXCITATION_AXES = tuple(x.excitation_axis for x in RIDE_AXES.values())
#: the excitation axes that are rotations (their spectra in (rad/s^2)^2/Hz)
ROTATIONAL_EXCITATION_AXES = tuple(x.excitation_axis for x in RIDE_AXES.values() if x.criterion == "rotational")


def is_rotational(axis: str) -> bool:
    """Whether *axis* is a rotation (its acceleration in rad/s^2; no 1985 boundary).

    Examples
    --------
    >>> is_rotational("roll"), is_rotational("lateral")
    (True, False)
    """
    return RIDE_AXES[axis].criterion == "rotational"
