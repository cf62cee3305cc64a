"""famsec factor x_M: model validity from surprise indices of observed transitions.

- :class:`SurpriseIndexFactor` (``surprise-index``, the x_M default): observed
  transitions against the agent's discrete model, compared within strata of rows with
  the same tie structure;
- :class:`GaussianSurpriseFactor` (``gaussian-surprise-index``): continuous observations
  against Gaussian predictions;
- :class:`TransitionMonitor`, :class:`GaussianMonitor`: the same, online, over a sliding
  window;
- :class:`TabularTransitionModel`: any task with a tabular export as a transition model;
- :func:`random_action_walks`: vectorised random-action walks on a tabular model.
"""

from .adapter import SurpriseModel, TabularTransitionModel
from .factor import SCALE, GaussianSurpriseFactor, SurpriseIndexFactor, score_transitions
from .online import GaussianMonitor, TransitionMonitor
from .strata import Strata, assign_strata
from .surprise import (
    SurpriseParts,
    gaussian_surprise,
    randomised_surprise,
    surprise_parts,
    tie_structure,
)
from .uniformity import expected_cvm, half_distance_for_detection, omega2_hat, to_confidence
from .walks import random_action_walks

__all__ = [
    "SCALE", "SurpriseIndexFactor", "GaussianSurpriseFactor", "TransitionMonitor",
    "GaussianMonitor", "TabularTransitionModel", "SurpriseModel", "SurpriseParts",
    "surprise_parts", "tie_structure", "randomised_surprise", "gaussian_surprise",
    "score_transitions", "Strata", "assign_strata", "omega2_hat", "expected_cvm",
    "to_confidence", "half_distance_for_detection", "random_action_walks",
]
