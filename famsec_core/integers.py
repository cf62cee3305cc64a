"""Checking integer arguments (seeds, counts, indices): one rule and one wording.

An integer is an ``int`` or a numpy integer, never a ``bool`` (``True`` is not a count) and
never a float, even an integral one. The error names the argument, its value and what is
allowed, e.g. ``seed -1 must be an integer >= 0``.
"""

from __future__ import annotations

import numpy as np

from .errors import FamsecError, ParameterError

__all__ = ["check_integer", "allowed_integers", "MAX_EPISODES"]

#: Upper bound on the episodes of one run (or seeds of an episode seed list): a run keeps
#: every episode's columns in memory (some tens of bytes each), so far larger counts are
#: typing slips that would only end in a memory error. The engine checks its runs against
#: it (``famsec_core.engine.MAX_EPISODES`` is this one) and so do adaptive episode counts,
#: which do not import the engine.
MAX_EPISODES = 10**9


def allowed_integers(low: int | None = 0, high: int | None = None) -> str:
    """What :func:`check_integer` allows, in words: ``an integer >= 1``,
    ``an integer from 1 to 9``, ``an integer <= 9`` or ``an integer``."""
    if low is not None and high is not None:
        return f"an integer from {low} to {high}"
    if low is not None:
        return f"an integer >= {low}"
    if high is not None:
        return f"an integer <= {high}"
    return "an integer"


def check_integer(value: object, what: str, low: int | None = 0, high: int | None = None, *,
                  reason: str = "", error: type[FamsecError] = ParameterError) -> int:
    """``value`` as an ``int``, or raise ``error`` unless it is an integer in [low, high].

    ``low`` and ``high`` are inclusive; ``None`` leaves that side open (the default is
    ``low = 0``: a seed or a count). ``what`` names the value in the message (``"seed"``,
    ``"--workers"``, ``"field simulation transitions"``); ``reason``, if given, is added
    in parentheses (why the bound is what it is).
    """
    allowed = allowed_integers(low, high)
    why = f" ({reason})" if reason else ""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise error(f"{what} {value!r} must be {allowed}{why}")
    number = int(value)
    if (low is not None and number < low) or (high is not None and number > high):
        raise error(f"{what} {value!r} must be {allowed}{why}")
    return number
