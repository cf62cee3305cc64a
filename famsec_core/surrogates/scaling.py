"""Per-column standardisation of a surrogate's inputs and targets."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np

from ..converters import float_tuple

__all__ = ["Standardizer"]


@attrs.frozen
class Standardizer:
    """Per-column ``z = (x - loc) / scale``; a constant column gets scale 1 (z = 0)."""

    loc: tuple[float, ...] = attrs.field(converter=float_tuple)
    scale: tuple[float, ...] = attrs.field(converter=float_tuple)

    def __attrs_post_init__(self) -> None:
        if not self.loc or len(self.loc) != len(self.scale):
            raise ValueError(f"{len(self.loc)} locations and {len(self.scale)} scales, not "
                             "one of each per column (at least one column)")
        for i, v in enumerate(self.loc):
            if not math.isfinite(v):
                raise ValueError(f"loc[{i}] is {v!r}, not a finite number")
        for i, v in enumerate(self.scale):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"scale[{i}] is {v!r}, not a finite number > 0")

    @classmethod
    def fit(cls, values: np.ndarray) -> Standardizer:
        arr = np.asarray(values, dtype=float)
        arr = arr[:, None] if arr.ndim == 1 else arr
        loc = arr.mean(axis=0)
        scale = arr.std(axis=0)
        tiny = scale <= 1e-12 * np.maximum(np.abs(loc), 1.0)
        scale = np.where(tiny, 1.0, scale)
        return cls(loc, scale)

    def transform(self, values: np.ndarray) -> np.ndarray:
        return (np.asarray(values, dtype=float) - np.array(self.loc)) / np.array(self.scale)

    def inverse(self, z: np.ndarray) -> np.ndarray:
        return np.asarray(z, dtype=float) * np.array(self.scale) + np.array(self.loc)

    def to_json(self) -> dict[str, list[float]]:
        return {"loc": list(self.loc), "scale": list(self.scale)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Standardizer:
        return cls(data["loc"], data["scale"])
