"""famsec solver: Monte-Carlo tree search (UCT) with MCTS.jl vanilla semantics, compiled with numba.

The search semantics, parameters and the compiled design are described in docs/mcts.md.
"""

from __future__ import annotations

from .config import Leaf, SearchConfig
from .params import LEAF_NAMES, PARAMS
from .solver import MCTSSolver

__all__ = ["MCTSSolver", "PARAMS", "LEAF_NAMES", "Leaf", "SearchConfig"]
