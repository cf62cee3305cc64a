"""The built-in x_Q and x_O opt into the testing kit's reference properties of their methods."""

from __future__ import annotations

from famsec_factors.outcome import UpmLpmFactor
from famsec_factors.solver_quality import SolverQualityFactor

from famsec_core.testing import check_factor_properties


def test_gaussian_solver_quality_has_the_papers_properties() -> None:
    check_factor_properties(SolverQualityFactor(bootstrap=0), reference=("gaussian-x_Q",))


def test_upm_lpm_has_aitkens_values() -> None:
    check_factor_properties(UpmLpmFactor(bootstrap=0), reference=("upm-lpm",))
