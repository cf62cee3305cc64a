"""x_M on observations: the predictions against brute force and the exact filter, the
statistics' invariants, and the factor."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from famsec_model_validity import ObservationSurpriseFactor, confidence_from_p
from famsec_model_validity.observation import (
    MAX_JOINT_SENSORS,
    SensorPredictor,
    joint_surprise,
    predicted_steps,
    sensor_scores,
    sensor_surprise,
)
from famsec_model_validity.observation_factor import score_test
from famsec_model_validity.surprise import surprise_parts
from hypothesis import given, settings
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core import EvidenceError, ObservationEvidence
from famsec_core.beliefs import BeliefStatus, ExactBeliefFilter
from famsec_core.observation_model import SensorObservationModel
from famsec_core.observed_episodes import ObservedEpisode, ObservedEpisodes
from famsec_core.testing import check_factor

AUTHORS = (0, 2, 4, 5, 6, 7, 8, 9, 11)
LAYOUT = fc.create("task", "vip-escort", network="original").tabular().factored
MDP = fc.create("task", "vip-escort", network="original").tabular()
N = 13


def _moves() -> list[tuple[int, int]]:
    """Controlled moves (u, u') of the layout whose u' does not end every episode."""
    out = set()
    ends = LAYOUT.terminal.all(axis=1)
    for r in range(LAYOUT.n_controlled * LAYOUT.n_actions):
        u = r // LAYOUT.n_actions
        if ends[u]:
            continue
        for u2 in LAYOUT.controlled_next[LAYOUT.controlled_ptr[r]:LAYOUT.controlled_ptr[r + 1]]:
            if not ends[u2]:
                out.add((u, int(u2)))
    return sorted(out)


MOVES = _moves()


@st.composite
def steps(draw: st.DrawFn, max_sensors: int = 9) -> tuple:
    """A sensor model, a belief (non-terminal with u), a move and bits."""
    k = draw(st.integers(1, max_sensors))
    chosen = draw(st.lists(st.integers(0, N - 1), min_size=k, max_size=k, unique=True))
    fp = draw(st.floats(0.01, 0.5))
    tp = draw(st.floats(fp, 0.99))
    model = SensorObservationModel(N, chosen, tp, fp)
    u, u2 = draw(st.sampled_from(MOVES))
    w = np.array(draw(st.lists(st.floats(0.0, 1.0), min_size=N, max_size=N)))
    w = np.where(LAYOUT.terminal[u], 0.0, w)
    if w.sum() <= 0:
        w = (~LAYOUT.terminal[u]).astype(float)
    bits = np.array(draw(st.lists(st.integers(0, 1), min_size=k, max_size=k)), np.uint8)
    return model, w / w.sum(), u, u2, bits


def brute_force_probability(model: SensorObservationModel, pred: np.ndarray,
                            bits: np.ndarray) -> float:
    """P(o | pred) = sum_p' pred(p') prod_s P(o_s | p')."""
    total = 0.0
    for p in range(N):
        like = 1.0
        for s, o in zip(model.sensors, bits.tolist(), strict=True):
            q = model.tp if p == s else model.fp
            like *= q if o else 1.0 - q
        total += pred[p] * like
    return total


@settings(max_examples=150, deadline=None)
@given(steps())
def test_posterior_equals_the_exact_filter(case: tuple) -> None:
    model, b, u, u2, bits = case
    pr = SensorPredictor(LAYOUT, model)
    pred, ok = pr.predict(b[None], np.array([u]), np.array([u2]))
    post, log_p, possible = pr.posterior(pred, bits[None])
    ref = ExactBeliefFilter(LAYOUT, model).update_reference(b, u, u2, bits)
    if ref.status is BeliefStatus.OK:
        assert ok[0] and possible[0]
        np.testing.assert_allclose(post[0], ref.belief, atol=1e-12)
        # log P(o | b_pred) differs from the filter's log evidence by log P(going on)
        assert math.isclose(float(np.exp(log_p[0])),
                            brute_force_probability(model, pred[0], bits), rel_tol=1e-9)
    assert post[0].sum() == pytest.approx(1.0) and post[0][u2] == 0.0


@settings(max_examples=100, deadline=None)
@given(steps(), st.sampled_from([(0.85, 0.15), (1.0, 0.0), (0.5, 0.5), (1.0, 0.3)]))
def test_log_likelihood_equals_the_core_model(case: tuple, rates: tuple) -> None:
    model, _, _, _, bits = case
    exact = SensorObservationModel(N, model.sensors, *rates)
    pr = SensorPredictor(LAYOUT, exact)
    np.testing.assert_array_equal(pr.log_likelihood(bits[None])[0] == -np.inf,
                                  exact.log_likelihood(bits) == -np.inf)
    np.testing.assert_allclose(pr.log_likelihood(bits[None])[0], exact.log_likelihood(bits),
                               rtol=1e-12)


@settings(max_examples=150, deadline=None)
@given(steps())
def test_sequential_conditionals_multiply_to_the_joint(case: tuple) -> None:
    model, b, u, u2, bits = case
    pr = SensorPredictor(LAYOUT, model)
    pred, _ = pr.predict(b[None], np.array([u]), np.array([u2]))
    less, tie, q = sensor_surprise(pr, pred, bits[None])
    chain = float(np.prod(np.where(bits == 1, q[0], 1.0 - q[0])))
    assert math.isclose(chain, brute_force_probability(model, pred[0], bits), rel_tol=1e-9)
    assert np.all(less >= 0) and np.all(less + tie <= 1 + 1e-12)


def _all_bits(k: int) -> np.ndarray:
    return np.array(list(itertools.product((0, 1), repeat=k)), dtype=np.uint8)


@settings(max_examples=60, deadline=None)
@given(steps(max_sensors=5))
def test_joint_surprise_equals_brute_force(case: tuple) -> None:
    model, b, u, u2, bits = case
    pr = SensorPredictor(LAYOUT, model)
    pred, _ = pr.predict(b[None], np.array([u]), np.array([u2]))
    outcomes = _all_bits(model.n_sensors)
    probs = np.array([brute_force_probability(model, pred[0], o) for o in outcomes])
    ref = surprise_parts([tuple(o) for o in outcomes.tolist()], probs, tuple(bits.tolist()))
    less, tie, prob = joint_surprise(pr, pred, bits[None])
    assert math.isclose(prob[0], ref.probability, rel_tol=1e-9)
    assert math.isclose(less[0], ref.less, abs_tol=1e-9)
    assert math.isclose(tie[0], ref.tie, abs_tol=1e-9)


@settings(max_examples=40, deadline=None)
@given(steps(max_sensors=4), st.floats(0.0, 1.0))
def test_surprise_indices_are_uniform_under_the_model(case: tuple, t: float) -> None:
    """P(SI <= t) = t exactly, summing over every outcome and the tie draw: the joint
    index, and each sensor's sequential index."""
    model, b, u, u2, _ = case
    pr = SensorPredictor(LAYOUT, model)
    pred, _ = pr.predict(b[None], np.array([u]), np.array([u2]))
    outcomes = _all_bits(model.n_sensors)
    reps = np.repeat(pred, len(outcomes), axis=0)
    weight = np.array([brute_force_probability(model, pred[0], o) for o in outcomes])

    def cdf(less: np.ndarray, tie: np.ndarray) -> np.ndarray:
        return np.where(tie > 0, np.clip((t - less) / np.where(tie > 0, tie, 1), 0, 1),
                        (less <= t).astype(float))

    jl, jt, _ = joint_surprise(pr, reps, outcomes)
    assert float(weight @ cdf(jl, jt)) == pytest.approx(t, abs=1e-9)
    sl, stie, _ = sensor_surprise(pr, reps, outcomes)
    for k in range(model.n_sensors):
        assert float(weight @ cdf(sl[:, k], stie[:, k])) == pytest.approx(t, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(steps(max_sensors=5))
def test_score_has_mean_zero_and_is_the_derivative(case: tuple) -> None:
    model, b, u, u2, bits = case
    pr = SensorPredictor(LAYOUT, model)
    pred, _ = pr.predict(b[None], np.array([u]), np.array([u2]))
    outcomes = _all_bits(model.n_sensors)
    reps = np.repeat(pred, len(outcomes), axis=0)
    post, log_p, _ = pr.posterior(reps, outcomes)
    g = sensor_scores(pr, post, outcomes)
    weight = np.exp(log_p)
    np.testing.assert_allclose(weight @ g, 0.0, atol=1e-8)
    # the observed bits' score is d/dtheta log P(o | b_pred) (central differences)
    post1, _, _ = pr.posterior(pred, bits[None])
    (score,) = sensor_scores(pr, post1, bits[None])
    h = 1e-6
    for i, name in enumerate(("tp", "fp")):
        vals = []
        for sign in (1, -1):
            kw = {"tp": model.tp, "fp": model.fp}
            kw[name] += sign * h
            m = SensorObservationModel(N, model.sensors, allow_inverted=True, **kw)
            vals.append(math.log(brute_force_probability(m, pred[0], bits)))
        assert score[i] == pytest.approx((vals[0] - vals[1]) / (2 * h), rel=1e-4, abs=1e-5)


@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(0.001, 0.5))
def test_confidence_from_p(p: float, q: float, alpha: float) -> None:
    x = confidence_from_p(p, alpha)
    assert -1.0 <= x <= 1.0
    if p <= q:
        assert x <= confidence_from_p(q, alpha) + 1e-12
    assert confidence_from_p(alpha, alpha) == pytest.approx(0.9)
    assert confidence_from_p(1.0, alpha) == 1.0 and confidence_from_p(0.0, alpha) == -1.0
    zero_at = math.log(0.5) / math.log(0.95)  # 13.51
    assert confidence_from_p(alpha ** zero_at, alpha) == pytest.approx(0.0, abs=1e-9)


def test_labels_follow_the_calibration() -> None:
    from famsec_model_validity.observation_factor import SCALE

    assert SCALE.label(confidence_from_p(0.05, 0.05)) == "good match"
    assert SCALE.label(confidence_from_p(0.049, 0.05)) == "questionable match"
    assert SCALE.label(confidence_from_p(1e-8, 0.05)) == "poor match"
    assert SCALE.label(confidence_from_p(1e-20, 0.05)) == "model contradicted by observations"


def test_score_test_reference() -> None:
    g = np.array([[1.0, 0.0], [-1.0, 2.0], [2.0, 1.0]])
    x, df, p, z = score_test(g)
    total, info = g.sum(axis=0), g.T @ g
    assert df == 2 and x == pytest.approx(float(total @ np.linalg.solve(info, total)))
    assert p == pytest.approx(math.exp(-x / 2))  # chi-square with 2 df
    assert z[0] == pytest.approx(2.0 / math.sqrt(6.0))
    assert score_test(np.zeros((4, 2)))[1:3] == (0, 1.0)


# -- the factor -------------------------------------------------------------------------------

def walks(world: SensorObservationModel, steps: int, seed: int) -> ObservedEpisodes:
    rng = np.random.default_rng(seed)
    eps, seen = [], 0
    while seen < steps:
        s = MDP.initial_state
        acts, us, rows, ended = [], [s // N], [], False
        for _ in range(100):
            a = int(rng.integers(MDP.n_actions))
            nxt, prob, _ = MDP.row(s, a)
            s = int(nxt[min(np.searchsorted(np.cumsum(prob), rng.random(), side="right"),
                            len(nxt) - 1)])
            acts.append(a)
            us.append(s // N)
            if MDP.terminal[s]:
                ended = True
                break
            rows.append(world.sample(s % N, rng))
        eps.append(ObservedEpisode(acts, us, np.array(rows, np.uint8).reshape(
            len(rows), world.n_sensors), ended))
        seen += len(rows)
    return ObservedEpisodes(eps, source=f"walks {seed}")


PRIOR = np.eye(MDP.n_states)[MDP.initial_state]


def evidence(tp: float, fp: float, steps: int = 400, seed: int = 0,
             model: SensorObservationModel | None = None) -> ObservationEvidence:
    world = SensorObservationModel(N, AUTHORS, tp, fp)
    return ObservationEvidence(walks(world, steps, seed), LAYOUT,
                               model or SensorObservationModel(N, AUTHORS), PRIOR)


def test_conformance() -> None:
    check_factor(ObservationSurpriseFactor(), [evidence(0.85, 0.15, 60),
                                               evidence(0.5, 0.3, 60, 1)])
    check_factor(ObservationSurpriseFactor(statistic="sensor-surprise"),
                 [evidence(0.85, 0.15, 60)])


@pytest.mark.parametrize("statistic", ["sensor-score", "sensor-surprise", "joint-surprise"])
def test_correct_model_and_a_large_mismatch(statistic: str) -> None:
    f = ObservationSurpriseFactor(statistic=statistic)
    good = f.assess(evidence(0.85, 0.15, 600, seed=3))
    bad = f.assess(evidence(0.85, 0.4, 600, seed=3))
    assert bad.value < 0.9 and bad.has_flag("model-departure")
    assert bad.value < good.value
    assert good.inputs["window"] == len(good.inputs["log_probability"]) >= 600
    again = f.assess(evidence(0.85, 0.4, 600, seed=3))
    assert again.value == bad.value  # same seed, same numbers


def test_score_direction_names_the_parameter() -> None:
    res = ObservationSurpriseFactor().assess(evidence(0.4, 0.15, 1500, seed=2))
    assert res.inputs["z_tp"] < -1.96 and "tp looks lower" in res.inputs["direction"]


def test_impossible_observations_are_flagged() -> None:
    exact = SensorObservationModel(N, AUTHORS, 1.0, 0.0)  # a false alarm is impossible
    ev = evidence(0.85, 0.15, 200, model=exact)
    for statistic in ("sensor-score", "sensor-surprise", "joint-surprise"):
        res = ObservationSurpriseFactor(statistic=statistic).assess(ev)
        assert res.has_flag("zero-probability") and res.inputs["zero_probability"]
        assert res.value < 0.9
    steps = predicted_steps(ev)
    flagged = steps.status == BeliefStatus.OBSERVATION_IMPOSSIBLE
    assert flagged.any() and np.all(np.isinf(steps.log_probability[flagged]))


def test_window_and_min_window() -> None:
    ev = evidence(0.85, 0.15, 300)
    res = ObservationSurpriseFactor(window=50).assess(ev)
    assert res.inputs["window"] == 50 and res.inputs["observations"] >= 300
    full = predicted_steps(ev)
    np.testing.assert_array_equal(res.inputs["log_probability"],
                                  full.log_probability[-50:])
    few = ObservationSurpriseFactor(min_window=10_000).assess(ev)
    assert few.value == 0.0 and few.has_flag("too-little-evidence")


def test_joint_surprise_refuses_large_fields() -> None:
    big = fc.create("task", "vip-escort", network="medium").tabular().factored
    n = big.n_uncontrolled
    model = SensorObservationModel(n, range(MAX_JOINT_SENSORS + 1))
    start = int(np.flatnonzero(~big.terminal.all(axis=1))[0])
    ep = ObservedEpisodes([ObservedEpisode([], [start], np.zeros((0, model.n_sensors)))])
    prior = (~big.terminal[start]).astype(float)
    ev = ObservationEvidence(ep, big, model, prior / prior.sum())
    pr = SensorPredictor(big, model)
    with pytest.raises(EvidenceError, match="at most 16 sensors"):
        joint_surprise(pr, np.full((1, n), 1 / n), np.zeros((1, model.n_sensors), np.uint8))
    res = ObservationSurpriseFactor(statistic="joint-surprise").assess(ev)
    assert res.has_flag("too-little-evidence")  # no step: refused only when it would run
