"""``python -m symride``: the command line."""

import sys

from ._entry import run

sys.exit(run())
