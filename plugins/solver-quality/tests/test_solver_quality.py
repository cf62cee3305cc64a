"""x_Q, Gaussian form: every invariant of the paper's form, its reference values, its errors."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from famsec_solver_quality.solver_quality import (
    hellinger2_gaussian,
    quality_index,
    solver_quality,
    squash,
)
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy import integrate, optimize

from famsec_core import EvidenceError, ParameterError

means = st.floats(-1e3, 1e3, allow_nan=False)
stds = st.floats(1e-1, 1e3, allow_nan=False)        # well above the floor 1e-6 r
ranges = st.floats(1e-1, 1e4, allow_nan=False)


def xq(mu_t, s_t, mu_c, s_c, r, **kw) -> float:
    return float(solver_quality(mu_t, s_t, mu_c, s_c, r, **kw).x_q)


# -- reference values ----------------------------------------------------------------------

def test_spec_hand_computed_value_pins_k():
    res = solver_quality(0, 1, 1, 1, 4)
    assert float(res.h2) == pytest.approx(1 - math.exp(-1 / 8), rel=1e-14)
    assert float(res.f) == 0.25
    assert round(float(res.q), 4) == 0.1714          # by hand: 0.17140 (0.171394)
    assert float(res.x_q) == pytest.approx(1.4041, abs=5e-5)
    # dividing by 5, as the paper's text says, would give 1.0171: k = 5 multiplies.
    assert xq(0, 1, 1, 1, 4, k=1 / 5) == pytest.approx(1.0171, abs=5e-5)


def _solve_dmu(x_target: float, r: float, s_t: float, s_c: float, sign: float) -> float:
    """The mean difference for which x_Q(r) = x_target, given both stds."""
    q_target = -math.log(2 / x_target - 1) / 5   # invert x = 2 / (1 + exp(-5 q))
    assert math.copysign(1, q_target) == sign

    def gap(d: float) -> float:
        return float(solver_quality(0, s_t, sign * d, s_c, r).q) - q_target

    return sign * optimize.brentq(gap, 1e-12, 1e3 * r, xtol=1e-14, rtol=1e-14)


@settings(deadline=None)
@given(s_t=st.floats(0.05, 2.0), ratio=st.floats(1.0, 4.0))
def test_paper_worked_example_point_b(s_t, ratio):
    # B: lower mean, larger variance: x_Q = 0.667 at r = 5, 0.002 at r = 0.05.
    s_c = s_t * ratio
    dmu = _solve_dmu(0.667, 5.0, s_t, s_c, -1.0)
    assert xq(0, s_t, dmu, s_c, 5.0) == pytest.approx(0.667, abs=1e-9)
    assert round(xq(0, s_t, dmu, s_c, 0.05), 3) == 0.002
    q5, q005 = (float(solver_quality(0, s_t, dmu, s_c, r).q) for r in (5.0, 0.05))
    assert q005 / q5 == pytest.approx(math.sqrt(5.0 / 0.05), rel=1e-12)


@settings(deadline=None)
@given(s_t=st.floats(0.05, 2.0), ratio=st.floats(1.0, 4.0))
def test_paper_worked_example_point_c(s_t, ratio):
    # C: higher mean, larger variance: x_Q = 1.095 at r = 5, 1.995 at r = 0.005.
    s_c = s_t * ratio
    dmu = _solve_dmu(1.095, 5.0, s_t, s_c, 1.0)
    assert xq(0, s_t, dmu, s_c, 5.0) == pytest.approx(1.095, abs=1e-9)
    assert round(xq(0, s_t, dmu, s_c, 0.005), 3) == 1.995


# -- properties of the paper's form --------------------------------------------------------

@given(mu=means, s=st.floats(0, 1e3), r=ranges)
def test_identical_distributions_give_one(mu, s, r):
    assert xq(mu, s, mu, s, r) == 1.0


@given(mu_t=means, s_t=stds, mu_c=means, s_c=stds, stretch=st.floats(1.0, 100.0))
def test_bounds_open_interval(mu_t, s_t, mu_c, s_c, stretch):
    # r spans both means, as it does when it spans every episode reward.
    r = max(abs(mu_c - mu_t), 1e-3) * stretch
    value = xq(mu_t, s_t, mu_c, s_c, r)
    assert 0.0 < value < 2.0


@given(mu_t=means, s_t=stds, a=means, b=means, s_c=stds, r=ranges)
def test_non_decreasing_in_candidate_mean(mu_t, s_t, a, b, s_c, r):
    lo, hi = sorted((a, b))
    assert xq(mu_t, s_t, lo, s_c, r) <= xq(mu_t, s_t, hi, s_c, r) + 1e-12


@given(mu_t=means, s_t=st.floats(0, 1e3), mu_c=means, s_c=st.floats(0, 1e3), r=ranges,
       L=st.floats(0.5, 10), k=st.floats(0.1, 10))
def test_swapping_candidate_and_trusted_sums_to_L(mu_t, s_t, mu_c, s_c, r, L, k):
    total = xq(mu_t, s_t, mu_c, s_c, r, L=L, k=k) + xq(mu_c, s_c, mu_t, s_t, r, L=L, k=k)
    assert total == pytest.approx(L, abs=1e-12 * L)


@given(mu_t=st.integers(-10**6, 10**6), s_t=stds, mu_c=st.integers(-10**6, 10**6), s_c=stds,
       r=ranges, c=st.integers(-10**9, 10**9), unit=st.sampled_from([1.0, 2.0 ** -20]))
def test_shift_invariance(mu_t, s_t, mu_c, s_c, r, c, unit):
    # Means and shift on a binary grid, so mu + c is exact: q grows like sqrt(|dmu|) when
    # the stds differ, so rounding in a float shift would itself move x_Q.
    mu_t, mu_c, c = mu_t * unit, mu_c * unit, c * unit
    assert xq(mu_t + c, s_t, mu_c + c, s_c, r) == pytest.approx(
        xq(mu_t, s_t, mu_c, s_c, r), abs=1e-12)


@given(mu_t=means, s_t=st.floats(0, 1e3), mu_c=means, s_c=st.floats(0, 1e3), r=ranges,
       a=st.floats(1e-3, 1e3))
def test_scale_invariance_rewards_and_range_together(mu_t, s_t, mu_c, s_c, r, a):
    # Holds even at the floor, since the floor scales with r.
    assert xq(a * mu_t, a * s_t, a * mu_c, a * s_c, a * r) == pytest.approx(
        xq(mu_t, s_t, mu_c, s_c, r), abs=1e-9)


@given(mu_t=means, s_t=stds, mu_c=means, s_c=stds, r=ranges, factor=st.floats(1e-2, 1e2))
def test_q_proportional_to_inverse_sqrt_range(mu_t, s_t, mu_c, s_c, r, factor):
    assume(abs(mu_c - mu_t) > 1e-6)
    assume(min(s_t, s_c) > 1e-6 * r * max(factor, 1.0))   # neither sigma at the floor
    q1 = float(solver_quality(mu_t, s_t, mu_c, s_c, r).q)
    q2 = float(solver_quality(mu_t, s_t, mu_c, s_c, r * factor).q)
    assert q2 == pytest.approx(q1 / math.sqrt(factor), rel=1e-9)


@given(alpha=st.floats(0, 3), mu_t=means, s_t=stds, mu_c=means, s_c=stds, r=ranges)
def test_alpha_is_the_exponent_of_f(alpha, mu_t, s_t, mu_c, s_c, r):
    res = solver_quality(mu_t, s_t, mu_c, s_c, r, alpha=alpha)
    expected = np.sign(mu_c - mu_t) * (abs(mu_c - mu_t) / r) ** alpha * math.sqrt(res.h2)
    assert float(res.q) == pytest.approx(expected, rel=1e-12, abs=1e-300)


# -- the Hellinger distance ----------------------------------------------------------------

@settings(deadline=None)
@given(mu1=st.floats(-10, 10), s1=st.floats(0.1, 5), mu2=st.floats(-10, 10),
       s2=st.floats(0.1, 5))
def test_closed_form_h2_matches_numerical_integration(mu1, s1, mu2, s2):
    def sqrt_pq(x: float) -> float:
        log_p = -0.5 * ((x - mu1) / s1) ** 2 - math.log(s1)
        log_q = -0.5 * ((x - mu2) / s2) ** 2 - math.log(s2)
        return math.exp(0.5 * (log_p + log_q)) / math.sqrt(2 * math.pi)

    lo, hi = min(mu1, mu2) - 15 * max(s1, s2), max(mu1, mu2) + 15 * max(s1, s2)
    bc, _ = integrate.quad(sqrt_pq, lo, hi, points=sorted({mu1, mu2}), limit=200,
                           epsabs=1e-12, epsrel=1e-12)
    assert float(hellinger2_gaussian(mu1, s1, mu2, s2)) == pytest.approx(1 - bc, abs=1e-8)


@given(mu1=means, s1=stds, mu2=means, s2=stds)
def test_h2_is_symmetric_and_bounded(mu1, s1, mu2, s2):
    h = float(hellinger2_gaussian(mu1, s1, mu2, s2))
    assert 0.0 <= h <= 1.0
    assert h == float(hellinger2_gaussian(mu2, s2, mu1, s1))


def test_h2_extremes_and_precision():
    assert float(hellinger2_gaussian(0, 1, 0, 1)) == 0.0
    assert float(hellinger2_gaussian(0, 1, 1e4, 1)) == 1.0
    # Near-identical distributions keep full precision (no 1 - (1 - eps) cancellation).
    assert float(hellinger2_gaussian(0, 1, 1e-8, 1)) == pytest.approx(1e-16 / 8, rel=1e-9)
    # Huge and tiny sigmas neither overflow nor underflow.
    assert float(hellinger2_gaussian(0, 1e200, 0, 1e200)) == 0.0
    assert 0 < float(hellinger2_gaussian(0, 1e-200, 0, 2e-200)) < 1


# -- the sigma floor -----------------------------------------------------------------------

def test_identical_point_masses_give_h2_zero_and_x_q_one():
    res = solver_quality(7.0, 0.0, 7.0, 0.0, 10.0)
    assert float(res.h2) == 0.0 and float(res.x_q) == 1.0
    assert float(res.sigma_t) == float(res.sigma_c) == pytest.approx(1e-5)


@given(mu=means, d=st.floats(1e-3, 1e3), r=ranges)
def test_distinct_point_masses_do_not_divide_by_zero(mu, d, r):
    res = solver_quality(mu, 0.0, mu + d, 0.0, r)
    assert np.isfinite(res.x_q) and float(res.x_q) > 1.0
    assert float(res.sigma_t) == pytest.approx(1e-6 * r)


def test_floor_is_a_parameter_and_only_binds_below_it():
    a = solver_quality(0, 0.5, 1, 0.5, 10, sigma_floor=1e-6)
    b = solver_quality(0, 0.5, 1, 0.5, 10, sigma_floor=0.01)    # floor 0.1 < 0.5
    c = solver_quality(0, 0.5, 1, 0.5, 10, sigma_floor=0.1)     # floor 1 > 0.5
    assert float(a.x_q) == float(b.x_q) != float(c.x_q)
    assert float(c.sigma_t) == 1.0


# -- vectorisation and the pieces ----------------------------------------------------------

def test_vectorised_matches_scalar():
    rng = np.random.default_rng(3)
    mu_t, mu_c = rng.normal(0, 10, 50), rng.normal(0, 10, 50)
    s_t, s_c = rng.uniform(0, 5, 50), rng.uniform(0, 5, 50)
    vec = solver_quality(mu_t, s_t, mu_c, s_c, 40.0)
    assert vec.x_q.shape == (50,)
    for i in range(50):
        assert vec.x_q[i] == xq(mu_t[i], s_t[i], mu_c[i], s_c[i], 40.0)


def test_pieces_compose():
    q, f = quality_index(-2.0, 0.25, 8.0)
    assert float(f) == 0.25 and float(q) == -0.25
    assert float(squash(q)) == pytest.approx(2 / (1 + math.exp(1.25)))
    assert float(squash(0.0, L=3.0)) == 1.5


@given(st.floats(allow_nan=True, allow_infinity=True))
@example(1e308)
@example(-1e308)
@example(-math.inf)
@example(math.nan)
@example(-800.0)
def test_squash_is_scipys_logistic_without_warnings(q):
    # numpy logistic in place of scipy.special.expit (import cost): same values to 1e-15,
    # no overflow warnings at any input, scalar and array alike.
    from scipy.special import expit

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = squash(q)
        arr = squash(np.array([q, -q, 0.0]))
    want = 2.0 * expit(5.0 * q)
    if math.isnan(want):
        assert math.isnan(float(got))
    else:
        assert abs(float(got) - want) <= 1e-15 and 0.0 <= float(got) <= 2.0
    want_arr = 2.0 * expit(np.array([5.0 * q, 5.0 * -q, 0.0]))
    np.testing.assert_allclose(arr, want_arr, rtol=0, atol=1e-15)


# -- bad input -----------------------------------------------------------------------------

@pytest.mark.parametrize("args, match", [
    ((0, -1, 0, 1, 1), "s_t = -1.0.*>= 0"),
    ((0, 1, 0, float("nan"), 1), "s_c = nan"),
    ((float("inf"), 1, 0, 1, 1), "mu_t = inf"),
    ((0, 1, 0, 1, 0), "r = 0.0"),
    ((0, 1, 0, 1, -3), "r = -3.0"),
])
def test_bad_evidence_is_rejected(args, match):
    with pytest.raises(EvidenceError, match=match):
        solver_quality(*args)


@pytest.mark.parametrize("kw", [{"alpha": -1}, {"L": 0}, {"k": float("nan")},
                                {"sigma_floor": 0}])
def test_bad_constants_are_rejected(kw):
    with pytest.raises(ParameterError):
        solver_quality(0, 1, 1, 1, 1, **kw)


def test_extreme_sigma_ratios_stay_exact_without_warnings():
    with np.errstate(all="raise"):
        h = float(hellinger2_gaussian(0.0, 1e-200, 0.0, 1e200))
        assert h == pytest.approx(1.0)
        assert float(hellinger2_gaussian(0.0, 1e-300, 1e300, 1e-300)) == 1.0
        assert float(solver_quality(0, 0, 1e-300, 0, 1e-300).x_q) > 1.0
