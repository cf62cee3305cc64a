"""Exact finite-horizon values of a small tabular POMDP by enumerating its belief tree.

A reference for planners on partially observable tabular tasks (Tiger): for a
:class:`~famsec_core.tabular.TabularMDP` whose state is hidden, observed through a
:class:`~famsec_core.tabular_observations.TabularObservationModel`, the optimal expected
discounted reward of the next ``H`` steps from belief ``b`` is::

    V_0(b) = 0
    V_H(b) = max_a [ sum_s b(s) R(s, a)
                     + d * sum_o P(o | b, a) V_{H-1}(b'_{a,o}) ]

with ``R(s, a)`` the expected reward, ``P(o | b, a) = sum_s' [s' alive] O[a, s', o]
sum_s P(s' | s, a) b(s)`` and ``b'_{a,o}`` the Bayes update (a step into a terminal state
ends the episode: nothing follows it). The tree has ``(|A| |O|)^H`` leaves, so keep ``H``
small.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..tabular import TabularMDP
from ..tabular_observations import TabularObservationModel

__all__ = ["finite_horizon_values"]


def finite_horizon_values(mdp: TabularMDP, model: TabularObservationModel, belief: Any,
                          horizon: int) -> np.ndarray:
    """``Q_H(b, a)`` for every action: the value of taking ``a`` first, then acting
    optimally for the remaining ``horizon - 1`` steps (``V_H(b)`` is their maximum)."""
    b = np.asarray(belief, dtype=np.float64)
    reward = mdp.expected_reward()
    dense = np.zeros((mdp.n_actions, mdp.n_states, mdp.n_states))
    rows = np.repeat(np.arange(mdp.n_states * mdp.n_actions), np.diff(mdp.row_ptr))
    s, a = np.divmod(rows, mdp.n_actions)
    np.add.at(dense, (a, s, mdp.next_state), mdp.prob)
    alive = ~mdp.terminal
    gamma = float(mdp.discount)
    probs = model.probabilities

    def q_values(b: np.ndarray, h: int) -> np.ndarray:
        out = np.empty(mdp.n_actions)
        for act in range(mdp.n_actions):
            value = float(b @ reward[:, act])
            if h > 1:
                pred = (b @ dense[act]) * alive
                for o in range(model.n_observations):
                    w = pred * probs[act, :, o]
                    p_o = float(w.sum())
                    if p_o > 0.0:
                        value += gamma * p_o * float(q_values(w / p_o, h - 1).max())
            out[act] = value
        return out

    if horizon < 1:
        return np.zeros(mdp.n_actions)
    return q_values(b, int(horizon))
