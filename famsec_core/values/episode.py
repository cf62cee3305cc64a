"""One simulated episode: its reward, length, outcome and (optionally) its trace."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs

from .jsonable import to_jsonable

__all__ = ["EpisodeRecord"]


@attrs.frozen
class EpisodeRecord:
    """One simulated episode: its total reward, length, outcome and (optionally) trace.

    ``outcome`` is the task's label (``exit``, ``caught``, ``timeout`` for the VIP
    escort). ``states``, ``actions`` and ``rewards`` are per step when recorded;
    ``decisions`` holds a solver's per-decision statistics (e.g. MCTS root Q values and
    visit counts) when asked for.
    """

    index: int
    reward: float
    discounted_return: float
    steps: int
    outcome: str
    states: tuple[Any, ...] | None = None
    actions: tuple[int, ...] | None = None
    rewards: tuple[float, ...] | None = None
    decisions: tuple[Mapping[str, Any], ...] | None = None

    def to_json(self) -> dict[str, Any]:
        return to_jsonable(attrs.asdict(self, recurse=False))

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> EpisodeRecord:
        def tup(x: Any) -> Any:
            if x is None:
                return None
            return tuple(tuple(v) if isinstance(v, list) else v for v in x)

        return cls(
            index=int(data["index"]), reward=float(data["reward"]),
            discounted_return=float(data["discounted_return"]), steps=int(data["steps"]),
            outcome=str(data["outcome"]), states=tup(data.get("states")),
            actions=tup(data.get("actions")), rewards=tup(data.get("rewards")),
            decisions=tuple(data["decisions"]) if data.get("decisions") is not None else None,
        )
