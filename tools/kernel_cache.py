"""Build the compiled kernels a wheel of the package ships (``symride/_kernelcache``).

They are numba's cache files compiled for a CPU level, x86-64-v3
(``symride._jit.SHIPPED_CPU``; see the "Shipped kernels" notes of
:mod:`symride._jit`): the first use of a command in a fresh environment loads
them instead of compiling for seconds.  They are build products, not in the
repository: ``setup.py`` runs this script when a wheel is built (``pip
install .``, ``python -m build``), into the build folder::

    python tools/kernel_cache.py --package build/lib --out build/lib/symride/_kernelcache

By hand, without options, it builds them into the source tree's
``symride/_kernelcache`` (ignored by git), which an editable install then
uses; ``--check`` exits 1, saying why, when the kernels in ``--out`` would not
be used here (none, another numba, Python or platform, other kernel modules,
a CPU without the level's features).  Stale kernels are never an error: a
kernel they do not hold compiles into the per-user cache on first use.

The build runs :data:`WORKLOAD` (the nonlinear commands and integrators of the
bundled models) in a fresh process compiling for that CPU
level with none of this machine's own features, every compiled kernel going
into a new folder, which then replaces the old one whole.  They are valid for
the numba version, Python version and platform they were built with
(``manifest.json``); elsewhere the kernels compile on first use as before.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _package_root(argv: list[str]) -> Path:
    """The folder holding the ``symride`` package to build from: ``--package DIR``, else the source tree."""
    for i, arg in enumerate(argv):
        if arg == "--package" and i + 1 < len(argv):
            return Path(argv[i + 1]).resolve()
        if arg.startswith("--package="):
            return Path(arg.split("=", 1)[1]).resolve()
    return ROOT


if __name__ == "__main__":
    sys.path.insert(0, str(_package_root(sys.argv[1:])))  # that package, not an installed one

import numpy as np  # noqa: E402

import symride  # noqa: E402
from symride import _jit  # noqa: E402
from symride.cli import main as symride_main  # noqa: E402
from symride.design.problems import ProblemEvaluator, load_problem  # noqa: E402
from symride.excitation.timeseries import sine_series  # noqa: E402
from symride.nonlinear.simulate import DormandPrince, Simulator  # noqa: E402

#: command lines run in the build (``{out}``: a temporary folder); together with :func:`_api_workload` they
#: reach every kernel signature the bundled models' commands compile.  The report of every bundled model is
#: not run: it reaches no signature these do not (with it the build made the same 16 entries, in 4 min of
#: CPU instead of 30 s), and .ci/run checks that the report compiles no package kernel in a fresh cache
WORKLOAD = [
    *(
        [
            "harmonic",
            "seat_bounce",
            "--input",
            "z0",
            "--output",
            "z1",
            "--freqs",
            "0.5:8:5",
            "--amplitude",
            "2",
            "--method",
            method,
        ]
        for method in ("eqlin", "simulate")
    ),
    *(
        [
            "harmonic",
            "seat_onoff",
            "--input",
            "z0",
            "--output",
            "z1",
            "--freqs",
            "1:4:3",
            "--amplitude",
            "2",
            "--method",
            "simulate",
            "--control",
            law,
        ]
        for law in ("passive", "skyhook", "scheme1", "scheme2")
    ),
    *(
        ["ride", model, "--excitation", "iso_tractor_class2", "--method", method, "--duration", "20"]
        for model in ("seat_bounce", "seat_onoff")
        for method in ("eqlin", "simulate")
    ),
]


def _api_workload() -> None:
    """The integrators the command line does not choose: Dormand-Prince, without and with event location, on one
    sine and on a sine series; the design problems' evaluation plan."""
    sim = Simulator(symride.load("seat_bounce").numeric("optimal"))
    t = np.linspace(0.0, 2.0, 201)
    series = sine_series(
        symride.get_excitation("silsoe_approx"), f_min=0.1, f_max=10.0, n_sines=200, seed=1, axes=["z"]
    )
    w_many = 2 * math.pi * series.freqs_hz
    ca_many = np.sum(series.amplitudes[:, 0, :] * np.exp(1j * series.phases[:, 0, :]), axis=1)[:, None]
    for w, ca in ((np.array([2 * math.pi * 2.0]), np.array([[2.0 + 0j]])), (w_many, ca_many)):
        sim.run(t, w, ca, None, DormandPrince(events=False))  # the plain integrator (an option) and the default
        sim.run(t, w, ca, None, DormandPrince(events=True))
    # the design problems' evaluation plan (the report optimises the bundled problems): its kernels for two
    # coordinates (Cramer's rule) and for any other number (elimination)
    for name in ("bounce_seat", "lateral_seat_1"):
        evaluator = ProblemEvaluator(load_problem(name))
        evaluator({v: (lo + hi) / 2 for v, (lo, hi) in evaluator.problem.variables.items()})


def run_workload(out: Path, workload: list[list[str]], api: bool) -> None:
    """Run the command lines *workload* (and with *api* :func:`_api_workload`) in this process (the build's
    child)."""
    for argv in workload:
        argv = [a.format(out=out) for a in argv]
        with contextlib.redirect_stdout(io.StringIO()):
            status = symride_main(argv)
        if status:
            raise SystemExit(f"kernel_cache: `symride {' '.join(argv)}` exited with {status}")
    if api:
        _api_workload()


def build(target: Path, package: Path = ROOT, workload: list[list[str]] | None = None, api: bool = True) -> dict:
    """Compile *workload* (default :data:`WORKLOAD`, and with *api* :func:`_api_workload`) for the shipped CPU
    level, with the ``symride`` package in the folder *package*, into a new folder that then replaces *target*
    whole.  Returns the manifest written there."""
    target = Path(target).resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix="._kernelcache.new-", dir=target.parent))
    try:
        # the CPU level without this machine's features, and no Intel SVML (a machine without icc_rt could not
        # resolve its vector functions)
        env = dict(
            os.environ,
            NUMBA_CPU_NAME=_jit.SHIPPED_CPU,
            NUMBA_CPU_FEATURES="",
            NUMBA_DISABLE_INTEL_SVML="1",
            PYTHONPATH=os.pathsep.join([str(package), *filter(None, [os.environ.get("PYTHONPATH")])]),
        )
        env[_jit._BUILD_ENV] = str(staging)
        env.pop("NUMBA_CACHE_DIR", None)
        env.pop(_jit._SHIPPED_ENV, None)
        with tempfile.TemporaryDirectory() as work:
            jobs = Path(work) / "workload.json"
            jobs.write_text(json.dumps({"workload": WORKLOAD if workload is None else workload, "api": api}))
            env["XDG_CACHE_HOME"] = str(Path(work) / "cache")  # the build's own report cache, thrown away
            subprocess.run(
                [sys.executable, __file__, "--package", str(package), "--workload", str(jobs)],
                env=env,
                cwd=work,
                check=True,
            )
        kernels = sorted(str(p.relative_to(staging)) for p in staging.rglob("*.nbi"))
        record = {
            **_jit.environment(),
            "cpu": _jit.SHIPPED_CPU,
            "cpu_features": sorted(_jit.SHIPPED_FEATURES),
            "sources": _jit.kernel_source_stamp(),
            "indexes": kernels,
            "entries": len(list(staging.rglob("*.nbc"))),
        }
        (staging / _jit.SHIPPED_MANIFEST).write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
        old = None
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix="._kernelcache.old-", dir=target.parent))
            os.replace(target, old / "k")
        os.replace(staging, target)
        if old is not None:
            shutil.rmtree(old)
        return record
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--package",
        metavar="DIR",
        type=Path,
        default=ROOT,
        help="the folder holding the symride package to build from (default: the source tree)",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        type=Path,
        default=None,
        help="where the kernels go (default: symride/_kernelcache in --package)",
    )
    parser.add_argument(
        "--check", action="store_true", help="exit 1, saying why, when the kernels in --out would not be used here"
    )
    parser.add_argument("--workload", metavar="FILE", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.workload:
        jobs = json.loads(Path(args.workload).read_text())
        run_workload(Path(args.workload).parent, jobs["workload"], jobs["api"])
        return 0
    out = args.out if args.out is not None else args.package / "symride" / "_kernelcache"
    if args.check:
        why = _jit.shipped_kernels_unusable(out.resolve())
        if why:
            print(why, file=sys.stderr)
        return 1 if why else 0
    record = build(out, args.package.resolve())
    size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    print(
        f"{record['entries']} compiled kernels ({size / 1e6:.1f} MB) for numba {record['numba']}, Python "
        f"{record['python']}, {record['platform']} ({record['cpu']}) in {out}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
