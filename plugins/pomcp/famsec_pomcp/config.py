"""The resolved search settings, the observation kinds and the per-decision statistics.

Here, not in :mod:`.kernels`, so that the Python path and plugin loading import no numba
(global ints are compile-time constants in the kernels).
"""

from __future__ import annotations

from typing import Any

import attrs

from famsec_core.values import FrozenMapping

__all__ = ["OBS_STATE", "OBS_TABULAR", "OBS_SENSORS", "SearchConfig", "decision_stats"]

#: How the compiled search observes a step (the history's observation code):
#: the next state itself (a fully observed task);
OBS_STATE = 0
#: one draw and the inverse CDF over ``O[a, s', .]`` (a TabularObservationModel);
OBS_TABULAR = 1
#: the observed part u' and one draw per sensor in ascending order (a sensor field).
OBS_SENSORS = 2


@attrs.frozen
class SearchConfig:
    """The POMCP parameters a policy searches with."""

    depth: int
    iterations: int
    exploration: float


def decision_stats(action: int, q: Any, visits: Any, tree_size: int, steps: int,
                   entropy: float) -> FrozenMapping:
    """The statistics of one decision: root Q and N(h, a) per action, the tree's size
    (history nodes, the root included), the transitions the search sampled (tree and
    rollout steps) and the entropy of the belief it started from (nats)."""
    return FrozenMapping({
        "action": int(action),
        "q": tuple(float(x) for x in q),
        "visits": tuple(int(x) for x in visits),
        "tree_size": int(tree_size),
        "steps": int(steps),
        "entropy": float(entropy),
    })
