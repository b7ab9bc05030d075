"""Ride-criteria kernels: third-octave analysis and 1997 weighting of a PSD; Welch and Wk filtering.

* a 2000-point PSD: one-third-octave band rms (1-80 Hz), 1985 weighting and
  allowable exposure, plus the Wk-weighted rms (goal <= 1 ms);
* 10 min of acceleration sampled at 256 Hz: Welch estimate (goal <= 0.1 s)
  and Wk filtering (goal <= 0.1 s), each against scipy doing the same work
  (scipy.signal.welch; sosfilt with a precomputed filter).

Run: python benchmarks/bench_criteria.py
"""

from __future__ import annotations

import numpy as np
import scipy.signal as sig
from _common import best_of, write_result

from symride.criteria import iso2631_1985 as iso85
from symride.criteria import iso2631_1997 as iso97
from symride.excitation.library import get_excitation
from symride.excitation.timeseries import sine_series, welch


def main():
    f = np.geomspace(0.5, 80.0, 2000)
    s = get_excitation("silsoe_approx", f).auto["z"]

    def analysis():
        centres, band = iso85.band_rms(f, s)
        iso85.allowable_exposure(centres, band, "vertical")
        return iso97.weighted_rms_from_psd("Wk", f, s)

    t_analysis = best_of(analysis, repeat=50)
    series = sine_series(get_excitation("silsoe_approx"), f_min=0.1, f_max=20.0, df=0.01, seed=1, axes=["z"])
    history = series.sample(256.0, 600.0)
    x = history.signals["z"]
    t_welch = best_of(lambda: welch(history, nperseg=5120, axes=["z"]), repeat=10)
    t_welch_scipy = best_of(lambda: sig.welch(x, fs=256.0, window="hann", nperseg=5120), repeat=10)
    t_filter = best_of(lambda: iso97.weight_time_history("Wk", x, 256.0), repeat=10)
    sos = iso97.digital_filter("Wk", 256.0)
    t_filter_scipy = best_of(lambda: sig.sosfilt(sos, x), repeat=10)
    t_sample = best_of(lambda: series.sample(256.0, 600.0), repeat=5)
    print(f"third-octave + 1985 exposure + Wk rms of a 2000-point PSD: {t_analysis * 1e3:.3f} ms (goal <= 1 ms)")
    print(
        f"Welch, 10 min at 256 Hz: {t_welch * 1e3:.1f} ms (scipy.signal.welch {t_welch_scipy * 1e3:.1f} ms; "
        f"goal <= 100 ms)"
    )
    print(
        f"Wk filtering, 10 min at 256 Hz: {t_filter * 1e3:.1f} ms (sosfilt alone {t_filter_scipy * 1e3:.1f} ms; "
        f"goal <= 100 ms)"
    )
    print(f"sine series, 1990 harmonics, 10 min at 256 Hz: {t_sample * 1e3:.1f} ms")
    path = write_result(
        "criteria",
        {
            "psd_analysis_s": t_analysis,
            "welch_s": t_welch,
            "welch_scipy_s": t_welch_scipy,
            "wk_filter_s": t_filter,
            "wk_sosfilt_s": t_filter_scipy,
            "sine_series_sample_s": t_sample,
            "goals": {"psd_analysis_s": 1e-3, "welch_s": 0.1, "wk_filter_s": 0.1},
        },
    )
    print(f"written {path}")


if __name__ == "__main__":
    main()
