"""Outcome assessment x_O by upper/lower partial moments (Aitken et al. 2016; SPEC section 3).

::

    UPM = (1/n) sum max(R_i - theta, 0)      LPM = (1/n) sum max(theta - R_i, 0)
    x_O = 2 / (1 + exp(-k ln(UPM / LPM))) - 1 = (rho^k - 1) / (rho^k + 1),  rho = UPM / LPM
    LPM = 0 -> x_O = 1;   otherwise UPM = 0 -> x_O = -1

``form="absolute"`` is the authors' code: it sums ``|R_i|`` over the samples above theta
(UPM) and below theta (LPM) instead of the distances to theta; a sample equal to theta
counts on neither side. Both forms agree for theta = 0.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from famsec_core import (
    EvidenceError,
    Factor,
    FactorResult,
    OutcomeEvidence,
    Param,
    ParameterError,
    ParamSpec,
)

from .bootstrap import BOOTSTRAP_PARAMS, bootstrap, percentile_interval
from .scales import OUTCOME_SCALE_PARAMS, outcome_scale

__all__ = [
    "FORMS",
    "OutcomeAssessment",
    "partial_moments",
    "upm_lpm_score",
    "outcome_assessment",
    "UpmLpmFactor",
]

#: ``shifted``: SPEC's (R_i - theta); ``absolute``: the authors' code's |R_i|.
FORMS = ("shifted", "absolute")


def _samples(samples: Any) -> np.ndarray:
    arr = np.asarray(samples, dtype=float)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.shape[-1] == 0:
        raise EvidenceError("reward samples are empty; at least one sample is needed")
    if not np.all(np.isfinite(arr)):
        raise EvidenceError(f"reward samples hold {float(arr[~np.isfinite(arr)][0])!r}; rewards "
                            "must be finite numbers")
    return arr


def _check_theta(theta: float) -> float:
    theta = float(theta)
    if not np.isfinite(theta):
        raise ParameterError(f"parameter 'theta' = {theta!r}; expected a finite number")
    return theta


def partial_moments(samples: Any, theta: float = 0.0, form: str = "shifted"
                    ) -> tuple[np.ndarray, np.ndarray]:
    """``(UPM, LPM)`` of ``samples`` about ``theta``, over the last axis (vectorised)."""
    x = _samples(samples)
    theta = _check_theta(theta)
    if form == "shifted":
        upm = np.maximum(x - theta, 0.0).mean(axis=-1)
        lpm = np.maximum(theta - x, 0.0).mean(axis=-1)
    elif form == "absolute":
        ax = np.abs(x)
        upm = np.where(x > theta, ax, 0.0).mean(axis=-1)
        lpm = np.where(x < theta, ax, 0.0).mean(axis=-1)
    else:
        raise ParameterError(f"form = {form!r}; expected one of {', '.join(FORMS)}")
    return upm, lpm


def upm_lpm_score(upm: Any, lpm: Any, k: float = 1.0) -> np.ndarray:
    """``(rho^k - 1) / (rho^k + 1)`` with ``rho = UPM / LPM``, as ``tanh(k/2 ln rho)``.

    ``LPM = 0`` gives 1, otherwise ``UPM = 0`` gives -1 (vectorised).
    """
    if not (np.isfinite(k) and k > 0):
        raise ParameterError(f"parameter 'k' = {k!r}; expected a finite number > 0")
    upm, lpm = np.asarray(upm, dtype=float), np.asarray(lpm, dtype=float)
    if np.any(upm < 0) or np.any(lpm < 0) or not (np.all(np.isfinite(upm))
                                                  and np.all(np.isfinite(lpm))):
        raise EvidenceError("UPM and LPM must be finite numbers >= 0")
    with np.errstate(all="ignore"):          # log(0) and inf - inf are replaced below
        value = np.tanh(0.5 * k * (np.log(upm) - np.log(lpm)))
    return np.where(lpm == 0, 1.0, np.where(upm == 0, -1.0, value))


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
    """x_O by the UPM/LPM ratio (SPEC section 3), the default x_O.

    The interval is a percentile bootstrap over the episodes.
    """

    name = "upm-lpm"
    summary = "x_O: the UPM/LPM ratio of the outcome samples about theta, squashed to [-1, 1]"
    factor_kind = "x_O"
    evidence = OutcomeEvidence
    default = True
    params = ParamSpec((
        Param("theta", float, 0.0, "minimally acceptable cumulative reward"),
        Param("k", float, 1.0, "slope: x_O = (rho^k - 1) / (rho^k + 1)", low=0, high=1e6,
              low_open=True),
        Param("form", str, "shifted", "'shifted': sums of (R_i - theta) (SPEC); 'absolute': "
              "sums of |R_i| on each side of theta (the authors' code)", choices=FORMS),
        *OUTCOME_SCALE_PARAMS, *BOOTSTRAP_PARAMS,
    ))

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._scale = outcome_scale(self.options, owner=self.label())

    def compute(self, evidence: OutcomeEvidence) -> FactorResult:
        o = self.options
        x = evidence.outcomes.samples
        res = outcome_assessment(x, o["theta"], o["k"], o["form"])
        value = float(res.x_o)
        interval, boot = None, {"resamples": o["bootstrap"], "level": o["level"],
                                "seed": o["seed"]}
        if o["bootstrap"] > 0:
            def stat(idx: np.ndarray) -> np.ndarray:
                return outcome_assessment(x[idx], o["theta"], o["k"], o["form"]).x_o

            values = bootstrap(stat, [x.size], o["bootstrap"], o["seed"])
            interval = percentile_interval(
                values, o["level"], f"percentile bootstrap over episodes ({o['bootstrap']} "
                f"resamples, seed {o['seed']})")
        inputs = {"UPM": float(res.upm), "LPM": float(res.lpm), "rho": float(res.rho),
                  "n": int(x.size), "theta": o["theta"], "k": o["k"], "form": o["form"],
                  "mean": evidence.outcomes.mean, "std": evidence.outcomes.std,
                  "fraction_below_theta": float(np.mean(x < o["theta"])),
                  "bootstrap": boot}
        return FactorResult(factor=self.name, kind=self.factor_kind, value=value,
                            label=self._scale.label(value), inputs=inputs,
                            params=self.params.to_json(self.options), interval=interval)
