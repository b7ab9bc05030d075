"""State-space form of ``M q'' + C q' + K q = Cf q0' + Kf q0``.

The input rates q0' cannot be state-space inputs when the inputs are base
displacements, so the velocity state is shifted (python-control and most
textbooks need a proper system):

    x = [q, v],  v = q' - M^-1 Cf q0
    q' = v + M^-1 Cf q0
    v' = -M^-1 K q - M^-1 C v + M^-1 (Kf - C M^-1 Cf) q0

The outputs are the coordinates (``y = q``), or the coordinates and their
rates.
"""

from __future__ import annotations

from collections.abc import Sequence

import lazy_loader
import numpy as np

# python-control (and scipy.signal behind it) takes about a second to import: loaded on first use
control = lazy_loader.load("control")

__all__ = ["state_matrices", "to_statespace"]


def state_matrices(M, C, K, Cf, Kf, *, rates: bool = False):
    """``(A, B, Cy, Dy)`` of the shifted state-space form.

    Parameters
    ----------
    M, C, K : (n, n) arrays
    Cf, Kf : (n, m) arrays
    rates : bool
        Also output the coordinate rates (rows n..2n of ``y``).

    Examples
    --------
    A 1-DOF mount (m = 2, c = 4, k = 8): ``v = q' - 2 q0`` and ``v' = -4 q - 2 v``.

    >>> A, B, Cy, Dy = state_matrices([[2.0]], [[4.0]], [[8.0]], [[4.0]], [[8.0]])
    >>> np.round(A, 12).tolist(), np.round(B, 12).tolist()
    ([[0.0, 1.0], [-4.0, -2.0]], [[2.0], [0.0]])
    """
    M, C, K, Cf, Kf = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (M, C, K, Cf, Kf))
    n, m = Kf.shape
    # one LU solve for every M^-1 block (numpy's wrappers are the lightest for
    # these small systems; M is symmetric positive definite, checked upstream)
    solved = np.linalg.solve(M, np.hstack([K, C, Cf]))
    minv_k, minv_c, minv_cf = solved[:, :n], solved[:, n : 2 * n], solved[:, 2 * n :]
    minv_b = np.linalg.solve(M, Kf - C @ minv_cf)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -minv_k
    A[n:, n:] = -minv_c
    B = np.vstack([minv_cf, minv_b])
    Cy = np.hstack([np.eye(n), np.zeros((n, n))])
    Dy = np.zeros((n, m))
    if rates:
        Cy = np.vstack([Cy, np.hstack([np.zeros((n, n)), np.eye(n)])])
        Dy = np.vstack([Dy, minv_cf])
    return A, B, Cy, Dy


def to_statespace(
    M, C, K, Cf, Kf, coordinates: Sequence[str], inputs: Sequence[str], *, rates: bool = False, name: str | None = None
) -> control.StateSpace:
    """A named :class:`control.StateSpace` (inputs = input displacements, outputs = coordinates)."""
    A, B, Cy, Dy = state_matrices(M, C, K, Cf, Kf, rates=rates)
    states = [f"{c}" for c in coordinates] + [f"{c}_v" for c in coordinates]
    outputs = list(coordinates) + ([f"{c}_dot" for c in coordinates] if rates else [])
    kwargs = {"inputs": list(inputs), "outputs": outputs, "states": states}
    if name:
        kwargs["name"] = name
    return control.ss(A, B, Cy, Dy, **kwargs)
