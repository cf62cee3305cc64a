"""famsec plugin entry point: registers the ``gym-env`` task and the acting solvers."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .interpreter import FrozenLakeInterpreter
from .policies import RandomSolver, ScriptedSolver
from .task import GymEnvTask

__all__ = ["famsec_register_tasks", "famsec_register_solvers",
           "famsec_register_interpreters"]


@hookimpl
def famsec_register_tasks(registry: Registrar) -> None:
    registry.add(GymEnvTask)


@hookimpl
def famsec_register_solvers(registry: Registrar) -> None:
    registry.add(RandomSolver)
    registry.add(ScriptedSolver)


@hookimpl
def famsec_register_interpreters(registry: Registrar) -> None:
    registry.add(FrozenLakeInterpreter)
