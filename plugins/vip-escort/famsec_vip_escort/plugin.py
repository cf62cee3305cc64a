"""famsec plugin entry point: registers the ``vip-escort`` task."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl

from .task import VipEscortTask

__all__ = ["famsec_register_tasks"]


@hookimpl
def famsec_register_tasks(registry: Any) -> None:
    registry.add(VipEscortTask)
