"""Surprise indices: exact uniformity under a correct model, ties, zero probability, Gaussian."""

from __future__ import annotations

import math

import numpy as np
import pytest
from famsec_model_validity import gaussian_surprise, randomised_surprise, surprise_parts
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from famsec_core import SurpriseParts
from famsec_core.surprise import tie_classes, tie_structure

# Probabilities drawn from a few levels, so ties are common.
weights = st.lists(st.sampled_from([1, 1, 2, 3, 5, 8]), min_size=1, max_size=8)


def _dist(w: list[int]) -> tuple[list[int], np.ndarray]:
    p = np.array(w, dtype=float)
    return list(range(len(w))), p / p.sum()


@given(weights)
def test_randomised_index_is_exactly_uniform_under_the_model(w: list[int]) -> None:
    """P(SI <= t) = t for every t: sum over outcomes y of p(y) * clip((t - less)/tie)."""
    ys, p = _dist(w)
    parts = [surprise_parts(ys, p, y) for y in ys]
    for t in np.linspace(0.0, 1.0, 41):
        cdf = sum(py * min(1.0, max(0.0, (t - q.less) / q.tie)) for py, q in zip(p, parts))
        assert cdf == pytest.approx(t, abs=1e-9)


@given(weights)
def test_parts_are_consistent(w: list[int]) -> None:
    ys, p = _dist(w)
    for y, py in zip(ys, p):
        q = surprise_parts(ys, p, y)
        assert q.probability == pytest.approx(py)
        assert q.less >= 0.0 and q.less + q.tie <= 1.0 + 1e-12
        assert q.tie >= py - 1e-12
        # the less probable outcomes' mass, by direct count
        assert q.less == pytest.approx(float(p[p < py - 1e-12].sum()))


def test_statistical_uniformity_at_a_fixed_seed() -> None:
    """Draw outcomes from a tie-heavy model; the SIs pass a uniformity test."""
    ys = list("abcdef")
    p = np.array([0.3, 0.3, 0.15, 0.15, 0.05, 0.05])
    data = np.random.default_rng(20240611)
    draws = data.choice(len(ys), size=5000, p=p)
    parts = [surprise_parts(ys, p, ys[i]) for i in draws]
    si = randomised_surprise(parts, np.random.default_rng(99))
    assert stats.cramervonmises(si, "uniform").pvalue > 0.01
    assert stats.kstest(si, "uniform").pvalue > 0.01
    # and a wrong model is rejected by the same test
    wrong = np.array([0.5, 0.1, 0.15, 0.15, 0.05, 0.05])
    parts = [surprise_parts(ys, wrong, ys[i]) for i in draws]
    si = randomised_surprise(parts, np.random.default_rng(99))
    assert stats.cramervonmises(si, "uniform").pvalue < 1e-6


def test_known_values_and_repeated_outcomes() -> None:
    q = surprise_parts(["a", "b", "c"], np.array([0.5, 0.3, 0.2]), "b")
    assert (q.probability, q.less, q.tie) == pytest.approx((0.3, 0.2, 0.3))
    # repeated outcomes merge: b appears twice with 0.15 each
    q2 = surprise_parts(["a", "b", "c", "b"], np.array([0.5, 0.15, 0.2, 0.15]), "b")
    assert (q2.probability, q2.less, q2.tie) == pytest.approx((0.3, 0.2, 0.3))
    # ties within rounding: 1/3 computed two ways
    q3 = surprise_parts([0, 1, 2], np.array([1 / 3, 1 - 2 / 3, 1 / 3]), 1)
    assert q3.less == 0.0 and q3.tie == pytest.approx(1.0)
    assert q3.index(0.25) == pytest.approx(0.25)


@given(weights)
def test_tie_structure_is_the_partition_the_indices_fill(w: list[int]) -> None:
    """Class masses in increasing probability; each outcome's [less, less + tie] is one of
    the partition's intervals."""
    ys, p = _dist(w)
    st = tie_structure(p)
    assert sum(st) == pytest.approx(1.0)
    ends = np.concatenate(([0.0], np.cumsum(st)))
    for y in ys:
        q = surprise_parts(ys, p, y)
        k = int(np.argmin(np.abs(ends[:-1] - q.less)))
        assert (ends[k], ends[k + 1] - ends[k]) == pytest.approx((q.less, q.tie))
        assert q.structure == st
    levels = [p[tie_classes(p) == k][0] for k in range(len(st))]
    assert levels == sorted(levels) and len(set(np.round(levels, 12))) == len(levels)


def test_zero_probability_outcome_has_surprise_zero() -> None:
    q = surprise_parts(["a", "b"], np.array([1.0, 0.0]), "b")
    assert q == SurpriseParts(0.0, 0.0, 0.0, (1.0,))
    q = surprise_parts(["a", "b"], np.array([0.6, 0.4]), "zzz")
    assert q.index(0.999) == 0.0


def test_gaussian_surprise() -> None:
    assert gaussian_surprise(np.array([1.0]), np.array([1.0]), np.array([2.0]))[0] == 1.0
    z = 1.959963984540054
    val = gaussian_surprise(np.array([3.0 + 2 * z]), np.array([3.0]), np.array([2.0]))[0]
    assert val == pytest.approx(0.05, rel=1e-9)
    assert gaussian_surprise(np.array([-1.0]), np.array([0.0]), np.array([1.0]))[0] == \
        pytest.approx(2 * (1 - 0.5 * (1 + math.erf(1 / math.sqrt(2)))))
    rng = np.random.default_rng(3)
    mu, sd = rng.normal(size=3000), rng.uniform(0.5, 2.0, size=3000)
    x = rng.normal(mu, sd)
    assert stats.kstest(gaussian_surprise(x, mu, sd), "uniform").pvalue > 0.01
