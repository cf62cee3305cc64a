"""famsec factor x_M: model validity from surprise indices of observed transitions.

- :class:`SurpriseIndexFactor` (``surprise-index``, the x_M default): observed
  transitions against the agent's discrete model, compared within strata of rows with
  the same tie structure;
- :class:`GaussianSurpriseFactor` (``gaussian-surprise-index``): continuous observations
  against Gaussian predictions;
- :class:`TransitionMonitor`, :class:`GaussianMonitor`: the same, online, over a sliding
  window;
- :class:`ObservationSurpriseFactor` (``observation-surprise``): observed episodes of a
  partially observed task (:class:`~famsec_core.ObservationEvidence`) against the
  agent's sensor model and belief;
- :func:`random_action_walks`: vectorised random-action walks on a tabular model.

Any task with a tabular export gives its transition model as the core's
:class:`famsec_core.TabularTransitionModel`, which computes the surprise ingredients
(:class:`famsec_core.SurpriseParts`) itself.
"""

from .factor import SCALE, GaussianSurpriseFactor, SurpriseIndexFactor, score_transitions
from .observation import SensorPredictor, predicted_steps
from .observation_factor import ObservationSurpriseFactor, confidence_from_p
from .online import GaussianMonitor, TransitionMonitor
from .strata import Strata, assign_strata
from .surprise import gaussian_surprise, randomised_surprise, surprise_parts
from .uniformity import expected_cvm, half_distance_for_detection, omega2_hat, to_confidence
from .walks import random_action_walks

__all__ = [
    "SCALE", "SurpriseIndexFactor", "GaussianSurpriseFactor", "TransitionMonitor",
    "GaussianMonitor", "surprise_parts", "randomised_surprise", "gaussian_surprise",
    "score_transitions", "Strata", "assign_strata", "omega2_hat", "expected_cvm",
    "to_confidence", "half_distance_for_detection", "random_action_walks",
    "ObservationSurpriseFactor", "confidence_from_p", "SensorPredictor", "predicted_steps",
]
