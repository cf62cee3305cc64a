"""The VIP escort's tabular export, built with array operations only.

State ``(u, p)`` (1-based node ids) has index ``(u - 1) * N + (p - 1)``; CSR row
``s * n_actions + a``. A non-terminal row lists the joint outcomes UGV-outer,
pursuer-inner (see :mod:`famsec_vip_escort.model`); a terminal state (``u`` is the
exit, or ``u = p``) absorbs with one self-transition of probability 1 and reward 0.

The rows are filled in blocks of consecutive UGV nodes: within a block every array
is computed at once from the kernels (``numpy.repeat`` over row lengths), so the
only Python loop is over blocks, never over state-action pairs.
"""

from __future__ import annotations

import functools

import attrs
import numpy as np
from famsec_core import TabularMDP

from .model import Kernels, ro_array

__all__ = ["FACTORED_KIND", "VipFactored", "export", "decode_state", "encode_state"]

#: ``VipFactored.kind``: what a solver checks before using the factored structure.
FACTORED_KIND = "vip-escort/ugv-pursuer"

#: Transitions computed per block; bounds the temporary memory of the export.
BLOCK_TRANSITIONS = 2_000_000


@attrs.frozen(eq=False)
class VipFactored:
    """The joint transition as two kernels and a reward rule (0-based node indices).

    ``P((u', p') | (u, p), a) = K_a(u, u') * M(p, p')`` for non-terminal ``(u, p)``.
    Reward rule on the transition into ``(u', p')``: ``rwd_caught`` if ``u' = p'`` (or,
    with ``swap_is_capture``, if ``u' = p`` and ``p' = u``: the next state is then
    ``(u', u')``), else ``rwd_exit`` if ``u' = exit``, else ``rwd_sense``. Terminal states
    (``terminal[u, p]``) have value 0.
    """

    kernels: Kernels
    exit: int
    rwd_exit: float
    rwd_caught: float
    rwd_sense: float
    swap_is_capture: bool
    terminal: np.ndarray = attrs.field(converter=ro_array(np.bool_))
    kind: str = FACTORED_KIND

    @property
    def n_nodes(self) -> int:
        return self.kernels.n_nodes


def decode_state(n_nodes: int, index: int) -> tuple[int, int]:
    """Tabular index -> state ``(u, p)``."""
    u, p = divmod(int(index), n_nodes)
    return (u + 1, p + 1)


def encode_state(n_nodes: int, state: tuple[int, int]) -> int:
    """State ``(u, p)`` -> tabular index."""
    u, p = state
    return (int(u) - 1) * n_nodes + (int(p) - 1)


def terminal_mask(n_nodes: int, exit0: int) -> np.ndarray:
    """``mask[u, p]``: whether ``(u+1, p+1)`` is terminal (0-based exit ``exit0``)."""
    mask = np.eye(n_nodes, dtype=bool)
    mask[exit0, :] = True
    return mask


def export(factored: VipFactored, start: tuple[int, int], discount: float) -> TabularMDP:
    """The TabularMDP of the factored model (see the module docstring for the layout)."""
    k = factored.kernels
    n, n_act = k.n_nodes, k.n_actions
    per_row_ugv = np.diff(k.ugv_ptr).reshape(n, n_act)
    per_pur = np.diff(k.pur_ptr)
    counts = per_row_ugv[:, None, :] * per_pur[None, :, None]  # (u, p, a)
    term_flat = factored.terminal.ravel()
    counts[factored.terminal] = 1
    counts = counts.ravel()
    row_ptr = np.zeros(counts.size + 1, dtype=np.int64)
    np.cumsum(counts, out=row_ptr[1:])
    nnz = int(row_ptr[-1])
    next_state = np.empty(nnz, dtype=np.int64)
    prob = np.empty(nnz, dtype=np.float64)
    reward = np.empty(nnz, dtype=np.float64)

    rows_per_u = n * n_act
    per_u = row_ptr[rows_per_u::rows_per_u] - row_ptr[:-1:rows_per_u]
    u0 = 0
    while u0 < n:
        u1, size = u0 + 1, int(per_u[u0])
        while u1 < n and size + per_u[u1] <= BLOCK_TRANSITIONS:
            size += int(per_u[u1])
            u1 += 1
        _fill_block(factored, row_ptr, counts, term_flat, u0 * rows_per_u, u1 * rows_per_u,
                    next_state, prob, reward)
        u0 = u1

    return TabularMDP(
        n_states=n * n, n_actions=n_act, row_ptr=row_ptr, next_state=next_state, prob=prob,
        reward=reward, terminal=term_flat, initial_state=encode_state(n, start),
        discount=discount, decode=functools.partial(decode_state, n),
        encode=functools.partial(encode_state, n), factored=factored)


def _fill_block(f: VipFactored, row_ptr: np.ndarray, counts: np.ndarray, term_flat: np.ndarray,
                r0: int, r1: int, next_state: np.ndarray, prob: np.ndarray,
                reward: np.ndarray) -> None:
    k = f.kernels
    n, n_act = k.n_nodes, k.n_actions
    lo, hi = int(row_ptr[r0]), int(row_ptr[r1])
    rows = np.repeat(np.arange(r0, r1, dtype=np.int64), counts[r0:r1])
    pos = np.arange(lo, hi, dtype=np.int64) - row_ptr[rows]  # position within the row
    s, a = np.divmod(rows, n_act)
    del rows
    u, p = np.divmod(s, n)
    width = k.pur_ptr[p + 1] - k.pur_ptr[p]
    i, j = np.divmod(pos, width)
    del pos, width
    iu = k.ugv_ptr[u * n_act + a] + i
    ip = k.pur_ptr[p] + j
    del a, i, j
    u2, p2 = k.ugv_next[iu], k.pur_next[ip]
    pr = k.ugv_prob[iu] * k.pur_prob[ip]
    del iu, ip
    caught = u2 == p2
    if f.swap_is_capture:
        swap = (u2 == p) & (p2 == u)
        caught |= swap
        p2 = np.where(swap, u2, p2)
    rew = np.where(caught, f.rwd_caught, np.where(u2 == f.exit, f.rwd_exit, f.rwd_sense))
    ns = u2 * n + p2
    term = term_flat[s]
    ns[term] = s[term]
    pr[term] = 1.0
    rew[term] = 0.0
    next_state[lo:hi] = ns
    prob[lo:hi] = pr
    reward[lo:hi] = rew
