"""famsec solver: exact value iteration on tabular tasks (SPEC section 5)."""

from __future__ import annotations

from .solver import (
    FACTORED_KIND,
    METHODS,
    NotConvergedWarning,
    ValueIterationPolicy,
    ValueIterationSolver,
    stopping_threshold,
)

__all__ = ["ValueIterationSolver", "ValueIterationPolicy", "NotConvergedWarning",
           "FACTORED_KIND", "METHODS", "stopping_threshold"]
