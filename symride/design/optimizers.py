"""Optimisers behind one interface: the thesis' penalty + Hooke-Jeeves, and scipy's methods.

Every optimiser minimises over design variables scaled to their bounds
(``u = (x - low) / (high - low)`` in [0, 1]) and sees the problem as an
objective ``U(u)`` and constraints ``g_j(u) >= 0`` (eq. 6.19-6.20).

=====================  ======================================================
``hooke-jeeves``       the thesis' method (sect. 6.3): exploratory moves of
                       step delta_i along each variable, a pattern move to the
                       temporary head ``x + AF (x - x_previous)`` (eq. 6.27)
                       while it improves, the step halved when nothing does,
                       stop when the step or the change of the objective falls
                       below its tolerance; then a seeded random search around
                       the optimum, as SEEK1 did.  Constraints by an exterior
                       penalty: ``penalty="rising"`` (eq. 6.23, r_k = 10^k
                       over a sequence of minimisations) or ``"fixed"`` (eq.
                       6.25: U + 1e20 sum <g_j>, the thesis' form)
``nelder-mead``,       scipy.optimize.minimize on the penalised objective
``powell``             (eq. 6.23, rising r_k), bounds as bounds
``differential-``      scipy.optimize.differential_evolution, seeded, the
``evolution``          constraints as NonlinearConstraint
``slsqp``, ``cobyqa``  scipy.optimize.minimize with the constraints as real
                       constraints
=====================  ======================================================

New optimisers subclass :class:`Optimizer` (its docstring states the contract)
and are registered under a name by :func:`register_optimizer`; every layer
that takes an optimiser name (:func:`~symride.design.optimize.optimize`, the
Pareto front, ``symride optimize --method``) reads :data:`OPTIMIZERS` when it
is called, so a registered optimiser works everywhere a bundled one does.  A
registration lives in the process that made it: with ``--executor processes``
or ``dask`` the workers must import the module that registers it.
"""

from __future__ import annotations

import math
import re
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field

import lazy_loader
import numpy as np

from ..errors import SymrideError

# imported on first use (0.27 s): `symride problems` imports this module for FEASIBILITY_TOL and PENALTIES
so = lazy_loader.load("scipy.optimize", suppress_warning=True)

__all__ = [
    "FEASIBILITY_TOL",
    "PENALTIES",
    "Optimizer",
    "HookeJeeves",
    "ScipyMinimize",
    "DifferentialEvolution",
    "OPTIMIZERS",
    "get_optimizer",
    "register_optimizer",
    "RawResult",
    "OptimizerError",
    "hooke_jeeves",
]


#: a constraint counts as met when g >= -FEASIBILITY_TOL (g is normalised by its limit; the exterior penalty
#: approaches the optimum from outside, by about 1 / r)
FEASIBILITY_TOL = 1e-6
#: Hooke-Jeeves' penalties: name -> what it is (recorded in every result)
PENALTIES = {
    "fixed": "eq. 6.25: U + 1e20 sum <g_j>, linear, one fixed r (the thesis' SEEK1 runs)",
    "rising": "eq. 6.23: U + r_k sum <g_j>^2, r_k = 1, 1e2, ... 1e8 over a sequence of minimisations",
}


class OptimizerError(SymrideError, ValueError):
    """An unknown optimiser or invalid options."""


@dataclass
class RawResult:
    """What an optimiser returns, in scaled variables."""

    u: np.ndarray
    objective: float
    iterations: int
    evaluations: int
    status: str  # "converged", "max_evaluations", "infeasible"
    message: str
    history: list = field(default_factory=list)  # (evaluation, best objective so far)


class _Counted:
    """Objective and constraints with caching of the last point and a history of the best value."""

    def __init__(self, evaluate: Callable, max_evaluations: int):
        self.evaluate, self.max = evaluate, max_evaluations
        self.n, self.best, self.history, self._cache = 0, math.inf, [], {}

    def __call__(self, u) -> tuple[float, np.ndarray]:
        key = tuple(np.round(np.asarray(u, dtype=float), 12))
        if key not in self._cache:
            self.n += 1
            f, g = self.evaluate(np.asarray(u, dtype=float))
            self._cache = (
                {key: (f, np.asarray(g, dtype=float))}
                if len(self._cache) > 4096
                else {**self._cache, key: (f, np.asarray(g, dtype=float))}
            )
            if np.all(self._cache[key][1] >= -FEASIBILITY_TOL) and f < self.best:
                self.best = f
                self.history.append((self.n, f))
        return self._cache[key]


class Optimizer(ABC):
    """Base class of the optimisers: what one must do to be used by :func:`~symride.design.optimize.optimize`.

    The contract:

    * :meth:`minimize` takes ``evaluate(u) -> (objective, g)`` over the scaled variables ``u`` in
      ``[0, 1]^n`` (``objective`` a float, ``g`` an array, feasible where every ``g_j >=
      -FEASIBILITY_TOL``; an evaluation that failed returns ``objective = inf`` and infeasible ``g``),
      the start ``u0`` and an integer ``seed``;
    * it never evaluates outside ``[0, 1]^n`` (clip), and never more than its ``max_evaluations`` times
      (count with the evaluations it is given, not its own iterations);
    * it is deterministic for a given ``seed`` (a seeded ``numpy.random.default_rng``), so that serial,
      process and Dask runs give the same optimum;
    * it returns a :class:`RawResult` with ``status`` ``"converged"``, ``"max_evaluations"`` or
      ``"infeasible"`` (:func:`_finish` sets ``"infeasible"`` when the final point violates a constraint)
      and a ``message``; a numerical failure is a status, never an exception;
    * its options are checked in ``__init__`` (raise :class:`OptimizerError` naming the option), so a
      bad option fails before any evaluation;
    * ``name`` is the name it is registered under.

    Examples
    --------
    A seeded random search, registered and used by name:

    >>> class RandomSearch(Optimizer):
    ...     name = "random-search-example"
    ...     def __init__(self, *, max_evaluations: int = 200):
    ...         self.max_evaluations = max_evaluations
    ...     def minimize(self, evaluate, u0, seed=0):
    ...         rng = np.random.default_rng(seed)
    ...         best = min((rng.uniform(0, 1, u0.size) for _ in range(self.max_evaluations)),
    ...                    key=lambda u: evaluate(u)[0])
    ...         f, _ = evaluate(best)
    ...         return RawResult(best, f, self.max_evaluations, self.max_evaluations + 1, "converged", "")
    >>> _ = register_optimizer(RandomSearch.name, RandomSearch)
    >>> get_optimizer("random-search-example", max_evaluations=50).max_evaluations
    50
    >>> del OPTIMIZERS["random-search-example"]
    """

    name = "base"

    @abstractmethod
    def minimize(self, evaluate: Callable, u0: np.ndarray, seed: int = 0) -> RawResult:
        """Minimise ``evaluate(u)[0]`` subject to ``evaluate(u)[1] >= 0`` over ``u`` in ``[0, 1]^n`` from *u0*."""


def _penalised(counted: _Counted, r: float, squared: bool = True):
    def fun(u):
        f, g = counted(np.clip(u, 0.0, 1.0))
        v = np.minimum(g, 0.0)
        return f + r * float(np.sum(v * v) if squared else -np.sum(v))

    return fun


def hooke_jeeves(
    fun: Callable,
    u0: np.ndarray,
    *,
    step: float = 0.1,
    min_step: float = 1e-4,
    accel: float = 1.0,
    ftol: float = 1e-10,
    max_evaluations: int = 4000,
    counter: Callable[[], int] = lambda: 0,
) -> tuple[np.ndarray, float, int, str]:
    """Hooke and Jeeves' pattern search on [0, 1]^n (sect. 6.3 steps i-vii).

    Returns ``(u, f, stages, status)``.

    Examples
    --------
    >>> rosen = lambda u: (1 - 4 * u[0] + 2) ** 2 + 100 * ((4 * u[1] - 2) - (4 * u[0] - 2) ** 2) ** 2
    >>> u, f, _, status = hooke_jeeves(rosen, np.array([0.2, 0.2]), min_step=1e-7, max_evaluations=20000)
    >>> status, [round(float(4 * x - 2), 3) for x in u]
    ('converged', [1.0, 1.0])
    """
    n = u0.size
    evals = [0]

    def f(u):
        evals[0] += 1
        return fun(np.clip(u, 0.0, 1.0))

    def explore(base, fbase, delta):
        x, fx = base.copy(), fbase
        for i in range(n):
            for sign in (1.0, -1.0):
                trial = x.copy()
                trial[i] = min(max(trial[i] + sign * delta[i], 0.0), 1.0)
                if trial[i] == x[i]:
                    continue
                ft = f(trial)
                if ft < fx:
                    x, fx = trial, ft
                    break
        return x, fx

    base = np.clip(np.asarray(u0, dtype=float), 0.0, 1.0)
    fbase = f(base)
    delta = np.full(n, float(step))
    stages = 0
    while True:
        if evals[0] >= max_evaluations:
            return base, fbase, stages, "max_evaluations"
        x, fx = explore(base, fbase, delta)
        stages += 1
        if fx < fbase:  # pattern moves while they improve (iv-v)
            while evals[0] < max_evaluations:
                improvement = fbase - fx
                prev, base, fbase = base, x, fx
                head = np.clip(base + accel * (base - prev), 0.0, 1.0)  # eq. 6.27
                fhead = f(head)
                x, fx = explore(head, fhead, delta)
                if not fx < fbase:
                    x, fx = base, fbase
                    break
                if improvement < ftol * (1 + abs(fbase)) and fbase - fx < ftol * (1 + abs(fbase)):
                    break
            continue
        if np.all(delta <= min_step):  # vii: nothing improves at the finest step
            return base, fbase, stages, "converged"
        delta = delta * 0.5  # iii: reduce the step


class HookeJeeves(Optimizer):
    """The thesis' optimiser (see the module notes). *random_points*: the random search after the pattern
    search (seeded; 0 to skip); *penalty*: ``"rising"`` (eq. 6.23) or ``"fixed"`` (eq. 6.25)."""

    name = "hooke-jeeves"

    def __init__(
        self,
        *,
        step: float = 0.1,
        min_step: float = 1e-4,
        accel: float = 1.0,
        ftol: float = 1e-10,
        max_evaluations: int = 4000,
        random_points: int = 40,
        penalty: str = "rising",
        r_sequence: tuple = (1.0, 1e2, 1e4, 1e6, 1e8),
    ):
        if penalty not in PENALTIES:
            raise OptimizerError(f"penalty must be one of {', '.join(PENALTIES)}, got {penalty!r}")
        if not (0 < min_step < step <= 0.5):
            raise OptimizerError(f"need 0 < min_step < step <= 0.5 (scaled units), got {min_step}, {step}")
        if not (isinstance(max_evaluations, int) and 10 <= max_evaluations <= 1_000_000):
            raise OptimizerError(f"max_evaluations must be an integer from 10 to 1e6, got {max_evaluations!r}")
        self.step, self.min_step, self.accel, self.ftol = step, min_step, accel, ftol
        self.max_evaluations, self.random_points, self.penalty = max_evaluations, random_points, penalty
        self.r_sequence = tuple(r_sequence)

    def minimize(self, evaluate, u0, seed=0):
        counted = _Counted(evaluate, self.max_evaluations)
        rs = (1e20,) if self.penalty == "fixed" else self.r_sequence
        u, status, stages = np.asarray(u0, dtype=float), "converged", 0
        for r in rs:
            fun = _penalised(counted, r, squared=self.penalty == "rising")
            u, _, k, status = hooke_jeeves(
                fun,
                u,
                step=self.step,
                min_step=self.min_step,
                accel=self.accel,
                ftol=self.ftol,
                max_evaluations=max(self.max_evaluations - counted.n, 1),
            )
            stages += k
            if np.all(counted(u)[1] >= -FEASIBILITY_TOL) or status != "converged":
                break
        rng = np.random.default_rng(seed)
        fun = _penalised(counted, rs[-1], squared=self.penalty == "rising")
        best, fbest = u, fun(u)
        radius = 4 * self.min_step
        for _ in range(self.random_points):  # SEEK1's random search around the optimum
            if counted.n >= self.max_evaluations:  # within the evaluation budget, as the search was
                break
            trial = np.clip(best + rng.uniform(-radius, radius, best.size), 0.0, 1.0)
            ft = fun(trial)
            if ft < fbest:
                best, fbest = trial, ft
        return _finish(counted, best, stages, status)


def _finish(counted: _Counted, u, iterations, status, message="") -> RawResult:
    f, g = counted(u)
    if status == "converged" and not np.all(g >= -FEASIBILITY_TOL):
        status, message = (
            "infeasible",
            message
            or (
                f"no feasible point found: the most violated constraint has "
                f"g = {float(np.min(g)):.3g} (g >= 0 is feasible)"
            ),
        )
    history = list(counted.history)
    if history and history[-1][0] < counted.n:
        history.append((counted.n, history[-1][1]))  # the search went on without improving
    return RawResult(
        np.asarray(u, dtype=float),
        float(f),
        int(iterations),
        counted.n,
        status,
        message or {"converged": "converged", "max_evaluations": "stopped at the evaluation limit"}.get(status, status),
        history,
    )


class ScipyMinimize(Optimizer):
    """``scipy.optimize.minimize``: derivative-free methods on the penalised objective (rising r_k), SLSQP
    and COBYQA with the constraints as constraints."""

    def __init__(
        self,
        method: str,
        *,
        max_evaluations: int = 4000,
        tol: float = 1e-8,
        r_sequence: tuple = (1.0, 1e2, 1e4, 1e6, 1e8),
    ):
        self.method, self.name = method, method.lower().replace("_", "-")
        self.max_evaluations, self.tol, self.r_sequence = max_evaluations, tol, tuple(r_sequence)

    def minimize(self, evaluate, u0, seed=0):
        counted = _Counted(evaluate, self.max_evaluations)
        bounds = so.Bounds(np.zeros(u0.size), np.ones(u0.size))
        u, nit, status, message = np.asarray(u0, dtype=float), 0, "converged", ""
        if self.method in ("SLSQP", "COBYQA"):
            cons = so.NonlinearConstraint(lambda v: counted(np.clip(v, 0, 1))[1], 0.0, np.inf)
            sol = so.minimize(
                lambda v: counted(np.clip(v, 0, 1))[0],
                u,
                method=self.method,
                bounds=bounds,
                constraints=[cons],
                tol=self.tol,
                options={"maxiter": self.max_evaluations},
            )
            u, nit = np.clip(sol.x, 0, 1), int(getattr(sol, "nit", 0))
            status = "converged" if sol.success else "max_evaluations"
            message = str(sol.message)
        else:
            for r in self.r_sequence:
                sol = so.minimize(
                    _penalised(counted, r),
                    u,
                    method=self.method,
                    bounds=bounds,
                    tol=self.tol,
                    options={"maxfev": max(self.max_evaluations - counted.n, 1)},
                )
                u, nit = np.clip(sol.x, 0, 1), nit + int(getattr(sol, "nit", 0))
                status = "converged" if sol.success else "max_evaluations"
                message = str(sol.message)
                if np.all(counted(u)[1] >= -FEASIBILITY_TOL) or counted.n >= self.max_evaluations:
                    break
        return _finish(counted, u, nit, status, message if status != "converged" else "")


class DifferentialEvolution(Optimizer):
    """``scipy.optimize.differential_evolution`` (seeded), constraints as ``NonlinearConstraint``."""

    name = "differential-evolution"

    def __init__(self, *, max_evaluations: int = 4000, tol: float = 1e-6, popsize: int = 10):
        self.max_evaluations, self.tol, self.popsize = max_evaluations, tol, popsize

    def minimize(self, evaluate, u0, seed=0):
        counted = _Counted(evaluate, self.max_evaluations)
        n = u0.size
        cons = so.NonlinearConstraint(lambda v: counted(v)[1], 0.0, np.inf)
        maxiter = max(1, self.max_evaluations // (self.popsize * n) - 1)
        sol = so.differential_evolution(
            lambda v: counted(v)[0],
            [(0.0, 1.0)] * n,
            constraints=[cons],
            seed=seed,
            tol=self.tol,
            popsize=self.popsize,
            maxiter=maxiter,
            x0=u0,
            polish=False,
            updating="deferred",
        )
        status = "converged" if sol.success else "max_evaluations"
        return _finish(counted, np.clip(sol.x, 0, 1), int(sol.nit), status, "" if sol.success else str(sol.message))


#: optimiser name -> factory taking the options; extend with your own :class:`Optimizer`
OPTIMIZERS: dict[str, Callable[..., Optimizer]] = {
    "hooke-jeeves": HookeJeeves,
    "nelder-mead": lambda **o: ScipyMinimize("Nelder-Mead", **o),
    "powell": lambda **o: ScipyMinimize("Powell", **o),
    "slsqp": lambda **o: ScipyMinimize("SLSQP", **o),
    "cobyqa": lambda **o: ScipyMinimize("COBYQA", **o),
    "differential-evolution": DifferentialEvolution,
}


#: a registered optimiser's name: lower-case words joined by hyphens (the CLI's ``--method`` value)
_NAME = re.compile(r"[a-z][a-z0-9]*(-[a-z0-9]+)*")


def register_optimizer(
    name: str, factory: Callable[..., Optimizer], *, replace: bool = False
) -> Callable[..., Optimizer]:
    """Register *factory* (an :class:`Optimizer` subclass, or a callable taking its options and returning
    one) under *name* in :data:`OPTIMIZERS`, and return it (usable as a class decorator's body).

    Parameters
    ----------
    name : str
        Lower-case words joined by hyphens, at most 40 characters (``"random-search"``).
    factory : callable
        Called with the options (``get_optimizer(name, **options)``).
    replace : bool
        Replace an optimiser already registered under *name* (a bundled one included); refused otherwise.

    Returns
    -------
    callable
        *factory*.

    Raises
    ------
    OptimizerError
        An invalid or taken name, or a factory that is not callable.

    Examples
    --------
    >>> register_optimizer("hooke-jeeves", HookeJeeves)
    Traceback (most recent call last):
    ...
    symride.design.optimizers.OptimizerError: an optimizer named 'hooke-jeeves' is registered already (pass replace=True to replace it)
    """
    if not (isinstance(name, str) and len(name) <= 40 and _NAME.fullmatch(name)):
        raise OptimizerError(
            f"an optimizer name must be lower-case words joined by hyphens (at most 40 characters), got {name!r:.60}"
        )
    if not callable(factory):
        raise OptimizerError(
            f"optimizer {name!r}: the factory must be an Optimizer subclass or a callable "
            f"returning one, got {type(factory).__name__}"
        )
    if name in OPTIMIZERS and not replace:
        raise OptimizerError(f"an optimizer named {name!r} is registered already (pass replace=True to replace it)")
    OPTIMIZERS[name] = factory
    return factory


def get_optimizer(method: str | Optimizer = "hooke-jeeves", **options) -> Optimizer:
    """An optimiser by name (:data:`OPTIMIZERS`) with its options, or the one given."""
    if isinstance(method, Optimizer):
        if options:
            raise TypeError(f"optimizer options {sorted(options)} given with an Optimizer instance")
        return method
    factory = OPTIMIZERS.get(method) if isinstance(method, str) else None
    if factory is None:
        raise OptimizerError(f"unknown optimizer {method!r:.60} (valid: {', '.join(OPTIMIZERS)})")
    optimizer = factory(**options)
    if not isinstance(optimizer, Optimizer):
        raise OptimizerError(f"optimizer {method!r}: its factory returned {type(optimizer).__name__}, not an Optimizer")
    return optimizer


def timed(fn, *args, **kwargs):
    """``(result, seconds)`` of a call."""
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0
