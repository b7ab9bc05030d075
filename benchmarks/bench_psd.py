"""Output PSD with a full 5 x 5 input cross-spectrum at 2000 frequencies, 7 DOF; and an 80-DOF chain.

Times the spectral product H S_in H^H alone (goal <= 1 ms) and the whole
NumericModel.output_psd call (FRF, validation of the input matrix, product).
For an 80-mass chain driven at both ends (two correlated inputs), every
coordinate an output: the full product (80 x 80 cross-spectra per frequency,
205 MB) against the auto-spectra alone (``cross=False``, what the ride
assessment reads; goal < 30 ms), checked equal on the diagonal.

Run: python benchmarks/bench_psd.py
"""

from __future__ import annotations

import numpy as np
from _common import best_of, chain, write_result

import symride
from symride.analysis.spectra import output_auto_psd, output_psd

N_FREQ = 2000


def main():
    num = symride.load("cab_seat_bounce_lateral").numeric("optimal")
    freqs = np.geomspace(0.1, 20.0, N_FREQ)
    rng = np.random.default_rng(7)
    A = rng.normal(size=(N_FREQ, 5, 5)) + 1j * rng.normal(size=(N_FREQ, 5, 5))
    S_in = A @ np.conj(np.swapaxes(A, 1, 2))  # Hermitian positive semi-definite
    H = num.frequency_response(freqs)
    t_product = best_of(lambda: output_psd(H, S_in), repeat=20)
    t_total = best_of(lambda: num.output_psd(freqs, S_in), repeat=10)
    print(
        f"PSD {N_FREQ} freqs, 7 outputs, 5x5 inputs: product {t_product * 1e3:.3f} ms (goal <= 1 ms), "
        f"output_psd total {t_total * 1e3:.2f} ms"
    )
    big = chain(80).numeric()
    S2 = np.empty((N_FREQ, 2, 2), dtype=complex)
    S2[:, 0, 0] = S2[:, 1, 1] = 1.0
    S2[:, 0, 1] = S2[:, 1, 0] = 0.5  # correlated ends
    Hb = big.frequency_response(freqs)
    full = output_psd(Hb, S2)
    auto = output_auto_psd(Hb, S2)
    rel = float(np.max(np.abs(auto - np.diagonal(full, axis1=1, axis2=2).real)) / np.max(auto))
    assert rel < 1e-12, rel
    t_full = best_of(lambda: output_psd(Hb, S2), repeat=3)
    t_auto = best_of(lambda: output_auto_psd(Hb, S2), repeat=10)
    t_call = best_of(lambda: big.output_psd(freqs, S2, cross=False), repeat=3)
    print(
        f"80-DOF chain, 2000 freqs, 80 outputs, 2 inputs: full H S H^H {t_full * 1e3:.1f} ms "
        f"({full.nbytes / 1e6:.0f} MB), auto-spectra alone {t_auto * 1e3:.2f} ms ({auto.nbytes / 1e6:.1f} MB, "
        f"goal < 30 ms), whole output_psd(cross=False) {t_call * 1e3:.1f} ms; diagonal equal to {rel:.1e}"
    )
    path = write_result(
        "psd",
        {
            "n_freq": N_FREQ,
            "product_s": t_product,
            "total_s": t_total,
            "goal_product_s": 1e-3,
            "chain80": {
                "full_product_s": t_full,
                "full_bytes": full.nbytes,
                "auto_product_s": t_auto,
                "auto_bytes": auto.nbytes,
                "output_psd_auto_total_s": t_call,
                "max_rel_diff": rel,
                "goal_auto_product_s": 0.03,
            },
        },
    )
    print(f"written {path}")


if __name__ == "__main__":
    main()
