"""Motion sickness dose value, ISO 2631-1:1997 clause 9 and Annex D.

``MSDV_z = (integral a_w(t)^2 dt)^(1/2)`` (m/s^1.5) of the vertical
acceleration weighted by Wf (0.08-0.63 Hz band-limited, peak near 0.16 Hz;
:data:`~symride.criteria.iso2631_1997.WEIGHTINGS`).  For the stationary
ride of a daily exposure of ``T`` seconds it is ``a_w T^(1/2)`` (9.2.2 note),
``a_w`` the Wf-weighted rms the ride integrates over frequency.

ISO 2631-1 defines the MSDV for vertical (z) translation only.  symride
computes it on the ``vertical`` operator axis: in the cab models that axis
is the floor point at the seat (``operator_z = z2 - a3 theta2 + b3 phi2``
in cab5), so the vertical acceleration that cab pitch and roll produce at the
seat is in it; the angular accelerations themselves get no MSDV (the
standard gives no weighting for rotational motion sickness).  The integral
runs over the ride's frequency range: an excitation that starts above 0.08
Hz leaves out the lower part of the Wf band.
"""

from __future__ import annotations

import math

from .table import Criterion, register_criterion

__all__ = ["MotionSicknessDose"]


class MotionSicknessDose(Criterion):
    name = "msdv"
    title = (
        "motion sickness dose value of the vertical acceleration for the daily exposure, a_w(Wf) T^(1/2) "
        "(cab pitch and roll enter through the vertical acceleration they produce at the seat)"
    )
    source = "ISO 2631-1:1997 9.2 and Annex D (Wf)"
    unit = "m/s^1.5"
    axes = ("vertical",)

    def weightings(self, axis):
        return ("Wf",)

    def compute(self, q, axis):
        return q.weighted(axis, "Wf") * math.sqrt(q.seconds)


register_criterion(MotionSicknessDose)
