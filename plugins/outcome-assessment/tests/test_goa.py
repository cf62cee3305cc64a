"""Generalized outcome assessment (Conlon et al. 2022): reduction to 2 P(success) - 1, edges."""

from __future__ import annotations

import math

import numpy as np
import pytest
from famsec_outcome_assessment.goa import (
    GoaFactor,
    class_probabilities,
    goa,
    goa_moments,
    parse_edges,
)
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import EvidenceError, OutcomeEvidence, ParameterError, RewardDistribution


def probs(m_min: int = 1, m_max: int = 8):
    return st.lists(st.floats(0, 1), min_size=m_min, max_size=m_max).filter(
        lambda w: sum(w) > 1e-6).map(lambda w: (np.asarray(w) / sum(w)).tolist())


@given(p=st.floats(0, 1))
def test_two_classes_reduce_to_twice_success_minus_one(p):
    assert float(goa([1 - p, p], 2)) == pytest.approx(2 * p - 1, abs=1e-12)


@given(x=st.lists(st.floats(-1e4, 1e4), min_size=1, max_size=50), theta=st.floats(-1e4, 1e4))
def test_two_classes_from_samples(x, theta):
    ev = OutcomeEvidence(RewardDistribution.from_samples(x))
    res = GoaFactor(edges=repr(theta), resamples=0).assess(ev)
    assert res.value == pytest.approx(2 * np.mean(np.asarray(x) >= theta) - 1, abs=1e-12)


@given(p=probs(2), data=st.data())
def test_matches_logistic_form_and_range(p, data):
    z = data.draw(st.integers(1, len(p)))
    d_lpm, d_upm = goa_moments(p, z)
    value = float(goa(p, z))
    assert -1.0 <= value <= 1.0
    if d_lpm > 0 and d_upm > 0 and abs(math.log(d_upm / d_lpm)) < 700:   # naive form finite
        expected = 2 / (1 + math.exp(-math.log(d_upm / d_lpm))) - 1
        assert value == pytest.approx(expected, abs=1e-12)


@given(p=probs(2), data=st.data())
def test_moving_mass_up_never_lowers_goa(p, data):
    z = data.draw(st.integers(1, len(p)))
    i = data.draw(st.integers(0, len(p) - 2))
    j = data.draw(st.integers(i + 1, len(p) - 1))
    moved = list(p)
    amount = moved[i] * data.draw(st.floats(0, 1))
    moved[i] -= amount
    moved[j] += amount
    assert float(goa(moved, z)) >= float(goa(p, z)) - 1e-12


def test_weights_and_edge_rules():
    p = [0.1, 0.2, 0.3, 0.4]
    d_lpm, d_upm = goa_moments(p, 3)
    assert float(d_lpm) == pytest.approx(2 * 0.1 + 1 * 0.2)
    assert float(d_upm) == pytest.approx(1 * 0.3 + 2 * 0.4)
    assert float(goa(p, 1)) == 1.0                      # D_LPM = 0
    assert float(goa([0.5, 0.5, 0.0], 3)) == -1.0       # D_UPM = 0
    assert goa(np.array([[0.5, 0.5], [0.0, 1.0]]), 2).tolist() == [0.0, 1.0]


def test_classes_and_tails():
    x = [-1e9, -1.0, 0.0, 0.5, 1.0, 1e9]
    p = class_probabilities(x, (0.0, 1.0))
    # (-inf, 0) holds -1e9, -1; [0, 1) holds 0, 0.5; [1, +inf) holds 1, 1e9.
    assert p.tolist() == pytest.approx([2 / 6, 2 / 6, 2 / 6])


def test_factor_drill_down_and_label():
    x = [-100] * 1 + [50] * 3 + [500] * 6
    res = GoaFactor(edges="0, 100", z_star=2).assess(
        OutcomeEvidence(RewardDistribution.from_samples(x)))
    assert [c["count"] for c in res.inputs["classes"]] == [1, 3, 6]
    assert res.inputs["classes"][0]["rewards"] == "(-inf, 0)"
    assert res.inputs["classes"][2]["rewards"] == "[100, +inf)"
    assert res.inputs["D_LPM"] == pytest.approx(0.1)
    assert res.inputs["D_UPM"] == pytest.approx(0.3 + 2 * 0.6)
    assert res.value == pytest.approx((1.5 - 0.1) / 1.6)
    assert res.inputs["goa_01"] == pytest.approx((res.value + 1) / 2)
    assert res.label == "highly likely"
    assert res.params["edges"] == "0.0,100.0"        # canonical form
    assert res.interval is not None


@pytest.mark.parametrize("g01, label", [(0.95, "highly likely"), (0.9, "highly likely"),
                                        (0.8, "likely"), (0.5, "even chance"),
                                        (0.3, "even chance"), (0.2, "unlikely"),
                                        (0.05, "highly unlikely")])
def test_goa_scale_on_the_unit_rescaling(g01, label):
    assert GoaFactor()._scale.label(g01) == label


@pytest.mark.parametrize("text", ["", "a", "1,0", "0,0", "inf", "-inf,0", "nan", "1,,2"])
def test_bad_edges(text):
    with pytest.raises(ValueError):
        parse_edges(text)
    with pytest.raises(ParameterError, match="edges"):
        GoaFactor(edges=text)


def test_bad_z_star_and_probabilities():
    with pytest.raises(ParameterError, match="z_star"):
        GoaFactor(edges="0", z_star=3)
    with pytest.raises(ParameterError, match="z_star"):
        GoaFactor(z_star=0)
    with pytest.raises(EvidenceError, match="sum to 1"):
        goa([0.5, 0.6], 1)
    with pytest.raises(EvidenceError):
        goa([-0.5, 1.5], 1)
    with pytest.raises(ParameterError, match="z_star"):
        goa([0.5, 0.5], 3)
