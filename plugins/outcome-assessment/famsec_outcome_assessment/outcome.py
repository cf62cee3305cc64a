"""Outcome assessment x_O by upper/lower partial moments (Aitken et al. 2016).

::

    UPM = (1/n) sum max(R_i - theta, 0)      LPM = (1/n) sum max(theta - R_i, 0)
    x_O = 2 / (1 + exp(-k ln(UPM / LPM))) - 1 = (rho^k - 1) / (rho^k + 1),  rho = UPM / LPM
    LPM = 0 -> x_O = 1;   otherwise UPM = 0 -> x_O = -1

The moments and the score are :mod:`famsec_core.stats.partial_moments` (x_P uses the
same); ``form="absolute"`` is the authors' code (see there). Both forms agree for
theta = 0.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from famsec_core import Factor, FactorResult, OutcomeEvidence, ParamSpec
from famsec_core.stats import (
    BOOTSTRAP_PARAMS,
    OUTCOME_SCALE_PARAMS,
    UPM_LPM_PARAMS,
    bootstrap,
    outcome_scale,
    partial_moments,
    percentile_interval,
    upm_lpm_score,
)

__all__ = ["OutcomeAssessment", "outcome_assessment", "UpmLpmFactor"]


@attrs.frozen
class OutcomeAssessment:
    """x_O with UPM, LPM and rho = UPM / LPM (inf when LPM = 0; nan when both are 0)."""

    x_o: np.ndarray
    upm: np.ndarray
    lpm: np.ndarray
    rho: np.ndarray


def outcome_assessment(samples: Any, theta: float = 0.0, k: float = 1.0,
                       form: str = "shifted") -> OutcomeAssessment:
    """x_O of reward ``samples`` (last axis) with threshold ``theta`` and slope ``k``."""
    upm, lpm = partial_moments(samples, theta, form)
    x_o = upm_lpm_score(upm, lpm, k)
    with np.errstate(all="ignore"):          # rho may overflow to inf: that is its value
        rho = np.where(lpm == 0, np.where(upm == 0, np.nan, np.inf), upm / np.where(
            lpm == 0, 1.0, lpm))
    return OutcomeAssessment(x_o, upm, lpm, rho)


class UpmLpmFactor(Factor):
    """x_O by the UPM/LPM ratio (Aitken et al. 2016), the default x_O.

    The interval is a percentile bootstrap over the episodes.
    """

    name = "upm-lpm"
    summary = "x_O: the UPM/LPM ratio of the outcome samples about theta, squashed to [-1, 1]"
    factor_kind = "x_O"
    evidence = OutcomeEvidence
    default = True
    params = ParamSpec((*UPM_LPM_PARAMS, *OUTCOME_SCALE_PARAMS, *BOOTSTRAP_PARAMS))

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._scale = outcome_scale(self.options, owner=self.label())

    def compute(self, evidence: OutcomeEvidence) -> FactorResult:
        o = self.options
        x = evidence.outcomes.samples
        res = outcome_assessment(x, o["theta"], o["k"], o["form"])
        value = float(res.x_o)
        interval, boot = None, {"resamples": o["resamples"], "level": o["level"],
                                "seed": o["seed"]}
        if o["resamples"] > 0:
            def stat(idx: np.ndarray) -> np.ndarray:
                return outcome_assessment(x[idx], o["theta"], o["k"], o["form"]).x_o

            values = bootstrap(stat, [x.size], o["resamples"], o["seed"])
            interval = percentile_interval(
                values, o["level"], f"percentile bootstrap over episodes ({o['resamples']} "
                f"resamples, seed {o['seed']})")
        inputs = {"UPM": float(res.upm), "LPM": float(res.lpm), "rho": float(res.rho),
                  "n": int(x.size), "theta": o["theta"], "k": o["k"], "form": o["form"],
                  "mean": evidence.outcomes.mean, "std": evidence.outcomes.std,
                  "fraction_below_theta": float(np.mean(x < o["theta"])),
                  "bootstrap": boot}
        return FactorResult(factor=self.name, kind=self.factor_kind, value=value,
                            label=self._scale.label(value), inputs=inputs,
                            params=self.params.to_json(self.options), interval=interval)
