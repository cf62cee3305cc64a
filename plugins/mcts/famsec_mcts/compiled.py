"""The compiled path: a tabular task's arrays, preallocated tree buffers, and the policy
and episode batch that drive :mod:`famsec_mcts.kernels`."""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from famsec_core import EpisodeRecord, Policy, TabularMDP, Task
from famsec_core.seeding import stream_states
from famsec_core.tabular_numba import cumulative_rows

from . import kernels
from .config import Leaf, SearchConfig, decision_stats
from .generic import GenericPolicy
from .rngstate import pcg64_words, store_pcg64_words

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
                          record: bool) -> list[EpisodeRecord]:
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
    out = []
    streams = stream_states(seeds)
    for i in range(len(seeds)):
        final, steps, total, discounted = kernels.run_episode(
            streams[i], *model.args(), starts, start_cdf, max_steps, config.depth,
            config.iterations, config.exploration, model.leaf.code, model.leaf_values,
            config.reuse_tree, *tree.args(), record, rec_state, rec_action, rec_reward,
            rec_q, rec_visits, rec_nodes, rec_steps)
        steps = int(steps)
        extra: dict[str, Any] = {}
        if record:
            visited = [mdp.decode(int(x)) for x in rec_state[:steps]]
            extra = {
                "states": (*visited, mdp.decode(int(final))),
                "actions": tuple(int(x) for x in rec_action[:steps]),
                "rewards": tuple(float(x) for x in rec_reward[:steps]),
                "decisions": tuple(
                    decision_stats(rec_action[t], rec_q[t], rec_visits[t], rec_nodes[t],
                                   rec_steps[t])
                    for t in range(steps)),
            }
        out.append(EpisodeRecord(index=i, reward=float(total),
                                 discounted_return=float(discounted), steps=steps,
                                 outcome=task.outcome(mdp.decode(int(final)), steps), **extra))
    return out
