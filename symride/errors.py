"""The exception hierarchy of symride.

Every error symride raises for bad input derives from :class:`SymrideError`
and from the builtin that best describes it, so ``except ValueError`` keeps
working for callers that do not know symride.

Validation collects every problem it finds and raises once; the individual
problems are kept in the ``problems`` attribute.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = [
    "SymrideError",
    "ModelError",
    "ModelFileError",
    "UnsafeExpressionError",
    "ModelNotFoundError",
    "ParameterError",
    "UnknownParameterError",
    "NumericModelError",
    "NotAvailableError",
    "LinearizationError",
    "OutputFileError",
    "ForceLawError",
]

#: the message of an error lists at most this many problems (``problems`` keeps all)
MAX_PROBLEMS_SHOWN = 40


class SymrideError(Exception):
    """Base class of all symride errors.

    Parameters
    ----------
    problems : str or iterable of str
        One message, or several problems found together.
    """

    def __init__(self, problems: str | Iterable[str]):
        if isinstance(problems, str):
            problems = [problems]
        self.problems: list[str] = list(problems)
        if len(self.problems) == 1:
            message = self.problems[0]
        else:
            shown = self.problems[:MAX_PROBLEMS_SHOWN]
            message = f"{len(self.problems)} problems:\n" + "\n".join(f"  - {p}" for p in shown)
            if len(self.problems) > len(shown):
                message += f"\n  ... and {len(self.problems) - len(shown)} more"
        super().__init__(message)


class ModelError(SymrideError, ValueError):
    """A model definition is invalid (unknown symbol, non-linear kinematics...)."""


class ModelFileError(ModelError):
    """A model file cannot be read: each problem names the file and line."""


class UnsafeExpressionError(ModelFileError):
    """An expression uses a construct the restricted parser refuses (calls, attributes...)."""


class ModelNotFoundError(SymrideError, LookupError):
    """No bundled model or model file of that name exists."""


class ParameterError(SymrideError, ValueError):
    """A parameter value or name is invalid (unknown name, NaN, non-positive mass...)."""


class UnknownParameterError(ParameterError, TypeError):
    """A parameter name the model does not have (also a TypeError: an unknown keyword)."""


class NumericModelError(SymrideError, ValueError):
    """The numeric model for a parameter set is unusable (singular mass matrix...)."""


class NotAvailableError(SymrideError, NotImplementedError):
    """A capability is not available (yet) in this version of symride."""


class LinearizationError(SymrideError, ValueError):
    """Invalid input to a linearization or a harmonic excitation (amplitude, frequency, input or output names)."""


class ForceLawError(SymrideError, ValueError):
    """A force law that cannot be used: an unknown kind, a kind without numeric physics, a law class or
    law data (a measured table, an air spring's volume) that is invalid."""


class OutputFileError(SymrideError, OSError):
    """An output path cannot be written as asked (a device, a folder, a dangling or foreign link...)."""
