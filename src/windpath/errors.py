"""The exceptions windpath raises for problems a user can fix.

Every user-facing error is a :class:`WindpathError`; the command line turns it into one line
on stderr and exit status 2.  Anything else escaping the library is a bug.
"""

from __future__ import annotations

import math

__all__ = ["WindpathError", "InvalidParameterError", "UnreachableGoalError", "DataError", "OutputError", "require_positive"]


class WindpathError(Exception):
    """Base class: a problem with the user's input, with a message saying what to change."""


class InvalidParameterError(WindpathError, ValueError):
    """A number or option is out of range, of the wrong shape, or inconsistent with another."""


class UnreachableGoalError(WindpathError):
    """No policy or path reaches the goal under the given wind, vehicle and objective."""


class DataError(WindpathError):
    """An input file is missing, unreadable, or does not hold what windpath needs."""


class OutputError(WindpathError):
    """An output file or folder cannot be written where the user asked."""


def require_positive(name: str, value) -> float:
    """``value`` as a float, or an :class:`InvalidParameterError` naming ``name`` unless finite and > 0."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{name} must be a positive number, got {value!r}") from None
    if not (math.isfinite(number) and number > 0):
        raise InvalidParameterError(f"{name} must be a positive number, got {number}")
    return number
