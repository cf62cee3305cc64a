"""The x_M factors: model validity from the surprise indices of a window of observations.

``surprise-index`` scores observed transitions against the agent's discrete model
(:class:`~famsec_core.TransitionEvidence`); ``gaussian-surprise-index`` scores
continuous observations against Gaussian predictions
(:class:`~famsec_core.GaussianPredictionEvidence`). Both then measure the window's
departure from Uniform(0, 1) and map it to [-1, 1] (see :mod:`.uniformity`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from famsec_core import (
    EvidenceError,
    FactorResult,
    FamsecError,
    GaussianPredictionEvidence,
    Interval,
    Param,
    ParamSpec,
    Transition,
    TransitionEvidence,
    TransitionModel,
    VerbalScale,
)
from famsec_core.components import Factor

from .surprise import SurpriseParts, gaussian_surprise, surprise_parts
from .uniformity import (
    bootstrap_confidence,
    cvm_parts,
    half_distance_for_detection,
    to_confidence,
    uniformity_tests,
)

__all__ = ["SCALE", "COMMON_PARAMS", "SurpriseIndexFactor", "GaussianSurpriseFactor",
           "score_transitions", "window_result", "zero_flag"]

#: Verbal labels of x_M (value <= bound gets the label).
SCALE = VerbalScale(bounds=(-0.5, 0.0, 0.5, 0.8),
                    labels=("model contradicted by observations", "poor match",
                            "questionable match", "fair match"),
                    top="good match")

#: The default half distance: the departure a window of 100 just detects at 5%.
DEFAULT_HALF_DISTANCE = round(half_distance_for_detection(100), 4)

COMMON_PARAMS = ParamSpec((
    Param("half_distance", float, DEFAULT_HALF_DISTANCE,
          "Cramer-von Mises distance omega at which x_M = 0 (default: the departure a "
          "window of 100 observations just detects at the 5% level)",
          low=0.0, high=1.0, low_open=True),
    Param("window", int, None, "use only the last WINDOW observations (none: all of them)",
          low=2, nullable=True),
    Param("min_window", int, 20, "fewer observations than this give x_M = 0, 'too few "
          "observations'", low=2),
    Param("alpha", float, 0.05, "significance level of the uniformity test whose verdict "
          "is flagged", low=0.0, high=1.0, low_open=True, high_open=True),
    Param("bootstrap", int, 200, "bootstrap resamples for the interval (0: no interval)",
          low=0),
    Param("level", float, 0.95, "level of the bootstrap interval", low=0.0, high=1.0,
          low_open=True, high_open=True),
    Param("seed", int, 0, "seed of the tie randomisation and the bootstrap", low=0),
))


def window_result(factor: str, options: Mapping[str, Any], si: np.ndarray, *,
                  total: int, extra: Mapping[str, Any] | None = None,
                  flags: Sequence[str] = ()) -> FactorResult:
    """The x_M result of a window of surprise indices ``si`` (already windowed).

    ``total`` is the number of observations before windowing; ``extra`` adds entries to
    the drill-down (e.g. observed probabilities) and ``flags`` to the flags.
    """
    n = int(si.size)
    params = dict(options)
    inputs: dict[str, Any] = {"window": n, "observations": total,
                              "surprise": si.tolist(), **(extra or {})}
    flags = list(flags)
    inputs["mean_surprise"] = float(si.mean()) if n else None
    if n < options["min_window"]:
        flags.append(f"window of {n} observation(s) is below min_window = "
                     f"{options['min_window']}: no information")
        return FactorResult(factor, "x_M", 0.0, "too few observations", inputs, params,
                            None, tuple(flags))
    t, w2, omega2 = cvm_parts(si)
    value = float(to_confidence(omega2, options["half_distance"]))
    tests = uniformity_tests(si)
    inputs.update({"statistic": t, "w2": w2, "omega2": omega2,
                   "distance": float(np.sqrt(max(omega2, 0.0))), **tests,
                   "half_distance": options["half_distance"],
                   "direction": _direction(float(si.mean()), tests["p_value"],
                                           options["alpha"])})
    if tests["p_value"] < options["alpha"]:
        flags.append(f"departure from the model is significant (Cramer-von Mises p = "
                     f"{tests['p_value']:.3g} < {options['alpha']:g})")
    interval = None
    if options["bootstrap"] > 0:
        rng = np.random.default_rng((options["seed"], 1))
        lo, hi = bootstrap_confidence(si, options["half_distance"], options["bootstrap"], rng,
                                      options["level"])
        interval = Interval(min(lo, value), max(hi, value), options["level"],
                            f"basic bootstrap over the window, {options['bootstrap']} resamples")
    return FactorResult(factor, "x_M", value, SCALE.label(value), inputs, params, interval,
                        tuple(flags))


def _direction(mean_si: float, p_value: float, alpha: float) -> str:
    if p_value >= alpha:
        return "no significant departure"
    if mean_si < 0.5:
        return ("observations are more surprising than the model expects (model "
                "over-confident)")
    return "observations are less surprising than the model expects (model under-confident)"


def zero_flag(zero: list[int]) -> list[str]:
    """The flag naming window positions whose observed outcome had probability 0."""
    if not zero:
        return []
    head = ", ".join(map(str, zero[:5])) + (", ..." if len(zero) > 5 else "")
    return [f"{len(zero)} observation(s) had probability 0 under the model (surprise 0; "
            f"window positions {head})"]


def score_transitions(model: TransitionModel, observations: Sequence[Transition],
                      first: int = 0) -> list[SurpriseParts]:
    """Surprise ingredients of each observation (EvidenceError naming a bad one).

    Uses the model's own ``surprise_parts`` when it has one (e.g.
    :class:`~famsec_model_validity.TabularTransitionModel`), else its
    ``next_state_distribution``. ``first`` offsets the positions named in errors.
    """
    fast = getattr(model, "surprise_parts", None)
    out = []
    for i, t in enumerate(observations):
        try:
            if fast is not None:
                parts = fast(t.state, t.action, t.next_state)
            else:
                states, probs = model.next_state_distribution(t.state, t.action)
                probs = _check_distribution(np.asarray(probs, dtype=float), len(states))
                parts = surprise_parts(states, probs, t.next_state)
        except FamsecError as exc:
            raise EvidenceError(f"observation {first + i} {_show(t)}: {exc}") from None
        except (KeyError, IndexError, TypeError, ValueError) as exc:
            raise EvidenceError(f"observation {first + i} {_show(t)}: the model cannot score "
                                f"it ({type(exc).__name__}: {exc})") from None
        out.append(parts)
    return out


def _show(t: Transition) -> str:
    return f"({t.state!r}, {t.action!r}, {t.next_state!r})"


def _check_distribution(p: np.ndarray, n: int) -> np.ndarray:
    if p.shape != (n,):
        raise EvidenceError(f"the model gave {n} next states but {p.size} probabilities")
    if not np.all(np.isfinite(p)) or np.any(p < 0):
        raise EvidenceError("the model gave a negative or non-finite probability")
    if abs(float(p.sum()) - 1.0) > 1e-6:
        raise EvidenceError(f"the model's next-state probabilities sum to {float(p.sum()):.6g}, "
                            "not 1")
    return p


class SurpriseIndexFactor(Factor):
    """x_M from the randomised surprise indices of observed transitions."""

    name = "surprise-index"
    factor_kind = "x_M"
    evidence = TransitionEvidence
    default = True
    summary = ("model validity: randomised surprise index of each observed transition "
               "under the agent's model, and their Cramer-von Mises distance from "
               "Uniform(0, 1), mapped to [-1, 1]")
    params = COMMON_PARAMS

    def compute(self, evidence: TransitionEvidence) -> FactorResult:
        obs = evidence.observations
        total = len(obs)
        w = self.options["window"]
        first = max(0, total - w) if w is not None else 0
        parts = score_transitions(evidence.model, obs[first:], first)
        rng = np.random.default_rng(self.options["seed"])
        u_all = rng.random(total)
        si = np.minimum(1.0, np.array([p.less for p in parts])
                        + u_all[first:] * np.array([p.tie for p in parts]))
        return self._result(si, parts, total)

    def _result(self, si: np.ndarray, parts: Sequence[SurpriseParts], total: int
                ) -> FactorResult:
        prob = [p.probability for p in parts]
        zero = [i for i, p in enumerate(prob) if p <= 0.0]
        extra = {"evidence": "transitions", "probability": prob, "zero_probability": zero}
        return window_result(self.name, self.options, si, total=total, extra=extra,
                             flags=zero_flag(zero))


class GaussianSurpriseFactor(Factor):
    """x_M from the Gaussian surprise index of continuous observations."""

    name = "gaussian-surprise-index"
    factor_kind = "x_M"
    evidence = GaussianPredictionEvidence
    summary = ("model validity for continuous predictions: surprise index "
               "2(1 - Phi(|x - mu| / sigma)) of each observation and their Cramer-von Mises "
               "distance from Uniform(0, 1), mapped to [-1, 1]")
    params = COMMON_PARAMS

    def compute(self, evidence: GaussianPredictionEvidence) -> FactorResult:
        total = int(evidence.observed.size)
        w = self.options["window"]
        first = max(0, total - w) if w is not None else 0
        si = gaussian_surprise(evidence.observed[first:], evidence.mean[first:],
                               evidence.std[first:])
        return window_result(self.name, self.options, si, total=total,
                             extra={"evidence": "gaussian predictions"})

