"""famsec plugin entry point: registers the ``tiger`` task."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .task import TigerTask

__all__ = ["famsec_register_tasks"]


@hookimpl
def famsec_register_tasks(registry: Registrar) -> None:
    registry.add(TigerTask)
