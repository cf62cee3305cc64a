"""numba pieces shared by the compiled tree searches (MCTS, POMCP): the random rollout and
the backup.

Import this module only from compiled code paths (it imports numba). Both are inlined into
the caller's search loop (``inline="always"``) and keep its random stream in registers:
the PCG64 words ``(hi, lo, inc_hi, inc_lo)`` of :func:`famsec_core.pcg64_numba.
next_double_from_words` go in and the advanced ``(hi, lo)`` come out.

- :func:`random_rollout`: at most ``steps`` uniformly random steps of a
  :class:`~famsec_core.TabularMDP` (rows' running sums ``cdf``,
  :func:`famsec_core.tabular_numba.cumulative_rows`) from ``state``, stopping at a
  terminal state; per step one draw for the action (``int(u * A)``, ``A - 1`` if ``u * A``
  rounds up to ``A``), then one for the transition
  (:func:`famsec_core.tabular_numba.sample_transition`). Its value is
  ``sum_t discount^t r_t``, accumulated left to right from 0.0.
- :func:`back_up`: the returns ``g = r + discount * g'`` along a path of (node, action,
  reward), innermost first from the leaf's value, each adding one visit to N(h) and
  N(h, a) and moving Q(h, a) to the running mean ``Q += (g - Q) / N(h, a)``.

The tree policies themselves stay with each search: MCTS follows MCTS.jl (plain Q while
N(s) <= 1), POMCP tries untried actions first; their trees differ too (a transposition
table of states, a hash table of histories).
"""

from __future__ import annotations

import numba
import numpy as np

from .pcg64_numba import next_double_from_words
from .tabular_numba import sample_transition

__all__ = ["random_rollout", "back_up"]

#: Index cast: every index in a search is >= 0, and unsigned indices spare numba its
#: negative-index wraparound.
_ix = np.uint64


@numba.njit(cache=True, inline="always")
def random_rollout(hi: np.uint64, lo: np.uint64, inc_hi: np.uint64, inc_lo: np.uint64,
                   row_ptr: np.ndarray, next_state: np.ndarray, cdf: np.ndarray,
                   reward: np.ndarray, terminal: np.ndarray, n_actions: int,
                   discount: float, state: int, steps: int
                   ) -> tuple[np.uint64, np.uint64, float, int]:
    """``(hi, lo, value, transitions)`` of a uniformly random rollout of at most ``steps``
    steps from ``state`` (module docstring: the draws and the value)."""
    value = 0.0
    n = 0
    disc = 1.0
    x = state
    while n < steps and not terminal[_ix(x)]:
        hi, lo, u = next_double_from_words(hi, lo, inc_hi, inc_lo)
        b = int(u * n_actions)
        if b >= n_actions:
            b = n_actions - 1
        hi, lo, u = next_double_from_words(hi, lo, inc_hi, inc_lo)
        j = sample_transition(row_ptr, cdf, x * n_actions + b, u)
        value += disc * reward[_ix(j)]
        n += 1
        disc *= discount
        x = next_state[_ix(j)]
    return hi, lo, value, n


@numba.njit(cache=True, inline="always")
def back_up(path_node: np.ndarray, path_act: np.ndarray, path_rew: np.ndarray, length: int,
            leaf: float, discount: float, n_actions: int, total: np.ndarray,
            visits: np.ndarray, q: np.ndarray) -> None:
    """Back ``leaf`` up the first ``length`` entries of the path (module docstring)."""
    g = leaf
    for i in range(length - 1, -1, -1):
        g = path_rew[_ix(i)] + discount * g
        nd = path_node[_ix(i)]
        idx = nd * n_actions + path_act[_ix(i)]
        total[_ix(nd)] += 1
        visits[_ix(idx)] += 1.0
        q[_ix(idx)] += (g - q[_ix(idx)]) / visits[_ix(idx)]
