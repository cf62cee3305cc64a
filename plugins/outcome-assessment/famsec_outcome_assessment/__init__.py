"""famsec factor x_O: outcome assessment of a policy's reward samples (Aitken et al. 2016;
generalized: Conlon et al. 2022).

Factors (registered through the ``famsec`` entry point, see
:mod:`famsec_outcome_assessment.plugin`):

| name | module |
|---|---|
| ``upm-lpm`` (default x_O) | :mod:`famsec_outcome_assessment.outcome` |
| ``goa`` | :mod:`famsec_outcome_assessment.goa` |

Each module also exposes its formula as a vectorised numpy function; the partial moments
themselves are :func:`famsec_core.stats.partial_moments`, which x_P shares.
"""

from __future__ import annotations

from .goa import GoaFactor, class_probabilities, goa, goa_moments, parse_edges
from .goa_scale import goa_scale
from .outcome import OutcomeAssessment, UpmLpmFactor, outcome_assessment

__all__ = [
    "UpmLpmFactor", "GoaFactor", "OutcomeAssessment", "outcome_assessment",
    "parse_edges", "class_probabilities", "goa_moments", "goa", "goa_scale",
]
