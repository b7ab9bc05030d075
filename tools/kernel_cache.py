"""Build, or check, the compiled kernels shipped with the package (``symride/_kernelcache``).

They are numba's cache files compiled for a CPU level, x86-64-v3
(``symride._jit.SHIPPED_CPU``; see the "Shipped kernels" notes of
:mod:`symride._jit`): the first use of a command
in a fresh environment loads them instead of compiling for seconds.  Rebuild
them after changing a module that holds compiled code
(``symride._jit.KERNEL_SOURCES``; the test suite fails until you do), from
the repository root (about a minute)::

    python scripts/kernel_cache.py            # rebuild
    python scripts/kernel_cache.py --check    # exit 1 when they are stale

The build runs :data:`WORKLOAD` (the report of every bundled model and the
nonlinear commands and integrators) in a fresh process compiling for that
CPU level with none of this machine's own features, every compiled kernel going into a new folder, which then
replaces the old one whole.  They are valid for the numba version, Python
version and platform they were built with (``manifest.json``); elsewhere the
kernels compile on first use as before.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))    # the repository's package, not an installed one

import numba  # noqa: E402
import numpy as np  # noqa: E402

import symride  # noqa: E402
from symride import _jit  # noqa: E402
from symride.cli import main as symride_main  # noqa: E402
from symride.excitation.timeseries import sine_series  # noqa: E402
from symride.nonlinear.simulate import DormandPrince, Simulator  # noqa: E402

TARGET = ROOT / "symride" / "_kernelcache"
MANIFEST = "manifest.json"

#: command lines run in the build (``{out}``: a temporary folder); together with :func:`_api_workload` they
#: reach every kernel signature the bundled models' commands compile
WORKLOAD = [
    ["report", "--out", "{out}/report", "--quiet", "--no-cache"],
    *(["harmonic", "seat_bounce", "--input", "z0", "--output", "z1", "--freqs", "0.5:8:5", "--amplitude", "2",
       "--method", method] for method in ("eqlin", "simulate")),
    *(["harmonic", "seat_onoff", "--input", "z0", "--output", "z1", "--freqs", "1:4:3", "--amplitude", "2",
       "--method", "simulate", "--control", law] for law in ("passive", "skyhook", "scheme1", "scheme2")),
    *(["ride", model, "--excitation", "iso_tractor_class2", "--method", method, "--duration", "20"]
      for model in ("seat_bounce", "seat_onoff") for method in ("eqlin", "simulate")),
]


def _api_workload() -> None:
    """The integrators the command line does not choose: Dormand-Prince on one sine and on a sine series."""
    sim = Simulator(symride.load("seat_bounce").numeric("optimal"))
    t = np.linspace(0.0, 2.0, 201)
    series = sine_series(symride.get_excitation("silsoe_approx"), f_min=0.1, f_max=10.0, n_sines=200, seed=1,
                         axes=["z"])
    w_many = 2 * math.pi * series.freqs_hz
    ca_many = np.sum(series.amplitudes[:, 0, :] * np.exp(1j * series.phases[:, 0, :]), axis=1)[:, None]
    for w, ca in ((np.array([2 * math.pi * 2.0]), np.array([[2.0 + 0j]])), (w_many, ca_many)):
        sim.run(t, w, ca, None, DormandPrince())


def run_workload(out: Path) -> None:
    """Run :data:`WORKLOAD` in this process (the build's child)."""
    for argv in WORKLOAD:
        argv = [a.format(out=out) for a in argv]
        with contextlib.redirect_stdout(io.StringIO()):
            status = symride_main(argv)
        if status:
            raise SystemExit(f"kernel_cache: `symride {' '.join(argv)}` exited with {status}")
    _api_workload()


def manifest() -> dict | None:
    """The shipped kernels' manifest (None when there are none)."""
    try:
        return json.loads((TARGET / MANIFEST).read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None


def this_environment() -> dict:
    """What numba checks a cached entry against: numba and Python versions, platform, machine."""
    return {"numba": numba.__version__, "python": f"{sys.version_info[0]}.{sys.version_info[1]}",
            "platform": sysconfig.get_platform(), "machine": platform.machine()}


def unusable_here() -> str | None:
    """Why the shipped kernels do not load in this environment (None: they do)."""
    found = manifest()
    if found is None:
        return f"no shipped kernels in {TARGET}"
    wrong = [f"{k} {found[k]} (here {v})" for k, v in this_environment().items() if found[k] != v]
    if wrong:
        return f"the shipped kernels were built for {', '.join(wrong)}"
    return None if _jit.runs_shipped_kernels() else f"this CPU lacks features of {found['cpu']}"


def problems() -> list[str]:
    """Why the shipped kernels do not match the package's kernel modules ([] when they do)."""
    found = manifest()
    if found is None:
        return [f"no shipped kernels in {TARGET.relative_to(ROOT)}: run python scripts/kernel_cache.py"]
    if found.get("sources") != _jit.kernel_source_stamp():
        return [f"the shipped kernels in {TARGET.relative_to(ROOT)} were built from other kernel modules "
                f"({', '.join(_jit.KERNEL_SOURCES)}): run python scripts/kernel_cache.py"]
    return []


def build() -> dict:
    """Compile the workload for the shipped CPU level into a new folder and swap it in for the shipped kernels."""
    staging = Path(tempfile.mkdtemp(prefix="._kernelcache.new-", dir=TARGET.parent))
    try:
        # the CPU level without this machine's features, and no Intel SVML (a machine without icc_rt could not
        # resolve its vector functions)
        env = dict(os.environ, NUMBA_CPU_NAME=_jit.SHIPPED_CPU, NUMBA_CPU_FEATURES="", NUMBA_DISABLE_INTEL_SVML="1",
                   PYTHONPATH=os.pathsep.join([str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]))
        env[_jit._BUILD_ENV] = str(staging)
        env.pop("NUMBA_CACHE_DIR", None)
        with tempfile.TemporaryDirectory() as work:
            subprocess.run([sys.executable, __file__, "--workload", work], env=env, cwd=work, check=True)
        kernels = sorted(str(p.relative_to(staging)) for p in staging.rglob("*.nbi"))
        record = {**this_environment(), "cpu": _jit.SHIPPED_CPU,
                  "cpu_features": sorted(_jit.SHIPPED_FEATURES),
                  "sources": _jit.kernel_source_stamp(), "indexes": kernels,
                  "entries": len(list(staging.rglob("*.nbc")))}
        (staging / MANIFEST).write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
        old = None
        if TARGET.exists():
            old = Path(tempfile.mkdtemp(prefix="._kernelcache.old-", dir=TARGET.parent))
            os.replace(TARGET, old / "k")
        os.replace(staging, TARGET)
        if old is not None:
            shutil.rmtree(old)
        return record
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 when the shipped kernels are stale")
    parser.add_argument("--workload", metavar="DIR", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.workload:
        run_workload(Path(args.workload))
        return 0
    if args.check:
        found = problems()
        for line in found:
            print(line, file=sys.stderr)
        return 1 if found else 0
    record = build()
    size = sum(p.stat().st_size for p in TARGET.rglob("*") if p.is_file())
    print(f"{record['entries']} compiled kernels ({size / 1e6:.1f} MB) for numba {record['numba']}, Python "
          f"{record['python']}, {record['platform']} ({record['cpu']}) in {TARGET.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
