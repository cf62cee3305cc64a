"""The resolved search settings and the per-decision statistics both paths report."""

from __future__ import annotations

from collections.abc import Callable, Hashable

import attrs
import numpy as np

from famsec_core.tree_search import decision_stats

__all__ = ["LEAF_CODES", "LEAF_ROLLOUT", "LEAF_VALUES", "LEAF_ZERO", "Leaf", "SearchConfig",
           "decision_stats"]

#: Leaf estimator codes of the compiled kernels (here, not in :mod:`.kernels`, so that
#: the Python path and plugin loading import no numba).
LEAF_ROLLOUT = 0
LEAF_ZERO = 1
LEAF_VALUES = 2
#: Leaf estimator mode -> its code in the compiled kernels.
LEAF_CODES = {"rollout": LEAF_ROLLOUT, "zero": LEAF_ZERO, "values": LEAF_VALUES}


@attrs.frozen(eq=False)
class Leaf:
    """How a newly added state is valued.

    ``mode`` is ``"rollout"``, ``"zero"`` or ``"values"``. For ``"values"``, ``values``
    holds V(s) per tabular state index (compiled path and tabular tasks) and/or
    ``function`` maps a task state to V(s) (generic path). Terminal states are worth 0.
    """

    mode: str
    values: np.ndarray | None = None
    function: Callable[[Hashable], float] | None = None

    @property
    def code(self) -> int:
        return LEAF_CODES[self.mode]


@attrs.frozen
class SearchConfig:
    """The MCTS parameters a policy searches with."""

    depth: int
    iterations: int
    exploration: float
    reuse_tree: bool
