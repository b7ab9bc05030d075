"""Seeds of symride's random generators: one check for every command and function that takes one.

numpy's ``default_rng`` takes any non-negative integer, but scipy's seeded
searches (``differential_evolution``) and legacy generators take seeds below
``2**32`` only, so symride accepts integers from 0 to ``2**32 - 1``
(:data:`MAX_SEED`) everywhere, and refuses booleans, floats and negatives
with that range in the message, before any work.
"""

from __future__ import annotations

from .errors import SymrideError

__all__ = ["SeedError", "check_seed", "MAX_SEED"]

#: the largest seed accepted (numpy's legacy generators and scipy take seeds below 2**32)
MAX_SEED = 2**32 - 1


class SeedError(SymrideError, ValueError):
    """A seed outside 0 .. :data:`MAX_SEED`, or not an integer."""


def check_seed(seed, what: str = "seed") -> int:
    """*seed* as an int, when it is an integer from 0 to :data:`MAX_SEED`.

    Raises
    ------
    SeedError
        Naming *what* (``"--seed"``), the valid range and what was given.

    Examples
    --------
    >>> check_seed(7)
    7
    >>> check_seed(-1)
    Traceback (most recent call last):
    ...
    symride._random.SeedError: seed must be an integer from 0 to 4294967295 (2**32 - 1), got -1
    """
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise SeedError(f"{what} must be an integer from 0 to {MAX_SEED} (2**32 - 1), got {str(seed)[:40]}")
    return int(seed)
