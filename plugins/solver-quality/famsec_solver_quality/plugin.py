"""famsec plugin entry point: registers the x_Q factors of this package."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .empirical import EmpiricalSolverQualityFactor
from .solver_quality import SolverQualityFactor

__all__ = ["FACTORS", "famsec_register_factors"]

#: Every factor this plugin provides, in registration order.
FACTORS = (SolverQualityFactor, EmpiricalSolverQualityFactor)


@hookimpl
def famsec_register_factors(registry: Registrar) -> None:
    """Register solver-quality and solver-quality-empirical (x_Q)."""
    for factor in FACTORS:
        registry.add(factor)
