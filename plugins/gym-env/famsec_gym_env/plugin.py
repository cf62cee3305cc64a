"""famsec plugin entry point: registers the ``gym-env`` task."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .task import GymEnvTask

__all__ = ["famsec_register_tasks"]


@hookimpl
def famsec_register_tasks(registry: Registrar) -> None:
    registry.add(GymEnvTask)
