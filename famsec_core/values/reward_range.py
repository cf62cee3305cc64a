"""The global reward range r = r_H - r_L that scales x_Q (Israelsen et al. 2018, 4.2)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import attrs
import numpy as np

from ..errors import EvidenceError

if TYPE_CHECKING:
    from .distribution import RewardDistribution

__all__ = ["RewardRange"]


@attrs.frozen
class RewardRange:
    """The global reward range ``r = high - low`` that scales x_Q (the paper's r_H - r_L)."""

    low: float = attrs.field(converter=float)
    high: float = attrs.field(converter=float)
    source: str = "given"

    def __attrs_post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high)):
            raise EvidenceError(
                f"reward range ({self.low}, {self.high}) must be finite numbers")
        if self.low >= self.high:
            raise EvidenceError(
                f"reward range low {self.low} must be below high {self.high} (LO < HI)")

    @property
    def width(self) -> float:
        return self.high - self.low

    @classmethod
    def spanning(cls, *distributions: RewardDistribution, source: str = "sweep") -> RewardRange:
        """The min and max over all samples of ``distributions`` (the authors' rule)."""
        samples = [d.samples for d in distributions if d.samples is not None]
        if not samples:
            raise EvidenceError("a spanning reward range needs distributions with samples")
        allv = np.concatenate(samples)
        return cls(float(allv.min()), float(allv.max()), source=source)

    def to_json(self) -> dict[str, Any]:
        return {"low": self.low, "high": self.high, "source": self.source}
