"""Small tasks for tests: a chain, a coin, a random tabular MDP and a partially observed
seek task.

Each has a tabular export and steps by the sampling convention (one ``rng.random()`` per
step, inverse CDF over the export's row in stored order), declares its ``outcomes`` and
passes :func:`~famsec_core.testing.check_task`. famsec's own tests use them; a plugin's
tests can too (a solver checked on a task that is not its author's). They are not
registered as plugins: add them to a :class:`~famsec_core.registry.Registry` to look them
up by name.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from ..components import Features, Task
from ..observation_model import SensorObservationModel
from ..params import Param, ParamSpec
from ..tabular import FactoredLayout, TabularMDP

__all__ = ["ChainTask", "CoinTask", "RandomMDPTask", "SeekTask", "random_mdp",
           "tabular_from_rows"]

Row = list[tuple[int, float, float]]


def _index(state: Any) -> int:
    """A toy task's state is its index."""
    return int(state)


def tabular_from_rows(rows: list[Row], terminal: list[bool], discount: float,
                      initial_state: int = 0, initial_distribution: Any = None
                      ) -> TabularMDP:
    """A TabularMDP with integer states from one ``[(next, probability, reward), ...]`` row
    per (state, action), in the order ``state * n_actions + action`` (and optionally a
    distribution of initial states)."""
    n_states = len(terminal)
    flat = [t for row in rows for t in row]
    return TabularMDP(
        n_states=n_states, n_actions=len(rows) // n_states,
        row_ptr=np.cumsum([0] + [len(r) for r in rows]),
        next_state=[t[0] for t in flat], prob=[t[1] for t in flat],
        reward=[t[2] for t in flat], terminal=terminal, initial_state=initial_state,
        discount=discount, decode=int, encode=_index,
        initial_distribution=initial_distribution)


class _TabularTask(Task):
    """A task stepped by its own tabular export (built once, in ``_build``)."""

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._mdp = self._build()

    def _build(self) -> TabularMDP:
        raise NotImplementedError

    @property
    def n_actions(self) -> int:
        return self._mdp.n_actions

    def initial_state(self) -> int:
        return self._mdp.initial_state

    def sample_initial_state(self, rng: np.random.Generator) -> int:
        """The start drawn from the export's initial distribution (one draw, always)."""
        return self._mdp.sample_initial(rng)

    def is_terminal(self, state: Any) -> bool:
        return bool(self._mdp.terminal[state])

    def step(self, state: Any, action: int, rng: np.random.Generator
             ) -> tuple[int, float, bool]:
        nxt, reward = self._mdp.sample(int(state), action, rng)
        return nxt, reward, self.is_terminal(nxt)

    def tabular(self) -> TabularMDP:
        return self._mdp


class ChainTask(_TabularTask):
    """Cells ``0 .. length``: action 1 moves right (failing with probability ``slip``, which
    leaves the walker in place), action 0 moves left (or stays at 0).

    Every move costs ``cost``; the move into the last cell pays ``goal`` instead and ends
    the episode (outcome ``goal``; ``timeout`` at the step limit).
    """

    name = "toy-chain"
    summary = "a chain walk to a goal cell (a toy task for tests)"
    params = ParamSpec((
        Param("length", int, 4, "number of moves from the start to the goal", low=1,
              high=10_000),
        Param("slip", float, 0.3, "probability that a move right fails", low=0.0, high=1.0),
        Param("goal", float, 10.0, "reward of the move into the goal"),
        Param("cost", float, 1.0, "cost of every other move (its reward is -cost)"),
        Param("horizon", int, 30, "episode length limit", low=1, high=100_000),
        Param("discount", float, 0.9, "discount factor", low=0.0, high=1.0, low_open=True,
              high_open=True),
    ))
    outcomes = ("goal", "timeout")

    def _build(self) -> TabularMDP:
        n, slip = self.options["length"], self.options["slip"]
        goal, cost = self.options["goal"], self.options["cost"]
        rows: list[Row] = []
        for s in range(n + 1):
            if s == n:
                rows += [[(s, 1.0, 0.0)], [(s, 1.0, 0.0)]]
                continue
            rows.append([(max(s - 1, 0), 1.0, -cost)])
            rows.append([(s + 1, 1.0 - slip, goal if s + 1 == n else -cost), (s, slip, -cost)])
        return tabular_from_rows(rows, [s == n for s in range(n + 1)], self.discount)

    @property
    def discount(self) -> float:
        return self.options["discount"]

    @property
    def max_steps(self) -> int:
        return self.options["horizon"]

    def features(self) -> Features:
        return Features(("length", "slip"), [self.options["length"], self.options["slip"]])

    def outcome(self, state: Any, steps: int) -> str:
        return "goal" if self.is_terminal(state) else "timeout"


class CoinTask(_TabularTask):
    """One step: action 0 bets ``stake`` on a coin that wins with probability ``p``;
    action 1 keeps out (reward 0). Outcomes ``won``, ``lost``, ``safe``."""

    name = "toy-coin"
    summary = "a one-step gamble (a toy task for tests)"
    params = ParamSpec((
        Param("p", float, 0.5, "win probability", low=0.0, high=1.0),
        Param("stake", float, 10.0, "amount won or lost", low=0.0, high=1e12),
    ))
    outcomes = ("won", "lost", "safe")
    discount = 0.9
    max_steps = 5
    _LABELS: ClassVar[dict[int, str]] = {1: "won", 2: "lost", 3: "safe"}

    def _build(self) -> TabularMDP:
        p, stake = self.options["p"], self.options["stake"]
        rows: list[Row] = [[(1, p, stake), (2, 1.0 - p, -stake)], [(3, 1.0, 0.0)]]
        for s in (1, 2, 3):
            rows += [[(s, 1.0, 0.0)], [(s, 1.0, 0.0)]]
        return tabular_from_rows(rows, [False, True, True, True], self.discount)

    def outcome(self, state: Any, steps: int) -> str:
        return self._LABELS.get(int(state), "timeout")

    def features(self) -> Features:
        return Features(("p", "stake"), [self.options["p"], self.options["stake"]])


def random_mdp(n_states: int, n_actions: int, seed: int, discount: float = 0.95,
               starts: int = 1) -> TabularMDP:
    """A random MDP: the last state (and the one before it, from 4 states) terminal; every
    other row 1 to 4 successors (ascending) with Dirichlet probabilities and normal rewards
    rounded to 3 decimals. Episodes start in state 0 or, with ``starts > 1``, uniformly in
    one of the first ``starts`` non-terminal states."""
    rng = np.random.default_rng(seed)
    terminal = np.zeros(n_states, dtype=bool)
    terminal[n_states - 1] = True
    if n_states > 3:
        terminal[n_states - 2] = True
    rows: list[Row] = []
    for s in range(n_states):
        for _ in range(n_actions):
            if terminal[s]:
                rows.append([(s, 1.0, 0.0)])
                continue
            m = int(rng.integers(1, min(n_states, 4) + 1))
            targets = np.sort(rng.choice(n_states, size=m, replace=False))
            p = rng.dirichlet(np.ones(m))
            r = rng.normal(size=m).round(3)
            rows.append([(int(t), float(q), float(w)) for t, q, w in zip(targets, p, r,
                                                                          strict=True)])
    initial = None
    if starts > 1:
        live = np.flatnonzero(~terminal)[:starts]
        initial = np.zeros(n_states)
        initial[live] = 1.0 / live.size
    return tabular_from_rows(rows, terminal.tolist(), discount, initial_distribution=initial)


class RandomMDPTask(_TabularTask):
    """A random tabular MDP drawn from ``mdp_seed`` (:func:`random_mdp`), starting in state 0
    or, with ``starts > 1``, in one of the first ``starts`` live states at random."""

    name = "toy-random-mdp"
    summary = "a random tabular MDP (a toy task for tests)"
    params = ParamSpec((
        Param("n_states", int, 8, "number of states", low=2, high=100_000),
        Param("actions", int, 3, "number of actions", low=1, high=64),
        Param("mdp_seed", int, 0, "seed the MDP is drawn from", low=0),
        Param("horizon", int, 25, "episode length limit", low=1, high=100_000),
        Param("starts", int, 1, "number of start states (the first live ones, uniformly; "
              "1: state 0)", low=1, high=100_000),
    ))
    discount = 0.95

    def _build(self) -> TabularMDP:
        return random_mdp(self.options["n_states"], self.options["actions"],
                          self.options["mdp_seed"], self.discount, self.options["starts"])

    @property
    def max_steps(self) -> int:
        return self.options["horizon"]


class SeekTask(Task):
    """A partially observed toy: a seeker on cells ``0 .. cells - 1`` of a line looks for
    a target that wanders on the same cells; the seeker sees its own cell, and the target
    only through two binary sensors.

    State ``(i, j)``: the seeker's cell ``i`` (observed) and the target's ``j`` (hidden).
    Action 0 moves the seeker left, 1 right (clipped at the ends); the target then stays
    or moves to either neighbour, each with probability 1/3 (clipped moves stay). Landing
    on the target's cell pays ``find`` and ends the episode (outcome ``found``), every
    other step costs 1. Episodes start with the seeker at 0 and the target uniformly on
    cells ``1 .. cells - 1`` (one world draw). Sensors on cells 1 and ``cells - 1``
    report a detection with probability ``tp`` when the target is on their cell and
    ``fp`` otherwise (:class:`~famsec_core.observation_model.SensorObservationModel`).
    The observation after a step that does not end the episode is ``(i', bits)``, bits
    a tuple of 0/1 per sensor in ascending cell order; the first one is ``(0, None)``.

    The export is factored (seeker controlled, target uncontrolled), its rows stored
    controlled-outer, target-inner, and carries the observation model.
    """

    name = "toy-seek"
    summary = "find a wandering target seen through two sensors (a partially observed toy)"
    params = ParamSpec((
        Param("cells", int, 4, "number of cells of the line", low=3, high=50),
        Param("tp", float, 0.9, "probability that a sensor detects the target on its cell",
              low=0.0, high=1.0),
        Param("fp", float, 0.1, "probability of a detection with the target elsewhere",
              low=0.0, high=1.0),
        Param("find", float, 10.0, "reward of the step onto the target's cell"),
        Param("horizon", int, 20, "episode length limit", low=1, high=10_000),
    ))
    outcomes = ("found", "timeout")
    fully_observed = False
    discount = 0.95

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        n = self.options["cells"]
        self._model = SensorObservationModel(n, (1, n - 1), self.options["tp"],
                                             self.options["fp"])
        self._mdp = self._build()

    def _build(self) -> TabularMDP:
        n, find = self.options["cells"], float(self.options["find"])
        c_ptr, c_next = [0], []
        for i in range(n):
            for a in (0, 1):
                c_next.append(max(i - 1, 0) if a == 0 else min(i + 1, n - 1))
                c_ptr.append(len(c_next))
        u_ptr, u_next, u_prob = [0], [], []
        for j in range(n):
            moves: dict[int, float] = {}
            for k in (j - 1, j, j + 1):
                k = min(max(k, 0), n - 1)
                moves[k] = moves.get(k, 0.0) + 1.0 / 3.0
            for k in sorted(moves):
                u_next.append(k)
                u_prob.append(moves[k])
            u_ptr.append(len(u_next))
        arrival = np.where(np.eye(n, dtype=bool), find, -1.0)
        layout = FactoredLayout(2, c_ptr, c_next, np.ones(len(c_next)), u_ptr, u_next,
                                u_prob, arrival, np.eye(n, dtype=bool))
        rows: list[Row] = []
        for s in range(n * n):
            for a in (0, 1):
                ns, p, r = layout.joint_row(s, a)
                rows.append([(int(x), float(q), float(w))
                             for x, q, w in zip(ns, p, r, strict=True)])
        start = np.zeros(n * n)
        start[1:n] = 1.0 / (n - 1)
        flat = [t for row in rows for t in row]
        return TabularMDP(
            n_states=n * n, n_actions=2, row_ptr=np.cumsum([0] + [len(r) for r in rows]),
            next_state=[t[0] for t in flat], prob=[t[1] for t in flat],
            reward=[t[2] for t in flat], terminal=np.eye(n, dtype=bool).ravel(),
            initial_state=n - 1, discount=self.discount, decode=self._decode,
            encode=self._encode, factored=layout, initial_distribution=start,
            observation_model=self._model)

    def _decode(self, index: int) -> tuple[int, int]:
        i, j = divmod(int(index), self.options["cells"])
        return i, j

    def _encode(self, state: Any) -> int:
        return int(state[0]) * self.options["cells"] + int(state[1])

    n_actions = 2

    @property
    def max_steps(self) -> int:
        return self.options["horizon"]

    def initial_state(self) -> tuple[int, int]:
        return self._decode(self._mdp.initial_state)

    def sample_initial_state(self, rng: np.random.Generator) -> tuple[int, int]:
        return self._decode(self._mdp.sample_initial(rng))

    def is_terminal(self, state: Any) -> bool:
        return bool(state[0] == state[1])

    def step(self, state: Any, action: int, rng: np.random.Generator
             ) -> tuple[tuple[int, int], float, bool]:
        nxt, reward = self._mdp.sample(self._encode(state), action, rng)
        s2 = self._decode(nxt)
        return s2, reward, self.is_terminal(s2)

    def initial_observation(self, state: Any) -> tuple[int, None]:
        return int(state[0]), None

    def observe(self, state: Any, action: int, next_state: Any, rng: np.random.Generator
                ) -> tuple[int, tuple[int, ...]]:
        bits = self._model.sample(int(next_state[1]), rng)
        return int(next_state[0]), tuple(int(b) for b in bits)

    def tabular(self) -> TabularMDP:
        return self._mdp

    def features(self) -> Features:
        return Features(("cells", "tp", "fp"), [self.options["cells"], self.options["tp"],
                                                self.options["fp"]])

    def outcome(self, state: Any, steps: int) -> str:
        return "found" if self.is_terminal(state) else "timeout"
