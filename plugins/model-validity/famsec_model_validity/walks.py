"""Random-action walks on a tabular model, vectorised: observed transitions for testing x_M.

:func:`random_action_walks` runs ``reps`` independent walks in lockstep on any
:class:`~famsec_core.TabularMDP`: each step draws a uniform action, then one
``rng.random()`` per walk and the inverse CDF over the row's transitions in stored order
(the tabular sampling convention, by the core's compiled row sampler); a walk that
reaches a terminal state restarts from the initial state. The result holds state
indices, so it scores in bulk with
:meth:`~famsec_core.TabularTransitionModel.surprise_parts_indices`.
"""

from __future__ import annotations

import numpy as np

from famsec_core import ParameterError, TabularMDP

__all__ = ["random_action_walks"]


def random_action_walks(mdp: TabularMDP, reps: int, length: int, rng: np.random.Generator
                        ) -> np.ndarray:
    """``(reps, length, 3)`` integer array of (state, action, next state) indices.

    The walks step in lockstep: step ``i`` draws a vector of ``reps`` actions, then a
    vector of ``reps`` uniforms, each inverted over its walk's row by the core's compiled
    row sampler (:func:`famsec_core.tabular_numba.sample_transitions`).
    """
    from famsec_core.tabular_numba import cumulative_rows, sample_transitions

    if reps < 1 or length < 1:
        raise ParameterError(f"reps and length must be >= 1, got {reps} and {length}")
    m = mdp.n_actions
    cdf = cumulative_rows(mdp.row_ptr, mdp.prob)
    out = np.empty((reps, length, 3), dtype=np.int64)
    s = np.full(reps, mdp.initial_state, dtype=np.int64)
    for i in range(length):
        a = rng.integers(m, size=reps)
        k = sample_transitions(mdp.row_ptr, cdf, s * m + a, rng.random(reps))
        s2 = mdp.next_state[k]
        out[:, i, 0], out[:, i, 1], out[:, i, 2] = s, a, s2
        s = np.where(mdp.terminal[s2], mdp.initial_state, s2)
    return out
