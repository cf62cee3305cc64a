"""famsec solver: exact value iteration on tabular tasks (Puterman 1994's
sup-norm stopping rule)."""

from __future__ import annotations

from .pomdp import ClairvoyantSolver, QmdpPolicy, QmdpSolver
from .solver import (
    METHODS,
    NotConvergedWarning,
    ValueIterationPolicy,
    ValueIterationSolver,
    stopping_threshold,
)

__all__ = ["ValueIterationSolver", "ValueIterationPolicy", "NotConvergedWarning",
           "METHODS", "stopping_threshold", "QmdpSolver", "QmdpPolicy", "ClairvoyantSolver"]
