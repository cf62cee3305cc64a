"""What a surrogate adds to a predicted reward distribution: its own uncertainty, domain."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs

from ..errors import EvidenceError

__all__ = ["SurrogateEstimate"]


def _sd(_instance: Any, attribute: Any, value: Any) -> None:
    if not (isinstance(value, float) and math.isfinite(value) and value >= 0):
        raise EvidenceError(f"surrogate estimate {attribute.name} = {value!r}; expected a "
                            "finite number >= 0")


def _as_float(value: Any) -> Any:
    """``value`` as a float when it is a number; anything else is left for :func:`_sd`."""
    if isinstance(value, bool):
        return value
    try:
        return float(value)
    except (TypeError, ValueError):
        return value


@attrs.frozen
class SurrogateEstimate:
    """How a surrogate predicted one reward distribution (its mean and std).

    ``mean_sd`` and ``std_sd`` are the surrogate's standard deviations about the predicted
    mean and std; ``in_domain`` is False when the query lay outside its training domain,
    ``reasons`` then says why. ``surrogate`` names the surrogate ("" when unnamed).
    """

    mean_sd: float = attrs.field(converter=_as_float, validator=_sd)
    std_sd: float = attrs.field(converter=_as_float, validator=_sd)
    in_domain: bool = attrs.field(default=True, converter=bool)
    reasons: str = ""
    surrogate: str = ""

    def to_json(self) -> dict[str, Any]:
        return attrs.asdict(self)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> SurrogateEstimate:
        return cls(data["mean_sd"], data["std_sd"], data.get("in_domain", True),
                   str(data.get("reasons") or ""), str(data.get("surrogate") or ""))
