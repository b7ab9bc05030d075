"""Frequency-dependent equivalent linearization (thesis sect. 4.3.3).

For harmonic base acceleration of amplitude ``A`` on one input, each link
with nonlinear laws is replaced at each frequency by an equivalent viscous
coefficient ``c(w, U)`` (Coulomb and orifice laws, energy balance) and an
equivalent stiffness ``k(U)`` (limit stops, dead-zone describing function),
where ``U`` is the amplitude of the link's deflection.  The linearized
model is the linear model plus ``c g g^T`` in C (``c g g0^T`` in Cf) and
``k g g^T`` in K (``k g g0^T`` in Kf) for each link, built from the same
link objects as the symbolic model.

Solution
--------
``U`` must reproduce itself: ``U = Phi(U)``, the amplitude the linearized
model gives.  Plain fixed-point iteration (eq. 4.24-4.27) crawls near the
stick-slip boundary, where ``Phi'(U) -> 1``.  Here each link's equation is
written as ``rho(U) = Phi(U)/U = 1`` and solved in ``log U`` by the Illinois
variant of regula falsi inside a bracket, for all frequencies at once; with
several nonlinear links the links are solved in turn (block Gauss-Seidel)
until every amplitude settles.  A frequency where ``rho(U) < 1`` even as
``U -> 0`` is locked by friction (the drive cannot overcome it; eq.
4.28-4.30 in general form): the link is rigid there and ``U = 0``.
Frequencies that fail to converge are reported, not hidden.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import lazy_loader
import numpy as np

from .. import plotting
from .._derived import DerivedCache
from ..analysis import quadrature
from ..analysis.frequency import QUANTITY_ORDER, modal_basis
from ..analysis.peaks import BandMaximum, band_maximum
from ..errors import LinearizationError
from ..excitation.harmonic import base_acceleration_amplitude
from ..laws import LawPhysics, law_physics
from ..numeric import NumericModel
from .describing import C_EQ_MAX
from .single_link import reference_damping, single_link_terms, solve_single_link

# scipy.optimize only for the direct fixed-point solve, which few linearizations need: loaded on first use
# (importing it cost 0.26 s of every eqlin command's start)
optimize = lazy_loader.load("scipy.optimize", suppress_warning=True)

__all__ = ["LinearizationError", "EqlinResult", "NonlinearLinks", "harmonic_linearization",
           "stochastic_linearization", "gaussian_linearization", "gaussian_linearized_model", "StochasticResult",
           "harmonic_maximum"]


class NonlinearLinks:
    """The nonlinear laws of a numeric model grouped by link, with their physics (the law table's).

    Attributes
    ----------
    links : list of int
        Indices (into ``num.G``) of links carrying nonlinear laws.
    names : list of str
    physics : list of list of LawPhysics
        The laws of each such link (:class:`symride.laws.LawPhysics`): what each contributes to the
        link's equivalent coefficients.
    lock_force : (L,) array
        The force up to which each link's laws hold it rigid (friction; 0: it always yields).
    k_ref : (L,) array
        The scale of each link's equivalent stiffness (the stops' stiffness), for the convergence tests.
    """

    def __init__(self, num: NumericModel):
        idx = sorted({law.link_index for law in num.nonlinear_laws})
        self.links = idx
        self.names = [num.symbolic.links[i].name for i in idx]
        self.physics: list[list[LawPhysics]] = [[] for _ in idx]
        for law in num.nonlinear_laws:
            self.physics[idx.index(law.link_index)].append(law_physics(num, law))
        self.lock_force = np.array([sum(p.lock_force for p in laws) for laws in self.physics], dtype=float)
        self.k_ref = np.array([sum(p.stiffness_scale for p in laws) for laws in self.physics], dtype=float)
        self.G = num.G[idx]
        self.G0 = num.G0[idx]
        #: ``(F, Cv, Ks, delta)`` of the one nonlinear link for the compiled single-link kernel, or None (several
        #: links, or a law without its terms there: the general path)
        self.single_link_terms = single_link_terms(self) if len(idx) == 1 else None

    def harmonic(self, j: int, w, U) -> tuple[np.ndarray, np.ndarray]:
        """``(c, k)`` of link *j* at amplitudes *U* (frequencies *w*): its laws' describing functions, summed,
        the damping capped at :data:`~symride.nonlinear.describing.C_EQ_MAX`."""
        c = np.zeros_like(U)
        k = np.zeros_like(U)
        for p in self.physics[j]:
            cj, kj = p.harmonic(w, U)
            c = c + cj
            k = k + kj
        return np.minimum(c, C_EQ_MAX), k

    def gaussian(self, sigma_d: np.ndarray, sigma_v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(c, k)`` of every link (L,) for deflection and rate rms *sigma_d*, *sigma_v* (L,): its laws'
        statistical linearizations, summed, the damping capped at C_EQ_MAX."""
        c = np.zeros(len(self.links))
        k = np.zeros(len(self.links))
        for j, laws in enumerate(self.physics):
            for p in laws:
                cj, kj = p.gaussian(float(sigma_d[j]), float(sigma_v[j]))
                c[j] += cj
                k[j] += kj
        return np.minimum(c, C_EQ_MAX), k


#: the :class:`NonlinearLinks` of each numeric model (its laws do not change; a linearized copy is another model)
LINKS = DerivedCache("nonlinear links of numeric models", maxsize=256, max_keys=1)


def nonlinear_links(num: NumericModel) -> NonlinearLinks:
    """:class:`NonlinearLinks` of *num*, built once per numeric model (kept in :data:`LINKS`)."""
    return LINKS.get(num, lambda: NonlinearLinks(num))


@dataclass(frozen=True)
class EqlinResult:
    """Harmonic equivalent linearization over frequency.

    Attributes
    ----------
    freqs_hz : (n_f,) array
    input : str
    amplitude : float
        Base acceleration amplitude, m/s^2 (rad/s^2).
    outputs : list of str
    H : (n_f, n_out) complex array
        Output per unit input of the linearized model (displacement per
        displacement = acceleration per acceleration).
    links : list of str
        Links with nonlinear laws.
    amplitude_U : (n_f, L) array
        Deflection amplitude of each such link.
    c_eq, k_eq : (n_f, L) arrays
        Equivalent damping and stiffness.
    locked : (n_f, L) bool array
        Friction lock-up: the force the link must carry to stay rigid never
        exceeds its friction force (thesis eq. 4.29); the link is rigid.
    converged : (n_f,) bool array
    iterations : int
    branches : tuple of Branch
        With one nonlinear link: every root of the amplitude equation at the
        frequencies where it has several (the jump near a friction-softened
        resonance), with its stability; ``H`` holds the root the bracketed
        solver found.  ``multivalued`` flags those frequencies.
    stick_slip : (n_f, L) bool array
        The link sticks and slips within each cycle: the drive exceeds the
        friction force, but no sliding equivalent-linear solution exists (for
        the seat, ``F < M A < 4 F / pi``).  The rigid-link response is
        reported there; it matches the first harmonic of the exact response
        (Den Hartog) within a few per cent, not its peak.
    """

    freqs_hz: np.ndarray
    input: str
    amplitude: float
    outputs: list
    H: np.ndarray
    links: list
    amplitude_U: np.ndarray
    c_eq: np.ndarray
    k_eq: np.ndarray
    locked: np.ndarray
    converged: np.ndarray
    iterations: int
    model: str = ""
    stick_slip: np.ndarray | None = None
    branches: tuple = ()

    @property
    def multivalued(self) -> np.ndarray:
        """(n_f,) bool: frequencies where the amplitude equation has several roots (a jump)."""
        out = np.zeros(self.freqs_hz.size, dtype=bool)
        for b in self.branches:
            out[np.searchsorted(self.freqs_hz, b.freq_hz)] = True
        return out

    def branches_at(self, freq_hz: float) -> list:
        """The branches (:class:`~symride.nonlinear.branches.Branch`) at one frequency of the result."""
        return [b for b in self.branches if b.freq_hz == freq_hz]

    def __post_init__(self):
        if self.stick_slip is None:
            object.__setattr__(self, "stick_slip", np.zeros_like(self.locked))

    @property
    def status(self) -> str:
        """``"converged"`` or ``"not_converged"``."""
        return "converged" if bool(np.all(self.converged)) else "not_converged"

    @property
    def message(self) -> str:
        """Which frequencies did not converge, if any."""
        bad = self.freqs_hz[~self.converged]
        stick = self.freqs_hz[self.stick_slip.any(axis=1)]
        note = "" if stick.size == 0 else (
            f"; stick-slip (no sliding equivalent-linear solution, rigid-link response reported) at {stick.size} "
            f"frequencies, {stick.min():.4g}-{stick.max():.4g} Hz")
        multi = self.freqs_hz[self.multivalued]
        if multi.size:
            note += (f"; several amplitudes (a jump) at {multi.size} frequencies, {multi.min():.4g}-{multi.max():.4g} "
                     "Hz: see branches")
        if bad.size == 0:
            return f"converged at all {self.freqs_hz.size} frequencies in {self.iterations} iterations{note}"
        return (f"did not converge at {bad.size} frequencies: "
                + ", ".join(f"{f:.4g} Hz" for f in bad[:10]) + (" ..." if bad.size > 10 else "") + note)

    def transmissibility(self, output: str) -> np.ndarray:
        """``|H|`` of one output."""
        if output not in self.outputs:
            raise KeyError(f"no output {output!r} (valid: {', '.join(self.outputs)})")
        return np.abs(self.H[:, self.outputs.index(output)])

    def lockup_band(self, link: str | None = None) -> tuple[float, float] | None:
        """Frequency range where friction locks *link* (the first nonlinear link by default)."""
        j = 0 if link is None else self.links.index(link)
        f = self.freqs_hz[self.locked[:, j]]
        return (float(f.min()), float(f.max())) if f.size else None

    def plot(self, outputs: Sequence[str] | None = None, ax=None):
        """Transmissibility of the linearized model; returns the figure."""
        return plotting.plot_eqlin(self, list(outputs or self.outputs), ax=ax)


def _receptance_with(num, G, G0, c, k, w):
    """(n_f, n, m) receptance with per-frequency link coefficients c, k (n_f, L)."""
    C = num.C[None] + np.einsum("fl,li,lj->fij", c, G, G)
    K = num.K[None] + np.einsum("fl,li,lj->fij", k, G, G)
    Cf = num.Cf[None] + np.einsum("fl,li,lj->fij", c, G, G0)
    Kf = num.Kf[None] + np.einsum("fl,li,lj->fij", k, G, G0)
    Z = K - (w**2)[:, None, None] * num.M[None] + 1j * w[:, None, None] * C
    return np.linalg.solve(Z, Kf + 1j * w[:, None, None] * Cf)


#: the checked modal expansion of ``Z0^-1 [G^T, Kf + i w Cf]`` of each numeric model (:func:`_base_deflections`)
BASE_BASES = DerivedCache("modal expansions of the links' base deflections", maxsize=256, max_keys=1)


def _base_deflections(num, G, G0, w, receptance: str = "direct"):
    """``(A, D0)``: the links' mutual receptance ``A = G Z0^-1 G^T`` (n_f, L, L) and their deflections per unit
    base acceleration ``D0`` (n_f, L, m) in the model without the links' equivalent coefficients.  With
    coefficients ``kappa = k + i w c`` added on the links, the push-through identity
    ``G (Z0 + G^T kappa G)^-1 = (I + A kappa)^-1 G Z0^-1`` gives their deflections ``(I + A kappa)^-1 D0``:
    an L x L solve per frequency instead of the n x n one.

    ``Z0^-1 [G^T, Kf + i w Cf]`` is the receptance of the model with the links' unit forces as further
    inputs (``Kf`` extended by ``G^T``, ``Cf`` by zeros).  *receptance* ``"direct"`` solves it in one batched
    solve; ``"modal"`` evaluates its checked modal expansion (:func:`~symride.analysis.frequency.modal_basis`,
    kept per model in :data:`BASE_BASES`) from one real matrix product, the same to rounding (a design
    evaluation's many frequencies), and solves directly a model it does not hold for (defective, a mode
    without damping)."""
    n, L = num.M.shape[0], G.shape[0]
    Cf = np.concatenate([np.zeros((n, L)), num.Cf], axis=1)
    Kf = np.concatenate([G.T, num.Kf], axis=1)
    basis = None
    if receptance == "modal":
        basis = BASE_BASES.get(num, lambda: modal_basis(num.M, num.C, num.K, Cf, Kf), key=G.tobytes())
    covering = None if basis is None else basis.covering(w, num.M, num.C, num.K, Cf, Kf)
    if covering is not None:
        if covering is not basis:  # checked at the new ends: remember the wider range
            BASE_BASES.replace(num, covering, key=G.tobytes())
        GX = covering.response(w, G)
    else:
        Z = num.K[None] - (w**2)[:, None, None] * num.M[None] + 1j * w[:, None, None] * num.C[None]
        rhs = np.concatenate([np.broadcast_to(G.T, (w.size, *G.T.shape)),
                              num.Kf[None] + 1j * w[:, None, None] * num.Cf[None]], axis=2)
        GX = np.einsum("li,fij->flj", G, np.linalg.solve(Z, rhs))
    return GX[:, :, :L], (GX[:, :, L:] - G0[None]) / (-(w**2))[:, None, None]


def harmonic_linearization(num: NumericModel, input: str, amplitude: float, freqs_hz,
                           outputs: Sequence[str] | None = None, *, amplitude_kind: str = "acceleration",
                           rtol: float = 1e-8, max_iter: int = 200, _force_general: bool = False,
                           _branches: bool = True) -> EqlinResult:
    """Equivalent linearization of *num* under harmonic base acceleration (see the module notes).

    Parameters
    ----------
    num : NumericModel
        The model whose nonlinear links are linearized.
    input : str
        Input carrying the excitation (one of ``num.inputs``).
    amplitude : float or array (one per frequency)
        Base acceleration amplitude (m/s^2 or rad/s^2), > 0; with ``amplitude_kind="displacement"`` a
        base displacement amplitude (m or rad), the acceleration then ``X w^2`` (growing as w^2).
    freqs_hz : array_like
        Frequencies, in Hz, finite and > 0.
    outputs : sequence of str, optional
        Outputs to report (default: the coordinates).
    amplitude_kind : str
        What *amplitude* is: ``"acceleration"`` (default) or ``"displacement"``.
    rtol : float
        Relative tolerance on each link amplitude (default 1e-8).
    max_iter : int
        Iteration limit (bracketing steps per link sweep times sweeps; default 200).

    With a single nonlinear link the solve runs per frequency in a compiled
    kernel on the Sherman-Morrison form of the deflection; with several, the
    vectorized bracketing above.

    A semi-active damper is linearized as its always-on (passive) orifice.
    """
    inputs = num.inputs
    if input not in inputs:
        raise LinearizationError(f"model {num.name!r} has no input {input!r} (valid: {', '.join(inputs)})")
    f = np.asarray(freqs_hz, dtype=float).reshape(-1)
    if f.size == 0 or not (np.isfinite(f) & (f > 0)).all():
        raise LinearizationError("frequencies must be finite and > 0 Hz")
    if amplitude_kind == "acceleration" and isinstance(amplitude, (int, float)):
        amp = amp_out = float(amplitude)  # one acceleration at every frequency: checked once
        if not (math.isfinite(amp) and amp > 0):
            raise LinearizationError(f"amplitude must be a finite number > 0, got {amplitude}")
    else:
        amp = base_acceleration_amplitude(amplitude, f, amplitude_kind)
        if not (np.isfinite(amp) & (amp > 0)).all():
            raise LinearizationError(f"amplitude must be a finite number > 0, got {amplitude}")
        amp_out = float(amp[0]) if (amp == amp[0]).all() else amp.copy()
    outputs = list(outputs) if outputs is not None else num.coordinates
    rows_q, rows_q0 = num.output_rows(outputs)
    nl = nonlinear_links(num)
    w = 2 * np.pi * f
    j_in = inputs.index(input)
    X0 = amp / w**2                                     # base displacement amplitude
    L = len(nl.links)
    terms = nl.single_link_terms if L == 1 and not _force_general else None
    if terms is not None:
        s = solve_single_link(num, nl, j_in, f, X0, outputs, rows_q, rows_q0, rtol, max_iter, _branches, terms)
        return EqlinResult(f, input, amp_out, outputs, s.Y, nl.names, s.U[:, None], s.c[:, None], s.k[:, None],
                           s.locked[:, None], s.converged, s.iterations, num.name, s.stick_slip[:, None], s.branches)

    U = np.zeros((f.size, L))
    c = np.zeros((f.size, L))
    k = np.zeros((f.size, L))
    locked = np.zeros((f.size, L), dtype=bool)
    converged = np.ones(f.size, dtype=bool)
    total_iter = 0

    def amplitudes(c, k):
        H = _receptance_with(num, nl.G, nl.G0, c, k, w)[:, :, j_in]          # (n_f, n)
        defl = np.einsum("li,fi->fl", nl.G, H) - nl.G0[None, :, j_in]         # per unit base displacement
        return np.abs(defl) * X0[:, None], H

    if L:
        # start from the amplitudes with a reference damping on every nonlinear link (regular even
        # where the linear part alone is undamped)
        U, _ = amplitudes(np.full((f.size, L), reference_damping(num)), k)
        U = np.maximum(U, 1e-12)
        for sweep in range(50):
            U_prev = U.copy()
            for j in range(L):
                Uj, lk, ok, it = _solve_link(j, nl, w, U, c, k, amplitudes, rtol, max_iter)
                U[:, j], locked[:, j] = Uj, lk
                c[:, j], k[:, j] = nl.harmonic(j, w, np.where(lk, 0.0, Uj))
                c[lk, j] = C_EQ_MAX
                converged &= ok
                total_iter += it
            change = np.abs(U - U_prev) / np.maximum(np.abs(U), 1e-300)
            if L == 1 or np.all((change <= 10 * rtol) | locked):
                break
        else:
            converged &= False
    # No sliding root is not yet lock-up: friction holds the link only while the force it must carry
    # with the link rigid stays within F (thesis eq. 4.29, M A < F for the seat).  Between that and the
    # describing function's own limit (4 F / pi for the seat) the link sticks and slips each cycle
    # (Den Hartog): no equivalent-linear solution exists, and the rigid response is reported, flagged.
    stick_slip = np.zeros_like(locked)
    for j in range(L):
        if not np.any(locked[:, j]) or nl.lock_force[j] <= 0:
            continue
        rigid = c.copy()
        rigid[:, j] = C_EQ_MAX
        force = C_EQ_MAX * w * amplitudes(rigid, k)[0][:, j]
        stick_slip[:, j] = locked[:, j] & (force > nl.lock_force[j] * (1.0 + 1e-9))
    locked &= ~stick_slip
    Hj = (_receptance_with(num, nl.G, nl.G0, c, k, w) if L else
          _receptance_with(num, nl.G, nl.G0, np.zeros((f.size, 0)), np.zeros((f.size, 0)), w))[:, :, j_in]
    Y = np.einsum("oi,fi->fo", rows_q, Hj) + rows_q0[None, :, j_in]
    return EqlinResult(f, input, amp_out, outputs, Y, nl.names, U, c, k, locked, converged, total_iter, num.name,
                       stick_slip)


#: Brent's tolerance (fraction of a bracket in log frequency) of :func:`harmonic_maximum`: a harmonic
#: linearization's curve can end in a jump (a stop engaging, a friction-softened resonance folding over), where
#: its maximum is the end of a branch and the value is only as exact as that end is located (the curve's slope
#: there is finite; Brent's own floor, sqrt(machine epsilon) of log f, puts the value within a few 1e-8 of itself:
#: the bounce seat's 6.2736794 at 1.3667181 Hz, against the default tolerance's 2e-6)
JUMP_XTOL = 1e-8


def harmonic_maximum(num: NumericModel, result: EqlinResult, output: str, *, amplitude_kind: str = "acceleration",
                     band: tuple[float, float] | None = None, branch: str = "solver") -> BandMaximum:
    """The largest transmissibility of *output* in a harmonic linearization *result* of *num*, off its grid.

    The linearization has no closed form in frequency (each frequency solves its own amplitude
    equation), so the maximum is refined by solving it again at frequencies between the grid's
    points: :func:`~symride.analysis.peaks.band_maximum` on the converged frequencies' values as
    seeds, Brent's method in the brackets around their maxima, and seeds around the modes of the
    model linearized at the grid's maximum (whose near-undamped ones flag the result).
    *amplitude_kind* is the one *result* was computed with; *band* defaults to the grid's range.

    *branch* ``"solver"`` (default) reads the curve of ``result.H``, the root the bracketed solver found at
    each frequency (what :meth:`EqlinResult.plot` draws); ``"upper"`` the largest stable root at each
    frequency where the amplitude equation has several (``result.branches``, one nonlinear link): the
    upper branch of a jump, which an upward sweep follows, and which can peak above the solver's curve.
    A result whose amplitude varies over frequency otherwise (an array of accelerations) cannot be
    evaluated between its points: its largest converged sample is returned (``evaluations`` 0).

    Examples
    --------
    >>> import symride
    >>> num = symride.load("seat_bounce").numeric("optimal")
    >>> peaks = [harmonic_maximum(num, harmonic_linearization(num, "z0", 2.0, np.geomspace(0.1, 20, n), ["z1"]), "z1")
    ...          for n in (60, 400)]
    >>> [round(p.value, 4) for p in peaks], peaks[0].sampled < peaks[0].value
    ([6.2737, 6.2737], True)
    """
    if branch not in ("solver", "upper"):
        raise LinearizationError(f"branch must be 'solver' or 'upper', got {branch!r}")

    def values(r):
        v = r.transmissibility(output)
        v = np.where(r.converged & np.isfinite(v), v, 0.0)
        if branch == "upper":
            for b in r.branches:
                if b.stable:
                    k = np.flatnonzero(r.freqs_hz == b.freq_hz)
                    v[k] = np.maximum(v[k], b.transmissibility[output])
        return v

    f = result.freqs_hz
    t = values(result)
    ok = result.converged & np.isfinite(result.transmissibility(output))
    if not ok.any():
        raise LinearizationError(f"the linearization converged at none of its {f.size} frequencies: {result.message}")
    lo, hi = (float(f.min()), float(f.max())) if band is None else (float(band[0]), float(band[1]))
    i = int(np.argmax(np.where(ok, t, -np.inf)))
    amp = np.atleast_1d(np.asarray(result.amplitude, dtype=float))
    if amp.size > 1 and amplitude_kind == "acceleration" or not hi > lo:
        return BandMaximum(float(t[i]), float(f[i]), float(t[i]), 0, (lo, hi))
    amplitude = float(amp[0]) if amplitude_kind == "acceleration" else float(amp[0] / (2 * np.pi * f[0]) ** 2)

    def response(g):
        return values(harmonic_linearization(num, result.input, amplitude, g, [output], amplitude_kind=amplitude_kind))

    at_peak = num.with_link_coefficients({name: float(result.c_eq[i, j]) for j, name in enumerate(result.links)},
                                         {name: float(result.k_eq[i, j]) for j, name in enumerate(result.links)})
    return band_maximum(response, (lo, hi), grid=f[ok], values=t[ok], modes=at_peak.modes(), xtol=JUMP_XTOL)


def _solve_link(j, nl, w, U, c, k, amplitudes, rtol, max_iter):
    """Solve rho(U_j) = 1 for link j at every frequency, the other links held (Illinois, log U)."""
    n_f = w.size

    cc, kk = c.copy(), k.copy()

    def rho(Uj):
        cc[:, j], kk[:, j] = nl.harmonic(j, w, Uj)
        amp, _ = amplitudes(cc, kk)
        return amp[:, j] / Uj

    # bracket in log U: lo where rho > 1 (response exceeds the assumed amplitude), hi where rho < 1
    hi = np.maximum(U[:, j], 1e-12) * 4.0
    r_hi = rho(hi)
    for _ in range(60):
        grow = r_hi >= 1.0
        if not np.any(grow):
            break
        hi = np.where(grow, hi * 10.0, hi)
        r_hi = np.where(grow, rho(hi), r_hi)
    # the smallest amplitude worth trying: friction's c_eq still 100 times below its cap
    floor = np.maximum(400.0 * nl.lock_force[j] / (math.pi * w * C_EQ_MAX), hi * 1e-12)
    lo = np.maximum(np.minimum(U[:, j], hi) * 0.25, floor)
    r_lo = rho(lo)
    for _ in range(60):
        shrink = (r_lo < 1.0) & (lo > floor * 1.0001)
        if not np.any(shrink):
            break
        lo = np.where(shrink, np.maximum(lo * 0.1, floor), lo)
        r_lo = np.where(shrink, rho(lo), r_lo)
    locked = r_lo < 1.0              # even the smallest amplitude is not sustained: friction locks the link
    if nl.lock_force[j] == 0:
        locked[:] = False
    a, b = np.log(lo), np.log(hi)
    fa, fb = np.log(np.maximum(r_lo, 1e-300)), np.log(np.maximum(r_hi, 1e-300))
    done = locked | ~(fa > 0) | ~(fb <= 0)
    x = np.where(done, b, 0.5 * (a + b))
    side = np.zeros(n_f)
    it = 0
    for it in range(1, max_iter + 1):
        active = ~done
        if not np.any(active):
            break
        x = np.where(active, (a * fb - b * fa) / np.where(fb - fa != 0, fb - fa, 1.0), x)
        fx = np.log(np.maximum(rho(np.exp(x)), 1e-300))
        left = active & (fx > 0)
        right = active & (fx <= 0)
        # Illinois: halve the function value at the end that stays
        fb = np.where(left & (side == 1), fb / 2, fb)
        fa = np.where(right & (side == -1), fa / 2, fa)
        a, fa = np.where(left, x, a), np.where(left, fx, fa)
        b, fb = np.where(right, x, b), np.where(right, fx, fb)
        side = np.where(left, 1, np.where(right, -1, side))
        done |= active & ((np.abs(b - a) <= rtol) | (np.abs(fx) <= rtol))
    converged = done | locked
    Uj = np.where(locked, 0.0, np.exp(x))
    return Uj, locked, converged, it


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


def stochastic_linearization(num: NumericModel, psd, input: str, outputs: Sequence[str], *, f_min: float,
                             f_max: float, df: float, quantity: str = "acceleration",
                             freqs_hz=None, **kwargs) -> StochasticResult:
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
        raise LinearizationError(f"excitation {psd.name} has no axis {from_axis!r} for input {input!r} "
                                 f"(axes: {', '.join(psd.axes)})")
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
            self.dy = (self.dy + [y - self.y])[-self.depth:]
            self.dr = (self.dr + [r - self.r])[-self.depth:]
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
    kappa = k + 1j * w[:, None] * c                                                    # (n_f, L)
    if L == 1:
        D = D0 / (1.0 + A[:, :, 0] * kappa)[:, :, None]                                  # per base accel.
    else:
        D = np.linalg.solve(np.eye(L)[None] + A * kappa[:, None, :], D0)
    return np.einsum("flj,fjk,flk->fl", D, S_in, np.conj(D)).real


def _gaussian_coefficients(num, nl, f, S_in, weights, rtol, max_iter, start=None, base=None, receptance="direct"):
    """The Gaussian fixed point ``(c, k, var_d, converged, iterations)`` with the deflection and rate variances
    integrated by the rule ``(f, weights)`` (see :func:`gaussian_linearization`), from *start* ``(c, k)``;
    *base* the :func:`_base_deflections` at *f* when already computed."""
    w = 2 * np.pi * f
    L = len(nl.links)
    A, D0 = _base_deflections(num, nl.G, nl.G0, w, receptance) if base is None else base
    k_scale = np.maximum(nl.k_ref, 1.0)
    weights_rate = weights * w**2

    def expected_slopes(c, k):
        """The coefficients the response of the model linearized with (c, k) asks for, and its deflection
        variances."""
        P = _deflection_psds(A, D0, S_in, w, c, k)                                     # deflection PSDs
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
        return max(float(np.max(res_c[c_new > 1e-12], initial=0.0)), float(np.max(np.abs(k_new - k) / k_scale,
                                                                                  initial=0.0)))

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
            memo[key] = (_base_deflections(num, nl.G, nl.G0, 2 * np.pi * fq, receptance),
                         _input_matrix(spectrum, num.inputs, fq))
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
            num, nl, fq, S, weights, rtol, max_iter, start=(c, k), base=base, receptance=receptance)
        its += it
        change = max(float(np.max(np.abs(c_new - c) / np.maximum(np.abs(c_new), 1e-300), initial=0.0)),
                     float(np.max(np.abs(k_new - k) / np.maximum(np.maximum(np.abs(k_new), nl.k_ref), 1e-300),
                                  initial=0.0)))
        c, k = c_new, k_new
        if change <= ROUND_RTOL and q.converged:
            return c, k, var_d, converged, its, nodes
    return c, k, var_d, False, its, nodes


def gaussian_linearization(num: NumericModel, psd, outputs: Sequence[str], freqs_hz, *, rtol: float = 1e-6,
                           max_iter: int = 200, quantity: str = "acceleration", spectrum=None,
                           receptance: str = "direct") -> StochasticResult:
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
    c, k, var_d, converged, it = _gaussian_coefficients(num, nl, f, S_in, _trapezoid_weights(f), rtol, max_iter,
                                                        receptance=receptance)
    if spectrum is not None and L:
        c, k, var_d, converged, more, _ = _quadrature_rounds(num, nl, f[0], f[-1], spectrum, c, k, rtol, max_iter,
                                                             receptance)
        it += more
    cc, kk = np.broadcast_to(c, (f.size, L)), np.broadcast_to(k, (f.size, L))
    rows_q, rows_q0 = num.output_rows(list(outputs))
    if outputs:
        H = _receptance_with(num, nl.G, nl.G0, cc, kk, w)
        Y = np.einsum("oi,fij->foj", rows_q, H) + rows_q0[None]
    else:        # only the coefficients asked for (ride, design problems): no full solve
        Y = np.zeros((f.size, 0, len(num.inputs)), dtype=complex)
    Yq = _scale(Y, f, quantity)
    out = {o: np.einsum("fj,fjk,fk->f", Yq[:, i], S_in, np.conj(Yq[:, i])).real for i, o in enumerate(outputs)}
    lin = EqlinResult(f, "", float("nan"), list(outputs), Y[:, :, 0], nl.names,
                      np.broadcast_to(np.sqrt(2) * np.sqrt(np.maximum(var_d, 0)), (f.size, L)).copy(),
                      np.array(cc), np.array(kk), np.zeros((f.size, L), dtype=bool),
                      np.full(f.size, converged), it, num.name)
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
    linear = num.with_link_coefficients(dict(zip(lin.links, lin.c_eq[0])), dict(zip(lin.links, lin.k_eq[0])),
                                        "Gaussian linearization")
    return linear, lin
