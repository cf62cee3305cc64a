"""numba kernels that sample transitions of a :class:`~famsec_core.TabularMDP` in compiled code.

Import this module only from compiled code paths (it imports numba). The sampling
convention of :mod:`famsec_core.tabular` -- one uniform draw ``u``, the first transition
of the row whose cumulative probability exceeds ``u``, rounding slack on the last -- is
implemented here once for compiled loops, over the rows' running sums::

    cdf = cumulative_rows(mdp.row_ptr, mdp.prob)       # once per MDP
    j = sample_transition(mdp.row_ptr, cdf, row, u)     # index into next_state, reward

The running sums are accumulated left to right from 0.0, the very sums the Python
reference :func:`famsec_core.tabular.sample_row` forms, so both pick the same transition
for every ``u`` (the tests check this on rounding edges). Indices are cast to unsigned
integers (all are >= 0), which spares numba its negative-index wraparound in hot loops.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["cumulative_rows", "sample_transition", "sample_transitions", "sample_index"]

#: Index cast: numba wraps negative signed indices around (a shift, a mask and an add per
#: access); unsigned indices skip that.
_ix = np.uint64


@numba.njit(cache=True)
def cumulative_rows(row_ptr: np.ndarray, prob: np.ndarray) -> np.ndarray:
    """Per-row running sums of ``prob``, accumulated left to right from 0."""
    cdf = np.empty(prob.shape[0])
    for r in range(row_ptr.shape[0] - 1):
        acc = 0.0
        for j in range(row_ptr[r], row_ptr[r + 1]):
            acc += prob[j]
            cdf[j] = acc
    return cdf


@numba.njit(cache=True, inline="always")
def sample_transition(row_ptr: np.ndarray, cdf: np.ndarray, row: int, u: float) -> int:
    """Index (into ``next_state``, ``reward``) of the transition of ``row`` drawn by ``u``."""
    j = row_ptr[_ix(row)]
    last = row_ptr[_ix(row + 1)] - 1
    while j < last and u >= cdf[_ix(j)]:
        j += 1
    return j


@numba.njit(cache=True, inline="always")
def sample_index(cdf: np.ndarray, u: float) -> int:
    """The position in one row of running sums ``cdf`` drawn by ``u`` (slack on the last):
    an initial state from ``TabularMDP.initial_cdf()``."""
    j = 0
    last = cdf.shape[0] - 1
    while j < last and u >= cdf[_ix(j)]:
        j += 1
    return j


@numba.njit(cache=True)
def sample_transitions(row_ptr: np.ndarray, cdf: np.ndarray, rows: np.ndarray,
                       u: np.ndarray) -> np.ndarray:
    """:func:`sample_transition` of ``rows[i]`` by ``u[i]`` for every ``i``."""
    out = np.empty(rows.shape[0], dtype=np.int64)
    for i in range(rows.shape[0]):
        out[i] = sample_transition(row_ptr, cdf, rows[i], u[i])
    return out
