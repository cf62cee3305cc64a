"""The tabular export of a task: a sparse, array-only MDP for compiled solvers.

Rows are (state, action) pairs, ``row = s * n_actions + a``, stored in CSR form:
transitions of row ``r`` are ``next_state[row_ptr[r]:row_ptr[r + 1]]`` with probabilities
``prob`` and rewards ``reward`` (the reward of that particular transition). Terminal
states absorb: their rows hold a single self-transition with probability 1 and reward 0.

Sampling convention: a transition is drawn with one ``rng.random()`` call and inverse
CDF over the row's transitions in stored order. Tasks whose generative ``step`` draws the
same way produce the same trajectories from a tabular and a generic solver path.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any

import attrs
import numpy as np

from .errors import EvidenceError

__all__ = ["TabularMDP", "sample_row", "readonly_array"]


def readonly_array(dtype: Any) -> Callable[[Any], np.ndarray]:
    """An attrs converter to a C-contiguous, read-only array of ``dtype``.

    Unlike :func:`famsec_core.values.frozen_array` it does not copy an array that is
    already contiguous and of ``dtype`` (large transition tables stay single): that
    array itself is made read-only. Compiled kernels rely on the contiguity.
    """
    def convert(values: Any) -> np.ndarray:
        arr = np.ascontiguousarray(values, dtype=dtype)
        arr.setflags(write=False)
        return arr
    return convert


@attrs.frozen(eq=False)
class TabularMDP:
    """A finite MDP in sparse CSR form (see the module docstring for the layout).

    ``decode(i)`` gives the task's state for index ``i`` and ``encode(state)`` the index.
    ``factored`` optionally carries task-specific structure (e.g. the VIP escort's UGV
    and pursuer kernels) for solvers that exploit it; generic solvers ignore it.
    Convention: a ``factored`` object has a string attribute ``kind`` naming its layout
    (``"<task>/<structure>"``, e.g. ``"vip-escort/ugv-pursuer"``). A solver recognises a
    structure by comparing ``getattr(mdp.factored, "kind", None)`` with the string it
    implements, never by importing the task's plugin; the string is the shared contract
    and changes when the layout does.
    """

    n_states: int
    n_actions: int
    row_ptr: np.ndarray = attrs.field(converter=readonly_array(np.int64))
    next_state: np.ndarray = attrs.field(converter=readonly_array(np.int64))
    prob: np.ndarray = attrs.field(converter=readonly_array(np.float64))
    reward: np.ndarray = attrs.field(converter=readonly_array(np.float64))
    terminal: np.ndarray = attrs.field(converter=readonly_array(np.bool_))
    initial_state: int
    discount: float
    decode: Callable[[int], Hashable] = attrs.field(repr=False)
    encode: Callable[[Hashable], int] = attrs.field(repr=False)
    factored: Any = attrs.field(default=None, repr=False)

    def __attrs_post_init__(self) -> None:
        rows = self.n_states * self.n_actions
        if self.row_ptr.shape != (rows + 1,):
            raise EvidenceError(f"row_ptr has shape {self.row_ptr.shape}; expected ({rows + 1},)")
        nnz = int(self.row_ptr[-1])
        for name in ("next_state", "prob", "reward"):
            if getattr(self, name).shape != (nnz,):
                raise EvidenceError(f"{name} has {getattr(self, name).size} entries; "
                                    f"row_ptr says {nnz}")
        if self.terminal.shape != (self.n_states,):
            raise EvidenceError(f"terminal mask has shape {self.terminal.shape}; "
                                f"expected ({self.n_states},)")
        if not 0 <= self.initial_state < self.n_states:
            raise EvidenceError(f"initial state index {self.initial_state} is not in "
                                f"[0, {self.n_states})")

    @property
    def nnz(self) -> int:
        return int(self.row_ptr[-1])

    def row(self, state: int, action: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(next states, probabilities, rewards) of one state-action pair."""
        r = state * self.n_actions + action
        lo, hi = self.row_ptr[r], self.row_ptr[r + 1]
        return self.next_state[lo:hi], self.prob[lo:hi], self.reward[lo:hi]

    def expected_reward(self) -> np.ndarray:
        """R(s, a) = sum over s' of P(s' | s, a) r(s, a, s'), shape (n_states, n_actions)."""
        rows = np.repeat(np.arange(self.n_states * self.n_actions), np.diff(self.row_ptr))
        out = np.bincount(rows, weights=self.prob * self.reward,
                          minlength=self.n_states * self.n_actions)
        return out.reshape(self.n_states, self.n_actions)

    def row_sums(self) -> np.ndarray:
        """Total probability of each row (all ones for a valid MDP)."""
        rows = np.repeat(np.arange(self.n_states * self.n_actions), np.diff(self.row_ptr))
        return np.bincount(rows, weights=self.prob, minlength=self.n_states * self.n_actions)

    def check(self, atol: float = 1e-9) -> None:
        """Raise EvidenceError unless the MDP is well formed.

        Checks: discount in (0, 1); finite probabilities and rewards; probabilities >= 0;
        every row sums to 1 within ``atol``; next states in range; terminal states absorb
        (a self loop with reward 0 under every action; the first 1,000 are checked).
        """
        if not 0.0 < self.discount < 1.0:
            raise EvidenceError(f"discount {self.discount!r} must be in (0, 1)")
        for name in ("prob", "reward"):
            values = getattr(self, name)
            nonfinite = np.flatnonzero(~np.isfinite(values))
            if nonfinite.size:
                raise EvidenceError(f"{name}[{int(nonfinite[0])}] is "
                                    f"{float(values[nonfinite[0]])!r}; expected a finite number")
        sums = self.row_sums()
        bad = np.flatnonzero(np.abs(sums - 1.0) > atol)
        if bad.size:
            s, a = divmod(int(bad[0]), self.n_actions)
            raise EvidenceError(f"transition row (state {s}, action {a}) sums to "
                                f"{sums[bad[0]]:.12g}; every row must sum to 1 (within {atol:g})")
        if np.any(self.prob < 0):
            raise EvidenceError("transition probabilities must be >= 0")
        if np.any((self.next_state < 0) | (self.next_state >= self.n_states)):
            raise EvidenceError("a next-state index is outside [0, n_states)")
        for s in np.flatnonzero(self.terminal)[:1000]:
            for a in range(self.n_actions):
                ns, _p, r = self.row(int(s), a)
                if not (np.all(ns == s) and np.all(r == 0)):
                    raise EvidenceError(f"terminal state {int(s)} does not absorb under action {a}")

    def sample(self, state: int, action: int, rng: np.random.Generator) -> tuple[int, float]:
        """Draw ``(next state index, reward)`` by the sampling convention: one
        ``rng.random()`` and inverse CDF over the row in stored order (:func:`sample_row`).
        """
        ns, p, r = self.row(state, action)
        i = sample_row(ns, p, rng.random())
        return int(ns[i]), float(r[i])

    def to_scipy(self) -> list[Any]:
        """One ``scipy.sparse.csr_matrix`` (n_states x n_states) per action."""
        from scipy import sparse

        rows = np.repeat(np.arange(self.n_states * self.n_actions), np.diff(self.row_ptr))
        s, a = np.divmod(rows, self.n_actions)
        return [sparse.csr_matrix((self.prob[a == k], (s[a == k], self.next_state[a == k])),
                                  shape=(self.n_states, self.n_states))
                for k in range(self.n_actions)]


def sample_row(next_states: np.ndarray, probs: np.ndarray, u: float) -> int:
    """Inverse-CDF pick of a position in a row, given one uniform draw ``u`` in [0, 1).

    The reference for the sampling convention: the first position whose cumulative
    probability exceeds ``u``; rounding slack falls on the last position.
    """
    acc = 0.0
    for i in range(len(probs)):
        acc += probs[i]
        if u < acc:
            return i
    return len(probs) - 1
