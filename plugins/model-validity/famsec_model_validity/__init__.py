"""famsec factor x_M: model validity from surprise indices of observed transitions.

- :class:`SurpriseIndexFactor` (``surprise-index``, the x_M default): observed
  transitions against the agent's discrete model;
- :class:`GaussianSurpriseFactor` (``gaussian-surprise-index``): continuous observations
  against Gaussian predictions;
- :class:`TransitionMonitor`, :class:`GaussianMonitor`: the same, online, over a sliding
  window;
- :class:`TabularTransitionModel`: any task with a tabular export as a transition model.
"""

from .adapter import SurpriseModel, TabularTransitionModel
from .factor import SCALE, GaussianSurpriseFactor, SurpriseIndexFactor, score_transitions
from .online import GaussianMonitor, TransitionMonitor
from .surprise import SurpriseParts, gaussian_surprise, randomised_surprise, surprise_parts
from .uniformity import half_distance_for_detection, omega2_hat, to_confidence

__all__ = [
    "SCALE", "SurpriseIndexFactor", "GaussianSurpriseFactor", "TransitionMonitor",
    "GaussianMonitor", "TabularTransitionModel", "SurpriseModel", "SurpriseParts",
    "surprise_parts", "randomised_surprise", "gaussian_surprise", "score_transitions",
    "omega2_hat", "to_confidence", "half_distance_for_detection",
]
