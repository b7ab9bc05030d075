"""Helpers shared by the benchmarks: timing and writing results atomically."""

from __future__ import annotations

import json
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

import symride

RESULTS = Path(__file__).parent / "results"


def best_of(fn, repeat: int = 7, number: int = 1) -> float:
    """Best wall time of *repeat* runs of *number* calls, seconds per call."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - start) / number)
    return min(times)


def write_result(name: str, data: dict) -> Path:
    """Write ``results/<name>.json`` atomically, with the machine it ran on."""
    RESULTS.mkdir(exist_ok=True)
    data = {
        "benchmark": name,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "numpy": np.__version__,
        **data,
    }
    path = RESULTS / f"{name}.json"
    fd, tmp = tempfile.mkstemp(dir=RESULTS, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(data, fh, indent=1)
        fh.write("\n")
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)
    return path


def chain(n: int, laws: bool = False) -> symride.Model:
    """n masses of 10 kg in a row, each on a 4e5 N/m spring and a 400 N s/m damper to the next, the ends on
    two base inputs; with *laws* a Coulomb friction link (20 N) and an end stop (1e6 N/m beyond +-5 mm) on
    each end link."""
    b = symride.ModelBuilder(f"chain{n}")
    for i in range(n):
        b.coordinate(f"x{i}")
    b.input("u0")
    b.input("u1")
    for p, q in (
        ("m", "mass"),
        ("k", "stiffness"),
        ("c", "damping"),
        ("F", "force"),
        ("Ks", "stiffness"),
        ("s", "length"),
    ):
        b.parameter(p, q)
    for i in range(n):
        b.body(f"b{i}", mass="m", translation=[f"x{i}"])
    end = {"coulomb": "F", "stop": {"Ks": "Ks", "travel": "s"}} if laws else {}
    b.link("end0", "x0 - u0", spring="k", damper="c", **end)
    for i in range(1, n):
        b.link(f"l{i}", f"x{i} - x{i - 1}", spring="k", damper="c")
    b.link("end1", f"u1 - x{n - 1}", spring="k", damper="c", **end)
    b.parameter_set("nominal", {"m": 10.0, "k": 4.0e5, "c": 400.0, "F": 20.0, "Ks": 1.0e6, "s": 0.01})
    return symride.Model(b.build())
