"""The build hook: a wheel carries the package's numba kernels compiled (``symride/_kernelcache``).

Everything else is declared in pyproject.toml.  ``build_py`` copies the package into the build folder as
usual, then runs ``tools/kernel_cache.py`` on that copy, so the compiled kernels are build products of the
wheel, never files in the repository.  They are numba cache files for one numba, one CPython minor version
and one platform, so a wheel that carries them is tagged for that Python and platform (``cp311-none-
linux_x86_64``), not ``py3-none-any``.

``SYMRIDE_BUILD_KERNELS`` chooses: ``auto`` (default) builds them on x86-64 and, when the build fails,
warns and makes a wheel without them (the kernels then compile on first use, into the per-user cache);
``require`` fails the build instead; ``0``, ``off``, ``no`` or ``false`` skips them.  An editable install
never has them (nothing is built: the kernels compile on first use).
"""

from __future__ import annotations

import os
import platform
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.bdist_wheel import bdist_wheel
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
#: the environment variable choosing whether a wheel carries compiled kernels (module notes)
SWITCH = "SYMRIDE_BUILD_KERNELS"
_OFF = ("0", "off", "no", "false")
_CHOICES = ("auto", "require", "", *_OFF)


def _kernels_wanted() -> bool:
    """Whether this build compiles the kernels: not switched off, on an x86-64 machine (their CPU level's)."""
    value = os.environ.get(SWITCH, "auto").strip().lower()
    if value not in _CHOICES:
        raise SystemExit(f"{SWITCH}={value!r} is not one of auto, require, 0, off, no, false")
    return value not in _OFF and platform.machine().lower() in ("x86_64", "amd64")


class BuildPyWithKernels(build_py):
    """``build_py``, then the compiled kernels into the built package (not for an editable install)."""

    def run(self) -> None:
        super().run()
        target = Path(self.build_lib) / "symride" / "_kernelcache"
        shutil.rmtree(target, ignore_errors=True)  # a previous build's kernels never reach this wheel
        if getattr(self, "editable_mode", False) or not _kernels_wanted():
            return
        command = [
            sys.executable,
            str(HERE / "tools" / "kernel_cache.py"),
            "--package",
            self.build_lib,
            "--out",
            str(target),
        ]
        self.announce(f"compiling the shipped kernels: {' '.join(command)}", level=2)
        try:
            subprocess.run(command, check=True, cwd=HERE)
        except (OSError, subprocess.CalledProcessError) as exc:
            if os.environ.get(SWITCH, "").strip().lower() == "require":
                raise SystemExit(f"symride: building the shipped kernels failed ({exc})") from exc
            print(
                f"symride: WARNING: building the shipped kernels failed ({exc}); the wheel has none (the "
                "kernels compile on first use)",
                file=sys.stderr,
            )


class PlatformWheel(bdist_wheel):
    """A wheel with compiled kernels is tagged for this CPython and platform (pure otherwise)."""

    def finalize_options(self) -> None:
        super().finalize_options()
        if _kernels_wanted():
            self.root_is_pure = False

    def get_tag(self) -> tuple[str, str, str]:
        python, abi, plat = super().get_tag()
        return (python, "none", plat) if not self.root_is_pure else (python, abi, plat)


setup(cmdclass={"build_py": BuildPyWithKernels, "bdist_wheel": PlatformWheel})
