"""The exact belief over the whole hidden state of a tabular task (Tiger).

For a :class:`~famsec_core.tabular.TabularMDP` whose state the agent never sees, with a
:class:`~famsec_core.tabular_observations.TabularObservationModel` ``O[a, s', o]``, the
belief is one number per state. After action ``a`` and observation ``o``, the episode
going on::

    b'(s')  ∝  [s' not terminal] * O[a, s', o] * sum_s P(s' | s, a) b(s)

If the normaliser is 0 (the observation is impossible under the model) the belief is the
prediction restricted to the non-terminal states, flagged ``OBSERVATION_IMPOSSIBLE``; if
the prediction puts no mass there either, uniform over them, flagged
``PREDICTION_IMPOSSIBLE`` (:class:`~famsec_core.beliefs.result.BeliefStatus`).

The start: the prior (the export's ``initial_distribution``, or its ``initial_state``)
restricted to the non-terminal states whose initial observation is the one observed.

:meth:`TabularBeliefFilter.update` runs the compiled kernel
(:mod:`famsec_core.beliefs.tabular_numba`), the one compiled solvers call in their loops;
:meth:`TabularBeliefFilter.update_reference` is the formula in numpy with dense matrices.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import EvidenceError, ParameterError
from ..tabular import TabularMDP
from ..tabular_observations import TabularObservationModel
from .result import BeliefStatus, BeliefUpdate, bayes_correct

__all__ = ["TabularBeliefFilter", "belief_entropy"]

#: How far a belief's sum may be from 1, per state.
SUM_TOLERANCE = 1e-9


def belief_entropy(belief: Any) -> float:
    """Shannon entropy ``-sum b log b`` in nats (0 log 0 = 0), summed in state order."""
    h = 0.0
    for b in np.asarray(belief, dtype=np.float64).tolist():
        if b > 0.0:
            h -= b * math.log(b)
    return h


class TabularBeliefFilter:
    """Exact belief updates for ``mdp`` observed through ``model`` (indices 0-based)."""

    def __init__(self, mdp: TabularMDP, model: TabularObservationModel) -> None:
        if not isinstance(mdp, TabularMDP) or not isinstance(model, TabularObservationModel):
            raise ParameterError(f"tabular belief: got {type(mdp).__name__} and "
                                 f"{type(model).__name__}; expected a TabularMDP and a "
                                 "TabularObservationModel")
        model.check_against(mdp.n_states, mdp.n_actions)
        self.mdp = mdp
        self.model = model
        self.n_states = mdp.n_states
        prior = mdp.initial_distribution
        if prior is None:
            prior = np.zeros(mdp.n_states)
            prior[mdp.initial_state] = 1.0
        self.prior = np.ascontiguousarray(prior, dtype=np.float64)
        self._probs = np.ascontiguousarray(model.probabilities)
        self._dense: np.ndarray | None = None

    def check_belief(self, belief: Any) -> np.ndarray:
        """``belief`` as float64; EvidenceError unless n_states numbers >= 0 summing to 1."""
        b = np.ascontiguousarray(belief, dtype=np.float64)
        if b.shape != (self.n_states,) or not abs(b.sum() - 1.0) <= SUM_TOLERANCE * \
                self.n_states or b.min() < 0:
            raise EvidenceError(f"belief of shape {b.shape} is not {self.n_states} "
                                "non-negative numbers summing to 1")
        return b

    def start(self, allowed: Any = None, prior: Any = None) -> np.ndarray:
        """The belief at the start: ``prior`` (default :attr:`prior`) restricted to the
        non-terminal states where ``allowed`` (a boolean per state; default all)."""
        from .tabular_numba import tabular_start_kernel

        p = self.prior if prior is None else self.check_belief(prior)
        mask = np.ones(self.n_states, dtype=bool) if allowed is None else \
            np.ascontiguousarray(allowed, dtype=bool)
        if mask.shape != (self.n_states,):
            raise EvidenceError(f"start mask of shape {mask.shape}; expected "
                                f"({self.n_states},)")
        out = np.empty(self.n_states)
        if tabular_start_kernel(p, mask, self.mdp.terminal, out) == 0:
            raise EvidenceError("the prior puts no mass on a non-terminal state consistent "
                                "with the initial observation")
        return out

    def _check_step(self, belief: Any, action: int, observation: int) -> np.ndarray:
        if not 0 <= int(action) < self.mdp.n_actions:
            raise EvidenceError(f"action {action!r} is not in [0, {self.mdp.n_actions})")
        if not 0 <= int(observation) < self.model.n_observations:
            raise EvidenceError(f"observation index {observation!r} is not in "
                                f"[0, {self.model.n_observations})")
        return self.check_belief(belief)

    def update(self, belief: Any, action: int, observation: int) -> BeliefUpdate:
        """The compiled update after ``action`` and observation index ``observation``."""
        from .tabular_numba import tabular_update_kernel

        b = self._check_step(belief, action, observation)
        m = self.mdp
        out = np.empty(self.n_states)
        status, log_ev = tabular_update_kernel(b, int(action), int(observation), m.n_actions,
                                               m.row_ptr, m.next_state, m.prob, m.terminal,
                                               self._probs, out)
        return BeliefUpdate(out, BeliefStatus(status), float(log_ev))

    def update_reference(self, belief: Any, action: int, observation: int) -> BeliefUpdate:
        """The same update in numpy with the dense transition matrix of ``action``."""
        b = self._check_step(belief, action, observation)
        alive = ~self.mdp.terminal
        pred = (np.where(alive, b, 0.0)) @ self._matrices()[int(action)]
        return bayes_correct(pred, self.model.likelihood(int(action), int(observation)), alive)

    def _matrices(self) -> np.ndarray:
        """Dense ``P[a, s, s']`` (built once)."""
        if self._dense is None:
            m = self.mdp
            dense = np.zeros((m.n_actions, m.n_states, m.n_states))
            rows = np.repeat(np.arange(m.n_states * m.n_actions), np.diff(m.row_ptr))
            s, a = np.divmod(rows, m.n_actions)
            np.add.at(dense, (a, s, m.next_state), m.prob)
            self._dense = dense
        return self._dense
