"""Random-action walks on a tabular model, vectorised: observed transitions for testing x_M.

:func:`random_action_walks` runs ``reps`` independent walks in lockstep on any
:class:`~famsec_core.TabularMDP`: each step draws a uniform action, then one
``rng.random()`` per walk and the inverse CDF over the row's transitions in stored order
(the tabular sampling convention); a walk that reaches a terminal state restarts from
the initial state. The result holds state indices, so it scores in bulk with
:meth:`~famsec_core.TabularTransitionModel.surprise_parts_indices`.
"""

from __future__ import annotations

import numpy as np

from famsec_core import ParameterError, TabularMDP

__all__ = ["random_action_walks"]


def random_action_walks(mdp: TabularMDP, reps: int, length: int, rng: np.random.Generator
                        ) -> np.ndarray:
    """``(reps, length, 3)`` integer array of (state, action, next state) indices.

    The walks step in lockstep: the draw of step ``i`` is a vector of ``reps`` uniforms,
    located by a binary search of ``row + u`` in ``row + cumulative probability`` (a
    row's transitions are contiguous, so this is the inverse CDF within each row).
    """
    if reps < 1 or length < 1:
        raise ParameterError(f"reps and length must be >= 1, got {reps} and {length}")
    ptr, m = mdp.row_ptr, mdp.n_actions
    counts = np.diff(ptr)
    rows_of = np.repeat(np.arange(mdp.n_states * m), counts)
    starts = np.repeat(ptr[:-1], counts)
    cum = np.cumsum(mdp.prob)
    base = np.concatenate(([0.0], cum))[starts]  # cumulative mass before each row
    key = rows_of + (cum - base)
    out = np.empty((reps, length, 3), dtype=np.int64)
    s = np.full(reps, mdp.initial_state, dtype=np.int64)
    for i in range(length):
        a = rng.integers(m, size=reps)
        row = s * m + a
        k = np.searchsorted(key, row + rng.random(reps), side="right")
        k = np.clip(k, ptr[row], ptr[row + 1] - 1)  # rounding at a row's ends
        s2 = mdp.next_state[k]
        out[:, i, 0], out[:, i, 1], out[:, i, 2] = s, a, s2
        s = np.where(mdp.terminal[s2], mdp.initial_state, s2)
    return out
