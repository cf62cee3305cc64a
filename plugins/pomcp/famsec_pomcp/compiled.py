"""The compiled path: a tabular task's arrays, preallocated tree buffers, and the policy
and episode batch that drive :mod:`famsec_pomcp.kernels`."""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from famsec_core import TabularMDP, Task
from famsec_core.beliefs.tabular import belief_entropy
from famsec_core.pcg64_state import pcg64_words, store_pcg64_words
from famsec_core.seeding import stream_states
from famsec_core.tabular_numba import cumulative_rows
from famsec_core.tabular_observations import TabularObservationModel
from famsec_core.values import EpisodeTable, as_column

from . import kernels
from .beliefs import (
    BeliefTracker,
    PointTracker,
    SensorTracker,
    TabularTracker,
    agent_prior,
    initial_classes,
    sensor_field,
)
from .config import OBS_SENSORS, OBS_STATE, OBS_TABULAR, SearchConfig, decision_stats
from .generic import BeliefPolicy, GenericPolicy

__all__ = ["CompiledModel", "TreeBuffers", "CompiledPolicy", "run_compiled_episodes"]

_NO_SENSORS = np.zeros(0, dtype=np.int64)


@attrs.frozen(eq=False)
class CompiledModel:
    """A tabular task as the kernels read it: CSR rows with cumulative probabilities and
    how a step is observed (``obs_kind``; a TabularObservationModel's running sums)."""

    task: Task
    mdp: TabularMDP
    obs_kind: int
    observations: TabularObservationModel | None
    cdf: np.ndarray
    obs_cdf: np.ndarray
    obs_prob: np.ndarray
    n_obs: int
    init_class: np.ndarray
    prior: np.ndarray

    @classmethod
    def build(cls, task: Task, mdp: TabularMDP,
              observations: TabularObservationModel | None) -> CompiledModel:
        cdf = cumulative_rows(mdp.row_ptr, mdp.prob)
        if not getattr(task, "fully_observed", True) and sensor_field(mdp):
            return cls(task, mdp, OBS_SENSORS, None, cdf, np.ones(1), np.ones((1, 1, 1)), 1,
                       np.zeros(mdp.n_states, dtype=np.int64), agent_prior(mdp))
        if observations is None:
            return cls(task, mdp, OBS_STATE, None, cdf, np.ones(1), np.ones((1, 1, 1)), 1,
                       np.zeros(mdp.n_states, dtype=np.int64), np.zeros(mdp.n_states))
        observations.check_against(mdp.n_states, mdp.n_actions)
        tracker = TabularTracker(task, mdp, observations)
        classes, _values = initial_classes(task, mdp)
        return cls(task, mdp, OBS_TABULAR, observations, cdf,
                   np.ascontiguousarray(observations.cdf.ravel()),
                   np.ascontiguousarray(observations.probabilities),
                   observations.n_observations, classes, tracker.filter.prior)

    @property
    def n_actions(self) -> int:
        return self.mdp.n_actions

    @property
    def discount(self) -> float:
        return float(self.mdp.discount)

    def tracker(self) -> BeliefTracker:
        if self.obs_kind == OBS_SENSORS:
            return SensorTracker(self.task, self.mdp)
        if self.observations is None:
            return PointTracker()
        return TabularTracker(self.task, self.mdp, self.observations)

    @property
    def n_belief(self) -> int:
        """The length of the belief the kernels keep (hidden nodes, or states)."""
        if self.obs_kind == OBS_SENSORS:
            assert self.mdp.factored is not None
            return self.mdp.factored.n_uncontrolled
        return self.mdp.n_states

    def model_args(self) -> tuple[Any, ...]:
        """The model arguments of :func:`kernels.search` after ``rng``, up to the sensors."""
        m = self.mdp
        if self.obs_kind == OBS_SENSORS:
            sensors = m.observation_model
            assert sensors is not None
            return (m.row_ptr, m.next_state, self.cdf, m.reward, m.terminal, m.n_actions,
                    self.discount, OBS_SENSORS, self.obs_cdf, 1, self.n_belief,
                    sensors.sensor_index, float(sensors.tp), float(sensors.fp))
        return (m.row_ptr, m.next_state, self.cdf, m.reward, m.terminal, m.n_actions,
                self.discount, self.obs_kind, self.obs_cdf, self.n_obs, 1, _NO_SENSORS,
                0.0, 0.0)


class TreeBuffers:
    """Preallocated storage for one search tree (see :mod:`famsec_pomcp.kernels`):
    ``iterations + 1`` history nodes (each simulation adds at most one) and a hash table
    of twice as many slots, rounded up to a power of two."""

    def __init__(self, n_actions: int, config: SearchConfig) -> None:
        capacity = config.iterations + 1
        slots = 1 << max(4, (2 * capacity - 1).bit_length())
        self.capacity = capacity
        self.total = np.zeros(capacity, dtype=np.int64)
        self.visits = np.zeros(capacity * n_actions, dtype=np.float64)
        self.q = np.zeros(capacity * n_actions, dtype=np.float64)
        self.meta = np.zeros(3, dtype=np.int64)
        self.ht_stamp = np.zeros(slots, dtype=np.int64)
        self.ht_key = np.zeros(slots, dtype=np.int64)
        self.ht_code = np.zeros(slots, dtype=np.int64)
        self.ht_val = np.zeros(slots, dtype=np.int64)
        self.path_node = np.zeros(config.depth, dtype=np.int64)
        self.path_act = np.zeros(config.depth, dtype=np.int64)
        self.path_rew = np.zeros(config.depth, dtype=np.float64)
        self.score = np.zeros(n_actions, dtype=np.float64)

    @property
    def size(self) -> int:
        return int(self.meta[0])

    def args(self) -> tuple[Any, ...]:
        return (self.total, self.visits, self.q, self.meta, self.ht_stamp, self.ht_key,
                self.ht_code, self.ht_val, self.path_node, self.path_act, self.path_rew,
                self.score)


class CompiledPolicy(BeliefPolicy):
    """POMCP on a tabular task, one compiled search per decision.

    The belief is kept in Python between decisions (the same tracker as the generic
    path's); ``act`` needs a PCG64 generator (numpy's default) to search compiled, and
    with another bit generator runs the same search in Python, same results.
    """

    def __init__(self, task: Task, model: CompiledModel, config: SearchConfig) -> None:
        super().__init__(task, config, model.tracker())
        self.model = model
        self.tree = TreeBuffers(model.n_actions, config)
        self._fallback: GenericPolicy | None = None
        self._cdf = np.empty(model.n_belief)

    def decide(self, observation: Hashable, rng: np.random.Generator) -> int:
        words = pcg64_words(rng)
        if words is None:
            if self._fallback is None:
                self._fallback = GenericPolicy(self.task, self.config, self.tracker)
            a = self._fallback.decide(observation, rng)
            self._last = self._fallback.last_decision()
            return a
        m, cfg = self.model, self.config
        belief = self.tracker.array()
        if belief is None:
            base, cdf = int(m.mdp.encode(observation)), np.ones(1)
        else:
            base, cdf = 0, self._cdf
            kernels.belief_cdf(belief, cdf)
            if isinstance(self.tracker, SensorTracker):
                base = self.tracker.u * m.n_belief
        kernels.search(words, *m.model_args(), base, cdf, cfg.depth, cfg.iterations,
                       cfg.exploration, *self.tree.args())
        store_pcg64_words(rng, words)
        A = m.n_actions
        a = int(kernels.best_q_action(self.tree.q, 0, A))
        self._last = decision_stats(a, self.tree.q[:A], self.tree.visits[:A], self.tree.size,
                                    int(self.tree.meta[1]), self.tracker.entropy())
        return a

    def info(self) -> Mapping[str, Any]:
        return {"backend": "compiled", "belief": type(self.tracker).__name__,
                "tree_capacity": self.tree.capacity}


def run_compiled_episodes(task: Task, model: CompiledModel, config: SearchConfig,
                          seeds: Sequence[np.random.SeedSequence], max_steps: int,
                          record: bool) -> EpisodeTable:
    """Whole episodes in compiled code; episode ``i`` draws from the three streams of
    ``seeds[i]`` (:func:`famsec_core.seeding.episode_streams`): its start and its
    observations from the world stream, its transitions from the environment stream, every
    search from the policy stream."""
    mdp = model.mdp
    A = model.n_actions
    tree = TreeBuffers(A, config)
    n_rec = max_steps if record else 0
    rec = {
        "state": np.zeros(n_rec, dtype=np.int64),
        "action": np.zeros(n_rec, dtype=np.int64),
        "reward": np.zeros(n_rec, dtype=np.float64),
        "q": np.zeros((n_rec, A), dtype=np.float64),
        "visits": np.zeros((n_rec, A), dtype=np.float64),
        "nodes": np.zeros(n_rec, dtype=np.int64),
        "steps": np.zeros(n_rec, dtype=np.int64),
        "belief": np.zeros((n_rec, model.n_belief), dtype=np.float64),
        "obs": np.zeros(n_rec, dtype=np.int64),
    }
    starts, start_cdf = mdp.initial_cdf()
    n = len(seeds)
    total = np.zeros(n)
    discounted = np.zeros(n)
    steps = np.zeros(n, dtype=np.int64)
    outcomes: list[str] = []
    trace: dict[str, list[np.ndarray]] = {k: [] for k in (*rec, "visited")}
    streams = stream_states(seeds)
    for i in range(n):
        if model.obs_kind == OBS_SENSORS:
            layout, sensors = mdp.factored, mdp.observation_model
            assert layout is not None and sensors is not None
            final, t, total[i], discounted[i] = kernels.run_sensor_episode(
                streams[i], mdp.row_ptr, mdp.next_state, model.cdf, mdp.reward,
                mdp.terminal, A, model.discount, model.n_belief, sensors.sensor_index,
                float(sensors.tp), float(sensors.fp), layout.uncontrolled_ptr,
                layout.uncontrolled_next, layout.uncontrolled_prob, layout.terminal,
                bool(layout.swap_to_diagonal), model.prior, starts, start_cdf, max_steps,
                config.depth, config.iterations, config.exploration, *tree.args(), record,
                *rec.values())
        else:
            final, t, total[i], discounted[i] = kernels.run_episode(
                streams[i], mdp.row_ptr, mdp.next_state, model.cdf, mdp.prob, mdp.reward,
                mdp.terminal, A, model.discount, model.obs_kind, model.obs_cdf, model.n_obs,
                model.obs_prob, model.init_class, model.prior, starts, start_cdf,
                max_steps, config.depth, config.iterations, config.exploration,
                *tree.args(), record, *rec.values())
        t = steps[i] = int(t)
        outcomes.append(task.outcome(mdp.decode(int(final)), t))
        if record:
            for key, arr in rec.items():
                trace[key].append(arr[:t].copy())
            trace["visited"].append(np.array([final], dtype=np.int64))
    if not record or n == 0:
        return EpisodeTable(np.arange(n), total, discounted, steps, np.arange(n), outcomes)
    per_step = _decision_columns(model, trace)
    per_state = _states(mdp, trace, n)
    if model.obs_kind != OBS_STATE:
        per_step["beliefs"] = np.concatenate(trace["belief"])
        per_state["observations"] = _observations(model, trace, n)
    return EpisodeTable(np.arange(n), total, discounted, steps, np.arange(n), outcomes,
                        per_step=per_step, per_state=per_state)


def _observations(model: CompiledModel, trace: dict[str, list[np.ndarray]], n: int
                  ) -> list[Hashable]:
    """The per-state column ``observations``: each episode's initial observation, then the
    one after each step (None after a step that ended the episode), decoded from the
    kernels' codes as the task names them."""
    mdp, task = model.mdp, model.task
    out: list[Hashable] = []
    n_sensors = 0
    if model.obs_kind == OBS_SENSORS:
        assert mdp.observation_model is not None
        n_sensors = mdp.observation_model.n_sensors
    for i in range(n):
        visited = [*trace["state"][i].tolist(), int(trace["visited"][i][0])]
        out.append(task.initial_observation(mdp.decode(visited[0])))  # type: ignore[attr-defined]
        for t, code in enumerate(trace["obs"][i].tolist()):
            if code < 0:
                out.append(None)
            elif model.obs_kind == OBS_TABULAR:
                assert model.observations is not None
                out.append(model.observations.label(code))
            else:
                u = mdp.decode(visited[t + 1])[0]  # type: ignore[index]
                bits = tuple((code >> (n_sensors - 1 - k)) & 1 for k in range(n_sensors))
                out.append((u, bits))
    return out


def _decision_columns(model: CompiledModel, trace: dict[str, list[np.ndarray]]
                      ) -> dict[str, np.ndarray]:
    """Per-step columns: actions, rewards and :func:`decision_stats` as flat arrays."""
    def cat(key: str, dtype: Any) -> np.ndarray:
        return np.concatenate(trace[key]).astype(dtype)

    actions = cat("action", np.int64)
    if model.obs_kind in (OBS_TABULAR, OBS_SENSORS):
        entropy = np.array([belief_entropy(b) for b in cat("belief", np.float64)])
    else:
        entropy = np.zeros(actions.size)
    return {"actions": actions, "rewards": cat("reward", np.float64),
            "decision.action": actions, "decision.q": cat("q", np.float64),
            "decision.visits": cat("visits", np.int64),
            "decision.tree_size": cat("nodes", np.int64),
            "decision.steps": cat("steps", np.int64),
            "decision.entropy": entropy}


def _states(mdp: TabularMDP, trace: dict[str, list[np.ndarray]], n: int
            ) -> dict[str, np.ndarray]:
    """The per-state column ``states``: each episode's visited states, then its final one."""
    visited = np.concatenate([part for i in range(n) for part in
                              (trace["state"][i], trace["visited"][i])])
    uniq, inverse = np.unique(visited, return_inverse=True)
    return {"states": as_column([mdp.decode(int(x)) for x in uniq])[inverse.reshape(-1)]}
