"""A confidence interval and how it was made."""

from __future__ import annotations

from typing import Any

import attrs

from ..errors import EvidenceError

__all__ = ["Interval"]


@attrs.frozen
class Interval:
    """A confidence interval ``[low, high]`` at level ``level`` and how it was made."""

    low: float
    high: float
    level: float = 0.95
    method: str = "bootstrap"

    def __attrs_post_init__(self) -> None:
        if not 0.0 < self.level < 1.0:
            raise EvidenceError(f"interval level {self.level!r} must be in (0, 1)")
        if self.low > self.high:
            raise EvidenceError(f"interval low {self.low!r} is above high {self.high!r}")

    def __contains__(self, x: float) -> bool:
        return self.low <= x <= self.high

    def to_json(self) -> dict[str, Any]:
        return attrs.asdict(self)
