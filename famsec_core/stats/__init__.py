"""Statistics that several factors share: the episode bootstrap, UPM/LPM, verbal scales.

- :mod:`.resampling`: the episode bootstrap, seeded and vectorised, and its percentile
  interval (x_Q, x_O, x_P intervals);
- :mod:`.partial_moments`: upper and lower partial moments about a threshold and their
  score in [-1, 1] (x_O, x_P);
- :mod:`.scales`: verbal scales from ordered threshold parameters, and the outcome scale
  (x_O, x_P).

The factors themselves live in their plugins; what two of them compute alike lives here.
"""

from __future__ import annotations

from .partial_moments import FORMS, UPM_LPM_PARAMS, partial_moments, upm_lpm_score
from .resampling import (
    BOOTSTRAP_PARAMS,
    bootstrap,
    bootstrap_rngs,
    percentile_interval,
    row_counts,
    runs_are_paired,
    sample_std,
)
from .scales import OUTCOME_LABELS, OUTCOME_SCALE_PARAMS, ordered_thresholds, outcome_scale

__all__ = [
    "BOOTSTRAP_PARAMS", "bootstrap", "bootstrap_rngs", "percentile_interval", "row_counts",
    "runs_are_paired", "sample_std",
    "FORMS", "UPM_LPM_PARAMS", "partial_moments", "upm_lpm_score",
    "OUTCOME_LABELS", "OUTCOME_SCALE_PARAMS", "ordered_thresholds", "outcome_scale",
]
