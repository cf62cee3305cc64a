"""One simulated episode (its reward, length, outcome and optionally its trace) and where
an episode may start from (:class:`EpisodeStart`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np

from ..errors import ParameterError
from .jsonable import to_jsonable

__all__ = ["EpisodeRecord", "EpisodeStart"]


def _belief(values: Any) -> np.ndarray | None:
    if values is None:
        return None
    arr = np.array(values, dtype=np.float64, copy=True)
    arr.setflags(write=False)
    return arr


def _check_belief(_: Any, __: Any, b: np.ndarray | None) -> None:
    if b is None:
        return
    if b.ndim != 1 or b.size == 0 or not np.all(np.isfinite(b)) or np.any(b < 0) \
            or abs(float(b.sum()) - 1.0) > 1e-9:
        raise ParameterError(f"episode start belief {b.tolist()!r} is not a distribution; "
                         "expected a 1-d array of probabilities >= 0 that sum to 1")


def _check_steps(_: Any, __: Any, steps: int) -> None:
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ParameterError(f"episode start steps {steps!r} is not a count; expected an "
                         "integer >= 0")


def _same_belief(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is b
    return bool(np.array_equal(a, b))


@attrs.frozen
class EpisodeStart:
    """Where episodes begin: ``state``, after ``steps`` steps already taken, with the
    agent's ``belief`` (None: the policy's own start).

    An episode from a start draws no initial state (the world stream's first draw is the
    first observation's), may take ``max_steps - steps`` more steps, and counts its
    reward and discounted return from the start (weight 1 on its first step); the
    outcome label sees the total step count. When ``belief`` is given the policy's
    :meth:`~famsec_core.components.Policy.start` receives it after ``reset``.
    """

    state: Any
    steps: int = attrs.field(default=0, validator=_check_steps)
    belief: np.ndarray | None = attrs.field(default=None, converter=_belief,
                                            validator=_check_belief, hash=False,
                                            eq=attrs.cmp_using(eq=_same_belief))

    def to_json(self) -> dict[str, Any]:
        return {"state": to_jsonable(self.state), "steps": int(self.steps),
                "belief": None if self.belief is None else self.belief.tolist()}


#: The record fields of partially observed episodes (left out of JSON when None).
_PARTIAL_FIELDS = ("observations", "beliefs")


@attrs.frozen
class EpisodeRecord:
    """One simulated episode: its total reward, length, outcome and (optionally) trace.

    ``outcome`` is the task's label (``exit``, ``caught``, ``timeout`` for the VIP
    escort). ``states``, ``actions`` and ``rewards`` are per step when recorded;
    ``decisions`` holds a solver's per-decision statistics (e.g. MCTS root Q values and
    visit counts) when asked for. On a partially observed task a recorded episode also
    holds ``observations`` (one per state, as ``states``: the initial observation, then
    one after each step, None after a step that ended the episode) and, when the policy
    exposes one, ``beliefs`` (per step: the belief it acted on, as a tuple of floats).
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
    observations: tuple[Any, ...] | None = None
    beliefs: tuple[Any, ...] | None = None

    def to_json(self) -> dict[str, Any]:
        """The record as JSON; ``observations`` and ``beliefs`` only when present, so a
        fully observed episode's JSON is the same as before they existed."""
        data = attrs.asdict(self, recurse=False)
        for name in _PARTIAL_FIELDS:
            if data[name] is None:
                del data[name]
        return to_jsonable(data)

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
            observations=_deep_tuple(data.get("observations")),
            beliefs=_deep_tuple(data.get("beliefs")),
        )


def _deep_tuple(x: Any) -> Any:
    """JSON lists back to tuples, nested ones too (an observation ``(u, (0, 1))``)."""
    return tuple(_deep_tuple(v) for v in x) if isinstance(x, list) else x
