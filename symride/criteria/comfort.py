"""ISO 2631-1:1997 comfort: the point vibration total value at the seat surface and Annex C's reactions.

The vibration total value (8.2.3, eq. 10) combines the weighted rms of the
axes at the seat surface, ``a_v = sqrt(sum k^2 a_w^2)``, with the comfort
multiplying factors of 8.2.2: 1.0 for the three translational axes (Wk, Wd,
Wd) and, for the rotational axes (We), 0.63 m/rad about x (roll) and 0.40
m/rad about y (pitch).  The 1.4 of the x and y axes is the health factor
(7.2.3, :data:`~symride.criteria.iso2631_1997.HEALTH_FACTORS`), not the
comfort one.  Only the seat surface is modelled: the overall vibration total
value of the standard adds the seat back and the feet (8.2.3), so this is its
seat-surface part.

Annex C (C.2.3) gives the likely reactions to the overall vibration total
value in public transport as overlapping ranges: every range that holds the
value is reported (:func:`comfort_reactions`).
"""

from __future__ import annotations

import math

from .iso2631_1985 import CriterionError
from .table import Criterion, register_criterion

__all__ = [
    "COMFORT_FACTORS",
    "COMFORT_REACTIONS",
    "comfort_reactions",
    "comfort_total_value",
    "Comfort",
    "ComfortReactions",
]

#: ISO 2631-1:1997 8.2.2, seated, seat surface: multiplying factors for comfort (rotational ones in m/rad)
COMFORT_FACTORS = {"vertical": 1.0, "longitudinal": 1.0, "lateral": 1.0, "roll": 0.63, "pitch": 0.40}

#: ISO 2631-1:1997 Annex C.2.3: (lower, upper, reaction), m/s^2; the ranges overlap
COMFORT_REACTIONS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)


def comfort_reactions(a_v: float) -> list[str]:
    """Every Annex C reaction whose range holds the overall vibration total value *a_v* (m/s^2).

    The table reads "less than 0.315", "0.315 to 0.63", ..., "greater than 2": the first range is open
    at its upper end and the last at its lower end; the others include both ends.

    Examples
    --------
    >>> comfort_reactions(0.2), comfort_reactions(0.55), comfort_reactions(2.0)
    (['not uncomfortable'], ['a little uncomfortable', 'fairly uncomfortable'], ['very uncomfortable'])
    """
    if isinstance(a_v, bool) or not isinstance(a_v, (int, float)) or not (a_v >= 0 and math.isfinite(a_v)):
        raise CriterionError(f"a vibration total value is a finite number >= 0 m/s^2, got {a_v!r}")
    last = len(COMFORT_REACTIONS) - 1
    return [
        text
        for i, (lo, hi, text) in enumerate(COMFORT_REACTIONS)
        if (lo <= a_v if i < last else lo < a_v) and (a_v <= hi if 0 < i else a_v < hi)
    ]


def comfort_total_value(weighted_rms: dict[str, float]) -> float | None:
    """``sqrt(sum (k a_w)^2)`` over the axes of *weighted_rms* (ride axis -> weighted rms) with
    :data:`COMFORT_FACTORS`; None without any of those axes."""
    values = {a: v for a, v in weighted_rms.items() if a in COMFORT_FACTORS}
    if not values:
        return None
    return math.sqrt(sum((COMFORT_FACTORS[a] * v) ** 2 for a, v in values.items()))


class Comfort(Criterion):
    name = "comfort"
    title = (
        "point vibration total value at the seat surface for comfort, sqrt(sum (k a_w)^2), k = 1 "
        "(x, y, z), 0.63 m/rad (roll), 0.40 m/rad (pitch)"
    )
    source = "ISO 2631-1:1997 8.2.2-8.2.3"
    unit = "m/s^2"
    scope = "ride"
    axes = tuple(COMFORT_FACTORS)
    json_key = "comfort_total_value"

    def compute(self, q, axis):
        return comfort_total_value(dict(q.weighted_rms))


class ComfortReactions(Criterion):
    name = "comfort_reactions"
    title = "likely reactions to the vibration total value (every overlapping range that holds it)"
    source = "ISO 2631-1:1997 Annex C.2.3"
    unit = "-"
    scope = "ride"
    axes = tuple(COMFORT_FACTORS)
    numeric = False

    def compute(self, q, axis):
        a_v = comfort_total_value(dict(q.weighted_rms))
        return None if a_v is None else comfort_reactions(a_v)


for _c in (Comfort, ComfortReactions):
    register_criterion(_c)
