"""Small solvers for tests: a constant action, and epsilon-greedy with a batch path.

:class:`EpsilonSolver` with ``batch=True`` simulates whole episodes of any task with a
tabular export itself (:meth:`Solver.run_episodes`), drawing exactly what stepping its
policy in Python draws (its start from the world stream, its exploration from the policy
stream, its transitions from the environment stream), so it exercises the engine's batch
path; ``epsilon=1`` is the uniformly random policy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..components import Policy, Solver, Task
from ..errors import ParameterError
from ..params import Param, ParamSpec
from ..seeding import episode_streams
from ..tabular import sample_row
from ..values import EpisodeRecord

__all__ = ["ConstantPolicy", "ConstantSolver", "EpsilonPolicy", "EpsilonSolver"]


def _check_action(solver: Solver, action: int, task: Task) -> None:
    if action >= task.n_actions:
        raise ParameterError(f"{solver.label()} parameter 'action': got {action}; "
                             f"{task.label()} has actions 0..{task.n_actions - 1}")


class ConstantPolicy(Policy):
    """Always ``action``; draws nothing."""

    def __init__(self, action: int) -> None:
        self.action = action

    def act(self, state: Any, rng: np.random.Generator) -> int:
        return self.action


class ConstantSolver(Solver):
    """Takes the same action in every state."""

    name = "toy-constant"
    summary = "the same action in every state (a toy solver for tests)"
    params = ParamSpec((Param("action", int, 0, "the action to take", low=0, high=1_000_000),))

    def supports(self, task: Task) -> bool:
        return self.options["action"] < task.n_actions

    def solve(self, task: Task, seed: int) -> Policy:
        _check_action(self, self.options["action"], task)
        return ConstantPolicy(self.options["action"])


class EpsilonPolicy(Policy):
    """``action``, or with probability ``epsilon`` a uniformly random one.

    A decision with ``epsilon > 0`` draws one ``u = rng.random()``; ``u < epsilon``
    explores with ``min(int(u / epsilon * n_actions), n_actions - 1)``. ``epsilon = 0``
    draws nothing.
    """

    def __init__(self, n_actions: int, action: int, epsilon: float) -> None:
        self.n_actions, self.action, self.epsilon = n_actions, action, epsilon
        self._last: dict[str, Any] | None = None

    def decide(self, u: float | None) -> tuple[int, bool]:
        """(action, explored) for the draw ``u`` (None when ``epsilon`` is 0)."""
        if u is not None and u < self.epsilon:
            return min(int(u / self.epsilon * self.n_actions), self.n_actions - 1), True
        return self.action, False

    def act(self, state: Any, rng: np.random.Generator) -> int:
        a, explored = self.decide(rng.random() if self.epsilon > 0 else None)
        self._last = {"explored": explored, "action": a}
        return a

    def reset(self) -> None:
        self._last = None

    def last_decision(self) -> Mapping[str, Any] | None:
        return self._last

    def info(self) -> Mapping[str, Any]:
        return {"epsilon": self.epsilon, "action": self.action}


class EpsilonSolver(Solver):
    """Epsilon-greedy towards a fixed action; ``batch=True`` runs tabular tasks itself."""

    name = "toy-epsilon"
    summary = "a fixed action, exploring with probability epsilon (a toy solver for tests)"
    params = ParamSpec((
        Param("epsilon", float, 0.2, "probability of a uniformly random action", low=0.0,
              high=1.0),
        Param("action", int, 0, "the action taken when not exploring", low=0,
              high=1_000_000),
        Param("batch", bool, False, "simulate tabular tasks in run_episodes"),
    ))
    #: 2: draws from the per-episode streams (environment, world, policy).
    version = "2"

    def supports(self, task: Task) -> bool:
        return self.options["action"] < task.n_actions

    def solve(self, task: Task, seed: int) -> Policy:
        _check_action(self, self.options["action"], task)
        return EpsilonPolicy(task.n_actions, self.options["action"], self.options["epsilon"])

    def run_episodes(self, task: Task, seeds: Sequence[np.random.SeedSequence],
                     max_steps: int, record: bool) -> Sequence[EpisodeRecord] | None:
        mdp = task.tabular() if self.options["batch"] else None
        if mdp is None:
            return None
        policy = EpsilonPolicy(task.n_actions, self.options["action"], self.options["epsilon"])
        explore = policy.epsilon > 0
        out = []
        for i, seq in enumerate(seeds):
            streams = episode_streams(seq)
            s = mdp.sample_initial(streams.world)
            total = disc = 0.0
            weight, steps = 1.0, 0
            states, actions, rewards, decisions = [mdp.decode(s)], [], [], []
            while not mdp.terminal[s] and steps < max_steps:
                a, explored = policy.decide(streams.policy.random() if explore else None)
                ns, p, r = mdp.row(s, a)
                j = sample_row(p, streams.environment.random())
                s, reward = int(ns[j]), float(r[j])
                total += reward
                disc += weight * reward
                weight *= task.discount
                steps += 1
                states.append(mdp.decode(s))
                actions.append(a)
                rewards.append(reward)
                decisions.append({"explored": explored, "action": a})
            outcome = task.outcome(mdp.decode(s), steps)
            if record:
                out.append(EpisodeRecord(i, total, disc, steps, outcome, tuple(states),
                                         tuple(actions), tuple(rewards),
                                         tuple(decisions) if decisions else None))
            else:
                out.append(EpisodeRecord(i, total, disc, steps, outcome))
        return out
