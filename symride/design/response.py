"""A design's responses as functions of frequency: true maxima and converged integrals, not grid samples.

A design problem's objective and constraints read maxima over frequency (a peak
PSD, eq. 6.5, 6.7, 6.11, 6.14; a PSD at every frequency below its cap, eq. 6.2,
6.4, 6.6, 6.8, 6.10, 6.12-6.13, 6.15-6.16, 6.18) and integrals over frequency
(rms travel, weighted rms).  :class:`DesignResponse` holds the (linearized)
model and the excitation as a function of frequency
(:func:`~symride.excitation.library.excitation_spectrum`) and gives

* :meth:`~DesignResponse.maximum`: the maximum of the continuous PSD over a band,
  by :func:`symride.analysis.peaks.band_maximum` seeded with the caller's grid,
  refined around every damped natural frequency of the model and the input's
  breakpoints, with the near-undamped mode it sits on (if any);
* :meth:`~DesignResponse.integrals`: mean squares by adaptive Gauss-Kronrod
  quadrature (:mod:`symride.analysis.quadrature`) on panels clustered at the
  model's resonances and split at the input's breakpoints, with their error
  estimate;
* :meth:`~DesignResponse.psd`: a PSD at given frequencies (the rss objective's
  fixed frequencies, eq. 6.1).

So a design's numbers do not depend on the analysis grid: a lightly damped mode
(the roll isolator's, damping ratio ~2e-4) is found, not sampled on its flank.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Sequence

import numpy as np

from ..analysis import quadrature
from ..analysis.frequency import scale_to
from ..analysis.peaks import BandMaximum, band_maximum
from ..analysis.spectra import output_auto_psd
from ..excitation.spectrum import PSD, axis_of_input
from ..numeric import MODAL_BASES
from ..ride import ride_mean_squares

__all__ = ["DesignResponse", "InputSpectrum", "MemoInputs", "excitation_maximum", "input_axes_psd"]

#: fixed frequency grids whose input matrices an :class:`InputSpectrum` or :class:`MemoInputs` keeps
MEMO_GRIDS = 8

#: a mode damped at most this (damping ratio) is undamped: its PSD peak is infinite
UNDAMPED = 1e-12


def input_axes_psd(psd: PSD, inputs: Sequence[str]) -> PSD:
    """*psd* with only the axes *inputs* take (:func:`~symride.excitation.spectrum.axis_of_input`) and their
    cross-spectra: the same numbers for those inputs (each axis is interpolated on its own, a cross-spectrum
    from its two axes), without interpolating the others (a five-axis cab-floor spectrum under a one-input
    seat).  *psd* itself when it holds none of them (its input matrix is then zero either way).

    Examples
    --------
    >>> p = PSD([1.0, 2.0], {"z": [1.0, 4.0], "x": [2.0, 2.0]}, {"z": "(m/s^2)^2/Hz", "x": "(m/s^2)^2/Hz"})
    >>> input_axes_psd(p, ["z0"]).axes, bool(np.all(input_axes_psd(p, ["z0"]).input_matrix(["z0"], [1.5])
    ...                                            == p.input_matrix(["z0"], [1.5])))
    (['z'], True)
    """
    axes = {axis_of_input(i) for i in inputs}
    keep = [a for a in psd.axes if a in axes]
    if not keep or len(keep) == len(psd.axes):
        return psd
    return PSD(
        psd.freqs_hz,
        {a: psd.auto[a] for a in keep},
        {a: psd.units[a] for a in keep},
        {k: v for k, v in psd.cross.items() if k[0] in axes and k[1] in axes},
        psd.name,
        psd.description,
        psd.provenance,
    )


class _Memo:
    """Input matrices at the last :data:`MEMO_GRIDS` frequency grids asked for (read-only arrays; the lookups
    take a lock, the value is built outside it)."""

    def __init__(self):
        self._grids: OrderedDict = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key, build):
        with self._lock:
            if key in self._grids:
                self._grids.move_to_end(key)
                return self._grids[key]
        value = build()
        value.setflags(write=False)
        with self._lock:
            value = self._grids.setdefault(key, value)
            while len(self._grids) > MEMO_GRIDS:
                self._grids.popitem(last=False)
        return value


class MemoInputs:
    """A PSD's input matrices (``input_matrix(inputs, freqs_hz)``, as :meth:`PSD.input_matrix`) at fixed
    grids, computed once: they do not depend on the design (the Gaussian linearization's first estimate reads
    the excitation on the evaluator's grid at every design).  Only the axes of *inputs* are kept
    (:func:`input_axes_psd`).

    Parameters
    ----------
    psd : PSD
        The excitation.
    inputs : sequence of str
        The model's inputs.
    """

    def __init__(self, psd: PSD, inputs: Sequence[str]):
        self.psd = input_axes_psd(psd, inputs)
        self._memo = _Memo()

    def input_matrix(self, inputs: Sequence[str], freqs_hz=None) -> np.ndarray:
        """:meth:`PSD.input_matrix` of the PSD, kept per grid and inputs (read-only)."""
        if freqs_hz is None:
            return self.psd.input_matrix(inputs)
        f = np.ascontiguousarray(freqs_hz, dtype=float)
        return self._memo.get((tuple(inputs), f.tobytes()), lambda: self.psd.input_matrix(inputs, f))


class InputSpectrum:
    """An excitation as a function of frequency (:func:`~symride.excitation.library.excitation_spectrum`)
    for one model's inputs: a tabulated one restricted to the axes they take (:func:`input_axes_psd`: the
    same numbers, the other axes not interpolated), with :meth:`matrix` the input matrix at fixed grids kept.

    It has what the integrations read of an excitation spectrum (``at``, ``breakpoints``, ``name``,
    ``f_min``, ``f_max``).

    Parameters
    ----------
    spectrum : ExcitationSpectrum
        The excitation.
    inputs : sequence of str
        The model's inputs.
    """

    def __init__(self, spectrum, inputs: Sequence[str], kept: np.ndarray | None = None):
        self.inputs = list(inputs)
        self.name, self.f_min, self.f_max = spectrum.name, spectrum.f_min, spectrum.f_max
        self.breakpoints = spectrum.breakpoints
        data = getattr(spectrum.at, "__self__", None)  # a tabulated spectrum interpolates its PSD (.at)
        self.at = input_axes_psd(data, self.inputs).at if isinstance(data, PSD) else spectrum.at
        self._memo = _Memo()
        kept = np.unique(np.asarray([] if kept is None else kept, dtype=float))
        self._kept = kept
        self._kept_values = self.at(kept).input_matrix(self.inputs) if kept.size else None

    def input_matrix(self, inputs: Sequence[str], f) -> np.ndarray:
        """``at(f).input_matrix(inputs)``, the values at the frequencies *kept* (given at construction: the
        Kronrod nodes of the panels between the excitation's breakpoints, which every design's integration
        shares) read, not interpolated again: a value is a function of its own frequency alone, so the
        result is the same whichever frequencies were asked before."""
        f = np.ascontiguousarray(f, dtype=float).reshape(-1)
        if list(inputs) != self.inputs or self._kept_values is None or f.size == 0:
            return self.at(f).input_matrix(inputs)
        i = np.minimum(np.searchsorted(self._kept, f), self._kept.size - 1)
        hit = self._kept[i] == f
        if hit.all():
            return self._kept_values[i]
        out = np.empty((f.size, *self._kept_values.shape[1:]), dtype=self._kept_values.dtype)
        out[hit] = self._kept_values[i[hit]]
        out[~hit] = self.at(f[~hit]).input_matrix(inputs)
        return out

    def matrix(self, f: np.ndarray, keep: bool = False) -> np.ndarray:
        """``(len(f), m, m)`` input matrix of the model's inputs at *f* (Hz), as
        ``at(f).input_matrix(inputs)``; with *keep* the grid's is kept (a fixed grid met at every design)."""
        f = np.ascontiguousarray(f, dtype=float)
        if not keep:
            return self.at(f).input_matrix(self.inputs)
        return self._memo.get(f.tobytes(), lambda: self.at(f).input_matrix(self.inputs))


class DesignResponse:
    """The responses of one linear (or linearized) model under an excitation spectrum.

    Parameters
    ----------
    num : NumericModel
        A linear model (a nonlinear one's Gaussian linearization).
    spectrum : ExcitationSpectrum
        The excitation as a function of frequency (``.at(f)``, ``.breakpoints``).
    grid : ndarray
        Frequencies (Hz) whose samples seed the maxima (any grid: the maxima are refined off it).
    """

    def __init__(self, num, spectrum, grid: np.ndarray):
        self.num, self.spectrum = num, spectrum
        self.grid = np.asarray(grid, dtype=float)
        self.modes = list(num.modes())
        self.inputs = num.inputs
        self.breakpoints = np.asarray(spectrum.breakpoints, dtype=float)

    def psd(self, output: str, f: np.ndarray, quantity: str = "acceleration", keep: bool = False) -> np.ndarray:
        """The auto-spectrum of *output* (*quantity*: ``acceleration`` or ``displacement``) at *f* (Hz)
        (*keep*: *f* is a fixed grid, its input matrix is kept when the spectrum is an :class:`InputSpectrum`)."""
        return self.psds([output], f, quantity, keep)[:, 0]

    def psds(
        self, outputs: Sequence[str], f: np.ndarray, quantity: str = "acceleration", keep: bool = False
    ) -> np.ndarray:
        """``(len(f), len(outputs))`` auto-spectra of *outputs* at *f* (Hz) (*keep* as :meth:`psd`)."""
        f = np.asarray(f, dtype=float)
        H = self.num.frequency_response(f, list(outputs))
        if quantity != "acceleration":
            H = scale_to(H, f, quantity, "acceleration")
        return output_auto_psd(H, self._inputs(f, keep))

    def _psd_function(self, output: str, quantity: str, band: tuple[float, float]):
        """``f -> psd(output, f, quantity)`` for the frequencies of *band* (Hz): through the model's checked
        modal expansion, checked over the band once, at every size of ``f`` (the maximum's search calls it
        with a few frequencies at a time); :meth:`psd` itself when the expansion does not hold there."""
        num = self.num
        basis = num.modal_basis()
        w_band = 2 * np.pi * np.asarray(band, dtype=float)
        covering = None if basis is None else basis.covering(w_band, num.M, num.C, num.K, num.Cf, num.Kf)
        if covering is None:
            return lambda f, keep=False: self.psd(output, f, quantity, keep)
        if covering is not basis:  # checked over the band: the model's later responses need not check it again
            MODAL_BASES.replace(num, covering)
        rows = num.output_rows([output])

        def response(f, keep=False):
            f = np.asarray(f, dtype=float)
            H = covering.response(2 * np.pi * f, *rows)
            if quantity != "acceleration":
                H = scale_to(H, f, quantity, "acceleration")
            return output_auto_psd(H, self._inputs(f, keep))[:, 0]

        return response

    def _inputs(self, f: np.ndarray, keep: bool) -> np.ndarray:
        """The input matrix of the model's inputs at *f*."""
        if isinstance(self.spectrum, InputSpectrum) and self.spectrum.inputs == self.inputs:
            return self.spectrum.matrix(f, keep)
        return self.spectrum.at(f).input_matrix(self.inputs)

    def input_psd(self, name: str, f: np.ndarray) -> np.ndarray:
        """The excitation's acceleration auto-spectrum of input *name* at *f* (Hz)."""
        return self.spectrum.at(np.asarray(f, dtype=float)).input_matrix([name])[:, 0, 0].real

    def maximum(self, output: str, band: Sequence[float], quantity: str = "acceleration") -> BandMaximum:
        """The maximum over *band* (Hz) of the PSD of *output* (see the module notes).

        An undamped mode in the band (damping ratio 0: a design with no damping on it) makes the
        maximum infinite: the result is ``inf`` at that mode, flagged unbounded, not a singular solve."""
        lo, hi = float(band[0]), float(band[1])
        g = self.grid[(self.grid >= lo) & (self.grid <= hi)]
        undamped = [
            (float(m.frequency_hz), 0.0)
            for m in self.modes
            if lo <= m.frequency_hz <= hi and not m.damping_ratio > UNDAMPED
        ]

        response = self._psd_function(output, quantity, (lo, hi))
        try:
            if not undamped:
                return band_maximum(
                    response,
                    (lo, hi),
                    grid=g,
                    values=response(g, keep=True) if g.size else None,
                    modes=self.modes,
                    breakpoints=self.breakpoints,
                )
        except np.linalg.LinAlgError:  # a mode undamped to rounding: singular at its frequency
            undamped = [
                (float(m.frequency_hz), float(m.damping_ratio)) for m in self.modes if lo <= m.frequency_hz <= hi
            ] or [(lo, 0.0)]
            undamped = [min(undamped, key=lambda m: m[1])]
        return BandMaximum(math.inf, undamped[0][0], math.inf, 0, (lo, hi), tuple(undamped), undamped[0])

    def integrals(self, items: Sequence[tuple], lo: float, hi: float) -> tuple[np.ndarray, quadrature.Quadrature]:
        """Mean squares over ``[lo, hi]`` Hz of each item, converged together by one adaptive integration
        (:func:`symride.ride.ride_mean_squares`, the ride assessment's road).

        Parameters
        ----------
        items : sequence of ``(kind, name, weighting)``
            *kind* ``acceleration`` or ``displacement`` (an output's PSD) or ``input`` (the excitation's
            auto-spectrum of input *name*); *weighting* an ISO 2631-1 weighting name (``|W|^2`` times the
            PSD) or None (:func:`symride.ride.weighted_item` gives a ride axis' item).

        Returns
        -------
        (values, Quadrature)
            The integrals, and the quadrature (its ``converged`` and error estimate).
        """
        q = ride_mean_squares(self.num, self.spectrum, items, lo, hi, modes=self.modes)
        return q.over()[0], q


def excitation_maximum(spectrum, name: str, band: Sequence[float], grid: np.ndarray | None = None) -> BandMaximum:
    """The maximum over *band* (Hz) of the excitation's acceleration PSD of input *name* (*spectrum* as
    :func:`~symride.excitation.library.excitation_spectrum` gives it; its own peaks and kinks are its
    breakpoints; *grid* seeds the search)."""
    lo, hi = float(band[0]), float(band[1])

    def response(f):
        return spectrum.at(np.asarray(f, dtype=float)).input_matrix([name])[:, 0, 0].real

    g = None if grid is None else np.asarray(grid, dtype=float)
    g = None if g is None or not np.any((g >= lo) & (g <= hi)) else g[(g >= lo) & (g <= hi)]
    return band_maximum(
        response,
        (lo, hi),
        grid=g,
        values=None if g is None else response(g),
        breakpoints=np.asarray(spectrum.breakpoints, dtype=float),
    )
