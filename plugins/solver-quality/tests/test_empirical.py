"""x_Q with H2 on the empirical distributions: the binning rule and when it matters."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_solver_quality.empirical import (
    EmpiricalSolverQualityFactor,
    hellinger2_binned,
    hellinger2_empirical,
    rice_bins,
    shared_bin_edges,
)
from famsec_solver_quality.solver_quality import SolverQualityFactor, hellinger2_gaussian
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import (
    EvidenceError,
    ParameterError,
    RewardDistribution,
    RewardRange,
    SolverQualityEvidence,
)

# min_size 2: x_Q refuses fewer than 2 samples of a solver (famsec_core.evidence_minimums)
samples = st.lists(st.floats(-1e4, 1e4), min_size=2, max_size=60)


def evidence(t, c, rr=None) -> SolverQualityEvidence:
    T, C = RewardDistribution.from_samples(t), RewardDistribution.from_samples(c)
    if rr is None:
        lo, hi = min(*t, *c), max(*t, *c)
        rr = RewardRange(lo, hi) if lo < hi else RewardRange(lo - 1, hi + 1)
    return SolverQualityEvidence(C, T, rr)


def emp(t, c, **kw) -> float:
    return EmpiricalSolverQualityFactor(resamples=0, **kw).assess(evidence(t, c)).value


def bimodal(rng, n, p_exit, exit_mu, caught_mu=-2600.0, sd=(150.0, 300.0)):
    """VIP-escort-like rewards: exit (positive) or caught (negative), each a narrow mode."""
    exits = rng.random(n) < p_exit
    return np.where(exits, rng.normal(exit_mu, sd[0], n), rng.normal(caught_mu, sd[1], n))


def test_rice_rule():
    assert [rice_bins(n) for n in (1, 8, 27, 250, 1000)] == [2, 4, 6, 13, 20]
    with pytest.raises(ParameterError):
        rice_bins(0)


def test_grid_spans_the_reward_range_and_every_sample():
    edges = shared_bin_edges([0.0, 5.0], [12.0], low=-10.0, high=10.0, bins=4)
    assert edges.tolist() == [-10.0, -4.5, 1.0, 6.5, 12.0]


@given(t=samples)
def test_identical_samples_give_h2_zero_and_x_q_one(t):
    ev = evidence(t, t)
    res = EmpiricalSolverQualityFactor(resamples=0).assess(ev)
    assert res.inputs["H2"] == 0.0 and res.value == 1.0


@given(t=samples, c=samples)
def test_swap_sums_to_two_and_bounds(t, c):
    a, b = emp(t, c), emp(c, t)
    assert a + b == pytest.approx(2.0, abs=1e-12)
    assert 0.0 < a < 2.0


@given(t=samples, c=samples, j=st.integers(-20, 20))
def test_scaling_by_powers_of_two_is_exact(t, c, j):
    a = 2.0 ** j
    assert emp(np.asarray(t) * a, np.asarray(c) * a) == pytest.approx(emp(t, c), abs=1e-12)


def test_shift_invariance_on_typical_samples():
    rng = np.random.default_rng(11)
    t, c = rng.normal(0, 300, 250), rng.normal(150, 400, 250)
    assert emp(t + 12345.678, c + 12345.678) == pytest.approx(emp(t, c), abs=1e-9)


def test_h2_binned_is_one_for_disjoint_and_zero_for_equal_histograms():
    assert float(hellinger2_binned([3, 0, 0], [0, 0, 7])) == 1.0
    assert float(hellinger2_binned([1, 2, 3], [2, 4, 6])) == 0.0
    rows = hellinger2_binned([[1, 0], [1, 1]], [[0, 1], [1, 1]])
    assert rows.tolist() == [1.0, 0.0]


@pytest.mark.parametrize("dmu, ratio", [(0.0, 1.0), (0.5, 1.0), (1.0, 2.0), (2.0, 0.5)])
def test_converges_to_the_gaussian_form_on_gaussian_samples(dmu, ratio):
    rng = np.random.default_rng(5)
    t, c = rng.normal(0, 1, 20_000), rng.normal(dmu, ratio, 20_000)
    lo, hi = float(min(t.min(), c.min())), float(max(t.max(), c.max()))
    h_emp = hellinger2_empirical(t, c, lo, hi)
    assert h_emp == pytest.approx(float(hellinger2_gaussian(0, 1, dmu, ratio)), abs=0.01)


def test_bimodal_rewards_are_where_the_empirical_form_matters():
    # Same catch rate; the candidate's exits take ~4 more steps (800 vs 1600 reward).
    # The bimodal spread swamps the shift in the Gaussian H2; the histograms barely overlap.
    rng = np.random.default_rng(2024)
    t = bimodal(rng, 250, 0.9, 1600.0)
    c = bimodal(rng, 250, 0.9, 800.0)
    ev = evidence(t, c)
    gauss = SolverQualityFactor(resamples=0).assess(ev)
    empirical = EmpiricalSolverQualityFactor(resamples=0).assess(ev)
    assert gauss.inputs["H2"] < 0.1 < 0.7 < empirical.inputs["H2"]
    assert empirical.value < gauss.value - 0.3
    assert empirical.inputs["x_Q_gaussian"] == pytest.approx(gauss.value)


def test_drill_down():
    res = EmpiricalSolverQualityFactor(bins=5).assess(evidence([0, 1, 2, 3], [2, 3, 4, 5]))
    b = res.inputs["binning"]
    assert b["bins"] == 5 and b["rule"] == "given" and (b["low"], b["high"]) == (0.0, 5.0)
    assert sum(b["trusted_counts"]) == 4 and sum(b["candidate_counts"]) == 4
    for key in ("mu_t", "s_t", "n_t", "mu_c", "s_c", "n_c", "H2", "dmu", "f", "q",
                "H2_gaussian", "reward_range", "bootstrap"):
        assert key in res.inputs
    assert res.interval is not None


def test_summary_only_trusted_is_refused_with_advice():
    T = RewardDistribution.gaussian(0.0, 1.0)
    C = RewardDistribution.from_samples([0.0, 1.0, 2.0])
    ev = SolverQualityEvidence(C, T, RewardRange(-5, 5))
    with pytest.raises(EvidenceError, match="solver-quality"):
        EmpiricalSolverQualityFactor().assess(ev)


def test_bad_bins():
    with pytest.raises(ParameterError, match="bins"):
        EmpiricalSolverQualityFactor(bins=0)
    assert EmpiricalSolverQualityFactor(bins=None).options["bins"] is None
