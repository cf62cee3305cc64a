"""x_M on observations: how well a partially observed task's sensor readings agree with
what the agent's model predicted from its belief.

The factor rebuilds the agent's belief along each observed episode
(:func:`.observation.predicted_steps`), scores the last ``window`` observed steps with one
statistic (``sensor-score``, the default; ``sensor-surprise``; ``joint-surprise``; see
:mod:`.observation`) and turns the statistic's p-value under the model into x_M::

    x_M = 2 * (1 - alpha_cal)^(log p / log alpha) - 1,      alpha_cal = 0.05

that is ``x_M = 2 (0.95)^(log p / log alpha) - 1``: +1 at ``p = 1``, exactly 0.9 at ``p =
alpha`` (the significance level, 0.04 by default), 0 at ``p = alpha^13.51`` and -1 as
``p -> 0``. When the observations come from the model the p-value is (asymptotically)
Uniform(0, 1), so ``P(x_M >= 0.9) = 1 - alpha``: a correct model keeps x_M at or above 0.9
in 96% of windows of any size at the default (measured: 95.7-96.2%, against 94.7-95.1%
at alpha 0.05, where the large-sample null distributions are slightly liberal on long
windows), and x_M below 0.9 is the test's rejection at ``alpha``.
The p-values:

- ``sensor-score``: the window's summed score ``G = sum_t g_t`` (two components, tp and
  fp) and its observed information ``J = sum_t g_t g_t^T``; ``X = G^T J^+ G`` against
  chi-square with ``rank(J)`` degrees of freedom (the martingale central limit theorem);
- ``sensor-surprise`` and ``joint-surprise``: the randomised surprise indices against
  Uniform(0, 1) by the Cramer-von Mises test (scipy), as the MDP x_M's uniformity test.
  The tie draws come from a generator seeded by ``seed`` and a digest of the episodes
  (:func:`data_words`): one fixed sequence of draws shared by every window would make
  the test's size over windows depend on that sequence (measured: 12% instead of 5% for
  the seed 0 on the kit's sensor task), while the same evidence and seed still give the
  same numbers.
"""

from __future__ import annotations

import hashlib
import math
from typing import Any

import numpy as np

from famsec_core import (
    FactorResult,
    Flag,
    ObservationEvidence,
    Param,
    ParamSpec,
    VerbalScale,
)
from famsec_core.beliefs import BeliefStatus
from famsec_core.components import Factor
from famsec_core.values import TOO_LITTLE_EVIDENCE

from .factor import MODEL_DEPARTURE, ZERO_PROBABILITY
from .observation import (
    SensorPredictor,
    joint_surprise,
    predicted_steps,
    sensor_scores,
    sensor_surprise,
)
from .uniformity import cvm_p_value, cvm_parts

__all__ = ["ObservationSurpriseFactor", "STATISTICS", "OBSERVATION_PARAMS", "SCALE",
           "CALIBRATED_VALUE", "confidence_from_p", "score_test", "data_words"]

#: The statistics the factor offers (the first is the default).
STATISTICS = ("sensor-score", "sensor-surprise", "joint-surprise")
#: x_M at a p-value equal to the significance level.
CALIBRATED_VALUE = 0.9

#: Verbal labels of x_M on observations: below 0.9 the departure is significant at alpha
#: (x_M <= 0.5 means p <= alpha^5.61, about 1.4e-8 at alpha 0.04; x_M <= 0, p <= alpha^13.51).
SCALE = VerbalScale(bounds=(0.0, 0.5, CALIBRATED_VALUE),
                    labels=("model contradicted by observations", "poor match",
                            "questionable match"),
                    top="good match", strict=(False, False, True))

OBSERVATION_PARAMS = ParamSpec((
    Param("statistic", str, STATISTICS[0], "what is measured per step: the score of the "
          "sensors' tp and fp (sensor-score), each sensor's sequential surprise index "
          "(sensor-surprise) or the joint surprise index of all bits (joint-surprise, "
          "at most 16 sensors)", choices=STATISTICS),
    Param("alpha", float, 0.04, "significance level: a p-value of alpha gives x_M = 0.9 "
          "and the model-departure flag below it", low=0.0, high=1.0, low_open=True,
          high_open=True),
    Param("window", int, None, "use only the last WINDOW observed steps (none: all of "
          "them); beliefs are always rebuilt from each episode's start", low=2,
          nullable=True),
    Param("min_window", int, 50, "fewer observed steps than this give x_M = 0, 'too few "
          "observations' (the tests' null distributions need about 50)", low=2),
    Param("seed", int, 0, "seed of the surprise indices' tie randomisation (with a digest "
          "of the episodes: the same evidence and seed give the same numbers)", low=0),
))


def confidence_from_p(p_value: float, alpha: float) -> float:
    """``2 (0.95)^(log p / log alpha) - 1`` (see the module docstring)."""
    if p_value <= 0.0:
        return -1.0
    if p_value >= 1.0:
        return 1.0
    exponent = math.log(p_value) / math.log(alpha)
    out = 2.0 * ((1.0 + CALIBRATED_VALUE) / 2.0) ** exponent - 1.0
    # p >= alpha is no rejection: at least 0.9 exactly, whatever the rounding
    return max(out, CALIBRATED_VALUE) if exponent <= 1.0 else out


def data_words(evidence: ObservationEvidence) -> list[int]:
    """Four 32-bit words of a SHA-256 digest of the observed episodes (actions,
    controlled indices, bits, ended), which seed the tie randomisation with ``seed``."""
    h = hashlib.sha256()
    for ep in evidence.episodes.episodes:
        for arr in (ep.actions, ep.controlled, ep.bits):
            h.update(np.ascontiguousarray(arr).tobytes())
            h.update(b"|")
        h.update(b"1" if ep.ended else b"0")
    digest = h.digest()
    return [int.from_bytes(digest[i:i + 4], "little") for i in range(0, 16, 4)]


def score_test(scores: np.ndarray) -> tuple[float, int, float, np.ndarray]:
    """``(X, df, p, z)`` of a window of per-step scores (shape ``(n, d)``): the quadratic
    form ``G^T J^+ G``, ``rank(J)``, its chi-square p-value (1 when ``df = 0``) and the
    per-component ``z = G_i / sqrt(J_ii)`` (0 where ``J_ii = 0``)."""
    from scipy import stats

    g = scores.sum(axis=0)
    info = scores.T @ scores
    scale = np.sqrt(np.diag(info))
    df = int(np.linalg.matrix_rank(info)) if np.any(scale > 0) else 0
    if df == 0:
        return 0.0, 0, 1.0, np.zeros(g.size)
    x = float(g @ np.linalg.pinv(info) @ g)
    z = np.where(scale > 0, g / np.where(scale > 0, scale, 1.0), 0.0)
    return x, df, float(stats.chi2.sf(x, df)), z


class ObservationSurpriseFactor(Factor):
    """x_M from the observations of a partially observed task (see the module)."""

    name = "observation-surprise"
    factor_kind = "x_M"
    evidence = ObservationEvidence
    summary = ("model validity on observations: the agent's belief is rebuilt along the "
               "observed episodes and each step's sensor bits are tested against the "
               "model's prediction from it (score of tp and fp, or surprise indices); the "
               "test's p-value p gives x_M = 2 * 0.95^(log p / log alpha) - 1")
    params = OBSERVATION_PARAMS

    def compute(self, evidence: ObservationEvidence) -> FactorResult:
        o = self.options
        steps = predicted_steps(evidence)
        total = len(steps)
        w = o["window"]
        first = max(0, total - w) if w is not None else 0
        win = steps.window(first)
        n = len(win)
        params = dict(o)
        flags: list[Flag] = []
        zero = np.flatnonzero(win.status != BeliefStatus.OK).tolist()
        inputs: dict[str, Any] = {
            "evidence": "observed episodes", "source": evidence.episodes.source,
            "episodes": len(evidence.episodes), "observations": total, "window": n,
            "sensors": evidence.sensors.n_sensors, "model_tp": float(evidence.sensors.tp),
            "model_fp": float(evidence.sensors.fp), "statistic": o["statistic"],
            "log_probability": win.log_probability.tolist(), "zero_probability": zero}
        if zero:
            head = ", ".join(map(str, zero[:5])) + (", ..." if len(zero) > 5 else "")
            flags.append(Flag(ZERO_PROBABILITY, f"{len(zero)} observed step(s) were "
                              f"impossible under the model (surprise 0; window positions "
                              f"{head})"))
        if n < o["min_window"] or evidence.sensors.n_sensors == 0:
            why = (f"window of {n} observed step(s) is below min_window = {o['min_window']}"
                   if n < o["min_window"] else "the task has no sensors")
            flags.append(Flag(TOO_LITTLE_EVIDENCE, f"{why}: no information"))
            return FactorResult(self.name, "x_M", 0.0, "too few observations", inputs,
                                params, None, tuple(flags))
        pr = SensorPredictor(evidence.layout, evidence.sensors)
        if o["statistic"] == "sensor-score":
            ok = win.status == BeliefStatus.OK
            x, df, p_value, z = score_test(sensor_scores(pr, win.post[ok], win.bits[ok]))
            inputs.update({"test": f"score test of (tp, fp), chi-square with {df} df",
                           "chi2": x, "df": df, "z_tp": float(z[0]), "z_fp": float(z[1]),
                           "direction": _score_direction(z, p_value, o["alpha"])})
        else:
            rng = np.random.default_rng([o["seed"], *data_words(evidence)])
            cut = steps.status == BeliefStatus.PREDICTION_IMPOSSIBLE
            if o["statistic"] == "sensor-surprise":
                less, tie, _ = sensor_surprise(pr, steps.pred, steps.bits)
                less[cut, 0], tie[cut, 0] = 0.0, 0.0
                u = rng.random(less.shape)
                si = np.minimum(1.0, less + u * tie)[first:].ravel()
            else:
                less, tie, _ = joint_surprise(pr, steps.pred, steps.bits)
                less[cut], tie[cut] = 0.0, 0.0
                u = rng.random(less.shape)
                si = np.minimum(1.0, less + u * tie)[first:]
            p_value = cvm_p_value(si)
            t, _, omega2 = cvm_parts(si)
            inputs.update({"test": f"Cramer-von Mises on {si.size} surprise indices",
                           "cvm_statistic": t, "omega2": omega2,
                           "mean_surprise": float(si.mean()), "surprise": si.tolist(),
                           "direction": _surprise_direction(si, p_value, o["alpha"])})
        inputs["p_value"] = p_value
        value = confidence_from_p(p_value, o["alpha"])
        if p_value < o["alpha"]:
            flags.append(Flag(MODEL_DEPARTURE, f"departure from the model is significant "
                              f"({inputs['test']}: p = {p_value:.3g} < {o['alpha']:g})"))
        return FactorResult(self.name, "x_M", value, SCALE.label(value), inputs, params,
                            None, tuple(flags))


def _score_direction(z: np.ndarray, p_value: float, alpha: float) -> str:
    if p_value >= alpha:
        return "no significant departure"
    parts = []
    for name, zi in (("tp", z[0]), ("fp", z[1])):
        if abs(zi) >= 1.96:
            parts.append(f"the sensors' {name} looks {'higher' if zi > 0 else 'lower'} than "
                         f"the model's (z = {zi:+.2f})")
    return "; ".join(parts) or "the tp and fp scores depart jointly"


def _surprise_direction(si: np.ndarray, p_value: float, alpha: float) -> str:
    if p_value >= alpha:
        return "no significant departure"
    if float(si.mean()) < 0.5:
        return "observations are more surprising than the model expects (model over-confident)"
    return "observations are less surprising than the model expects (model under-confident)"
