"""Plugin entry point: registers the ``pomcp`` solver."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .solver import POMCPSolver

__all__ = ["famsec_register_solvers"]


@hookimpl
def famsec_register_solvers(registry: Registrar) -> None:
    registry.add(POMCPSolver)
