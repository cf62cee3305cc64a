"""famsec factor implementations: x_Q (solver quality), x_O (UPM/LPM outcome assessment), GOA.

Factors (registered through the ``famsec`` entry point, see :mod:`famsec_factors.plugin`):

| name | kind | module |
|---|---|---|
| ``solver-quality`` (default x_Q) | x_Q | :mod:`famsec_factors.solver_quality` |
| ``solver-quality-empirical`` | x_Q | :mod:`famsec_factors.empirical` |
| ``upm-lpm`` (default x_O) | x_O | :mod:`famsec_factors.outcome` |
| ``goa`` | x_O | :mod:`famsec_factors.goa` |

Each module also exposes its formula as a vectorised numpy function.
"""

from __future__ import annotations

from .empirical import EmpiricalSolverQualityFactor, hellinger2_empirical, shared_bin_edges
from .goa import GoaFactor, class_probabilities, goa, goa_moments, parse_edges
from .outcome import OutcomeAssessment, UpmLpmFactor, outcome_assessment, partial_moments
from .scales import goa_scale, outcome_scale, solver_quality_scale
from .solver_quality import (
    SolverQuality,
    SolverQualityBase,
    SolverQualityFactor,
    hellinger2_gaussian,
    solver_quality,
    solver_quality_from_h2,
)

__all__ = [
    "SolverQualityFactor", "EmpiricalSolverQualityFactor", "UpmLpmFactor", "GoaFactor",
    "SolverQualityBase", "SolverQuality", "OutcomeAssessment",
    "hellinger2_gaussian", "solver_quality", "solver_quality_from_h2",
    "hellinger2_empirical", "shared_bin_edges",
    "partial_moments", "outcome_assessment",
    "parse_edges", "class_probabilities", "goa_moments", "goa",
    "solver_quality_scale", "outcome_scale", "goa_scale",
]
