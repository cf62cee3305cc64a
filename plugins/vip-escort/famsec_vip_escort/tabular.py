"""The VIP escort's tabular export, built with array operations only.

State ``(u, p)`` (1-based node ids) has index ``(u - 1) * N + (p - 1)``; CSR row
``s * n_actions + a``. A non-terminal row lists the joint outcomes pursuer-outer,
UGV-inner (see :mod:`famsec_vip_escort.model`); a terminal state (``u`` is the
exit, or ``u = p``) absorbs with one self-transition of probability 1 and reward 0.

The export carries the model's :class:`~famsec_core.tabular.FactoredLayout`
(:meth:`VipFactored.layout`: the UGV controlled, the pursuer uncontrolled), which solvers
such as value iteration exploit.

The rows are filled in blocks of consecutive UGV nodes: within a block every array
is computed at once from the kernels (``numpy.repeat`` over row lengths), so the
only Python loop is over blocks, never over state-action pairs.
"""

from __future__ import annotations

import functools

import attrs
import numpy as np

from famsec_core.tabular import FactoredLayout, TabularMDP

from .model import Kernels, ro_array

__all__ = ["VipFactored", "export", "decode_state", "encode_state"]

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

    @property
    def n_nodes(self) -> int:
        return self.kernels.n_nodes

    def arrival_reward(self) -> np.ndarray:
        """``R[u', p']``: the reward of a transition into ``(u', p')`` (0-based nodes)."""
        n = self.n_nodes
        rew = np.full((n, n), self.rwd_sense)
        rew[self.exit, :] = self.rwd_exit
        rew[np.arange(n), np.arange(n)] = self.rwd_caught
        return rew

    def layout(self) -> FactoredLayout:
        """The core's declared form of this structure: the UGV is the controlled part, the
        pursuer the uncontrolled one, a swap of the two is a capture."""
        k = self.kernels
        return FactoredLayout(k.n_actions, k.ugv_ptr, k.ugv_next, k.ugv_prob, k.pur_ptr,
                              k.pur_next, k.pur_prob, self.arrival_reward(), self.terminal,
                              swap_to_diagonal=self.swap_is_capture)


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
    arrival = factored.arrival_reward()
    u0 = 0
    while u0 < n:
        u1, size = u0 + 1, int(per_u[u0])
        while u1 < n and size + per_u[u1] <= BLOCK_TRANSITIONS:
            size += int(per_u[u1])
            u1 += 1
        _fill_block(factored, arrival, row_ptr, term_flat, u0 * rows_per_u, u1 * rows_per_u,
                    next_state, prob, reward)
        u0 = u1

    return TabularMDP(
        n_states=n * n, n_actions=n_act, row_ptr=row_ptr, next_state=next_state, prob=prob,
        reward=reward, terminal=term_flat, initial_state=encode_state(n, start),
        discount=discount, decode=functools.partial(decode_state, n),
        encode=functools.partial(encode_state, n), factored=factored.layout())


def _expand(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each entry ``k`` repeated ``counts[k]`` times: (k, position within its run)."""
    owner = np.repeat(np.arange(counts.size, dtype=np.int64), counts)
    first = np.cumsum(counts) - counts
    return owner, np.arange(owner.size, dtype=np.int64) - first[owner]


def _fill_block(f: VipFactored, arrival: np.ndarray, row_ptr: np.ndarray,
                term_flat: np.ndarray, r0: int, r1: int, next_state: np.ndarray,
                prob: np.ndarray, reward: np.ndarray) -> None:
    """Rows ``r0 .. r1 - 1``: expand rows to pursuer outcomes, then to UGV outcomes."""
    k = f.kernels
    n, n_act = k.n_nodes, k.n_actions
    s, a = np.divmod(np.arange(r0, r1, dtype=np.int64), n_act)  # per row (no division below)
    u, p = np.divmod(s, n)
    term = term_flat[s]
    ugv_row = u * n_act + a
    n_ugv = np.where(term, 1, k.ugv_ptr[ugv_row + 1] - k.ugv_ptr[ugv_row])
    n_pur = np.where(term, 1, k.pur_ptr[p + 1] - k.pur_ptr[p])
    row1, j = _expand(n_pur)                  # one entry per (row, pursuer outcome)
    ip = k.pur_ptr[p[row1]] + j
    del j
    row2, i = _expand(n_ugv[row1])            # one entry per (row, pursuer outcome, UGV outcome)
    rows = row1[row2]
    p2 = k.pur_next[ip][row2]
    pr = k.pur_prob[ip][row2]
    del ip, row1
    iu = k.ugv_ptr[ugv_row[rows]] + i
    del i, row2
    u2 = k.ugv_next[iu]
    pr *= k.ugv_prob[iu]
    del iu
    if f.swap_is_capture:
        swap = (u2 == p[rows]) & (p2 == u[rows])
        p2 = np.where(swap, u2, p2)  # a swap lands on (u', u'): caught
    rew = arrival[u2, p2]
    ns = u2 * n + p2
    t = term[rows]
    ns[t] = s[rows[t]]
    pr[t] = 1.0
    rew[t] = 0.0
    lo, hi = int(row_ptr[r0]), int(row_ptr[r1])
    next_state[lo:hi] = ns
    prob[lo:hi] = pr
    reward[lo:hi] = rew
