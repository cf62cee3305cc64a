"""The compiled row sampler picks what the Python reference ``sample_row`` picks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from famsec_core.tabular import sample_row

numba = pytest.importorskip("numba")
from famsec_core.tabular_numba import (  # noqa: E402
    cumulative_rows,
    sample_index,
    sample_transition,
    sample_transitions,
)

# Rows with rounding slack (summing to under 1), zeros, a single entry, tiny masses.
ROWS = [[0.25, 0.5, 0.25], [0.3, 0.3, 0.3999999], [0.0, 1.0, 0.0], [1.0], [0.1] * 10,
        [1e-300, 1.0 - 1e-300], [0.7, 0.0, 0.0, 0.3]]


def csr(rows: list[list[float]]) -> tuple[np.ndarray, np.ndarray]:
    ptr = np.cumsum([0] + [len(r) for r in rows]).astype(np.int64)
    return ptr, np.array([p for r in rows for p in r], dtype=np.float64)


def test_cumulative_rows_restart_at_each_row() -> None:
    ptr, prob = csr([[0.5, 0.5], [0.1, 0.2, 0.7]])
    assert cumulative_rows(ptr, prob).tolist() == [0.5, 1.0, 0.1, 0.1 + 0.2, 0.1 + 0.2 + 0.7]


def test_twins_agree_on_every_edge_of_every_row() -> None:
    ptr, prob = csr(ROWS)
    cdf = cumulative_rows(ptr, prob)
    for r, row in enumerate(ROWS):
        # each running sum, the floats either side of it, and the ends of [0, 1)
        us = [0.0, np.nextafter(1.0, 0.0)]
        for c in cdf[ptr[r]:ptr[r + 1]]:
            us += [float(c), float(np.nextafter(c, 0.0)), float(np.nextafter(c, 2.0))]
        for u in us:
            if 0.0 <= u < 1.0:
                assert sample_transition(ptr, cdf, r, u) - ptr[r] == sample_row(row, u), (r, u)


@given(st.lists(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=8), min_size=1,
                max_size=6),
       st.lists(st.floats(0.0, 1.0, exclude_max=True), min_size=1, max_size=30))
def test_twins_agree_on_random_rows(raw: list[list[float]], us: list[float]) -> None:
    rows = [[p / (sum(r) or 1.0) for p in r] for r in raw]
    ptr, prob = csr(rows)
    cdf = cumulative_rows(ptr, prob)
    picks = sample_transitions(ptr, cdf, np.arange(len(us)) % len(rows), np.array(us))
    for i, u in enumerate(us):
        r = i % len(rows)
        assert picks[i] == sample_transition(ptr, cdf, r, u)
        assert picks[i] - ptr[r] == sample_row(rows[r], u)


def test_sample_index_is_the_twin_of_sample_row_on_one_row() -> None:
    # The compiled initial-state sampler, on every edge of every row.
    for row in ROWS:
        ptr, prob = csr([row])
        cdf = cumulative_rows(ptr, prob)
        us = [0.0, float(np.nextafter(1.0, 0.0))]
        for c in cdf:
            us += [float(c), float(np.nextafter(c, 0.0)), float(np.nextafter(c, 2.0))]
        for u in us:
            if 0.0 <= u < 1.0:
                assert sample_index(cdf, u) == sample_row(row, u), (row, u)
