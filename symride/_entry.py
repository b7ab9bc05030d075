"""The console entry (``symride``, ``python -m symride``): the command line without the interpreter's teardown.

When a command has finished, Python would free every module, SymPy's caches and numba's compiled code one
object at a time before the process ends: 0.1 s after ``symride show``, 0.35-0.45 s after a command that
compiled the nonlinear kernels (measured), longer than many commands themselves.  By then the command's
work is done: its files are written and closed (atomically), its worker processes joined.  So
:func:`run` records the exit status and the last exit handler ends the process with it: the other exit
handlers (``atexit``: multiprocessing's, logging's, temporary folders') have run, the standard streams are
flushed, and ``os._exit`` skips only the teardown.

:func:`symride.cli.main` itself (what the tests and the Python API call) exits normally.
"""

from __future__ import annotations

import atexit
import os
import sys

__all__ = ["run"]

_status: list[int] = []


def _end_now() -> None:
    """The last exit handler: flush the standard streams and end the process with the command's status."""
    if not _status:
        return  # run() did not finish (an uncaught exception): the normal exit
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe or stream: nothing more can be said on it
            pass
    os._exit(_status[0])


# Registered before the command's imports register theirs: handlers run last-registered first, so this
# one runs after all of them.
atexit.register(_end_now)

from .cli import main  # noqa: E402  (deliberately after the registration above)


def run() -> int:
    """Run the command line (:func:`symride.cli.main`) and return its exit status; the process then ends
    without the interpreter's teardown (see the module notes)."""
    try:
        status = main()
    except SystemExit as exc:  # argparse: --help, --version, a usage error
        if exc.code is None or isinstance(exc.code, int):
            _status.append(exc.code or 0)
        raise
    _status.append(status)
    return status
