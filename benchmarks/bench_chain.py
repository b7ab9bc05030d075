"""The composed terrain-to-operator chains: derivation and ride over 20 speeds.

tractor_cab_seat (11 DOF: tractor, cab, seat, rigid operator) and tractor_cab_seat_4dof (15 DOF: the
same with the 4-DOF biodynamic operator, the seat and body a composed part of their own, so two levels
of composition).

* Derivation: parsing the composed file and its three sub-model files, validating, composing and
  deriving M, C, K, Cf, Kf, against sympy.physics.mechanics.LagrangesMethod deriving the same
  composed system (the same bodies and links, as in bench_derivation.py); the results are checked
  equal.  Goal < 1 s.
* Compiling the numeric model (lambdify with cse) once.
* Ride over 20 speeds of terrain_iso8608_d (Gaussian linearization of the seat at each speed), the
  numeric model built: goal < 2 s.

Run: python benchmarks/bench_chain.py
"""

from __future__ import annotations

import time

import numpy as np
import sympy as sp
from _common import best_of, write_result
from bench_derivation import derive_mechanics

import symride
from symride.modelfile.files import bundled_dir
from symride.modelfile.loader import parse_model_text

SPEEDS = list(np.linspace(1.0, 8.0, 20))


def bench(name: str) -> dict:
    path = bundled_dir() / "chains" / f"{name}.toml"
    text = path.read_text()

    def derive():
        sym = parse_model_text(text, str(path)).symbolic
        return [sym.M, sym.C, sym.K, sym.Cf, sym.Kf]

    t_derive = best_of(derive, repeat=5)
    ours = derive()
    sym = parse_model_text(text, str(path)).symbolic
    start = time.perf_counter()
    theirs, _ = derive_mechanics(sym)
    t_mech = time.perf_counter() - start
    for a, b in zip(ours, theirs):
        assert sp.expand(sp.Matrix(a) - sp.Matrix(b)) == sp.zeros(*a.shape)
    symride.clear_cache()
    model = symride.load(path)
    start = time.perf_counter()
    model.numeric()
    t_compile = time.perf_counter() - start
    symride.ride_over_speed(model, "terrain_iso8608_d", SPEEDS[:2])  # first use of the kernels
    start = time.perf_counter()
    sweep = symride.ride_over_speed(model, "terrain_iso8608_d", SPEEDS)
    t_speeds = time.perf_counter() - start
    print(
        f"{name} ({sym.dof} DOF): derive {t_derive * 1e3:.0f} ms (LagrangesMethod {t_mech * 1e3:.0f} ms, "
        f"ratio {t_derive / t_mech:.3f}; goal < 1 s), compile {t_compile * 1e3:.0f} ms, ride over 20 speeds "
        f"{t_speeds:.2f} s (goal < 2 s)"
    )
    return {
        "model": name,
        "dof": sym.dof,
        "derive_s": t_derive,
        "lagranges_method_s": t_mech,
        "ratio": t_derive / t_mech,
        "goal_derive_s": 1.0,
        "compile_s": t_compile,
        "ride_20_speeds_s": t_speeds,
        "goal_ride_20_speeds_s": 2.0,
        "per_speed_ms": t_speeds / 20 * 1e3,
        "vector_sum_range": [float(np.min(sweep.vector_sum)), float(np.max(sweep.vector_sum))],
    }


def main():
    chains = [bench(name) for name in ("tractor_cab_seat", "tractor_cab_seat_4dof")]
    print(f"written {write_result('chain', {'chains': chains})}")


if __name__ == "__main__":
    main()
