"""Surprise ingredients: tie classes and tie structures of a next-state distribution."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import SurpriseParts
from famsec_core.surprise import TIE_RTOL, tie_classes, tie_structure


def test_tie_structure_examples() -> None:
    assert tie_structure(np.array([0.1, 0.7, 0.1, 0.1])) == pytest.approx((0.3, 0.7))
    assert tie_structure(np.array([0.4, 0.3, 0.3])) == pytest.approx((0.6, 0.4))
    assert tie_structure(np.array([0.5, 0.5])) == (1.0,)
    assert tie_structure(np.array([1 / 3, 1 - 2 / 3, 1 / 3, 0.0])) == pytest.approx((1.0,))
    assert tie_structure(np.array([0.0])) == ()


def test_tie_classes_order_and_tolerance() -> None:
    assert tie_classes(np.array([0.7, 0.1, 0.2, 0.1])).tolist() == [2, 0, 1, 0]
    near = 0.25 * (1 + TIE_RTOL / 2)
    assert tie_classes(np.array([0.25, near, 0.5])).tolist() == [0, 0, 1]
    apart = 0.25 * (1 + 10 * TIE_RTOL)
    assert tie_classes(np.array([0.25, apart, 0.5])).tolist() == [0, 1, 2]


@given(st.lists(st.sampled_from([1, 2, 3, 5]), min_size=1, max_size=8))
def test_structure_masses_sum_to_one_in_increasing_level(w: list[int]) -> None:
    p = np.array(w, dtype=float) / sum(w)
    structure = tie_structure(p)
    assert sum(structure) == pytest.approx(1.0)
    cls = tie_classes(p)
    levels = [p[cls == k][0] for k in range(len(structure))]
    assert levels == sorted(levels)
    assert structure == pytest.approx(tuple(p[cls == k].sum() for k in range(len(levels))))


def test_surprise_parts_index() -> None:
    parts = SurpriseParts(0.3, 0.2, 0.3, (0.2, 0.3, 0.5))
    assert parts.index(0.0) == 0.2 and parts.index(0.5) == pytest.approx(0.35)
    assert SurpriseParts(1.0, 0.0, 1.0).index(0.999999) <= 1.0
