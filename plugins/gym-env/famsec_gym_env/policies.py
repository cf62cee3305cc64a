"""Solvers that only act: ``random`` and ``scripted`` (a user's own policy function).

They never simulate from a state, so they run on every task, the Gymnasium environments
without a model included (where planners are refused). ``random`` picks each action
uniformly with one ``rng.integers(n_actions)`` from the episode's policy stream. ``scripted``
calls a function named by its import path, ``module:function``, with the observation and
takes the integer it returns as the action; on a ``gym-env`` task the observation is what
Gymnasium gives (a numpy array for ``Box`` spaces, an int for ``Discrete`` ones), on any
other task the famsec state. The function must be deterministic (it gets no generator):
a policy with randomness of its own belongs in a solver plugin.
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from famsec_core import (
    Param,
    ParamSpec,
    Policy,
    Solver,
    Task,
    require_support,
)

from .task import GymEnvTask

__all__ = ["RandomSolver", "RandomPolicy", "ScriptedSolver", "ScriptedPolicy", "load_function"]


class RandomPolicy(Policy):
    """Uniformly random actions: one ``rng.integers(n_actions)`` per decision."""

    def __init__(self, n_actions: int) -> None:
        self.n_actions = n_actions

    def act(self, state: Any, rng: np.random.Generator) -> int:
        return int(rng.integers(self.n_actions))


class RandomSolver(Solver):
    """The uniformly random policy (the baseline every agent should beat)."""

    name = "random"
    summary = "uniformly random actions (one draw per decision); acts on any task"
    version = "1"
    #: It ignores what it is shown, so it runs on partially observed tasks too.
    acts_on = "observation"

    def solve(self, task: Task, seed: int) -> Policy:
        return RandomPolicy(task.n_actions)


def load_function(path: str) -> Callable[..., Any]:
    """The callable named ``module:function`` (``function`` may be dotted: ``Class.method``);
    ParameterError naming the path when it does not import or is not callable."""
    module_name, sep, attr = path.partition(":")
    if not sep or not module_name or not attr:
        raise ValueError(f"got {path!r}; expected an import path 'module:function'")
    try:
        obj: Any = importlib.import_module(module_name)
    except ImportError as exc:
        raise ValueError(f"got {path!r}: module {module_name!r} does not import ({exc})"
                         ) from None
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ValueError(f"got {path!r}: {module_name!r} has no {attr!r}")
        obj = getattr(obj, part)
    if not callable(obj):
        raise ValueError(f"got {path!r}: {attr!r} is a {type(obj).__name__}, not a function")
    return obj  # type: ignore[no-any-return]


def _check_path(value: Any) -> str:
    if not isinstance(value, str):
        raise ValueError(f"got {value!r}; expected an import path 'module:function'")
    load_function(value)
    return value


def _check_actions(value: Any) -> tuple[int, ...]:
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except json.JSONDecodeError:
            raise ValueError(f"got {value!r}; expected a JSON list of integer actions such "
                             f"as '[0, 1, 1]'") from None
    if (not isinstance(value, (list, tuple)) or not value
            or not all(isinstance(a, int) and not isinstance(a, bool) and a >= 0
                       for a in value)):
        raise ValueError(f"got {value!r}; expected a non-empty list of integer actions >= 0")
    return tuple(value)


class ScriptedPolicy(Policy):
    """``function(observation) -> action``, or the fixed ``actions`` in turn (cycled);
    draws no random numbers."""

    def __init__(self, function: Callable[[Any], Any] | None, actions: tuple[int, ...],
                 observe: Callable[[Any], Any], n_actions: int, path: str | None) -> None:
        self.function, self.actions, self.observe = function, actions, observe
        self.n_actions, self.path = n_actions, path
        self._t = 0

    def reset(self) -> None:
        self._t = 0

    def act(self, state: Any, rng: np.random.Generator) -> int:
        if self.function is None:
            action = self.actions[self._t % len(self.actions)]
            self._t += 1
            return action
        action = self.function(self.observe(state))
        if isinstance(action, np.ndarray) and action.shape == ():
            action = action.item()
        if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
            raise TypeError(f"{self.path} returned {action!r}; expected an integer action "
                            f"0..{self.n_actions - 1}")
        return int(action)

    def info(self) -> Mapping[str, Any]:
        if self.function is None:
            return {"actions": list(self.actions)}
        return {"function": self.path}


class ScriptedSolver(Solver):
    """A user's own policy: a function by import path, or a fixed action sequence."""

    name = "scripted"
    summary = ("a user's policy: function(observation) -> action by import path "
               "module:function, or a fixed action sequence")
    params = ParamSpec((
        Param("policy", str, None, "the import path `module:function` of a deterministic "
              "function(observation) -> integer action (on gym-env the observation is "
              "Gymnasium's: a numpy array for Box spaces); it must be importable (installed "
              "or on PYTHONPATH); default: follow `actions`", validator=_check_path,
              nullable=True),
        Param("actions", object, (0,), "the actions taken in turn, from the start again when "
              "used up, when no `policy` is given (a JSON list, e.g. `[0, 1, 1]`)",
              validator=_check_actions, encode=list),
    ))
    version = "1"

    @classmethod
    def param_strategies(cls) -> dict[str, Any]:
        """Shipped policy paths (or none) and short action lists, for the property suites."""
        from hypothesis import strategies as st

        return {"policy": st.sampled_from((None, "famsec_gym_env.heuristics:cartpole_lean",
                                           "famsec_gym_env.heuristics:mountaincar_swing")),
                "actions": st.lists(st.integers(0, 3), min_size=1, max_size=4)}

    def refusal(self, task: Task) -> str | None:
        if self.options["policy"] is None and max(self.options["actions"]) >= task.n_actions:
            return (f"{self.label()} cannot solve {task.label()}: parameter 'actions' holds "
                    f"{max(self.options['actions'])}, and the task has the actions "
                    f"0..{task.n_actions - 1}")
        return None

    def supports(self, task: Task) -> bool:
        return self.refusal(task) is None

    def solve(self, task: Task, seed: int) -> Policy:
        require_support(self, task)
        path = self.options["policy"]
        function = load_function(path) if path is not None else None
        observe = task.observation if isinstance(task, GymEnvTask) else _same
        return ScriptedPolicy(function, self.options["actions"], observe, task.n_actions, path)


def _same(state: Any) -> Any:
    return state
