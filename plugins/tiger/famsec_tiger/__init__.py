"""famsec task: Tiger (Kaelbling, Littman and Cassandra 1998), a tiny POMDP with exact values.

The model, its tabular export and its observation model are described in docs/tiger.md.
"""

from __future__ import annotations

from .task import (
    ACTIONS,
    LISTEN,
    OBSERVATIONS,
    OPEN_LEFT,
    OPEN_RIGHT,
    PARAMS,
    STATES,
    TigerTask,
)

__all__ = ["TigerTask", "PARAMS", "STATES", "ACTIONS", "OBSERVATIONS", "LISTEN", "OPEN_LEFT",
           "OPEN_RIGHT"]
