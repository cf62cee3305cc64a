"""The x_M factors: range, the distance estimate, drill-down, bad input, online, JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest
from famsec_model_validity import (
    GaussianMonitor,
    GaussianSurpriseFactor,
    SurpriseIndexFactor,
    TransitionMonitor,
    omega2_hat,
    score_transitions,
    surprise_parts,
    to_confidence,
)
from famsec_model_validity.factor import MODEL_DEPARTURE, ZERO_PROBABILITY
from famsec_model_validity.strata import (
    Strata,
    assign_strata,
    stratum_tests,
    window_distance,
)
from famsec_model_validity.uniformity import (
    bootstrap_confidence,
    cvm_parts,
    expected_cvm,
    expected_cvm_bootstrap,
    expected_cvm_resampled,
    fisher_combination,
    omega2_hat_batch,
    uniformity_tests,
)
from hypothesis import given
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core import (
    EvidenceError,
    FactorResult,
    GaussianPredictionEvidence,
    SurpriseParts,
    Transition,
    TransitionEvidence,
)
from famsec_core.values import TOO_LITTLE_EVIDENCE


class DictModel:
    """A TransitionModel from a dict (state, action) -> {next: prob}."""

    def __init__(self, table: dict) -> None:
        self.table = table

    def next_state_distribution(self, state, action):
        row = self.table[(state, action)]
        return list(row), np.array(list(row.values()))


MODEL = DictModel({(0, 0): {"a": 0.5, "b": 0.3, "c": 0.2},
                   (0, 1): {"a": 0.1, "b": 0.1, "c": 0.8}})


def _observations(n: int, probs_by_action: dict, seed: int = 11) -> list[Transition]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        a = int(rng.integers(2))
        names, p = zip(*probs_by_action[a].items())
        out.append(Transition(0, a, names[rng.choice(len(names), p=np.array(p))]))
    return out


TRUE = {0: {"a": 0.5, "b": 0.3, "c": 0.2}, 1: {"a": 0.1, "b": 0.1, "c": 0.8}}


# -- range and the distance ------------------------------------------------------------
@given(st.lists(st.floats(0.0, 1.0), min_size=2, max_size=300),
       st.floats(0.001, 1.0))
def test_value_and_interval_within_range(si: list[float], half: float) -> None:
    from famsec_model_validity.factor import window_result

    f = SurpriseIndexFactor(half_distance=half, min_window=2, resamples=20)
    r = window_result(f.name, f.options, np.array(si), total=len(si))
    assert -1.0 <= r.value <= 1.0 and r.in_range
    assert r.interval is not None and -1.0 <= r.interval.low <= r.value <= r.interval.high <= 1.0


@given(st.lists(st.floats(-50, 50), min_size=1, max_size=100),
       st.floats(-5, 5), st.floats(0.01, 20))
def test_gaussian_factor_within_range(x: list[float], mu: float, sd: float) -> None:
    n = len(x)
    ev = GaussianPredictionEvidence(np.array(x), np.full(n, mu), np.full(n, sd))
    r = GaussianSurpriseFactor(resamples=10, min_window=2).assess(ev)
    assert r.in_range
    assert len(r.inputs["surprise"]) == n


def test_omega2_estimate_is_unbiased_and_window_free() -> None:
    """E[omega2] is the population distance for every window size (Beta(0.8, 1) SIs)."""
    rng = np.random.default_rng(8)
    from scipy import integrate, stats

    true = integrate.quad(lambda t: (stats.beta(0.8, 1).cdf(t) - t) ** 2, 0, 1)[0]
    for n in (10, 50, 400):
        est = np.mean([omega2_hat(rng.beta(0.8, 1, n)) for _ in range(2000)])
        assert est == pytest.approx(true, rel=0.15)
    null = np.mean([omega2_hat(rng.random(30)) for _ in range(4000)])
    assert abs(null) < 2e-4


def test_cvm_statistic_matches_scipy() -> None:
    u = np.random.default_rng(1).random(137)
    t, w2, _ = cvm_parts(u)
    assert t == pytest.approx(uniformity_tests(u)["cvm_statistic"])
    assert w2 == pytest.approx(t / 137)


def test_mapping() -> None:
    assert to_confidence(0.0, 0.05) == 1.0
    assert to_confidence(-0.01, 0.05) == 1.0
    assert to_confidence(0.05 ** 2, 0.05) == pytest.approx(0.0)
    assert to_confidence(1 / 3, 0.05) == pytest.approx(-1.0, abs=1e-12)
    xs = to_confidence(np.linspace(0, 0.02, 50), 0.05)
    assert np.all(np.diff(xs) < 0)
    assert np.all(np.diff(to_confidence(np.linspace(0, 0.3, 50), 0.05)) <= 0)


@given(st.lists(st.floats(0.0, 1.0), min_size=2, max_size=200))
def test_expected_distance_without_ties_is_the_plain_estimate(u: list[float]) -> None:
    x = np.array(u)
    om, plug = expected_cvm(x, np.zeros_like(x))
    _, w2, ref = cvm_parts(x)
    assert om == pytest.approx(ref, abs=1e-12) and plug == pytest.approx(w2, abs=1e-12)


def _intervals(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Tie intervals of a few shapes, some points (zero probability), some wide."""
    rng = np.random.default_rng(seed)
    less = rng.choice([0.0, 0.2, 0.3, 0.6, 0.9], n)
    tie = np.minimum(rng.choice([0.0, 1e-8, 0.1, 0.3, 0.4], n), 1.0 - less)
    return less, tie


def test_expected_distance_is_the_average_over_the_tie_randomisation() -> None:
    less, tie = _intervals(40, 3)
    rng = np.random.default_rng(4)
    draws = omega2_hat_batch(np.minimum(1.0, less + rng.random((40000, 40)) * tie))
    om, _ = expected_cvm(less, tie)
    assert abs(draws.mean() - om) < 4 * draws.std() / np.sqrt(draws.size)


def test_resampled_expected_distance_matches_one_at_a_time() -> None:
    less, tie = _intervals(60, 5)
    idx = np.random.default_rng(6).integers(0, 60, size=(25, 60))
    one = [expected_cvm(less[r], tie[r])[0] for r in idx]
    assert expected_cvm_resampled(less, tie, idx) == pytest.approx(one, abs=1e-12)
    assert expected_cvm_resampled(less, tie, idx, max_table=1) == pytest.approx(one, abs=1e-12)


def test_bootstrap_by_counts_matches_resampling_indices() -> None:
    """Multinomial counts of the distinct intervals are index resampling in distribution."""
    less, tie = _intervals(60, 8)
    by_counts = expected_cvm_bootstrap(less, tie, 4000, np.random.default_rng(1))
    idx = np.random.default_rng(2).integers(0, 60, size=(4000, 60))
    by_index = expected_cvm_resampled(less, tie, idx)
    one_by_one = expected_cvm_bootstrap(less, tie, 300, np.random.default_rng(3), max_table=1)
    from scipy import stats

    assert stats.ks_2samp(by_counts, by_index).pvalue > 0.01
    assert stats.ks_2samp(one_by_one, by_index).pvalue > 0.01


def test_fisher_combination() -> None:
    assert fisher_combination(np.array([0.3])) == 0.3
    assert fisher_combination(np.array([0.2, 0.0])) == 0.0
    from scipy import stats

    p = np.random.default_rng(7).random((1000, 3))
    combined = [fisher_combination(row) for row in p]
    assert stats.kstest(combined, "uniform").pvalue > 0.01


# -- strata ----------------------------------------------------------------------------
def test_strata_assignment() -> None:
    a, b, c = (0.3, 0.7), (1.0,), (0.2, 0.8)
    s = assign_strata([a, b, a, c, b] * 3, resolution=1e-6, min_size=4)
    assert s.labels == (a, b, c)  # a sole small stratum keeps its structure
    assert s.index.tolist() == [0, 1, 0, 2, 1] * 3
    s = assign_strata([a, b, a, c, b] * 3 + [(0.5, 0.5)], resolution=1e-6, min_size=4)
    assert s.labels == (a, b, "other") and s.index[-1] == 2 and s.index[3] == 2
    s = assign_strata([a] * 5 + [c], resolution=1e-6, min_size=4)  # one left-over
    assert s.labels == (a,) and s.index.tolist() == [0] * 6
    s = assign_strata([a, (0.3000004, 0.6999996), None, None], resolution=1e-3, min_size=2)
    assert s.labels == (a, "unknown") and s.index.tolist() == [0, 0, 1, 1]


def test_stratified_distance_is_unbiased_under_a_correct_model() -> None:
    """Strata of a correct model are uniform: the weighted estimate averages to 0."""
    rng = np.random.default_rng(9)
    reps = 500
    obs = _observations(30 * reps, TRUE, seed=10)
    parts = score_transitions(MODEL, obs)
    less = np.array([q.less for q in parts]).reshape(reps, 30)
    tie = np.array([q.tie for q in parts]).reshape(reps, 30)
    st = [q.structure for q in parts]
    est = {"expected": [], "randomised": []}
    for r in range(reps):
        strata = assign_strata(st[30 * r:30 * r + 30], resolution=1e-6, min_size=2)
        si = np.minimum(1.0, less[r] + rng.random(30) * tie[r])
        for e in est:
            est[e].append(window_distance(less[r], tie[r], si, strata, e).omega2)
    for e, v in est.items():
        v = np.array(v)
        assert abs(v.mean()) < 4 * v.std() / np.sqrt(v.size), e
    # the expected estimate is less noisy than the randomised one
    assert np.std(est["expected"]) < 0.8 * np.std(est["randomised"])


def test_strata_stop_opposite_departures_from_cancelling() -> None:
    """The world prefers outcome x in both rows; the model ranks x least likely in one row
    and most likely in the other. Pooled, the two departures cancel; by stratum they do
    not (each row's distance is 0.3^2 / 3 = 0.03)."""
    model = DictModel({(0, 0): {"x": 0.4, "y": 0.6},
                       (0, 1): {"x": 0.4, "y": 0.3, "z": 0.3}})
    world = {0: {"x": 0.7, "y": 0.3}, 1: {"x": 0.7, "y": 0.15, "z": 0.15}}
    ev = TransitionEvidence(_observations(2000, world, seed=12), model)
    strat = SurpriseIndexFactor(resamples=0).assess(ev)
    pooled = SurpriseIndexFactor(resamples=0, strata="none").assess(ev)
    assert strat.inputs["omega2"] == pytest.approx(0.03, rel=0.15)
    assert strat.value < -0.9
    assert pooled.inputs["omega2"] < 0.4 * strat.inputs["omega2"]
    assert [s["structure"] for s in strat.inputs["strata"]] == [[0.4, 0.6], [0.6, 0.4]] or \
        [s["structure"] for s in strat.inputs["strata"]] == [[0.6, 0.4], [0.4, 0.6]]
    assert strat.inputs["direction"].startswith("mixed")
    assert "Fisher" in strat.inputs["test"] and strat.inputs["p_value"] < 1e-6


def test_stratified_distance_is_at_least_the_pooled_one() -> None:
    """By convexity, for the plug-in distances (the estimates only on average)."""
    obs = _observations(400, {0: {"a": 0.2, "b": 0.3, "c": 0.5}, 1: TRUE[1]}, seed=13)
    parts = score_transitions(MODEL, obs)
    less = np.array([q.less for q in parts])
    tie = np.array([q.tie for q in parts])
    si = np.minimum(1.0, less + np.random.default_rng(1).random(400) * tie)
    strata = assign_strata([q.structure for q in parts], resolution=1e-6, min_size=2)
    one = Strata(np.zeros(400, dtype=np.int64), ("all",))
    for e in ("expected", "randomised"):
        assert window_distance(less, tie, si, strata, e).plugin >= \
            window_distance(less, tie, si, one, e).plugin
    (_t0, p0), (_t1, p1) = stratum_tests(si, strata)[0]
    assert stratum_tests(si, strata)[1] == pytest.approx(fisher_combination(np.array([p0, p1])))


def test_fast_path_without_structure_gets_it_from_the_distribution() -> None:
    class Fast(DictModel):
        def surprise_parts(self, state, action, next_state):
            ys, p = self.next_state_distribution(state, action)
            q = surprise_parts(ys, p, next_state)
            return SurpriseParts(q.probability, q.less, q.tie)

    obs = _observations(200, TRUE)
    fast = score_transitions(Fast(MODEL.table), obs)
    assert [q.structure for q in fast] == [q.structure for q in score_transitions(MODEL, obs)]


def test_bootstrap_interval_is_seeded() -> None:
    u = np.random.default_rng(2).beta(0.9, 1.0, 300)
    a = bootstrap_confidence(u, 0.05, 100, np.random.default_rng(4))
    b = bootstrap_confidence(u, 0.05, 100, np.random.default_rng(4))
    assert a == b and a[0] <= a[1]


# -- the transition factor -------------------------------------------------------------
def test_correct_model_scores_high_and_wrong_model_low() -> None:
    obs = _observations(1500, TRUE)
    good = SurpriseIndexFactor().assess(TransitionEvidence(obs, MODEL))
    assert good.value > 0.8 and good.label in {"good match", "fair match"}
    assert good.inputs["p_value"] > 0.05
    wrong_world = {0: {"a": 0.2, "b": 0.3, "c": 0.5}, 1: {"a": 0.4, "b": 0.4, "c": 0.2}}
    bad = SurpriseIndexFactor().assess(TransitionEvidence(_observations(1500, wrong_world),
                                                          MODEL))
    assert bad.value < -0.5 and bad.inputs["p_value"] < 1e-6
    assert bad.has_flag(MODEL_DEPARTURE) and not good.has_flag(MODEL_DEPARTURE)
    assert any("significant" in f.message for f in bad.flags)
    assert "over-confident" in bad.inputs["direction"]


def test_drill_down() -> None:
    obs = _observations(300, TRUE)
    r = SurpriseIndexFactor(window=120, seed=5).assess(TransitionEvidence(obs, MODEL))
    i = r.inputs
    assert i["window"] == 120 and i["observations"] == 300
    assert len(i["surprise"]) == len(i["probability"]) == 120
    assert all(0.0 <= s <= 1.0 for s in i["surprise"])
    for key in ("statistic", "p_value", "omega2", "distance", "ks_statistic", "ks_p_value",
                "mean_surprise", "direction", "half_distance", "w2", "test",
                "pooled_p_value", "pooled_cvm_statistic"):
        assert key in i
    assert len(i["stratum"]) == 120 and sum(s["count"] for s in i["strata"]) == 120
    assert {tuple(s["structure"]) for s in i["strata"]} == {(0.2, 0.3, 0.5), (0.2, 0.8)}
    for s in i["strata"]:
        assert set(s) == {"structure", "count", "omega2", "statistic", "p_value",
                          "mean_surprise"}
    assert r.interval is not None and r.params["seed"] == 5


def test_seed_reproducible() -> None:
    obs = _observations(200, TRUE)
    a = SurpriseIndexFactor(seed=3).assess(TransitionEvidence(obs, MODEL))
    b = SurpriseIndexFactor(seed=3).assess(TransitionEvidence(obs, MODEL))
    c = SurpriseIndexFactor(seed=4).assess(TransitionEvidence(obs, MODEL))
    assert a == b
    assert a.inputs["surprise"] != c.inputs["surprise"]


def test_zero_probability_is_reported_not_fatal() -> None:
    model = DictModel({(0, 0): {"a": 1.0}, (0, 1): {"a": 0.5, "b": 0.5}})
    obs = [Transition(0, 0, "a")] * 30 + [Transition(0, 0, "b")] * 3
    r = SurpriseIndexFactor().assess(TransitionEvidence(obs, model))
    assert r.inputs["zero_probability"] == [30, 31, 32]
    assert [r.inputs["surprise"][i] for i in (30, 31, 32)] == [0.0, 0.0, 0.0]
    assert [f.code for f in r.flags] == [ZERO_PROBABILITY]
    assert "probability 0" in r.flags[0].message
    assert r.in_range


def test_too_few_observations_is_labelled() -> None:
    obs = _observations(5, TRUE)
    r = SurpriseIndexFactor().assess(TransitionEvidence(obs, MODEL))
    assert r.value == 0.0 and r.label == "too few observations"
    assert r.interval is None and [f.code for f in r.flags] == [TOO_LITTLE_EVIDENCE]
    assert "min_window" in r.flags[0].message
    assert len(r.inputs["surprise"]) == 5


def test_bad_input() -> None:
    with pytest.raises(EvidenceError, match="empty"):
        TransitionEvidence([], MODEL)
    with pytest.raises(EvidenceError, match="observation 1 .*cannot score"):
        SurpriseIndexFactor().assess(TransitionEvidence(
            [Transition(0, 0, "a"), Transition(7, 0, "a")], MODEL))

    class Broken:
        def next_state_distribution(self, state, action):
            return ["a", "b"], np.array([0.5, 0.6])

    with pytest.raises(EvidenceError, match="sum to 1.1"):
        SurpriseIndexFactor().assess(TransitionEvidence([Transition(0, 0, "a")], Broken()))
    with pytest.raises(EvidenceError, match="needs TransitionEvidence"):
        SurpriseIndexFactor().assess(GaussianPredictionEvidence([1.0], [0.0], [1.0]))
    with pytest.raises(fc.ParameterError, match="half_distance"):
        SurpriseIndexFactor(half_distance=0.0)
    with pytest.raises(fc.ParameterError, match="window"):
        SurpriseIndexFactor(window=1)
    with pytest.raises(fc.ParameterError, match="strata"):
        SurpriseIndexFactor(strata="rows")
    with pytest.raises(fc.ParameterError, match="estimate"):
        SurpriseIndexFactor(estimate="mean")
    with pytest.raises(fc.ParameterError, match="min_stratum"):
        SurpriseIndexFactor(min_stratum=1)
    with pytest.raises(fc.ParameterError, match="stratum_resolution"):
        SurpriseIndexFactor(stratum_resolution=0.0)
    with pytest.raises(fc.ParameterError, match="no parameter 'strata'"):
        GaussianSurpriseFactor(strata="none")
    with pytest.raises(EvidenceError, match="std must be > 0"):
        GaussianPredictionEvidence([1.0], [0.0], [0.0])


# -- online ----------------------------------------------------------------------------
def test_online_equals_fixed_window() -> None:
    obs = _observations(700, TRUE)
    mon = TransitionMonitor(MODEL, window=250, seed=9)
    for k, t in enumerate(obs):
        mon.observe(t.state, t.action, t.next_state)
        if k in (40, 249, 699):
            fixed = SurpriseIndexFactor(window=250, seed=9).assess(
                TransitionEvidence(obs[:k + 1], MODEL))
            assert mon.result() == fixed
    assert len(mon) == 250 and mon.count == 700


def test_online_rejects_bad_observation_without_changing() -> None:
    mon = TransitionMonitor(MODEL, window=50)
    with pytest.raises(EvidenceError, match="empty"):
        mon.result()
    mon.observe(0, 0, "a")
    before = mon.surprise.copy()
    with pytest.raises(EvidenceError, match="observation 1"):
        mon.observe(0, 5, "a")
    assert mon.count == 1 and np.array_equal(mon.surprise, before)


def test_gaussian_monitor() -> None:
    rng = np.random.default_rng(12)
    mon = GaussianMonitor(window=400)
    mu = rng.normal(size=600)
    x = rng.normal(mu, 1.0)
    for xi, mi in zip(x, mu):
        mon.observe(xi, mi, 1.0)
    good = mon.result()
    fixed = GaussianSurpriseFactor(window=400).assess(
        GaussianPredictionEvidence(x, mu, np.ones(600)))
    assert good == fixed and good.value > 0.8
    wrong = GaussianSurpriseFactor().assess(GaussianPredictionEvidence(x, mu, np.full(600, 0.5)))
    assert wrong.value < 0.0
    with pytest.raises(EvidenceError, match="std"):
        mon.observe(0.0, 0.0, -1.0)
    with pytest.raises(EvidenceError, match="finite"):
        mon.observe(float("nan"), 0.0, 1.0)


# -- registry and JSON -----------------------------------------------------------------
def test_registered_as_default_x_m() -> None:
    assert isinstance(fc.create("factor", "x_M"), SurpriseIndexFactor)
    assert isinstance(fc.create("factor", "gaussian-surprise-index"), GaussianSurpriseFactor)


def test_json_round_trip() -> None:
    model = DictModel({(0, 0): {"a": 1.0}, (0, 1): {"a": 0.5, "b": 0.5}})
    obs = [Transition(0, 1, "a")] * 40 + [Transition(0, 0, "b")]
    for r in (SurpriseIndexFactor().assess(TransitionEvidence(obs, model)),
              SurpriseIndexFactor().assess(TransitionEvidence(obs[:3], model)),
              GaussianSurpriseFactor().assess(GaussianPredictionEvidence(
                  np.arange(30.0), np.arange(30.0) + 0.3, np.ones(30)))):
        text = json.dumps(r.to_json(), allow_nan=False)
        assert FactorResult.from_json(json.loads(text)) == r
