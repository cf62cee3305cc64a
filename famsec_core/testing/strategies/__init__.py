"""Hypothesis strategies for property tests of famsec components (needs ``famsec[test]``).

- rewards: :func:`reward_samples`, :func:`reward_distributions`;
- evidence of every factor kind: :func:`evidence_for` and one strategy per class;
- parameters from a component's ParamSpec: :func:`valid_params`, :func:`invalid_params`;
- result-store payloads: :func:`store_payloads`.
"""

from __future__ import annotations

from .evidence import (
    TableModel,
    evidence_for,
    gaussian_prediction_evidence,
    history_evidence,
    interpretation_evidence,
    observation_evidence,
    outcome_evidence,
    reward_range_for,
    solver_quality_evidence,
    transition_evidence,
)
from .params import (
    InvalidParams,
    ParamCoverage,
    component_strategies,
    invalid_params,
    param_coverage,
    param_values,
    valid_params,
)
from .payloads import store_payloads
from .rewards import SAMPLE_SHAPES, SCALES, reward_distributions, reward_samples

__all__ = [
    "SAMPLE_SHAPES", "SCALES", "reward_samples", "reward_distributions",
    "TableModel", "reward_range_for", "evidence_for", "solver_quality_evidence",
    "outcome_evidence", "transition_evidence", "gaussian_prediction_evidence",
    "history_evidence", "interpretation_evidence", "observation_evidence",
    "InvalidParams", "ParamCoverage", "component_strategies", "param_coverage",
    "param_values", "valid_params", "invalid_params", "store_payloads",
]
