"""The ``gym-env`` task: a Gymnasium environment with a discrete action space, by id.

``famsec simulate -t id=FrozenLake-v1 -t kwargs='{"is_slippery": false}' ...``: the
environment is made once (``gymnasium.make(id, **kwargs)``) to read its time limit and,
where it publishes one, its model ``env.unwrapped.P`` (the toy-text environments:
FrozenLake 4x4 and 8x8, CliffWalking, Taxi) and start state. With a model the task steps
its tabular export (:mod:`famsec_gym_env.model`) with the episode's environment stream
and draws its start from the episode's world stream; states are Gymnasium's integer
observations, and every solver runs. Without one
(CartPole-v1, MountainCar-v0, ...) the task steps a live environment forward
(:mod:`famsec_gym_env.live`): policies that only act run, planners are refused. Either
way no episode touches a global random state, so results do not depend on the number of
workers.
"""

from __future__ import annotations

import functools
import json
import threading
from collections.abc import Mapping
from typing import Any

import numpy as np

from famsec_core import Features, Param, ParameterError, ParamSpec, TabularMDP, Task
from famsec_core.extras import require_extra
from famsec_core.params import suggest

from .live import GymState, LiveEnv, reset_seed
from .model import export, terminal_states

__all__ = ["GymEnvTask", "FEATURE_NAMES", "LIVE_FEATURE_NAMES", "MODEL_ENVIRONMENTS"]

#: Environments known to publish a model (any other with ``unwrapped.P`` works too).
MODEL_ENVIRONMENTS = ("FrozenLake-v1", "FrozenLake8x8-v1", "CliffWalking-v1",
                      "CliffWalkingSlippery-v1", "Taxi-v4")

FEATURE_NAMES = (
    "n_states", "n_actions", "terminal_fraction", "mean_successors", "mean_row_entropy",
    "min_reward", "max_reward", "discount", "max_steps",
)
#: The features of an environment without a model (its spaces, discount and limit).
LIVE_FEATURE_NAMES = ("n_actions", "observation_dim", "discount", "max_steps")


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
    Param("id", str, "FrozenLake-v1", "the Gymnasium environment id, with a discrete action "
          "space; every solver runs on those that publish their model `env.unwrapped.P` ("
          + ", ".join(MODEL_ENVIRONMENTS) + "), policies that only act on any other"),
    Param("kwargs", object, {}, "keyword arguments of `gymnasium.make` (a JSON object, e.g. "
          "`{\"is_slippery\": false}`)", validator=_check_kwargs, encode=dict),
    Param("discount", float, 0.99, "discount factor solvers plan with", low=0.0, high=1.0,
          low_open=True, high_open=True),
    Param("max_steps", int, None, "episode length limit; default: the environment's time "
          "limit", low=1, nullable=True),
    Param("start", int, None, "a fixed start state (environments with a model); default: "
          "the environment's own initial distribution (`env.unwrapped.initial_state_distrib`; "
          "Taxi's is over 300 states), drawn per episode", low=0, nullable=True),
))


class GymEnvTask(Task):
    """A Gymnasium environment as a famsec task: its published model, or live stepping."""

    name = "gym-env"
    summary = ("a Gymnasium environment by id: every solver on those with a published model "
               "(FrozenLake, CliffWalking, Taxi), acting policies on any discrete-action one")
    params = PARAMS
    #: 2: episodes draw from the per-episode streams, Taxi starts from its own initial
    #: distribution by default, and environments without a model run live.
    version = "2"
    #: ``goal`` and ``hole`` on FrozenLake's tiles; ``terminated`` for other terminal states;
    #: ``truncated`` when an environment without a model truncates the episode itself.
    outcomes = ("goal", "hole", "terminated", "truncated", "timeout")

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
            why = " ".join(str(exc).split()) or type(exc).__name__  # Gymnasium's, on one line
            raise ParameterError(f"{self.label()} parameter 'kwargs': {env_id} rejects "
                                 f"{json.dumps(kwargs, sort_keys=True)}: {why}") from None

    def _setup(self) -> None:
        from gymnasium import spaces

        o = self.options
        env = self._make()
        self._live_make: Any = None
        try:
            u = env.unwrapped
            if not isinstance(env.action_space, spaces.Discrete):
                raise ParameterError(f"{self.label()} parameter 'id': {o['id']} has the action "
                                     f"space {env.action_space}; famsec needs a discrete one "
                                     f"(gymnasium.spaces.Discrete)")
            n_a = int(env.action_space.n)
            limit = env.spec.max_episode_steps if env.spec is not None else None
            model = getattr(u, "P", None)
            if isinstance(env.observation_space, spaces.Discrete) and model is not None:
                self._setup_model(u, model, int(env.observation_space.n))
            else:
                self._setup_live(env)
        finally:
            env.close()
        if o["max_steps"] is None and limit is None:
            raise ParameterError(f"{self.label()} parameter 'max_steps': {o['id']} declares no "
                                 f"time limit; give one (an integer >= 1)")
        self._n_actions = n_a
        self._max_steps = int(o["max_steps"] if o["max_steps"] is not None else limit)

    def _setup_model(self, u: Any, model: Any, n_s: int) -> None:
        o = self.options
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
        self._n_states, self._start_state = n_s, start
        self._initial_distribution = initial

    def _setup_live(self, env: Any) -> None:
        from gymnasium import spaces

        o = self.options
        if o["start"] is not None:
            raise ParameterError(f"{self.label()} parameter 'start': got {o['start']}, but "
                                 f"{o['id']} publishes no model, so it cannot be started in a "
                                 f"chosen state; leave 'start' out")
        self._model = None
        self._observation_space = env.observation_space
        self._action_start = int(env.action_space.start)
        try:
            self._observation_dim = int(spaces.flatdim(env.observation_space))
        except (NotImplementedError, ValueError, TypeError):
            self._observation_dim = 0
        self._live_make = self._make
        self._local = threading.local()
        # initial_state(): the start of reset(seed=0), a fixed representative.
        self._initial = LiveEnv(self._make, self._action_start).reset(0)

    def _live(self) -> LiveEnv:
        live = getattr(self._local, "env", None)
        if live is None:
            live = self._local.env = LiveEnv(self._live_make, self._action_start)
        return live

    @property
    def has_model(self) -> bool:
        """Whether the environment publishes its model (and so has a tabular export)."""
        return self._model is not None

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

    def initial_state(self) -> Any:
        """With a model the fixed start or, for an initial distribution, its lowest state;
        without one the start of ``reset(seed=0)``."""
        return self._start_state if self.has_model else self._initial

    def sample_initial_state(self, rng: np.random.Generator) -> Any:
        """An episode's start, from the world stream: with a model one draw, the inverse CDF
        over the environment's initial distribution in state order (a fixed start: that
        state); without one the live environment's ``reset(seed=reset_seed(rng))``."""
        if self.has_model:
            return self._tabular.sample_initial(rng)
        return self._live().reset(reset_seed(rng))
    def cannot_simulate(self) -> str | None:
        """None with a model; without one, why a planner cannot simulate from a state."""
        if self.has_model:
            return None
        return (f"{self.options['id']} publishes no model (env.unwrapped.P), so it cannot be "
                f"set to a state and only moves forward; policies that only act (the random "
                f"and scripted solvers) run on it, and every solver runs on the environments "
                f"with a model: {', '.join(MODEL_ENVIRONMENTS)}")

    def is_terminal(self, state: Any) -> bool:
        if not self.has_model:
            return bool(state[1])
        return bool(self._terminal[int(state)])

    def step(self, state: Any, action: int, rng: np.random.Generator
             ) -> tuple[Any, float, bool]:
        """One transition by the sampling convention (a terminal state absorbs, reward 0);
        without a model, one step of the live environment from its current state."""
        if not 0 <= action < self._n_actions:
            raise ParameterError(f"action {action!r} is outside [0, {self._n_actions})")
        if not self.has_model:
            return self._step_live(state, int(action))
        s = int(state)
        if not 0 <= s < self._n_states:
            raise ParameterError(f"state {state!r} is outside [0, {self._n_states})")
        nxt, reward = self.tabular().sample(s, int(action), rng)
        return nxt, reward, bool(self._terminal[nxt])

    def _step_live(self, state: Any, action: int) -> tuple[GymState, float, bool]:
        live = self._live()
        if self.is_terminal(state):
            return GymState(*state), 0.0, True
        if live.current is None or state != live.current:
            if state != self._initial:
                raise ParameterError(
                    f"{self.label()}: {self.options['id']} cannot be stepped from {state!r}, "
                    f"which is not its current state; {self.cannot_simulate()}")
            live.reset(0)
        return live.step(action)

    def observation(self, state: Any) -> Any:
        """The observation of ``state`` as Gymnasium gives it (a numpy array for ``Box``
        spaces, an int for ``Discrete``), for policies written against Gymnasium."""
        if self.has_model:
            return int(state)
        from gymnasium import spaces

        obs = state[0]
        if isinstance(self._observation_space, spaces.Box):
            return np.asarray(obs, dtype=self._observation_space.dtype)
        return obs

    def outcome(self, state: Any, steps: int) -> str:
        """``goal`` or ``hole`` (FrozenLake's tiles), ``terminated``, ``truncated`` (an
        environment without a model ended it) or ``timeout``."""
        if not self.is_terminal(state):
            return "timeout"
        if not self.has_model:
            return str(state[1])
        if self._desc is not None:
            return {"G": "goal", "H": "hole"}.get(self._desc[int(state)], "terminated")
        return "terminated"

    @functools.cached_property
    def _tabular(self) -> TabularMDP:
        return export(self._model, self._n_states, self._n_actions, self._start_state,
                      self.discount, self._terminal, self._initial_distribution)

    def tabular(self) -> TabularMDP | None:
        """The environment's model (built once per task, then reused); None without one."""
        return self._tabular if self.has_model else None

    def features(self) -> Features:
        """Size, slipperiness (successors and entropy per row), rewards, discount, limit;
        without a model: actions, flattened observation size, discount, limit."""
        if not self.has_model:
            return Features(LIVE_FEATURE_NAMES, np.array(
                [self._n_actions, self._observation_dim, self.discount, self._max_steps],
                dtype=float))
        mdp = self._tabular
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
