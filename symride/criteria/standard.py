"""The long-standing ride criteria as table entries: weighted rms, SEAT, estimated VDV, health vector sum.

Each is ISO 2631-1:1997 (or ISO 10326-1) on the weighted rms the ride
integrates (:mod:`~symride.criteria.iso2631_1997`); their values and JSON
keys are those of earlier versions (``weighted_rms_1997``, ``seat_value``,
``vector_sum_1997``, ``vdv_estimate``, ``health_caution_zone.assessment``).
"""

from __future__ import annotations

from . import iso2631_1997 as iso97
from .axes import TRANSLATIONAL_AXES  # the ride axes the health vector sum reads (x, y, z)
from .table import Criterion, RideQuantities, register_criterion

__all__ = [
    "TRANSLATIONAL_AXES",
    "WeightedRms",
    "Seat",
    "AxisVdvEstimate",
    "VectorSum",
    "Health",
    "VdvEstimate",
    "translational",
]


def translational(q: RideQuantities) -> dict[str, float]:
    """``{ISO direction: weighted rms}`` of the translational axes of *q* (the health vector sum's)."""
    return {q.directions[a]: v for a, v in q.weighted_rms.items() if q.directions.get(a)}


class WeightedRms(Criterion):
    name = "weighted_rms"
    title = "frequency-weighted rms acceleration (Wk vertical, Wd horizontal, We rotational)"
    source = "ISO 2631-1:1997 6.4.2 and Annex A (weightings), eq. 1"
    unit = "{acc}"
    json_key = "weighted_rms_1997"

    def compute(self, q, axis):
        return q.weighted_rms[axis]


class Seat(Criterion):
    name = "seat"
    title = "SEAT: weighted rms on the seat over weighted rms on the floor (1 = no isolation)"
    source = "ISO 10326-1 (seat effective amplitude transmissibility)"
    unit = "-"
    json_key = "seat_value"
    reads_floor = True

    def compute(self, q, axis):
        floor = q.floor_weighted_rms.get(axis)
        if floor is None or not floor > 0:
            return None
        return iso97.seat_value(q.weighted_rms[axis], floor)


class AxisVdvEstimate(Criterion):
    name = "vdv"
    title = "estimated vibration dose value of the axis for the daily exposure, 1.4 a_w T^(1/4)"
    source = "ISO 2631-1:1997 6.3.2 note (eq. 9: eVDV)"
    unit = "{len}/s^1.75"
    json_key = "vdv_estimate"

    def compute(self, q, axis):
        return iso97.estimated_vdv(q.weighted_rms[axis], q.seconds)


class VectorSum(Criterion):
    name = "vector_sum"
    title = "seated health vector sum sqrt(sum (k a_w)^2), k = 1.4 (x, y), 1.0 (z)"
    source = "ISO 2631-1:1997 7.2.2-7.2.3 (health, seated; multiplying factors)"
    unit = "m/s^2"
    scope = "ride"
    axes = TRANSLATIONAL_AXES
    json_key = "vector_sum_1997"

    def compute(self, q, axis):
        values = translational(q)
        return iso97.vector_sum(values) if values else None


class Health(Criterion):
    name = "health"
    title = "below, within or above the health guidance caution zone for the daily exposure (vector sum)"
    source = "ISO 2631-1:1997 Annex B, eq. B.1"
    unit = "-"
    scope = "ride"
    axes = TRANSLATIONAL_AXES
    numeric = False

    def compute(self, q, axis):
        values = translational(q)
        return iso97.health_assessment(iso97.vector_sum(values), q.hours) if values else None


class VdvEstimate(Criterion):
    name = "vdv_estimate"
    title = "estimated vibration dose value of the vector sum for the daily exposure, 1.4 a_v T^(1/4)"
    source = "ISO 2631-1:1997 6.3.2 note (eq. 9: eVDV)"
    unit = "m/s^1.75"
    scope = "ride"
    axes = TRANSLATIONAL_AXES

    def compute(self, q, axis):
        values = translational(q)
        return iso97.estimated_vdv(iso97.vector_sum(values), q.seconds) if values else None


for _c in (WeightedRms, Seat, AxisVdvEstimate, VectorSum, Health, VdvEstimate):
    register_criterion(_c)
