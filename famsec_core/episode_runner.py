"""The Python path: one episode stepped in Python, one ``act`` and one ``step`` at a time."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .components import Policy, Task
from .errors import FamsecError
from .values import EpisodeRecord

__all__ = ["run_episode"]


def run_episode(task: Task, policy: Policy, seed_seq: np.random.SeedSequence, index: int,
                max_steps: int, record: bool) -> EpisodeRecord:
    """Simulate one episode in Python from ``default_rng(seed_seq)``.

    Each step draws the policy's action, then the environment's transition, from the
    one generator. Stops at a terminal state or after ``max_steps`` steps; the reward is
    undiscounted, ``discounted_return`` uses ``task.discount``. ``record`` keeps the
    states (the initial one included), actions, rewards and the policy's per-decision
    statistics (``policy.last_decision()``).
    """
    rng = np.random.default_rng(seed_seq)
    policy.reset()
    n_actions, gamma = task.n_actions, task.discount
    state = task.initial_state()
    terminal = task.is_terminal(state)
    total = disc = 0.0
    weight = 1.0
    steps = 0
    states: list[Any] = [state]
    actions: list[int] = []
    rewards: list[float] = []
    decisions: list[Mapping[str, Any] | None] = []
    while not terminal and steps < max_steps:
        action = policy.act(state, rng)
        if not 0 <= action < n_actions:
            raise FamsecError(f"policy of {type(policy).__name__} chose action {action!r} in "
                              f"state {state!r}; {task.label()} has actions 0..{n_actions - 1}")
        if record:
            decisions.append(policy.last_decision())
        state, reward, terminal = task.step(state, action, rng)
        reward = float(reward)
        total += reward
        disc += weight * reward
        weight *= gamma
        steps += 1
        if record:
            states.append(state)
            actions.append(int(action))
            rewards.append(reward)
    outcome = task.outcome(state, steps)
    if not record:
        return EpisodeRecord(index, total, disc, steps, outcome)
    decided = None
    if any(d is not None for d in decisions):
        decided = tuple(dict(d) if d is not None else {} for d in decisions)
    return EpisodeRecord(index, total, disc, steps, outcome, tuple(states), tuple(actions),
                         tuple(rewards), decided)
