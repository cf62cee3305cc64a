"""The shared statistics: the episode bootstrap, partial moments and verbal scales."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import EvidenceError, Interval, ParameterError
from famsec_core.stats import (
    BOOTSTRAP_PARAMS,
    OUTCOME_SCALE_PARAMS,
    UPM_LPM_PARAMS,
    ordered_thresholds,
    outcome_scale,
    partial_moments,
    percentile_interval,
    upm_lpm_score,
)
from famsec_core.stats import resampling as bs


# -- the bootstrap ---------------------------------------------------------------------
def test_bootstrap_helper_streams_and_chunks(monkeypatch):
    x = np.arange(10.0)
    one = bs.bootstrap(lambda i: x[i].mean(axis=1), [10], 50, seed=9)
    assert one.shape == (50,) and np.array_equal(one, bs.bootstrap(
        lambda i: x[i].mean(axis=1), [10], 50, seed=9))
    monkeypatch.setattr(bs, "CHUNK_ELEMENTS", 30)          # 3 rows per chunk
    chunked = bs.bootstrap(lambda i: x[i].mean(axis=1), [10], 50, seed=9)
    assert chunked.shape == (50,) and np.all((chunked >= 0) & (chunked <= 9))
    # A second sample set draws from its own stream: adding it leaves the first unchanged.
    monkeypatch.setattr(bs, "CHUNK_ELEMENTS", 2_000_000)
    pair = bs.bootstrap(lambda i, j: x[i].mean(axis=1), [10, 7], 50, seed=9)
    assert np.array_equal(pair, one)


def test_paired_bootstrap_resamples_indices_jointly():
    x, y = np.arange(10.0), np.arange(10.0) * 3 + 1
    seen = []

    def stat(i, j):
        seen.append((i, j))
        return x[i].mean(axis=1) - y[j].mean(axis=1)

    values = bs.bootstrap(stat, [10, 10], 40, seed=2, paired=True)
    assert all(i is j for i, j in seen)
    # The joint indices are the first stream's: the first set resamples as it would alone.
    alone = bs.bootstrap(lambda i: x[i].mean(axis=1), [10], 40, seed=2)
    assert np.allclose(values, alone - (3 * alone + 1))
    assert not np.array_equal(values, bs.bootstrap(stat, [10, 10], 40, seed=2))
    with pytest.raises(ParameterError, match=r"paired bootstrap needs sample sets of one "
                                             r"size; got \[10, 9\]"):
        bs.bootstrap(stat, [10, 9], 40, seed=2, paired=True)


def _run(samples, **provenance):
    from famsec_core import RewardDistribution

    return RewardDistribution.from_samples(samples, provenance=provenance)


def test_runs_are_paired_when_provenance_shows_one_seed_and_episode_count():
    a = _run([1.0, 2.0, 3.0], seed=4, episodes=3)
    assert bs.runs_are_paired(a, _run([0.0, 2.0, 5.0], seed=4, episodes=3))
    assert not bs.runs_are_paired(a, _run([0.0, 2.0, 5.0], seed=5, episodes=3))
    assert not bs.runs_are_paired(a, _run([0.0, 2.0, 5.0, 1.0], seed=4, episodes=4))
    assert not bs.runs_are_paired(a, _run([0.0, 2.0, 5.0]))          # e.g. read from a file
    assert not bs.runs_are_paired(a, _run([0.0, 2.0, 5.0], seed=True, episodes=3))
    # a batch of a longer run (episodes 3 .. 5) faced other draws than episodes 0 .. 2
    assert not bs.runs_are_paired(a, _run([0.0, 2.0, 5.0], seed=4, episodes=3,
                                          first_episode=3))
    assert bs.runs_are_paired(_run([1.0, 2.0, 3.0], seed=4, episodes=3, first_episode=3),
                              _run([0.0, 2.0, 5.0], seed=4, episodes=3, first_episode=3))
    from famsec_core import RewardDistribution

    summary = RewardDistribution.gaussian(1.0, 1.0, provenance={"seed": 4, "episodes": 3})
    assert not bs.runs_are_paired(a, summary)


def test_row_counts_and_sample_std():
    idx = np.array([[0, 2, 2], [1, 1, 1]])
    assert bs.row_counts(idx, 3).tolist() == [[1, 0, 2], [0, 3, 0]]
    assert bs.row_counts(np.array([2, 0]), 3).tolist() == [1, 0, 1]
    assert bs.sample_std(np.ones((4, 1))).tolist() == [0.0] * 4
    v = np.array([[1.0, 3.0]])
    assert bs.sample_std(v).tolist() == [np.std([1.0, 3.0], ddof=1)]


def test_bootstrap_refuses_no_resamples_or_empty_sets():
    with pytest.raises(ParameterError, match="resamples = 0"):
        bs.bootstrap(lambda i: i.mean(axis=1), [5], 0, seed=0)
    with pytest.raises(ParameterError, match="sample sizes"):
        bs.bootstrap(lambda i: i.mean(axis=1), [5, 0], 10, seed=0)


def test_extra_streams_are_independent_of_the_index_streams():
    x = np.arange(8.0)

    def draw(rows, rngs):
        return [rngs[0].standard_normal(rows)]

    plain = bs.bootstrap(lambda i: x[i].mean(axis=1), [8], 40, seed=2)
    with_extra = bs.bootstrap(lambda i, z: x[i].mean(axis=1) + 0 * z, [8], 40, seed=2,
                              extra_streams=1, extra=draw)
    assert np.array_equal(plain, with_extra)


def test_percentile_interval():
    iv = percentile_interval(np.arange(101.0), 0.9, "test")
    assert (iv.low, iv.high) == pytest.approx((5.0, 95.0))
    assert isinstance(iv, Interval) and (iv.level, iv.method) == (0.9, "test")


def test_bootstrap_params():
    assert [p.name for p in BOOTSTRAP_PARAMS] == ["resamples", "level", "seed"]
    assert [p.default for p in BOOTSTRAP_PARAMS] == [1000, 0.95, 0]


# -- partial moments -------------------------------------------------------------------
def test_partial_moments_known_values():
    upm, lpm = partial_moments([-10, 10, 10, 10])
    assert (float(upm), float(lpm)) == (7.5, 2.5)
    upm, lpm = partial_moments([5, 15], theta=10)
    assert (float(upm), float(lpm)) == (2.5, 2.5)
    upm, lpm = partial_moments([5, 15, 10], theta=10, form="absolute")
    assert (float(upm), float(lpm)) == pytest.approx((5.0, 5 / 3))


@given(st.lists(st.floats(-1e4, 1e4, allow_nan=False), min_size=1, max_size=30))
def test_forms_agree_at_theta_zero(x):
    a, b = partial_moments(x, 0.0), partial_moments(x, 0.0, form="absolute")
    assert (float(a[0]), float(a[1])) == pytest.approx((float(b[0]), float(b[1])))


def test_partial_moments_are_vectorised_over_rows():
    x = np.random.default_rng(3).normal(size=(6, 9))
    upm, lpm = partial_moments(x, 0.2)
    assert upm.shape == lpm.shape == (6,)
    assert upm[4] == float(partial_moments(x[4], 0.2)[0])


def test_score_edge_cases_vectorised():
    out = upm_lpm_score([0, 0, 1, 2], [0, 1, 0, 2])
    assert out.tolist() == [1.0, -1.0, 1.0, 0.0]
    assert float(upm_lpm_score(3.0, 1.0)) == pytest.approx(0.5)
    assert float(upm_lpm_score(3.0, 1.0, k=2.0)) == pytest.approx(0.8)


def test_bad_input_is_named():
    with pytest.raises(EvidenceError, match="empty"):
        partial_moments([])
    with pytest.raises(EvidenceError, match="nan"):
        partial_moments([1.0, float("nan")])
    with pytest.raises(ParameterError, match="theta"):
        partial_moments([1.0], theta=float("inf"))
    with pytest.raises(ParameterError, match="form"):
        partial_moments([1.0], form="abs")
    with pytest.raises(ParameterError, match="'k'"):
        upm_lpm_score(1.0, 1.0, k=0.0)
    with pytest.raises(EvidenceError, match="UPM and LPM"):
        upm_lpm_score(-1.0, 1.0)


def test_upm_lpm_params():
    assert [(p.name, p.default) for p in UPM_LPM_PARAMS] == [
        ("theta", 0.0), ("k", 1.0), ("form", "shifted")]


# -- verbal scales ---------------------------------------------------------------------
@pytest.mark.parametrize("value, label", [(0.9, "very favourable"), (0.5, "favourable"),
                                          (0.1, "even"), (-0.1, "even"),
                                          (-0.1000001, "unfavourable"),
                                          (-0.5, "unfavourable"),
                                          (-0.51, "very unfavourable")])
def test_outcome_scale_defaults(value, label):
    assert outcome_scale().label(value) == label


def test_outcome_scale_thresholds_are_options():
    assert outcome_scale({"very_favourable_above": 0.95}).label(0.9) == "favourable"


def test_thresholds_must_not_decrease():
    assert ordered_thresholds(OUTCOME_SCALE_PARAMS, {}) == (-0.5, -0.1, 0.1, 0.5)
    with pytest.raises(ParameterError, match="factor 'x' parameter 'favourable_above' = "
                       r"-0.2 is below 'even_from'"):
        ordered_thresholds(OUTCOME_SCALE_PARAMS, {"favourable_above": -0.2}, owner="factor 'x'")
