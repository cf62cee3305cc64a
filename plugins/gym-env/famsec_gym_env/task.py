"""The ``gym-env`` task: a Gymnasium environment that publishes its model, by id.

``famsec simulate -t id=FrozenLake-v1 -t kwargs='{"is_slippery": false}' ...``: the
environment is made once (``gymnasium.make(id, **kwargs)``) to read its model
``env.unwrapped.P`` (the toy-text environments: FrozenLake 4x4 and 8x8, CliffWalking,
Taxi), its initial distribution and its time limit; from then on the task steps its
tabular export (:mod:`famsec_gym_env.model`) with the episode's environment stream and
draws its start from the episode's world stream, so no episode touches Gymnasium's own
random state and results do not depend on the number of workers.
States are Gymnasium's integer observations.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Mapping
from typing import Any

import numpy as np

from famsec_core import Features, Param, ParameterError, ParamSpec, TabularMDP, Task
from famsec_core.extras import require_extra
from famsec_core.params import suggest

from .model import export, terminal_states

__all__ = ["GymEnvTask", "FEATURE_NAMES", "MODEL_ENVIRONMENTS"]

#: Environments known to publish a model (any other with ``unwrapped.P`` works too).
MODEL_ENVIRONMENTS = ("FrozenLake-v1", "FrozenLake8x8-v1", "CliffWalking-v1",
                      "CliffWalkingSlippery-v1", "Taxi-v4")

FEATURE_NAMES = (
    "n_states", "n_actions", "terminal_fraction", "mean_successors", "mean_row_entropy",
    "min_reward", "max_reward", "discount", "max_steps",
)


def _check_kwargs(value: Any) -> dict[str, Any]:
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except json.JSONDecodeError as exc:
            raise ValueError(f"got {value!r}: not JSON ({exc.msg}); expected a JSON object "
                             f"such as '{{\"is_slippery\": false}}'") from None
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise ValueError(f"got {value!r}; expected a mapping of keyword names to values "
                         f"(or its JSON text)")
    try:
        return json.loads(json.dumps(dict(value), sort_keys=True))
    except (TypeError, ValueError):
        raise ValueError(f"got {value!r}; expected JSON values (numbers, strings, booleans, "
                         f"lists, objects)") from None


PARAMS = ParamSpec((
    Param("id", str, "FrozenLake-v1", "the Gymnasium environment id; it must publish its "
          "model `env.unwrapped.P` (" + ", ".join(MODEL_ENVIRONMENTS) + ")"),
    Param("kwargs", object, {}, "keyword arguments of `gymnasium.make` (a JSON object, e.g. "
          "`{\"is_slippery\": false}`)", validator=_check_kwargs, encode=dict),
    Param("discount", float, 0.99, "discount factor solvers plan with", low=0.0, high=1.0,
          low_open=True, high_open=True),
    Param("max_steps", int, None, "episode length limit; default: the environment's time "
          "limit", low=1, nullable=True),
    Param("start", int, None, "a fixed start state; default: the environment's own initial "
          "distribution (`env.unwrapped.initial_state_distrib`; Taxi's is over 300 states), "
          "drawn per episode", low=0, nullable=True),
))


class GymEnvTask(Task):
    """A Gymnasium toy-text environment (its published model) as a famsec task."""

    name = "gym-env"
    summary = "a Gymnasium environment with a published model (FrozenLake, CliffWalking, Taxi)"
    params = PARAMS
    #: 2: episodes draw from the per-episode streams, and Taxi starts from its own
    #: initial distribution by default.
    version = "2"
    #: ``goal`` and ``hole`` on FrozenLake's tiles; ``terminated`` for other terminal states.
    outcomes = ("goal", "hole", "terminated", "timeout")

    @classmethod
    def param_strategies(cls) -> dict[str, Any]:
        """Environment ids and keyword arguments for the parameter property suites."""
        from hypothesis import strategies as st

        return {"id": st.sampled_from(MODEL_ENVIRONMENTS),
                "kwargs": st.sampled_from(({}, {"is_slippery": False}, {"is_slippery": True}))}

    def __init__(self, **values: Any) -> None:
        require_extra("gym", "task 'gym-env'")
        super().__init__(**values)
        self._setup()

    def _make(self) -> Any:
        import gymnasium
        from gymnasium import error

        env_id, kwargs = self.options["id"], self.options["kwargs"]
        if env_id not in gymnasium.registry:
            raise ParameterError(
                f"{self.label()} parameter 'id': no Gymnasium environment {env_id!r}"
                f"{suggest(env_id, list(gymnasium.registry))}; environments with a model: "
                f"{', '.join(MODEL_ENVIRONMENTS)}")
        try:
            return gymnasium.make(env_id, **kwargs)
        except (TypeError, ValueError, KeyError, AssertionError, error.Error) as exc:
            why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ParameterError(f"{self.label()} parameter 'kwargs': {env_id} rejects "
                                 f"{json.dumps(kwargs, sort_keys=True)}: {why}") from None

    def _setup(self) -> None:
        from gymnasium import spaces

        o = self.options
        env = self._make()
        try:
            u = env.unwrapped
            if not isinstance(env.action_space, spaces.Discrete):
                raise ParameterError(f"{self.label()} parameter 'id': {o['id']} has the action "
                                     f"space {env.action_space}; famsec needs a discrete one "
                                     f"(gymnasium.spaces.Discrete)")
            model = getattr(u, "P", None)
            if not isinstance(env.observation_space, spaces.Discrete) or model is None:
                raise ParameterError(f"{self.label()} parameter 'id': {o['id']} publishes no "
                                     f"model (env.unwrapped.P); environments with one: "
                                     f"{', '.join(MODEL_ENVIRONMENTS)}")
            n_s, n_a = int(env.observation_space.n), int(env.action_space.n)
            limit = env.spec.max_episode_steps if env.spec is not None else None
            distribution = getattr(u, "initial_state_distrib", None)
            starts = (np.flatnonzero(np.asarray(distribution) > 0) if distribution is not None
                      else np.arange(n_s))
            start, initial = self._start(o["start"], starts, distribution)
            try:
                self._terminal = terminal_states(model, n_s, starts.tolist())
            except ValueError as exc:
                raise ParameterError(f"{self.label()} parameter 'id': {o['id']}: {exc}") from None
            self._model = model
            self._desc = (np.asarray(u.desc).ravel().astype(str)
                          if type(u).__name__ == "FrozenLakeEnv" else None)
        finally:
            env.close()
        if o["max_steps"] is None and limit is None:
            raise ParameterError(f"{self.label()} parameter 'max_steps': {o['id']} declares no "
                                 f"time limit; give one (an integer >= 1)")
        self._n_states, self._n_actions, self._start_state = n_s, n_a, start
        self._initial = initial
        self._max_steps = int(o["max_steps"] if o["max_steps"] is not None else limit)

    def _start(self, given: int | None, starts: np.ndarray, distribution: Any
               ) -> tuple[int, np.ndarray | None]:
        """(the start state the export names, the initial distribution or None)."""
        if given is not None:
            if given not in starts:
                raise ParameterError(f"{self.label()} parameter 'start': got {given}; expected "
                                     f"a state {self.options['id']} can start from "
                                     f"({_states(starts)})")
            return int(given), None
        if starts.size == 1:
            return int(starts[0]), None
        if distribution is None:
            raise ParameterError(f"{self.label()} parameter 'start': {self.options['id']} "
                                 f"publishes no initial distribution "
                                 f"(env.unwrapped.initial_state_distrib); give a start state")
        # As published (not renormalised), so the inverse CDF is the one Gymnasium's own
        # reset computes from the same uniform.
        return int(starts[0]), np.asarray(distribution, dtype=np.float64)

    # -- Task interface ---------------------------------------------------------------
    @property
    def n_actions(self) -> int:
        return self._n_actions

    @property
    def discount(self) -> float:
        return float(self.options["discount"])

    @property
    def max_steps(self) -> int:
        return self._max_steps

    def initial_state(self) -> int:
        """The fixed start, or for an initial distribution its lowest state."""
        return self._start_state

    def sample_initial_state(self, rng: np.random.Generator) -> int:
        """An episode's start: one draw from the world stream, inverse CDF over the
        environment's initial distribution in state order (a fixed start: that state)."""
        return self.tabular().sample_initial(rng)

    def is_terminal(self, state: int) -> bool:
        return bool(self._terminal[int(state)])

    def step(self, state: int, action: int, rng: np.random.Generator
             ) -> tuple[int, float, bool]:
        """One transition by the sampling convention (a terminal state absorbs, reward 0)."""
        s = int(state)
        if not 0 <= s < self._n_states:
            raise ParameterError(f"state {state!r} is outside [0, {self._n_states})")
        if not 0 <= action < self._n_actions:
            raise ParameterError(f"action {action!r} is outside [0, {self._n_actions})")
        nxt, reward = self.tabular().sample(s, int(action), rng)
        return nxt, reward, bool(self._terminal[nxt])

    def outcome(self, state: int, steps: int) -> str:
        """``goal`` or ``hole`` (FrozenLake's tiles), ``terminated`` or ``timeout``."""
        if not self.is_terminal(state):
            return "timeout"
        if self._desc is not None:
            return {"G": "goal", "H": "hole"}.get(self._desc[int(state)], "terminated")
        return "terminated"

    @functools.cached_property
    def _tabular(self) -> TabularMDP:
        return export(self._model, self._n_states, self._n_actions, self._start_state,
                      self.discount, self._terminal, self._initial)

    def tabular(self) -> TabularMDP:
        """The environment's model (built once per task, then reused)."""
        return self._tabular

    def features(self) -> Features:
        """Size, slipperiness (successors and entropy per row), rewards, discount, limit."""
        mdp = self.tabular()
        live = np.repeat(~mdp.terminal, mdp.n_actions)
        counts = np.diff(mdp.row_ptr)
        rows = np.repeat(np.arange(counts.size), counts)
        p = mdp.prob
        entropy = np.bincount(rows, weights=np.where(p > 0, -p * np.log(np.where(p > 0, p, 1)),
                                                     0.0), minlength=counts.size)
        live_reward = mdp.reward[np.repeat(live, counts)]
        values = [mdp.n_states, mdp.n_actions, mdp.terminal.mean(),
                  counts[live].mean() if live.any() else 1.0,
                  entropy[live].mean() if live.any() else 0.0,
                  live_reward.min() if live_reward.size else 0.0,
                  live_reward.max() if live_reward.size else 0.0,
                  self.discount, self._max_steps]
        return Features(FEATURE_NAMES, np.array(values, dtype=float))


def _states(states: np.ndarray) -> str:
    shown = ", ".join(str(int(s)) for s in states[:8])
    return shown + (", ..." if states.size > 8 else "")
