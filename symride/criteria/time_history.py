"""Criteria of the simulated weighted acceleration (``method="simulate"``): VDV, MTVV and crest factor.

The operator's acceleration time history of each axis is weighted in the
frequency domain by the axis' ISO 2631-1 weighting (Wk, Wd, We;
:func:`~symride.criteria.iso2631_1997.weight_in_frequency_domain`: the analog
response at every bin of the record's Fourier transform), then:

* ``vdv_history``: the vibration dose value ``(integral a_w^4 dt)^(1/4)``
  (ISO 2631-1:1997 6.3.2, eq. 8) of the simulated record, for the daily
  exposure: a day of ``T / T_sim`` repetitions of the record has
  ``VDV = VDV_sim (T / T_sim)^(1/4)`` (6.3.2: ``(sum VDV_i^4)^(1/4)``).
  ``vdv`` (and the ride's ``vdv_estimate``) is the rms-based estimate
  ``1.4 a_w T^(1/4)``; for Gaussian motion (``E a^4 = 3 sigma^4``) the
  true one is ``3^(1/4) a_w T^(1/4) = 1.316 a_w T^(1/4)``, 6 % below the
  estimate;
* ``mtvv``: the maximum transient vibration value, the largest running rms
  over 1 s (6.3.1, eq. 6, linear integration);
* ``crest_factor``: the largest magnitude of the weighted record over its
  rms (6.2.1); the standard's basic (rms) method suffices below 9.

None under the other methods (they have no time history).
"""

from __future__ import annotations

from . import iso2631_1997 as iso97
from .table import Criterion, register_criterion

__all__ = ["VdvHistory", "Mtvv", "CrestFactor"]


class VdvHistory(Criterion):
    name = "vdv_history"
    title = "vibration dose value of the simulated weighted acceleration, for the daily exposure"
    source = "ISO 2631-1:1997 6.3.2, eq. 8"
    unit = "{len}/s^1.75"
    needs = frozenset({"history"})

    def compute(self, q, axis):
        y = q.weighted_history(axis)
        return iso97.vdv(y, q.fs) * (q.seconds / q.history_seconds) ** 0.25


class Mtvv(Criterion):
    name = "mtvv"
    title = "maximum transient vibration value: the largest 1 s running rms of the weighted acceleration"
    source = "ISO 2631-1:1997 6.3.1, eq. 6"
    unit = "{acc}"
    needs = frozenset({"history"})

    def compute(self, q, axis):
        return iso97.mtvv(q.weighted_history(axis), q.fs, 1.0)


class CrestFactor(Criterion):
    name = "crest_factor"
    title = "crest factor: peak over rms of the weighted acceleration"
    source = "ISO 2631-1:1997 6.2.1"
    unit = "-"
    needs = frozenset({"history"})

    def compute(self, q, axis):
        return iso97.crest_factor(q.weighted_history(axis))


for _c in (VdvHistory, Mtvv, CrestFactor):
    register_criterion(_c)
