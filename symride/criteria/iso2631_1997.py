"""ISO 2631-1:1997 frequency weightings and evaluation values.

Weightings
----------
Each weighting is the product of analog filters (ISO 2631-1:1997 Annex A):

* band limiting: high-pass ``1/(1 + sqrt2 w1/s + (w1/s)^2)`` and low-pass
  ``1/(1 + sqrt2 s/w2 + (s/w2)^2)`` (Butterworth, Q = 1/sqrt2);
* acceleration-velocity transition ``(1 + s/w3)/(1 + s/(Q4 w4) + (s/w4)^2)``;
* upward step ``(w5/w6)^2 (1 + s/(Q5 w5) + (s/w5)^2)/(1 + s/(Q6 w6) + (s/w6)^2)``;

with the parameters of Table A.2 (:data:`WEIGHTINGS`).  They apply to PSDs
in the frequency domain (``|W|^2 S``) and to time histories as digital
filters obtained by the bilinear transform (:func:`digital_filter`); the
transform warps frequency by ``tan(pi f/fs)/(pi f/fs)``, under 1 % below
``fs/18``, so sample at least 20 times the highest frequency of interest.
The ride's simulated histories (sampled at 64 Hz, below the 100 Hz band
limit of Wk) are weighted in the frequency domain instead
(:func:`weight_in_frequency_domain`): the analog response multiplies the
discrete Fourier transform, exact at every bin up to the Nyquist frequency.

Evaluation values
-----------------
Weighted rms, vibration dose value (VDV, eq. 8), maximum transient
vibration value (MTVV, running rms over 1 s, eq. 6-7), crest factor, the
seated multiplying factors for health (x, y 1.4; z 1.0) and their vector
sum, the health guidance caution zone of Annex B, the SEAT value of ISO
10326-1 and the k-factor of the thesis' eq. 1.1-1.3 (VDI 2057).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import lazy_loader
import numpy as np

sig = lazy_loader.load("scipy.signal", suppress_warning=True)  # imported on first use (start-up time)

from .iso2631_1985 import CriterionError

__all__ = [
    "Weighting",
    "WEIGHTINGS",
    "weighting",
    "weighting_response",
    "digital_filter",
    "weight_time_history",
    "weight_in_frequency_domain",
    "weighted_rms_from_psd",
    "rms",
    "vdv",
    "estimated_vdv",
    "mtvv",
    "crest_factor",
    "HEALTH_FACTORS",
    "vector_sum",
    "health_caution_zone",
    "health_assessment",
    "seat_value",
    "k_factor",
]


@dataclass(frozen=True)
class Weighting:
    """Parameters of one ISO 2631-1 weighting (Table A.2); ``inf`` switches a section off."""

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float = math.inf
    q5: float = 1.0
    f6: float = math.inf
    q6: float = 1.0
    use: str = ""

    def transfer(self, s: np.ndarray) -> np.ndarray:
        """Complex analog response at Laplace variable(s) *s* (rad/s)."""
        w1, w2, w3, w4, w5, w6 = (2 * math.pi * f for f in (self.f1, self.f2, self.f3, self.f4, self.f5, self.f6))
        s = np.asarray(s, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            hh = 1.0 / (1 + math.sqrt(2) * w1 / s + (w1 / s) ** 2)
        hl = 1.0 / (1 + math.sqrt(2) * s / w2 + (s / w2) ** 2)
        ht = (1 + (s / w3 if math.isfinite(w3) else 0)) / (1 + s / (self.q4 * w4) + (s / w4) ** 2)
        if math.isfinite(w5):
            hs = (w5 / w6) ** 2 * (1 + s / (self.q5 * w5) + (s / w5) ** 2) / (1 + s / (self.q6 * w6) + (s / w6) ** 2)
        else:
            hs = 1.0
        out = hh * hl * ht * hs
        return np.where(s == 0, 0.0, out)

    def zpk(self) -> tuple[np.ndarray, np.ndarray, float]:
        """Analog zeros, poles (rad/s) and gain of the weighting."""
        w1, w2, w3, w4, w5, w6 = (2 * math.pi * f for f in (self.f1, self.f2, self.f3, self.f4, self.f5, self.f6))
        num = np.array([1.0, 0.0, 0.0])  # high-pass: s^2 / (s^2 + sqrt2 w1 s + w1^2)
        den = np.array([1.0, math.sqrt(2) * w1, w1**2])
        num = np.polymul(num, [w2**2])  # low-pass: w2^2 / (s^2 + sqrt2 w2 s + w2^2)
        den = np.polymul(den, [1.0, math.sqrt(2) * w2, w2**2])
        t_num = [w4**2 / w3, w4**2] if math.isfinite(w3) else [w4**2]
        num = np.polymul(num, t_num)
        den = np.polymul(den, [1.0, w4 / self.q4, w4**2])
        if math.isfinite(w5):
            num = np.polymul(num, [1.0, w5 / self.q5, w5**2])
            den = np.polymul(den, [1.0, w6 / self.q6, w6**2])
        z, p, k = sig.tf2zpk(num, den)
        return z, p, float(k)


#: ISO 2631-1:1997 Table A.2 (f1, f2 band limits; f3, f4, Q4 a-v transition; f5, Q5, f6, Q6 upward step)
WEIGHTINGS: dict[str, Weighting] = {
    w.name: w
    for w in (
        Weighting("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, "z-axis, seat surface; health, comfort"),
        Weighting("Wd", 0.4, 100.0, 2.0, 2.0, 0.63, use="x- and y-axes, seat surface; health, comfort"),
        Weighting("Wc", 0.4, 100.0, 8.0, 8.0, 0.63, use="x-axis, seat back"),
        Weighting("We", 0.4, 100.0, 1.0, 1.0, 0.63, use="rotational axes, seat surface; comfort"),
        Weighting("Wf", 0.08, 0.63, math.inf, 0.25, 0.86, 0.0625, 0.80, 0.1, 0.80, "z-axis; motion sickness"),
    )
}


def weighting(name: str) -> Weighting:
    """The weighting called *name* (``"Wk"``, ``"Wd"``, ``"Wc"``, ``"We"``, ``"Wf"``)."""
    if name not in WEIGHTINGS:
        raise CriterionError(f"unknown weighting {name!r} (valid: {', '.join(WEIGHTINGS)})")
    return WEIGHTINGS[name]


def weighting_response(name: str, freqs_hz) -> np.ndarray:
    """Complex weighting at *freqs_hz*.

    Examples
    --------
    >>> round(float(abs(weighting_response("Wk", [1.0])[0])), 3)
    0.482
    """
    return weighting(name).transfer(2j * math.pi * np.asarray(freqs_hz, dtype=float))


def digital_filter(name: str, fs: float) -> np.ndarray:
    """Second-order sections of the weighting for sampling rate *fs* (bilinear transform)."""
    if not (fs > 0 and math.isfinite(fs)):
        raise CriterionError(f"sampling rate must be > 0 Hz, got {fs}")
    w = weighting(name)
    if fs <= 2.5 * min(w.f2, 1e9):
        raise CriterionError(
            f"sampling rate {fs} Hz is too low for {name} (band limit {w.f2} Hz): use more than {2.5 * w.f2:g} Hz"
        )
    z, p, k = w.zpk()
    zd, pd, kd = sig.bilinear_zpk(z, p, k, fs)
    return sig.zpk2sos(zd, pd, kd)


def weight_time_history(name: str, x, fs: float) -> np.ndarray:
    """Weighted acceleration time history (digital filter, zero initial state)."""
    return sig.sosfilt(digital_filter(name, fs), np.asarray(x, dtype=float))


def weight_in_frequency_domain(name: str, x, fs: float) -> np.ndarray:
    """Weighted time history by the weighting's analog response applied to the discrete Fourier transform.

    ``irfft(W(f_k) rfft(x))`` with ``W`` the complex analog weighting (:meth:`Weighting.transfer`) at the
    bins ``f_k = k fs / n``: each bin's magnitude and phase are the standard's, with no frequency warping
    and no limit on *fs* (content above ``fs / 2`` is not in the history at all).  The transform treats
    *x* as one period of a periodic signal: a record that does not join up end to end gets a transient
    at both ends of the order of the weighting's impulse response (about 1 / f1: 2.5 s for Wk, 12.5 s
    for Wf).

    Examples
    --------
    A 4 Hz sine sampled at 64 Hz comes out multiplied by ``|Wk(4 Hz)|`` (0.967 in Table 3):

    >>> t = np.arange(6400) / 64.0
    >>> y = weight_in_frequency_domain("Wk", np.sin(2 * np.pi * 4 * t), 64.0)
    >>> round(float(np.max(np.abs(y))), 2)
    0.97
    """
    if not (isinstance(fs, (int, float)) and fs > 0 and math.isfinite(fs)):
        raise CriterionError(f"sampling rate must be a finite number > 0 Hz, got {fs!r}")
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 2 or not np.all(np.isfinite(x)):
        raise CriterionError(
            f"a time history is a 1-D array of at least 2 finite samples, got shape {x.shape}"
            + ("" if x.ndim != 1 or x.size < 2 else " with non-finite samples")
        )
    w = weighting_response(name, np.fft.rfftfreq(x.size, 1.0 / fs))
    return np.fft.irfft(np.fft.rfft(x) * w, x.size)


def weighted_rms_from_psd(name: str, freqs_hz, psd) -> float:
    """``sqrt(integral |W|^2 S df)`` of PSD samples, by the trapezoidal rule on their grid.

    Only as good as the samples resolve the spectrum: a model's ride is not integrated this way but
    by :mod:`symride.analysis.quadrature` on the model's response (:func:`symride.assess_ride`,
    :meth:`symride.analysis.spectra.PSDResponse.integral`), which does not depend on a grid.
    """
    f = np.asarray(freqs_hz, dtype=float)
    w2 = np.abs(weighting_response(name, f)) ** 2
    return float(math.sqrt(max(np.trapezoid(w2 * np.asarray(psd, dtype=float), f), 0.0)))


def rms(x) -> float:
    """Root mean square of a time history."""
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x**2)))


def vdv(x, fs: float) -> float:
    """Vibration dose value ``(integral a_w^4 dt)^(1/4)``, m/s^1.75 (eq. 8)."""
    x = np.asarray(x, dtype=float)
    return float((np.sum(x**4) / fs) ** 0.25)


def estimated_vdv(a_w_rms: float, seconds: float) -> float:
    """Estimated VDV ``1.4 a_w T^(1/4)`` from a weighted rms (eq. 9)."""
    return 1.4 * a_w_rms * seconds**0.25


def mtvv(x, fs: float, tau: float = 1.0) -> float:
    """Maximum of the running rms with integration time *tau* s (eq. 6-7, linear integration)."""
    x = np.asarray(x, dtype=float)
    n = max(int(round(tau * fs)), 1)
    if x.size < n:
        raise CriterionError(f"time history shorter than the MTVV integration time {tau} s")
    c = np.concatenate([[0.0], np.cumsum(x**2)])
    return float(np.sqrt(np.max(c[n:] - c[:-n]) / n))


def crest_factor(x) -> float:
    """Peak over rms of a weighted time history."""
    r = rms(x)
    return float(np.max(np.abs(x)) / r) if r > 0 else math.nan


#: seated multiplying factors for health (ISO 2631-1:1997, 7.2.2)
HEALTH_FACTORS = {"x": 1.4, "y": 1.4, "z": 1.0}


def vector_sum(values: Mapping[str, float], factors: Mapping[str, float] = HEALTH_FACTORS) -> float:
    """``sqrt(sum (k_i a_i)^2)`` over the axes present in *values*."""
    unknown = sorted(set(values) - set(factors))
    if unknown:
        raise CriterionError(f"no multiplying factor for axes {unknown} (valid: {', '.join(factors)})")
    return float(math.sqrt(sum((factors[a] * v) ** 2 for a, v in values.items())))


#: Annex B, eq. B.1 zone at 8 h (m/s^2 rms), and the VDV zone (m/s^1.75)
HGCZ_8H_RMS = (0.43, 0.87)
HGCZ_VDV = (8.5, 17.0)


def health_caution_zone(hours: float) -> tuple[float, float]:
    """Lower and upper bound of the health guidance caution zone, weighted rms, m/s^2.

    Eq. B.1 (``a_w T^(1/2)`` constant) through 0.43 and 0.87 m/s^2 at 8 h,
    i.e. about 3 and 6 m/s^2 at 10 min; defined from 10 min to 24 h.
    """
    hours = float(hours)
    if not math.isfinite(hours) or hours <= 0:
        raise CriterionError(f"exposure duration must be a positive number of hours, got {hours}")
    if not (1 / 6 - 1e-12 <= hours <= 24 + 1e-12):
        raise CriterionError(f"the health guidance caution zone is given from 10 min to 24 h, got {hours} h")
    scale = math.sqrt(8.0 / hours)
    return HGCZ_8H_RMS[0] * scale, HGCZ_8H_RMS[1] * scale


def health_assessment(a_w: float, hours: float) -> str:
    """``"below"``, ``"within"`` or ``"above"`` the caution zone for a daily exposure of *hours*."""
    lo, hi = health_caution_zone(hours)
    return "below" if a_w < lo else ("within" if a_w <= hi else "above")


def seat_value(a_w_seat: float, a_w_floor: float) -> float:
    """SEAT value (ISO 10326-1): weighted seat rms over weighted floor rms (1 = no isolation)."""
    if not a_w_floor > 0:
        raise CriterionError(f"floor weighted rms must be > 0, got {a_w_floor}")
    return a_w_seat / a_w_floor


_K_GAMMA = {"acceleration": 18.0, "velocity": 0.112, "displacement": 0.71}
_K_POWER = {"acceleration": 0, "velocity": 1, "displacement": 2}


def k_factor(value, freq_hz, quantity: str = "acceleration", f0: float = 10.0):
    """k-factor of the thesis' eq. 1.1-1.3 (VDI 2057).

    ``k = gamma f^p value / sqrt(1 + (f/f0)^2)`` with rms acceleration in
    m/s^2 (gamma 18, p 0), velocity in mm/s (0.112, 1) or displacement in mm
    (0.71, 2).

    Examples
    --------
    >>> round(float(k_factor(1.0, 0.0)), 6)
    18.0
    """
    if quantity not in _K_GAMMA:
        raise CriterionError(f"unknown quantity {quantity!r} (valid: {', '.join(_K_GAMMA)})")
    f = np.asarray(freq_hz, dtype=float)
    return _K_GAMMA[quantity] * f ** _K_POWER[quantity] * np.asarray(value, dtype=float) / np.sqrt(1 + (f / f0) ** 2)
