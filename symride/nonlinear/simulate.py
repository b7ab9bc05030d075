"""Time integration of the nonlinear models: harmonic steady state and random response.

:class:`Simulator` compiles nothing itself: it hands the numeric model's
arrays and link tables to the numba kernels of
:mod:`symride.nonlinear.kernels` (compiled once per machine and cached on
disk).  Integrators are a name -> class table (:data:`INTEGRATORS`):
``rk4`` (fixed step) and ``dopri`` (Dormand-Prince 5(4), adaptive).

A fixed step that is too large for the model is refused before any
integration: RK4 is unstable beyond ``w h = 2.8`` and inaccurate well below
it, so ``w_max h`` must not exceed :data:`MAX_OMEGA_H` (``w_max`` the highest
natural frequency with every limit stop engaged).

Harmonic steady state: the model starts moving rigidly with the base and
is integrated period by period; the transient is discarded once the peak
and first-harmonic amplitude of the output acceleration change by less than
``tol`` over three successive periods.  Transmissibilities are those of the
last period.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import lazy_loader
import numpy as np

from ..errors import ForceLawError, SymrideError
from ..excitation.harmonic import AMPLITUDE_KINDS, base_acceleration_amplitude
from ..excitation.spectrum import axis_of_input
from ..excitation.timeseries import SineSeries, TimeHistory
from ..laws import law_physics
from ..numeric import NumericModel
from . import events, kernels, rhsgen
from .control import ControlLaw, control_law
from .eqlin import harmonic_linearization

sfft = lazy_loader.load("scipy.fft", suppress_warning=True)  # imported on first use (start-up time)

__all__ = [
    "SimulationError",
    "Integrator",
    "RK4",
    "DormandPrince",
    "INTEGRATORS",
    "Simulator",
    "SimulationResult",
    "HarmonicResponse",
    "MAX_OMEGA_H",
    "MAX_STEPS_PER_PERIOD",
    "MAX_RANDOM_STEPS",
]

#: largest w_max h accepted for the fixed-step RK4 (stability needs < 2.8; accuracy much less)
MAX_OMEGA_H = 0.5
#: a harmonic simulation refuses frequencies needing more fixed steps than this per period
MAX_STEPS_PER_PERIOD = 400_000
#: a random simulation refuses runs needing more fixed steps than this
MAX_RANDOM_STEPS = 50_000_000
#: base excitations with more harmonics than this are tabulated (see kernels)
TABLE_MIN_HARMONICS = 8


def _uniform_grid(w) -> tuple[float, float, np.ndarray] | None:
    """``(f0, df, k)`` with ``w = 2 pi (f0 + k df)``, k whole numbers from 0, when the harmonics lie on a grid."""
    f = np.asarray(w, dtype=float) / (2 * math.pi)
    if f.size < 2 or f[0] < 0:
        return None
    df = float(f[1] - f[0])
    if not df > 0:
        return None
    k = (f - f[0]) / df
    kk = np.round(k)
    if np.any(np.abs(k - kk) > 1e-9 * max(1.0, float(kk[-1]))) or np.any(np.diff(kk) <= 0):
        return None
    return float(f[0]), df, kk.astype(np.int64)


def _base_table_fft(t_start, t_end, w, ca, grid, dt_max):
    """The base table (see :meth:`Simulator.base_table`) by inverse FFT: harmonics ``f0 + k df`` are a carrier
    times a series periodic in ``1/df``, so one period of ``N = 1/(df dt)`` samples is one inverse FFT per
    input and derivative (x, v, a, jerk, snap), tiled and multiplied by the carrier
    (:func:`~symride.nonlinear.kernels.tile_periodic`).  Returns the table and its step."""
    f0, df, k = grid
    N = sfft.next_fast_len(int(math.ceil(1.0 / (df * dt_max))))  # a size the FFT does fast
    dt = 1.0 / (N * df)
    t0 = t_start - dt
    n = int(math.ceil((t_end - t_start) / dt)) + 3
    iw = 1j * np.asarray(w, dtype=float)
    m = ca.shape[1]
    base = ca * np.exp(2j * math.pi * k * df * t0)[:, None]  # (K, m), phases at t0
    spectrum = np.zeros((N, 5 * m), dtype=complex)
    for p, power in enumerate((-2, -1, 0, 1, 2)):
        spectrum[k, p * m : (p + 1) * m] = base * (iw**power)[:, None]
    period = sfft.ifft(spectrum, axis=0, workers=1) * N  # sum_k c_k e^{i 2 pi k j / N}
    table = np.empty((1 + m, n, 5))
    kernels.tile_periodic(period, f0, t0, dt, table)
    table[0] = 0.0
    table[0, 0, :4] = t0, dt, 1.0 / dt, n
    return table, dt


class SimulationError(SymrideError, ValueError):
    """A simulation cannot be set up (step too large, bad frequency or amplitude, unknown names)."""


class Integrator:
    """Base class of integrators: ``integrate(sim, y0, t, ca, w)`` -> states at the times *t*.

    ``integrate`` returns ``(states, steps)``, or ``(states, steps, sampled)`` where *sampled* is
    ``(q'', element forces, base x0, v0, a0)`` at the times *t* from the integrator's own right-hand-side
    evaluations (the simulator otherwise computes them from the states in one more pass).
    """

    name = ""

    def integrate(self, sim: Simulator, y0, t, w, ca, table=None):
        raise NotImplementedError


class RK4(Integrator):
    """Classical fixed-step RK4 with *substeps* steps between output samples."""

    name = "rk4"

    def __init__(self, substeps: int = 4):
        if substeps < 1:
            raise SimulationError(f"substeps must be >= 1, got {substeps}")
        self.substeps = substeps

    def integrate(self, sim, y0, t, w, ca, table=None):
        dt = float(t[1] - t[0])
        h = dt / self.substeps
        sim.check_step(h)
        _, ys, *sampled = kernels.rk4(
            y0, float(t[0]), h, (t.size - 1) * self.substeps, self.substeps, *sim._args(w, ca, table)
        )
        if not np.all(np.isfinite(ys)):
            raise SimulationError(f"RK4 diverged (step {h:g} s); use a smaller step")
        return ys, (t.size - 1) * self.substeps, tuple(sampled)


class DormandPrince(Integrator):
    """Adaptive Dormand-Prince 5(4) with relative and absolute tolerances.

    With *events* (the default) the switches of the friction, stop and orifice laws are located and the
    integration restarted at each (:mod:`symride.nonlinear.events`): no step straddles one, so the error control
    sees smooth pieces and a looser *rtol* meets the same accuracy (the bounce seat's 60 s run: 4-5 times fewer
    steps for an rms error of 1e-4, ``docs/performance.md``; at the default rtol its samples were 13-49 times
    closer to a converged run than the plain integrator's in ``tests/test_events.py``).  ``events=False`` is the plain integrator, whose steps straddle the switches.
    After a run with events, :attr:`last_run` holds its bookkeeping
    (:class:`symride.nonlinear.events.EventRun`: switches, their times and laws, evaluations).
    """

    name = "dopri"

    def __init__(self, rtol: float = 1e-7, atol: float = 1e-10, max_steps: int = 10_000_000, events: bool = True):
        if not isinstance(events, bool):
            raise SimulationError(f"events must be True or False, got {events!r}")
        self.rtol, self.atol, self.max_steps, self.events = rtol, atol, max_steps, events
        self.last_run = None

    def integrate(self, sim, y0, t, w, ca, table=None):
        h0 = float(t[1] - t[0]) if t.size > 1 else 1e-3
        t = np.asarray(t, dtype=float)
        if self.events:
            run = events.dopri_events(
                y0,
                t,
                h0,
                self.rtol,
                self.atol,
                self.max_steps,
                *sim._args(w, ca, table, events=True),
                inner=events.inner_stages(sim._kind, sim._p1),
            )
            self.last_run = run
            self._check(run.status)
            return run.ys, run.steps, run.sampled
        ys, steps, status = kernels.dopri(y0, t, h0, self.rtol, self.atol, self.max_steps, *sim._args(w, ca, table))
        self._check(status)
        return ys, steps

    def _check(self, status: int) -> None:
        if status == 1:
            raise SimulationError(f"Dormand-Prince: more than {self.max_steps} steps")
        if status == 2:
            raise SimulationError("Dormand-Prince: the solution became NaN")


#: name -> integrator class
INTEGRATORS: dict[str, type[Integrator]] = {"rk4": RK4, "dopri": DormandPrince}


@dataclass(frozen=True)
class SimulationResult:
    """Sampled response of a simulation.

    Attributes
    ----------
    t : (N,) times, s
    q, qd, qdd : (N, n) coordinates, rates, accelerations
    x0, v0, a0 : (N, m) base displacement, velocity, acceleration
    forces : (N, n_laws) force of each nonlinear law (``laws`` names them)
    on : (N, n_semi) bool, damper on (semi-active links)
    steps : int
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    x0: np.ndarray
    v0: np.ndarray
    a0: np.ndarray
    forces: np.ndarray
    laws: list
    on: np.ndarray
    steps: int
    sim: Simulator = field(repr=False)

    def output(self, name: str, quantity: str = "acceleration") -> np.ndarray:
        """An output (coordinate, link or named output) as displacement, velocity or acceleration."""
        a, b = self.sim.num.output_rows([name])
        qsel = {"displacement": (self.q, self.x0), "velocity": (self.qd, self.v0), "acceleration": (self.qdd, self.a0)}
        if quantity not in qsel:
            raise SimulationError(f"quantity must be displacement, velocity or acceleration, got {quantity!r}")
        q, q0 = qsel[quantity]
        return q @ a[0] + q0 @ b[0]

    def history(self, outputs: Sequence[str], quantity: str = "acceleration") -> TimeHistory:
        """Outputs as a :class:`TimeHistory` (for Welch estimates)."""
        fs = 1.0 / float(self.t[1] - self.t[0])
        return TimeHistory(fs, {o: self.output(o, quantity) for o in outputs}, quantity)


@dataclass(frozen=True)
class HarmonicResponse:
    """Steady-state response to harmonic base acceleration at one frequency."""

    freq_hz: float
    amplitude: float
    output: str
    peak: float
    first_harmonic: float
    peak_on: float | None
    peak_off: float | None
    converged: bool
    periods: int
    last_period: SimulationResult

    @property
    def transmissibility(self) -> float:
        """Peak output acceleration over the base amplitude."""
        return self.peak / self.amplitude


class Simulator:
    """Compiled time integration of a numeric model's nonlinear equations.

    Parameters
    ----------
    num : NumericModel
    control : str or ControlLaw
        Control law of the semi-active dampers (default ``"passive"``).
    v_stick : float
        Karnopp stick band of Coulomb friction, m/s (rad/s).
    """

    def __init__(self, num: NumericModel, control: str | ControlLaw = "passive", v_stick: float = 1e-4):
        self.num = num
        self.law = control if isinstance(control, ControlLaw) else control_law(control)
        if not v_stick > 0:
            raise SimulationError(f"v_stick must be > 0, got {v_stick}")
        self.v_stick = float(v_stick)
        laws = num.nonlinear_laws
        # each law's physics (the law table's): its kernel by code with two numbers, or its compiled force in a
        # slot of the model's dispatch function with its numbers in a row of pc
        physics = [law_physics(num, l) for l in laws]
        self.physics = physics
        self.laws = [f"{l.link}.{l.kind}" for l in laws]
        self._link = np.array([l.link_index for l in laws], dtype=np.int64)
        self._kind = np.array([p.kernel_code for p in physics], dtype=np.int64)
        bad = [
            f"{p.where}: kernel code {p.kernel_code!r}" for p in physics if p.kernel_code not in kernels.KERNEL_CODES
        ]
        if bad:
            raise ForceLawError(
                [
                    f"{b} is not a kernel of symride.nonlinear.kernels (valid: "
                    f"{', '.join(map(str, kernels.KERNEL_CODES))})"
                    for b in bad
                ]
            )
        compiled = [i for i, p in enumerate(physics) if p.kernel_code == kernels.KIND_COMPILED]
        rows = {i: physics[i].kernel_params() for i in compiled}
        self._pc = np.zeros((max(len(laws), 1), max([r.size for r in rows.values()] + [1])))
        for i, r in rows.items():
            self._pc[i, : r.size] = r
        # the compiled laws' forces, called by name from the generated right-hand side; their sources name them
        # (a law without a key, or a user's control law: compiled in each process, not cached on disk)
        self._names = {f"law_{slot}": physics[i].compiled_force() for slot, i in enumerate(compiled)}
        keys = [physics[i].compiled_force_key() for i in compiled]
        code = self.law.kernel_argument if isinstance(self.law.kernel_argument, int) else None
        if code is None:
            self._names["control"] = self.law.kernel_argument
        self._cache_key = None if None in keys or code is None else "\0".join(["laws", *keys])
        self._control_code = code
        two = [np.array([compiled.index(i), 0.0]) if i in rows else p.kernel_params() for i, p in enumerate(physics)]
        self._p1 = np.array([t[0] for t in two], dtype=float)
        self._p2 = np.array([t[1] for t in two], dtype=float)
        self._semi = [i for i, p in enumerate(physics) if p.switched]
        self._Minv = np.linalg.inv(num.M)
        self._mats = tuple(np.ascontiguousarray(a, dtype=float) for a in (num.C, num.K, num.Cf, num.Kf, num.G, num.G0))
        self._sources: dict[tuple[bool, bool], rhsgen.RhsSource] = {}
        self._functions: dict = {}
        K_stops = num.K.copy()
        for l, p in zip(laws, physics):
            if p.stiffness_bound:
                g = num.G[l.link_index]
                K_stops += p.stiffness_bound * np.outer(g, g)
        # the fastest rate of the linear parts with the stops engaged: the highest undamped frequency, or the
        # decay rate of a heavily damped mode when that is larger (a light body on a stiff, well-damped link:
        # the biodynamic operator's cushion top, c/m ~ 1800 1/s, where the undamped bound alone left RK4
        # past its stability limit)
        n = num.M.shape[0]
        state = np.block([[np.zeros((n, n)), np.eye(n)], [-self._Minv @ K_stops, -self._Minv @ num.C]])
        self.omega_max = float(
            max(
                np.sqrt(np.max(np.linalg.eigvals(self._Minv @ K_stops).real.clip(0))),
                np.max(np.abs(np.linalg.eigvals(state))),
            )
        )

    def rhs_source(self, tabulated: bool = True, events: bool = False) -> rhsgen.RhsSource:
        """The model's own right-hand side (:mod:`symride.nonlinear.rhsgen`): its non-zero terms only, the laws
        inlined, its values in a coefficient vector (every parameter set of the model shares the compiled
        code); *tabulated*: the base motion from a table, else the exact harmonic sum; *events*: the
        mode-locked one of event location (:class:`DormandPrince` ``events=True``)."""
        key = (bool(tabulated), bool(events))
        if key not in self._sources:
            self._sources[key] = rhsgen.generate(
                self.num.M,
                *self._mats,
                self._link,
                self._kind,
                self._p1,
                self._p2,
                tabulated=tabulated,
                control=self._control_code,
                v_stick=self.v_stick,
                pc=self._pc,
                events=events,
            )
        return self._sources[key]

    def rhs_function(self, tabulated: bool = True, events: bool = False):
        """:meth:`rhs_source` compiled (:func:`symride.nonlinear.kernels.model_rhs`)."""
        key = (bool(tabulated), bool(events))
        if key not in self._functions:
            self._functions[key] = kernels.model_rhs(self.rhs_source(tabulated, events), self._names, self._cache_key)
        return self._functions[key]

    def _args(self, w, ca, table=None, events: bool = False):
        """The kernels' arguments after the integrator's own (see :mod:`symride.nonlinear.kernels`); *events*:
        with the mode-locked right-hand side (:mod:`symride.nonlinear.events`)."""
        source = self.rhs_source(table is not None, events)
        return (
            self.num.M.shape[0],
            self._kind.size,
            self.rhs_function(table is not None, events),
            source.coefficients,
            np.asarray(w, dtype=float),
            np.asarray(ca, dtype=complex),
            table,
        )

    @staticmethod
    def base_table(t_start, t_end, w, ca):
        """Tabulated base motion for many harmonics (None for a few): see :mod:`kernels`."""
        w = np.asarray(w, dtype=float)
        if w.size <= TABLE_MIN_HARMONICS:
            return None
        dt = 0.4 / float(np.max(w))  # quintic Hermite error about 1e-7 of the signal
        ca = np.asarray(ca, dtype=complex)
        grid = _uniform_grid(w)
        if grid is not None:
            return _base_table_fft(float(t_start), float(t_end), w, ca, grid, dt)[0]
        n = int(math.ceil((t_end - t_start) / dt)) + 3
        cols = kernels.base_table(float(t_start) - dt, dt, n, w, ca)
        m = cols[0].shape[1]
        table = np.zeros((1 + m, n, 5))
        table[0, 0, :4] = float(t_start) - dt, dt, 1.0 / dt, n
        for j in range(m):
            for c, col in enumerate(cols):
                table[1 + j, :, c] = col[:, j]
        return table

    def check_step(self, h: float) -> None:
        """Refuse a fixed step too large for the model (see the module notes)."""
        if not h > 0:
            raise SimulationError(f"step must be > 0, got {h}")
        if self.omega_max * h > MAX_OMEGA_H:
            raise SimulationError(
                f"step {h:.3g} s is too large for the fixed-step integrator: the fastest rate of the model "
                f"(stops engaged) is {self.omega_max:.4g} 1/s ({self.omega_max / (2 * math.pi):.3g} Hz), "
                f"w h = {self.omega_max * h:.3g} > "
                f"{MAX_OMEGA_H}; use h <= {MAX_OMEGA_H / self.omega_max:.3g} s"
            )

    def substeps_for(self, fs: float) -> int:
        """RK4 steps per sample at rate *fs* that keep ``w_max h`` within :data:`MAX_OMEGA_H` (at least 4)."""
        return max(4, int(math.ceil(self.omega_max / (fs * MAX_OMEGA_H))))

    def rigid_start(self, w, ca) -> np.ndarray:
        """Initial state: the model moving rigidly with the base at t = 0."""
        # the base motion at t = 0 (what kernels.base_from_sum sums at any t; numpy here, so that kernel is
        # compiled only inside the right-hand side): x0 = Re sum ca / (i w)^2, v0 = Re sum ca / (i w)
        w = np.asarray(w, dtype=float)[:, None]
        ca = np.asarray(ca, dtype=complex)
        x0 = -(ca.real / (w * w)).sum(axis=0)
        v0 = (ca.imag / w).sum(axis=0)
        follow = (
            np.linalg.solve(self.num.K, self.num.Kf)
            if np.linalg.matrix_rank(self.num.K) == self.num.K.shape[0]
            else np.linalg.lstsq(self.num.K, self.num.Kf, rcond=None)[0]
        )
        return np.concatenate([follow @ x0, follow @ v0])

    def run(self, t, w, ca, y0=None, integrator: Integrator | None = None) -> SimulationResult:
        """Integrate over the sample times *t* with base harmonics ``(w, ca)``."""
        t = np.asarray(t, dtype=float)
        integrator = integrator or RK4()
        y0 = self.rigid_start(w, ca) if y0 is None else np.asarray(y0, dtype=float)
        table = self.base_table(t[0], t[-1], w, ca)
        ys, steps, *sampled = integrator.integrate(self, y0, t, w, ca, table)
        n = self.num.M.shape[0]
        if sampled and sampled[0] is not None:
            qdd, fe, X0, V0, A0 = sampled[0]
        else:
            qdd, fe, X0, V0, A0 = kernels.accelerations(t, ys, *self._args(w, ca, table))
        on = np.zeros((t.size, len(self._semi)), dtype=bool)
        for c, e in enumerate(self._semi):
            l = self._link[e]
            g, g0 = self.num.G[l], self.num.G0[l]
            vabs = ys[:, n:] @ g
            vrel = vabs - V0 @ g0
            d = ys[:, :n] @ g - X0 @ g0
            on[:, c] = [self.law.is_on(a, b, c_) for a, b, c_ in zip(vabs, vrel, d)]
        return SimulationResult(t, ys[:, :n], ys[:, n:], qdd, X0, V0, A0, fe, self.laws, on, steps, self)

    # ------------------------------------------------------------- harmonic
    def harmonic(
        self,
        input: str,
        amplitude: float,
        freq_hz: float,
        output: str,
        *,
        samples_per_period: int = 400,
        tol: float = 1e-3,
        max_periods: int = 400,
        integrator: Integrator | None = None,
        start: str = "linearized",
        amplitude_kind: str = "acceleration",
    ) -> HarmonicResponse:
        """Steady-state response to base acceleration ``amplitude sin(2 pi f t)`` on *input*.

        With ``amplitude_kind="displacement"``, *amplitude* is the base
        displacement amplitude and the acceleration amplitude is
        ``amplitude (2 pi f)^2`` (the result records the acceleration).

        *start* ``"linearized"`` (default) begins at the equivalent-linear steady
        state, which excites little transient (important for lightly damped
        modes); ``"rigid"`` begins with the model moving with the base; an
        array ``[q, q']`` begins there (see :meth:`sweep`).
        """
        state = None
        if isinstance(start, np.ndarray):
            state = np.asarray(start, dtype=float).reshape(-1)
            if state.shape != (2 * len(self.num.coordinates),) or not np.all(np.isfinite(state)):
                raise SimulationError(
                    f"a start state must be {2 * len(self.num.coordinates)} finite numbers "
                    "(coordinates, then their rates)"
                )
        elif start not in ("linearized", "rigid"):
            raise SimulationError(f"start must be 'linearized', 'rigid' or a state array, got {start!r}")
        if input not in self.num.inputs:
            raise SimulationError(
                f"model {self.num.name!r} has no input {input!r} (valid: {', '.join(self.num.inputs)})"
            )
        if not (amplitude > 0 and math.isfinite(amplitude)):
            raise SimulationError(f"amplitude must be a finite number > 0, got {amplitude}")
        if not (freq_hz > 0 and math.isfinite(freq_hz)):
            raise SimulationError(f"frequency must be a finite number > 0 Hz, got {freq_hz}")
        if amplitude_kind not in AMPLITUDE_KINDS:
            raise SimulationError(f"unknown amplitude kind {amplitude_kind!r} (valid: {', '.join(AMPLITUDE_KINDS)})")
        amplitude = float(base_acceleration_amplitude(amplitude, [freq_hz], amplitude_kind)[0])
        self.num.output_rows([output])
        w = np.array([2 * math.pi * freq_hz])
        ca = np.zeros((1, len(self.num.inputs)), dtype=complex)
        ca[0, self.num.inputs.index(input)] = -1j * amplitude  # a0 = A sin(w t)
        T = 1.0 / freq_hz
        # at least 4 RK4 steps per sample: switching dampers chatter with coarser steps
        substeps = max(4, int(math.ceil(T / samples_per_period * self.omega_max / MAX_OMEGA_H)))
        if integrator is None and substeps * samples_per_period > MAX_STEPS_PER_PERIOD:
            f_low = self.omega_max / MAX_OMEGA_H / MAX_STEPS_PER_PERIOD
            raise SimulationError(
                f"frequency {freq_hz:.3g} Hz is too low to simulate: one period needs "
                f"{substeps * samples_per_period:.3g} steps (limit {MAX_STEPS_PER_PERIOD}) for the model's highest "
                f"natural frequency {self.omega_max / (2 * math.pi):.3g} Hz; use frequencies >= {f_low:.3g} Hz "
                "or --method eqlin"
            )
        integrator = integrator or RK4(substeps=substeps)
        y = (
            state
            if state is not None
            else self.rigid_start(w, ca)
            if start == "rigid"
            else self._linearized_start(input, amplitude, freq_hz)
        )
        history = []
        result = None
        for p in range(max_periods):
            t = p * T + np.arange(samples_per_period + 1) * (T / samples_per_period)
            result = self.run(t, w, ca, y, integrator)
            y = np.concatenate([result.q[-1], result.qd[-1]])
            acc = result.output(output)[:-1]
            phase = np.exp(-2j * math.pi * freq_hz * t[:-1])
            metrics = np.array([np.max(np.abs(acc)), abs(2 * np.mean(acc * phase))])
            history.append(metrics)
            if len(history) >= 4:
                recent = np.array(history[-4:])
                change = np.max(np.abs(np.diff(recent, axis=0)) / np.maximum(recent[1:], 1e-300))
                if change < tol:
                    break
        converged = len(history) >= 4 and change < tol
        acc = result.output(output)
        peak_on = peak_off = None
        if self._semi:
            on = result.on[:, 0]
            peak_on = float(np.max(np.abs(acc[on]))) / amplitude if np.any(on) else None
            peak_off = float(np.max(np.abs(acc[~on]))) / amplitude if np.any(~on) else None
        m = history[-1]
        return HarmonicResponse(
            float(freq_hz),
            float(amplitude),
            output,
            float(m[0]),
            float(m[1]) / amplitude,
            peak_on,
            peak_off,
            bool(converged),
            len(history),
            result,
        )

    def sweep(self, input: str, amplitude: float, freqs_hz, output: str, **options) -> list[HarmonicResponse]:
        """Steady states along a slow frequency sweep, in the order of *freqs_hz*.

        Each frequency starts from the state the previous one ended in (at a
        whole number of periods, so the excitation's phase is continuous);
        the first starts from the equivalent-linear steady state.  Sweeping
        up and down through a jump lands on its two stable branches.
        *options* go to :meth:`harmonic`.
        """
        out: list[HarmonicResponse] = []
        start = options.pop("start", "linearized")
        for f in np.asarray(freqs_hz, dtype=float).reshape(-1):
            r = self.harmonic(input, amplitude, float(f), output, start=start, **options)
            out.append(r)
            start = np.concatenate([r.last_period.q[-1], r.last_period.qd[-1]])
        return out

    def _linearized_start(self, input, amplitude, freq_hz):
        # the general (numpy) path: one frequency needs no compiled kernel, so a first simulation compiles none
        lin = harmonic_linearization(
            self.num, input, amplitude, [freq_hz], self.num.coordinates, _branches=False, _force_general=True
        )
        w = 2 * math.pi * freq_hz
        X = 1j * amplitude / w**2  # base displacement, a0 = A sin(w t)
        qc = lin.H[0] * X
        return np.concatenate([qc.real, (1j * w * qc).real])

    # --------------------------------------------------------------- random
    def random(
        self, series: SineSeries, duration: float, fs: float, *, integrator: Integrator | None = None
    ) -> SimulationResult:
        """Response to a sine-series base excitation (axes mapped to inputs by name)."""
        if not (duration > 0 and fs > 0 and math.isfinite(duration) and math.isfinite(fs)):
            raise SimulationError(f"need finite duration > 0 and fs > 0, got {duration}, {fs}")
        if integrator is None:
            integrator = RK4(substeps=self.substeps_for(fs))
        if isinstance(integrator, RK4):
            steps = duration * fs * integrator.substeps
            if steps > MAX_RANDOM_STEPS:
                raise SimulationError(
                    f"{duration:g} s at fs = {fs:g} Hz needs {steps:.3g} integration steps "
                    f"(limit {MAX_RANDOM_STEPS:.3g}): shorten the duration or lower fs"
                )
        m = len(self.num.inputs)
        ca = np.zeros((series.freqs_hz.size, m), dtype=complex)
        for j, inp in enumerate(self.num.inputs):
            axis = axis_of_input(inp)
            if axis in series.axes:
                k = series.axes.index(axis)
                ca[:, j] = np.sum(series.amplitudes[:, k, :] * np.exp(1j * series.phases[:, k, :]), axis=1)
        if not np.any(ca):
            raise SimulationError(f"the series' axes {series.axes} drive none of the inputs {self.num.inputs}")
        t = np.arange(int(round(duration * fs)) + 1) / fs
        return self.run(t, 2 * math.pi * series.freqs_hz, ca, None, integrator)
