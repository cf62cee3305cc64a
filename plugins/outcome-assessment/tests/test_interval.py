"""x_O's bootstrap intervals: deterministic for a seed, contain typical point estimates."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_outcome_assessment.goa import GoaFactor
from famsec_outcome_assessment.outcome import UpmLpmFactor

from famsec_core import OutcomeEvidence, RewardDistribution


def xo_evidence(seed: int, n: int = 250) -> OutcomeEvidence:
    rng = np.random.default_rng(seed)
    return OutcomeEvidence(RewardDistribution.from_samples(rng.normal(rng.normal(0, 50), 200,
                                                                      n)))


CASES = [(UpmLpmFactor, xo_evidence), (GoaFactor, xo_evidence)]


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
        return make(2, n)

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
