"""The one bridge from SymPy to numbers.

:class:`CompiledModel` lambdifies, once per symbolic model and with common
subexpression elimination, everything the numeric layer needs: the derived
parameters, the matrices M, C, K, Cf, Kf, the link geometry G, G0 and every
force-law coefficient.

Argument order (documented, stable): the model's primary parameters in
declaration order, :attr:`CompiledModel.argument_names`.  Derived parameters
are computed from them first and appended, so the matrix function takes
``primary + derived`` values.

:func:`compile_model` keeps each symbolic model's :class:`CompiledModel` in
this module's cache (:data:`COMPILED`, a :class:`~symride._derived.DerivedCache`:
nothing is written into the symbolic model), so a model is derived and
compiled once per process however often it is evaluated, and a pickled model
carries no compiled functions (lambdified code does not pickle): a worker
process compiles its copy once.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ._derived import DerivedCache
from .symbolic.system import SymbolicModel

__all__ = ["CompiledModel", "compile_model", "LawCoefficients", "COMPILED"]

MATRIX_NAMES = ("M", "C", "K", "Cf", "Kf", "G", "G0")


#: lambdify's namespace: the numpy module itself (its printer is chosen by the module's name).  The string
#: "numpy" makes lambdify run ``from numpy import *``, which loads numpy's lazily imported submodules
#: (testing, polynomial, random...): 0.09 s of every command that builds a numeric model.
_NUMPY = [np]


@dataclass(frozen=True)
class LawCoefficients:
    """Numeric coefficients of one force law of one link."""

    link: str
    link_index: int
    kind: str
    law_index: int
    values: Mapping[str, float]


class CompiledModel:
    """Numeric functions of one symbolic model.

    Parameters
    ----------
    symbolic : SymbolicModel

    Examples
    --------
    >>> from symride import load
    >>> compiled = compile_model(load("seat_onoff").symbolic)
    >>> compiled.argument_names
    ('M1', 'Kz', 'Cz', 'off_fraction')
    >>> compiled.evaluate([89.5, 7167.0, 3000.0, 0.05])["K"]
    array([[7167.]])
    """

    def __init__(self, symbolic: SymbolicModel):
        # names only, not the model: the cache's weak key must not be kept alive by its value
        self._link_names: tuple[str, ...] = tuple(link.name for link in symbolic.links)
        primary = symbolic.primary_parameters
        derived = symbolic.derived_parameters
        self.argument_names: tuple[str, ...] = tuple(p.name for p in primary)
        self.derived_names: tuple[str, ...] = tuple(p.name for p in derived)
        prim_syms = [p.symbol for p in primary]
        # express every derived parameter in primaries (they are sorted so that
        # each depends only on earlier ones)
        flat: dict[sp.Symbol, sp.Expr] = {}
        for p in derived:
            flat[p.symbol] = p.expr.xreplace(flat)
        self._derived_fn = sp.lambdify(
            [prim_syms], [flat[p.symbol] for p in derived] or [sp.Integer(0)], modules=_NUMPY, cse=True, dummify=True
        )
        all_syms = prim_syms + [p.symbol for p in derived]
        matrices = [sp.Matrix(getattr(symbolic, name)) for name in MATRIX_NAMES]
        #: every name output_rows accepts, in the row order of "Y" and "Y0"
        self.output_names: tuple[str, ...] = tuple(symbolic.output_names)
        rows = [symbolic.output_rows(name) for name in self.output_names]
        n, m = symbolic.dof, len(symbolic.inputs)
        matrices.append(sp.Matrix([list(a) for a, _ in rows]).reshape(len(rows), n))
        matrices.append(sp.Matrix([list(b) for _, b in rows]).reshape(len(rows), m) if m else sp.zeros(len(rows), 0))
        self._law_slots: list[tuple[int, int, str, str]] = []
        #: every law (link index, law index, kind), one with no coefficients as well
        self._law_keys: list[tuple[int, int, str]] = []
        law_exprs = []
        for li, link in enumerate(symbolic.links):
            for ki, law in enumerate(link.laws):
                self._law_keys.append((li, ki, law.kind))
                for cname, expr in law.params.items():
                    self._law_slots.append((li, ki, law.kind, cname))
                    law_exprs.append(expr)
        self._shapes = [m.shape for m in matrices]
        # Sparse: only the symbolic entries are lambdified (one flat list, one cse pass); numbers go
        # into constant templates and zeros cost nothing, so an 80-DOF chain compiles its 6400-entry
        # matrices as the ~500 entries that are not zero.
        self._templates: list[np.ndarray] = []
        self._slots: list[tuple[int, int]] = []  # (matrix, flat index) of each lambdified entry
        exprs = []
        for mi, mat in enumerate(matrices):
            template = np.zeros(mat.shape[0] * mat.shape[1])
            for (i, j), entry in sorted(mat.todok().items()):
                flat_index = i * mat.shape[1] + j
                if entry == 0:
                    continue
                if entry.is_number:
                    template[flat_index] = float(entry)
                else:
                    self._slots.append((mi, flat_index))
                    exprs.append(entry)
            self._templates.append(template)
        self._n_entries = len(exprs)
        # per matrix: where its lambdified entries go, and where they are in the flat result
        self._scatter = []
        for mi in range(len(matrices)):
            positions = [k for k, (m, _) in enumerate(self._slots) if m == mi]
            self._scatter.append(
                (np.array([self._slots[k][1] for k in positions], dtype=np.intp), np.array(positions, dtype=np.intp))
            )
        self._matrix_fn = sp.lambdify(
            [all_syms], exprs + law_exprs + [sp.Integer(0)], modules=_NUMPY, cse=True, dummify=True
        )

    def derived_values(self, primary: np.ndarray) -> np.ndarray:
        """Values of the derived parameters from the primary ones (argument order)."""
        if not self.derived_names:
            return np.zeros(0)
        return np.asarray(self._derived_fn(np.asarray(primary, dtype=float)), dtype=float).ravel()

    def evaluate(self, primary) -> dict[str, np.ndarray]:
        """All numeric arrays for primary values in :attr:`argument_names` order.

        Returns a dict with ``M, C, K, Cf, Kf, G, G0`` (float arrays),
        ``Y, Y0`` (output rows ``y = Y q + Y0 q0``, rows in :attr:`output_names` order),
        ``derived`` (values of the derived parameters) and ``laws`` (one
        :class:`LawCoefficients` per force law).
        """
        primary = np.asarray(primary, dtype=float)
        if primary.shape != (len(self.argument_names),):
            raise ValueError(
                f"expected {len(self.argument_names)} primary values "
                f"({', '.join(self.argument_names)}), got shape {primary.shape}"
            )
        derived = self.derived_values(primary)
        values = np.asarray(self._matrix_fn(np.concatenate([primary, derived])), dtype=float).ravel()
        arrays = [t.copy() for t in self._templates]
        for array, (where, positions) in zip(arrays, self._scatter):
            array[where] = values[positions]
        result = {}
        for name, shape, array in zip(MATRIX_NAMES + ("Y", "Y0"), self._shapes, arrays):
            result[name] = array.reshape(shape)
        coeffs = values[self._n_entries : -1]
        grouped: dict[tuple[int, int], dict] = {(li, ki): {} for li, ki, _ in self._law_keys}
        kinds = {(li, ki): kind for li, ki, kind in self._law_keys}
        for (li, ki, kind, cname), value in zip(self._law_slots, coeffs):
            grouped[(li, ki)][cname] = float(value)
        result["laws"] = [
            LawCoefficients(self._link_names[li], li, kinds[(li, ki)], ki, vals) for (li, ki), vals in grouped.items()
        ]
        result["derived"] = derived
        return result


#: the compiled model of each symbolic model alive (at most 256 at once), built on first use
COMPILED = DerivedCache("compiled symbolic models", maxsize=256, max_keys=1)


def compile_model(symbolic: SymbolicModel) -> CompiledModel:
    """The :class:`CompiledModel` of *symbolic*, built on first use and kept in :data:`COMPILED`.

    Parameters
    ----------
    symbolic : SymbolicModel
        The symbolic model to compile (``Model.symbolic``); its compiled model is kept while it lives
        (at most 256 at once), so a second call returns the same object.

    Examples
    --------
    >>> from symride import load
    >>> symbolic = load("seat_onoff").symbolic
    >>> compile_model(symbolic) is compile_model(symbolic)
    True
    """
    return COMPILED.get(symbolic, lambda: CompiledModel(symbolic))
