"""Compiled kernels (numba) for the inner loops that numpy does slowly.

numpy's stacked matmul on small complex matrices runs its own loops rather
than BLAS, so the per-frequency product ``H S H^H`` of the output spectra
is compiled here.  The kernel also uses the Hermitian symmetry of the result
(the lower triangle is the conjugate of the upper).  Compiled code is cached
on disk (``cache=True``), so only the first run on a machine compiles.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit

__all__ = ["hermitian_sandwich", "sandwich_diagonal"]


@njit(nogil=True)
def _sandwich(H, S):  # pragma: no cover - compiled
    nf, no, ni = H.shape
    out = np.empty((nf, no, no), dtype=np.complex128)
    T = np.empty((no, ni), dtype=np.complex128)
    for f in range(nf):
        for a in range(no):
            for j in range(ni):
                acc = 0j
                for i in range(ni):
                    acc += H[f, a, i] * S[f, i, j]
                T[a, j] = acc
        for a in range(no):
            for b in range(a, no):
                acc = 0j
                for j in range(ni):
                    hb = H[f, b, j]
                    acc += T[a, j] * (hb.real - 1j * hb.imag)
                out[f, a, b] = acc
                if b != a:
                    out[f, b, a] = acc.real - 1j * acc.imag
            out[f, a, a] = out[f, a, a].real
    return out


def hermitian_sandwich(H: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``H[f] S[f] H[f]^H`` for every f: ``(n_f, n_out, n_in)`` with ``(n_f, n_in, n_in)``.

    *S* must be Hermitian at every frequency (the result is then Hermitian
    and its diagonal real, which the kernel enforces).

    Examples
    --------
    >>> H = np.ones((1, 2, 1)); S = np.full((1, 1, 1), 3.0)
    >>> hermitian_sandwich(H, S).real.tolist()
    [[[3.0, 3.0], [3.0, 3.0]]]
    """
    H, S = _kernel_arrays(H, S)
    if H.ndim != 3 or S.shape != (H.shape[0], H.shape[2], H.shape[2]):
        raise ValueError(f"shapes do not fit: H {H.shape}, S {S.shape}")
    return _sandwich(H, S)


def _kernel_arrays(H, S):
    """H and S as the kernels' one signature takes them: C-contiguous, complex, writeable (a read-only array,
    such as a design's kept input matrices, is another numba type: a kernel compiled again, not shipped)."""
    return (
        np.require(H, dtype=np.complex128, requirements=["C", "W"]),
        np.require(S, dtype=np.complex128, requirements=["C", "W"]),
    )


@njit(nogil=True)
def _sandwich_diag(H, S):  # pragma: no cover - compiled
    nf, no, ni = H.shape
    out = np.empty((nf, no))
    T = np.empty(ni, dtype=np.complex128)
    for f in range(nf):
        for a in range(no):
            for j in range(ni):
                acc = 0j
                for i in range(ni):
                    acc += H[f, a, i] * S[f, i, j]
                T[j] = acc
            acc = 0.0
            for j in range(ni):
                hb = H[f, a, j]
                acc += T[j].real * hb.real + T[j].imag * hb.imag  # Re(T conj(h))
            out[f, a] = acc
    return out


def sandwich_diagonal(H: np.ndarray, S: np.ndarray) -> np.ndarray:
    """The diagonal of ``H[f] S[f] H[f]^H`` (real, ``(n_f, n_out)``): the auto-spectra alone.

    O(n_out n_in^2) per frequency instead of the full product's O(n_out^2 n_in), and n_out
    numbers instead of n_out^2.  Its first loop repeats the full kernel's on purpose: a shared
    compiled helper made the full product 10 % and this one 80 % slower (measured, bench_psd.py).

    Examples
    --------
    >>> H = np.ones((1, 2, 1)); S = np.full((1, 1, 1), 3.0)
    >>> sandwich_diagonal(H, S).tolist()
    [[3.0, 3.0]]
    """
    H, S = _kernel_arrays(H, S)
    if H.ndim != 3 or S.shape != (H.shape[0], H.shape[2], H.shape[2]):
        raise ValueError(f"shapes do not fit: H {H.shape}, S {S.shape}")
    return _sandwich_diag(H, S)
