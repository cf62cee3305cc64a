"""famsec plugin entry point: registers the ``value-iteration``, ``qmdp`` and
``clairvoyant`` solvers."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .pomdp import ClairvoyantSolver, QmdpSolver
from .solver import ValueIterationSolver

__all__ = ["famsec_register_solvers"]


@hookimpl
def famsec_register_solvers(registry: Registrar) -> None:
    registry.add(ValueIterationSolver)
    registry.add(QmdpSolver)
    registry.add(ClairvoyantSolver)
