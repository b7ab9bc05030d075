"""Transmissibility under a harmonic base input: the computation behind ``symride harmonic``.

:func:`harmonic_transmissibility` takes a model, an input, an output, the
frequencies and the amplitude of the base input (an acceleration, or a
displacement ``X`` whose acceleration is ``X w^2``), chooses the method once
(:func:`~symride.nonlinear.methods.resolve_method`: the linear response of a
linear model, the describing-function linearization of a nonlinear one, time
integration under a control law) and returns a :class:`HarmonicTransmissibility`:
the transmissibility at each frequency, its units, what the method says of
each point (friction lock-up, jumps, convergence, on/off peaks of a
semi-active damper) and the largest transmissibility over the band the
frequencies span (the continuous curve's maximum for ``linear`` and
``eqlin``, a sample for ``simulate``).  Its :meth:`~HarmonicTransmissibility.as_dict`
is the ``symride harmonic --json`` document; the command line only formats it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import SymrideError
from .excitation.harmonic import AMPLITUDE_KINDS, base_acceleration_amplitude
from .laws import has_switched_law
from .model import Model
from .nonlinear.methods import METHODS, method_problem, resolve_method

# the compiled (numba) modules are imported where a nonlinear method needs them: a linear response stays light

__all__ = [
    "HarmonicError",
    "HarmonicTransmissibility",
    "harmonic_transmissibility",
    "HARMONIC_METHODS",
    "MAX_HARMONIC_AMPLITUDE",
]

#: the methods of a harmonic response (``auto`` resolved by :func:`~symride.nonlinear.methods.resolve_method`)
HARMONIC_METHODS = tuple(METHODS)
#: the largest base acceleration amplitude (m/s^2 or rad/s^2) and amplitude accepted
MAX_HARMONIC_AMPLITUDE = 1e4


class HarmonicError(SymrideError, ValueError):
    """A harmonic response cannot be set up (an amplitude out of range, unknown names, a control law
    without a semi-active damper)."""


@dataclass(frozen=True)
class HarmonicTransmissibility:
    """The transmissibility of one output under a harmonic base input at each frequency.

    Attributes
    ----------
    model, parameter_set, input, output, method : str
        ``method`` is the resolved one (``linear``, ``eqlin`` or ``simulate``).
    frequency_hz : ndarray
        As given.
    amplitude : float
        As given, of ``amplitude_kind`` (``acceleration`` or ``displacement``).
    acceleration_amplitude : ndarray
        The base acceleration amplitude at each frequency.
    transmissibility : ndarray
        ``|output| / |input|`` (first harmonic, or the peak for a semi-active damper under ``simulate``).
    units : dict
        ``amplitude_unit``, ``transmissibility_unit``, and ``input_unit`` (of the base acceleration).
    details : dict
        What the method adds, per frequency (JSON-ready): ``linear``: ``ignored_nonlinear``; ``eqlin``:
        ``locked``, ``stick_slip``, ``multivalued``, ``branches``, ``converged``, ``status``, ``message``;
        ``simulate``: ``control``, ``first_harmonic``, ``converged`` and, with a semi-active damper,
        ``peak_on`` and ``peak_off``.
    peak : dict or None
        The largest transmissibility over the band (two or more distinct frequencies): the continuous
        curve's maximum (``refined`` true) or, under ``simulate``, the largest listed value.
    """

    model: str
    parameter_set: str
    input: str
    output: str
    method: str
    frequency_hz: np.ndarray
    amplitude: float
    amplitude_kind: str
    acceleration_amplitude: np.ndarray
    transmissibility: np.ndarray
    units: dict
    details: dict = field(default_factory=dict)
    peak: dict | None = None
    has_nonlinear_laws: bool = False

    @property
    def description(self) -> str:
        """How the transmissibility was computed, in words."""
        return {
            "linear": "linear links only" if self.has_nonlinear_laws else "linear",
            "eqlin": "equivalent linearization",
            "simulate": "time integration",
        }[self.method]

    def as_dict(self) -> dict:
        """The ``symride harmonic --json`` document."""
        data = {
            "model": self.model,
            "method": self.method,
            "input": self.input,
            "output": self.output,
            "amplitude": self.amplitude,
            "amplitude_kind": self.amplitude_kind,
            "amplitude_unit": self.units["amplitude_unit"],
            "transmissibility_unit": self.units["transmissibility_unit"],
            "frequency_hz": self.frequency_hz.tolist(),
        }
        if self.amplitude_kind == "displacement":
            data["acceleration_amplitude"] = self.acceleration_amplitude.tolist()
        details = dict(self.details)
        data.update({k: details.pop(k) for k in ("ignored_nonlinear", "control") if k in details})
        data["transmissibility"] = self.transmissibility.tolist()
        data.update(details)
        if self.peak is not None:
            data["peak"] = self.peak
        return data


def harmonic_transmissibility(
    model: Model,
    input: str,
    output: str,
    freqs_hz: Sequence[float],
    amplitude: float,
    set: str | None = None,
    /,
    *,
    params: Mapping[str, float] | None = None,
    amplitude_kind: str = "acceleration",
    method: str = "auto",
    control: str | None = None,
) -> HarmonicTransmissibility:
    """The transmissibility *output* / *input* under a harmonic base input at each of *freqs_hz*.

    Parameters
    ----------
    model : Model
    input, output : str
        A model input (``z0``) and a coordinate, link or output.
    freqs_hz : sequence of float
        Frequencies (Hz), each finite, > 0 and <= 10 kHz.
    amplitude : float
        Base acceleration amplitude (m/s^2, rad/s^2 for a rotational input) or, with
        ``amplitude_kind="displacement"``, displacement amplitude (m, rad); in (0, 10000], and a base
        acceleration of at most 10000 at every frequency.
    set : parameter set (default ``"nominal"``)
    params : parameter values over the set's, ``{name: value}``
    amplitude_kind : ``"acceleration"`` (default) or ``"displacement"``
    method : one of :data:`HARMONIC_METHODS`; ``"auto"``: ``simulate`` under a *control* law, ``eqlin`` for a
        model with nonlinear laws, else ``linear`` (:func:`~symride.nonlinear.methods.resolve_method`)
    control : control law of a semi-active damper (``passive``, ``skyhook``, ``scheme1``, ``scheme2``):
        time integration only

    Raises
    ------
    HarmonicError
        A bad amplitude, frequency, method or amplitude kind, an unknown input or output, a control law on a
        model without a semi-active damper or under a method other than ``simulate``.

    Examples
    --------
    >>> from symride import load
    >>> r = harmonic_transmissibility(load("cab5"), "z0", "z2", [0.01, 0.02], 1.0)
    >>> r.method, r.transmissibility.round(4).tolist(), r.units["transmissibility_unit"]
    ('linear', [1.0001, 1.0003], '-')
    >>> r = harmonic_transmissibility(load("seat_longitudinal"), "x0", "x1", [0.2, 1.46], 0.1, "optimal")
    >>> r.method, r.details["locked"]
    ('eqlin', [True, True])
    """
    freqs = np.asarray(freqs_hz, dtype=float).reshape(-1)
    if freqs.size == 0 or not np.all(np.isfinite(freqs)) or np.any(freqs <= 0) or np.any(freqs > 1e4):
        raise HarmonicError("frequencies must be finite, > 0 and <= 10000 Hz")
    if isinstance(amplitude, bool) or not (
        isinstance(amplitude, (int, float)) and math.isfinite(amplitude) and 0 < amplitude <= MAX_HARMONIC_AMPLITUDE
    ):
        raise HarmonicError(f"amplitude must be a finite number in (0, {MAX_HARMONIC_AMPLITUDE:g}], got {amplitude!r}")
    if amplitude_kind not in AMPLITUDE_KINDS:
        raise HarmonicError(
            f"unknown amplitude kind {str(amplitude_kind)[:40]!r} (valid: {', '.join(AMPLITUDE_KINDS)})"
        )
    if method_problem(method, HARMONIC_METHODS):
        raise HarmonicError(method_problem(method, HARMONIC_METHODS))
    accel = base_acceleration_amplitude(amplitude, freqs, amplitude_kind)
    if np.max(accel) > MAX_HARMONIC_AMPLITUDE:
        raise HarmonicError(
            f"amplitude {amplitude:g} ({amplitude_kind}) means a base acceleration of "
            f"{np.max(accel):.3g} at {freqs[np.argmax(accel)]:.3g} Hz; at most "
            f"{MAX_HARMONIC_AMPLITUDE:g}"
        )
    num = model.numeric(set, **dict(params or {}))
    if input not in num.inputs:
        raise HarmonicError(f"model {model.name!r} has no input {str(input)[:40]!r} (valid: {', '.join(num.inputs)})")
    if output not in model.symbolic.output_names:
        raise HarmonicError(
            f"model {model.name!r} has no output {str(output)[:40]!r} (valid: {', '.join(model.symbolic.output_names)})"
        )
    semi = has_switched_law(num)
    method = resolve_method(method, num, control)
    if control is not None and not semi:
        raise HarmonicError(f"a control law needs a semi-active damper; model {model.name!r} has none")
    if control is not None and method != "simulate":
        raise HarmonicError("a control law applies to method simulate (the linearized damper is the passive one)")
    if control is not None:
        try:
            from .nonlinear import control as _control  # numba: only for the methods that need it

            _control.control_law(control)
        except SymrideError as exc:
            raise HarmonicError(str(exc)) from None
    in_unit = "rad/s^2" if model.symbolic.variable(input).quantity == "rotation" else "m/s^2"
    out_unit = "rad" if model.symbolic.output_quantity(output) == "rotation" else "m"
    units = {
        "input_unit": in_unit,
        "amplitude_unit": in_unit if amplitude_kind == "acceleration" else in_unit.split("/")[0],
        "transmissibility_unit": "-" if in_unit.startswith(out_unit + "/") else f"{out_unit}/{in_unit.split('/')[0]}",
    }
    details: dict = {}
    result = None
    if method == "linear":
        t = num.transmissibility(freqs, output, input)
        ignored = [{"name": law.link, "kind": law.kind} for law in num.nonlinear_laws]
        if ignored:
            details["ignored_nonlinear"] = ignored
    elif method == "eqlin":
        from .nonlinear import eqlin as _eqlin  # numba: only for the methods that need it

        result = _eqlin.harmonic_linearization(num, input, accel, freqs, [output])
        t = result.transmissibility(output)
        details.update(
            {
                "locked": result.locked.any(axis=1).tolist(),
                "stick_slip": result.stick_slip.any(axis=1).tolist(),
                "multivalued": result.multivalued.tolist(),
                "branches": [
                    {
                        "frequency_hz": b.freq_hz,
                        "transmissibility": b.transmissibility[output],
                        "stable": b.stable,
                        "amplitude_U": b.U,
                    }
                    for b in result.branches
                ],
                "converged": result.converged.tolist(),
                "status": result.status,
                "message": result.message,
            }
        )
    else:
        from .nonlinear import simulate as _simulate  # numba: only for the methods that need it

        sim = _simulate.Simulator(num, control or "passive")
        responses = [sim.harmonic(input, a, f, output) for a, f in zip(accel, freqs)]
        details["control"] = control or "passive"
        t = [r.transmissibility for r in responses]
        details.update(
            {"first_harmonic": [r.first_harmonic for r in responses], "converged": [r.converged for r in responses]}
        )
        if semi:
            details["peak_on"] = [r.peak_on if r.peak_on is not None else 0.0 for r in responses]
            details["peak_off"] = [r.peak_off if r.peak_off is not None else 0.0 for r in responses]
    t = np.asarray(t, dtype=float)
    peak = None
    if np.unique(freqs).size >= 2:
        peak = _peak(num, input, output, method, freqs, t, details.get("converged"), result, amplitude_kind)
    return HarmonicTransmissibility(
        model.name,
        num.set_name,
        input,
        output,
        method,
        freqs,
        float(amplitude),
        amplitude_kind,
        accel,
        t,
        units,
        details,
        peak,
        bool(num.nonlinear_laws),
    )


def _peak(
    num, input: str, output: str, method: str, freqs: np.ndarray, t: np.ndarray, converged, result, amplitude_kind: str
) -> dict:
    """The largest transmissibility over the band the frequencies span.

    ``linear``: the continuous curve's maximum (:meth:`~symride.analysis.frequency.FrequencyResponse.maximum`).
    ``eqlin``: the linearization solved again between the listed frequencies around its maximum
    (:func:`~symride.nonlinear.eqlin.harmonic_maximum`), with the upper stable branch where a jump rises above
    it.  ``simulate``: the largest listed value, a sample (``refined`` false, with the neighbouring listed
    frequencies).
    """
    ok = np.isfinite(t) & np.asarray([True] * t.size if converged is None else converged, dtype=bool)
    i = int(np.argmax(np.where(ok, t, -np.inf)))
    listed = {"largest_listed": float(t[i]), "largest_listed_hz": float(freqs[i])}
    if method == "simulate":
        order = np.sort(np.unique(freqs))
        k = int(np.searchsorted(order, freqs[i]))
        return {
            "value": float(t[i]),
            "frequency_hz": float(freqs[i]),
            "refined": False,
            "unbounded": False,
            "warning": "",
            **listed,
            "bracket_hz": [float(order[max(k - 1, 0)]), float(order[min(k + 1, order.size - 1)])],
        }
    if method == "linear":
        peak = num.response(freqs, [output]).maximum(output, input, (freqs.min(), freqs.max()))
    else:
        from .nonlinear import eqlin as _eqlin  # numba: only for the methods that need it

        peak = _eqlin.harmonic_maximum(num, result, output, amplitude_kind=amplitude_kind)
        upper = _eqlin.harmonic_maximum(num, result, output, amplitude_kind=amplitude_kind, branch="upper")
        if upper.value > peak.value * (1 + 1e-9):  # a jump whose upper stable branch rises above
            listed["upper_branch"] = {"value": float(upper.value), "frequency_hz": float(upper.frequency)}
    return {**peak.as_dict(), "refined": True, "warning": peak.warning, **listed}
