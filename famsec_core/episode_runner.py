"""The Python path: one episode stepped in Python, one ``act`` and one ``step`` at a time."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from . import contracts
from .components import ACTS_ON, Policy, Solver, Task
from .errors import ParameterError
from .seeding import episode_streams
from .values import EpisodeRecord, EpisodeStart, EpisodeTable, EpisodeTableBuilder

__all__ = ["run_episode", "run_python_episodes"]


#: The types an action may have (a policy's ``act`` result): Python or numpy integers.
_ACTION_TYPES = (int, np.integer)
# What run_episode is calling, for the error report when plugin code fails: whose code
# (the task's or the policy's), the call, and the contract it must keep.
_RESET = ("policy", "reset()", "")
_START = ("policy", "start(belief)", "")
_ACT = ("policy", "act(state, rng)", "")
_DECISION = ("policy", "last_decision()", "")
_BELIEF = ("policy", "belief()", "")
_INITIAL = ("task", "sample_initial_state(rng)", "")
_INITIAL_OBS = ("task", "initial_observation(state)", "")
_OBSERVE = ("task", "observe(state, action, next_state, rng)", "")
_IS_TERMINAL = ("task", "is_terminal(state)", "")
_STEP = ("task", "step(state, action, rng)",
         "; it must return (next_state, reward, terminal) with a number as reward")
_OUTCOME = ("task", "outcome(state, steps)", "")


def run_episode(task: Task, policy: Policy, seed_seq: np.random.SeedSequence, index: int,
                max_steps: int, record: bool, *, solver: Solver | None = None,
                acts_on: str | None = None, begin: EpisodeStart | None = None
                ) -> EpisodeRecord:
    """Simulate one episode in Python from the three streams of ``seed_seq``.

    See :func:`run_python_episodes` (which fills an episode table directly) for what is
    simulated and recorded, ``acts_on`` and ``begin``.
    """
    how = _Plan.of(task, max_steps, solver, acts_on, begin)
    total, disc, steps, outcome, traces = _simulate_episode(task, policy, seed_seq,
                                                            how, record, solver)
    return EpisodeRecord(index, total, disc, steps, outcome, **traces)


def run_python_episodes(task: Task, policy: Policy,
                        seeds: Sequence[np.random.SeedSequence], start: int, max_steps: int,
                        record: bool, *, solver: Solver | None = None,
                        acts_on: str | None = None, begin: EpisodeStart | None = None
                        ) -> EpisodeTable:
    """Episodes ``start, start + 1, ...``, one per seed, stepped in Python into a table.

    Per episode (:func:`~famsec_core.seeding.episode_streams` gives the environment,
    world and policy streams): ``policy.reset()``; the initial state is
    ``task.sample_initial_state(world)``. Each step the policy decides,
    ``policy.act(x, policy_stream)``, then the task steps,
    ``task.step(state, action, environment)``. Stops at a terminal state or after
    ``max_steps`` steps; the reward is undiscounted, ``discounted_return`` uses
    ``task.discount``.

    What the policy is shown, ``x``: on a fully observed task, the state (no other
    call). On a task with ``fully_observed`` False, the observation: first
    ``task.initial_observation(state)``, then after each step that did not end the
    episode ``task.observe(state, action, next_state, world)`` (the world stream; a
    terminal step gives no observation, so no call) — unless the policy acts on the
    true state. ``acts_on`` says which (:data:`~famsec_core.components.ACTS_ON`); None
    takes ``solver.acts_on``, or ``"observation"`` without a solver; a ``"true-state"``
    policy is shown the state while observations are still drawn (and recorded), so
    the world stream moves as for every other policy.

    ``begin``: an :class:`~famsec_core.values.EpisodeStart` (state, steps already taken,
    belief) every episode begins from instead of a drawn initial state; the policy's
    ``start(belief)`` is called after ``reset()`` when it holds a belief, and at most
    ``max_steps - begin.steps`` steps follow.

    ``record`` keeps the states (the initial one included), actions, rewards and the
    policy's per-decision statistics (``policy.last_decision()``); on a partially
    observed task also the observations (one per state, None after a terminal step) and
    the beliefs (``policy.belief()`` right after each ``act``: the belief it acted on,
    when it gives one).

    A task or policy that breaks its contract (an action that is not an integer in
    ``0 .. n_actions - 1``, a ``step`` result that is not ``(state, reward, terminal)``,
    an unexpected exception) raises a :class:`~famsec_core.errors.PluginError` naming
    the task, or the ``solver`` whose policy it is.
    """
    how = _Plan.of(task, max_steps, solver, acts_on, begin)
    builder = EpisodeTableBuilder()
    for k, seed_seq in enumerate(seeds):
        total, disc, steps, outcome, traces = _simulate_episode(task, policy, seed_seq,
                                                                how, record, solver)
        builder.add(total, disc, steps, outcome, index=start + k, **traces)
    return builder.build()


class _Plan:
    """How the episodes of one call run: the step budget, the start, what the policy sees."""

    __slots__ = ("begin", "max_steps", "observed", "true_state")

    def __init__(self, max_steps: int, begin: EpisodeStart | None, observed: bool,
                 true_state: bool) -> None:
        self.max_steps = max_steps
        self.begin = begin
        self.observed = observed
        self.true_state = true_state

    @classmethod
    def of(cls, task: Task, max_steps: int, solver: Solver | None, acts_on: str | None,
           begin: EpisodeStart | None) -> _Plan:
        if acts_on is None:
            acts_on = solver.acts_on if solver is not None else "observation"
        if acts_on not in ACTS_ON:
            raise ParameterError(f"acts_on {acts_on!r} is not one of {', '.join(ACTS_ON)}")
        if begin is not None:
            if not isinstance(begin, EpisodeStart):
                raise ParameterError(f"episode start {begin!r} must be a famsec EpisodeStart")
            if begin.steps >= max_steps:
                raise ParameterError(f"episode start steps {begin.steps} leaves no step of "
                                     f"max_steps {max_steps}; expected steps < max_steps")
            max_steps -= begin.steps
        return cls(max_steps, begin, not task.fully_observed, acts_on == "true-state")


def _simulate_episode(task: Task, policy: Policy, seed_seq: np.random.SeedSequence,
                      how: _Plan, record: bool, solver: Solver | None
                      ) -> tuple[float, float, int, str, dict[str, Any]]:
    """One episode: (reward, discounted return, steps, outcome, trace columns)."""
    streams = episode_streams(seed_seq)
    env_rng, policy_rng, world_rng = streams.environment, streams.policy, streams.world
    observed, true_state, begin = how.observed, how.true_state, how.begin
    max_steps = how.max_steps
    phase = _RESET
    state: Any = None
    try:
        policy.reset()
        n_actions, gamma = task.n_actions, task.discount
        if begin is None:
            phase = _INITIAL
            state = task.sample_initial_state(world_rng)
        else:
            state = begin.state
            if begin.belief is not None:
                phase = _START
                policy.start(begin.belief)
        obs: Any = state
        if observed:
            phase = _INITIAL_OBS
            obs = task.initial_observation(state)
        phase = _IS_TERMINAL
        terminal = task.is_terminal(state)
        total = disc = 0.0
        weight = 1.0
        steps = 0
        states: list[Any] = [state]
        observations: list[Any] = [obs]
        actions: list[int] = []
        rewards: list[float] = []
        decisions: list[Mapping[str, Any] | None] = []
        beliefs: list[Any] = []
        while not terminal and steps < max_steps:
            phase = _ACT
            action = policy.act(state if true_state else obs, policy_rng)
            if not (isinstance(action, _ACTION_TYPES) and 0 <= action < n_actions):
                shown = "state" if true_state or not observed else "observation"
                raise contracts.broken(
                    solver or policy, f"its policy ({type(policy).__name__}) chose action "
                    f"{action!r} on {shown} {(state if true_state else obs)!r}; "
                    f"{task.label()} has the integer actions 0..{n_actions - 1}")
            if record:
                phase = _DECISION
                decisions.append(policy.last_decision())
                phase = _BELIEF
                belief = policy.belief()
                beliefs.append(None if belief is None else
                               tuple(np.asarray(belief, dtype=np.float64).ravel().tolist()))
            phase = _STEP
            next_state, reward, terminal = task.step(state, action, env_rng)
            if observed:
                if terminal:
                    obs = None
                else:
                    phase = _OBSERVE
                    obs = task.observe(state, action, next_state, world_rng)
            else:
                obs = next_state
            state = next_state
            reward = float(reward)
            total += reward
            disc += weight * reward
            weight *= gamma
            steps += 1
            if record:
                states.append(state)
                observations.append(obs)
                actions.append(int(action))
                rewards.append(reward)
        phase = _OUTCOME
        outcome = task.outcome(state, steps if begin is None else begin.steps + steps)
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
    traces: dict[str, Any] = {"states": tuple(states), "actions": tuple(actions),
                              "rewards": tuple(rewards), "decisions": decided}
    if observed:
        traces["observations"] = tuple(observations)
    if any(b is not None for b in beliefs):
        traces["beliefs"] = tuple(beliefs)
    return total, disc, steps, outcome, traces
