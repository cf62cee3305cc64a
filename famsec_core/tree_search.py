"""Pieces shared by the Python tree searches (the MCTS and POMCP plugins' generic paths).

The Python twins of :mod:`famsec_core.tree_search_numba`, statement for statement (the
same draws in the same order, the same floating-point expressions), so a generic search
and its compiled kernel decide alike on a tabular task:

- :func:`argmax_q`: the highest Q, ties to the lowest action (strict ``>`` from the first);
- :func:`random_rollout`: at most ``steps`` uniformly random steps of ``task.step`` from
  ``state``, stopping at a terminal state; per step one ``rng.random()`` for the action
  (``int(u * A)``, ``A - 1`` if it rounds up to ``A``), then whatever ``task.step`` draws;
  the value ``sum_t discount^t r_t``, accumulated left to right from 0.0;
- :func:`decision_stats`: what a policy's ``last_decision()`` reports of one search;
- :func:`back_up`: the returns ``g = r + discount * g'`` along a path of (node, action,
  reward), innermost first from the leaf's value, each adding one visit to N(h) and
  N(h, a) and moving Q(h, a) to the running mean ``Q += (g - Q) / N(h, a)``.

The tree policies and the trees stay with each search (module docstring of
:mod:`famsec_core.tree_search_numba`).
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .values import FrozenMapping

if TYPE_CHECKING:
    from .components import Task

__all__ = ["argmax_q", "random_rollout", "back_up", "decision_stats"]


def argmax_q(q: Sequence[float]) -> int:
    """The highest Q, ties to the lowest action."""
    best, best_q = 0, q[0]
    for a in range(1, len(q)):
        if q[a] > best_q:
            best_q, best = q[a], a
    return best


def random_rollout(task: Task, state: Hashable, steps: int, n_actions: int, discount: float,
                   rng: np.random.Generator) -> tuple[float, int]:
    """``(value, transitions)`` of a uniformly random rollout of at most ``steps`` steps of
    ``task`` from ``state`` (module docstring: the draws and the value)."""
    value, disc, n = 0.0, 1.0, 0
    for _ in range(steps):
        if task.is_terminal(state):
            break
        a = int(rng.random() * n_actions)
        if a >= n_actions:
            a = n_actions - 1
        state, r, _ = task.step(state, a, rng)
        n += 1
        value += disc * float(r)
        disc *= discount
    return value, n


def back_up(path: Sequence[tuple[int, int, float]], leaf: float, discount: float,
            total: list[int], visits: list[list[int]], q: list[list[float]]) -> None:
    """Back ``leaf`` up ``path`` (``(node, action, reward)`` from the root) into the
    per-node rows ``total``, ``visits`` and ``q`` (module docstring)."""
    g = leaf
    for nd, a, r in reversed(path):
        g = r + discount * g
        total[nd] += 1
        visits[nd][a] += 1
        q[nd][a] += (g - q[nd][a]) / visits[nd][a]


def decision_stats(action: int, q: Any, visits: Any, tree_size: int, steps: int,
                   entropy: float | None = None) -> FrozenMapping:
    """The statistics of one decision: the action, the root's Q and visit counts per
    action, the tree's size (nodes, the root included), the transitions the search
    sampled (tree and rollout steps) and, for a search from a belief, the belief's entropy
    (nats)."""
    stats: dict[str, Any] = {
        "action": int(action),
        "q": tuple(float(x) for x in q),
        "visits": tuple(int(x) for x in visits),
        "tree_size": int(tree_size),
        "steps": int(steps),
    }
    if entropy is not None:
        stats["entropy"] = float(entropy)
    return FrozenMapping(stats)
