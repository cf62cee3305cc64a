"""famsec solver: exact value iteration on tabular tasks (SPEC section 5)."""

from __future__ import annotations

from .solver import (
    FACTORED_KIND,
    METHODS,
    ValueIterationPolicy,
    ValueIterationSolver,
    stopping_threshold,
)

__all__ = ["ValueIterationSolver", "ValueIterationPolicy", "FACTORED_KIND", "METHODS",
           "stopping_threshold"]
