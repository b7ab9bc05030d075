"""Start-up time of the command line, and the first (cold-cache) use of the compiled kernels.

Each command runs as a fresh process, as a user runs it; medians of
interleaved runs, wall time and the child's user CPU time (``os.wait4``: on
a loaded machine the CPU time is the steadier of the two).  Every command
that only lists or prints is timed (the listings, ``--version``, ``--help`` of
each subcommand), and the heavy modules each one left in ``sys.modules``
are recorded (``tests/test_cli.py`` fails when a listing imports one).  The peers in the same run: the bare interpreter (the
floor) and importing the whole public API eagerly (what every command paid
before the imports were made lazy).

The first use of the kernels is timed two ways, each in a fresh cache
folder: the whole command, process start to end; and the JIT compilation
inside it (numba's compile events, outermost only), the cost issue 11
counted.  Both with the kernels shipped in the package (what a user gets)
and with them switched off (``SYMRIDE_SHIPPED_KERNELS=0``: everything
compiles, as before they were shipped).  ``import sympy`` in the same run
tells how fast the machine was (its speed drifts by up to 2x here).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import write_result

PY = sys.executable
#: the console script pip installed beside the interpreter (what a user runs), else ``python -m symride``
_SCRIPT = Path(PY).with_name("symride")
SYMRIDE = [str(_SCRIPT)] if _SCRIPT.exists() else [PY, "-m", "symride"]
COMMANDS = {
    "python -c pass (floor)": [PY, "-c", "pass"],
    "import everything eagerly (peer: old start-up)": [
        PY,
        "-c",
        "import symride\nfor n in symride.__all__: getattr(symride, n)",
    ],
    "symride --version": SYMRIDE + ["--version"],
    "symride --help": SYMRIDE + ["--help"],
    "symride models": SYMRIDE + ["models"],
    "symride models --all": SYMRIDE + ["models", "--all"],
    "symride problems": SYMRIDE + ["problems"],
    # what `symride problems` did before the optimisers loaded scipy.optimize on first use
    "peer: symride problems, scipy.optimize eager (before)": [
        PY,
        "-c",
        "import scipy.optimize, sys\nfrom symride._entry import run\nsys.argv = ['symride', 'problems']\nrun()",
    ],
    "symride criteria": SYMRIDE + ["criteria"],
    "symride excitations": SYMRIDE + ["excitations"],
    "symride limits": SYMRIDE + ["limits"],
    "symride show cab5 --json": SYMRIDE + ["show", "cab5", "--json"],
    "symride modes cab5": SYMRIDE + ["modes", "cab5"],
}
#: every subcommand's --help (what a user reads before running it)
SUBCOMMANDS = (
    "models",
    "show",
    "matrices",
    "modes",
    "harmonic",
    "limits",
    "excitations",
    "ride",
    "criteria",
    "sweep",
    "identify",
    "problems",
    "optimize",
    "report",
)
COMMANDS |= {f"symride {c} --help": SYMRIDE + [c, "--help"] for c in SUBCOMMANDS}
#: what a listing should not load (the modules tests/test_cli.py checks)
HEAVY = (
    "sympy",
    "numba",
    "scipy.optimize",
    "scipy.stats",
    "scipy.signal",
    "scipy.linalg",
    "matplotlib",
    "control",
    "distributed",
)
#: prints the heavy modules a command left in sys.modules (lazy_loader proxies not counted)
_MODULES = """
import io, contextlib, sys
from symride.cli import main
try:
    with contextlib.redirect_stdout(io.StringIO()):
        main(sys.argv[1:])
except SystemExit:
    pass
print(",".join(m for m in HEAVY if m in sys.modules and type(sys.modules[m]).__name__ != "_LazyModule"))
""".replace("HEAVY", repr(HEAVY))
KERNEL = SYMRIDE + [
    "harmonic",
    "seat_bounce",
    "--input",
    "z0",
    "--output",
    "z1",
    "--freqs",
    "0.5:8:20",
    "--amplitude",
    "2",
    "--method",
    "eqlin",
]
#: the integrator's first use (RK4 and its right-hand side)
KERNEL_SIMULATE = KERNEL[:-1] + ["simulate"]
KERNEL_SIMULATE[KERNEL_SIMULATE.index("0.5:8:20")] = "2"
SYMPY = [PY, "-c", "import sympy"]

#: runs a command in process with numba's compile events recorded: prints the seconds spent compiling
#: (outermost compilations only: a kernel's callees compile inside it)
_COMPILE_TIMER = """
import io, contextlib, sys, time
from numba.core import event
class Outermost(event.Listener):
    depth, start, total = 0, 0.0, 0.0
    def on_start(self, ev):
        if self.depth == 0:
            self.start = time.perf_counter()
        self.depth += 1
    def on_end(self, ev):
        self.depth -= 1
        if self.depth == 0:
            self.total += time.perf_counter() - self.start
timer = Outermost()
event.register("numba:compile", timer)
from symride.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    main(sys.argv[1:])
print(timer.total)
"""


def _time(cmd, env=None) -> float:
    return _run(cmd, env)[0]


def _run(cmd, env=None) -> tuple[float, float]:
    """Wall and user CPU seconds of *cmd* as a fresh process (its output discarded)."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise subprocess.CalledProcessError(proc.returncode, cmd)
    return wall, usage.ru_utime


def _loaded(cmd) -> list[str]:
    """The heavy modules a symride command imports (empty for the peers)."""
    if cmd[: len(SYMRIDE)] != SYMRIDE:
        return []
    out = subprocess.run([PY, "-c", _MODULES, *cmd[len(SYMRIDE) :]], check=True, capture_output=True, text=True)
    return [m for m in out.stdout.strip().split(",") if m]


def main(repeat: int = 5, kernels: bool = True) -> dict:
    samples = {name: [] for name in COMMANDS}
    for _ in range(repeat):  # interleaved
        for name, cmd in COMMANDS.items():
            samples[name].append(_run(cmd))
    results = {name: statistics.median(w for w, _ in v) for name, v in samples.items()}
    user = {name: statistics.median(u for _, u in v) for name, v in samples.items()}
    loaded = {name: _loaded(cmd) for name, cmd in COMMANDS.items()}
    if not kernels:
        data = {"median_seconds": results, "median_user_cpu_seconds": user, "heavy_modules": loaded}
        path = write_result("startup", data)
        _print(results, user, loaded)
        print(f"-> {path}")
        return data
    first = {}
    sympy_s = []
    for name, cmd in (("eqlin", KERNEL), ("simulate", KERNEL_SIMULATE)):
        runs = {key: [] for key in ("cold", "cold_no_shipped", "warm", "jit", "jit_no_shipped")}
        for _ in range(3):  # a fresh kernel cache each time
            sympy_s.append(_time(SYMPY))
            for suffix, extra in (("", {}), ("_no_shipped", {"SYMRIDE_SHIPPED_KERNELS": "0"})):
                with tempfile.TemporaryDirectory() as cache:
                    env = dict(os.environ, NUMBA_CACHE_DIR=cache, **extra)
                    runs["cold" + suffix].append(_time(cmd, env))
                    if not suffix:
                        runs["warm"].append(statistics.median(_time(cmd, env) for _ in range(3)))
                with tempfile.TemporaryDirectory() as cache:
                    env = dict(os.environ, NUMBA_CACHE_DIR=cache, **extra)
                    out = subprocess.run(
                        [PY, "-c", _COMPILE_TIMER, *cmd[len(SYMRIDE) :]],
                        check=True,
                        capture_output=True,
                        text=True,
                        env=env,
                    ).stdout
                    runs["jit" + suffix].append(float(out.split()[-1]))
        median = {key: statistics.median(v) for key, v in runs.items()}
        first[name] = {
            "cold_cache_s": median["cold"],
            "warm_cache_s": median["warm"],
            "jit_compile_cold_s": median["jit"],
            "cold_runs_s": runs["cold"],
            "cold_cache_no_shipped_s": median["cold_no_shipped"],
            "jit_compile_no_shipped_s": median["jit_no_shipped"],
        }
    cold, warm = first["eqlin"]["cold_cache_s"], first["eqlin"]["warm_cache_s"]
    data = {
        "median_seconds": results,
        "median_user_cpu_seconds": user,
        "heavy_modules": loaded,
        "kernel_first_use_cold_cache_s": cold,
        "kernel_use_warm_cache_s": warm,
        "first_use": first,
        "goal_cold_cache_s": 3.0,
        "import_sympy_s": statistics.median(sympy_s),
        "ratio_models_vs_eager_import": results["symride models"]
        / results["import everything eagerly (peer: old start-up)"],
    }
    path = write_result("startup", data)
    _print(results, user, loaded)
    for name, v in first.items():
        print(
            f"harmonic --method {name}, fresh kernel cache (median of 3): {v['cold_cache_s']:.2f} s, of which "
            f"JIT compilation {v['jit_compile_cold_s']:.2f} s; warm: {v['warm_cache_s']:.2f} s (goal cold < 3 s); "
            f"without the shipped kernels {v['cold_cache_no_shipped_s']:.2f} s, of which JIT compilation "
            f"{v['jit_compile_no_shipped_s']:.2f} s"
        )
    print(f"import sympy (the machine's speed): {data['import_sympy_s']:.2f} s")
    print(f"-> {path}")
    return data


def _print(results: dict, user: dict, loaded: dict) -> None:
    print(f"{'command':<50} {'wall':>8} {'user CPU':>9}  heavy modules imported")
    for name, t in results.items():
        print(f"{name:<50} {t * 1000:5.0f} ms {user[name] * 1000:6.0f} ms  {', '.join(loaded[name]) or '-'}")


if __name__ == "__main__":
    cli = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    cli.add_argument("--repeat", type=int, default=5, help="interleaved rounds (default 5)")
    cli.add_argument("--no-kernels", action="store_true", help="only the commands, not the kernels' first use")
    opts = cli.parse_args()
    main(opts.repeat, kernels=not opts.no_kernels)
