"""Reference properties: true of one method, not of every implementation (opt-in).

A factor suite runs them when named in ``reference=``:

- ``"gaussian-x_Q"``, the paper's Gaussian Hellinger x_Q (Israelsen et al. 2018) with its
  default constants (alpha = 1/2, L = 2, k = 5): x_Q is non-decreasing in the candidate's
  mean; ``x_Q(C, T) + x_Q(T, C) = 2``; ``q = logit(x_Q / 2) / 5`` is proportional to
  ``r^(-1/2)`` (the scaling the paper's worked example fixes); and the value computed by hand
  from the formula, ``(mu_t, s_t, mu_c, s_c, r) = (0, 1, 1, 1, 4) -> 1.4041`` (H2 = 1 -
  exp(-1/8), q = 0.1714; the paper's text's k = 1/5 would give 1.0171).
- ``"upm-lpm"``, Aitken's outcome assessment (Aitken et al. 2016) at theta = 0 and k = 1:
  the reference values of Aitken's thesis, and ``x_O(-R) = -x_O(R)`` (unless every outcome
  is 0, where LPM = 0 gives x_O = 1 both ways).

Distributions with an exact mean and standard deviation are built from two samples
``mu -+ s / sqrt(2)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from hypothesis import reject
from hypothesis import strategies as st

from ...components import Factor
from ...evidence import OutcomeEvidence, SolverQualityEvidence
from ...values import RewardDistribution, RewardRange
from ..strategies.rewards import reward_distributions
from .core import REFERENCE, Property

__all__ = ["REFERENCE_SUITES", "exact_distribution", "reference_properties"]


def exact_distribution(mean: float, std: float) -> RewardDistribution:
    """Two samples whose mean is ``mean`` and whose sample std is ``std``."""
    half = std / math.sqrt(2.0)
    return RewardDistribution.from_samples([mean - half, mean + half])


def _xq(factor: Factor, mu_t: float, s_t: float, mu_c: float, s_c: float, r: float) -> float:
    ev = SolverQualityEvidence(exact_distribution(mu_c, s_c), exact_distribution(mu_t, s_t),
                               RewardRange(-r / 2, r / 2, source="reference"))
    return factor.assess(ev).value


_PAIRS = st.tuples(st.floats(-5, 5), st.floats(0.1, 3), st.floats(-5, 5), st.floats(0.1, 3),
                   st.floats(1.0, 100.0))


def _gaussian_xq(factor: Factor) -> list[Property]:
    def monotone(example: tuple[tuple[float, ...], float]) -> None:
        (mu_t, s_t, mu_c, s_c, r), up = example
        low, high = _xq(factor, mu_t, s_t, mu_c, s_c, r), _xq(factor, mu_t, s_t, mu_c + up,
                                                              s_c, r)
        assert high >= low - 1e-12, f"raising the candidate's mean by {up} lowers x_Q " \
            f"from {low!r} to {high!r}"

    def antisymmetric(pair: tuple[float, ...]) -> None:
        mu_t, s_t, mu_c, s_c, r = pair
        total = _xq(factor, mu_t, s_t, mu_c, s_c, r) + _xq(factor, mu_c, s_c, mu_t, s_t, r)
        assert math.isclose(total, 2.0, abs_tol=1e-9), f"x_Q(C, T) + x_Q(T, C) = {total!r}"

    def q_of(x: float) -> float:
        return -math.log(2.0 / x - 1.0) / 5.0

    def r_scaling(pair: tuple[float, ...]) -> None:
        mu_t, s_t, mu_c, s_c, r = pair
        a, b = _xq(factor, mu_t, s_t, mu_c, s_c, r), _xq(factor, mu_t, s_t, mu_c, s_c, 4 * r)
        if not (min(a, b) > 1e-6 and max(a, b) < 2 - 1e-6) or abs(a - 1) < 1e-9:
            reject()
        ratio = q_of(a) / q_of(b)
        assert math.isclose(ratio, 2.0, rel_tol=1e-6), \
            f"q(r) / q(4 r) = {ratio!r}; q proportional to r^(-1/2) gives 2"

    def pinned(_: None) -> None:
        value = _xq(factor, 0.0, 1.0, 1.0, 1.0, 4.0)
        assert abs(value - 1.4041) < 5e-5, \
            f"(mu_t, s_t, mu_c, s_c, r) = (0, 1, 1, 1, 4) gives {value!r}; the formula gives 1.4041"

    return [
        Property("monotone in the mean", "x_Q does not fall as the candidate's mean rises",
                 lambda: st.tuples(_PAIRS, st.floats(0.0, 10.0)), monotone, REFERENCE),
        Property("x_Q(C, T) + x_Q(T, C) = 2", "swapping candidate and trusted mirrors x_Q",
                 lambda: _PAIRS, antisymmetric, REFERENCE),
        Property("q proportional to r^(-1/2)", "the paper's scaling with the reward range",
                 lambda: _PAIRS, r_scaling, REFERENCE),
        Property("the hand-computed value", "(0, 1, 1, 1, 4) -> x_Q = 1.4041",
                 lambda: st.just(None), pinned, REFERENCE, share=0.0),
    ]


#: The reference values of Aitken's thesis (Aitken 2016) at theta = 0.
AITKEN_VALUES: tuple[tuple[tuple[float, ...], float], ...] = (
    ((10.0,), 1.0), ((-10.0,), -1.0), ((-5.0, 25.0), 2 / 3), ((-25.0, 5.0), -2 / 3),
    ((-10.0, 10.0), 0.0), ((-10.0, 10.0, 10.0, 10.0), 0.5), ((10.0, -10.0, -10.0, -10.0), -0.5),
)


def _xo(factor: Factor, samples: Sequence[float] | np.ndarray) -> float:
    return factor.assess(OutcomeEvidence(RewardDistribution.from_samples(samples))).value


def _upm_lpm(factor: Factor) -> list[Property]:
    def aitken(_: None) -> None:
        wrong = [f"x_O({list(samples)}) = {value!r} (Aitken: {expected:.6g})"
                 for samples, expected in AITKEN_VALUES
                 if not math.isclose(value := _xo(factor, samples), expected, abs_tol=1e-12)]
        assert not wrong, "; ".join(wrong)

    def mirrored(d: RewardDistribution) -> None:
        assert d.samples is not None
        if not np.any(d.samples):
            reject()  # every outcome at theta: LPM = 0 gives x_O = 1 either way
        a, b = _xo(factor, d.samples), _xo(factor, -d.samples)
        assert math.isclose(a, -b, abs_tol=1e-9), f"x_O(R) = {a!r} but x_O(-R) = {b!r}"

    return [
        Property("Aitken's values", "the reference values of Aitken's thesis",
                 lambda: st.just(None), aitken, REFERENCE, share=0.0),
        Property("x_O(-R) = -x_O(R)", "mirroring every outcome about 0 mirrors x_O",
                 reward_distributions, mirrored, REFERENCE),
    ]


#: Reference suite name -> the properties it builds for a factor.
REFERENCE_SUITES: dict[str, Callable[[Factor], list[Property]]] = {
    "gaussian-x_Q": _gaussian_xq,
    "upm-lpm": _upm_lpm,
}


def reference_properties(factor: Factor, names: Sequence[str]) -> list[Property]:
    """The properties of the reference suites ``names``; ValueError for an unknown name."""
    out: list[Property] = []
    for name in names:
        build = REFERENCE_SUITES.get(name)
        if build is None:
            raise ValueError(f"no reference suite {name!r}; known: "
                             f"{', '.join(REFERENCE_SUITES)}")
        out += build(factor)
    return out
