"""The Python path: one episode stepped in Python, one ``act`` and one ``step`` at a time."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from . import contracts
from .components import Policy, Solver, Task
from .values import EpisodeRecord, EpisodeTable, EpisodeTableBuilder

__all__ = ["run_episode", "run_python_episodes"]


#: The types an action may have (a policy's ``act`` result): Python or numpy integers.
_ACTION_TYPES = (int, np.integer)
# What run_episode is calling, for the error report when plugin code fails: whose code
# (the task's or the policy's), the call, and the contract it must keep.
_RESET = ("policy", "reset()", "")
_ACT = ("policy", "act(state, rng)", "")
_DECISION = ("policy", "last_decision()", "")
_INITIAL = ("task", "initial_state()", "")
_IS_TERMINAL = ("task", "is_terminal(state)", "")
_STEP = ("task", "step(state, action, rng)",
         "; it must return (next_state, reward, terminal) with a number as reward")
_OUTCOME = ("task", "outcome(state, steps)", "")


def run_episode(task: Task, policy: Policy, seed_seq: np.random.SeedSequence, index: int,
                max_steps: int, record: bool, *, solver: Solver | None = None
                ) -> EpisodeRecord:
    """Simulate one episode in Python from ``default_rng(seed_seq)``.

    See :func:`run_python_episodes` (which fills an episode table directly) for what is
    simulated and recorded.
    """
    total, disc, steps, outcome, traces = _simulate_episode(task, policy, seed_seq,
                                                            max_steps, record, solver)
    return EpisodeRecord(index, total, disc, steps, outcome, **traces)


def run_python_episodes(task: Task, policy: Policy,
                        seeds: Sequence[np.random.SeedSequence], start: int, max_steps: int,
                        record: bool, *, solver: Solver | None = None) -> EpisodeTable:
    """Episodes ``start, start + 1, ...``, one per seed, stepped in Python into a table.

    Each step draws the policy's action, then the environment's transition, from the
    one generator. Stops at a terminal state or after ``max_steps`` steps; the reward is
    undiscounted, ``discounted_return`` uses ``task.discount``. ``record`` keeps the
    states (the initial one included), actions, rewards and the policy's per-decision
    statistics (``policy.last_decision()``).

    A task or policy that breaks its contract (an action that is not an integer in
    ``0 .. n_actions - 1``, a ``step`` result that is not ``(state, reward, terminal)``,
    an unexpected exception) raises a :class:`~famsec_core.errors.PluginError` naming
    the task, or the ``solver`` whose policy it is.
    """
    builder = EpisodeTableBuilder()
    for k, seed_seq in enumerate(seeds):
        total, disc, steps, outcome, traces = _simulate_episode(task, policy, seed_seq,
                                                                max_steps, record, solver)
        builder.add(total, disc, steps, outcome, index=start + k, **traces)
    return builder.build()


def _simulate_episode(task: Task, policy: Policy, seed_seq: np.random.SeedSequence,
                      max_steps: int, record: bool, solver: Solver | None
                      ) -> tuple[float, float, int, str, dict[str, Any]]:
    """One episode: (reward, discounted return, steps, outcome, trace columns)."""
    rng = np.random.default_rng(seed_seq)
    phase = _RESET
    state: Any = None
    try:
        policy.reset()
        phase = _INITIAL
        n_actions, gamma = task.n_actions, task.discount
        state = task.initial_state()
        phase = _IS_TERMINAL
        terminal = task.is_terminal(state)
        total = disc = 0.0
        weight = 1.0
        steps = 0
        states: list[Any] = [state]
        actions: list[int] = []
        rewards: list[float] = []
        decisions: list[Mapping[str, Any] | None] = []
        while not terminal and steps < max_steps:
            phase = _ACT
            action = policy.act(state, rng)
            if not (isinstance(action, _ACTION_TYPES) and 0 <= action < n_actions):
                raise contracts.broken(
                    solver or policy, f"its policy ({type(policy).__name__}) chose action "
                    f"{action!r} in state {state!r}; {task.label()} has the integer actions "
                    f"0..{n_actions - 1}")
            if record:
                phase = _DECISION
                decisions.append(policy.last_decision())
            phase = _STEP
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
        phase = _OUTCOME
        outcome = task.outcome(state, steps)
    except contracts.PASSED_THROUGH:
        raise
    except Exception as exc:
        owner, call, contract = phase
        if owner == "task":
            raise contracts.broken(task, f"{call} in state {state!r} failed: "
                                   f"{type(exc).__name__}: {exc}{contract}") from exc
        raise contracts.raised(solver or policy, f"its policy's {call}", exc) from exc
    if not record:
        return total, disc, steps, outcome, {}
    decided = None
    if any(d is not None for d in decisions):
        decided = tuple(dict(d) if d is not None else {} for d in decisions)
    return total, disc, steps, outcome, {"states": tuple(states), "actions": tuple(actions),
                                         "rewards": tuple(rewards), "decisions": decided}
