"""A design problem's evaluation plan: the general path's numbers, without its objects, for a seat.

:class:`~symride.design.problems.ProblemEvaluator` evaluates any problem through the general path (a
:class:`~symride.numeric.NumericModel` linearized by
:func:`~symride.nonlinear.gaussian.gaussian_linearization`, a
:class:`~symride.design.response.DesignResponse` with its modes, modal expansions and maxima).  For the
problems a seat poses (one link with nonlinear laws, Gaussian linearization, an objective and constraints
that read PSDs and their maxima: ``rss_iso``, ``peak_psd``, ``peak_travel_psd``) :func:`plan_for` builds
once, when the evaluator is made, an :class:`EvaluationPlan` that computes the same numbers with less:

* the excitation's input matrix on the fixed grids (the first estimate's, the rss frequencies, each
  maximum's seeds) read once;
* at every design, the link's base deflections ``A = G Z0^-1 G^T``, ``D0`` and the responses of the
  linearized model by compiled complex solves per frequency (:mod:`symride.design.kernels`, the same to
  rounding as the general path's checked modal expansions), the link's deflection spectrum without its
  coefficients ``q0 = D0 S D0^H`` once per rule, and every variance of the fixed point as one compiled
  pass ``P = q0 / |1 + A (k + i w c)|^2`` (the push-through identity with one link);
* the Gaussian fixed point compiled for Coulomb friction, orifice dampers and stops
  (:func:`kernels.gaussian_fixed_point`: the same Anderson mixing, safeguard and residual as
  :func:`~symride.nonlinear.gaussian._gaussian_coefficients`, which takes over, Powell's method included,
  for another law or when the mixing does not converge);
* the maximum's zoom compiled under a one-input tabulated excitation (:func:`kernels.zoom_tabulated`, the
  zoom of :func:`~symride.analysis.peaks.band_maximum`, which it hands in through ``zoom=``);
* the same algorithm otherwise: the first estimate by the trapezoidal rule on the evaluator's grid, the
  rounds of adaptive quadrature (:func:`~symride.analysis.quadrature.integrate`) on the linearized model's
  panels, the modes by one eigen-solve of the state matrix, the maxima's seeds by
  :func:`~symride.analysis.peaks.band_maximum`.

A design the plan does not cover as the general path does (a rigid, undamped or unstable root, a singular
dynamic stiffness at a frequency, a model with another number of nonlinear links) returns None, and the
evaluator takes the general path for it; a problem it does not cover gets no plan.
``tests/test_design_plan.py`` checks the two paths agree.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis import quadrature
from ..analysis.frequency import QUANTITY_ORDER
from ..analysis.modes import TRUSTED_FRACTION, UNDAMPED_ZETA, _frequency_scale
from ..analysis.peaks import ZOOM_POINTS, band_maximum
from ..excitation.spectrum import PSD, axis_of_input
from ..laws.physics import CoulombPhysics, OrificePhysics, StopPhysics
from ..nonlinear.describing import C_EQ_MAX
from ..nonlinear.eqlin import NonlinearLinks
from ..nonlinear.gaussian import (
    ANDERSON_DEPTH,
    MAX_QUADRATURE_ROUNDS,
    ROUND_RTOL,
    _gaussian_coefficients,
    _trapezoid_weights,
)
from ..nonlinear.methods import resolve_method
from . import kernels
from .response import UNDAMPED

__all__ = ["EvaluationPlan", "plan_for", "PLAN_OBJECTIVES", "PLAN_CONSTRAINTS"]

#: the objective and constraint kinds a plan evaluates (the others read integrals or criteria: general path)
PLAN_OBJECTIVES = ("rss_iso", "peak_psd")
PLAN_CONSTRAINTS = ("peak_psd", "peak_travel_psd")
#: roots with ``|Im| <= IMAG_TOL |lambda|`` are real (compute_modes' default)
IMAG_TOL = 1e-9
#: the fixed point's tolerance and iterations (gaussian_linearization's defaults, which the evaluator uses)
_RTOL, _MAX_ITER = 1e-6, 200


def plan_for(ev) -> EvaluationPlan | None:
    """The evaluation plan of the evaluator *ev*'s problem, or None when the general path must evaluate it
    (see the module notes).

    Parameters
    ----------
    ev : ProblemEvaluator
        The evaluator (its problem, model, excitation, grids and limits).

    Returns
    -------
    EvaluationPlan or None
    """
    p = ev.problem
    if p.objective.kind not in PLAN_OBJECTIVES or any(c.kind not in PLAN_CONSTRAINTS for c in p.constraints):
        return None
    num = ev.model.numeric(p.set, **ev.fixed)
    if resolve_method(p.method, num) != "eqlin" or len(NonlinearLinks(num).links) != 1:
        return None
    return EvaluationPlan(ev)


def _modes(M, C, K):
    """The modes ``[(frequency_hz, damping_ratio)]`` of ``(M, C, K)`` with a resonance (damping ratio below 1),
    sorted by frequency, as :func:`~symride.analysis.modes.compute_modes` gives them (to rounding: one
    eigen-solve of the state matrix), when every root is a damped pair or a negative real root (an
    overdamped mode: no resonance, which no panel or seed reads), away from zero; else None (the general
    path classifies the others: rigid and undamped modes, unstable roots)."""
    n = M.shape[0]
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:] = -np.linalg.solve(M, np.concatenate([K, C], axis=1))
    # the few roots as Python numbers (a dozen numpy calls on four values cost 50 us; these loops, 3 us)
    roots = np.linalg.eigvals(A)
    floor = TRUSTED_FRACTION * _frequency_scale(M, C, K)
    least = max(UNDAMPED, UNDAMPED_ZETA)
    modes = []
    for z, a in zip(roots.tolist(), np.abs(roots).tolist()):  # (numpy's modulus: Python's rounds differently)
        if not (math.isfinite(z.real) and math.isfinite(z.imag) and a > floor and z.real < 0):
            return None
        if z.imag > IMAG_TOL * a:
            zeta = -z.real / a
            if not zeta > least:
                return None
            modes.append((a / (2 * math.pi), zeta + 0.0))
    return sorted(modes)


def _compiled_laws(nl) -> tuple[np.ndarray, np.ndarray] | None:
    """``(kinds, params)`` of the one link's laws for :func:`kernels.gaussian_fixed_point`, or None when one
    of them is not a law it compiles (Coulomb friction, an orifice damper, limit stops)."""
    kinds, params = [], []
    for p in nl.physics[0]:
        if type(p) is CoulombPhysics:
            kinds.append(kernels.LAW_COULOMB)
            params.append((p.values["F"], 0.0))
        elif type(p) is OrificePhysics:
            kinds.append(kernels.LAW_ORIFICE)
            params.append((p.values[p.coefficient], 0.0))
        elif type(p) is StopPhysics:
            kinds.append(kernels.LAW_STOP)
            params.append((p.values["Ks"], p.values["travel"]))
        else:
            return None
    return np.array(kinds, dtype=np.int64), np.array(params, dtype=float).reshape(-1, 2)


class EvaluationPlan:
    """What every design of one problem shares, laid out once (see the module notes); calling it with a
    design's parameter values gives ``(objective, constraints, converged, warnings, objective_frequency)`` as
    the evaluator's general path, or None (that path then evaluates the design).

    Parameters
    ----------
    ev : ProblemEvaluator
        The evaluator whose problem :func:`plan_for` found covered.
    """

    def __init__(self, ev):
        self.ev = ev
        p = ev.problem
        self.inputs = [c.name for c in ev.model.symbolic.inputs]
        self.spectrum = ev.input_spectrum
        self.breakpoints = np.asarray(ev.input_spectrum.breakpoints, dtype=float)
        self.operator = ev.model.spec.ride.get("operator", {})
        self.f = ev.f
        self.w = 2 * np.pi * ev.f
        self.S_grid = np.array(ev.input_psd.input_matrix(self.inputs, ev.f), dtype=complex)  # writeable copies
        self.trap = _trapezoid_weights(ev.f)
        o = p.objective
        self.objective_output = self.operator[o.axis] if o.axis else (o.output or "")
        if o.kind == "rss_iso":
            self.w_rss = 2 * np.pi * ev.rss_f
            self.S_rss = np.array(ev.input_spectrum.matrix(ev.rss_f, keep=True), dtype=complex)
        data = getattr(self.spectrum.at, "__self__", None)  # a tabulated excitation's PSD (its own .at)
        axis = axis_of_input(self.inputs[0]) if len(self.inputs) == 1 else None
        self._auto = (data, axis) if isinstance(data, PSD) and axis in data.auto else None
        logf, logv = data._log_tables if self._auto is not None else (None, {})
        #: ``(f, log f, log S)`` of that table when its values are positive (log-log: PSD.at's rule), else None
        self._table = (
            (np.array(data.freqs_hz, dtype=float), np.array(logf), np.array(logv[axis]))
            if self._auto is not None and axis in logv
            else None
        )
        self.peaks = []  # (output, band, quantity order, what, fixed seeds in the band, their input matrix)
        if o.kind == "peak_psd":
            self.peaks.append(
                self._peak(
                    self.objective_output, o.band, "acceleration", f"objective peak_psd({self.objective_output})"
                )
            )
        for c in p.constraints:
            target = self.operator.get(c.target, c.target) if c.kind == "peak_psd" else c.target
            self.peaks.append(
                self._peak(
                    target, c.band, "acceleration" if c.kind == "peak_psd" else "displacement", f"constraint {c.label}"
                )
            )

    def _input_matrix(self, f: np.ndarray) -> np.ndarray:
        """The input matrix at *f* (increasing, Hz) as ``spectrum.at(f).input_matrix(inputs)`` gives it: for one
        input on a tabulated excitation its interpolated auto-spectrum alone (:meth:`PSD.at`'s own
        interpolation), without the PSD object."""
        if self._auto is None:
            return np.array(self.spectrum.matrix(f), dtype=complex)
        S = np.empty((f.size, 1, 1), dtype=complex)
        S[:, 0, 0] = self._input_auto(f)
        return S

    def _input_auto(self, f: np.ndarray) -> np.ndarray:
        """The one input's auto-spectrum at *f* (increasing, Hz) on a tabulated excitation (:meth:`_input_matrix`)."""
        data, axis = self._auto
        g = data.freqs_hz
        inside = (f >= g[0] - 1e-12) & (f <= g[-1] + 1e-12)
        return data._interp_auto(data.auto[axis], f, inside, "zero", axis)

    def _peak(self, output, band, quantity, what):
        """A maximum's fixed seeds: the grid in the band and the excitation's breakpoints inside it (the same
        seeds :func:`band_maximum` takes from its ``grid`` and ``breakpoints``), with their input matrix."""
        lo, hi = float(band[0]), float(band[1])
        g = self.f[(self.f >= lo) & (self.f <= hi)]
        b = self.breakpoints[(self.breakpoints > lo) & (self.breakpoints < hi)]
        g = np.union1d(g, b)
        return (
            output,
            (lo, hi),
            QUANTITY_ORDER[quantity] - QUANTITY_ORDER["acceleration"],
            what,
            g,
            self._input_matrix(g),
        )

    # ------------------------------------------------------------------ the linearization
    def _base(self, num, g_rows, g0_rows, w):
        """``((Re A, Im A), D0)`` of the one nonlinear link at *w* (``A`` its receptance, ``D0`` (n_f, 1, m) its
        deflections per unit input, :func:`kernels.base_terms`), or None (a singular dynamic stiffness)."""
        n, m = num.M.shape[0], num.Kf.shape[1]
        D0 = np.empty((w.size, 1, m), dtype=complex)
        if n == 2:
            ar, ai = np.empty(w.size), np.empty(w.size)
            ok = kernels.base_terms_2(num.M, num.C, num.K, num.Cf, num.Kf, g_rows, g0_rows, w, ar, ai, D0[:, 0])
            return ((ar, ai), D0) if ok else None
        A = np.empty((w.size, 1, 1), dtype=complex)
        ok = kernels.base_terms(
            num.M,
            num.C,
            num.K,
            num.Cf,
            num.Kf,
            g_rows,
            g0_rows,
            w,
            np.empty((n, n), dtype=complex),
            np.empty((n, 1 + m), dtype=complex),
            A,
            D0,
        )
        return ((A[:, 0, 0].real.copy(), A[:, 0, 0].imag.copy()), D0) if ok else None

    def _link_terms(self, num, G, G0, f, S=None):
        """``(w, (Re A, Im A), q0)`` of the one nonlinear link at *f* (Hz): its receptance and its deflection's
        auto-spectrum without its coefficients ``q0 = D0 S D0^H`` (*S* the input matrix at *f*, read from the
        excitation when None); in one kernel for a seat under a tabulated excitation.  None when the dynamic
        stiffness is singular at a frequency."""
        w = 2 * np.pi * f
        if num.M.shape[0] == 2 and self._auto is not None:
            ar, ai, q0 = np.empty(f.size), np.empty(f.size), np.empty(f.size)
            ok = kernels.base_terms_2_auto(
                num.M,
                num.C,
                num.K,
                num.Cf,
                num.Kf,
                G,
                G0,
                f,
                self._input_auto(f) if S is None else S[:, 0, 0].real.copy(),
                ar,
                ai,
                q0,
            )
            return (w, (ar, ai), q0) if ok else None
        b = self._base(num, G, G0, w)
        if b is None:
            return None
        if S is None:
            S = np.array(self.spectrum.input_matrix(self.inputs, f), dtype=complex)
        q0 = np.empty((f.size, 1))
        kernels.quadratic_forms(b[1], S, np.ones(f.size), q0)
        return w, b[0], q0[:, 0].copy()

    def _fixed_point(self, nl, A, q0, w, weights, start):
        """``(c, k, var_d, converged, iterations)`` of the Gaussian fixed point on the rule ``(w, weights)``:
        compiled (:func:`kernels.gaussian_fixed_point`) for the laws it knows, else (and when the Anderson
        mixing has not converged: Powell's method) the general path's iteration on the compiled variances."""
        weights_rate = weights * w**2
        P = np.empty(w.size)
        laws = _compiled_laws(nl)
        if laws is not None:
            depth = ANDERSON_DEPTH
            out = np.empty(8)
            first = np.array([0.0, 0.0, 0.0]) if start is None else np.array([start[0][0], start[1][0], 1.0])
            kernels.gaussian_fixed_point(
                q0,
                *A,
                w,
                weights,
                weights_rate,
                *laws,
                float(max(nl.k_ref[0], 1.0)),
                _RTOL,
                _MAX_ITER,
                first,
                C_EQ_MAX,
                P,
                np.zeros((2, depth)),
                np.zeros((2, depth)),
                np.zeros((depth, 2)),
                np.empty(3),
                np.empty(2),
                np.empty(depth),
                out,
            )
            if out[3] == 1.0:
                return np.array([out[0]]), np.array([out[1]]), np.array([out[2]]), True, int(out[4])

        def slopes(c, k):
            kernels.link_spectra(q0, *A, w, float(c[0]), float(k[0]), P)
            var_d, var_v = np.array([weights @ P]), np.array([weights_rate @ P])
            c_new, k_new = nl.gaussian(np.sqrt(np.maximum(var_d, 1e-300)), np.sqrt(np.maximum(var_v, 1e-300)))
            return c_new, k_new, var_d

        return _gaussian_coefficients(
            None, nl, w / (2 * np.pi), None, weights, _RTOL, _MAX_ITER, start=start, slopes=slopes
        )

    def _linearize(self, num, nl):
        """``(c, k, converged)`` of the link, as :func:`gaussian_linearization` with ``spectrum=`` gives them;
        None when the plan does not cover the design."""
        G, G0 = nl.G, nl.G0
        first = self._link_terms(num, G, G0, self.f, self.S_grid)
        if first is None:
            return None
        c, k, _v, converged, _it = self._fixed_point(nl, first[1], first[2], first[0], self.trap, None)
        lo, hi = float(self.f[0]), float(self.f[-1])
        memo = {}

        def at_nodes(fq):
            key = fq.tobytes()
            if key not in memo:
                memo.clear()
                terms = self._link_terms(num, G, G0, fq)
                if terms is None:
                    raise _NotCovered
                memo[key] = terms
            return memo[key]

        edges = None
        g = G[0]
        for _ in range(MAX_QUADRATURE_ROUNDS):
            if edges is None:
                modes = _modes(num.M, num.C + c[0] * np.outer(g, g), num.K + k[0] * np.outer(g, g))
                if modes is None:
                    return None
                edges = quadrature.resonance_edges(lo, hi, modes, self.breakpoints)

            def integrand(fq, c=float(c[0]), k=float(k[0])):
                wq, A, q0 = at_nodes(fq)
                P = np.empty(fq.size)
                kernels.link_spectra(q0, *A, wq, c, k, P)
                out = np.empty((fq.size, 2))
                out[:, 0] = P
                np.multiply(P, wq * wq, out=out[:, 1])
                return out

            q = quadrature.integrate(integrand, edges, atol=quadrature.DEFAULT_RTOL * 1e-30)
            edges = q.edges
            fq, weights = quadrature.kronrod_rule(q.edges)
            wq, A, q0 = at_nodes(fq)
            c_new, k_new, _v, converged, _it = self._fixed_point(nl, A, q0, wq, weights, (c, k))
            change = max(
                float(np.max(np.abs(c_new - c) / np.maximum(np.abs(c_new), 1e-300), initial=0.0)),
                float(np.max(np.abs(k_new - k) / np.maximum(np.maximum(np.abs(k_new), nl.k_ref), 1e-300), initial=0.0)),
            )
            c, k = c_new, k_new
            if change <= ROUND_RTOL and q.converged:
                return c, k, converged
        return c, k, False

    # ------------------------------------------------------------------ the responses
    def __call__(self, values: dict):
        """The design's ``(objective, constraints, converged, warnings, objective_frequency)``, or None.

        Parameters
        ----------
        values : dict
            Every parameter the design sets (the problem's fixed values and its variables), SI.
        """
        try:
            return self._evaluate(values)
        except _NotCovered:
            return None

    def _evaluate(self, values: dict):
        ev = self.ev
        num = ev.model.numeric(ev.problem.set, **values)
        nl = NonlinearLinks(num)
        if len(nl.links) != 1:
            return None
        lin = self._linearize(num, nl)
        if lin is None:
            return None
        c, k, converged = lin
        g, g0 = nl.G[0], nl.G0[0]
        M = num.M
        C, K = num.C + c[0] * np.outer(g, g), num.K + k[0] * np.outer(g, g)
        Cf, Kf = num.Cf + c[0] * np.outer(g, g0), num.Kf + k[0] * np.outer(g, g0)
        modes = _modes(M, C, K)
        if modes is None:
            return None
        n, m = M.shape[0], Kf.shape[1]
        work = (np.empty((n, n), dtype=complex), np.empty((n, m), dtype=complex))

        def psd(rows, w, S, order):
            H = np.empty((w.size, 1, m), dtype=complex)
            if not kernels.output_responses(M, C, K, Cf, Kf, rows[0], rows[1], w, *work, H):
                raise _NotCovered
            out = np.empty((w.size, 1))
            kernels.quadratic_forms(H, S, w ** (2.0 * order) if order else np.ones(w.size), out)
            return out[:, 0]

        p, o = ev.problem, ev.problem.objective
        objective, objective_frequency, warnings, maxima = None, None, [], []
        if o.kind == "rss_iso":
            s = psd(num.output_rows([self.objective_output]), self.w_rss, self.S_rss, 0)
            objective = float(math.sqrt(np.sum((s - ev.rss_boundary) ** 2)))
        for output, band, order, what, grid, S_grid in self.peaks:
            rows = num.output_rows([output])

            def response(f, rows=rows, order=order):
                f = np.asarray(f, dtype=float)
                if self._table is None:
                    return psd(rows, 2 * np.pi * f, self._input_matrix(f), order)
                out = np.empty(f.size)  # one input on a tabulated excitation: interpolated in the kernel
                if not kernels.tabulated_psd(
                    M, C, K, Cf, Kf, rows[0], rows[1], f, *self._table, 2 * order, work[0], work[1], out
                ):
                    raise _NotCovered
                return out

            def zoom(brackets, xtol, rows=rows, order=order):
                b = np.array([[p for p in bracket] for bracket in brackets], dtype=float).reshape(-1, 3, 2)
                work_b = [np.empty((b.shape[0], 64)) for _ in range(4)]
                best = np.empty((b.shape[0], 2))
                spent = kernels.zoom_tabulated(
                    M,
                    C,
                    K,
                    Cf,
                    Kf,
                    rows[0],
                    rows[1],
                    *self._table,
                    2 * order,
                    b,
                    xtol,
                    ZOOM_POINTS,
                    work[0],
                    work[1],
                    *work_b,
                    best,
                )
                if spent < 0:
                    raise _NotCovered
                return [(float(x), float(v)) for x, v in best], spent

            mx = band_maximum(
                response,
                band,
                grid=grid,
                values=psd(rows, 2 * np.pi * grid, S_grid, order) if grid.size else None,
                modes=modes,
                breakpoints=self.breakpoints,
                zoom=zoom if self._table is not None else None,
            )
            if mx.unbounded:
                warnings.append(f"{what}: {mx.warning}")
            maxima.append(mx)
        if o.kind == "peak_psd":
            objective, objective_frequency = float(maxima[0].value), float(maxima[0].frequency)
            maxima = maxima[1:]
        cons = []
        for cst, limit, mx in zip(p.constraints, ev.limits, maxima):
            v = float(mx.value)
            gval = min(
                1 - v / limit if limit is not None else math.inf, v / cst.min - 1 if cst.min is not None else math.inf
            )
            cons.append(
                {
                    "label": cst.label,
                    "value": v,
                    "max": limit,
                    "min": cst.min,
                    "g": -math.inf if math.isnan(v) else gval,
                    "frequency_hz": float(mx.frequency),
                    "unbounded": mx.unbounded,
                }
            )
        return objective, cons, converged, tuple(warnings), objective_frequency


class _NotCovered(Exception):
    """A design the plan does not evaluate as the general path would (a singular dynamic stiffness)."""
