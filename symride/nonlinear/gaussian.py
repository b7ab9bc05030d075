"""Statistical (Gaussian) equivalent linearization: scheme A of the thesis under random excitation.

Each link with nonlinear laws is replaced by the equivalent viscous coefficient and stiffness that are
the expectations of its force's derivatives for a Gaussian deflection and rate
(:meth:`symride.laws.LawPhysics.gaussian`), whose variances are those the linearized model itself gives
under the excitation: a fixed point in the coefficients, solved by Anderson-accelerated iteration with the
variances integrated by the adaptive quadrature of :mod:`symride.analysis.quadrature` (independent of any
frequency grid).  The harmonic (describing-function) linearization is :mod:`symride.nonlinear.eqlin`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import lazy_loader
import numpy as np

from ..analysis import quadrature
from ..analysis.frequency import QUANTITY_ORDER
from ..errors import LinearizationError
from ..numeric import NumericModel
from .describing import C_EQ_MAX
from .eqlin import EqlinResult, _base_deflections, _receptance_with, harmonic_linearization, nonlinear_links

# scipy.optimize only where a fixed point needs it: loaded on first use (start-up time)
optimize = lazy_loader.load("scipy.optimize", suppress_warning=True)

__all__ = [
    "StochasticResult",
    "stochastic_linearization",
    "gaussian_linearization",
    "gaussian_linearized_model",
    "ANDERSON_DEPTH",
    "MAX_QUADRATURE_ROUNDS",
    "ROUND_RTOL",
]


@dataclass(frozen=True)
class StochasticResult:
    """Output spectra of the linearized model under a random excitation (scheme A).

    Attributes
    ----------
    freqs_hz : frequencies (the harmonics' for scheme A)
    psd : dict output -> (n_f,) PSD of *quantity*: for a coordinate or output
        its absolute motion, for a link its deflection (relative motion)
    linearization : EqlinResult at the harmonic amplitudes
    quantity : ``"acceleration"`` (default), ``"velocity"`` or ``"displacement"``
    units : dict output -> PSD unit (``(m/s^2)^2/Hz``, ``m^2/Hz``, ...)
    """

    freqs_hz: np.ndarray
    psd: dict
    linearization: EqlinResult
    quantity: str = "acceleration"
    units: dict = field(default_factory=dict)

    def mean_square(self, output: str, f_min: float | None = None, f_max: float | None = None) -> float:
        """Integral of an output PSD over the harmonics' bands (midpoint rule)."""
        f = self.freqs_hz
        df = f[1] - f[0] if f.size > 1 else 1.0
        sel = np.ones(f.size, dtype=bool)
        if f_min is not None:
            sel &= f >= f_min
        if f_max is not None:
            sel &= f <= f_max
        return float(np.sum(self.psd[output][sel]) * df)


def _scale(Y, f, quantity):
    """Acceleration-per-acceleration responses (..., n_f first) rescaled to *quantity* per base acceleration."""
    if quantity not in QUANTITY_ORDER:
        raise LinearizationError(f"quantity must be one of {', '.join(QUANTITY_ORDER)}, got {quantity!r}")
    k = QUANTITY_ORDER[quantity] - QUANTITY_ORDER["acceleration"]
    s = (2j * np.pi * f) ** k
    return Y * s.reshape((-1,) + (1,) * (Y.ndim - 1))


def stochastic_linearization(
    num: NumericModel,
    psd,
    input: str,
    outputs: Sequence[str],
    *,
    f_min: float,
    f_max: float,
    df: float,
    quantity: str = "acceleration",
    freqs_hz=None,
    **kwargs,
) -> StochasticResult:
    """Scheme A as the thesis does it (eq. 4.32-4.34): each harmonic linearized at its own amplitude.

    The excitation's auto-spectrum of *input*'s axis is split into
    harmonics of spacing *df* (amplitude ``sqrt(2 S df)``, as the sine series
    does); the model is linearized at every harmonic with that amplitude and
    the output PSD is ``|H(f)|^2 S(f)``, of *quantity* (acceleration by
    default; a link's is its relative acceleration, velocity or deflection).

    Caution: each harmonic is treated as if it acted alone, so the result
    depends on *df*: as ``df -> 0`` every harmonic becomes small and friction
    locks the seat, although the whole spectrum together makes it slide.
    :func:`gaussian_linearization` has no such dependence and is the one to
    compare with time integration.

    With *freqs_hz*, the harmonics' responses are evaluated at those frequencies (within *f_min* to
    *f_max*), each still linearized at the amplitude ``sqrt(2 S(f) df)`` of a harmonic of spacing *df*:
    the response curve of the scheme at that spacing, sampled as finely as wanted (the spacing
    itself: :func:`symride.excitation.timeseries.rms_half_power_spacing`, App. IV's rule).

    Parameters
    ----------
    num : NumericModel
        The model whose nonlinear links are linearized.
    psd : PSD
        The excitation (of base accelerations), with an auto-spectrum on *input*'s axis.
    input : str
        Input carrying the excitation (one of ``num.inputs``; its axis is its name without the final 0).
    outputs : sequence of str
        Outputs whose spectra are computed.
    f_min, f_max : float
        Frequency range of the harmonics, in Hz, ``0 < f_min < f_max``.
    df : float
        Spacing of the harmonics, in Hz, > 0.
    quantity : str
        What the output spectra are of: ``"acceleration"`` (default), ``"velocity"`` or ``"displacement"``.
    freqs_hz : array_like, optional
        Frequencies of the responses, in Hz, within *f_min* to *f_max* (default: the harmonics' own, every
        *df* from ``f_min + df/2``).
    **kwargs
        Passed on to :func:`harmonic_linearization` (*rtol*, *max_iter*).
    """
    from_axis = input[:-1] if input.endswith("0") else input
    if from_axis not in psd.auto:
        raise LinearizationError(
            f"excitation {psd.name} has no axis {from_axis!r} for input {input!r} (axes: {', '.join(psd.axes)})"
        )
    if not (0 < f_min < f_max and df > 0):
        raise LinearizationError(f"need 0 < f_min < f_max and df > 0, got {f_min}, {f_max}, {df}")
    if freqs_hz is None:
        n = max(1, int(round((f_max - f_min) / df)))
        f = f_min + (np.arange(n) + 0.5) * df
    else:
        f = np.asarray(freqs_hz, dtype=float).reshape(-1)
        if f.size == 0 or not np.all(np.isfinite(f)) or f.min() < f_min or f.max() > f_max:
            raise LinearizationError(f"freqs_hz must be finite and within f_min to f_max ({f_min}-{f_max} Hz)")
    S = psd.at(f).auto[from_axis]
    keep = S > 0
    amplitude = np.sqrt(2 * np.where(keep, S, 1e-30) * df)
    lin = harmonic_linearization(num, input, amplitude, f, outputs, **kwargs)
    H = _scale(lin.H, f, quantity)
    out = {o: np.abs(H[:, i]) ** 2 * np.where(keep, S, 0.0) for i, o in enumerate(outputs)}
    return StochasticResult(f, out, lin, quantity, dict(zip(outputs, num.psd_units(list(outputs), quantity))))


#: steps the Gaussian linearization's fixed-point iteration remembers (Anderson mixing)
ANDERSON_DEPTH = 3


class _Anderson:
    """Anderson mixing (type II) of a fixed point ``y = g(y)``, safeguarded: a step whose residual grows
    falls back to the half step and forgets the history (Walker & Ni 2011, SIAM J. Numer. Anal. 49)."""

    def __init__(self, depth: int):
        self.depth, self.dy, self.dr = depth, [], []
        self.y = self.r = None

    def step(self, y: np.ndarray, g: np.ndarray) -> np.ndarray:
        r = g - y
        if self.r is not None and np.linalg.norm(r) > np.linalg.norm(self.r):
            self.dy, self.dr, self.y, self.r = [], [], None, None
            return y + 0.5 * r
        if self.r is not None:
            self.dy = (self.dy + [y - self.y])[-self.depth :]
            self.dr = (self.dr + [r - self.r])[-self.depth :]
        self.y, self.r = y, r
        if not self.dr:
            return y + 0.5 * r
        dR = np.array(self.dr).T
        gamma = np.linalg.lstsq(dR, r, rcond=None)[0]
        return y + r - (np.array(self.dy).T + dR) @ gamma


def _trapezoid_weights(f: np.ndarray) -> np.ndarray:
    """The trapezoidal rule on the grid *f* as weights (``weights @ g(f)``)."""
    trap = np.zeros(f.size)
    trap[1:] += np.diff(f) / 2
    trap[:-1] += np.diff(f) / 2
    return trap


def _deflection_psds(A, D0, S_in, w, c, k):
    """The links' deflection auto-spectra (n_f, L) with equivalent coefficients (c, k) added on them."""
    L = A.shape[1]
    kappa = k + 1j * w[:, None] * c  # (n_f, L)
    if L == 1:
        D = D0 / (1.0 + A[:, :, 0] * kappa)[:, :, None]  # per base accel.
    else:
        D = np.linalg.solve(np.eye(L)[None] + A * kappa[:, None, :], D0)
    return np.einsum("flj,fjk,flk->fl", D, S_in, np.conj(D)).real


def _gaussian_coefficients(
    num, nl, f, S_in, weights, rtol, max_iter, start=None, base=None, receptance="direct", slopes=None
):
    """The Gaussian fixed point ``(c, k, var_d, converged, iterations)`` with the deflection and rate variances
    integrated by the rule ``(f, weights)`` (see :func:`gaussian_linearization`), from *start* ``(c, k)``;
    *base* the :func:`_base_deflections` at *f* when already computed.  *slopes* ``(c, k) -> (c_new, k_new,
    var_d)``, when given, is the map whose fixed point is solved (a design's evaluation plan evaluates it
    by compiled passes, :mod:`symride.design.plan`; *num*, *S_in* and *base* are then not read)."""
    w = 2 * np.pi * f
    L = len(nl.links)
    if slopes is None:
        A, D0 = _base_deflections(num, nl.G, nl.G0, w, receptance) if base is None else base
    k_scale = np.maximum(nl.k_ref, 1.0)
    weights_rate = weights * w**2

    def expected_slopes(c, k):
        if slopes is not None:
            return slopes(c, k)
        """The coefficients the response of the model linearized with (c, k) asks for, and its deflection
        variances."""
        P = _deflection_psds(A, D0, S_in, w, c, k)  # deflection PSDs
        var_d, var_v = weights @ P, weights_rate @ P
        s_d, s_v = np.sqrt(np.maximum(var_d, 1e-300)), np.sqrt(np.maximum(var_v, 1e-300))
        c_new, k_new = nl.gaussian(s_d, s_v)
        return c_new, k_new, var_d

    def log_c(c):
        return np.log(np.maximum(c, 1e-300))

    def residual(c, c_new, k, k_new):
        # converged when the coefficients reproduce themselves (the fixed point's own residual, not the
        # change between iterates: an accelerated step can stall away from the fixed point)
        res_c = np.abs(log_c(c_new) - log_c(c))
        return max(
            float(np.max(res_c[c_new > 1e-12], initial=0.0)), float(np.max(np.abs(k_new - k) / k_scale, initial=0.0))
        )

    if start is None:
        c, k, var_d = expected_slopes(np.zeros(L), np.zeros(L))
    else:
        c, k = start
    anderson = _Anderson(ANDERSON_DEPTH)
    best = (np.inf, c, k)
    converged = False
    for it in range(2, max_iter + 1):
        c_new, k_new, var_d = expected_slopes(c, k)
        res = residual(c, c_new, k, k_new)
        if res <= rtol:
            c, k, converged = c_new, k_new, True
            break
        if res < best[0]:
            best = (res, c, k)
        # the fixed point in (log c, k), accelerated by Anderson mixing (safeguarded): the plain iteration
        # oscillates with friction, and the damped one converges slowly
        y = anderson.step(np.concatenate([log_c(c), k]), np.concatenate([log_c(c_new), k_new]))
        with np.errstate(over="ignore"):
            c, k = np.minimum(np.exp(y[:L]), C_EQ_MAX), np.maximum(y[L:], 0.0)
    else:
        # a steep map (a lightly damped link near its stops) can defeat the mixing: solve y = g(y) for the
        # fixed point directly (Powell's hybrid method) from the iterate closest to it
        def g_minus_y(y):
            cy, ky = np.minimum(np.exp(np.minimum(y[:L], 700.0)), C_EQ_MAX), np.maximum(y[L:], 0.0) * k_scale
            cn, kn, _ = expected_slopes(cy, ky)
            return np.concatenate([log_c(cn) - log_c(cy), (kn - ky) / k_scale])

        sol = optimize.root(g_minus_y, np.concatenate([log_c(best[1]), best[2] / k_scale]), method="hybr")
        c = np.minimum(np.exp(np.minimum(sol.x[:L], 700.0)), C_EQ_MAX)
        k = np.maximum(sol.x[L:], 0.0) * k_scale
        c_new, k_new, var_d = expected_slopes(c, k)
        it = max_iter + int(sol.nfev)
        converged = residual(c, c_new, k, k_new) <= rtol
        if converged:
            c, k = c_new, k_new
    return c, k, var_d, converged, it


#: rounds of re-integrating the Gaussian variances on the linearized model's own panels, and the relative
#: change of the coefficients between two rounds that ends them
MAX_QUADRATURE_ROUNDS = 8
ROUND_RTOL = 1e-6


def _input_matrix(spectrum, inputs, f):
    """The input matrix ``(n_f, m, m)`` of *inputs* under *spectrum* (an excitation spectrum) at *f*: its own
    ``input_matrix(inputs, f)`` when it has one (a design's :class:`~symride.design.response.InputSpectrum`
    keeps the excitation at the frequencies every design meets), else ``spectrum.at(f)``'s at *f*."""
    own = getattr(spectrum, "input_matrix", None)
    return own(inputs, f) if own is not None else spectrum.at(f).input_matrix(inputs, f)


def _quadrature_rounds(num, nl, lo, hi, spectrum, c, k, rtol, max_iter, receptance="direct"):
    """The fixed point with the variances integrated off the grid: each round integrates the deflection and
    rate spectra of the model linearized with the current (c, k) adaptively
    (:func:`~symride.analysis.quadrature.integrate` on panels clustered at its modes and the excitation's
    breakpoints), then solves the fixed point again on that round's Kronrod rule, until the coefficients
    change by at most :data:`ROUND_RTOL` between rounds.  Returns ``(c, k, var_d, converged, iterations,
    nodes)``."""
    its, nodes, converged, var_d, edges = 0, 0, False, None, None
    # the base deflections and the input at a set of nodes do not depend on (c, k): a round that integrates on
    # the previous round's panels (the modes move little between rounds; the integration still checks its own
    # error) reuses them, so a linearization costs about one batched solve on its nodes instead of four
    memo: dict = {}

    def at_nodes(fq):
        key = fq.tobytes()
        if key not in memo:
            memo.clear()
            memo[key] = (
                _base_deflections(num, nl.G, nl.G0, 2 * np.pi * fq, receptance),
                _input_matrix(spectrum, num.inputs, fq),
            )
        return memo[key]

    for _ in range(MAX_QUADRATURE_ROUNDS):
        linear = num.with_link_coefficients(dict(zip(nl.names, c)), dict(zip(nl.names, k)), "Gaussian linearization")

        def integrand(fq, c=c, k=k):
            wq = 2 * np.pi * fq
            (A, D0), S = at_nodes(fq)
            P = _deflection_psds(A, D0, S, wq, c, k)
            return np.concatenate([P, P * (wq**2)[:, None]], axis=1)

        if edges is None:
            edges = quadrature.resonance_edges(lo, hi, linear.modes(), spectrum.breakpoints)
        q = quadrature.integrate(integrand, edges, atol=quadrature.DEFAULT_RTOL * 1e-30)
        edges = q.edges
        fq, weights = quadrature.kronrod_rule(q.edges)
        nodes += q.n_nodes
        base, S = at_nodes(fq)
        c_new, k_new, var_d, converged, it = _gaussian_coefficients(
            num, nl, fq, S, weights, rtol, max_iter, start=(c, k), base=base, receptance=receptance
        )
        its += it
        change = max(
            float(np.max(np.abs(c_new - c) / np.maximum(np.abs(c_new), 1e-300), initial=0.0)),
            float(np.max(np.abs(k_new - k) / np.maximum(np.maximum(np.abs(k_new), nl.k_ref), 1e-300), initial=0.0)),
        )
        c, k = c_new, k_new
        if change <= ROUND_RTOL and q.converged:
            return c, k, var_d, converged, its, nodes
    return c, k, var_d, False, its, nodes


def gaussian_linearization(
    num: NumericModel,
    psd,
    outputs: Sequence[str],
    freqs_hz,
    *,
    rtol: float = 1e-6,
    max_iter: int = 200,
    quantity: str = "acceleration",
    spectrum=None,
    receptance: str = "direct",
) -> StochasticResult:
    """Gaussian statistical linearization under a (multi-axis) random excitation.

    Each nonlinear link gets one equivalent coefficient for the whole
    spectrum, the expected slope of its force for a Gaussian response:
    Coulomb ``F sqrt(2/pi) / sigma_v``, orifice ``2 sqrt(2/pi) Cv sigma_v``,
    stops ``Ks P(|d| > travel/2)``, with ``sigma_v``, ``sigma_d`` the rms
    deflection rate and deflection of the linearized model (a fixed point in
    log space, iterated with Anderson mixing on the links' deflections alone,
    then, if the mixing has not converged in *max_iter* iterations, solved
    directly by Powell's hybrid method).  A semi-active damper is linearized
    as always on.  Output spectra are ``H S_in H^H`` of the linearized model,
    of *quantity* (acceleration by default; a link's is its relative motion).

    The variances are integrated over *freqs_hz* by the trapezoidal rule, or,
    when *spectrum* (the excitation as a function of frequency: ``.at(f)`` a
    PSD, ``.breakpoints`` its kinks; :func:`symride.excitation.library.excitation_spectrum`)
    is given, over the range of *freqs_hz* independently of its points: on
    the linearized model's own panels, refined until the coefficients change
    by at most :data:`ROUND_RTOL` between rounds (a lightly damped linearized
    mode is a peak no plotting grid resolves).

    Parameters
    ----------
    num : NumericModel
        The model whose nonlinear links are linearized.
    psd : PSD
        The excitation: the cross-spectra of base accelerations of the model's inputs' axes.
    outputs : sequence of str
        Outputs whose spectra are computed (none: only the coefficients, without the full solve).
    freqs_hz : array_like
        Frequencies, in Hz, > 0 and increasing (at least 2).
    rtol : float
        Tolerance of the fixed point: how far the coefficients may differ from the ones they ask for (in
        log c, and in k relative to the link's stiffness scale, its stops' stiffness; default 1e-6).
    max_iter : int
        Iterations of the Anderson-mixed fixed point before Powell's method takes over (default 200).
    quantity : str
        What the output spectra are of: ``"acceleration"`` (default), ``"velocity"`` or ``"displacement"``.
    spectrum : optional
        The excitation as a function of frequency, to integrate the variances off the grid (see above;
        default None: the trapezoidal rule on *freqs_hz*).
    receptance : str
        How the links' deflections in the model without their coefficients are evaluated (see
        :func:`_base_deflections`): ``"direct"`` (default) batched solves, ``"modal"`` the model's checked
        modal expansion (the same to rounding, several times faster on many frequencies; a design problem's
        evaluations use it).
    """
    f = np.asarray(freqs_hz, dtype=float).reshape(-1)
    if f.size < 2 or np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise LinearizationError("frequencies must be > 0 Hz and increasing (at least 2)")
    S_in = psd.input_matrix(num.inputs, f)
    nl = nonlinear_links(num)
    w = 2 * np.pi * f
    L = len(nl.links)
    if receptance not in ("direct", "modal"):
        raise LinearizationError(f"receptance must be 'direct' or 'modal', got {receptance!r}")
    c, k, var_d, converged, it = _gaussian_coefficients(
        num, nl, f, S_in, _trapezoid_weights(f), rtol, max_iter, receptance=receptance
    )
    if spectrum is not None and L:
        c, k, var_d, converged, more, _ = _quadrature_rounds(
            num, nl, f[0], f[-1], spectrum, c, k, rtol, max_iter, receptance
        )
        it += more
    cc, kk = np.broadcast_to(c, (f.size, L)), np.broadcast_to(k, (f.size, L))
    rows_q, rows_q0 = num.output_rows(list(outputs))
    if outputs:
        H = _receptance_with(num, nl.G, nl.G0, cc, kk, w)
        Y = np.einsum("oi,fij->foj", rows_q, H) + rows_q0[None]
    else:  # only the coefficients asked for (ride, design problems): no full solve
        Y = np.zeros((f.size, 0, len(num.inputs)), dtype=complex)
    Yq = _scale(Y, f, quantity)
    out = {o: np.einsum("fj,fjk,fk->f", Yq[:, i], S_in, np.conj(Yq[:, i])).real for i, o in enumerate(outputs)}
    lin = EqlinResult(
        f,
        "",
        float("nan"),
        list(outputs),
        Y[:, :, 0],
        nl.names,
        np.broadcast_to(np.sqrt(2) * np.sqrt(np.maximum(var_d, 0)), (f.size, L)).copy(),
        np.array(cc),
        np.array(kk),
        np.zeros((f.size, L), dtype=bool),
        np.full(f.size, converged),
        it,
        num.name,
    )
    return StochasticResult(f, out, lin, quantity, dict(zip(outputs, num.psd_units(list(outputs), quantity))))


def gaussian_linearized_model(num: NumericModel, psd, freqs_hz, **options) -> tuple[NumericModel, EqlinResult]:
    """*num* with each nonlinear link's laws replaced by its Gaussian equivalent coefficients under *psd*
    (:func:`gaussian_linearization` on *freqs_hz*, *options* passed on), and the linearization (its
    ``converged`` says whether the coefficients are the fixed point's).

    Parameters
    ----------
    num : NumericModel
        The model whose nonlinear links are linearized.
    psd : PSD
        The excitation (base accelerations), as :func:`gaussian_linearization`.
    freqs_hz : array_like
        Frequencies, in Hz, > 0 and increasing (at least 2).
    **options
        Passed on to :func:`gaussian_linearization` (*rtol*, *max_iter*, *spectrum*, *receptance*).

    Examples
    --------
    >>> import numpy as np, symride
    >>> num = symride.load("seat_bounce").numeric("optimal")
    >>> f = np.geomspace(0.5, 20.0, 200)
    >>> linear, lin = gaussian_linearized_model(num, symride.get_excitation("iso_tractor_class2", f), f)
    >>> bool(lin.converged.all()), linear.nonlinear_laws
    (True, [])
    """
    lin = gaussian_linearization(num, psd, [], freqs_hz, **options).linearization
    linear = num.with_link_coefficients(
        dict(zip(lin.links, lin.c_eq[0])), dict(zip(lin.links, lin.k_eq[0])), "Gaussian linearization"
    )
    return linear, lin
