"""The built-in Gaussian x_Q opts into the testing kit's reference properties of its method."""

from __future__ import annotations

from famsec_solver_quality.solver_quality import SolverQualityFactor

from famsec_core.testing import check_factor_properties


def test_gaussian_solver_quality_has_the_papers_properties() -> None:
    check_factor_properties(SolverQualityFactor(resamples=0), reference=("gaussian-x_Q",))
