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

The statistical (Gaussian) linearization under random excitation is :mod:`symride.nonlinear.gaussian`.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Sequence
from dataclasses import dataclass

import lazy_loader
import numpy as np

from .. import plotting
from .._derived import DerivedCache
from ..analysis.frequency import modal_basis
from ..analysis.peaks import BandMaximum, band_maximum
from ..errors import LinearizationError
from ..excitation.harmonic import base_acceleration_amplitude
from ..laws import LawPhysics, law_physics
from ..numeric import NumericModel
from .describing import C_EQ_MAX
from .single_link import reference_damping, single_link_plan, single_link_terms, solve_single_link

# scipy.optimize only for the direct fixed-point solve, which few linearizations need: loaded on first use
# (importing it cost 0.26 s of every eqlin command's start)
optimize = lazy_loader.load("scipy.optimize", suppress_warning=True)

__all__ = ["LinearizationError", "EqlinResult", "NonlinearLinks", "harmonic_linearization", "harmonic_maximum"]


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
    branches : sequence of Branch
        With one nonlinear link: every root of the amplitude equation at the
        frequencies where it has several (the jump near a friction-softened
        resonance), with its stability; ``H`` holds the root the bracketed
        solver found.  ``multivalued`` flags those frequencies.  A
        :class:`~symride.nonlinear.branches.Branches` (equal to the tuple of its
        :class:`~symride.nonlinear.branches.Branch` objects, made on first use) or ``()``.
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
    branches: Sequence = ()

    @property
    def multivalued(self) -> np.ndarray:
        """(n_f,) bool: frequencies where the amplitude equation has several roots (a jump)."""
        freqs = getattr(self.branches, "freqs_hz", None)  # (Branches: without making its Branch objects)
        freqs = [b.freq_hz for b in self.branches] if freqs is None else freqs
        return np.isin(self.freqs_hz, freqs)  # (by value: the grid need not be sorted)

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
        note = (
            ""
            if stick.size == 0
            else (
                f"; stick-slip (no sliding equivalent-linear solution, rigid-link response reported) at {stick.size} "
                f"frequencies, {stick.min():.4g}-{stick.max():.4g} Hz"
            )
        )
        multi = self.freqs_hz[self.multivalued]
        if multi.size:
            note += (
                f"; several amplitudes (a jump) at {multi.size} frequencies, {multi.min():.4g}-{multi.max():.4g} "
                "Hz: see branches"
            )
        if bad.size == 0:
            return f"converged at all {self.freqs_hz.size} frequencies in {self.iterations} iterations{note}"
        return (
            f"did not converge at {bad.size} frequencies: "
            + ", ".join(f"{f:.4g} Hz" for f in bad[:10])
            + (" ..." if bad.size > 10 else "")
            + note
        )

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
        rhs = np.concatenate(
            [np.broadcast_to(G.T, (w.size, *G.T.shape)), num.Kf[None] + 1j * w[:, None, None] * num.Cf[None]], axis=2
        )
        GX = np.einsum("li,fij->flj", G, np.linalg.solve(Z, rhs))
    return GX[:, :, :L], (GX[:, :, L:] - G0[None]) / (-(w**2))[:, None, None]


def harmonic_linearization(
    num: NumericModel,
    input: str,
    amplitude: float,
    freqs_hz,
    outputs: Sequence[str] | None = None,
    *,
    amplitude_kind: str = "acceleration",
    rtol: float = 1e-8,
    max_iter: int = 200,
    _force_general: bool = False,
    _branches: bool = True,
) -> EqlinResult:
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
    nl = nonlinear_links(num)
    w = 2 * np.pi * f
    j_in = inputs.index(input)
    X0 = amp / w**2  # base displacement amplitude
    L = len(nl.links)
    terms = nl.single_link_terms if L == 1 and not _force_general else None
    if terms is not None:
        plan = single_link_plan(num, nl, j_in, outputs, terms)
        s = solve_single_link(num, plan, f, w, X0, rtol, max_iter, _branches)
        return EqlinResult(
            f,
            input,
            amp_out,
            outputs,
            s.Y,
            nl.names,
            s.U[:, None],
            s.c[:, None],
            s.k[:, None],
            s.locked[:, None],
            s.converged,
            s.iterations,
            num.name,
            s.stick_slip[:, None],
            s.branches,
        )
    rows_q, rows_q0 = num.output_rows(outputs)

    U = np.zeros((f.size, L))
    c = np.zeros((f.size, L))
    k = np.zeros((f.size, L))
    locked = np.zeros((f.size, L), dtype=bool)
    converged = np.ones(f.size, dtype=bool)
    total_iter = 0

    def amplitudes(c, k):
        H = _receptance_with(num, nl.G, nl.G0, c, k, w)[:, :, j_in]  # (n_f, n)
        defl = np.einsum("li,fi->fl", nl.G, H) - nl.G0[None, :, j_in]  # per unit base displacement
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
    Hj = (
        _receptance_with(num, nl.G, nl.G0, c, k, w)
        if L
        else _receptance_with(num, nl.G, nl.G0, np.zeros((f.size, 0)), np.zeros((f.size, 0)), w)
    )[:, :, j_in]
    Y = np.einsum("oi,fi->fo", rows_q, Hj) + rows_q0[None, :, j_in]
    return EqlinResult(
        f, input, amp_out, outputs, Y, nl.names, U, c, k, locked, converged, total_iter, num.name, stick_slip
    )


#: Brent's tolerance (fraction of a bracket in log frequency) of :func:`harmonic_maximum`: a harmonic
#: linearization's curve can end in a jump (a stop engaging, a friction-softened resonance folding over), where
#: its maximum is the end of a branch and the value is only as exact as that end is located (the curve's slope
#: there is finite; Brent's own floor, sqrt(machine epsilon) of log f, puts the value within a few 1e-8 of itself:
#: the bounce seat's 6.2736794 at 1.3667181 Hz, against the default tolerance's 2e-6)
JUMP_XTOL = 1e-8


def harmonic_maximum(
    num: NumericModel,
    result: EqlinResult,
    output: str,
    *,
    amplitude_kind: str = "acceleration",
    band: tuple[float, float] | None = None,
    branch: str = "solver",
) -> BandMaximum:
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

    at_peak = num.with_link_coefficients(
        {name: float(result.c_eq[i, j]) for j, name in enumerate(result.links)},
        {name: float(result.k_eq[i, j]) for j, name in enumerate(result.links)},
    )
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
    locked = r_lo < 1.0  # even the smallest amplitude is not sustained: friction locks the link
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


#: the statistical linearization's names, which lived here until it moved to :mod:`symride.nonlinear.gaussian`
_MOVED = ("StochasticResult", "stochastic_linearization", "gaussian_linearization", "gaussian_linearized_model")


def __getattr__(name: str):
    """``symride.nonlinear.eqlin.gaussian_linearization`` and the other moved names still resolve (the module
    that now holds them imports this one, so they are looked up on first use, not imported here)."""
    if name in _MOVED:
        return getattr(importlib.import_module(".gaussian", __package__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
