"""Epsilon-greedy on known expected rewards: a trivial solver for any tabular task.

``solve`` reads the task's tabular export and picks, in every state, the action with the
highest expected immediate reward R(s, a) (ties to the lowest action). With probability
``epsilon`` it explores instead, uniformly over the actions.

Randomness: a decision with ``epsilon > 0`` draws one ``rng.random()`` value ``u``;
``u < epsilon`` explores with action ``floor(u / epsilon * n_actions)`` (given
``u < epsilon``, ``u / epsilon`` is uniform on [0, 1)). With ``epsilon = 0`` a decision
draws nothing.

The episode-batch extension point: for the bandit, whose every step draws a fixed number
of uniforms, :meth:`EpsilonGreedySolver.run_episodes` draws each episode's uniforms in
one call and plays it with array operations. It consumes the same streams as stepping
the policy in Python (the episode's policy stream for the decisions, its environment
stream for the arms' outcomes, :func:`famsec_core.seeding.episode_streams`), so both
paths give identical episodes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from famsec_core import (
    EpisodeRecord,
    Param,
    ParameterError,
    ParamSpec,
    Policy,
    Solver,
    Task,
    require_support,
)
from famsec_core.seeding import episode_streams

from .task import BanditTask

__all__ = ["EpsilonGreedySolver", "EpsilonGreedyPolicy"]


class EpsilonGreedyPolicy(Policy):
    """Greedy action per state index, exploring with probability ``epsilon``."""

    def __init__(self, task: Task, greedy: np.ndarray, epsilon: float) -> None:
        self._encode = task.tabular().encode  # type: ignore[union-attr]
        self.greedy = greedy
        self.epsilon = epsilon
        self.n_actions = task.n_actions
        self._last: dict[str, Any] | None = None

    def act(self, state: Any, rng: np.random.Generator) -> int:
        explored = False
        if self.epsilon > 0:
            u = rng.random()
            if u < self.epsilon:
                explored = True
                action = min(int(u / self.epsilon * self.n_actions), self.n_actions - 1)
        if not explored:
            action = int(self.greedy[self._encode(state)])
        self._last = {"explored": explored, "action": action}
        return action

    def reset(self) -> None:
        self._last = None

    def last_decision(self) -> Mapping[str, Any] | None:
        return self._last

    def info(self) -> Mapping[str, Any]:
        return {"epsilon": self.epsilon, "greedy_at_start": int(self.greedy[0])}


class EpsilonGreedySolver(Solver):
    """Epsilon-greedy on the expected immediate reward of a tabular task."""

    name = "epsilon-greedy"
    summary = "greedy on the expected immediate reward (tabular tasks), exploring with " \
              "probability epsilon"
    #: 2: decisions draw from the episode's policy stream (episodes differ from 1).
    version = "2"
    params = ParamSpec((
        Param("epsilon", float, 0.0, "probability of a uniformly random action", low=0.0,
              high=1.0),
    ))

    def supports(self, task: Task) -> bool:
        return task.tabular() is not None

    def refusal(self, task: Task) -> str | None:
        if task.tabular() is None:
            return (f"{self.label()} needs a task with a tabular export; {task.label()} has "
                    "none")
        return None

    def solve(self, task: Task, seed: int) -> Policy:
        require_support(self, task)
        mdp = task.tabular()
        if mdp is None:
            raise ParameterError(f"{self.label()} needs a task with a tabular export; "
                                 f"{task.label()} has none")
        greedy = np.argmax(mdp.expected_reward(), axis=1)  # first maximum: lowest action
        return EpsilonGreedyPolicy(task, greedy, self.options["epsilon"])

    def run_episodes(self, task: Task, seeds: Sequence[np.random.SeedSequence],
                     max_steps: int, record: bool) -> Sequence[EpisodeRecord] | None:
        if not isinstance(task, BanditTask):
            return None  # the engine steps the policy in Python
        eps = self.options["epsilon"]
        k = task.n_actions
        greedy = int(np.argmax([task.expected_reward(a) for a in range(k)]))
        probs = np.asarray(task.probs)
        win, loss = task.options["win"], task.options["loss"]
        steps = min(task.max_steps, max_steps)
        weights = np.cumprod(np.r_[1.0, np.full(max(steps - 1, 0), task.discount)])
        out = []
        for i, ss in enumerate(seeds):
            streams = episode_streams(ss)
            u_env = streams.environment.random(steps)
            if eps > 0:
                u = streams.policy.random(steps)
                explore = u < eps
                random_arm = np.minimum((u / eps * k).astype(np.int64), k - 1)
                actions = np.where(explore, random_arm, greedy)
            else:
                explore = np.zeros(steps, bool)
                actions = np.full(steps, greedy)
            rewards = np.where(u_env < probs[actions], win, loss)
            # cumsum adds left to right, as the Python path does, so totals match exactly
            total = float(np.cumsum(rewards)[-1]) if steps else 0.0
            disc = float(np.cumsum(weights * rewards)[-1]) if steps else 0.0
            outcome = task.outcome(steps, steps)
            if not record:
                out.append(EpisodeRecord(i, total, disc, steps, outcome))
                continue
            decisions = tuple({"explored": bool(e), "action": int(a)}
                              for e, a in zip(explore, actions, strict=True))
            out.append(EpisodeRecord(i, total, disc, steps, outcome,
                                     states=tuple(range(steps + 1)),
                                     actions=tuple(int(a) for a in actions),
                                     rewards=tuple(float(r) for r in rewards),
                                     decisions=decisions))
        return out
