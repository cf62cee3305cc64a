"""x_Q's bootstrap intervals: deterministic for a seed, contain typical point estimates."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_solver_quality.empirical import EmpiricalSolverQualityFactor
from famsec_solver_quality.solver_quality import SolverQualityFactor

from famsec_core import RewardDistribution, RewardRange, SolverQualityEvidence
from famsec_core.values import OUT_OF_DOMAIN, SurrogateEstimate


def xq_evidence(seed: int, n_t: int = 250, n_c: int = 250) -> SolverQualityEvidence:
    rng = np.random.default_rng(seed)
    mu_c, s_c = rng.normal(0, 200), rng.uniform(50, 400)
    T = RewardDistribution.from_samples(rng.normal(0, 200, n_t))
    C = RewardDistribution.from_samples(rng.normal(mu_c, s_c, n_c))
    return SolverQualityEvidence(C, T, RewardRange(-3000, 3000))


CASES = [(SolverQualityFactor, xq_evidence), (EmpiricalSolverQualityFactor, xq_evidence)]


@pytest.mark.parametrize("factor, make", CASES)
@pytest.mark.parametrize("seed", range(8))
def test_interval_contains_the_point_estimate(factor, make, seed):
    res = factor().assess(make(seed))
    assert res.interval.low <= res.value <= res.interval.high
    assert res.interval.low < res.interval.high


@pytest.mark.parametrize("factor, make", CASES)
def test_deterministic_for_a_fixed_seed(factor, make):
    ev = make(1)
    a, b = factor(seed=3).assess(ev), factor(seed=3).assess(ev)
    assert a.interval == b.interval
    assert factor(seed=4).assess(ev).interval != a.interval


@pytest.mark.parametrize("factor, make", CASES)
def test_more_episodes_narrow_the_interval_and_levels_nest(factor, make):
    def sized(n: int):
        return make(2, n, n)

    def width(res) -> float:
        return res.interval.high - res.interval.low

    assert width(factor().assess(sized(4000))) < width(factor().assess(sized(40)))
    ev = make(2)
    narrow, wide = factor(level=0.5).assess(ev), factor(level=0.99).assess(ev)
    assert wide.interval.low <= narrow.interval.low <= narrow.interval.high \
        <= wide.interval.high


@pytest.mark.parametrize("factor, make", CASES)
def test_zero_resamples_means_no_interval(factor, make):
    assert factor(resamples=0).assess(make(0)).interval is None


def test_summary_trusted_resamples_the_candidate_only():
    C = xq_evidence(0).candidate
    plain = RewardDistribution.gaussian(10.0, 200.0)
    ev = SolverQualityEvidence(C, plain, RewardRange(-3000, 3000))
    res = SolverQualityFactor().assess(ev)
    assert res.inputs["bootstrap"]["resampled"] == ["candidate"]
    assert "only the candidate" in res.inputs["bootstrap"]["note"]
    assert res.inputs["trusted"]["source"] == "summary"
    assert res.interval.low <= res.value <= res.interval.high


def test_summary_trusted_with_surrogate_uncertainty_widens_the_interval():
    C = xq_evidence(0).candidate
    sur = RewardDistribution.gaussian(10.0, 200.0, prediction=SurrogateEstimate(
        60.0, 30.0, in_domain=False, surrogate="gp"))
    ev = SolverQualityEvidence(C, sur, RewardRange(-3000, 3000))
    with_sd = SolverQualityFactor().assess(ev)
    without = SolverQualityFactor(surrogate_uncertainty=False).assess(ev)
    assert with_sd.value == without.value
    assert with_sd.inputs["bootstrap"]["resampled"][1].startswith("trusted (surrogate")
    assert without.inputs["bootstrap"]["resampled"] == ["candidate"]
    assert (with_sd.interval.high - with_sd.interval.low) > (without.interval.high
                                                             - without.interval.low)
    assert [f.code for f in with_sd.flags] == [OUT_OF_DOMAIN]
    assert with_sd.inputs["trusted"] == {**with_sd.inputs["trusted"], "surrogate": "gp",
                                         "mean_sd": 60.0, "std_sd": 30.0, "in_domain": False}


def _paired_runs(rho: float, seed: int, n: int = 250, candidate_seed: int | None = None
                 ) -> SolverQualityEvidence:
    """Two runs whose episode rewards have correlation ``rho``, with provenance saying
    they share the run seed (or not, with ``candidate_seed``)."""
    rng = np.random.default_rng(seed)
    common, own_t, own_c = rng.normal(size=(3, n))
    t = 200 * (np.sqrt(rho) * common + np.sqrt(1 - rho) * own_t)
    c = 40 + 200 * (np.sqrt(rho) * common + np.sqrt(1 - rho) * own_c)
    T = RewardDistribution.from_samples(t, provenance={"seed": 7, "episodes": n})
    C = RewardDistribution.from_samples(c, provenance={
        "seed": 7 if candidate_seed is None else candidate_seed, "episodes": n})
    return SolverQualityEvidence(C, T, RewardRange(-3000, 3000))


@pytest.mark.parametrize("factor", [SolverQualityFactor, EmpiricalSolverQualityFactor])
def test_paired_runs_are_resampled_jointly_and_the_drill_down_says_so(factor):
    paired = factor().assess(_paired_runs(0.9, 1))
    boot = paired.inputs["bootstrap"]
    assert boot["paired"] is True and boot["design"].startswith("paired: both runs have "
                                                                "seed 7 and 250 episodes")
    assert "paired episodes resampled jointly" in paired.interval.method
    other = factor().assess(_paired_runs(0.9, 1, candidate_seed=8))
    assert other.inputs["bootstrap"]["paired"] is False
    assert other.inputs["bootstrap"]["design"].startswith("unpaired")
    assert "resampled independently" in other.interval.method
    assert other.value == paired.value      # the point estimate does not depend on it


def test_pairing_narrows_the_interval_of_correlated_runs():
    # Strongly correlated episodes: their difference in means varies far less than either
    # mean, which only a joint resampling sees. Independent samples: about the same width.
    def width(ev):
        iv = SolverQualityFactor().assess(ev).interval
        return iv.high - iv.low

    assert width(_paired_runs(0.9, 2)) < 0.6 * width(_paired_runs(0.9, 2, candidate_seed=8))
    ratio = width(_paired_runs(0.0, 3)) / width(_paired_runs(0.0, 3, candidate_seed=8))
    assert 0.8 < ratio < 1.25
