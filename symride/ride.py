"""Ride assessment: a model, an excitation, a parameter set -> operator ride against ISO 2631.

:func:`assess_ride` computes, on the excitation's frequency range (within
:data:`~symride.analysis.ranges.ASSESSMENT_RANGE`, 0.05-80 Hz):

* the operator's acceleration PSD per axis (the model file's ``[ride]``
  section names the output of each axis: ``vertical``, ``longitudinal``,
  ``lateral``, ``pitch``, ``roll``; the operator's horizontal motion
  includes the cab rotation, thesis Table II.1);
* relative-displacement PSDs across the suspension links it lists;
* ISO 2631 (1985): one-third-octave band rms (eq. 3.3), weighted by the
  old weighting (rotational axes unweighted, as the thesis does), and the
  allowable exposure time of each translational axis under the FDP
  boundary;
* ISO 2631-1:1997: weighted rms per axis (Wk vertical, Wd horizontal, We
  rotational), the seated health vector sum (1.4, 1.4, 1.0), the health
  guidance caution zone and the estimated VDV for the daily exposure, and
  the SEAT value of each axis whose floor (``[ride] floor``) is given;
* the k-factor (eq. 1.1) of the worst band;
* every criterion of the criteria table (:mod:`symride.criteria.table`;
  ``criteria=`` chooses), each computed from these ride quantities:
  ``AxisRide.criteria`` per axis and ``RideAssessment.criteria`` for the
  ride (the long-standing fields above are the table's ``weighted_rms``,
  ``seat``, ``vector_sum``, ``health`` and ``vdv_estimate``).

Every rms is an integral over frequency computed on frequencies of its own,
not on the analysis grid (which only samples the spectra for plots): the
response ``H S H^H`` is evaluated on panels clustered at each resonance and
split at the excitation's breakpoints and the band limits, and integrated
by adaptive Gauss-Kronrod quadrature to a relative error of
:data:`~symride.analysis.quadrature.DEFAULT_RTOL` (:mod:`symride.analysis.quadrature`);
the estimated error is in the result (``integration``).  A lightly damped
resonance is resolved however narrow it is.  Under ``method="simulate"`` the
spectra are Welch estimates on the grid, integrated as their log-log
interpolant.

A model with nonlinear laws (Coulomb friction, orifice dampers, stops,
semi-active dampers) is assessed on its Gaussian statistical linearization
by default (``method="auto"``); ``method="linear"`` ignores those laws and
lists them in ``ignored_nonlinear``, ``method="simulate"`` integrates.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from warnings import warn

import numpy as np

from . import plotting
from ._random import SeedError, check_seed
from .analysis import quadrature
from .analysis.frequency import scale_to
from .analysis.peaks import NEAR_UNDAMPED, BandMaximum, band_maximum
from .analysis.ranges import ASSESSMENT_RANGE
from .analysis.spectra import output_auto_psd
from .criteria import iso2631_1985 as iso85
from .criteria import iso2631_1997 as iso97
from .criteria.axes import RIDE_AXES
from .criteria.bands import third_octave_bands
from .criteria.table import CRITERIA, RideQuantities, check_criteria, evaluate_all, get_criterion
from .errors import SymrideError
from .excitation.library import excitation_spectrum
from .excitation.spectrum import PSD, axis_of_input, interpolate_auto, undriven_inputs
from .excitation.timeseries import sine_series, welch
from .model import Model
from .nonlinear.gaussian import gaussian_linearized_model
from .nonlinear.methods import METHODS, method_problem, resolve_method
from .nonlinear.simulate import Simulator

__all__ = ["RIDE_AXES", "AxisRide", "RideAssessment", "assess_ride", "parameter_values", "ride_mean_squares",
           "mean_square_integrand", "weighted_item", "auto_spectra", "band_assessment", "SPECTRUM_KINDS", "METHODS", "LIGHT_DAMPING", "light_damping_warnings"]



class RideError(SymrideError, ValueError):
    """A ride assessment cannot be set up (no [ride] section, unknown outputs)."""


class LazyPeak:
    """A spectrum's :class:`~symride.analysis.peaks.BandMaximum`, computed when first asked for: refining a
    peak costs several times a ride's integrals, and most readers of a ride (an assessment over speed, the
    rms values alone) never ask."""

    def __init__(self, compute: Callable[[], BandMaximum]):
        self._compute, self._value = compute, None

    def get(self) -> BandMaximum:
        """The maximum (computed on the first call)."""
        if self._compute is not None:
            self._value, self._compute = self._compute(), None
        return self._value


@dataclass(frozen=True)
class AxisRide:
    """Ride of the operator along one axis.

    Attributes
    ----------
    axis, output : str
        Ride axis and the model output it reads.
    freqs_hz, psd : arrays
        Acceleration PSD of the operator, SI units.
    rms : float
        Unweighted rms over the frequency range.
    band_centres_hz, band_rms, weighted_band_rms : arrays
        One-third-octave bands 1-80 Hz (NaN where the spectrum does not
        cover a band); weighted with the 1985 weighting.
    exposure : ExposureResult or None
        Allowable exposure under the 1985 FDP boundary (translational axes).
    weighting : str
        The 1997 weighting applied.
    weighted_rms : float
        1997 weighted rms.
    floor_weighted_rms : float or None
        Weighted rms of the floor under the seat, when known.
    k_factor : float
        k-factor (eq. 1.1) of the band with the largest value.
    unit : str
    rms_error : float
        Estimated relative error of the rms values (the quadrature's
        estimate, half that of the mean squares; largest over the rms, the
        weighted rms and the bands).
    criteria : dict of criterion name to value
        The assessment's ``axis`` criteria that apply to this axis
        (:mod:`symride.criteria.table`); None where one does not apply (no
        floor, no time history).
    peak : BandMaximum or None (a property)
        The largest acceleration PSD over the analysed range: the maximum of
        the continuous curve (:func:`~symride.analysis.peaks.band_maximum` on
        the model's response under the excitation as a function of
        frequency), not a sample of :attr:`psd`; its ``unbounded`` says a
        near-undamped mode makes it so.  Under ``method="simulate"`` the
        largest value of the Welch estimate on the grid.  Computed when first
        read, from ``peak_source`` (a :class:`LazyPeak` or a BandMaximum).
    """

    axis: str
    output: str
    freqs_hz: np.ndarray
    psd: np.ndarray
    rms: float
    band_centres_hz: np.ndarray
    band_rms: np.ndarray
    weighted_band_rms: np.ndarray
    exposure: iso85.ExposureResult | None
    weighting: str
    weighted_rms: float
    floor_weighted_rms: float | None
    k_factor: float
    unit: str
    rms_error: float = 0.0
    peak_source: LazyPeak | BandMaximum | None = field(default=None, repr=False, compare=False)
    criteria: dict = field(default_factory=dict)

    @property
    def peak(self) -> BandMaximum | None:
        """The largest value of :attr:`psd`'s continuous curve (see the class notes)."""
        return self.peak_source.get() if isinstance(self.peak_source, LazyPeak) else self.peak_source

    @property
    def excited(self) -> bool:
        """False when the excitation does not reach this axis (rms below 1e-9)."""
        return self.rms > 1e-9

    @property
    def rms_unit(self) -> str:
        """Unit of the rms values (``m/s^2`` or ``rad/s^2``)."""
        return "rad/s^2" if self.unit.startswith("(rad") else "m/s^2"

    @property
    def seat_value(self) -> float | None:
        """SEAT: weighted seat over weighted floor rms (ISO 10326-1)."""
        if self.floor_weighted_rms is None or not self.floor_weighted_rms > 0:
            return None
        return iso97.seat_value(self.weighted_rms, self.floor_weighted_rms)

    def as_dict(self) -> dict:
        """JSON-ready summary (spectra left out; bands included)."""
        exp = self.exposure
        return {
            "output": self.output, "excited": self.excited, "rms": self.rms, "unit": self.rms_unit,
            "weighting_1997": self.weighting, "weighted_rms_1997": self.weighted_rms,
            "seat_value": self.seat_value, "k_factor": self.k_factor,
            "band_center_hz": self.band_centres_hz.tolist(), "band_rms": self.band_rms.tolist(),
            "weighted_band_rms_1985": self.weighted_band_rms.tolist(),
            "allowable_exposure_hours": None if exp is None else exp.hours,
            "exposure_status": None if exp is None else exp.status,
            "limiting_band_hz": None if exp is None else exp.limiting_band_hz,
            "rms_relative_error": self.rms_error,
            "peak_psd": None if self.peak is None else {**self.peak.as_dict(), "unit": self.unit},
            **{CRITERIA[n].key: v for n, v in self.criteria.items() if n in CRITERIA},
        }


@dataclass(frozen=True)
class RideAssessment:
    """The ride of a model's operator under one excitation.

    Attributes
    ----------
    model, parameter_set, excitation : str
    hours : float
        Daily exposure used for the health evaluation.
    axes : dict of axis name to AxisRide
    relative_displacement : dict of link name to (freqs, psd, rms, unit)
    vector_sum : float or None
        Seated health vector sum of the translational axes (1997).
    health : str or None
        ``below`` / ``within`` / ``above`` the caution zone.
    vdv_estimate : float or None
        ``1.4 a_v T^(1/4)`` for the daily exposure, m/s^1.75.
    ignored_nonlinear : list of str
        Nonlinear laws the linear assessment ignored.
    method : str
        How the spectra were computed (``linear``, ``eqlin``, ``simulate``).
    warnings : list of str
        Modes of the analysed (linear or linearized) model with a damping
        ratio below :data:`LIGHT_DAMPING`: their resonances dominate the
        spectra and are sensitive to every modelling assumption.
    modes : ModalResult or None
        Modes of the analysed model (the linearized one under ``eqlin``).
    head : dict of axis name to AxisRide
        The head of a biodynamic operator (the ``[ride] head`` outputs),
        weighted as the seat surface is, for comparison: ISO 2631-1 assesses
        the seat surface, and the health vector sum reads the seat surface
        only.  Empty for a rigid operator.
    integration : dict
        How the integrals over frequency were computed: ``method``,
        ``rtol``, ``converged``, ``nodes`` (integrand evaluations) and
        ``max_relative_error`` (the largest estimated relative error of an
        rms).  When they did not converge, ``warnings`` says so.
    relative_displacement_peaks : dict of link name to BandMaximum (a property)
        The largest relative-displacement PSD of each link (as
        :attr:`AxisRide.peak`), from ``relative_displacement_peak_sources``.
    criteria : dict of criterion name to value
        The assessment's ``ride`` criteria (one value for the ride); the
        ``axis`` ones are in each :attr:`AxisRide.criteria`.
    criteria_names : tuple of str
        Every criterion the assessment computed, in the order asked (by default the table's).
    """

    model: str
    parameter_set: str
    excitation: str
    hours: float
    axes: dict
    relative_displacement: dict
    vector_sum: float | None
    health: str | None
    vdv_estimate: float | None
    ignored_nonlinear: list = field(default_factory=list)
    method: str = "linear"
    warnings: list = field(default_factory=list)
    modes: object = None
    head: dict = field(default_factory=dict)
    integration: dict = field(default_factory=dict)
    relative_displacement_peak_sources: dict = field(default_factory=dict, repr=False, compare=False)
    criteria: dict = field(default_factory=dict)
    criteria_names: tuple = ()

    def criterion(self, name: str):
        """The value of criterion *name*: a ``ride`` criterion's value, or ``{axis: value}`` of an ``axis``
        one (the axes it applies to); a name not in the table raises :class:`~symride.CriterionError` (with the
        valid names), one the assessment did not compute a :class:`RideError` naming those it did."""
        get_criterion(name)
        if name not in self.criteria_names:
            raise RideError(f"criterion {str(name)[:40]!r} was not computed (computed: "
                            f"{', '.join(self.criteria_names) or 'none'})")
        if name in self.criteria:
            return self.criteria[name]
        return {a: r.criteria[name] for a, r in self.axes.items() if name in r.criteria}

    def criteria_dict(self) -> dict:
        """The JSON ``criteria`` block: per criterion its description and value(s) (see docs/cli.md)."""
        out = {}
        for name in self.criteria_names:
            c = CRITERIA.get(name)
            if c is None:
                continue
            entry = {k: v for k, v in c.describe().items() if k != "unit"}
            if c.scope == "ride":
                entry |= {"unit": c.unit_for(), "value": self.criteria.get(name)}
            else:
                entry |= {"units": {a: c.unit_for(r.rms_unit) for a, r in self.axes.items() if name in r.criteria},
                          "values": {a: r.criteria[name] for a, r in self.axes.items() if name in r.criteria},
                          "head": {a: r.criteria[name] for a, r in self.head.items() if name in r.criteria}}
            out[name] = entry
        return out

    @property
    def relative_displacement_peaks(self) -> dict:
        """Link -> the largest value of its relative-displacement spectrum (see the class notes)."""
        return {k: v.get() if isinstance(v, LazyPeak) else v for k, v in self.relative_displacement_peak_sources.items()}

    def as_dict(self) -> dict:
        """The ``symride ride --json`` document."""
        lo_hi = iso97.health_caution_zone(self.hours) if self.vector_sum is not None else None
        return {
            "model": self.model, "parameter_set": self.parameter_set, "excitation": self.excitation,
            "hours": self.hours, "method": self.method,
            "axes": {a: r.as_dict() for a, r in self.axes.items()},
            "head": {a: r.as_dict() for a, r in self.head.items()},
            # "unit" is the spectrum's (m^2/Hz), "rms_unit" the rms's (m)
            "relative_displacement": {k: {"rms": v[2], "rms_unit": v[3].split("^")[0], "unit": v[3],
                                          **({} if k not in self.relative_displacement_peaks else
                                             {"peak_psd": {**self.relative_displacement_peaks[k].as_dict(),
                                                           "unit": v[3]}})}
                                      for k, v in self.relative_displacement.items()},
            "vector_sum_1997": self.vector_sum,
            "health_caution_zone": None if lo_hi is None else {"lower": lo_hi[0], "upper": lo_hi[1],
                                                                "assessment": self.health},
            "vdv_estimate": self.vdv_estimate,
            "ignored_nonlinear": self.ignored_nonlinear,
            "warnings": self.warnings,
            "integration": self.integration,
            **{CRITERIA[n].key: v for n, v in self.criteria.items() if n in CRITERIA},
            "criteria": self.criteria_dict(),
        }

    def plot(self, hours=(1.0, 2.5, 4.0, 8.0)):
        """Operator acceleration PSDs against the FDP PSD equivalents (log-log); returns the figure."""
        return plotting.plot_ride_psd(self, hours)

    def plot_bands(self, hours=(1.0, 4.0, 8.0)):
        """Weighted third-octave band rms against the FDP flat levels; returns the figure."""
        return plotting.plot_ride_bands(self, hours)


def _ride_section(model: Model) -> Mapping:
    ride = model.spec.ride
    if not ride or not ride.get("operator"):
        raise RideError(f"model {model.name!r} has no [ride] section naming the operator outputs")
    return ride


#: modes damped below this ratio get a warning in ride results
LIGHT_DAMPING = 0.01


def light_damping_warnings(num, modes=None) -> list[str]:
    """One message per mode of *num* (or of its *modes*, when given) with ``0 <= damping ratio <
    LIGHT_DAMPING`` (rigid modes aside)."""
    out = []
    for mode in (num.modes() if modes is None else modes):
        if mode.kind in ("undamped", "underdamped") and mode.damping_ratio < LIGHT_DAMPING:
            out.append(f"lightly damped mode: {mode.frequency_hz:.3g} Hz ({mode.coordinate}), damping ratio "
                       f"{mode.damping_ratio:.2g} < {LIGHT_DAMPING}: its resonance dominates the spectra and "
                       "depends strongly on the damping assumed")
    return out


#: the most analysis frequencies a ride assessment takes
MAX_RIDE_FREQS = 20_000


def _spectra_source(num, psd, f, method, seed, duration, fs=None, spectrum=None):
    """A function (outputs, quantity) -> {output: PSD on f} for the chosen method, and the ignored laws.

    With *spectrum* (the excitation as a function of frequency), the Gaussian linearization integrates its
    variances off the grid (:func:`~symride.nonlinear.gaussian.gaussian_linearization`)."""
    if method == "linear":
        S_in = psd.input_matrix(num.inputs, f)
        ignored = [f"{l.link}.{l.kind}" for l in num.nonlinear_laws]

        def linear_source(outs, q="acceleration"):
            response = num.output_psd(f, S_in, outs, quantity=q, cross=False)
            return {o: response.psd(o) for o in outs}
        return linear_source, ignored, num
    if method == "eqlin":
        num_lin = gaussian_linearized_model(num, psd, f, spectrum=spectrum)[0]
        return _spectra_source(num_lin, psd, f, "linear", seed, duration)[0], [], num_lin
    axes = [a for a in psd.axes if a + "0" in num.inputs]
    series = sine_series(psd, f_min=f[0], f_max=min(f[-1], 20.0), df=0.01, seed=seed, axes=axes)
    if fs is None:
        fs = 64.0 if f[-1] <= 20.0 else 4 * f[-1]
    result = Simulator(num).random(series, duration, fs)

    def source(outs, q="acceleration"):
        est = welch(result.history(outs, q), nperseg=int(fs * min(25.0, duration / 4)))
        return {o: est.at(f).auto[o] for o in outs}
    source.simulation = result              # the time histories, for the criteria that read them
    return source, [], num


def parameter_values(model: Model, params: Mapping | None, overrides: Mapping, function: str,
                     keywords: Sequence[str], error: type = None) -> dict:
    """The parameter values a call of *function* gives: *params* (a mapping of parameter name to value),
    and the deprecated ``**overrides`` keywords.

    A parameter value passed as a keyword can collide with a keyword of the function (a model parameter
    named ``hours`` or ``fs`` would set the exposure or the sampling rate): *params* never collides, and
    the keyword path raises when the model has a parameter named as one of *keywords*, or when a name is
    given both ways.

    Raises
    ------
    RideError (or *error*)
        *params* is not a mapping, a name given both in *params* and as a keyword, or keywords used on a
        model with a parameter that shares a keyword's name.

    Examples
    --------
    >>> from symride import load
    >>> parameter_values(load("seat_bounce"), {"Kz": 8e3}, {}, "assess_ride", ("hours",))
    {'Kz': 8000.0}
    """
    error = error or RideError
    if params is not None and not isinstance(params, Mapping):
        raise error(f"{function}: params must be a mapping of parameter name to value, got "
                    f"{type(params).__name__}")
    values = dict(params or {})
    if overrides:
        both = sorted(set(values) & set(overrides))
        if both:
            raise error(f"{function}: parameter(s) {', '.join(both)} given both in params= and as keywords")
        names = {p.name for p in model.symbolic.parameters}
        shadowed = sorted(names & set(keywords))
        if shadowed:
            raise error(f"{function}: model {model.name!r} has parameter(s) {', '.join(shadowed)} named as "
                        f"keyword(s) of {function}: give parameter values as params={{...}}, not as keywords")
        warn(f"{function}(..., NAME=value) is deprecated: give parameter values as "
                      f"params={{{', '.join(repr(k) + ': ...' for k in list(overrides)[:3])}}}",
                      DeprecationWarning, stacklevel=3)
        values.update(overrides)
    return values


#: keywords of :func:`assess_ride` besides the parameter values
RIDE_KEYWORDS = ("hours", "n_freq", "excitation_options", "method", "seed", "duration", "fs", "params")


def assess_ride(model: Model, excitation: str | PSD, set: str | None = None, /, *,
                params: Mapping[str, float] | None = None, hours: float = 8.0,
                n_freq: int = 1000, excitation_options: Mapping | None = None, method: str = "auto",
                seed: int = 1, duration: float = 300.0, fs: float | None = None,
                criteria: Sequence[str] | None = None, **overrides) -> RideAssessment:
    """Assess the operator's ride (see the module notes).

    Parameters
    ----------
    model : Model
        The model whose operator's ride is assessed (its ``[ride]`` section names the outputs).
    excitation : str or PSD
        An excitation name, a PSD data file path, or a :class:`~symride.excitation.spectrum.PSD`: of
        accelerations, or of displacements or velocities (converted to accelerations).
    set : str, optional
        The parameter set (default ``"nominal"``); positional only.
    params : mapping of str to float, optional
        Parameter values over the set's, ``{name: value}`` (SI); a parameter named as one of this
        function's keywords (``hours``, ``fs``...) is set here.
    hours : float
        Daily exposure of the health evaluation, in hours, 10 min to 24 h (default 8).
    n_freq : int
        Number of log-spaced analysis frequencies of the spectra kept for plots, 16 to
        :data:`MAX_RIDE_FREQS` (default 1000); every rms is integrated on frequencies of its own and does
        not depend on it (see the module notes).
    excitation_options : mapping, optional
        Options of the excitation (``{"speed": 5.0}`` for a road); not used when *excitation* is a PSD.
    method : str
        ``"auto"`` (default: ``"eqlin"`` when the model has nonlinear laws, ``"linear"`` otherwise),
        ``"linear"`` (linear links only; the result lists the nonlinear laws it ignored), ``"eqlin"``
        (Gaussian statistical linearization of the nonlinear laws) or ``"simulate"`` (time integration of
        a sine series of the excitation, the integration step chosen from the fastest rate of the model's
        linear parts with the stops engaged; spectra by Welch).
    seed : int
        With ``method="simulate"``, the seed of the sine series' random phases, an integer from 0 to
        2**32 - 1 (default 1).
    duration : float
        With ``method="simulate"``, the simulated time, in s, 10 to 3600 (default 300).
    fs : float, optional
        With ``method="simulate"``, the sampling rate of the time histories, in Hz, 8 to 2048 (default: 64,
        or 4 times the top analysis frequency when that lies above 20 Hz).
    criteria : sequence of str, optional
        Names in the criteria table (:data:`symride.criteria.table.CRITERIA`) to compute (default: every
        one; those that need a time history are None unless ``method="simulate"``); an unknown name
        raises :class:`~symride.CriterionError` naming the valid ones, before any work.
    **overrides
        Parameter values as keywords: deprecated, use *params* (refused on a model with a parameter named
        as a keyword, see :func:`parameter_values`).
    """
    values = parameter_values(model, params, overrides, "assess_ride", RIDE_KEYWORDS)
    selected = check_criteria(criteria)
    ride = _ride_section(model)
    if method_problem(method):
        raise RideError(method_problem(method))
    if not (isinstance(n_freq, int) and 16 <= n_freq <= MAX_RIDE_FREQS):
        raise RideError(f"n_freq must be an integer from 16 to {MAX_RIDE_FREQS}, got {n_freq!r}")
    if not (10.0 <= duration <= 3600.0):
        raise RideError(f"duration must lie in [10, 3600] s, got {duration}")
    if fs is not None and not (8.0 <= fs <= 2048.0):
        raise RideError(f"fs must lie in [8, 2048] Hz, got {fs}")
    try:
        check_seed(seed)
    except SeedError as exc:
        raise RideError(str(exc)) from None
    iso97.health_caution_zone(hours)          # validates hours before any work
    opts = dict(excitation_options or {})
    # the excitation as a function of frequency (a data file read once), of accelerations
    spectrum = excitation_spectrum(excitation, **({} if isinstance(excitation, PSD) else opts))
    lo, hi = max(spectrum.f_min, ASSESSMENT_RANGE[0]), min(spectrum.f_max, ASSESSMENT_RANGE[1])
    if not lo < hi:
        raise RideError(f"excitation {spectrum.name} covers no frequencies between {ASSESSMENT_RANGE[0]:g} and "
                        f"{ASSESSMENT_RANGE[1]:g} Hz")
    f = np.geomspace(lo, hi, n_freq)
    # on the grid (for the plotted spectra): formulas evaluated there, files interpolated; a PSD object as given
    psd = excitation.as_acceleration() if isinstance(excitation, PSD) else spectrum.at(f)
    num = model.numeric(set, **values)
    method = resolve_method(method, num)
    used = [axis_of_input(i) for i in num.inputs if axis_of_input(i) in psd.auto]
    if not used:
        raise RideError(f"model {model.name}: excitation {undriven_inputs(psd.name, psd.axes, num.inputs)}")
    source, ignored, num_used = _spectra_source(num, psd, f, method, seed, duration, fs, spectrum)
    operator = dict(ride["operator"])
    floor = dict(ride.get("floor", {}))
    head = dict(ride.get("head", {}))
    out_psd = source(list(dict.fromkeys([*operator.values(), *head.values()])))
    floor_outputs = {a: o for a, o in floor.items() if o not in num.inputs}
    floor_psd = source(list(floor_outputs.values())) if floor_outputs else {}
    links = list(ride.get("suspension", []))
    rel_psd = source(links, "displacement") if links else {}
    modes = num_used.modes()
    integrals = _RideIntegrals(num_used, spectrum, lo, hi, operator, head, floor, links, modes,
                               None if method != "simulate" else (f, {**out_psd, **floor_psd}, rel_psd))
    axes = {}
    for axis, output in operator.items():
        floor_rms = integrals.floor_weighted_rms(axis) if axis in floor else None
        axes[axis] = _axis_ride(num, axis, output, f, out_psd[output], integrals, floor_rms)
    head_axes = {axis: _axis_ride(num, axis, output, f, out_psd[output], integrals, None, head=True)
                 for axis, output in head.items()}
    rel, rel_peaks = {}, {}
    if links:
        rel_units = num.psd_units(links, "displacement")
        for link, unit in zip(links, rel_units):
            rel[link] = (f, rel_psd[link], integrals.rms(("disp", link))[0], unit)
            rel_peaks[link] = integrals.peak(("disp", link), f, rel_psd[link])
    chosen, head_chosen, extra_warnings = _criteria_values(selected, axes, head_axes, integrals, float(hours),
                                                           getattr(source, "simulation", None), operator, head)
    axes = {a: replace(r, criteria=chosen[a]) for a, r in axes.items()}
    head_axes = {a: replace(r, criteria=head_chosen[a]) for a, r in head_axes.items()}
    # the long-standing fields: the table's vector_sum, health and vdv_estimate
    standard = _quantities(axes, integrals, float(hours))
    vsum, health, vdv = (CRITERIA[n].evaluate(standard) for n in ("vector_sum", "health", "vdv_estimate"))
    warnings = light_damping_warnings(num_used, modes) + integrals.warnings() + extra_warnings
    if integrals.near_undamped:        # only then can a peak be unbounded: refine them now, for the warnings
        peaks = [(f"{axis} acceleration PSD ({r.output})", r.peak) for axis, r in axes.items()] + \
            [(f"head {axis} acceleration PSD ({r.output})", r.peak) for axis, r in head_axes.items()] + \
            [(f"relative displacement PSD of {link}", p.get()) for link, p in rel_peaks.items()]
        warnings += [f"peak {what}: {p.warning}" for what, p in peaks if p.unbounded]
    return RideAssessment(model.name, num.set_name, psd.name, float(hours), axes, rel, vsum, health, vdv,
                          ignored, method, warnings, modes, head_axes, integrals.summary(), rel_peaks,
                          chosen["ride"], tuple(c.name for c in selected))


def _quantities(axes: Mapping[str, AxisRide], integrals: _RideIntegrals, hours: float, extra=None,
                histories=None, fs=None, floor: bool = True) -> RideQuantities:
    """The ride quantities of *axes* (operator or head) the criteria compute from."""
    return RideQuantities(hours, {a: RIDE_AXES[a][1] for a in axes}, {a: RIDE_AXES[a][2] for a in axes},
                          {a: r.rms_unit for a, r in axes.items()}, {a: r.weighted_rms for a, r in axes.items()},
                          {a: r.floor_weighted_rms for a, r in axes.items() if floor and r.floor_weighted_rms is not None},
                          dict(extra or {}), histories, fs)


def _criteria_values(selected, axes, head_axes, integrals, hours, simulation, operator, head):
    """``({axis: {name: value}, "ride": {name: value}}, {head axis: {name: value}}, warnings)`` of the
    *selected* criteria: the operator's axes and the ride, and the head's axes (``axis`` criteria only)."""
    groups = {"operator": (axes, operator), "head": (head_axes, head)}
    requests = [(g, a, w) for g, (rides, _) in groups.items() for a in rides for c in selected
                if c.scope == "axis" and c.applies(a) for w in c.weightings(a)]
    extra = integrals.extra_weighted_rms(requests)
    warnings = [] if extra.pop("converged", True) else [
        "the integrals over frequency of the further weightings (" + ", ".join(sorted({w for *_, w in requests}))
        + ") did not converge: the criteria reading them are estimates"]
    out, head_out = {}, {}
    for g, (rides, outputs) in groups.items():
        histories, fs = None, None
        if simulation is not None and rides and any("history" in c.needs for c in selected):
            h = simulation.history(list(dict.fromkeys(outputs.values())), "acceleration")
            histories, fs = {a: h.signals[outputs[a]] for a in rides}, h.fs
        q = _quantities(rides, integrals, hours, {(a, w): v for (gg, a, w), v in extra.items() if gg == g},
                        histories, fs, floor=g == "operator")
        per_axis, ride_values = evaluate_all([c for c in selected if g == "operator" or c.scope == "axis"], q)
        if g == "operator":
            out = {**per_axis, "ride": ride_values}
        else:
            head_out = per_axis
    return out, head_out, warnings


#: absolute tolerances of the mean squares by kind of spectrum: acceleration ((m/s^2)^2: an rms of 1e-10 m/s^2
#: needs no relative accuracy, it is not excited; an input's spectrum alike) and relative displacement (m^2)
MEAN_SQUARE_ATOL = {"acceleration": quadrature.DEFAULT_RTOL * 1e-20, "input": quadrature.DEFAULT_RTOL * 1e-20,
                    "displacement": quadrature.DEFAULT_RTOL * 1e-30}
#: the spectra a mean square reads: an output's acceleration or displacement auto-spectrum, an input's own
SPECTRUM_KINDS = tuple(MEAN_SQUARE_ATOL)


def weighted_item(num, output: str, axis: str) -> tuple[str, str, str]:
    """The item ``(kind, name, weighting)`` of the ISO 2631-1:1997 weighted mean square of *output* along ride
    *axis* (:func:`ride_mean_squares`): the excitation's own spectrum when *output* is a model input (a floor
    that is the base), else the output's acceleration spectrum; weighted by the axis' weighting.

    Examples
    --------
    >>> from symride import load
    >>> num = load("seat_bounce").numeric("optimal")
    >>> weighted_item(num, "z1", "vertical"), weighted_item(num, "z0", "vertical")
    (('acceleration', 'z1', 'Wk'), ('input', 'z0', 'Wk'))
    """
    return ("input" if output in num.inputs else "acceleration", output, RIDE_AXES[axis].weighting)


def auto_spectra(num, kind: str, names, g: np.ndarray, S_in: np.ndarray, tabulated=None) -> dict:
    """``{name: auto-spectrum at g}`` of *names*: outputs' ``acceleration`` or relative ``displacement``
    spectra under the input cross-spectra *S_in* (at *g*), or, with *tabulated* ``(f, {name: acc psd},
    {name: disp psd})``, the log-log interpolant of sampled spectra (``method="simulate"``)."""
    if not names:
        return {}
    if tabulated is not None:
        f, acc, disp = tabulated
        table = acc if kind == "acceleration" else disp
        return {n: interpolate_auto(f, table[n], g) for n in names}
    H = num.frequency_response(g, list(names))
    if kind == "displacement":
        H = scale_to(H, g, "displacement", "acceleration")
    auto = output_auto_psd(H, S_in)
    return {n: auto[:, i] for i, n in enumerate(names)}


def mean_square_integrand(num, spectrum, items, tabulated=None) -> Callable[[np.ndarray], np.ndarray]:
    """``integrand(g) -> (len(g), len(items))``: the spectra the mean squares of *items* integrate.

    Each item is ``(kind, name, weighting)``: *kind* one of :data:`SPECTRUM_KINDS` (an output's acceleration
    or relative-displacement auto-spectrum under *spectrum*, or the excitation's auto-spectrum of input
    *name*), *weighting* an ISO 2631-1:1997 weighting name (``|W|^2`` times the spectrum) or None.  The
    response is computed once per kind for every name that kind reads."""
    items = [tuple(x) for x in items]
    bad = sorted({k for k, _, _ in items} - set(SPECTRUM_KINDS))
    if bad:
        raise RideError(f"unknown spectrum kind(s) {', '.join(map(repr, bad))} (valid: {', '.join(SPECTRUM_KINDS)})")
    names = {kind: list(dict.fromkeys(n for k, n, _ in items if k == kind)) for kind in ("acceleration",
                                                                                         "displacement")}
    inputs = {n: num.inputs.index(n) for k, n, _ in items if k == "input"}
    weightings = {w for _, _, w in items if w is not None}

    def integrand(g: np.ndarray) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        S_in = spectrum.at(g).input_matrix(num.inputs)
        cols = {}
        for kind, kind_names in names.items():
            cols.update({(kind, n): v for n, v in auto_spectra(num, kind, kind_names, g, S_in, tabulated).items()})
        for n, i in inputs.items():
            cols[("input", n)] = S_in[:, i, i].real
        w2 = {w: np.abs(iso97.weighting_response(w, g)) ** 2 for w in weightings}
        return np.stack([cols[(k, n)] if w is None else w2[w] * cols[(k, n)] for k, n, w in items], axis=1)

    return integrand


def ride_mean_squares(num, spectrum, items, lo: float, hi: float, *, modes=None, breakpoints=(), segments=(),
                      segment_items: Sequence[int] | None = None, tabulated=None) -> quadrature.Quadrature:
    """The mean squares of *items* over ``[lo, hi]`` Hz, converged together by one adaptive integration: the one
    road of every rms a ride assessment, a sweep, a design problem and the report read.

    Parameters
    ----------
    num : NumericModel
        A linear (or linearized) model.
    spectrum : ExcitationSpectrum
        The excitation as a function of frequency (``.at(f)``, ``.breakpoints``).
    items : sequence of ``(kind, name, weighting)``
        As :func:`mean_square_integrand`; :func:`weighted_item` gives an axis' weighted one.
    lo, hi : float
        The range, Hz.
    modes : ModalResult, optional
        *num*'s modes (computed when not given): the panels cluster at their resonances.
    breakpoints : sequence of float
        Panel edges beyond the excitation's own breakpoints (the third-octave band limits).
    segments, segment_items
        Sub-ranges whose integrals of the items *segment_items* (indices) converge too
        (:func:`~symride.analysis.quadrature.integrate`).
    tabulated : optional
        Sampled spectra replacing the model response (:func:`auto_spectra`).

    Returns
    -------
    Quadrature
        ``.over()`` the integrals and their error estimates, ``.over(a, b)`` over a segment, ``converged``.
    """
    items = [tuple(x) for x in items]
    edges = quadrature.resonance_edges(lo, hi, num.modes() if modes is None else modes,
                                       np.concatenate([np.asarray(spectrum.breakpoints, dtype=float),
                                                       np.asarray(breakpoints, dtype=float).ravel()]))
    atol = np.array([MEAN_SQUARE_ATOL[k] for k, _, _ in items])
    return quadrature.integrate(mean_square_integrand(num, spectrum, items, tabulated), edges, segments=segments,
                                segment_components=segment_items, atol=atol, rtol=quadrature.DEFAULT_RTOL,
                                max_nodes=quadrature.MAX_NODES)


class _RideIntegrals:
    """Every mean square a ride assessment reads, from one adaptive integration (:func:`ride_mean_squares`).

    Components: the acceleration auto-spectrum of each operator, head and floor output, the relative
    displacement spectrum of each suspension link, and the 1997-weighted spectra ``|W|^2 S`` of each ride
    axis (operator, head, floor).  One-third-octave band limits are panel edges, so a band rms is a sum of
    panels.  *tabulated* ``(f, acc psd, disp psd)`` replaces the model response by the log-log interpolant
    of sampled spectra (``method="simulate"``).
    """

    def __init__(self, num, spectrum, lo, hi, operator, head, floor, links, modes, tabulated=None):
        self.num, self.spectrum, self.tabulated = num, spectrum, tabulated
        self.band, self.modes = (lo, hi), modes
        self.undamped = [m for m in modes if m.kind == "undamped" and lo <= m.frequency_hz <= hi]
        self.acc = list(dict.fromkeys([*operator.values(), *head.values(),
                                       *(o for o in floor.values() if o not in num.inputs)]))
        self.keys = [("acc", o) for o in self.acc] + [("disp", l) for l in links]
        items = [("acceleration", o, None) for o in self.acc] + [("displacement", l, None) for l in links]
        for group, mapping in (("operator", operator), ("head", head), ("floor", floor)):
            for axis, output in mapping.items():
                self.keys.append((group, axis))
                items.append(weighted_item(num, output, axis))
        self.index = {k: i for i, k in enumerate(self.keys)}
        bands = third_octave_bands(1.0, 80.0)
        self.centres = bands["nominal"]
        self.band_ok = (bands["lower"] >= lo - 1e-12) & (bands["upper"] <= hi + 1e-12)
        self.band_edges = list(zip(bands["lower"][self.band_ok], bands["upper"][self.band_ok]))
        breaks = [np.ravel(self.band_edges)] + ([tabulated[0]] if tabulated is not None else [])
        self.items, self.breaks = items, np.concatenate(breaks)
        self.q = ride_mean_squares(num, spectrum, items, lo, hi, modes=modes, breakpoints=self.breaks,
                                   segments=self.band_edges, segment_items=[self.index[("acc", o)] for o in self.acc],
                                   tabulated=tabulated)
        self.atol = np.array([MEAN_SQUARE_ATOL[k] for k, _, _ in items])
        totals = self.q.over()[0]
        if not np.all(np.isfinite(totals)):
            bad = [k[1] if k[0] in ("acc", "disp") else f"{k[0]} {k[1]} (weighted)"
                   for k, v in zip(self.keys, totals) if not math.isfinite(v)]
            raise RideError(f"the mean square of {', '.join(bad)} overflows (not finite) under excitation "
                            f"{spectrum.name}: the excitation or the response is out of range")

    @property
    def near_undamped(self) -> bool:
        """A mode of the analysed model in the band is damped below :data:`~symride.analysis.peaks.NEAR_UNDAMPED`
        (a peak on it would be unbounded)."""
        return self.tabulated is None and any(
            m.kind in ("undamped", "underdamped") and m.damping_ratio < NEAR_UNDAMPED
            and self.band[0] <= m.frequency_hz <= self.band[1] for m in self.modes)

    def peak(self, key: tuple[str, str], f: np.ndarray, values: np.ndarray) -> LazyPeak:
        """The largest value over the analysed range of the auto-spectrum *key* (``("acc", output)`` or
        ``("disp", link)``), sampled as *values* on *f*: the continuous curve's maximum, refined around the
        samples' maxima, the excitation's breakpoints and every damped natural frequency of the analysed
        model (:meth:`~symride.NumericModel.response_maximum`); of the tabulated spectra's interpolant
        under ``method="simulate"``.  Computed when first asked for (:class:`LazyPeak`)."""
        kind, name = key

        def response(g):
            return auto_spectra(self.num, {"acc": "acceleration", "disp": "displacement"}[kind], [name], g,
                                self.spectrum.at(g).input_matrix(self.num.inputs), self.tabulated)[name]

        if self.tabulated is not None:
            return LazyPeak(lambda: band_maximum(response, self.band, grid=f, values=values,
                                                 breakpoints=self.tabulated[0]))
        return LazyPeak(lambda: self.num.response_maximum(response, self.band, grid=f, values=values,
                                                          breakpoints=self.spectrum.breakpoints))

    def extra_weighted_rms(self, requests) -> dict:
        """``{(group, axis, weighting): weighted rms, "converged": bool}`` of the axes of the groups
        (``operator``, ``head``) under further weightings (a criterion's :meth:`~symride.criteria.table.Criterion.weightings`),
        by an integration of their own on the same panels (the ride's own integrals and their
        refinement do not change)."""
        requests = list(dict.fromkeys(requests))
        if not requests:
            return {}
        items = []
        for group, axis, weighting in requests:
            kind, name, _ = self.items[self.index[(group, axis)]]
            items.append((kind, name, weighting))
        q = ride_mean_squares(self.num, self.spectrum, items, *self.band, modes=self.modes,
                              breakpoints=self.breaks, tabulated=self.tabulated)
        values = q.over()[0]
        return {**{r: math.sqrt(max(float(v), 0.0)) for r, v in zip(requests, values)}, "converged": q.converged}

    def rms(self, key) -> tuple[float, float]:
        """``(rms, estimated relative error of the rms)`` of one component over the whole range."""
        v, e = self.q.over()
        i = self.index[key]
        ms = max(float(v[i]), 0.0)
        return math.sqrt(ms), (0.0 if e[i] <= self.atol[i] or ms == 0 else float(e[i]) / ms / 2)

    def band_rms(self, output: str) -> np.ndarray:
        """One-third-octave band rms (1-80 Hz nominal centres) of an acceleration output; NaN where the
        excitation's range does not cover the band."""
        out = np.full(self.centres.shape, np.nan)
        i = self.index[("acc", output)]
        out[self.band_ok] = [math.sqrt(max(float(self.q.over(lo, hi)[0][i]), 0.0)) for lo, hi in self.band_edges]
        return out

    def floor_weighted_rms(self, axis: str) -> float:
        """1997-weighted rms of the floor under the seat along *axis*."""
        return self.rms(("floor", axis))[0]

    def summary(self) -> dict:
        """The ``integration`` entry of the result."""
        errors = [self.rms(k)[1] for k in self.keys]
        return {"method": ("adaptive Gauss-Kronrod (G7-K15) on resonance-clustered panels"
                           + (", of the log-log interpolant of the Welch spectra" if self.tabulated else "")),
                "rtol": self.q.rtol, "converged": self.q.converged, "nodes": self.q.n_nodes,
                "max_relative_error": max(errors, default=0.0)}

    def warnings(self) -> list[str]:
        """A message when the integration ran out of evaluations before it converged."""
        if self.q.converged:
            return []
        why = "".join(f"; the undamped mode at {m.frequency_hz:.3g} Hz ({m.coordinate}) makes the mean square of "
                      "what it moves unbounded: the rms shown is a lower bound" for m in self.undamped)
        return [f"the integrals over frequency did not converge within {self.q.n_nodes} evaluations: "
                f"estimated relative error of an rms up to {self.summary()['max_relative_error']:.2g} "
                f"(target {self.q.rtol / 2:.1g}){why}"]


def band_assessment(axis: str, centres: np.ndarray, band: np.ndarray) -> tuple[np.ndarray, object, float]:
    """The ISO 2631 (1985) reading of one-third-octave band rms *band* (at nominal *centres*, NaN where a band is
    not covered) along ride *axis*: ``(weighted band rms, allowable exposure, k-factor)``.

    The bands weighted by the 1985 weighting of the axis' criterion (rotational axes unweighted, as the thesis
    does); the allowable exposure under the FDP boundary (:func:`~symride.criteria.iso2631_1985.allowable_exposure`;
    None for a rotational axis or no covered band); the k-factor (eq. 1.1) of the band with the largest value.
    The one reading of the bands, for a ride assessment and an identification study's exposure datum.

    Examples
    --------
    >>> c = np.array([1.0, 2.0, 4.0])
    >>> w, exposure, k = band_assessment("pitch", c, np.array([0.1, 0.2, np.nan]))
    >>> w.tolist()[:2], exposure
    ([0.1, 0.2], None)
    """
    crit = RIDE_AXES[axis].criterion
    weighted = iso85.old_weighting(crit, centres) * band
    covered = bool(np.any(np.isfinite(band)))
    exposure = iso85.allowable_exposure(centres, band, crit) if crit != "rotational" and covered else None
    kf = float(np.nanmax(iso97.k_factor(band, centres))) if covered else math.nan
    return weighted, exposure, kf


def _axis_ride(num, axis: str, output: str, f: np.ndarray, s: np.ndarray, integrals: _RideIntegrals,
               floor_rms: float | None, head: bool = False) -> AxisRide:
    """The ride along *axis* of *output* (spectrum *s* on *f* for plots; integrals from *integrals*)."""
    wname = RIDE_AXES[axis].weighting
    centres, band = integrals.centres, integrals.band_rms(output)
    weighted, exposure, kf = band_assessment(axis, centres, band)
    rms, e1 = integrals.rms(("acc", output))
    wrms, e2 = integrals.rms(("head" if head else "operator", axis))
    return AxisRide(axis, output, f, s, rms, centres, band, weighted, exposure, wname, wrms, floor_rms, kf,
                    num.psd_units([output])[0], max(e1, e2), integrals.peak(("acc", output), f, s))
