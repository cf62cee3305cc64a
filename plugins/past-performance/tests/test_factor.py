"""x_P: range, far-away history, similar history, no information, solver matching, JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest
from famsec_past_performance import NO_INFORMATION, SimilarityWeightedFactor, kernel_weights
from famsec_past_performance.factor import ALL_SOLVERS
from hypothesis import given
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core import (
    EvidenceError,
    FactorResult,
    HistoryEvidence,
    HistoryRecord,
    OutcomeEvidence,
    ParameterError,
    RewardDistribution,
)
from famsec_core.values import TOO_LITTLE_EVIDENCE

NAMES = ("p_trans", "n_nodes")
SOLVER = {"kind": "solver", "name": "mcts", "version": "1", "params": {"depth": 3}}
OTHER = {"kind": "solver", "name": "mcts", "version": "1", "params": {"depth": 8}}
QUERY = np.array([0.7, 13.0])

outcomes = st.lists(st.sampled_from([2000.0, -2000.0, -100.0, -300.0, 1500.0]),
                    min_size=1, max_size=30)
near_features = st.tuples(st.floats(0.5, 0.9), st.sampled_from([12.0, 13.0, 14.0]))
runs = st.lists(st.tuples(near_features, outcomes), min_size=0, max_size=8)


def rec(features, outs, solver=SOLVER, names=NAMES) -> HistoryRecord:
    return HistoryRecord(names, features, solver, outs, 0.0, {"name": "vip-escort"})


def evidence(history, solver=SOLVER, query=QUERY) -> HistoryEvidence:
    return HistoryEvidence(history, NAMES, query, solver)


FAST = {"resamples": 50, "min_ess": 1.0}


@given(runs, st.floats(0.01, 2.0), st.sampled_from(["gaussian", "tricube"]),
       st.floats(-1000, 1000))
def test_within_range(history, h, kernel, theta) -> None:
    f = SimilarityWeightedFactor(bandwidth=h, kernel=kernel, theta=theta, **FAST)
    r = f.assess(evidence([rec(x, o) for x, o in history]))
    assert r.in_range
    if r.interval is not None:
        assert -1.0 <= r.interval.low <= r.interval.high <= 1.0
    assert r.inputs["ess_kish"] >= r.inputs["weighted_n"] - 1e-9


@given(runs, st.lists(st.tuples(st.floats(5.0, 50.0), outcomes), min_size=1, max_size=5),
       st.randoms(use_true_random=False))
def test_far_away_history_changes_nothing(history, far, random) -> None:
    base = [rec(x, o) for x, o in history]
    extra = [rec((p, 13.0 * p), o) for p, o in far]       # far in both features
    extra += [rec(QUERY, o, solver=OTHER) for _, o in far]  # same task, other solver
    extra += [rec((0.7,), o, names=("p_trans",)) for _, o in far]  # lacks n_nodes
    mixed = list(base)
    for e in extra:
        mixed.insert(random.randint(0, len(mixed)), e)
    f = SimilarityWeightedFactor(**FAST)
    a, b = f.assess(evidence(base)), f.assess(evidence(mixed))
    assert (a.value, a.label, a.interval) == (b.value, b.label, b.interval)
    assert b.inputs["excluded"]["other_solver"] == len(far)
    assert b.inputs["excluded"]["other_features"] == len(far)


@given(runs, outcomes, st.floats(-0.02, 0.02))
def test_similar_history_pulls_towards_its_outcomes(history, added, dp) -> None:
    f = SimilarityWeightedFactor(**FAST)
    old = f.assess(evidence([rec(x, o) for x, o in history]))
    new_run = rec((QUERY[0] + dp, QUERY[1]), added)
    new = f.assess(evidence([rec(x, o) for x, o in history] + [new_run]))
    target = float(fc.create("factor", "upm-lpm", resamples=0).assess(
        OutcomeEvidence(RewardDistribution.from_samples(added))).value)
    if old.label == NO_INFORMATION:
        return
    assert abs(new.value - target) <= abs(old.value - target) + 1e-12
    lo, hi = sorted((old.value, target))
    assert lo - 1e-12 <= new.value <= hi + 1e-12


def test_one_identical_run_equals_its_outcome_assessment() -> None:
    outs = [2000.0] * 7 + [-2000.0] * 2 + [-500.0]
    for theta, k in ((0.0, 1.0), (100.0, 2.0)):
        xp = SimilarityWeightedFactor(theta=theta, k=k, resamples=0).assess(
            evidence([rec(QUERY, outs)]))
        xo = fc.create("factor", "upm-lpm", theta=theta, k=k, resamples=0).assess(
            OutcomeEvidence(RewardDistribution.from_samples(outs)))
        assert xp.value == pytest.approx(xo.value, abs=1e-12)
        assert xp.inputs["weighted_n"] == 10 and xp.inputs["ess_kish"] == pytest.approx(10)


def test_no_information() -> None:
    f = SimilarityWeightedFactor()
    for history in ([], [rec((0.1, 40.0), [2000.0] * 50)], [rec(QUERY, [2000.0] * 5)]):
        r = f.assess(evidence(history))
        assert (r.value, r.label, r.interval) == (0.0, NO_INFORMATION, None)
        assert r.has_flag(TOO_LITTLE_EVIDENCE)
        assert any("min_ess" in flag.message for flag in r.flags)
        assert r.inputs["weighted_n"] < 10
    # Kish's ESS alone would call one far-ish run with many samples "full information"
    far_ish = SimilarityWeightedFactor().assess(evidence([rec((0.95, 13.0), [2000.0] * 200)]))
    assert far_ish.inputs["ess_kish"] == pytest.approx(200)
    assert far_ish.label == NO_INFORMATION and far_ish.inputs["weighted_n"] < 10


def test_weights_and_distances() -> None:
    f = SimilarityWeightedFactor(resamples=0, min_ess=1.0)
    r = f.assess(evidence([rec((0.75, 13.0), [1.0] * 4), rec((0.7, 14.3), [-1.0] * 4)]))
    near = {round(n["distance"], 6): n["weight"] for n in r.inputs["neighbours"]}
    # p_trans scale 1 -> 0.05; n_nodes scale 13 -> 1.3/13 = 0.1
    assert near[0.05] == pytest.approx(np.exp(-0.5 * 0.5 ** 2))
    assert near[0.1] == pytest.approx(np.exp(-0.5))
    assert r.inputs["scales"] == [1.0, 13.0]
    g = SimilarityWeightedFactor(resamples=0, min_ess=1.0, scales="n_nodes=1.3")
    r2 = g.assess(evidence([rec((0.7, 14.3), [1.0] * 4)]))
    assert r2.inputs["nearest_distance"] == pytest.approx(1.0)
    assert r2.inputs["used"] == 0  # 1.0 / 0.1 = 10 bandwidths: beyond the cutoff
    assert kernel_weights(np.array([0.0, 0.5, 1.0, 2.0]), "tricube", 4.0).tolist() == \
        pytest.approx([1.0, (1 - 0.125) ** 3, 0.0, 0.0])


def test_solver_matching() -> None:
    history = [rec(QUERY, [2000.0] * 20), rec(QUERY, [-2000.0] * 20, solver=OTHER)]
    by = {m: SimilarityWeightedFactor(solver_match=m, resamples=0).assess(evidence(history))
          for m in ("config", "name", "any")}
    assert by["config"].value == 1.0 and by["config"].inputs["used"] == 1
    assert by["name"].value == 0.0 and by["name"].inputs["used"] == 2
    assert by["any"].inputs["used"] == 2
    none = SimilarityWeightedFactor(resamples=0).assess(evidence(history, solver=None))
    assert none.inputs["used"] == 2 and none.has_flag(ALL_SOLVERS)
    assert not by["config"].has_flag(ALL_SOLVERS)


def test_bad_input() -> None:
    with pytest.raises(EvidenceError, match="2 feature names for features of shape"):
        HistoryEvidence([], NAMES, [0.7], SOLVER)
    with pytest.raises(ParameterError, match="'features' names 'depth'"):
        SimilarityWeightedFactor(features="depth").assess(evidence([]))
    with pytest.raises(ParameterError, match="NAME=SCALE"):
        SimilarityWeightedFactor(scales="n_nodes")
    with pytest.raises(ParameterError, match="NAME=SCALE"):
        SimilarityWeightedFactor(scales="n_nodes=-1")
    with pytest.raises(ParameterError, match="'scales' names 'diameter'"):
        SimilarityWeightedFactor(scales="diameter=2").assess(evidence([]))
    with pytest.raises(EvidenceError, match="no features"):
        SimilarityWeightedFactor().assess(HistoryEvidence([], (), [], SOLVER))
    with pytest.raises(ParameterError, match="bandwidth"):
        SimilarityWeightedFactor(bandwidth=0)


def test_feature_subset() -> None:
    history = [rec((0.7, 45.0), [2000.0] * 20)]
    all_ = SimilarityWeightedFactor(resamples=0).assess(evidence(history))
    p_only = SimilarityWeightedFactor(resamples=0, features="p_trans").assess(evidence(history))
    assert all_.label == NO_INFORMATION and p_only.value == 1.0


def test_seeded_interval_and_json_round_trip() -> None:
    rng = np.random.default_rng(4)
    history = [rec((0.7 + 0.01 * i, 13.0), rng.choice([2000.0, -2000.0, -300.0], size=40))
               for i in range(6)]
    a = SimilarityWeightedFactor(resamples=200).assess(evidence(history))
    b = SimilarityWeightedFactor(resamples=200).assess(evidence(history))
    assert a == b and a.interval is not None
    assert a.interval.low <= a.value <= a.interval.high
    for r in (a, SimilarityWeightedFactor().assess(evidence([]))):
        assert FactorResult.from_json(json.loads(json.dumps(r.to_json(), allow_nan=False))) == r


def test_registered_as_default_x_p() -> None:
    assert isinstance(fc.create("factor", "x_P"), SimilarityWeightedFactor)
