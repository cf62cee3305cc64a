"""famsec plugin entry point: registers the ``vip-escort`` and ``vip-escort-sensors`` tasks."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .sensors_task import VipEscortSensorsTask
from .task import VipEscortTask

__all__ = ["famsec_register_tasks"]


@hookimpl
def famsec_register_tasks(registry: Registrar) -> None:
    registry.add(VipEscortTask)
    registry.add(VipEscortSensorsTask)
