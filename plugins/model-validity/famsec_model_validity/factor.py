"""The x_M factors: model validity from the surprise indices of a window of observations.

``surprise-index`` scores observed transitions against the agent's discrete model
(:class:`~famsec_core.TransitionEvidence`); ``gaussian-surprise-index`` scores
continuous observations against Gaussian predictions
(:class:`~famsec_core.GaussianPredictionEvidence`). Both then measure the window's
departure from Uniform(0, 1) and map it to [-1, 1] (see :mod:`.uniformity`); the
transition factor compares rows of the same tie structure with each other (see
:mod:`.strata`) and by default averages the distance over the tie randomisation.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from famsec_core import (
    EvidenceError,
    FactorResult,
    FamsecError,
    Flag,
    GaussianPredictionEvidence,
    Interval,
    Param,
    ParamSpec,
    SurpriseParts,
    Transition,
    TransitionEvidence,
    TransitionModel,
    VerbalScale,
)
from famsec_core.components import Factor
from famsec_core.surprise import tie_structure
from famsec_core.values import TOO_LITTLE_EVIDENCE

from .strata import (
    ESTIMATES,
    Strata,
    assign_strata,
    stratified_bootstrap,
    stratum_tests,
    window_distance,
)
from .surprise import gaussian_surprise, surprise_parts
from .uniformity import half_distance_for_detection, to_confidence, uniformity_tests

__all__ = ["SCALE", "COMMON_PARAMS", "TRANSITION_PARAMS", "STRATA_CHOICES",
           "SurpriseIndexFactor", "GaussianSurpriseFactor", "score_transitions",
           "transitions_result", "window_result", "zero_flag",
           "MODEL_DEPARTURE", "ZERO_PROBABILITY"]

#: Flag codes of x_M results besides the core's TOO_LITTLE_EVIDENCE (all listed with their
#: meanings in docs/architecture.md).
MODEL_DEPARTURE = "model-departure"
ZERO_PROBABILITY = "zero-probability"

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
    Param("resamples", int, 200, "bootstrap resamples for the interval (0: no interval)",
          low=0),
    Param("level", float, 0.95, "level of the bootstrap interval", low=0.0, high=1.0,
          low_open=True, high_open=True),
    Param("seed", int, 0, "seed of the tie randomisation and the bootstrap", low=0),
))

#: How the transition factor groups observations before measuring the distance.
STRATA_CHOICES = ("tie-structure", "none")

TRANSITION_PARAMS = COMMON_PARAMS.extend(
    Param("strata", str, "tie-structure", "group observations by the tie structure of the "
          "model's next-state distribution and average the groups' distances "
          "(tie-structure), or pool them all (none)", choices=STRATA_CHOICES),
    Param("min_stratum", int, 10, "tie structures with fewer observations than this are "
          "pooled into one 'other' stratum", low=2),
    Param("stratum_resolution", float, 1e-6, "tie-class masses are rounded to multiples of "
          "this before grouping (coarser groups rows of nearly the same structure)",
          low=0.0, high=1.0, low_open=True),
    Param("estimate", str, "expected", "distance averaged over the tie randomisation "
          "(expected) or from the randomised surprise indices (randomised)",
          choices=ESTIMATES),
)


def window_result(factor: str, options: Mapping[str, Any], si: np.ndarray, *,
                  total: int, less: np.ndarray | None = None, tie: np.ndarray | None = None,
                  structures: Sequence[tuple[float, ...] | None] | None = None,
                  extra: Mapping[str, Any] | None = None,
                  flags: Sequence[Flag] = ()) -> FactorResult:
    """The x_M result of a window of surprise indices ``si`` (already windowed).

    ``less`` and ``tie`` give each index's randomisation interval (default: the index
    itself, no randomisation) and ``structures`` each observation's tie structure (used
    when ``options["strata"]`` is "tie-structure"). ``total`` is the number of
    observations before windowing; ``extra`` adds entries to the drill-down (e.g.
    observed probabilities) and ``flags`` to the flags.
    """
    n = int(si.size)
    params = dict(options)
    inputs: dict[str, Any] = {"window": n, "observations": total,
                              "surprise": si.tolist(), **(extra or {})}
    flags = list(flags)
    inputs["mean_surprise"] = float(si.mean()) if n else None
    if n < options["min_window"]:
        flags.append(Flag(TOO_LITTLE_EVIDENCE, f"window of {n} observation(s) is below "
                          f"min_window = {options['min_window']}: no information"))
        return FactorResult(factor, "x_M", 0.0, "too few observations", inputs, params,
                            None, tuple(flags))
    less = si if less is None else np.asarray(less, dtype=float)
    tie = np.zeros(n) if tie is None else np.asarray(tie, dtype=float)
    estimate = options.get("estimate", "randomised")
    if options.get("strata", "none") == "tie-structure" and structures is not None:
        strata = assign_strata(structures, resolution=options["stratum_resolution"],
                               min_size=options["min_stratum"])
    else:
        strata = Strata(np.zeros(n, dtype=np.int64), ("all",))
    dist = window_distance(less, tie, si, strata, estimate)
    value = float(to_confidence(dist.omega2, options["half_distance"]))
    tests, p_value = stratum_tests(si, strata)
    pooled = uniformity_tests(si)
    described = []
    for g, pos in enumerate(strata.members()):
        count, om, _ = dist.per_stratum[g]
        described.append({"structure": _jsonable_label(strata.labels[g]), "count": count,
                          "omega2": om, "statistic": tests[g][0], "p_value": tests[g][1],
                          "mean_surprise": float(si[pos].mean())})
    inputs.update({
        "strata": described, "stratum": strata.index.tolist(),
        "statistic": float(sum(t for t, _ in tests)), "w2": dist.plugin,
        "omega2": dist.omega2, "distance": float(np.sqrt(max(dist.omega2, 0.0))),
        "p_value": p_value,
        "test": ("Cramer-von Mises" if strata.count == 1 else
                 f"Fisher's combination of {strata.count} per-stratum Cramer-von Mises tests"),
        "pooled_cvm_statistic": pooled["cvm_statistic"],
        "pooled_p_value": pooled["p_value"],
        "ks_statistic": pooled["ks_statistic"], "ks_p_value": pooled["ks_p_value"],
        "half_distance": options["half_distance"],
        "direction": _direction(described, p_value, options["alpha"])})
    if p_value < options["alpha"]:
        flags.append(Flag(MODEL_DEPARTURE, f"departure from the model is significant "
                          f"({inputs['test']}: p = {p_value:.3g} < {options['alpha']:g})"))
    interval = None
    if options["resamples"] > 0:
        rng = np.random.default_rng((options["seed"], 1))
        lo, hi = stratified_bootstrap(less, tie, si, strata, estimate,
                                      options["half_distance"], options["resamples"], rng,
                                      options["level"])
        interval = Interval(min(lo, value), max(hi, value), options["level"],
                            f"basic bootstrap over the window, {options['resamples']} resamples"
                            + (f" within {strata.count} strata" if strata.count > 1 else ""))
    return FactorResult(factor, "x_M", value, SCALE.label(value), inputs, params, interval,
                        tuple(flags))


def _jsonable_label(label: Any) -> Any:
    return list(label) if isinstance(label, tuple) else label


_OVER = "observations are more surprising than the model expects (model over-confident)"
_UNDER = "observations are less surprising than the model expects (model under-confident)"


def _direction(strata: Sequence[Mapping[str, Any]], p_value: float, alpha: float) -> str:
    """Which way a significant departure goes: from the mean index of the significant
    strata (all strata when none is significant on its own)."""
    if p_value >= alpha:
        return "no significant departure"
    chosen = [s for s in strata if s["p_value"] < alpha] or list(strata)
    over = [s for s in chosen if s["mean_surprise"] < 0.5]
    under = [s for s in chosen if s["mean_surprise"] >= 0.5]
    if not (over and under):
        return _OVER if over else _UNDER

    def names(group: list[Mapping[str, Any]]) -> str:
        return "; ".join(str(s["structure"]) for s in group)

    return (f"mixed: observations are more surprising than the model expects on rows of "
            f"tie structure {names(over)} and less surprising on rows of tie structure "
            f"{names(under)}")


def zero_flag(zero: list[int]) -> list[Flag]:
    """The flag naming window positions whose observed outcome had probability 0."""
    if not zero:
        return []
    head = ", ".join(map(str, zero[:5])) + (", ..." if len(zero) > 5 else "")
    return [Flag(ZERO_PROBABILITY, f"{len(zero)} observation(s) had probability 0 under the "
                 f"model (surprise 0; window positions {head})")]


def score_transitions(model: TransitionModel, observations: Sequence[Transition],
                      first: int = 0) -> list[SurpriseParts]:
    """Surprise ingredients of each observation (EvidenceError naming a bad one).

    Uses the model's own ``surprise_parts`` when it has one (e.g.
    :class:`~famsec_core.TabularTransitionModel`), else its
    ``next_state_distribution``. Each result carries the row's tie structure; a fast
    path that gives none gets it from ``next_state_distribution`` (once per row) when
    the model has that method. ``first`` offsets the positions named in errors.
    """
    fast = getattr(model, "surprise_parts", None)
    slow = getattr(model, "next_state_distribution", None)
    rows: dict[Any, tuple[float, ...]] = {}
    out = []
    for i, t in enumerate(observations):
        try:
            if fast is not None:
                parts = fast(t.state, t.action, t.next_state)
                if parts.structure is None and slow is not None:
                    key = (t.state, t.action)
                    if key not in rows:
                        states, probs = slow(t.state, t.action)
                        rows[key] = tie_structure(_check_distribution(
                            np.asarray(probs, dtype=float), len(states)))
                    parts = attrs.evolve(parts, structure=rows[key])
            else:
                states, probs = slow(t.state, t.action)
                probs = _check_distribution(np.asarray(probs, dtype=float), len(states))
                parts = surprise_parts(states, probs, t.next_state)
        except FamsecError as exc:
            raise EvidenceError(f"observation {first + i} {_show(t)}: {exc}") from None
        except (KeyError, IndexError, TypeError, ValueError) as exc:
            raise EvidenceError(f"observation {first + i} {_show(t)}: the model cannot score "
                                f"it ({type(exc).__name__}: {exc})") from None
        out.append(parts)
    return out


def transitions_result(factor: str, options: Mapping[str, Any],
                       parts: Sequence[SurpriseParts], u: np.ndarray, total: int
                       ) -> FactorResult:
    """The x_M result of scored transitions ``parts`` with tie draws ``u`` (one each)."""
    less = np.array([p.less for p in parts], dtype=float)
    tie = np.array([p.tie for p in parts], dtype=float)
    si = np.minimum(1.0, less + np.asarray(u, dtype=float) * tie)
    prob = [p.probability for p in parts]
    zero = [i for i, p in enumerate(prob) if p <= 0.0]
    extra = {"evidence": "transitions", "probability": prob, "zero_probability": zero}
    return window_result(factor, options, si, total=total, less=less, tie=tie,
                         structures=[p.structure for p in parts], extra=extra,
                         flags=zero_flag(zero))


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
               "Uniform(0, 1) within groups of rows of the same tie structure, mapped to "
               "[-1, 1]")
    params = TRANSITION_PARAMS

    def compute(self, evidence: TransitionEvidence) -> FactorResult:
        obs = evidence.observations
        total = len(obs)
        w = self.options["window"]
        first = max(0, total - w) if w is not None else 0
        parts = score_transitions(evidence.model, obs[first:], first)
        rng = np.random.default_rng(self.options["seed"])
        u_all = rng.random(total)
        return transitions_result(self.name, self.options, parts, u_all[first:], total)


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

