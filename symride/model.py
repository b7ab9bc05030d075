"""The public model object: a derivation, its parameter sets, numeric evaluation.

:class:`Model` wraps a validated :class:`~symride.modelfile.spec.ModelSpec`.
Its symbolic matrices are derived once (cached on the symbolic model) and
its numeric functions compiled once (kept by :func:`symride.codegen.compile_model`);
:meth:`Model.numeric` then evaluates a parameter set with overrides in
microseconds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace

import sympy as sp

from ._io import clip, excerpt
from ._names import did_you_mean
from .errors import ParameterError, UnknownParameterError
from .modelfile.spec import ModelSpec, ParameterSet
from .numeric import NumericModel
from .symbolic import printing
from .symbolic.quantities import plain_number
from .symbolic.system import SymbolicModel

__all__ = ["Model"]

#: the parameter set :meth:`Model.numeric` uses when none is named
DEFAULT_SET = "nominal"


class Model:
    """A suspension model ready for analysis.

    Parameters
    ----------
    spec : ModelSpec
        What :func:`symride.load` or :meth:`ModelBuilder.build` produce.

    Examples
    --------
    >>> import symride
    >>> model = symride.load("cab5")
    >>> model.coordinates
    (z2, theta2, phi2, y2, x2)
    >>> num = model.numeric("optimal", K1=9000.0)
    >>> float(num.K[0, 0])
    33000.0
    """

    def __init__(self, spec: ModelSpec, overrides: Mapping[str, float] | None = None):
        self.spec = spec
        self.symbolic: SymbolicModel = spec.symbolic
        #: parameter values this model overrides in every set (see :meth:`variant`)
        self.overrides: dict[str, float] = dict(overrides or {})

    # --------------------------------------------------------------- naming
    @property
    def name(self) -> str:
        """Model name."""
        return self.symbolic.name

    @property
    def title(self) -> str:
        """One-line title."""
        return self.symbolic.title

    @property
    def description(self) -> str:
        """Paragraph describing the model."""
        return self.symbolic.description.strip()

    @property
    def dof(self) -> int:
        """Number of degrees of freedom."""
        return self.symbolic.dof

    @property
    def coordinates(self) -> tuple[sp.Symbol, ...]:
        """Coordinate symbols in contract order."""
        return self.symbolic.q

    @property
    def inputs(self) -> tuple[sp.Symbol, ...]:
        """Input symbols in contract order."""
        return self.symbolic.q0

    @property
    def parameters(self) -> tuple[sp.Symbol, ...]:
        """Primary parameter symbols (the names :meth:`numeric` accepts)."""
        return tuple(p.symbol for p in self.symbolic.primary_parameters)

    @property
    def derived_parameters(self) -> dict[sp.Symbol, sp.Expr]:
        """Derived parameter symbols and their expressions."""
        return {p.symbol: p.expr for p in self.symbolic.derived_parameters}

    @property
    def parameter_sets(self) -> Mapping[str, ParameterSet]:
        """Parameter sets by name."""
        return self.spec.sets

    @property
    def notes(self) -> Mapping[str, list]:
        """Notes of the model file: differences from the thesis, comparisons."""
        return self.spec.notes

    @property
    def source(self) -> str:
        """File the model came from, or ``"<python>"``."""
        return self.spec.source

    # -------------------------------------------------------------- symbolic
    @property
    def M(self) -> sp.ImmutableMatrix:
        """Symbolic mass matrix."""
        return self.symbolic.M

    @property
    def C(self) -> sp.ImmutableMatrix:
        """Symbolic damping matrix."""
        return self.symbolic.C

    @property
    def K(self) -> sp.ImmutableMatrix:
        """Symbolic stiffness matrix."""
        return self.symbolic.K

    @property
    def Cf(self) -> sp.ImmutableMatrix:
        """Symbolic forced damping matrix."""
        return self.symbolic.Cf

    @property
    def Kf(self) -> sp.ImmutableMatrix:
        """Symbolic forced stiffness matrix."""
        return self.symbolic.Kf

    def latex(self) -> str:
        """Equations of motion as a LaTeX fragment (matrix form and one per coordinate)."""
        return printing.latex_document(self.symbolic)

    def mathml(self) -> list[str]:
        """Equations of motion as MathML blocks, one per coordinate."""
        return printing.mathml_equations(self.symbolic)

    # --------------------------------------------------------------- numeric
    def values(self, set: str | None = None, /, **overrides: float) -> dict[str, float]:
        """Primary parameter values of a set with *overrides* applied.

        Parameters
        ----------
        set : str, optional
            The parameter set (default ``"nominal"``); positional only, so any parameter name can be
            overridden.
        **overrides : float
            Values of primary parameters (SI) replacing the set's, ``name=value``.

        Returns
        -------
        dict of str to float
            The set's values, *overrides* applied.

        Raises
        ------
        ParameterError
            Unknown set name (the valid ones are listed).
        UnknownParameterError
            An override names no primary parameter (a ``TypeError`` and a
            ``ValueError``; the valid names are listed).
        ParameterError
            An override is not a plain number (a bool, text, a list).
        """
        set = DEFAULT_SET if set is None else set
        if set not in self.spec.sets:
            raise ParameterError(
                f"model {self.name!r} has no parameter set {excerpt(str(set))}"
                f"{did_you_mean(set, self.spec.sets)} (valid: {', '.join(self.spec.sets)})"
            )
        primary = [p.name for p in self.symbolic.primary_parameters]
        derived = [p.name for p in self.symbolic.derived_parameters]
        unknown = [k for k in overrides if k not in primary]
        if unknown:
            hint = (
                f"; {', '.join(u for u in unknown if u in derived)} derived, set what it is derived from"
                if any(u in derived for u in unknown)
                else ""
            )
            raise UnknownParameterError(
                f"model {self.name!r}: unknown parameter(s) {', '.join(clip(u) for u in unknown)}{hint}"
                f"{did_you_mean(unknown[0], primary)} (valid: {', '.join(primary)})"
            )
        bad = [f"{k}={clip(repr(v), 40)} ({type(v).__name__})" for k, v in overrides.items() if not plain_number(v)]
        if bad:
            raise ParameterError(
                f"model {self.name!r}: override(s) {', '.join(bad)} must be finite numbers, not booleans or text"
            )
        values = dict(self.spec.sets[set].values)
        values.update(overrides)
        return values

    def numeric(self, set: str | None = None, /, **overrides: float) -> NumericModel:
        """Evaluate the model for parameter set *set* (default ``"nominal"``) with *overrides*.

        *set* is positional-only, so any parameter name can be overridden.

        Parameters
        ----------
        set : str, optional
            The parameter set (default ``"nominal"``).
        **overrides : float
            Values of primary parameters (SI) replacing the set's, ``name=value``; the numeric model's
            ``set_name`` then says ``"<set> + overrides"``.

        Raises
        ------
        ParameterError, UnknownParameterError, NumericModelError
            Unknown set or parameter, NaN or out-of-rule values, singular M.
        """
        set_name = DEFAULT_SET if set is None else set
        return NumericModel(
            self.symbolic, self.values(set_name, **overrides), set_name if not overrides else f"{set_name} + overrides"
        )

    def variant(self, **overrides: float) -> Model:
        """The same model with *overrides* applied to every parameter set.

        The derivation is shared (nothing is derived again); the variant's
        :attr:`overrides` accumulate over repeated calls, and its sets say
        what was changed.  Every analysis that takes a model (ride, design,
        reports) then sees the variant's values.

        Parameters
        ----------
        **overrides : float
            Values of primary parameters (SI, finite) set in every parameter set, ``name=value``.

        Raises
        ------
        UnknownParameterError, ParameterError
            An override names no primary parameter or is not a finite number.

        Examples
        --------
        >>> import symride
        >>> stiff = symride.load("seat_bounce").variant(Kz=9000.0)
        >>> stiff.overrides, stiff.values("optimal")["Kz"]
        ({'Kz': 9000.0}, 9000.0)
        """
        first = next(iter(self.spec.sets))
        self.values(first, **overrides)  # names checked against the primary parameters
        bad = [f"{k}={v!r}" for k, v in overrides.items() if not math.isfinite(v)]
        if bad:
            raise ParameterError(
                f"model {self.name!r}: override(s) {', '.join(clip(b) for b in bad)} must be finite numbers"
            )
        changes = ", ".join(f"{k} = {v:g}" for k, v in overrides.items())
        sets = {
            name: replace(
                s,
                values={**s.values, **{k: float(v) for k, v in overrides.items()}},
                assumed={k: why for k, why in s.assumed.items() if k not in overrides},
                sources={k: c for k, c in s.sources.items() if k not in overrides},
                description=f"{s.description} With {changes}." if changes else s.description,
            )
            for name, s in self.spec.sets.items()
        }
        return Model(replace(self.spec, sets=sets), {**self.overrides, **{k: float(v) for k, v in overrides.items()}})

    def __repr__(self):
        extra = f", overrides {self.overrides}" if self.overrides else ""
        return f"<Model {self.name!r}: {self.dof} DOF, sets {', '.join(self.spec.sets)}{extra}>"
