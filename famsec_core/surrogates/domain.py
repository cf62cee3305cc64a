"""A surrogate's training domain: per-feature training ranges with a relative tolerance."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np

from ..converters import float_tuple, str_tuple

__all__ = ["FeatureDomain"]


@attrs.frozen
class FeatureDomain:
    """The training range of each feature and the relative tolerance around it.

    A query is inside when every feature lies in ``[low - tol * w, high + tol * w]``
    with ``w = high - low``; for a feature that was constant in training,
    ``w = max(|value|, 1)``, so e.g. another network size is outside.
    """

    names: tuple[str, ...] = attrs.field(converter=str_tuple)
    low: tuple[float, ...] = attrs.field(converter=float_tuple)
    high: tuple[float, ...] = attrs.field(converter=float_tuple)
    tolerance: float = attrs.field(converter=float)

    @classmethod
    def from_data(cls, names: Sequence[str], X: np.ndarray, tolerance: float
                  ) -> FeatureDomain:
        return cls(tuple(names), X.min(axis=0), X.max(axis=0), tolerance)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        low, high = np.array(self.low), np.array(self.high)
        width = high - low
        width = np.where(width > 0, width, np.maximum(np.abs(low), 1.0))
        return low - self.tolerance * width, high + self.tolerance * width

    def check(self, X: np.ndarray) -> tuple[np.ndarray, list[list[str]]]:
        """Per row: inside or not, and a reason for each feature outside its range."""
        lo, hi = self.bounds()
        outside = (lo > X) | (hi < X)
        reasons: list[list[str]] = []
        for row, flags in zip(X, outside, strict=True):
            reasons.append([
                f"{self.names[j]} = {row[j]:.6g} is outside the training range "
                f"[{self.low[j]:.6g}, {self.high[j]:.6g}] (tolerance "
                f"{self.tolerance:g} of the range)" for j in np.flatnonzero(flags)])
        return np.asarray(~outside.any(axis=1)), reasons

    def to_json(self) -> dict[str, Any]:
        return {"names": list(self.names), "low": list(self.low), "high": list(self.high),
                "tolerance": self.tolerance}
