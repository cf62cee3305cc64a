"""Conversion of numpy values, mappings, tuples and famsec values to plain JSON values."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["to_jsonable"]


def to_jsonable(value: Any, *, arrays: bool = False) -> Any:
    """Recursively turn numpy values, mappings and tuples into JSON-able values.

    ``arrays``: keep numeric numpy arrays (booleans, integers, finite floats) as they
    are, for a writer that encodes them itself (``famsec_core.json_arrays``); a float
    array with NaN or infinities becomes a list as without it (NaN as None, infinities as
    ``"inf"`` and ``"-inf"``).
    """
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v, arrays=arrays) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        if arrays and (value.dtype.kind in "biu" or (value.dtype.kind == "f"
                                                     and bool(np.isfinite(value).all()))):
            return value
        return [to_jsonable(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v, arrays=arrays) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if hasattr(value, "to_json") and callable(value.to_json):
        return value.to_json()
    return value
