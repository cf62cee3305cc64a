"""The tabular export of a task: a sparse, array-only MDP for compiled solvers.

Rows are (state, action) pairs, ``row = s * n_actions + a``, stored in CSR form:
transitions of row ``r`` are ``next_state[row_ptr[r]:row_ptr[r + 1]]`` with probabilities
``prob`` and rewards ``reward`` (the reward of that particular transition). Terminal
states absorb: their rows hold a single self-transition with probability 1 and reward 0.

Sampling convention: a transition is drawn with one ``rng.random()`` call and inverse
CDF over the row's transitions in stored order (:func:`sample_row`; compiled loops use its
twin :func:`famsec_core.tabular_numba.sample_transition`). Tasks whose generative ``step``
draws the same way produce the same trajectories from a tabular and a generic solver path.

Initial states: ``initial_distribution`` (optional, one probability per state) is the
distribution episodes start from; without it every episode starts in ``initial_state``.
An episode's start is drawn from its world stream by the same convention, one
``rng.random()`` and inverse CDF over the states of positive probability in ascending
order (:meth:`TabularMDP.sample_initial`); the draw is made for a fixed start too, so
the world's later draws do not move.

A task may attach a :class:`FactoredLayout` to its export (``TabularMDP.factored``): a
declared structure (states as pairs of independently moving parts) that solvers may
exploit; every solver must give the same answers without it.

A partially observed task's export carries what its agent observes: an
``observation_model`` (a :class:`~famsec_core.observation_model.SensorObservationModel`
over the factored layout's uncontrolled part, node indices ``0 .. n_uncontrolled - 1``;
the controlled part is observed exactly) and optionally the agent's prior over states,
``agent_prior`` (None: the agent's prior is the initial distribution, or the fixed
initial state; :meth:`TabularMDP.prior` gives whichever applies).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable
from typing import Any

import attrs
import numpy as np

from .converters import bool_array, float64_array, int64_array
from .errors import EvidenceError
from .observation_model import SensorObservationModel

__all__ = ["TabularMDP", "FactoredLayout", "sample_row", "readonly_array"]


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
class FactoredLayout:
    """An MDP whose states are pairs of parts that move independently, one by the action.

    State ``(i, j)`` has index ``i * n_uncontrolled + j``. The *controlled* part ``i``
    moves under action ``a`` by the kernel ``K_a(i, i')``; the *uncontrolled* part ``j``
    moves by itself by ``M(j, j')``, independently; a transition's reward depends only on
    the state it lands in. For a non-terminal ``(i, j)``::

        P((i', j') | (i, j), a) = K_a(i, i') M(j, j'),   reward = arrival_reward[i', j']

    With ``swap_to_diagonal`` (both parts move on one space, so the two sizes agree), the
    outcome in which the parts swap (``i' = j`` and ``j' = i``) lands on ``(i', i')``
    instead (the VIP escort: meeting the pursuer on an edge is a capture). Terminal
    states (``terminal[i, j]``) absorb with reward 0.

    Kernels are CSR arrays: row ``i * n_actions + a`` of ``controlled_*`` lists ``K_a(i, .)``
    and row ``j`` of ``uncontrolled_*`` lists ``M(j, .)``. :meth:`joint_row` enumerates a
    row's outcomes controlled-outer, uncontrolled-inner. A solver can back up values in
    ``O(n^2 d)`` per sweep instead of over every joint transition.
    """

    n_actions: int
    controlled_ptr: np.ndarray = attrs.field(converter=int64_array)
    controlled_next: np.ndarray = attrs.field(converter=int64_array)
    controlled_prob: np.ndarray = attrs.field(converter=float64_array)
    uncontrolled_ptr: np.ndarray = attrs.field(converter=int64_array)
    uncontrolled_next: np.ndarray = attrs.field(converter=int64_array)
    uncontrolled_prob: np.ndarray = attrs.field(converter=float64_array)
    arrival_reward: np.ndarray = attrs.field(converter=float64_array)
    terminal: np.ndarray = attrs.field(converter=bool_array)
    swap_to_diagonal: bool = False

    def __attrs_post_init__(self) -> None:
        if self.arrival_reward.ndim != 2 or self.terminal.shape != self.arrival_reward.shape:
            raise EvidenceError(f"factored layout: arrival_reward {self.arrival_reward.shape} "
                                f"and terminal {self.terminal.shape} must be one 2-d shape")
        n_c, n_u = self.arrival_reward.shape
        for name, rows, n_next in (("controlled", n_c * self.n_actions, n_c),
                                   ("uncontrolled", n_u, n_u)):
            ptr = getattr(self, f"{name}_ptr")
            nxt, prob = getattr(self, f"{name}_next"), getattr(self, f"{name}_prob")
            if ptr.shape != (rows + 1,) or nxt.shape != (int(ptr[-1]),) or \
                    prob.shape != nxt.shape:
                raise EvidenceError(f"factored layout: the {name} kernel needs {rows + 1} row "
                                    f"pointers and one probability per next index")
            if nxt.size and (nxt.min() < 0 or nxt.max() >= n_next):
                raise EvidenceError(f"factored layout: a {name} next index is outside "
                                    f"[0, {n_next})")
        if self.swap_to_diagonal and n_c != n_u:
            raise EvidenceError(f"factored layout: swap_to_diagonal needs both parts on one "
                                f"space; they have {n_c} and {n_u} states")

    @property
    def n_controlled(self) -> int:
        return int(self.arrival_reward.shape[0])

    @property
    def n_uncontrolled(self) -> int:
        return int(self.arrival_reward.shape[1])

    def joint_row(self, state: int, action: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(next states, probabilities, rewards) of one state-action pair, controlled
        outcome outer, uncontrolled inner (a terminal state: its self-loop)."""
        n_u = self.n_uncontrolled
        i, j = divmod(int(state), n_u)
        if self.terminal[i, j]:
            return (np.array([state], dtype=np.int64), np.ones(1), np.zeros(1))
        r = i * self.n_actions + action
        lo, hi = self.controlled_ptr[r], self.controlled_ptr[r + 1]
        ci, cp = self.controlled_next[lo:hi], self.controlled_prob[lo:hi]
        lo, hi = self.uncontrolled_ptr[j], self.uncontrolled_ptr[j + 1]
        uj, up = self.uncontrolled_next[lo:hi], self.uncontrolled_prob[lo:hi]
        i2, j2 = np.repeat(ci, uj.size), np.tile(uj, ci.size)
        prob = np.repeat(cp, up.size) * np.tile(up, cp.size)
        if self.swap_to_diagonal:
            j2 = np.where((i2 == j) & (j2 == i), i2, j2)
        return i2 * n_u + j2, prob, self.arrival_reward[i2, j2]


@attrs.frozen(eq=False)
class TabularMDP:
    """A finite MDP in sparse CSR form (see the module docstring for the layout).

    ``decode(i)`` gives the task's state for index ``i`` and ``encode(state)`` the index.
    ``factored`` is an optional :class:`FactoredLayout` of the same MDP, for solvers that
    exploit it (value iteration's factored backup); a solver recognises it by type and
    ignores it otherwise. Construction checks that its sizes and terminal mask agree
    with the export; :meth:`check` also compares its rows with the CSR rows.
    ``observation_model`` and ``agent_prior`` describe a partially observed task (module
    docstring); the model needs ``factored`` and one node per uncontrolled index.
    """

    n_states: int
    n_actions: int
    row_ptr: np.ndarray = attrs.field(converter=int64_array)
    next_state: np.ndarray = attrs.field(converter=int64_array)
    prob: np.ndarray = attrs.field(converter=float64_array)
    reward: np.ndarray = attrs.field(converter=float64_array)
    terminal: np.ndarray = attrs.field(converter=bool_array)
    initial_state: int
    discount: float
    decode: Callable[[int], Hashable] = attrs.field(repr=False)
    encode: Callable[[Hashable], int] = attrs.field(repr=False)
    factored: FactoredLayout | None = attrs.field(
        default=None, repr=False,
        validator=attrs.validators.optional(attrs.validators.instance_of(FactoredLayout)))
    initial_distribution: np.ndarray | None = attrs.field(
        default=None, repr=False,
        converter=attrs.converters.optional(float64_array))
    observation_model: SensorObservationModel | None = attrs.field(
        default=None, repr=False,
        validator=attrs.validators.optional(
            attrs.validators.instance_of(SensorObservationModel)))
    agent_prior: np.ndarray | None = attrs.field(
        default=None, repr=False,
        converter=attrs.converters.optional(float64_array))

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
        if self.factored is not None:
            self._check_layout_shape(self.factored)
        d = self.initial_distribution
        if d is not None:
            self._check_distribution("initial distribution", d)
            if not d[self.initial_state] > 0:
                raise EvidenceError(f"initial state {self.initial_state} has probability 0 "
                                    "in the initial distribution")

        if self.agent_prior is not None:
            self._check_distribution("agent prior", self.agent_prior)
        model = self.observation_model
        if model is not None:
            if self.factored is None:
                raise EvidenceError("an observation model needs a factored layout (it "
                                    "senses the layout's uncontrolled part); the export "
                                    "has none")
            if model.n_nodes != self.factored.n_uncontrolled:
                raise EvidenceError(f"observation model covers {model.n_nodes} nodes; the "
                                    f"factored layout's uncontrolled part has "
                                    f"{self.factored.n_uncontrolled}")

    def _check_distribution(self, what: str, d: np.ndarray) -> None:
        if d.shape != (self.n_states,):
            raise EvidenceError(f"{what} has shape {d.shape}; expected ({self.n_states},)")
        if not np.all(np.isfinite(d)) or np.any(d < 0) or abs(float(d.sum()) - 1) > 1e-9:
            raise EvidenceError(f"{what} must hold finite probabilities >= 0 that sum to "
                                f"1; they sum to {float(d.sum())!r}")

    def _check_layout_shape(self, f: FactoredLayout) -> None:
        if (f.n_controlled * f.n_uncontrolled, f.n_actions) != (self.n_states, self.n_actions):
            raise EvidenceError(f"factored layout has {f.n_controlled} x {f.n_uncontrolled} "
                                f"states and {f.n_actions} actions; the export has "
                                f"{self.n_states} states and {self.n_actions} actions")
        if not np.array_equal(f.terminal.ravel(), self.terminal):
            raise EvidenceError("factored layout's terminal mask differs from the export's")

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
        if self.factored is not None:
            self._check_layout_rows(self.factored, atol)

    def _check_layout_rows(self, f: FactoredLayout, atol: float) -> None:
        """The layout's rows give the CSR rows' distributions and rewards (first 1,000
        non-terminal states, every action)."""
        for s in np.flatnonzero(~self.terminal)[:1000]:
            for a in range(self.n_actions):
                ns, p, r = self.row(int(s), a)
                f_ns, f_p, _f_r = f.joint_row(int(s), a)
                want = np.bincount(ns, weights=p, minlength=self.n_states)
                got = np.bincount(f_ns, weights=f_p, minlength=self.n_states)
                arrival = f.arrival_reward.ravel()[ns]
                if np.any(np.abs(want - got) > atol) or not np.array_equal(r, arrival):
                    raise EvidenceError(f"factored layout disagrees with the transition row "
                                        f"(state {int(s)}, action {a})")

    def sample(self, state: int, action: int, rng: np.random.Generator) -> tuple[int, float]:
        """Draw ``(next state index, reward)`` by the sampling convention: one
        ``rng.random()`` and inverse CDF over the row in stored order (:func:`sample_row`).
        """
        ns, p, r = self.row(state, action)
        i = sample_row(p, rng.random())
        return int(ns[i]), float(r[i])

    def initial_support(self) -> tuple[np.ndarray, np.ndarray]:
        """(states, probabilities) episodes start from: the states of positive initial
        probability in ascending order (``initial_state`` alone, probability 1, without
        an ``initial_distribution``)."""
        d = self.initial_distribution
        if d is None:
            return np.array([self.initial_state], dtype=np.int64), np.ones(1)
        states = np.flatnonzero(d > 0).astype(np.int64)
        return states, d[states]

    def initial_cdf(self) -> tuple[np.ndarray, np.ndarray]:
        """(states, running sums of their probabilities from 0.0) of
        :meth:`initial_support`, for compiled samplers
        (:func:`famsec_core.tabular_numba.sample_index`)."""
        states, p = self.initial_support()
        cdf = np.empty(p.size)
        acc = 0.0
        for i, q in enumerate(p.tolist()):
            acc += q
            cdf[i] = acc
        return states, cdf

    def prior(self) -> np.ndarray:
        """The agent's prior over states (read-only, one probability per state):
        ``agent_prior`` when set, else the initial distribution, else probability 1 on
        ``initial_state``."""
        if self.agent_prior is not None:
            return self.agent_prior
        if self.initial_distribution is not None:
            return self.initial_distribution
        out = np.zeros(self.n_states)
        out[self.initial_state] = 1.0
        out.setflags(write=False)
        return out

    def sample_initial(self, rng: np.random.Generator) -> int:
        """An episode's initial state index, drawn from its world stream: one
        ``rng.random()`` and inverse CDF over :meth:`initial_support` (:func:`sample_row`);
        the draw is made for a fixed start too."""
        states, p = self.initial_support()
        return int(states[sample_row(p.tolist(), rng.random())])

    def to_scipy(self) -> list[Any]:
        """One ``scipy.sparse.csr_matrix`` (n_states x n_states) per action."""
        from scipy import sparse

        rows = np.repeat(np.arange(self.n_states * self.n_actions), np.diff(self.row_ptr))
        s, a = np.divmod(rows, self.n_actions)
        return [sparse.csr_matrix((self.prob[a == k], (s[a == k], self.next_state[a == k])),
                                  shape=(self.n_states, self.n_states))
                for k in range(self.n_actions)]


def sample_row(probs: Iterable[float], u: float) -> int:
    """Inverse-CDF pick of a position in a row, given one uniform draw ``u`` in [0, 1).

    The reference of the sampling convention: the first position whose cumulative
    probability (summed left to right from 0.0) exceeds ``u``; rounding slack falls on the
    last position. ``probs`` may be any iterable of floats (it is read only up to the
    pick). Compiled loops use the twin :func:`famsec_core.tabular_numba.sample_transition`,
    which picks the same position.
    """
    acc = 0.0
    i = -1
    for i, p in enumerate(probs):
        acc += p
        if u < acc:
            return i
    if i < 0:
        raise EvidenceError("cannot sample from an empty row")
    return i
