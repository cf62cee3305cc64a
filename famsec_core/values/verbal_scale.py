"""A verbal scale: the words a factor value maps to."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs

__all__ = ["VerbalScale"]


@attrs.frozen
class VerbalScale:
    """Maps a factor value to words: the first ``(bound, label)`` with value <= bound.

    ``bounds`` ascend; ``strict`` marks bounds compared with ``<`` rather than ``<=``.
    Values above every bound get ``top``.
    """

    bounds: tuple[float, ...]
    labels: tuple[str, ...]
    top: str
    strict: tuple[bool, ...] = ()

    def __attrs_post_init__(self) -> None:
        if len(self.bounds) != len(self.labels):
            raise ValueError("a verbal scale needs one label per bound")
        if list(self.bounds) != sorted(self.bounds):
            raise ValueError("verbal scale bounds must ascend")
        if self.strict and len(self.strict) != len(self.bounds):
            raise ValueError("a verbal scale's strict flags need one entry per bound")
        if not all(isinstance(t, str) and t for t in (*self.labels, self.top)):
            raise ValueError("verbal scale labels must be non-empty strings")

    def to_json(self) -> dict[str, Any]:
        return {"bounds": list(self.bounds), "labels": list(self.labels), "top": self.top,
                "strict": list(self.strict)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> VerbalScale:
        return cls(tuple(float(b) for b in data["bounds"]), tuple(data["labels"]),
                   data["top"], tuple(bool(t) for t in data.get("strict") or ()))

    def label(self, value: float) -> str:
        if math.isnan(value):
            return "undefined"
        strict = self.strict or (False,) * len(self.bounds)
        for bound, label, lt in zip(self.bounds, self.labels, strict, strict=True):
            if (value < bound) if lt else (value <= bound):
                return label
        return self.top
