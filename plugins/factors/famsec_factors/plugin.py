"""famsec plugin entry point: registers the x_Q and x_O factors of this package."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl

from .empirical import EmpiricalSolverQualityFactor
from .goa import GoaFactor
from .outcome import UpmLpmFactor
from .solver_quality import SolverQualityFactor

__all__ = ["FACTORS", "famsec_register_factors"]

#: Every factor this plugin provides, in registration order.
FACTORS = (SolverQualityFactor, EmpiricalSolverQualityFactor, UpmLpmFactor, GoaFactor)


@hookimpl
def famsec_register_factors(registry: Any) -> None:
    """Register solver-quality, solver-quality-empirical (x_Q), upm-lpm and goa (x_O)."""
    for factor in FACTORS:
        registry.add(factor)
