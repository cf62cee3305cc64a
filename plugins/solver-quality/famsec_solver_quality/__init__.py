"""famsec factor x_Q: solver quality against a trusted reference solver (Israelsen et al. 2018,
section 4.2).

Factors (registered through the ``famsec`` entry point, see
:mod:`famsec_solver_quality.plugin`):

| name | module |
|---|---|
| ``solver-quality`` (default x_Q) | :mod:`famsec_solver_quality.solver_quality` |
| ``solver-quality-empirical`` | :mod:`famsec_solver_quality.empirical` |

Each module also exposes its formula as a vectorised numpy function.
"""

from __future__ import annotations

from .empirical import EmpiricalSolverQualityFactor, hellinger2_empirical, shared_bin_edges
from .scale import solver_quality_scale
from .solver_quality import (
    SolverQuality,
    SolverQualityBase,
    SolverQualityFactor,
    hellinger2_gaussian,
    solver_quality,
    solver_quality_from_h2,
)

__all__ = [
    "SolverQualityFactor", "EmpiricalSolverQualityFactor", "SolverQualityBase",
    "SolverQuality", "hellinger2_gaussian", "solver_quality", "solver_quality_from_h2",
    "hellinger2_empirical", "shared_bin_edges", "solver_quality_scale",
]
