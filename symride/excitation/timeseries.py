"""Time histories from spectra (thesis App. IV) and spectra back from time histories.

Sine series
-----------
:func:`sine_series` represents a PSD by ``N`` harmonics (eq. IV.2),
``x(t) = sum a_i cos(2 pi f_i t + phi_i)``, at the mid-points ``f_i`` of
``N`` bands of width ``df`` and with ``a_i = sqrt(2 S(f_i) df)``, so the mean
square is ``sum S(f_i) df``, the midpoint integral of the PSD.  Phases are
uniform random from a seeded generator.  Several axes with cross-spectra
are made coherent through a factorisation ``S(f_i) = L L^H`` of the
cross-spectral matrix: ``x_j = sum_i sum_k sqrt(2 df) |L_jk| cos(2 pi f_i t
+ arg L_jk + phi_ik)``.

The spacing must be fine enough for the system excited by the series: its
half-power bandwidth ``2 zeta f_n`` must hold more than one harmonic, which
is what the thesis asks by "successive frequencies have overlapping
half-power points"; :func:`half_power_spacing` gives that bound.

The series is periodic with period ``1/gcd`` of its frequencies (``2/df``
when ``f_min`` is a multiple of ``df``); a Welch estimate over a longer
record sees lines, not a continuum, so keep records within one period or
use a fine spacing.

Welch
-----
:func:`welch` estimates one-sided PSDs back (Hann window, 50 % overlap,
mean removed; :func:`scipy.signal.welch`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import lazy_loader
import numpy as np

sig = lazy_loader.load("scipy.signal", suppress_warning=True)  # imported on first use (start-up time)

from .spectrum import PSD, ExcitationError

__all__ = [
    "SineSeries",
    "TimeHistory",
    "half_power_spacing",
    "rms_spectrum",
    "rms_half_power_spacing",
    "sine_series",
    "welch",
]

#: ratio of a third-octave band's edges to its centre (the bands of the thesis' rms spectra, Figs. 3.9-3.11)
THIRD_OCTAVE_HALF = 2 ** (1 / 6)


def half_power_spacing(f_n: float, zeta: float) -> float:
    """Largest harmonic spacing that still puts two harmonics in a resonance's half-power band.

    The half-power (-3 dB) bandwidth of a mode is ``2 zeta f_n``; spacing the
    harmonics at half of it keeps the half-power points of successive
    harmonics' responses overlapping.

    Examples
    --------
    >>> half_power_spacing(1.2, 0.05)
    0.06
    """
    if not (f_n > 0 and zeta > 0):
        raise ExcitationError(f"need f_n > 0 and zeta > 0, got {f_n}, {zeta}")
    return round(zeta * f_n, 15)


def rms_spectrum(freqs_hz, density) -> tuple[np.ndarray, np.ndarray]:
    """The third-octave rms spectrum of a PSD, as a continuous function of the band centre.

    ``a(fc)^2 = integral of S over [fc / 2^(1/6), fc 2^(1/6)]`` (the band rms of Figs. 3.9-3.11,
    unweighted), from the trapezoidal cumulative integral of *density* over *freqs_hz*, at every
    sample ``fc`` whose band lies inside the samples' range.

    Returns
    -------
    (centres, a2) : arrays of the band centres (Hz) and the band mean squares ``a^2``.

    Raises
    ------
    ExcitationError
        Fewer than 3 samples, frequencies not positive and increasing, a negative or non-finite density,
        or a range narrower than one third-octave band.
    """
    f = np.asarray(freqs_hz, dtype=float).reshape(-1)
    S = np.asarray(density, dtype=float).reshape(-1)
    problems = []
    if f.size < 3 or S.shape != f.shape:
        problems.append(f"need at least 3 frequencies and one density per frequency, got {f.size} and {S.size}")
    elif not (np.all(np.isfinite(f)) and f[0] > 0 and np.all(np.diff(f) > 0)):
        problems.append("frequencies must be finite, > 0 Hz and increasing")
    elif not (np.all(np.isfinite(S)) and np.all(S >= 0)):
        problems.append("the density must be finite and >= 0")
    if problems:
        raise ExcitationError(problems)
    r = THIRD_OCTAVE_HALF
    inside = (f / r >= f[0]) & (f * r <= f[-1])
    if inside.sum() < 3:
        raise ExcitationError(f"the spectrum covers {f[0]:g}-{f[-1]:g} Hz: too narrow for third-octave bands")
    C = np.concatenate([[0.0], np.cumsum(0.5 * (S[1:] + S[:-1]) * np.diff(f))])
    fc = f[inside]
    return fc, np.interp(fc * r, f, C) - np.interp(fc / r, f, C)


def rms_half_power_spacing(freqs_hz, density) -> float:
    """Harmonic spacing of App. IV: successive harmonics with overlapping half-power points.

    The thesis fixes the spacing of its harmonics (the sine series of eq. IV.2, and the harmonics of
    the frequency-dependent linearization, eq. 4.32-4.34) only by "the frequencies f_i must have a
    spacing such that the successive frequencies have overlapping half-power points", read on the rms
    spectra of Figs. 3.9-3.11.  Eq. IV.1's cumulative rms has no peaks, so the half-power points are
    read on the third-octave rms spectrum (:func:`rms_spectrum`): for every peak of ``a^2`` that falls
    to half its value on both sides before rising above it, the half-power band ``[f1, f2]`` where
    ``a^2 >= a_peak^2 / 2`` (crossings interpolated linearly).  The spacing is half of the narrowest
    such band, so that each band holds at least two harmonics (as :func:`half_power_spacing` does for
    a mode's ``2 zeta f_n``).

    Raises
    ------
    ExcitationError
        Invalid samples (see :func:`rms_spectrum`), or an rms spectrum with no peak that has both
        half-power points inside the range.

    Examples
    --------
    A band-limited white PSD, 1 on 2-3 Hz: its rms spectrum peaks at 3 / 2^(1/6) and falls to half at
    2.3095 / 2^(1/6) and 2^(1/6) (3 - 0.3095), a band of 0.9625 Hz:

    >>> f = np.linspace(0.5, 8.0, 150001)
    >>> round(rms_half_power_spacing(f, ((f >= 2) & (f <= 3)).astype(float)), 3)
    0.481
    """
    fc, a2 = rms_spectrum(freqs_hz, density)
    widths = []
    for i in range(1, fc.size - 1):
        if not (a2[i] > a2[i - 1] and a2[i] >= a2[i + 1]):
            continue
        half = a2[i] / 2
        edges = []
        for step in (-1, 1):
            j = i
            while 0 <= j + step < fc.size and a2[j + step] > half and a2[j + step] <= a2[i]:
                j += step
            k = j + step
            if not (0 <= k < fc.size) or a2[k] > a2[i]:
                break  # a shoulder of a higher peak, or the range ends first
            edges.append(float(np.interp(half, [a2[k], a2[j]], [fc[k], fc[j]])))
        if len(edges) == 2:
            widths.append(edges[1] - edges[0])
    if not widths:
        raise ExcitationError(
            "the rms spectrum has no peak with both half-power points inside "
            f"{fc[0]:g}-{fc[-1]:g} Hz (band centres): no spacing follows from App. IV's rule"
        )
    return min(widths) / 2


@dataclass(frozen=True)
class SineSeries:
    """A multi-axis sine series: ``x_j(t) = sum_i sum_k A[i, j, k] cos(2 pi f_i t + P[i, j, k])``.

    Attributes
    ----------
    freqs_hz : (N,) array
    amplitudes, phases : (N, m, m) arrays
        ``A[i, j, k]`` amplitude and ``P[i, j, k]`` phase (rad) of the k-th
        independent component in axis j at frequency i.
    axes : list of str
    quantity : str
        What the series represents (``"acceleration"``).
    seed : int
    """

    freqs_hz: np.ndarray
    amplitudes: np.ndarray
    phases: np.ndarray
    axes: list
    quantity: str
    seed: int

    def evaluate(self, t, derivative: int = 0) -> dict[str, np.ndarray]:
        """Each axis at times *t*; ``derivative=-1`` and ``-2`` integrate analytically.

        For an acceleration series, ``-1`` gives the velocity and ``-2`` the
        displacement of zero mean (each harmonic integrated exactly).
        """
        if derivative not in (0, -1, -2, 1):
            raise ValueError(f"derivative must be 1, 0, -1 or -2, got {derivative}")
        t = np.asarray(t, dtype=float).reshape(-1)
        w = 2 * math.pi * self.freqs_hz
        amp = self.amplitudes * (w[:, None, None] ** derivative)
        shift = derivative * math.pi / 2
        out = {a: np.zeros(t.size) for a in self.axes}
        chunk = max(1, 2_000_000 // max(w.size, 1))
        for j, axis in enumerate(self.axes):
            comps = [
                (amp[:, j, k], self.phases[:, j, k] + shift) for k in range(len(self.axes)) if np.any(amp[:, j, k] != 0)
            ]
            for start in range(0, t.size, chunk):
                tt = t[start : start + chunk, None]
                acc = np.zeros(tt.shape[0])
                for a, p in comps:
                    acc += np.cos(tt * w[None, :] + p[None, :]) @ a
                out[axis][start : start + chunk] = acc
        return out

    def sample(self, fs: float, duration: float, derivative: int = 0) -> TimeHistory:
        """The series sampled at *fs* for *duration* seconds, as a :class:`TimeHistory`.

        When every harmonic is a whole number of cycles over a period that
        is a whole number of samples (the default construction with
        ``f_min`` a multiple of ``df`` has period ``2/df``), one period is
        built by an inverse FFT and repeated; otherwise the harmonics are
        summed directly.  Both give the same samples.
        """
        if not (fs > 0 and duration > 0):
            raise ExcitationError(f"need fs > 0 and duration > 0, got {fs}, {duration}")
        n = int(round(fs * duration))
        period = self._period()
        n_period = int(round(period * fs)) if period else 0
        w = 2 * math.pi * self.freqs_hz
        k = self.freqs_hz * period if period else None
        on_grid = (
            bool(period)
            and abs(period * fs - n_period) < 1e-6 * n_period
            and np.all(np.abs(k - np.round(k)) < 1e-6)
            and np.max(k) < n_period / 2
        )
        if not on_grid:
            return TimeHistory(
                fs, self.evaluate(np.arange(n) / fs, derivative), self._quantity(derivative), series=self
            )
        kk = np.round(k).astype(int)
        amp = self.amplitudes * (w[:, None, None] ** derivative)
        shift = derivative * math.pi / 2
        out = {}
        for j, axis in enumerate(self.axes):
            Y = np.zeros(n_period // 2 + 1, dtype=complex)
            np.add.at(Y, kk, (amp[:, j, :] * np.exp(1j * (self.phases[:, j, :] + shift))).sum(axis=1))
            one = np.fft.irfft(Y * (n_period / 2), n=n_period)
            out[axis] = np.tile(one, -(-n // n_period))[:n]
        return TimeHistory(fs, out, self._quantity(derivative), series=self)

    def _period(self) -> float:
        """Common period of the harmonics when they lie on a grid ``(m + 1/2) df``, else 0."""
        if self.freqs_hz.size == 1:
            return 1.0 / self.freqs_hz[0] if self.freqs_hz[0] > 0 else 0.0
        df = float(self.freqs_hz[1] - self.freqs_hz[0])
        if df <= 0 or not np.allclose(np.diff(self.freqs_hz), df, rtol=1e-9, atol=0):
            return 0.0
        return 2.0 / df

    def _quantity(self, derivative: int) -> str:
        order = {"acceleration": 2, "velocity": 1, "displacement": 0}.get(self.quantity, 2) + derivative
        return {2: "acceleration", 1: "velocity", 0: "displacement"}.get(order, self.quantity)

    def mean_square(self) -> dict[str, float]:
        """Exact mean square of each axis (``sum A^2 / 2``)."""
        return {a: float(np.sum(self.amplitudes[:, j, :] ** 2) / 2) for j, a in enumerate(self.axes)}


@dataclass(frozen=True)
class TimeHistory:
    """Sampled signals of named axes.

    Attributes
    ----------
    fs : float
        Sampling rate, Hz.
    signals : dict of axis name to (n,) array
    quantity : str
    name : str
    series : SineSeries or None
        The sine series the history was drawn from, when it was.
    """

    fs: float
    signals: dict
    quantity: str = "acceleration"
    name: str = ""
    series: SineSeries | None = None

    @property
    def t(self) -> np.ndarray:
        """Sample times, s."""
        n = next(iter(self.signals.values())).size
        return np.arange(n) / self.fs

    @property
    def duration(self) -> float:
        """Record length, s."""
        return self.t.size / self.fs

    def rms(self, axis: str) -> float:
        """Root mean square of one axis."""
        x = self.signals[axis]
        return float(np.sqrt(np.mean(x**2)))

    def welch(self, nperseg: int | None = None, axes: Sequence[str] | None = None, window: str = "hann") -> PSD:
        """Welch PSD estimate of the axes (see :func:`welch`)."""
        return welch(self, nperseg=nperseg, axes=axes, window=window)


def sine_series(
    psd: PSD,
    *,
    f_min: float | None = None,
    f_max: float | None = None,
    df: float | None = None,
    n_sines: int | None = None,
    axes: Sequence[str] | None = None,
    seed: int = 0,
) -> SineSeries:
    """Sine-series representation of *psd* (see the module notes).

    Parameters
    ----------
    psd : PSD
    f_min, f_max : float
        Frequency range represented (default: the PSD's range).
    df : float
        Harmonic spacing; or give *n_sines*.
    n_sines : int
        Number of harmonics over the range (default 200 when *df* is not given).
    axes : sequence of str
        Names of the axes (default: all).
    seed : int
        Seed of the phase generator (``numpy.random.default_rng``).
    """
    axes = list(axes or psd.axes)
    unknown = [a for a in axes if a not in psd.auto]
    if unknown:
        raise ExcitationError(f"PSD {psd.name} has no axes {unknown} (valid: {', '.join(psd.axes)})")
    lo = psd.f_min if f_min is None else float(f_min)
    hi = psd.f_max if f_max is None else float(f_max)
    if not (0 <= lo < hi):
        raise ExcitationError(f"need 0 <= f_min < f_max, got {lo}, {hi}")
    if df is None:
        n = 200 if n_sines is None else int(n_sines)
        if n < 1:
            raise ExcitationError(f"n_sines must be >= 1, got {n}")
        df = (hi - lo) / n
    else:
        if not df > 0:
            raise ExcitationError(f"df must be > 0, got {df}")
        n = max(1, int(round((hi - lo) / df)))
    f = lo + (np.arange(n) + 0.5) * df
    S = psd.input_matrix([a + "0" for a in axes], f)  # (n, m, m) on the harmonics
    m = len(axes)
    L = np.zeros((n, m, m), dtype=complex)
    coupled = any(a in axes and b in axes for a, b in psd.cross)
    if not coupled:  # uncorrelated axes: one independent component each
        idx = np.arange(m)
        L[:, idx, idx] = np.sqrt(np.clip(S[:, idx, idx].real, 0.0, None))
    else:
        for i in range(n):
            vals, vecs = np.linalg.eigh(S[i])
            L[i] = vecs * np.sqrt(np.clip(vals, 0.0, None))[None, :]
    rng = np.random.default_rng(seed)
    phi = rng.uniform(0.0, 2 * math.pi, size=(n, m))  # one phase per frequency and component
    amplitudes = math.sqrt(2 * df) * np.abs(L)
    phases = np.angle(L) + phi[:, None, :]
    return SineSeries(f, amplitudes, phases, axes, psd.quantity, seed)


def welch(
    history: TimeHistory, nperseg: int | None = None, axes: Sequence[str] | None = None, window: str = "hann"
) -> PSD:
    """Welch estimates of the auto- and cross-spectra of a time history.

    *window* (default Hann), 50 % overlap, mean removed; *nperseg* defaults
    to a fifth of the record (rounded down to a power of two).  With
    ``window="boxcar"`` and one segment this is the periodogram, whose
    integral is the record's variance exactly (Parseval).

    Parameters
    ----------
    history : TimeHistory
        The record.
    nperseg : int, optional
        Samples per segment.
    axes : sequence of str, optional
        The axes to estimate (default: all).
    window : str
        The window (a :func:`scipy.signal.get_window` name).
    """
    axes = list(axes or history.signals)
    n = next(iter(history.signals.values())).size
    if nperseg is None:
        nperseg = 2 ** int(math.floor(math.log2(max(n // 5, 16))))
    if not (16 <= nperseg <= n):
        raise ExcitationError(f"nperseg must lie between 16 and the record length {n}, got {nperseg}")
    auto, cross = {}, {}
    f = None
    for a in axes:
        f, p = sig.welch(
            history.signals[a],
            fs=history.fs,
            window=window,
            nperseg=nperseg,
            noverlap=nperseg // 2,
            detrend="constant",
            scaling="density",
        )
        auto[a] = p
    for i, a in enumerate(axes):
        for b in axes[i + 1 :]:
            _, p = sig.csd(
                history.signals[a],
                history.signals[b],
                fs=history.fs,
                window=window,
                nperseg=nperseg,
                noverlap=nperseg // 2,
                detrend="constant",
                scaling="density",
            )
            cross[(a, b)] = np.conj(p)  # scipy's csd is E[conj(X_a) X_b]; S_ab = E[X_a conj(X_b)]
    unit = {"acceleration": "(m/s^2)^2/Hz", "velocity": "(m/s)^2/Hz", "displacement": "m^2/Hz"}[history.quantity]
    return PSD(
        f,
        auto,
        {a: unit for a in axes},
        cross,
        name=f"welch({history.name})",
        description=f"Welch estimate, {nperseg} samples per segment",
    )
