"""The compiled path: a tabular task's arrays, preallocated tree buffers, and the policy
and episode batch that drive :mod:`famsec_mcts.kernels`."""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from famsec_core import Policy, TabularMDP, Task
from famsec_core.pcg64_state import pcg64_words, store_pcg64_words
from famsec_core.seeding import stream_states
from famsec_core.tabular_numba import cumulative_rows
from famsec_core.values import EpisodeTable, as_column

from . import kernels
from .config import Leaf, SearchConfig, decision_stats
from .generic import GenericPolicy

__all__ = ["CompiledModel", "TreeBuffers", "CompiledPolicy", "run_compiled_episodes"]

_NO_VALUES = np.zeros(0)


@attrs.frozen(eq=False)
class CompiledModel:
    """A tabular MDP as the kernels read it: CSR rows with cumulative probabilities."""

    mdp: TabularMDP
    row_ptr: np.ndarray
    next_state: np.ndarray
    cdf: np.ndarray
    reward: np.ndarray
    terminal: np.ndarray
    leaf: Leaf
    leaf_values: np.ndarray

    @classmethod
    def build(cls, mdp: TabularMDP, leaf: Leaf) -> CompiledModel:
        values = _NO_VALUES
        if leaf.mode == "values":
            values = np.ascontiguousarray(leaf.values, dtype=np.float64)
        return cls(mdp=mdp, row_ptr=mdp.row_ptr, next_state=mdp.next_state,
                   cdf=cumulative_rows(mdp.row_ptr, mdp.prob), reward=mdp.reward,
                   terminal=mdp.terminal, leaf=leaf, leaf_values=values)

    @property
    def n_actions(self) -> int:
        return self.mdp.n_actions

    @property
    def discount(self) -> float:
        return float(self.mdp.discount)

    def args(self) -> tuple[Any, ...]:
        """The leading model arguments of :func:`kernels.search` after ``rng``."""
        return (self.row_ptr, self.next_state, self.cdf, self.reward, self.terminal,
                self.n_actions, self.discount)


class TreeBuffers:
    """Preallocated tree storage for one search tree (see :mod:`famsec_mcts.kernels`).

    ``capacity`` nodes: at most one node per state, and without tree reuse at most
    ``iterations + 1`` per decision (each simulation adds at most one node). ``logs`` is
    the table of log N(s) the UCB score reads.
    """

    def __init__(self, n_states: int, n_actions: int, config: SearchConfig) -> None:
        capacity = n_states if config.reuse_tree else min(n_states, config.iterations + 1)
        self.capacity = capacity
        self.node_of = np.zeros(n_states, dtype=np.int64)
        self.node_state = np.full(capacity, -1, dtype=np.int64)
        self.total = np.zeros(capacity, dtype=np.int64)
        self.visits = np.zeros(capacity * n_actions, dtype=np.float64)
        self.q = np.zeros(capacity * n_actions, dtype=np.float64)
        self.meta = np.zeros(2, dtype=np.int64)
        n_logs = 1 << 17 if config.reuse_tree else min(config.iterations + 1, 1 << 17)
        self.logs = kernels.log_table(n_logs)
        self.path_node = np.zeros(config.depth, dtype=np.int64)
        self.path_act = np.zeros(config.depth, dtype=np.int64)
        self.path_rew = np.zeros(config.depth, dtype=np.float64)
        self.score = np.zeros(n_actions, dtype=np.float64)

    def clear(self) -> None:
        self.meta[0] = 0

    @property
    def size(self) -> int:
        return int(self.meta[0])

    def args(self) -> tuple[Any, ...]:
        return (self.logs, self.node_of, self.node_state, self.total, self.visits, self.q,
                self.meta, self.path_node, self.path_act, self.path_rew, self.score)


class CompiledPolicy(Policy):
    """MCTS on a tabular task, one compiled search per :meth:`act`.

    ``act`` needs a PCG64 generator (numpy's default) to run compiled; with another bit
    generator it runs the same search in Python (:class:`GenericPolicy`), same results.
    """

    def __init__(self, task: Task, model: CompiledModel, config: SearchConfig) -> None:
        self.task = task
        self.model = model
        self.config = config
        self.tree = TreeBuffers(model.mdp.n_states, model.n_actions, config)
        self._fallback: GenericPolicy | None = None
        self._last: Mapping[str, Any] | None = None

    def act(self, state: Hashable, rng: np.random.Generator) -> int:
        words = pcg64_words(rng)
        if words is None:
            if self._fallback is None:
                self._fallback = GenericPolicy(self.task, self.config, self.model.leaf)
            a = self._fallback.act(state, rng)
            self._last = self._fallback.last_decision()
            return a
        s = int(self.model.mdp.encode(state))
        if not self.config.reuse_tree:
            self.tree.clear()
        cfg = self.config
        root = kernels.search(words, *self.model.args(), s, cfg.depth, cfg.iterations,
                              cfg.exploration, self.model.leaf.code, self.model.leaf_values,
                              *self.tree.args())
        store_pcg64_words(rng, words)
        a = int(kernels.best_q_action(self.tree.q, root, self.model.n_actions))
        base = int(root) * self.model.n_actions
        end = base + self.model.n_actions
        self._last = decision_stats(a, self.tree.q[base:end], self.tree.visits[base:end],
                                    self.tree.size, int(self.tree.meta[1]))
        return a

    def reset(self) -> None:
        self.tree.clear()
        if self._fallback is not None:
            self._fallback.reset()
        self._last = None

    def last_decision(self) -> Mapping[str, Any] | None:
        return self._last

    def info(self) -> Mapping[str, Any]:
        return {"backend": "compiled", "leaf": self.model.leaf.mode,
                "tree_capacity": self.tree.capacity}


def run_compiled_episodes(task: Task, model: CompiledModel, config: SearchConfig,
                          seeds: Sequence[np.random.SeedSequence], max_steps: int,
                          record: bool) -> EpisodeTable:
    """Whole episodes in compiled code; episode ``i`` draws from the three streams of
    ``seeds[i]`` (:func:`famsec_core.seeding.episode_streams`): its start from the world
    stream, its transitions from the environment stream, every search from the policy
    stream.

    The draws come from the streams' PCG64 states (:func:`famsec_core.seeding.stream_states`),
    the same as ``Generator.random()`` on each stream.
    """
    mdp = model.mdp
    n_actions = model.n_actions
    tree = TreeBuffers(mdp.n_states, n_actions, config)
    n_rec = max_steps if record else 0
    rec_state = np.zeros(n_rec, dtype=np.int64)
    rec_action = np.zeros(n_rec, dtype=np.int64)
    rec_reward = np.zeros(n_rec, dtype=np.float64)
    rec_q = np.zeros((n_rec, n_actions), dtype=np.float64)
    rec_visits = np.zeros((n_rec, n_actions), dtype=np.float64)
    rec_nodes = np.zeros(n_rec, dtype=np.int64)
    rec_steps = np.zeros(n_rec, dtype=np.int64)
    starts, start_cdf = mdp.initial_cdf()
    n = len(seeds)
    total = np.zeros(n)
    discounted = np.zeros(n)
    steps = np.zeros(n, dtype=np.int64)
    outcomes: list[str] = []
    trace: dict[str, list[np.ndarray]] = {k: [] for k in _TRACE}
    streams = stream_states(seeds)
    for i in range(n):
        final, t, total[i], discounted[i] = kernels.run_episode(
            streams[i], *model.args(), starts, start_cdf, max_steps, config.depth,
            config.iterations, config.exploration, model.leaf.code, model.leaf_values,
            config.reuse_tree, *tree.args(), record, rec_state, rec_action, rec_reward,
            rec_q, rec_visits, rec_nodes, rec_steps)
        t = steps[i] = int(t)
        outcomes.append(task.outcome(mdp.decode(int(final)), t))
        if record:
            for key, arr in zip(_TRACE[:-1], (rec_state, rec_action, rec_reward, rec_q,
                                         rec_visits, rec_nodes, rec_steps), strict=True):
                trace[key].append(arr[:t].copy())
            trace["visited"].append(np.array([final], dtype=np.int64))
    if not record or n == 0:
        return EpisodeTable(np.arange(n), total, discounted, steps, np.arange(n), outcomes)
    return EpisodeTable(np.arange(n), total, discounted, steps, np.arange(n), outcomes,
                        per_step=_decision_columns(trace), per_state=_states(mdp, trace, n))


#: The kernel's per-step record buffers, in its argument order, then the final states.
_TRACE = ("state", "action", "reward", "q", "visits", "nodes", "steps", "visited")


def _decision_columns(trace: dict[str, list[np.ndarray]]) -> dict[str, np.ndarray]:
    """Per-step columns: actions, rewards and the per-decision statistics of
    :func:`decision_stats` as flat arrays (``decision.q`` and ``decision.visits`` one row
    per step)."""
    def cat(key: str, dtype: Any) -> np.ndarray:
        return np.concatenate(trace[key]).astype(dtype)

    actions = cat("action", np.int64)
    return {"actions": actions, "rewards": cat("reward", np.float64),
            "decision.action": actions, "decision.q": cat("q", np.float64),
            "decision.visits": cat("visits", np.int64),
            "decision.tree_size": cat("nodes", np.int64),
            "decision.steps": cat("steps", np.int64)}


def _states(mdp: TabularMDP, trace: dict[str, list[np.ndarray]], n: int
            ) -> dict[str, np.ndarray]:
    """The per-state column ``states``: each episode's visited states, then its final one,
    decoded (once per distinct state)."""
    visited = np.concatenate([part for i in range(n) for part in
                              (trace["state"][i], trace["visited"][i])])
    uniq, inverse = np.unique(visited, return_inverse=True)
    return {"states": as_column([mdp.decode(int(x)) for x in uniq])[inverse.reshape(-1)]}
