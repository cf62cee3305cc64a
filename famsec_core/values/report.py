"""The self-confidence report: the factors for one task and solver."""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import attrs

from ..converters import item_tuple
from .factor_kinds import FACTOR_KINDS
from .factor_result import FactorResult
from .flag import Flag, flag_tuple
from .frozen import frozen_mapping
from .jsonable import to_jsonable

__all__ = ["SelfConfidenceReport"]


def _percent(level: float) -> str:
    """``0.95`` -> ``"95%"``, ``0.975`` -> ``"97.5%"`` (at most 4 significant digits)."""
    return f"{level * 100:.4g}%"


@attrs.frozen
class SelfConfidenceReport:
    """The factors for one task and solver: prints as a table, serialises to JSON.

    ``notes`` say how the factors were computed; ``flags`` are warnings about the whole
    assessment (e.g. ``out-of-domain``: the task lies outside a surrogate's training
    domain), printed after the notes as ``warning: <message>``.
    """

    task: Mapping[str, Any] = attrs.field(converter=frozen_mapping)
    solver: Mapping[str, Any] = attrs.field(converter=frozen_mapping)
    factors: tuple[FactorResult, ...] = attrs.field(converter=item_tuple)
    notes: tuple[str, ...] = ()
    flags: tuple[Flag, ...] = attrs.field(default=(), converter=flag_tuple)

    def __getitem__(self, key: str) -> FactorResult:
        """The result for a factor kind (``"x_Q"``) or implementation name."""
        for f in self.factors:
            if key in (f.kind, f.factor):
                return f
        raise KeyError(f"no factor {key!r} in this report; it has "
                       + ", ".join(f.kind for f in self.factors))

    def __contains__(self, key: object) -> bool:
        return any(key in (f.kind, f.factor) for f in self.factors)

    def has_flag(self, code: str) -> bool:
        """Whether the report or any of its factors carries a flag with ``code``."""
        return (any(f.code == code for f in self.flags)
                or any(r.has_flag(code) for r in self.factors))

    def table(self) -> str:
        """A fixed-width table: kind, implementation, value, interval, label, flags.

        The interval column's header names the level when all intervals share one
        (``90% interval``); with several levels each cell names its own. Each flag shows
        its message.
        """
        order = {k: i for i, k in enumerate(FACTOR_KINDS)}
        levels = {f.interval.level for f in self.factors if f.interval is not None}
        shared = len(levels) == 1
        header = f"{_percent(next(iter(levels)))} interval" if shared else "interval"
        rows = [("factor", "implementation", "value", header, "label")]
        for f in sorted(self.factors, key=lambda f: order[f.kind]):
            iv = "-"
            if f.interval is not None:
                iv = f"[{f.interval.low:.3f}, {f.interval.high:.3f}]"
                if not shared:
                    iv = f"{_percent(f.interval.level)} {iv}"
            messages = "; ".join(flag.message for flag in f.flags)
            label = f.label + (f"  ({messages})" if f.flags else "")
            rows.append((f.kind, f.factor, f"{f.value:.3f}", iv, label))
        widths = [max(len(r[i]) for r in rows) for i in range(4)]
        lines = ["  ".join(c.ljust(w) for c, w in zip(r[:4], widths, strict=True)) + "  " + r[4]
                 for r in rows]
        lines.insert(1, "-" * min(max(len(x) for x in lines), 100))
        head = f"task: {self.task.get('name', '?')}   solver: {self.solver.get('name', '?')}"
        warnings = [f"warning: {flag.message}" for flag in self.flags]
        return "\n".join([head, *lines, *self.notes, *warnings])

    def __str__(self) -> str:
        return self.table()

    def to_json(self) -> dict[str, Any]:
        return {"task": to_jsonable(self.task), "solver": to_jsonable(self.solver),
                "factors": [f.to_json() for f in self.factors], "notes": list(self.notes),
                "flags": [f.to_json() for f in self.flags]}

    def dumps(self, **kwargs: Any) -> str:
        return json.dumps(self.to_json(), **kwargs)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> SelfConfidenceReport:
        return cls(task=data["task"], solver=data["solver"],
                   factors=tuple(FactorResult.from_json(f) for f in data["factors"]),
                   notes=tuple(data.get("notes") or ()),
                   flags=tuple(Flag.from_json(f) for f in data.get("flags") or ()))
