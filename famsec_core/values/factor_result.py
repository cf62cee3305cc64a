"""One factor's value, verbal label, drill-down, interval and flags."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs

from .factor_kinds import FACTOR_KINDS, FACTOR_RANGES
from .flag import Flag, flag_tuple
from .frozen import frozen_mapping
from .interval import Interval
from .jsonable import to_jsonable

__all__ = ["FactorResult"]


@attrs.frozen
class FactorResult:
    """One factor's value with its verbal label and everything that produced it.

    ``inputs`` is the drill-down record (for x_Q: the means, stds, H2, f, q and the
    reward range). ``interval`` is an optional confidence interval. ``flags`` are
    :class:`Flag` warnings that travel into the report (e.g. code ``out-of-domain``: a
    surrogate queried outside its domain).
    """

    factor: str
    kind: str
    value: float
    label: str
    inputs: Mapping[str, Any] = attrs.field(factory=dict, converter=frozen_mapping)
    params: Mapping[str, Any] = attrs.field(factory=dict, converter=frozen_mapping)
    interval: Interval | None = None
    flags: tuple[Flag, ...] = attrs.field(default=(), converter=flag_tuple)

    def __attrs_post_init__(self) -> None:
        if self.kind not in FACTOR_KINDS:
            raise ValueError(f"factor kind {self.kind!r} is not one of {FACTOR_KINDS}")

    @property
    def in_range(self) -> bool:
        """Whether ``value`` lies in the range of its kind (:data:`FACTOR_RANGES`)."""
        return self.value in FACTOR_RANGES[self.kind]

    def has_flag(self, code: str) -> bool:
        """Whether a flag with ``code`` is among :attr:`flags`."""
        return any(f.code == code for f in self.flags)

    def to_json(self) -> dict[str, Any]:
        return {
            "factor": self.factor, "kind": self.kind, "value": to_jsonable(self.value),
            "label": self.label, "interval": self.interval.to_json() if self.interval else None,
            "inputs": to_jsonable(self.inputs), "params": to_jsonable(self.params),
            "flags": [f.to_json() for f in self.flags],
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> FactorResult:
        iv = data.get("interval")
        value = data["value"]
        return cls(
            factor=data["factor"], kind=data["kind"],
            value=float("nan") if value is None else float(value), label=data["label"],
            inputs=data.get("inputs") or {}, params=data.get("params") or {},
            interval=Interval(**iv) if iv else None,
            flags=tuple(Flag.from_json(f) for f in data.get("flags") or ()),
        )
