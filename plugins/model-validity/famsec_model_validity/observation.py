"""What the agent's model predicted for each observation of a partially observed task.

The agent's model is a :class:`~famsec_core.tabular.FactoredLayout` (the controlled part
``u`` observed, the hidden part ``p`` moving by the kernel ``T``), a
:class:`~famsec_core.observation_model.SensorObservationModel` (sensors ``S``, ``tp``,
``fp``) and a prior. After a step ``u -> u'`` that did not end the episode, from the
belief ``b``, the model predicts the hidden node::

    b_pred(p') ∝ [(u', p') not terminal] * sum_p T(p' | p) b(p)

(with ``swap_to_diagonal`` the pair ``p = u'``, ``p' = u`` ends the episode and drops
out), and the sensor bits ``o`` with ``P(o | b_pred) = sum_p' b_pred(p') P(o | p')``. The
belief then becomes the posterior ``b'(p') ∝ b_pred(p') P(o | p')`` (the exact belief
update, the same as :class:`~famsec_core.beliefs.ExactBeliefFilter`). Three statistics of
one step, all exact whatever the size of the field:

- *sensor surprise*: the bits one sensor at a time (ascending order), each against its
  conditional prediction given the sensors before it, ``q_k = P(o_k = 1 | o_<k, b_pred)
  = fp + (tp - fp) b_k(s_k)`` with ``b_k ∝ b_pred * prod_{j<k} P(o_j | .)``; the
  randomised surprise index of bit ``k`` under Bernoulli(``q_k``) is ``less + U tie``
  (section "surprise index"). By the chain rule these ``|S|`` indices per step are
  independent Uniform(0, 1) when the data come from the model (Rosenblatt's transform);
- *joint surprise*: the randomised surprise index of the whole bit vector under
  ``P(o | b_pred)``, enumerating the ``2^|S|`` outcomes (only for small fields);
- *sensor score*: the gradient of ``log P(o | b_pred)`` with respect to ``(tp, fp)``,
  the belief held fixed: ``sum_p' b'(p') d/dtheta log P(o | p')``, with
  ``d/dtp log P(o | p') = o_k / tp - (1 - o_k) / (1 - tp)`` for ``p' = s_k`` (0 off the
  sensors) and ``d/dfp log P(o | p') = sum_{k: s_k != p'} (o_k / fp - (1 - o_k) / (1 - fp))``.
  Since ``sum_o P(o | b, tp, fp) = 1`` for every ``(tp, fp)``, its expectation under the
  model given the past is 0 at every step: the sum over a window is a martingale.

A step whose bits have probability 0 under the prediction (e.g. a false alarm with the
model's ``fp = 0``) keeps the prediction as its belief (restricted to the nodes that let
the episode go on) and is flagged; its first impossible bit has surprise 0. A step the
model says cannot have gone on at all (every predicted node ends the episode) is flagged
too and starts from the uniform belief over the nodes that let it go on.
"""

from __future__ import annotations

from collections.abc import Iterator

import attrs
import numpy as np

from famsec_core import EvidenceError, ObservationEvidence
from famsec_core.beliefs import BeliefStatus
from famsec_core.observation_model import SensorObservationModel
from famsec_core.surprise import TIE_RTOL
from famsec_core.tabular import FactoredLayout

__all__ = ["SensorPredictor", "PredictedSteps", "predicted_steps", "sensor_surprise",
           "joint_surprise", "sensor_scores", "bernoulli_surprise", "MAX_JOINT_SENSORS"]

#: The largest field whose joint outcomes (``2^|S|``) the joint surprise enumerates.
MAX_JOINT_SENSORS = 16


class SensorPredictor:
    """Predictions and posteriors of the model ``(layout, sensors)``, over many beliefs
    at once (rows of 2-D arrays; ``u``, ``u_next`` one controlled index per row)."""

    def __init__(self, layout: FactoredLayout, sensors: SensorObservationModel) -> None:
        if sensors.n_nodes != layout.n_uncontrolled:
            raise EvidenceError(f"the sensor field covers {sensors.n_nodes} nodes; the "
                                f"hidden part has {layout.n_uncontrolled}")
        self.layout, self.sensors = layout, sensors
        n = layout.n_uncontrolled
        rows = np.repeat(np.arange(n), np.diff(layout.uncontrolled_ptr))
        dense = np.zeros((n, n))
        np.add.at(dense, (rows, layout.uncontrolled_next), layout.uncontrolled_prob)
        self.kernel = dense
        self.terminal = np.asarray(layout.terminal, dtype=bool)
        # q[p', k]: sensor k's detection probability with the hidden part at p'
        q = np.full((n, sensors.n_sensors), float(sensors.fp))
        q[sensors.sensor_index, np.arange(sensors.n_sensors)] = float(sensors.tp)
        self.detection = q
        self._outcomes: np.ndarray | None = None

    def outcome_likelihoods(self) -> np.ndarray:
        """``P(o | p')`` of every bit vector ``o`` (``2^|S|`` rows; bit ``k`` of row ``c`` is
        ``(c >> k) & 1``) at every hidden node (built once)."""
        if self._outcomes is None:
            k = self.sensors.n_sensors
            codes = np.arange(2 ** k)
            bits = ((codes[:, None] >> np.arange(k)[None, :]) & 1).astype(np.uint8)
            self._outcomes = np.exp(self.log_likelihood(bits))
        return self._outcomes

    def start(self, prior: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``prior`` rows restricted to the hidden nodes not terminal with ``u``."""
        b = np.where(self.terminal[u], 0.0, prior)
        return b / b.sum(axis=1, keepdims=True)

    def predict(self, belief: np.ndarray, u: np.ndarray, u_next: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        """``(b_pred, ok)``: the normalised prediction restricted to the hidden nodes that
        let the episode go on, and whether any such node had mass (else uniform over
        them)."""
        b = np.where(self.terminal[u], 0.0, belief)
        pred = b @ self.kernel
        if self.layout.swap_to_diagonal:
            r = np.arange(b.shape[0])
            pred[r, u] -= b[r, u_next] * self.kernel[u_next, u]
        alive = ~self.terminal[u_next]
        pred = np.maximum(pred, 0.0) * alive
        total = pred.sum(axis=1)
        ok = total > 0
        pred[ok] /= total[ok, None]
        if not ok.all():
            fallback = alive[~ok].astype(float)
            count = fallback.sum(axis=1, keepdims=True)
            pred[~ok] = fallback / np.where(count > 0, count, 1.0)
        return pred, ok

    def log_likelihood(self, bits: np.ndarray) -> np.ndarray:
        """``log P(o | p')`` per row of ``bits`` and hidden node (``-inf`` if impossible).

        In ``O(n (N + |S|))``: with ``f_k = P(o_k | hidden elsewhere)`` and ``g_k =
        P(o_k | hidden at s_k)``, it is ``sum_k log f_k`` off the sensors and that sum
        with ``log f_k`` replaced by ``log g_k`` at ``s_k``; sensors with ``f_k = 0`` are
        counted, not logged, so an impossible reading gives ``-inf``, never NaN. The
        formula of ``SensorObservationModel.log_likelihood`` (one bit vector) over many
        rows at once; ``tests/test_observation.py::test_log_likelihood_equals_the_core_model``
        checks they agree.
        """
        s = self.sensors
        o = np.asarray(bits).astype(bool)
        f = np.where(o, float(s.fp), 1.0 - float(s.fp))
        g = np.where(o, float(s.tp), 1.0 - float(s.tp))
        with np.errstate(divide="ignore"):
            lf, lg = np.log(f), np.log(g)
        zero = f <= 0.0
        count = zero.sum(axis=1)
        base = np.where(zero, 0.0, lf).sum(axis=1)
        out = np.where(count[:, None] > 0, -np.inf, base[:, None]) * np.ones(
            (1, self.layout.n_uncontrolled))
        others = count[:, None] - zero
        at = np.where(others > 0, -np.inf, base[:, None] - np.where(zero, 0.0, lf) + lg)
        out[:, s.sensor_index] = at
        return out

    def posterior(self, pred: np.ndarray, bits: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(b', log P(o | b_pred), possible)``; where the bits are impossible the
        posterior is the prediction itself."""
        ll = self.log_likelihood(bits)
        ll = np.where(pred > 0, ll, -np.inf)
        top = ll.max(axis=1)
        possible = np.isfinite(top)
        safe = np.where(possible, top, 0.0)
        w = np.where(np.isfinite(ll), pred * np.exp(ll - safe[:, None]), 0.0)
        total = w.sum(axis=1)
        post = pred.copy()
        post[possible] = w[possible] / total[possible, None]
        with np.errstate(divide="ignore"):
            log_p = np.where(possible, np.log(np.where(possible, total, 1.0)) + safe, -np.inf)
        return post, log_p, possible


@attrs.frozen(eq=False)
class PredictedSteps:
    """Every observed step of some episodes, in order: the model's prediction of the
    hidden node (``pred``, one row per step), the bits, the posterior (``post``), the
    log-probability of the bits under the prediction and the update's status."""

    pred: np.ndarray
    bits: np.ndarray
    post: np.ndarray
    log_probability: np.ndarray
    status: np.ndarray

    def __len__(self) -> int:
        return int(self.bits.shape[0])

    def window(self, first: int) -> PredictedSteps:
        """The steps from ``first`` on."""
        return PredictedSteps(self.pred[first:], self.bits[first:], self.post[first:],
                              self.log_probability[first:], self.status[first:])


def _episode_steps(pr: SensorPredictor, evidence: ObservationEvidence
                   ) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]]:
    for ep in evidence.episodes.episodes:
        u0 = ep.controlled[:1]
        b = pr.start(evidence.start_prior(int(u0[0]))[None, :], u0)
        for t in range(ep.n_observations):
            u, u2 = ep.controlled[t:t + 1], ep.controlled[t + 1:t + 2]
            pred, ok = pr.predict(b, u, u2)
            bits = ep.bits[t:t + 1]
            post, log_p, possible = pr.posterior(pred, bits)
            status = (BeliefStatus.OK if ok[0] and possible[0] else
                      BeliefStatus.OBSERVATION_IMPOSSIBLE if ok[0] else
                      BeliefStatus.PREDICTION_IMPOSSIBLE)
            if not ok[0]:
                log_p[:] = -np.inf
            yield pred[0], bits[0], post[0], log_p, int(status)
            b = post


def predicted_steps(evidence: ObservationEvidence) -> PredictedSteps:
    """The model's predictions along every observed step of ``evidence``'s episodes (the
    belief rebuilt from each episode's start; see the module docstring)."""
    pr = SensorPredictor(evidence.layout, evidence.sensors)
    rows = list(_episode_steps(pr, evidence))
    n, k = evidence.layout.n_uncontrolled, evidence.sensors.n_sensors
    if not rows:
        z = np.zeros((0, n))
        return PredictedSteps(z, np.zeros((0, k), np.uint8), z, np.zeros(0),
                              np.zeros(0, np.int64))
    pred, bits, post, log_p, status = zip(*rows, strict=True)
    return PredictedSteps(np.array(pred), np.array(bits, dtype=np.uint8), np.array(post),
                          np.concatenate(log_p), np.array(status, dtype=np.int64))


def bernoulli_surprise(q: np.ndarray, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(less, tie)`` of the observed bit ``o`` under Bernoulli(``q``): the mass of the
    less probable outcome when ``o`` is the more probable one (``tie`` its own mass),
    both outcomes when they tie."""
    p_obs = np.where(o == 1, q, 1.0 - q)
    p_other = 1.0 - p_obs
    tied = np.abs(p_obs - p_other) <= TIE_RTOL * np.maximum(p_obs, p_other)
    less = np.where(tied, 0.0, np.where(p_other < p_obs, p_other, 0.0))
    tie = np.where(tied, 1.0, p_obs)
    return less, tie


def sensor_surprise(pr: SensorPredictor, pred: np.ndarray, bits: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(less, tie, q)`` per step and sensor (shape ``(n, |S|)``): the sequential
    conditional predictions ``q_k`` and the surprise ingredients of each bit. An
    impossible bit has ``less = tie = 0`` and leaves the belief as it was."""
    n, k = bits.shape
    b = pred.copy()
    less, tie, qs = np.empty((n, k)), np.empty((n, k)), np.empty((n, k))
    det = pr.detection
    for j in range(k):
        q = b @ det[:, j]
        o = bits[:, j]
        lj, tj = bernoulli_surprise(q, o)
        p_obs = np.where(o == 1, q, 1.0 - q)
        impossible = p_obs <= 0.0
        less[:, j] = np.where(impossible, 0.0, lj)
        tie[:, j] = np.where(impossible, 0.0, tj)
        qs[:, j] = q
        w = b * np.where(o[:, None] == 1, det[None, :, j], 1.0 - det[None, :, j])
        total = w.sum(axis=1)
        keep = total > 0
        b[keep] = w[keep] / total[keep, None]
    return less, tie, qs


def joint_surprise(pr: SensorPredictor, pred: np.ndarray, bits: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(less, tie, probability)`` per step of the whole bit vector under
    ``P(o | b_pred)``, by enumerating the ``2^|S|`` outcomes (EvidenceError above
    :data:`MAX_JOINT_SENSORS` sensors)."""
    k = pr.sensors.n_sensors
    if k > MAX_JOINT_SENSORS:
        raise EvidenceError(f"the joint surprise enumerates 2^{k} sensor outcomes; it "
                            f"allows at most {MAX_JOINT_SENSORS} sensors (use the "
                            "sensor-surprise or sensor-score statistic)")
    lik = pr.outcome_likelihoods()                          # (2^k, N)
    code = (bits.astype(np.int64) << np.arange(k)[None, :]).sum(axis=1)
    n = bits.shape[0]
    less, tie, prob = np.empty(n), np.empty(n), np.empty(n)
    chunk = max(1, 2_000_000 // max(1, lik.shape[0]))
    for lo in range(0, n, chunk):
        hi = min(n, lo + chunk)
        p = pred[lo:hi] @ lik.T                             # (m, 2^k)
        px = p[np.arange(hi - lo), code[lo:hi]]
        tied = np.abs(p - px[:, None]) <= TIE_RTOL * np.maximum(p, px[:, None])
        less[lo:hi] = np.where((p < px[:, None]) & ~tied, p, 0.0).sum(axis=1)
        tie[lo:hi] = np.where(tied & (px[:, None] > 0), p, 0.0).sum(axis=1)
        prob[lo:hi] = px
    zero = prob <= 0
    less[zero], tie[zero] = 0.0, 0.0
    return less, tie, prob


def sensor_scores(pr: SensorPredictor, post: np.ndarray, bits: np.ndarray) -> np.ndarray:
    """The score of each step with respect to ``(tp, fp)`` (shape ``(n, 2)``), the
    expectation of ``d/dtheta log P(o | p')`` under the posterior (terms at nodes of
    posterior mass 0 are left out, so an impossible reading never gives NaN)."""
    s = pr.sensors
    tp, fp = np.float64(s.tp), np.float64(s.fp)  # numpy division: 1 / 0 is inf, not an error
    o = bits.astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        d_tp_k = np.where(o == 1, 1.0 / tp, -1.0 / (1.0 - tp))      # (n, K), p' = s_k
        d_fp_k = np.where(o == 1, 1.0 / fp, -1.0 / (1.0 - fp))      # (n, K), p' != s_k
    n, n_nodes = post.shape
    d_tp = np.zeros((n, n_nodes))
    d_tp[:, s.sensor_index] = d_tp_k
    on = np.zeros((n, n_nodes))
    on[:, s.sensor_index] = d_fp_k
    mass = post > 0
    finite_fp = np.isfinite(d_fp_k)
    # sum over the sensors off p': every sensor's term, minus p''s own if it carries one
    total = np.where(finite_fp, d_fp_k, 0.0).sum(axis=1)
    d_fp = total[:, None] - np.where(np.isfinite(on), on, 0.0)
    bad_fp = np.zeros((n, n_nodes), dtype=bool)
    if not finite_fp.all():
        infinite_count = (~finite_fp).sum(axis=1)
        own = np.zeros((n, n_nodes), dtype=bool)
        own[:, s.sensor_index] = ~finite_fp
        bad_fp = (infinite_count[:, None] - own) > 0
    with np.errstate(invalid="ignore"):  # 0 * inf at nodes left out by the mask
        score_tp = np.where(mass & np.isfinite(d_tp), post * d_tp, 0.0).sum(axis=1)
        score_fp = np.where(mass & ~bad_fp, post * d_fp, 0.0).sum(axis=1)
    return np.stack([score_tp, score_fp], axis=1)
