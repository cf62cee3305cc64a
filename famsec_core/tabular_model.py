"""The agent's model from a task's tabular export, as a ``TransitionModel`` for x_M.

:class:`TabularTransitionModel` wraps the :class:`~famsec_core.TabularMDP` of any task
with a tabular export. It checks that states and actions belong to the task (a clear
:class:`~famsec_core.EvidenceError` otherwise), merges repeated next states of a row and
caches, per (state, action) row, what the surprise index needs, so scoring a long window
costs a dictionary lookup per observation. Whoever builds x_M evidence (a mission
assessment, a benchmark) and the x_M factors that score it share it through the core.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import Any

import numpy as np

from .components import Task
from .errors import EvidenceError
from .integers import check_integer
from .surprise import TIE_RTOL, SurpriseParts, tie_structure
from .tabular import TabularMDP

__all__ = ["TabularTransitionModel"]


class _Row:
    """One (state, action) row: unique next-state indices (sorted) and their masses."""

    __slots__ = ("_parts", "_zero", "less", "next_index", "prob", "structure", "tie")

    def __init__(self, next_index: np.ndarray, prob: np.ndarray) -> None:
        uniq, inverse = np.unique(next_index, return_inverse=True)
        p = np.bincount(inverse, weights=prob, minlength=uniq.size)
        tied = np.abs(p[:, None] - p[None, :]) <= TIE_RTOL * np.maximum(p[:, None], p[None, :])
        lower = (p[None, :] < p[:, None]) & ~tied
        self.next_index = uniq
        self.prob = p
        self.less = lower @ p
        self.tie = tied @ p
        self.structure = tie_structure(p)
        self._parts = {int(j): SurpriseParts(float(q), float(lo), float(t), self.structure)
                       for j, q, lo, t in zip(uniq.tolist(), p.tolist(), self.less.tolist(),
                                              self.tie.tolist()) if q > 0.0}
        self._zero = SurpriseParts(0.0, 0.0, 0.0, self.structure)

    def parts(self, j: int) -> SurpriseParts:
        return self._parts.get(j, self._zero)


class TabularTransitionModel:
    """A :class:`~famsec_core.TransitionModel` over a :class:`~famsec_core.TabularMDP`.

    It is also a :class:`~famsec_core.surprise.SurpriseModel`: :meth:`surprise_parts`
    gives the surprise ingredients of an observation from a per-row cache.

    ``label`` names the task in error messages. Build it from a task with
    :meth:`from_task`.
    """

    def __init__(self, mdp: TabularMDP, *, label: str = "the task") -> None:
        self.mdp = mdp
        self.label = label
        self._rows: dict[int, _Row] = {}
        self._indices: dict[Hashable, int] = {}

    @classmethod
    def from_task(cls, task: Task) -> TabularTransitionModel:
        """The model of ``task``'s tabular export (EvidenceError if it has none)."""
        mdp = task.tabular()
        if mdp is None:
            raise EvidenceError(f"{task.label()} has no tabular export, so it gives no "
                                "transition model; pass a TransitionModel instead")
        return cls(mdp, label=task.label())

    # -- states and actions -----------------------------------------------------------
    def index(self, state: Hashable) -> int:
        """The state's index; EvidenceError if ``state`` is not a state of the task."""
        try:
            return self._indices[state]
        except (KeyError, TypeError):
            pass
        try:
            i = self.mdp.encode(state)
            ok = isinstance(i, (int, np.integer)) and 0 <= int(i) < self.mdp.n_states \
                and self.mdp.decode(int(i)) == _plain(state)
        except (TypeError, ValueError, KeyError, IndexError, AttributeError):
            ok = False
        if not ok:
            raise EvidenceError(f"state {state!r} is not a state of {self.label}")
        try:
            self._indices[state] = int(i)
        except TypeError:  # an unhashable state is checked every time
            pass
        return int(i)

    def contains(self, state: Hashable) -> bool:
        """Whether ``state`` is a state of the task."""
        try:
            self.index(state)
        except EvidenceError:
            return False
        return True

    def check_action(self, action: Any) -> int:
        """``action`` as an int; EvidenceError unless it is in ``0 .. n_actions - 1``."""
        return check_integer(action, "action", 0, self.mdp.n_actions - 1,
                             reason=f"the actions of {self.label}", error=EvidenceError)

    # -- the TransitionModel protocol ---------------------------------------------------
    def next_state_distribution(self, state: Hashable, action: int
                                ) -> tuple[Sequence[Hashable], np.ndarray]:
        """(next states, probabilities) of ``action`` in ``state``, repeats merged."""
        row = self._row(self.index(state), self.check_action(action))
        return [self.mdp.decode(int(j)) for j in row.next_index], row.prob.copy()

    def surprise_parts(self, state: Hashable, action: int, next_state: Hashable
                       ) -> SurpriseParts:
        """Surprise ingredients of one observed transition (cached per row)."""
        row = self._row(self.index(state), self.check_action(action))
        return row.parts(self.index(next_state))

    def surprise_parts_indices(self, states: np.ndarray, actions: np.ndarray,
                               next_states: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                 np.ndarray]:
        """Vectorised ``(probability, less, tie)`` for transitions given as state indices.

        For bulk scoring (benchmarks); indices are not validated beyond their range.
        """
        s = np.asarray(states, dtype=np.int64)
        a = np.asarray(actions, dtype=np.int64)
        ns = np.asarray(next_states, dtype=np.int64)
        n, m = self.mdp.n_states, self.mdp.n_actions
        if s.size and (s.min() < 0 or s.max() >= n or ns.min() < 0 or ns.max() >= n
                       or a.min() < 0 or a.max() >= m):
            raise EvidenceError(f"a state or action index is outside {self.label}")
        out = np.zeros((3, s.size))
        rows = s * m + a
        for r in np.unique(rows).tolist():
            sel = np.flatnonzero(rows == r)
            row = self._row(*divmod(r, m))
            k = np.minimum(np.searchsorted(row.next_index, ns[sel]), row.next_index.size - 1)
            hit = row.next_index[k] == ns[sel]
            out[0, sel] = np.where(hit, row.prob[k], 0.0)
            out[1, sel] = np.where(hit, row.less[k], 0.0)
            out[2, sel] = np.where(hit, row.tie[k], 0.0)
        zero = out[0] <= 0.0
        out[1:, zero] = 0.0
        return out[0], out[1], out[2]

    def structure_indices(self, states: np.ndarray, actions: np.ndarray
                          ) -> tuple[np.ndarray, list[tuple[float, ...]]]:
        """Tie structure of each (state index, action) row, in bulk (benchmarks).

        Returns an id per transition and the list of distinct structures the ids index.
        """
        s = np.asarray(states, dtype=np.int64)
        a = np.asarray(actions, dtype=np.int64)
        m = self.mdp.n_actions
        if s.size and (s.min() < 0 or s.max() >= self.mdp.n_states or a.min() < 0
                       or a.max() >= m):
            raise EvidenceError(f"a state or action index is outside {self.label}")
        rows, inverse = np.unique(s * m + a, return_inverse=True)
        known: dict[tuple[float, ...], int] = {}
        ids = np.array([known.setdefault(self._row(*divmod(r, m)).structure, len(known))
                        for r in rows.tolist()], dtype=np.int64)
        return ids[inverse.reshape(s.shape)], list(known)

    def _row(self, s: int, a: int) -> _Row:
        r = s * self.mdp.n_actions + a
        row = self._rows.get(r)
        if row is None:
            ns, p, _ = self.mdp.row(s, a)
            row = self._rows[r] = _Row(np.asarray(ns), np.asarray(p))
        return row


def _plain(state: Hashable) -> Hashable:
    """Tuples of numpy integers compare equal to tuples of ints; normalise anyway."""
    if isinstance(state, tuple):
        return tuple(int(x) if isinstance(x, np.integer) else x for x in state)
    return state
