"""Plugin entry point: registers the ``mcts`` solver."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl

from .solver import MCTSSolver

__all__ = ["famsec_register_solvers"]


@hookimpl
def famsec_register_solvers(registry: Any) -> None:
    registry.add(MCTSSolver)
