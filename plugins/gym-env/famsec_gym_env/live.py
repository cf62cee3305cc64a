"""A Gymnasium environment without a published model, stepped forward as it runs.

Such an environment (CartPole-v1, MountainCar-v0, Acrobot-v1, Blackjack-v1, ...) cannot
be set to a state, so the task keeps one live environment per thread and steps it from
its current state only; policies that only act run on it, planners are refused
(``Task.cannot_simulate``). A state is a :class:`GymState`: the observation made hashable
(an int for ``Discrete``, nested tuples of numbers for ``Box`` and composite spaces) and
how the episode ended. Every episode begins with ``env.reset(seed=reset_seed(rng))``, the
seed one draw from the episode's world stream, and the environment then draws from its own
``np_random``, which that reset seeded: nothing touches a global random state, so an
episode is the same in any process and for any number of workers.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable
from typing import Any, NamedTuple

import numpy as np

__all__ = ["GymState", "LiveEnv", "hashable", "reset_seed"]

#: The reset seeds are drawn from [0, 2**63).
_SEED_BOUND = 2**63


class GymState(NamedTuple):
    """A live environment's state: its observation (hashable) and how the episode ended.

    ``end`` is ``""`` while the episode runs, ``"terminated"`` or ``"truncated"`` after the
    step that ended it (Gymnasium's two flags). A tuple, so it round-trips through JSON.
    """

    observation: Hashable
    end: str = ""


def reset_seed(rng: np.random.Generator) -> int:
    """The seed of one episode's ``env.reset(seed=...)``: one draw from ``rng``."""
    return int(rng.integers(0, _SEED_BOUND))


def hashable(value: Any) -> Hashable:
    """An observation as ints, floats and tuples (arrays become nested tuples, dicts
    sorted ``(key, value)`` pairs), equal for equal observations."""
    if isinstance(value, np.ndarray):
        if value.ndim == 1:  # the common case (Box vectors), without recursion
            return tuple(value.tolist())
        return hashable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return tuple((k, hashable(v)) for k, v in sorted(value.items()))
    if isinstance(value, (list, tuple)):
        return tuple(hashable(v) for v in value)
    return value


class LiveEnv:
    """One thread's environment, stepped from its current state only."""

    def __init__(self, make: Callable[[], Any], action_start: int) -> None:
        # famsec's engine enforces the time limit (max_steps), so the environment is
        # stepped without Gymnasium's wrappers (TimeLimit would cut a longer max_steps).
        self.env = make().unwrapped
        self.action_start = action_start
        self.current: GymState | None = None

    def reset(self, seed: int) -> GymState:
        obs, _info = self.env.reset(seed=seed)
        self.current = GymState(hashable(obs))
        return self.current

    def step(self, action: int) -> tuple[GymState, float, bool]:
        obs, reward, terminated, truncated, _info = self.env.step(self.action_start + action)
        end = "terminated" if terminated else "truncated" if truncated else ""
        reward = float(reward)
        if not math.isfinite(reward):
            raise ValueError(f"the environment returned the reward {reward!r}")
        self.current = GymState(hashable(obs), end)
        return self.current, reward, bool(end)
