"""FRF of cab_seat_bounce_lateral at 2000 frequencies: symride vs control.frequency_response.

Both evaluate the same StateSpace (symride's own, from num.state_space()):
symride by its checked modal expansion (conjugate pairs in real arithmetic,
one real matrix product; see ModalBasis), python-control by its loop over
frequencies.  The results are checked equal to 1e-10 relative.  The goal is
issue 11's 200x, read as the median over interleaved rounds.

Run: python benchmarks/bench_frf.py
"""

from __future__ import annotations

import control
import numpy as np
from _common import best_of, write_result

import symride

N_FREQ = 2000
GOAL = 200
ROUNDS = 7


def main():
    num = symride.load("cab_seat_bounce_lateral").numeric("optimal")
    freqs = np.geomspace(0.05, 50.0, N_FREQ)
    omega = 2 * np.pi * freqs
    ss = num.state_space()
    ours = num.frequency_response(freqs)
    resp = control.frequency_response(ss, omega)
    theirs = np.moveaxis(np.asarray(resp.complex), -1, 0)
    rel = float(np.max(np.abs(ours - theirs)) / np.max(np.abs(theirs)))
    assert rel < 1e-10, rel
    # interleaved rounds (this kind of machine drifts by up to 2x within minutes): each round times both,
    # the ratio is read per round
    rounds = [
        (
            best_of(lambda: num.frequency_response(freqs), repeat=20, number=5),
            best_of(lambda: control.frequency_response(ss, omega), repeat=3),
        )
        for _ in range(ROUNDS)
    ]
    ratios = sorted(c / o for o, c in rounds)
    t_ours, t_ctrl = min(o for o, _ in rounds), min(c for _, c in rounds)
    median = ratios[len(ratios) // 2]
    print(
        f"FRF {N_FREQ} freqs, 7 DOF x 5 inputs: symride {t_ours * 1e3:.2f} ms, "
        f"control.frequency_response {t_ctrl * 1e3:.1f} ms; speed-up per round {ratios[0]:.0f}-{ratios[-1]:.0f}x, "
        f"median {median:.0f}x (goal >= {GOAL}x), max relative difference {rel:.1e}"
    )
    path = write_result(
        "frf",
        {
            "n_freq": N_FREQ,
            "symride_s": t_ours,
            "control_s": t_ctrl,
            "speedup": median,
            "speedup_per_round": ratios,
            "goal_speedup": GOAL,
            "max_rel_diff": rel,
            "control_version": control.__version__,
        },
    )
    print(f"written {path}")


if __name__ == "__main__":
    main()
