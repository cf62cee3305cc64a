"""famsec mission: all five FaMSeC factors for one VIP-escort mission.

- :func:`assess_mission`: a command, a candidate solver, a trusted solver or surrogate,
  observed transitions and a history store -> one
  :class:`~famsec_core.SelfConfidenceReport` with x_I, x_M, x_Q, x_O and x_P (each
  factor without evidence left out, with a note);
- :func:`configure_task`: the task a command asks for (the interpreter's profile, then
  explicit parameters);
- :class:`Observations`, :func:`read_observations`, :func:`write_observations`: observed
  transitions and their JSON Lines file; :class:`FieldSimulation` and
  :func:`simulate_observations`: simulated field observations from a world that differs
  from the model;
- the ``famsec mission`` command (:mod:`famsec_mission.cli`).
"""

from __future__ import annotations

from .mission import (
    DEFAULT_INTERPRETER,
    DEFAULT_TASK,
    MissionTask,
    assess_mission,
    build_factors,
    configure_task,
)
from .observations import (
    OBSERVATION_STREAM,
    FieldSimulation,
    Observations,
    check_observations,
    read_observations,
    simulate_observations,
    write_observations,
)

__all__ = [
    "assess_mission", "configure_task", "build_factors", "MissionTask", "DEFAULT_TASK",
    "DEFAULT_INTERPRETER", "Observations", "FieldSimulation", "OBSERVATION_STREAM",
    "read_observations", "write_observations", "check_observations", "simulate_observations",
]
