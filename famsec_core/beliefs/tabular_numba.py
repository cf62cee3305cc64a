"""The compiled exact belief of a tabular task whose whole state is hidden (numba).

Import this module only from compiled code paths (it imports numba);
:mod:`famsec_core.beliefs.tabular` calls it, and compiled solvers call the kernels from
their own loops, so every path computes the same floating-point belief. Sums run in
state order, left to right from 0.0.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["tabular_start_kernel", "tabular_update_kernel"]


@numba.njit(cache=True)
def tabular_start_kernel(prior: np.ndarray, allowed: np.ndarray, terminal: np.ndarray,
                         out: np.ndarray) -> int:
    """``prior`` restricted to the allowed, non-terminal states, normalised, into ``out``;
    returns the number of states with positive mass (0: nothing was written but zeros)."""
    n = prior.shape[0]
    total = 0.0
    for s in range(n):
        w = prior[s] if allowed[s] and not terminal[s] else 0.0
        out[s] = w
        total += w
    if not total > 0.0:
        return 0
    count = 0
    for s in range(n):
        out[s] /= total
        if out[s] > 0.0:
            count += 1
    return count


@numba.njit(cache=True)
def tabular_update_kernel(belief: np.ndarray, action: int, observation: int, n_actions: int,
                          row_ptr: np.ndarray, next_state: np.ndarray, prob: np.ndarray,
                          terminal: np.ndarray, obs_prob: np.ndarray, out: np.ndarray
                          ) -> tuple[int, float]:
    """Write the belief after ``action`` and ``observation`` into ``out``; return (status
    code of :class:`~famsec_core.beliefs.result.BeliefStatus`, log evidence)."""
    n = belief.shape[0]
    pred = np.zeros(n)
    for s in range(n):
        b = belief[s]
        if b == 0.0 or terminal[s]:
            continue
        r = s * n_actions + action
        for j in range(row_ptr[r], row_ptr[r + 1]):
            pred[next_state[j]] += b * prob[j]
    total = 0.0
    for s in range(n):
        w = 0.0
        if not terminal[s]:
            w = pred[s] * obs_prob[action, s, observation]
        out[s] = w
        total += w
    if total > 0.0:
        for s in range(n):
            out[s] /= total
        return 0, math.log(total)
    restricted = 0.0
    alive = 0
    for s in range(n):
        if not terminal[s]:
            restricted += pred[s]
            alive += 1
    if restricted > 0.0:
        for s in range(n):
            out[s] = 0.0 if terminal[s] else pred[s] / restricted
        return 1, -math.inf
    for s in range(n):
        out[s] = 0.0 if terminal[s] else 1.0 / alive
    return 2, -math.inf
