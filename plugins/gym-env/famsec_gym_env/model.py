"""A Gymnasium environment's published model (``env.unwrapped.P``) as a TabularMDP.

The toy-text environments (FrozenLake, CliffWalking, Taxi) publish
``P[state][action] = [(prob, next_state, reward, terminated), ...]``. The export keeps each
row's transitions in Gymnasium's order, so one ``rng.random()`` and the inverse CDF over
the row (famsec's sampling convention) picks what Gymnasium's own ``step`` picks from
the same draw. A state is terminal when a transition into it terminates the episode;
terminal states absorb (a probability-1 self loop with reward 0).
Only states reachable from the start states are searched for termination.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from famsec_core import TabularMDP

__all__ = ["Transitions", "terminal_states", "export"]

#: ``P[state][action]``: the rows Gymnasium publishes.
Transitions = Mapping[int, Mapping[int, Sequence[tuple[float, int, float, bool]]]]


def terminal_states(P: Transitions, n_states: int, starts: Sequence[int]) -> np.ndarray:
    """The mask of states a terminating transition lands in.

    Only the states reachable from ``starts`` count (Taxi publishes rows for states no
    episode reaches, e.g. a passenger already at the destination). Raises ``ValueError``
    when termination is not a property of the state alone there (one transition into a
    state terminates the episode and another into it does not).
    """
    ends = np.zeros(n_states, dtype=bool)
    goes_on = np.zeros(n_states, dtype=bool)
    seen = np.zeros(n_states, dtype=bool)
    seen[list(starts)] = True
    todo = [int(s) for s in starts]
    while todo:
        s = todo.pop()
        for row in P[s].values():
            for prob, nxt, _reward, done in row:
                if prob <= 0:
                    continue
                nxt = int(nxt)
                (ends if done else goes_on)[nxt] = True
                if not done and not seen[nxt]:
                    seen[nxt] = True
                    todo.append(nxt)
    mixed = np.flatnonzero(ends & goes_on)
    if mixed.size:
        raise ValueError(f"a transition into state {int(mixed[0])} terminates the episode and "
                         f"another does not; famsec needs termination to depend on the state")
    return ends


def export(P: Transitions, n_states: int, n_actions: int, initial_state: int,
           discount: float, terminal: np.ndarray,
           initial_distribution: np.ndarray | None = None) -> TabularMDP:
    """The TabularMDP of ``P``, rows in Gymnasium's stored order (terminal rows absorb),
    starting in ``initial_state`` or from ``initial_distribution``."""
    ptr = [0]
    nxt: list[int] = []
    prob: list[float] = []
    reward: list[float] = []
    for s in range(n_states):
        for a in range(n_actions):
            if terminal[s]:
                nxt.append(s)
                prob.append(1.0)
                reward.append(0.0)
            else:
                for p, ns, r, _done in P[s][a]:
                    nxt.append(int(ns))
                    prob.append(float(p))
                    reward.append(float(r))
            ptr.append(len(nxt))
    return TabularMDP(n_states=n_states, n_actions=n_actions, row_ptr=ptr, next_state=nxt,
                      prob=prob, reward=reward, terminal=terminal,
                      initial_state=initial_state, discount=discount, decode=int,
                      encode=_encode, initial_distribution=initial_distribution)


def _encode(state: Any) -> int:
    return int(state)
