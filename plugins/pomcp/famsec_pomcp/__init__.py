"""famsec solver: POMCP (Silver and Veness 2010), compiled with numba.

The algorithm, its conventions, the order of its random draws and the checks on Tiger
are described in docs/pomcp.md.
"""

from __future__ import annotations

from .config import SearchConfig
from .params import PARAMS
from .solver import POMCPSolver

__all__ = ["POMCPSolver", "PARAMS", "SearchConfig"]
