"""attrs field converters of the frozen values: sequences kept as typed tuples.

Named functions rather than ``converter=tuple`` so type checkers see what each field
accepts (``tuple`` as a converter leaves its element type unknown).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

__all__ = ["float_tuple", "str_tuple", "item_tuple", "int64_array", "float64_array", "bool_array"]


def float_tuple(values: Any) -> tuple[float, ...]:
    """``values`` (any array-like) flattened to a tuple of Python floats."""
    return tuple(float(v) for v in np.asarray(values, dtype=float).ravel())


def str_tuple(values: Iterable[str]) -> tuple[str, ...]:
    """``values`` as a tuple, in order (names, labels)."""
    return tuple(values)


def item_tuple(values: Iterable[Any]) -> tuple[Any, ...]:
    """``values`` as a tuple, in order (records, results, transitions)."""
    return tuple(values)


def _readonly(values: Any, dtype: Any) -> np.ndarray:
    # No copy of an array that is already contiguous and of ``dtype`` (large transition
    # tables stay single): that array itself is made read-only. Compiled kernels rely on
    # the contiguity.
    arr = np.ascontiguousarray(values, dtype=dtype)
    arr.setflags(write=False)
    return arr


def int64_array(values: Any) -> np.ndarray:
    """``values`` as a C-contiguous, read-only int64 array (the tabular export's indices)."""
    return _readonly(values, np.int64)


def float64_array(values: Any) -> np.ndarray:
    """``values`` as a C-contiguous, read-only float64 array (probabilities, rewards)."""
    return _readonly(values, np.float64)


def bool_array(values: Any) -> np.ndarray:
    """``values`` as a C-contiguous, read-only boolean array (terminal masks)."""
    return _readonly(values, np.bool_)
