"""The resolved search settings, the observation kinds and the per-decision statistics.

Here, not in :mod:`.kernels`, so that the Python path and plugin loading import no numba
(global ints are compile-time constants in the kernels).
"""

from __future__ import annotations

import attrs

from famsec_core.tree_search import decision_stats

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
