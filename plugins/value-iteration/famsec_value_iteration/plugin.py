"""famsec plugin entry point: registers the ``value-iteration`` solver."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl

from .solver import ValueIterationSolver

__all__ = ["famsec_register_solvers"]


@hookimpl
def famsec_register_solvers(registry: Any) -> None:
    registry.add(ValueIterationSolver)
