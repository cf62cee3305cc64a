"""famsec solver: exact value iteration on tabular tasks (SPEC section 5)."""

from __future__ import annotations

from .solver import (
    METHODS,
    NotConvergedWarning,
    ValueIterationPolicy,
    ValueIterationSolver,
    stopping_threshold,
)

__all__ = ["ValueIterationSolver", "ValueIterationPolicy", "NotConvergedWarning",
           "METHODS", "stopping_threshold"]
