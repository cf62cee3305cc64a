"""famsec mission: all five FaMSeC factors for one VIP-escort mission.

- :func:`assess_mission`: a command, a candidate solver, a trusted solver or surrogate,
  observed transitions and a history store -> one
  :class:`~famsec_core.SelfConfidenceReport` with x_I, x_M, x_Q, x_O and x_P (each
  factor without evidence left out, with a note);
- :func:`configure_task`: the task a command asks for (the interpreter's profile, then
  explicit parameters);
- observed transitions, their JSON Lines file and simulated fields are the core's
  (:mod:`famsec_core.observations`);
- the ``famsec mission`` command (:mod:`famsec_mission.cli`).
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "mission": ("DEFAULT_INTERPRETER", "DEFAULT_TASK", "MissionTask", "assess_mission",
                "build_factors", "configure_task"),
}

__all__ = [
    "assess_mission", "configure_task", "build_factors", "MissionTask", "DEFAULT_TASK",
    "DEFAULT_INTERPRETER",
]


def __getattr__(name: str) -> Any:
    # Loaded on first use, so that loading the plugin (every famsec command does) does
    # not import the model-validity and past-performance plugins and scipy.
    for module, names in _EXPORTS.items():
        if name in names:
            return getattr(importlib.import_module(f"{__name__}.{module}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
