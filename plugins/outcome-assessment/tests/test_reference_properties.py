"""The built-in UPM/LPM x_O opts into the testing kit's reference properties of its method."""

from __future__ import annotations

from famsec_outcome_assessment.outcome import UpmLpmFactor

from famsec_core.testing import check_factor_properties


def test_upm_lpm_has_aitkens_values() -> None:
    check_factor_properties(UpmLpmFactor(resamples=0), reference=("upm-lpm",))
