"""attrs field converters of the frozen values: sequences kept as typed tuples.

Named functions rather than ``converter=tuple`` so type checkers see what each field
accepts (``tuple`` as a converter leaves its element type unknown).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

__all__ = ["float_tuple", "str_tuple"]


def float_tuple(values: Any) -> tuple[float, ...]:
    """``values`` (any array-like) flattened to a tuple of Python floats."""
    return tuple(float(v) for v in np.asarray(values, dtype=float).ravel())


def str_tuple(values: Iterable[str]) -> tuple[str, ...]:
    """``values`` as a tuple, in order (names, labels)."""
    return tuple(values)
