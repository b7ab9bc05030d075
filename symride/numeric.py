"""A model evaluated for one parameter set: arrays and linear analysis.

:class:`NumericModel` holds the numeric M, C, K, Cf, Kf (and link geometry)
of a model for given parameter values, validated at construction: every
value finite and within its quantity's rule (masses and inertias > 0...),
and M symmetric positive definite.  It offers the linear analyses of
:mod:`symride.analysis` on those arrays.

The linear analysis uses the linear links (springs, viscous dampers); the
nonlinear laws are listed in :attr:`NumericModel.nonlinear_laws` for the
nonlinear methods.

What is derived from a numeric model and kept (the modal expansion of its
receptance here, the nonlinear links in :mod:`symride.nonlinear.eqlin`) is
kept by the module that derives it, in a :class:`~symride._derived.DerivedCache`
keyed by the model object: a NumericModel holds only its values and arrays,
a copy (:meth:`NumericModel.with_link_coefficients`) starts with no derived
values, and a pickled model carries none.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace

import lazy_loader
import numpy as np

control = lazy_loader.load("control")  # imported on first use (about a second)

from ._blas import single_thread
from ._derived import DerivedCache
from ._io import clip, excerpt
from ._names import did_you_mean
from .analysis.frequency import (
    QUANTITY_ORDER,
    FrequencyResponse,
    ModalBasis,
    apply_outputs,
    modal_basis,
    receptance,
    scale_to,
)
from .analysis.modes import ModalResult, compute_modes
from .analysis.spectra import ModelSpectra, PSDResponse, as_cross_spectra, output_auto_psd, output_psd
from .analysis.statespace import state_matrices, to_statespace
from .codegen import LawCoefficients, compile_model
from .errors import NumericModelError, ParameterError
from .symbolic.laws import force_law_class
from .symbolic.quantities import QUANTITIES, plain_number
from .symbolic.system import SymbolicModel

__all__ = ["NumericModel", "MODAL_BASES"]

#: the checked modal expansion of each numeric model's receptance (:meth:`NumericModel.modal_basis`)
MODAL_BASES = DerivedCache("modal expansions of numeric models", maxsize=256, max_keys=1)

_PSD_UNITS = {
    ("translation", "displacement"): "m^2/Hz",
    ("translation", "velocity"): "(m/s)^2/Hz",
    ("translation", "acceleration"): "(m/s^2)^2/Hz",
    ("rotation", "displacement"): "rad^2/Hz",
    ("rotation", "velocity"): "(rad/s)^2/Hz",
    ("rotation", "acceleration"): "(rad/s^2)^2/Hz",
}


class NumericModel:
    """Numeric arrays of a symbolic model for one set of parameter values.

    Parameters
    ----------
    symbolic : SymbolicModel
    values : mapping of str to float
        A value for every primary parameter.
    set_name : str, optional
        Name of the parameter set the values came from (for reports).

    Raises
    ------
    ParameterError
        A value is missing, not finite or breaks its quantity's rule; all
        such problems are listed together.
    NumericModelError
        The mass matrix is not symmetric positive definite.

    Examples
    --------
    >>> import symride
    >>> num = symride.load("seat_onoff").numeric("optimal")
    >>> num.M, num.K
    (array([[89.5]]), array([[7167.]]))
    """

    def __init__(self, symbolic: SymbolicModel, values: Mapping[str, float], set_name: str | None = None):
        self.symbolic = symbolic
        self.name = symbolic.name
        self.set_name = set_name
        compiled = compile_model(symbolic)
        problems = []
        primary = []
        for p in symbolic.primary_parameters:
            if p.name not in values:
                problems.append(f"{p.name}: no value given")
                primary.append(np.nan)
                continue
            v = values[p.name]
            if not plain_number(v):
                problems.append(
                    f"{p.name}: value must be a plain number (not a boolean or text), got "
                    f"{type(v).__name__} {clip(repr(v), 60)}"
                )
                primary.append(np.nan)
                continue
            v = float(v)
            reason = QUANTITIES[p.quantity].check(v)
            if reason:
                problems.append(f"{p.name} {reason}")
            primary.append(v)
        if problems:
            raise ParameterError([f"model {self.name!r}: {p}" for p in problems])
        arrays = compiled.evaluate(primary)
        values_all = dict(zip(compiled.argument_names, primary))
        for name, v, p in zip(compiled.derived_names, arrays["derived"], symbolic.derived_parameters):
            reason = QUANTITIES[p.quantity].check(float(v))
            if reason:
                problems.append(f"derived parameter {name} = {p.expr} {reason}")
            values_all[name] = float(v)
        for key in ("M", "C", "K", "Cf", "Kf"):
            if not np.all(np.isfinite(arrays[key])):
                problems.append(f"matrix {key} has non-finite entries")
        if problems:
            raise ParameterError([f"model {self.name!r}: {p}" for p in problems])
        self.values: dict[str, float] = values_all
        for key in ("M", "C", "K", "Cf", "Kf", "G", "G0"):
            arr = arrays[key]
            arr.setflags(write=False)
            setattr(self, key, arr)
        self.laws: list[LawCoefficients] = arrays["laws"]
        self._Y, self._Y0 = arrays["Y"], arrays["Y0"]
        self._output_index = {name: i for i, name in enumerate(compiled.output_names)}
        self._check_mass_matrix()

    def _check_mass_matrix(self):
        M = self.M
        scale = max(np.abs(M).max(), 1e-300)
        if np.max(np.abs(M - M.T)) > 1e-12 * scale:  # (np.allclose's rtol=0 test, without its overhead: M is finite)
            raise NumericModelError(f"model {self.name!r}: mass matrix is not symmetric")
        eig = np.linalg.eigvalsh(M)
        if eig.min() <= 1e-12 * scale:
            vec = np.linalg.eigh(M)[1][:, 0]
            involved = [c for c, x in zip(self.coordinates, vec) if abs(x) > 1e-6]
            raise NumericModelError(
                f"model {self.name!r}: mass matrix is singular or not positive definite "
                f"(smallest eigenvalue {eig.min():.3g}, largest {eig.max():.3g}); the deficient motion "
                f"involves {', '.join(involved)}. Check the masses and inertias of the parameter set"
            )

    # ---------------------------------------------------------------- names
    @property
    def coordinates(self) -> list[str]:
        """Coordinate names in contract order."""
        return [c.name for c in self.symbolic.coordinates]

    @property
    def inputs(self) -> list[str]:
        """Input names in contract order."""
        return [c.name for c in self.symbolic.inputs]

    @property
    def nonlinear_laws(self) -> list[LawCoefficients]:
        """Coefficients of the nonlinear force laws (ignored by the linear analysis)."""
        return [law for law in self.laws if not force_law_class(law.kind, f"model {self.name!r}").linear]

    @property
    def output_names(self) -> list[str]:
        """Every name an output may take: coordinates, links (their deflections) and declared outputs."""
        return list(self._output_index)

    def output_rows(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        """Numeric ``(a, b)`` rows with ``y = a.q + b.q0`` for each output name.

        Parameters
        ----------
        names : sequence of str
            Coordinates, links (their deflection) or named outputs."""
        index = []
        for name in names:
            if name not in self._output_index:
                raise KeyError(
                    f"model {self.name!r} has no output {excerpt(str(name))}"
                    f"{did_you_mean(name, self._output_index)} (valid: {', '.join(self._output_index)})"
                )
            index.append(self._output_index[name])
        return self._Y[index], self._Y0[index]

    # -------------------------------------------------------------- analysis
    def state_matrices(self, *, rates: bool = False):
        """``(A, B, C, D)`` arrays; see :mod:`symride.analysis.statespace`.

        Parameters
        ----------
        rates : bool
            Append the coordinate rates to the outputs."""
        return state_matrices(self.M, self.C, self.K, self.Cf, self.Kf, rates=rates)

    def state_space(self, *, rates: bool = False) -> control.StateSpace:
        """python-control StateSpace: inputs = input displacements, outputs = coordinates.

        Parameters
        ----------
        rates : bool
            With True the coordinate rates follow the coordinates in the outputs.
        """
        return to_statespace(
            self.M, self.C, self.K, self.Cf, self.Kf, self.coordinates, self.inputs, rates=rates, name=self.name
        )

    def modes(self) -> ModalResult:
        """Modes of the linear model, sorted by frequency (on one BLAS thread: the matrices are small)."""
        with single_thread():
            return compute_modes(self.M, self.C, self.K, self.coordinates, model=self.name)

    @staticmethod
    def _freqs(freqs_hz) -> np.ndarray:
        f = np.asarray(freqs_hz, dtype=float).reshape(-1)
        if f.size == 0 or not (f.min() >= 0 and f.max() < np.inf):  # NaN fails the first comparison
            raise ValueError(f"frequencies must be finite and >= 0 Hz, got {f[:5]}{'...' if f.size > 5 else ''}")
        return f

    def modal_basis(self) -> ModalBasis | None:
        """The checked modal expansion of the receptance, computed once per numeric model (None when the
        model needs the direct solve: a (nearly) defective state matrix, or checks that fail); kept in
        :data:`MODAL_BASES`."""
        return MODAL_BASES.get(self, lambda: modal_basis(self.M, self.C, self.K, self.Cf, self.Kf))

    def _response(self, f: np.ndarray, rows: tuple | None = None) -> np.ndarray:
        """Receptance (``rows`` None) or the outputs of ``rows = (rows_q, rows_q0)`` at *f* (Hz)."""
        basis = self.modal_basis() if f.size >= 8 else None
        if basis is not None:
            w = 2 * np.pi * f
            covering = basis.covering(w, self.M, self.C, self.K, self.Cf, self.Kf)
            if covering is not None:
                if covering is not basis:  # checked at the new ends too: remember the wider range
                    MODAL_BASES.replace(self, covering)
                return covering.response(w, *(rows or ()))
        # small grids, defective models, a mode without damping (the direct solve names a resonance on the grid)
        H = receptance(self.M, self.C, self.K, self.Cf, self.Kf, f, method="direct")
        return H if rows is None else apply_outputs(H, *rows)

    def frequency_response(self, freqs_hz, outputs: Sequence[str] | None = None) -> np.ndarray:
        """Complex response ``(n_freq, n_out, n_input)``: output displacement per unit input displacement.

        Without *outputs* the outputs are the coordinates, in the order of :attr:`coordinates`;
        otherwise any coordinate, link (its deflection) or named output.
        The same numbers are acceleration per unit input acceleration.  The
        array may be a view in which each transfer function ``[:, i, j]``
        is contiguous (see :meth:`ModalBasis.response`).

        Parameters
        ----------
        freqs_hz : array_like
            Frequencies (Hz).
        outputs : sequence of str, optional
            Coordinates, links or named outputs (default: the coordinates).
        """
        f = self._freqs(freqs_hz)
        if outputs is None or list(outputs) == self.coordinates:
            return self._response(f)
        return self._response(f, self.output_rows(list(outputs)))

    def response(self, freqs_hz, outputs: Sequence[str] | None = None) -> FrequencyResponse:
        """:class:`FrequencyResponse` result (with ``.plot()``) for *outputs* (default: coordinates); its
        :meth:`~FrequencyResponse.maximum` and :meth:`~FrequencyResponse.peak` are the continuous curves'
        maxima, evaluated on this model off the grid.

        Parameters
        ----------
        freqs_hz : array_like
            Frequencies (Hz).
        outputs : sequence of str, optional
            Coordinates, links or named outputs (default: the coordinates)."""
        f = self._freqs(freqs_hz)
        outputs = list(outputs) if outputs is not None else self.coordinates
        unit = {"translation": "m", "rotation": "rad"}
        return FrequencyResponse(
            f,
            self.frequency_response(f, outputs),
            outputs,
            self.inputs,
            self.name,
            [unit.get(self.symbolic.output_quantity(o), "?") for o in outputs],
            [unit.get(c.quantity, "?") for c in self.symbolic.inputs],
            source=self,
        )

    def response_maximum(
        self,
        response: Callable[[np.ndarray], np.ndarray],
        band: tuple[float, float],
        *,
        grid: np.ndarray | None = None,
        values: np.ndarray | None = None,
        breakpoints=(),
    ):
        """The maximum over *band* (Hz) of *response*, a function of frequency built on this model's response
        (a transmissibility, an output PSD under an input spectrum), as a
        :class:`~symride.analysis.peaks.BandMaximum`: the continuous curve's, refined around the seeds'
        maxima (*grid* and its *values*, when given), the input's *breakpoints* and every damped natural
        frequency of this model (:func:`~symride.analysis.peaks.band_maximum`).

        A frequency at which the dynamic stiffness is exactly singular (a mode without damping) is evaluated
        a relative 1e-9 beside it; a maximum on a mode without damping is infinite (``value`` inf at the
        mode's frequency, ``unbounded``).

        Parameters
        ----------
        response : callable
            Frequencies (Hz, an array) -> the response's values there.
        band : (float, float)
            The band (Hz).
        grid, values : numpy.ndarray, optional
            Seed frequencies and the response at them.
        breakpoints : sequence of float
            The input's breakpoints (Hz), where the response may have a kink.
        """
        from .analysis import peaks as _peaks  # scipy.optimize: when a peak is asked for, not at start-up

        def safe(g):
            try:
                return response(g)
            except np.linalg.LinAlgError:
                return response(np.asarray(g, dtype=float) * (1 + 1e-9))

        peak = _peaks.band_maximum(safe, band, grid=grid, values=values, modes=self.modes(), breakpoints=breakpoints)
        if peak.dominant_mode is not None and peak.dominant_mode[1] == 0:
            return replace(peak, value=math.inf, frequency=peak.dominant_mode[0])
        return peak

    def transmissibility(self, freqs_hz, output: str, input: str) -> np.ndarray:
        """``|output acceleration / input acceleration|`` at each frequency.

        Parameters
        ----------
        freqs_hz : array_like
            Frequencies (Hz).
        output : str
            A coordinate, link or named output.
        input : str
            An input displacement."""
        if input not in self.inputs:
            raise KeyError(
                f"model {self.name!r} has no input {excerpt(str(input))}{did_you_mean(input, self.inputs)} "
                f"(valid: {', '.join(self.inputs)})"
            )
        H = self.frequency_response(freqs_hz, [output])
        return np.abs(H[:, 0, self.inputs.index(input)])

    def psd_units(self, outputs: Sequence[str], quantity: str = "acceleration") -> list[str]:
        """PSD unit of each output for *quantity* (``(m/s^2)^2/Hz``, ``rad^2/Hz``...).

        Parameters
        ----------
        outputs : sequence of str
            Output names.
        quantity : {"acceleration", "velocity", "displacement"}
            What the spectra are of."""
        return [_PSD_UNITS[(self.symbolic.output_quantity(o), quantity)] for o in outputs]

    def output_psd(
        self,
        freqs_hz,
        input_psd,
        outputs: Sequence[str] | None = None,
        *,
        quantity: str = "acceleration",
        input_quantity: str = "acceleration",
        cross: bool = True,
    ) -> PSDResponse:
        """Output spectra ``H S_in H^H`` for input spectra at *freqs_hz*.

        Parameters
        ----------
        freqs_hz : (n_freq,) array
        input_psd : (n_freq, m, m) or (n_freq, m) array
            Cross-spectral matrix of the inputs (or uncorrelated auto-spectra),
            of *input_quantity*, one-sided per Hz.
        outputs : names, default the coordinates
        quantity : {"acceleration", "velocity", "displacement"}
            What the output spectra are of.
        input_quantity : same choices
            What the input spectra are of.
        cross : bool
            Also compute the cross-spectra between the outputs (``S``); with
            ``False`` only the auto-spectra, O(n_out) instead of O(n_out^2)
            in time and memory (what ride assessments read).
        """
        for q in (quantity, input_quantity):
            if q not in ("acceleration", "velocity", "displacement"):
                raise ValueError(f"quantity must be acceleration, velocity or displacement, got {q!r}")
        f = self._freqs(freqs_hz)
        if QUANTITY_ORDER[quantity] < QUANTITY_ORDER[input_quantity] and np.any(f == 0):
            raise ValueError(
                f"a {quantity} spectrum from {input_quantity} inputs divides by the frequency: "
                "start the frequency grid above 0 Hz"
            )
        outputs = list(outputs) if outputs is not None else self.coordinates
        S_in = as_cross_spectra(input_psd, f.size, len(self.inputs))
        H = scale_to(self.frequency_response(f, outputs), f, quantity, input_quantity)
        units = self.psd_units(outputs, quantity)
        source = ModelSpectra(self, f, S_in, outputs, quantity, input_quantity)  # integrals off the grid
        if not cross:
            return PSDResponse(
                f, None, outputs, quantity, units, self.name, auto=output_auto_psd(H, S_in), source=source
            )
        return PSDResponse(f, output_psd(H, S_in), outputs, quantity, units, self.name, source=source)

    def with_link_coefficients(self, damping=None, stiffness=None, label: str = "linearized") -> NumericModel:
        """A copy whose links carry extra viscous damping and stiffness (equivalent linearization).

        *damping* and *stiffness* map link names to coefficients added as
        ``c g g^T`` to C (``c g g0^T`` to Cf) and ``k g g^T`` to K (``k g g0^T``
        to Kf).  The copy has no nonlinear laws left to ignore.

        Parameters
        ----------
        damping : mapping of str to float, optional
            Link name -> viscous damping added on that link, in N s/m (N m s/rad for a rotational link);
            default none.
        stiffness : mapping of str to float, optional
            Link name -> stiffness added on that link, in N/m (N m/rad for a rotational link); default none.
        label : str
            What the copy's ``set_name`` appends in parentheses (default ``"linearized"``).

        Raises
        ------
        KeyError
            A name that is none of the model's links (the valid ones are listed).
        """
        damping, stiffness = dict(damping or {}), dict(stiffness or {})
        names = [l.name for l in self.symbolic.links]
        unknown = sorted((set(damping) | set(stiffness)) - set(names))
        if unknown:
            raise KeyError(f"model {self.name!r} has no links {unknown} (valid: {', '.join(names)})")
        new = copy.copy(self)  # another object: no derived values (they are kept by object, not in it)
        C, K, Cf, Kf = (getattr(self, k).copy() for k in ("C", "K", "Cf", "Kf"))
        for name, c in damping.items():
            i = names.index(name)
            C += c * np.outer(self.G[i], self.G[i])
            Cf += c * np.outer(self.G[i], self.G0[i])
        for name, k in stiffness.items():
            i = names.index(name)
            K += k * np.outer(self.G[i], self.G[i])
            Kf += k * np.outer(self.G[i], self.G0[i])
        for key, arr in (("C", C), ("K", K), ("Cf", Cf), ("Kf", Kf)):
            arr.setflags(write=False)
            setattr(new, key, arr)
        new.laws = [l for l in self.laws if force_law_class(l.kind, f"model {self.name!r}").linear]
        new.set_name = f"{self.set_name} ({label})"
        return new

    def __repr__(self):
        return f"<NumericModel {self.name!r} ({self.set_name or 'custom values'})>"
