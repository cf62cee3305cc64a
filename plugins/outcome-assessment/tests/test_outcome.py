"""x_O by UPM/LPM (Aitken et al. 2016): Aitken's reference values, invariants, the two forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from famsec_outcome_assessment.outcome import UpmLpmFactor, outcome_assessment
from hypothesis import assume, given
from hypothesis import strategies as st

from famsec_core import EvidenceError, OutcomeEvidence, ParameterError, RewardDistribution
from famsec_core.stats import partial_moments

rewards = st.lists(st.floats(-1e4, 1e4, allow_nan=False), min_size=1, max_size=40)


def xo(samples, theta=0.0, k=1.0, form="shifted") -> float:
    return float(outcome_assessment(samples, theta, k, form).x_o)


@pytest.mark.parametrize("samples, expected", [
    ([10], 1.0), ([-10], -1.0), ([-5, 25], 2 / 3), ([-25, 5], -2 / 3), ([-10, 10], 0.0),
    ([-10, 10, 10, 10], 0.5), ([10, -10, -10, -10], -0.5),
])
def test_aitken_reference_values(samples, expected):
    assert xo(samples) == pytest.approx(expected, abs=1e-15)
    assert xo(samples, form="absolute") == pytest.approx(expected, abs=1e-15)


def test_edge_rules():
    assert xo([3, 3, 3], theta=3) == 1.0           # LPM = 0 (and UPM = 0): 1
    assert xo([1, 2], theta=5) == -1.0             # UPM = 0, LPM > 0: -1
    res = outcome_assessment([5.0], theta=0)
    assert float(res.rho) == math.inf and float(res.lpm) == 0.0


@given(x=rewards, theta=st.floats(-1e4, 1e4), k=st.floats(0.05, 20))
def test_matches_the_logistic_form_and_stays_in_range(x, theta, k):
    upm, lpm = partial_moments(x, theta)
    value = xo(x, theta, k)
    assert -1.0 <= value <= 1.0
    if lpm > 0 and upm > 0 and abs(k * math.log(upm / lpm)) < 700:   # naive forms finite
        expected = 2 / (1 + math.exp(-k * math.log(upm / lpm))) - 1
        assert value == pytest.approx(expected, abs=1e-12)
        rho = upm / lpm
        assert value == pytest.approx((rho ** k - 1) / (rho ** k + 1), abs=1e-9)


@given(x=st.lists(st.integers(-10**4, 10**4), min_size=1, max_size=40),
       theta=st.integers(-10**3, 10**3), c=st.integers(-10**4, 10**4))
def test_shifting_rewards_and_theta_together(x, theta, c):
    # integers keep x + c exact, so no sample crosses theta + c by rounding
    shifted = np.asarray(x, dtype=float) + c
    assert xo(shifted, theta + c) == pytest.approx(xo(x, theta), abs=1e-12)


@given(x=st.lists(st.integers(-10**4, 10**4), min_size=1, max_size=40),
       theta=st.integers(-10**3, 10**3), a=st.floats(1e-3, 1e3))
def test_scaling_rewards_and_theta_together(x, theta, a):
    # integer rewards and theta differ by >= 1e-4 relative, far above rounding
    scaled = np.asarray(x, dtype=float) * a
    assert xo(scaled, theta * a) == pytest.approx(xo(x, theta), abs=1e-9)


@given(x=rewards, theta=st.floats(-1e3, 1e3))
def test_mirroring_rewards_negates(x, theta):
    upm, lpm = partial_moments(x, theta)
    assume(upm > 0 or lpm > 0)
    assert xo(-np.asarray(x), -theta) == pytest.approx(-xo(x, theta), abs=1e-12)


@given(x=rewards, theta=st.floats(-1e3, 1e3), i=st.integers(0, 39), bump=st.floats(0, 1e4))
def test_raising_a_reward_never_lowers_x_o(x, theta, i, bump):
    y = np.asarray(x, dtype=float).copy()
    y[i % len(y)] += bump
    assert xo(y, theta) >= xo(x, theta) - 1e-12


@given(x=rewards, theta=st.floats(-1e3, 1e3))
def test_raising_theta_never_raises_x_o(x, theta):
    assert xo(x, theta + 1.0) <= xo(x, theta) + 1e-12


@given(x=rewards)
def test_forms_agree_at_theta_zero(x):
    assert xo(x, 0.0, form="absolute") == xo(x, 0.0, form="shifted")


def test_forms_differ_away_from_zero():
    # theta = 10: shifted sums 5 above and 5 below (x_O = 0); absolute sums 15 vs 5.
    assert xo([5, 15], 10) == 0.0
    assert xo([5, 15], 10, form="absolute") == pytest.approx(0.5)


def test_vectorised_over_rows():
    rng = np.random.default_rng(7)
    x = rng.normal(0, 10, size=(20, 30))
    rows = outcome_assessment(x, 1.5, 2.0).x_o
    assert rows.shape == (20,)
    for r in range(20):
        assert rows[r] == xo(x[r], 1.5, 2.0)


def test_factor_result_and_drill_down():
    ev = OutcomeEvidence(RewardDistribution.from_samples([-10, 10, 10, 10]))
    res = UpmLpmFactor().assess(ev)
    assert res.kind == "x_O" and res.factor == "upm-lpm"
    assert res.value == pytest.approx(0.5) and res.label == "favourable"
    i = res.inputs
    assert (i["UPM"], i["LPM"], i["rho"], i["n"], i["theta"]) == (7.5, 2.5, 3.0, 4, 0.0)
    assert res.interval is not None and res.interval.level == 0.95


@pytest.mark.parametrize("value, label", [(0.9, "very favourable"), (0.5, "favourable"),
                                          (0.1, "even"), (-0.1, "even"),
                                          (-0.1000001, "unfavourable"),
                                          (-0.5, "unfavourable"),
                                          (-0.51, "very unfavourable")])
def test_verbal_scale(value, label):
    assert UpmLpmFactor()._scale.label(value) == label


def test_bad_input():
    with pytest.raises(EvidenceError, match="empty"):
        outcome_assessment([])
    with pytest.raises(EvidenceError, match="nan"):
        outcome_assessment([1.0, float("nan")])
    with pytest.raises(ParameterError, match="theta"):
        outcome_assessment([1.0], theta=float("nan"))
    with pytest.raises(ParameterError, match="theta"):
        UpmLpmFactor(theta=float("nan"))
    with pytest.raises(ParameterError, match="form"):
        UpmLpmFactor(form="abs")
    with pytest.raises(ParameterError, match="k"):
        UpmLpmFactor(k=0)
    with pytest.raises(ParameterError, match="must not decrease"):
        UpmLpmFactor(favourable_above=0.6)
    with pytest.raises(EvidenceError, match="summary"):
        OutcomeEvidence(RewardDistribution.gaussian(0, 1))
