"""The generic path: POMCP in Python over any task's ``step`` and ``observe``.

It mirrors :mod:`famsec_pomcp.kernels` statement for statement -- the same UCB1
conventions, the same floating-point expressions and the same draws in the same order --
so on a tabular task whose ``step`` and ``observe`` draw by the tabular conventions both
paths make identical decisions.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from typing import Any

import numpy as np

from famsec_core import Policy, Task
from famsec_core.tree_search import argmax_q, back_up, random_rollout

from .beliefs import BeliefTracker
from .config import SearchConfig, decision_stats

__all__ = ["BeliefPolicy", "GenericPolicy", "HistoryTree"]


class BeliefPolicy(Policy):
    """A policy that keeps a belief from what it observes and searches from it.

    ``act(observation, rng)``: at an episode's first decision the tracker starts from the
    initial observation (or from the belief given by :meth:`start`); later it updates with
    the policy's own previous action and the new observation. Then :meth:`decide`.
    """

    def __init__(self, task: Task, config: SearchConfig, tracker: BeliefTracker) -> None:
        self.task = task
        self.config = config
        self.tracker = tracker
        self.n_actions = int(task.n_actions)
        self.discount = float(task.discount)
        self.fully_observed = bool(getattr(task, "fully_observed", True))
        self._first = True
        self._given = False
        self._action = -1
        self._last: Mapping[str, Any] | None = None

    def act(self, observation: Hashable, rng: np.random.Generator) -> int:
        if self._first:
            if self._given:
                self.tracker.resume(observation)
            else:
                self.tracker.start(observation, rng)
            self._first = False
        else:
            self.tracker.update(self._action, observation, rng)
        a = self.decide(observation, rng)
        self._action = a
        return a

    def decide(self, observation: Hashable, rng: np.random.Generator) -> int:
        raise NotImplementedError

    def reset(self) -> None:
        self._first = True
        self._given = False
        self._action = -1
        self._last = None

    def start(self, belief: Any) -> None:
        """Begin the episode from ``belief`` (after :meth:`reset`): the first decision
        searches from it without updating."""
        self.tracker.set(belief)
        self._given = True

    def belief(self) -> np.ndarray | None:
        return self.tracker.array()

    def last_decision(self) -> Mapping[str, Any] | None:
        return self._last


class HistoryTree:
    """History nodes: N(h), N(h, a), Q(h, a) per node, children keyed by (node, a, o)."""

    def __init__(self, n_actions: int) -> None:
        self.n_actions = n_actions
        self.children: dict[tuple[int, int, Hashable], int] = {}
        self.total: list[int] = []
        self.visits: list[list[int]] = []
        self.q: list[list[float]] = []

    def clear(self) -> None:
        self.children.clear()
        self.total.clear()
        self.visits.clear()
        self.q.clear()

    def __len__(self) -> int:
        return len(self.total)

    def add(self) -> int:
        k = len(self.total)
        self.total.append(0)
        self.visits.append([0] * self.n_actions)
        self.q.append([0.0] * self.n_actions)
        return k


def select(tree: HistoryTree, node: int, c: float) -> int:
    """UCB1: the lowest untried action, else the highest Q + c sqrt(ln N(h) / N(h, a))
    (plain Q with c = 0), ties to the lowest. Not MCTS's selection (MCTS.jl's plain Q
    while N(s) <= 1), so each search keeps its own."""
    q, visits = tree.q[node], tree.visits[node]
    for a, n in enumerate(visits):
        if n == 0:
            return a
    if c == 0.0:
        return argmax_q(q)
    log_n = math.log(tree.total[node])
    best, best_u = 0, -math.inf
    for a in range(len(q)):
        u = q[a] + c * math.sqrt(log_n / visits[a])
        if u > best_u:
            best_u, best = u, a
    return best


class GenericPolicy(BeliefPolicy):
    """POMCP on any :class:`~famsec_core.Task`, simulating with ``step`` and ``observe``."""

    def __init__(self, task: Task, config: SearchConfig, tracker: BeliefTracker) -> None:
        super().__init__(task, config, tracker)
        self.tree = HistoryTree(self.n_actions)
        self._steps = 0

    def _observe(self, state: Hashable, action: int, nxt: Hashable,
                 rng: np.random.Generator) -> Hashable:
        if self.fully_observed:
            return nxt
        return self.task.observe(state, action, nxt, rng)  # type: ignore[attr-defined]

    def _rollout(self, state: Hashable, steps: int, rng: np.random.Generator) -> float:
        value, n = random_rollout(self.task, state, steps, self.n_actions, self.discount, rng)
        self._steps += n
        return value

    def search(self, rng: np.random.Generator) -> None:
        """Run the configured simulations from the tracker's belief; the root is node 0."""
        task, tree, cfg, discount = self.task, self.tree, self.config, self.discount
        c = cfg.exploration
        tree.clear()
        tree.add()
        self._steps = 0
        for _ in range(cfg.iterations):
            state = self.tracker.sample_root(rng)
            path: list[tuple[int, int, float]] = []
            node, left, leaf = 0, cfg.depth, 0.0
            while left > 0 and not task.is_terminal(state):
                a = select(tree, node, c)
                nxt, r, terminal = task.step(state, a, rng)
                self._steps += 1
                path.append((node, a, float(r)))
                if terminal:
                    break
                o = self._observe(state, a, nxt, rng)
                left -= 1
                child = tree.children.get((node, a, o))
                if child is not None:
                    node, state = child, nxt
                    continue
                tree.children[(node, a, o)] = tree.add()
                leaf = self._rollout(nxt, left, rng)
                break
            back_up(path, leaf, discount, tree.total, tree.visits, tree.q)

    def decide(self, observation: Hashable, rng: np.random.Generator) -> int:
        entropy = self.tracker.entropy()
        self.search(rng)
        a = argmax_q(self.tree.q[0])
        self._last = decision_stats(a, self.tree.q[0], self.tree.visits[0], len(self.tree),
                                    self._steps, entropy)
        return a

    def reset(self) -> None:
        super().reset()
        self.tree.clear()

    def info(self) -> Mapping[str, Any]:
        return {"backend": "python", "belief": type(self.tracker).__name__}
