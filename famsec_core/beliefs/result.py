"""What one belief update returns: the new belief and how it was reached."""

from __future__ import annotations

import enum

import attrs
import numpy as np

from ..converters import float64_array

__all__ = ["BeliefStatus", "BeliefUpdate", "bayes_correct"]


class BeliefStatus(enum.IntEnum):
    """How an update reached its belief (the codes are the compiled kernels' too).

    - ``OK``: Bayes' rule, the normaliser was positive;
    - ``OBSERVATION_IMPOSSIBLE``: the model gives the observation probability 0 (e.g. a
      false alarm with ``fp = 0``); the belief is the prediction restricted to the hidden
      states that let the episode go on;
    - ``PREDICTION_IMPOSSIBLE``: the model says the episode cannot have gone on (every
      predicted hidden state ends it). Exact filter: uniform over the hidden states that
      let it go on; particle filter: every particle ended it, kept with equal weights.
    """

    OK = 0
    OBSERVATION_IMPOSSIBLE = 1
    PREDICTION_IMPOSSIBLE = 2


@attrs.frozen(eq=False)
class BeliefUpdate:
    """An exact update's result.

    ``belief`` sums to 1 over the hidden nodes; ``log_evidence`` is the log-probability,
    under the model and the prior belief, that the hidden part's move let the episode go
    on and the sensors read what they read, given the observed part's move (``-inf``
    unless ``status`` is OK).
    """

    belief: np.ndarray = attrs.field(converter=float64_array)
    status: BeliefStatus = attrs.field(converter=BeliefStatus)
    log_evidence: float

    @property
    def flagged(self) -> bool:
        """Whether the update fell back (its status is not OK)."""
        return self.status is not BeliefStatus.OK


def bayes_correct(prediction: np.ndarray, likelihood: np.ndarray, alive: np.ndarray
                  ) -> BeliefUpdate:
    """The posterior ``alive * likelihood * prediction``, normalised, with its log evidence.

    If the observation is impossible (the normaliser is 0), the prediction restricted to
    ``alive``, flagged ``OBSERVATION_IMPOSSIBLE``; if that has no mass either, uniform over
    ``alive``, flagged ``PREDICTION_IMPOSSIBLE`` (both with log evidence ``-inf``).
    """
    weights = alive * likelihood * prediction
    total = weights.sum()
    if total > 0.0:
        return BeliefUpdate(weights / total, BeliefStatus.OK, float(np.log(total)))
    restricted = alive * prediction
    if restricted.sum() > 0.0:
        return BeliefUpdate(restricted / restricted.sum(),
                            BeliefStatus.OBSERVATION_IMPOSSIBLE, -np.inf)
    return BeliefUpdate(alive / alive.sum(), BeliefStatus.PREDICTION_IMPOSSIBLE, -np.inf)
