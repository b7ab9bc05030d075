"""The numeric half of a force law: :class:`LawPhysics`, its numerical fallbacks and the built-in laws' physics.

A force law is one entry of the law table (:mod:`symride.laws`): its symbolic
class (:class:`symride.symbolic.laws.ForceLaw`, SymPy only) and a
:class:`LawPhysics` class, registered together under one kind.  A
:class:`LawPhysics` object is one law of one link with its coefficients'
numbers; every numeric layer asks it, and nothing else, what the law does:

* :meth:`~LawPhysics.harmonic`: its describing-function (first-harmonic)
  equivalent damping and stiffness for ``d = U sin(w t)``; by default the
  first harmonic of :meth:`~LawPhysics.force` by the periodic trapezoidal
  rule on :data:`HARMONIC_NODES` points (spectrally accurate for a smooth
  law, Trefethen & Weideman 2014, SIAM Rev. 56);
* :meth:`~LawPhysics.gaussian`: its statistical-linearization equivalent
  damping and stiffness for a Gaussian deflection and rate (independent in a
  stationary response): ``c = E[f v] / sigma_v^2``, ``k = E[f d] / sigma_d^2``
  (the expected slopes, Price's theorem); by default by a tensor
  Gauss-Hermite rule of :data:`GAUSSIAN_NODES` points a direction;
* its compiled force for the integrators: a hand-written kernel by code
  (:attr:`~LawPhysics.kernel_code`, the thesis' four nonsmooth laws, whose
  kernels are shipped compiled), or :meth:`~LawPhysics.compiled_force`, a
  numba function ``f(d, v, p)`` of the coefficients *p*
  (:meth:`~LawPhysics.kernel_params`), generated from the symbolic force
  (SymPy's ``lambdify`` on the math module, then ``numba.njit``, as PyDy
  generates its right-hand side) for a smooth law;
* what a layer needs besides: the force up to which it locks its link
  (:attr:`~LawPhysics.lock_force`, friction), the stiffness scale of its
  equivalent stiffness, the largest stiffness the fixed-step check must
  assume, where it engages (stops), whether a control law switches it, and
  its terms of the single-link compiled describing function
  (:meth:`~LawPhysics.single_link_terms`).

The analytic describing functions of the thesis' laws are in
:mod:`symride.nonlinear.describing`; the classes here say which applies.
"""

from __future__ import annotations

import abc
import functools
import math
from collections.abc import Mapping

import lazy_loader
import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.printing.pycode import pycode

from .._io import clip
from ..errors import ForceLawError
from ..nonlinear.describing import coulomb_c_eq, orifice_c_eq, stop_k_eq
from ..symbolic.laws import ForceLaw

# numba and scipy.special only when a law is integrated or linearized: a command that only loads a model does
# not pay their import
numba = lazy_loader.load("numba", suppress_warning=True)
special = lazy_loader.load("scipy.special", suppress_warning=True)

__all__ = [
    "LawPhysics",
    "GeneratedPhysics",
    "HARMONIC_NODES",
    "GAUSSIAN_NODES",
    "first_harmonic",
    "gaussian_expectation",
    "generated_force",
    "KIND_COULOMB",
    "KIND_ORIFICE",
    "KIND_STOP",
    "KIND_SEMI",
    "KIND_COMPILED",
]

#: the hand-written kernels' codes (symride.nonlinear.kernels switches on them), and the code of a law whose
#: compiled force the kernels call (:meth:`LawPhysics.compiled_force`)
KIND_COULOMB, KIND_ORIFICE, KIND_STOP, KIND_SEMI, KIND_COMPILED = 1, 2, 3, 4, 5

#: points of the periodic trapezoidal rule of the numerical first harmonic (exact for a force polynomial
#: in d and v of degree below it)
HARMONIC_NODES = 256
#: Gauss-Hermite points a direction of the numerical Gaussian expectation (exact for polynomials of degree
#: below twice it)
GAUSSIAN_NODES = 40


def first_harmonic(force, w, U) -> tuple[np.ndarray, np.ndarray]:
    """``(c, k)``: the first harmonic of ``force(d, v)`` for ``d = U sin(theta)``, ``v = U w cos(theta)``.

    ``k = (1/(pi U)) int f sin`` and ``c = (1/(pi U w)) int f cos`` over one period, by the
    periodic trapezoidal rule on :data:`HARMONIC_NODES` points; *w* and *U* broadcast.  At ``U = 0`` the
    limit (the slopes at rest) is taken at an amplitude of 1e-150.

    Examples
    --------
    >>> c, k = first_harmonic(lambda d, v: 3.0 * d + 2.0 * d**3, 1.0, 0.5)
    >>> round(float(k), 12), round(float(c), 12)    # 3 + (3/4) 2 0.5^2
    (3.375, 0.0)
    """
    w, U = np.broadcast_arrays(np.asarray(w, dtype=float), np.asarray(U, dtype=float))
    Ue = np.where(U > 0, U, 1e-150)[..., None]
    theta = 2 * math.pi * np.arange(HARMONIC_NODES) / HARMONIC_NODES
    s, co = np.sin(theta), np.cos(theta)
    f = np.asarray(force(Ue * s, Ue * w[..., None] * co), dtype=float)
    f = np.broadcast_to(f, Ue.shape[:-1] + (HARMONIC_NODES,))
    k = 2.0 / HARMONIC_NODES * (f @ s) / Ue[..., 0]
    c = 2.0 / HARMONIC_NODES * (f @ co) / (Ue[..., 0] * np.where(w > 0, w, 1e-300))
    return c, k


@functools.cache
def _hermite_rule():
    x, wt = np.polynomial.hermite_e.hermegauss(GAUSSIAN_NODES)
    return x, wt / math.sqrt(2 * math.pi)


def gaussian_expectation(force, sigma_d: float, sigma_v: float) -> tuple[float, float]:
    """``(c, k) = (E[f v] / sigma_v^2, E[f d] / sigma_d^2)`` for independent zero-mean Gaussian *d*, *v*.

    A tensor Gauss-Hermite rule of :data:`GAUSSIAN_NODES` points a direction (probabilists' weight).

    Examples
    --------
    >>> c, k = gaussian_expectation(lambda d, v: 3.0 * d + 2.0 * d**3, 0.5, 1.0)
    >>> round(k, 12), round(c, 12)                   # 3 + 3 * 2 * 0.5^2
    (4.5, 0.0)
    """
    x, wt = _hermite_rule()
    sd, sv = max(float(sigma_d), 1e-150), max(float(sigma_v), 1e-150)
    f = np.asarray(force(sd * x[:, None], sv * x[None, :]), dtype=float)
    f = np.broadcast_to(f, (x.size, x.size))
    k = float(wt @ (f * x[:, None]) @ wt) / sd
    c = float(wt @ (f * x[None, :]) @ wt) / sv
    return c, k


class LawPhysics(abc.ABC):
    """What one force law of one link does numerically (the numeric half of a law; module notes).

    Parameters
    ----------
    law : ForceLaw
        The symbolic law (its options, such as a form or a table, are read from it).
    values : mapping of str to float
        The numbers of its coefficients (every name of ``law.coefficients``).
    where : str
        What to call it in messages (``"link 'suspension' coulomb"``).

    The contract a subclass keeps (as scipy's ``OdeSolver`` states its own):

    * :meth:`force` (abstract): the force for deflections *d* and rates *v*,
      numpy arrays that broadcast, the same function as the symbolic force;
    * :meth:`check`: the problems of its values (each a sentence), empty when
      usable; the constructor raises them all in one :class:`~symride.errors.ForceLawError`;
    * :meth:`harmonic` and :meth:`gaussian` return ``(c, k)``, the equivalent
      viscous damping and stiffness (arrays broadcast from the arguments), both
      finite and ``>= 0`` for a dissipative law; the defaults are the numerical
      first harmonic and Gaussian expectation of :meth:`force`; override with
      the closed forms where they exist;
    * for the integrators, either :attr:`kernel_code` (a hand-written kernel of
      :mod:`symride.nonlinear.kernels`) with two numbers :meth:`kernel_params`,
      or (``kernel_code`` :data:`KIND_COMPILED`, the default) :meth:`compiled_force`,
      a numba function ``f(d, v, p)`` of the floats ``p = kernel_params()``;
      its default is generated from the symbolic force.
    """

    #: the kernel that integrates the law: a hand-written kernel's code, or KIND_COMPILED (compiled_force)
    kernel_code: int = KIND_COMPILED
    #: a control law switches it (a semi-active damper): the simulator records when it is on
    switched: bool = False

    def __init__(self, law: ForceLaw, values: Mapping[str, float], where: str = ""):
        self.law = law
        self.values = {k: float(v) for k, v in values.items()}
        self.where = where or law.kind
        missing = sorted(set(law.coefficients) - set(self.values))
        problems = (
            [f"{self.where}: missing coefficients {missing}"]
            if missing
            else [f"{self.where}: {p}" for p in self.check()]
        )
        if problems:
            raise ForceLawError(problems)

    def __repr__(self):
        return f"{type(self).__name__}({self.where}, {self.values})"

    def check(self) -> list[str]:
        """The problems of the law's values (empty when it is usable)."""
        return []

    @abc.abstractmethod
    def force(self, d, v):
        """The force for deflections *d* and rates *v* (numpy arrays that broadcast)."""

    def harmonic(self, w, U) -> tuple[np.ndarray, np.ndarray]:
        """Describing-function ``(c, k)`` for ``d = U sin(w t)`` (*w* rad/s and *U* broadcast)."""
        return first_harmonic(self.force, w, U)

    def gaussian(self, sigma_d: float, sigma_v: float) -> tuple[float, float]:
        """Statistical-linearization ``(c, k)`` for Gaussian deflection and rate of rms *sigma_d*, *sigma_v*."""
        return gaussian_expectation(self.force, sigma_d, sigma_v)

    @property
    def lock_force(self) -> float:
        """The force up to which the law holds its link rigid (Coulomb friction's); 0 for a law that yields."""
        return 0.0

    @property
    def stiffness_scale(self) -> float:
        """The scale of its equivalent stiffness (for the convergence tests); 0 for a damping law."""
        return 0.0

    @property
    def stiffness_bound(self) -> float:
        """The largest stiffness the fixed-step integrator's step check assumes for it."""
        return 0.0

    @property
    def engages_at(self) -> float | None:
        """The deflection magnitude beyond which it acts (a limit stop's half travel), or None."""
        return None

    def single_link_terms(self) -> dict | None:
        """Its terms ``F, Cv, Ks, delta`` in the single-link compiled describing function
        (:mod:`symride.nonlinear.single_link`), or None: the general path linearizes it."""
        return None

    def kernel_params(self) -> np.ndarray:
        """The floats its kernel receives: the coefficients in ``law.coefficients`` order by default."""
        return np.array([self.values[k] for k in self.law.coefficients], dtype=float)

    def compiled_force(self):
        """A numba function ``f(d, v, p) -> float`` of the floats *p* = :meth:`kernel_params`: by default
        generated from the symbolic force (:func:`generated_force`)."""
        return generated_force(type(self.law), tuple(sorted(self.law.options_values.items())))

    def compiled_force_key(self) -> str | None:
        """What names the code of :meth:`compiled_force` across processes (its source), so that the
        integrators compiled around it are cached on disk; None: they compile in each process (the default
        for a class that overrides :meth:`compiled_force` without it)."""
        if type(self).compiled_force is not LawPhysics.compiled_force:
            return None
        return generated_source(type(self.law), tuple(sorted(self.law.options_values.items())))


def _template(law_cls: type[ForceLaw], options: tuple) -> tuple[sp.Expr, sp.Symbol, sp.Symbol, sp.IndexedBase]:
    """The symbolic force of *law_cls* with its coefficients as ``p[i]`` (``coefficients`` order)."""
    d, v = sp.Symbol("d", real=True), sp.Symbol("v", real=True)
    p = sp.IndexedBase("p")
    names = list(law_cls.coefficients)
    placeholders = {n: sp.Symbol(f"_coef_{n}", real=True) for n in names}
    law = law_cls(**dict(options), **placeholders)
    expr = law.force(d, v).xreplace({placeholders[n]: p[i] for i, n in enumerate(names)})
    return expr, d, v, p


@functools.cache
def generated_force(law_cls: type[ForceLaw], options: tuple = ()):
    """``numba.njit`` of the symbolic force of *law_cls* as ``f(d, v, p)``, *p* its coefficients in
    ``coefficients`` order (SymPy's ``lambdify`` on the math module), one per class and options in a process.

    The function is compiled where it is first called, in memory: it has no source file for numba's disk
    cache (numba's own rule), and it is never written into the package.

    Examples
    --------
    >>> from symride.symbolic.laws import OrificeDamper
    >>> generated_force(OrificeDamper)(0.0, -2.0, np.array([3.0]))
    -12.0
    """
    expr, d, v, p = _template(law_cls, options)
    if any(isinstance(f, AppliedUndef) for f in expr.atoms(sp.Function)):
        raise ForceLawError(
            f"force law {law_cls.kind!r}: its symbolic force {clip(str(expr), 80)} is an opaque "
            "function: its physics must give compiled_force"
        )
    return numba.njit(nogil=True, error_model="numpy")(sp.lambdify((d, v, p), expr, modules="math"))


@functools.cache
def generated_source(law_cls: type[ForceLaw], options: tuple = ()) -> str:
    """The Python source of the generated force of *law_cls* (:func:`generated_force`): what names it.

    Examples
    --------
    >>> from symride.symbolic.laws import OrificeDamper
    >>> generated_source(OrificeDamper)
    'v*abs(v)*p[0]'
    """
    expr, _, _, _ = _template(law_cls, options)
    return pycode(expr, fully_qualified_modules=True)


@functools.cache
def _numpy_force(law_cls: type[ForceLaw], options: tuple):
    expr, d, v, p = _template(law_cls, options)
    return sp.lambdify((d, v, p), expr, modules=[{"sign": np.sign, "Abs": np.abs}, np])


class GeneratedPhysics(LawPhysics):
    """The physics of a smooth law from its symbolic force alone: the force lambdified (numpy), the
    numerical first harmonic and Gaussian expectation, the generated compiled force.  The physics a law
    registered without its own gets."""

    def force(self, d, v):
        fn = _numpy_force(type(self.law), tuple(sorted(self.law.options_values.items())))
        d, v = np.broadcast_arrays(np.asarray(d, dtype=float), np.asarray(v, dtype=float))
        return np.broadcast_to(fn(d, v, self.kernel_params()), d.shape)


# --------------------------------------------------------------------------- the thesis' laws


class LinearSpringPhysics(LawPhysics):
    """``f = k d`` (a linear law: the linear model carries it; here for completeness of the table)."""

    def force(self, d, v):
        return self.values["k"] * np.asarray(d, dtype=float) + 0.0 * np.asarray(v, dtype=float)

    def harmonic(self, w, U):
        U = np.broadcast_to(np.asarray(U, dtype=float), np.broadcast(np.asarray(w), np.asarray(U)).shape)
        return np.zeros(U.shape), np.full(U.shape, self.values["k"])

    def gaussian(self, sigma_d, sigma_v):
        return 0.0, self.values["k"]


class ViscousDamperPhysics(LawPhysics):
    """``f = c v`` (a linear law, as :class:`LinearSpringPhysics`)."""

    def force(self, d, v):
        return self.values["c"] * np.asarray(v, dtype=float) + 0.0 * np.asarray(d, dtype=float)

    def harmonic(self, w, U):
        U = np.broadcast_to(np.asarray(U, dtype=float), np.broadcast(np.asarray(w), np.asarray(U)).shape)
        return np.full(U.shape, self.values["c"]), np.zeros(U.shape)

    def gaussian(self, sigma_d, sigma_v):
        return self.values["c"], 0.0


class CoulombPhysics(LawPhysics):
    """Coulomb friction ``F sgn(v)``: energy balance ``c = 4 F / (pi w U)`` (thesis eq. 4.13), Gaussian
    ``F sqrt(2/pi) / sigma_v``; the Karnopp stick-slip kernel; it locks its link up to ``F``."""

    kernel_code = KIND_COULOMB

    def force(self, d, v):
        return self.values["F"] * np.sign(v) + 0.0 * np.asarray(d, dtype=float)

    def harmonic(self, w, U):
        U = np.asarray(U, dtype=float)
        if not self.values["F"] > 0:
            return np.zeros(U.shape), np.zeros(U.shape)
        return coulomb_c_eq(self.values["F"], w, U), np.zeros(U.shape)

    def gaussian(self, sigma_d, sigma_v):
        return self.values["F"] * math.sqrt(2 / math.pi) / sigma_v, 0.0

    @property
    def lock_force(self):
        return self.values["F"]

    def single_link_terms(self):
        return {"F": self.values["F"]}

    def kernel_params(self):
        return np.array([self.values["F"], 0.0])


class OrificePhysics(LawPhysics):
    """Orifice damper ``Cv |v| v``: energy balance ``c = 8 Cv w U / (3 pi)`` (eq. 4.14), Gaussian
    ``2 sqrt(2/pi) Cv sigma_v``."""

    kernel_code = KIND_ORIFICE
    coefficient = "Cv"

    def force(self, d, v):
        v = np.asarray(v, dtype=float)
        return self.values[self.coefficient] * np.abs(v) * v + 0.0 * np.asarray(d, dtype=float)

    def harmonic(self, w, U):
        U = np.asarray(U, dtype=float)
        return orifice_c_eq(self.values[self.coefficient], w, U), np.zeros(U.shape)

    def gaussian(self, sigma_d, sigma_v):
        return 2 * math.sqrt(2 / math.pi) * self.values[self.coefficient] * sigma_v, 0.0

    def single_link_terms(self):
        return {"Cv": self.values[self.coefficient]}

    def kernel_params(self):
        return np.array([self.values[self.coefficient], 0.0])


class StopPhysics(LawPhysics):
    """Elastic limit stops ``Ks (d - travel/2 sgn d)`` beyond ``travel/2``: the dead zone's describing
    function, Gaussian ``Ks P(|d| > travel/2)``; a hand-written kernel (the force has kinks)."""

    kernel_code = KIND_STOP

    def check(self):
        t = self.values["travel"]
        return [] if t > 0 else [f"stop travel must be > 0, got {t}"]

    def force(self, d, v):
        d = np.asarray(d, dtype=float) + 0.0 * np.asarray(v, dtype=float)
        half = self.values["travel"] / 2
        return self.values["Ks"] * np.where(np.abs(d) > half, d - half * np.sign(d), 0.0)

    def harmonic(self, w, U):
        U = np.asarray(U, dtype=float)
        if not self.values["Ks"] > 0:
            return np.zeros(U.shape), np.zeros(U.shape)
        return np.zeros(U.shape), stop_k_eq(self.values["Ks"], self.values["travel"], U)

    def gaussian(self, sigma_d, sigma_v):
        z = self.values["travel"] / 2 / sigma_d
        return 0.0, self.values["Ks"] * float(special.erfc(z / math.sqrt(2)))

    @property
    def stiffness_scale(self):
        return self.values["Ks"]

    @property
    def stiffness_bound(self):
        return self.values["Ks"]

    @property
    def engages_at(self):
        return self.values["travel"] / 2

    def single_link_terms(self):
        return {"Ks": self.values["Ks"], "delta": self.values["travel"] / 2}

    def kernel_params(self):
        return np.array([self.values["Ks"], self.values["travel"]])


class SemiActivePhysics(OrificePhysics):
    """The on-off damper, linearized as its always-on orifice (``c_on``); its kernel calls the control law."""

    kernel_code = KIND_SEMI
    coefficient = "c_on"
    switched = True

    def check(self):
        form = self.law.options_values.get("form", "orifice")
        return (
            []
            if form == "orifice"
            else [
                f"the {form!r} form of the semi-active damper has no numeric physics (the kernels, the harmonic and "
                "Gaussian linearizations integrate the orifice form c_on |d'| d'); use form = \"orifice\""
            ]
        )

    def kernel_params(self):
        return np.array([self.values["c_on"], self.values["off_fraction"]])
