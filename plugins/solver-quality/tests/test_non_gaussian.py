"""The non-Gaussian flag: raised exactly when the Gaussian and the empirical x_Q differ by
more than the gap, never for Gaussian-like rewards at moderate sample sizes, and on the
rare-catastrophe example of docs/solver-quality.md."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_solver_quality.empirical import EmpiricalSolverQualityFactor
from famsec_solver_quality.non_gaussian import NON_GAUSSIAN, non_gaussian_check
from famsec_solver_quality.solver_quality import SolverQualityFactor
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import RewardDistribution, RewardRange, SolverQualityEvidence

# Rewards of an escort-like task: a mixture of an exit mode and a caught mode, with step
# costs; drawn as (mode, moves) pairs so hypothesis explores bimodal shapes.
episode = st.tuples(st.sampled_from([2000.0, -2000.0]), st.integers(0, 12))
samples = st.lists(episode, min_size=2, max_size=80).map(
    lambda eps: [mode - 100.0 * moves for mode, moves in eps])
gaps = st.sampled_from([0.0, 0.05, 0.1, 0.2, 0.5])


def _evidence(t: list[float], c: list[float]) -> SolverQualityEvidence:
    T, C = RewardDistribution.from_samples(t), RewardDistribution.from_samples(c)
    lo, hi = min(*t, *c), max(*t, *c)
    rr = RewardRange(lo, hi) if lo < hi else RewardRange(lo - 1, hi + 1)
    return SolverQualityEvidence(C, T, rr)


@given(t=samples, c=samples, gap=gaps)
def test_the_flag_appears_exactly_when_the_forms_differ_by_more_than_the_gap(t, c, gap):
    ev = _evidence(t, c)
    g = SolverQualityFactor(resamples=0, non_gaussian_gap=gap).assess(ev)
    e = EmpiricalSolverQualityFactor(resamples=0, non_gaussian_gap=gap).assess(ev)
    # Each factor compares its own value with the other form's, computed the same way.
    assert g.inputs["non_gaussian"]["x_Q_gaussian"] == g.value
    assert g.inputs["non_gaussian"]["x_Q_empirical"] == pytest.approx(e.value, abs=1e-12)
    assert e.inputs["non_gaussian"]["x_Q_empirical"] == e.value
    assert e.inputs["non_gaussian"]["x_Q_gaussian"] == pytest.approx(g.value, abs=1e-12)
    differ = abs(g.value - e.value) > gap
    for result in (g, e):
        check = result.inputs["non_gaussian"]
        assert check["flagged"] == (abs(check["x_Q_gaussian"] - check["x_Q_empirical"]) > gap)
        assert result.has_flag(NON_GAUSSIAN) == check["flagged"]
        if abs(abs(g.value - e.value) - gap) > 1e-9:  # away from the boundary, both agree
            assert result.has_flag(NON_GAUSSIAN) == differ


@given(seed=st.integers(0, 2**32 - 1), n_t=st.integers(200, 1000), n_c=st.integers(200, 1000),
       shift=st.floats(-3.0, 3.0), log_sd=st.floats(np.log(1 / 3), np.log(3)),
       scale=st.sampled_from([1.0, 100.0, 2000.0]))
def test_never_for_gaussian_rewards_at_moderate_n(seed, n_t, n_c, shift, log_sd, scale):
    rng = np.random.default_rng(seed)
    t = rng.normal(0.0, 1.0, n_t) * scale
    c = rng.normal(shift, np.exp(log_sd), n_c) * scale
    ev = _evidence(t.tolist(), c.tolist())
    for factor in (SolverQualityFactor(resamples=0), EmpiricalSolverQualityFactor(resamples=0)):
        result = factor.assess(ev)
        assert not result.has_flag(NON_GAUSSIAN), result.inputs["non_gaussian"]


def _catastrophe(caught: int, n: int = 400) -> list[float]:
    exits = np.resize(np.array([1700.0, 1600.0, 1600.0, 1500.0]), n - caught)
    return [*exits.tolist(), *([-2400.0] * caught)]


def test_a_rare_catastrophe_is_flagged_with_both_values():
    # The worked example of docs/solver-quality.md: 5% of the candidate's episodes caught.
    ev = SolverQualityEvidence(RewardDistribution.from_samples(_catastrophe(20)),
                               RewardDistribution.from_samples(_catastrophe(0)),
                               RewardRange(-2400.0, 1700.0))
    g = SolverQualityFactor(resamples=0).assess(ev)
    assert g.value == pytest.approx(0.5953, abs=1e-4)
    assert g.inputs["non_gaussian"]["x_Q_empirical"] == pytest.approx(0.9124, abs=1e-4)
    (flag,) = [f for f in g.flags if f.code == NON_GAUSSIAN]
    assert "0.595" in flag.message and "0.912" in flag.message and "0.317 > 0.1" in flag.message
    assert NON_GAUSSIAN in [f["code"] for f in g.to_json()["flags"]]
    assert "0.912" in SolverQualityFactor(resamples=0).assess(ev).to_json()["flags"][0][
        "message"]


def test_no_check_without_both_samples():
    ev = SolverQualityEvidence(RewardDistribution.from_samples(_catastrophe(20)),
                               RewardDistribution.gaussian(1600.0, 70.0),
                               RewardRange(-2400.0, 1700.0))
    result = SolverQualityFactor(resamples=0).assess(ev)
    assert "non_gaussian" not in result.inputs and not result.has_flag(NON_GAUSSIAN)


@given(a=st.floats(0, 2), b=st.floats(0, 2), gap=st.floats(0, 2))
def test_check_is_a_strict_gap(a, b, gap):
    inputs, flags = non_gaussian_check(a, b, gap)
    assert inputs["difference"] == abs(a - b)
    assert bool(flags) == (abs(a - b) > gap) == inputs["flagged"]
