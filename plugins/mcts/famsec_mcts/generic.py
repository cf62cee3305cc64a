"""The generic path: the same search in Python over any task's generative ``step``.

It mirrors :mod:`famsec_mcts.kernels` statement for statement -- the same UCB
conventions, the same floating-point expressions and the same random draws in the same
order -- so on a tabular task whose ``step`` samples by one ``rng.random()`` and inverse
CDF over its tabular row order, both paths make identical decisions.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from typing import Any

import numpy as np

from famsec_core import Policy, Task
from famsec_core.tree_search import argmax_q, back_up, random_rollout

from .config import Leaf, SearchConfig, decision_stats

__all__ = ["GenericTree", "GenericPolicy"]


class GenericTree:
    """A state-keyed tree: a dict from state to node, and per-node rows of N and Q."""

    def __init__(self, n_actions: int) -> None:
        self.n_actions = n_actions
        self.node_of: dict[Hashable, int] = {}
        self.total: list[int] = []
        self.visits: list[list[int]] = []
        self.q: list[list[float]] = []

    def clear(self) -> None:
        self.node_of.clear()
        self.total.clear()
        self.visits.clear()
        self.q.clear()

    def __len__(self) -> int:
        return len(self.total)

    def insert(self, state: Hashable) -> int:
        k = len(self.total)
        self.node_of[state] = k
        self.total.append(0)
        self.visits.append([0] * self.n_actions)
        self.q.append([0.0] * self.n_actions)
        return k


def _select(tree: GenericTree, node: int, c: float) -> int:
    # MCTS.jl's conventions (plain Q while N(s) <= 1 or c = 0), not POMCP's (untried
    # actions first), so the selection is each search's own.
    q, visits, sn = tree.q[node], tree.visits[node], tree.total[node]
    if c == 0.0 or sn <= 1:
        return argmax_q(q)
    for a, n in enumerate(visits):
        if n == 0:
            return a
    log_sn = math.log(sn)
    best, best_u = 0, -math.inf
    for a in range(len(q)):
        u = q[a] + c * math.sqrt(log_sn / visits[a])
        if u > best_u:
            best_u, best = u, a
    return best


class GenericPolicy(Policy):
    """MCTS on any :class:`~famsec_core.Task`, stepping it through ``task.step``."""

    def __init__(self, task: Task, config: SearchConfig, leaf: Leaf) -> None:
        self.task = task
        self.config = config
        self.leaf = leaf
        self.n_actions = int(task.n_actions)
        self.discount = float(task.discount)
        self.tree = GenericTree(self.n_actions)
        self._last: Mapping[str, Any] | None = None
        self._steps = 0  # transitions sampled by the last search (tree and rollout)
        mdp = task.tabular() if leaf.mode == "values" and leaf.function is None else None
        self._encode = mdp.encode if mdp is not None else None

    # -- leaf estimates -------------------------------------------------------------------
    def _rollout(self, state: Hashable, steps: int, rng: np.random.Generator) -> float:
        value, n = random_rollout(self.task, state, steps, self.n_actions, self.discount, rng)
        self._steps += n
        return value

    def _estimate(self, state: Hashable, steps: int, rng: np.random.Generator) -> float:
        mode = self.leaf.mode
        if mode == "rollout":
            return self._rollout(state, steps, rng)
        if mode == "zero" or self.task.is_terminal(state):
            return 0.0
        if self.leaf.function is not None:
            return float(self.leaf.function(state))
        assert self.leaf.values is not None and self._encode is not None
        return float(self.leaf.values[int(self._encode(state))])

    # -- search ---------------------------------------------------------------------------
    def search(self, root_state: Hashable, rng: np.random.Generator) -> int:
        """Run the configured simulations from ``root_state``; return the root node."""
        task, tree, cfg, discount = self.task, self.tree, self.config, self.discount
        c = cfg.exploration
        root = tree.node_of.get(root_state)
        if root is None:
            root = tree.insert(root_state)
        self._steps = 0
        if task.is_terminal(root_state):
            return root
        for _ in range(cfg.iterations):
            path: list[tuple[int, int, float]] = []
            node, state, left, leaf = root, root_state, cfg.depth, 0.0
            while left > 0 and not task.is_terminal(state):
                a = _select(tree, node, c)
                nxt, r, _ = task.step(state, a, rng)
                path.append((node, a, float(r)))
                child = tree.node_of.get(nxt)
                if child is None:
                    tree.insert(nxt)
                    leaf = self._estimate(nxt, left - 1, rng)
                    break
                node, state, left = child, nxt, left - 1
            self._steps += len(path)
            back_up(path, leaf, discount, tree.total, tree.visits, tree.q)
        return root

    def act(self, state: Hashable, rng: np.random.Generator) -> int:
        if not self.config.reuse_tree:
            self.tree.clear()
        root = self.search(state, rng)
        a = argmax_q(self.tree.q[root])
        self._last = decision_stats(a, self.tree.q[root], self.tree.visits[root],
                                    len(self.tree), self._steps)
        return a

    def reset(self) -> None:
        self.tree.clear()
        self._last = None

    def last_decision(self) -> Mapping[str, Any] | None:
        return self._last

    def info(self) -> Mapping[str, Any]:
        return {"backend": "python", "leaf": self.leaf.mode}
