"""Small partially observable tasks for the POMCP tests, and the contract's episode loop."""

from __future__ import annotations

from collections.abc import Hashable
from types import SimpleNamespace
from typing import Any, ClassVar

import numpy as np
import pytest

from famsec_core import EpisodeRecord, Param, ParamSpec, Policy, TabularMDP, Task
from famsec_core.tabular import sample_row
from famsec_core.tabular_observations import TabularObservationModel


def random_pomdp(seed: int, n_states: int, n_actions: int, n_obs: int
                 ) -> tuple[TabularMDP, TabularObservationModel]:
    """A random sparse POMDP: rows of 1-3 successors, one terminal state (not state 0),
    a random initial distribution and observation model (some entries exactly 0)."""
    rng = np.random.default_rng(seed)
    terminal = np.zeros(n_states, dtype=bool)
    terminal[int(rng.integers(1, n_states))] = True
    ptr, nxt, prob, rew = [0], [], [], []
    for s in range(n_states):
        for _a in range(n_actions):
            if terminal[s]:
                row = [(s, 1.0, 0.0)]
            else:
                k = int(rng.integers(1, 4))
                targets = rng.choice(n_states, size=min(k, n_states), replace=False)
                p = rng.dirichlet(np.ones(len(targets)))
                r = rng.choice([-10.0, -1.0, 0.0, 2.0, 20.0], size=len(targets))
                row = list(zip(targets.tolist(), p.tolist(), r.tolist()))
            for s2, pp, rr in row:
                nxt.append(s2)
                prob.append(pp)
                rew.append(rr)
            ptr.append(len(nxt))
    init = rng.dirichlet(np.ones(n_states)) * ~terminal
    init /= init.sum()
    probs = rng.dirichlet(np.ones(n_obs), size=(n_actions, n_states))
    probs[rng.random(probs.shape) < 0.2] = 0.0
    probs[..., 0] += 1e-3
    probs /= probs.sum(axis=2, keepdims=True)
    mdp = TabularMDP(n_states=n_states, n_actions=n_actions, row_ptr=ptr, next_state=nxt,
                     prob=prob, reward=rew, terminal=terminal,
                     initial_state=int(np.flatnonzero(init > 0)[0]), discount=0.9,
                     decode=lambda i: ("s", int(i)), encode=lambda st: int(st[1]),
                     initial_distribution=init)
    return mdp, TabularObservationModel(probs, tuple(f"o{k}" for k in range(n_obs)))


class PomdpTask(Task):
    """A tabular POMDP whose ``step`` and ``observe`` draw by the tabular conventions."""

    name = "test-pomdp"
    summary = "random tabular POMDP for tests"
    params = ParamSpec((
        Param("spec", object, None, "(seed, n_states, n_actions, n_obs)"),
        Param("horizon", int, 12, "max_steps", low=1),
        Param("exported", bool, True, "whether tabular() and tabular_observations() "
              "return the model"),
    ))
    fully_observed: ClassVar[bool] = False

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._mdp, self._obs = random_pomdp(*self.options["spec"])

    @property
    def n_actions(self) -> int:
        return self._mdp.n_actions

    @property
    def discount(self) -> float:
        return self._mdp.discount

    @property
    def max_steps(self) -> int:
        return self.options["horizon"]

    def initial_state(self) -> Hashable:
        return self._mdp.decode(self._mdp.initial_state)

    def sample_initial_state(self, rng: np.random.Generator) -> Hashable:
        return self._mdp.decode(self._mdp.sample_initial(rng))

    def step(self, state: Hashable, action: int, rng: np.random.Generator
             ) -> tuple[Hashable, float, bool]:
        ns, p, r = self._mdp.row(self._mdp.encode(state), action)
        j = sample_row(p.tolist(), rng.random())
        nxt = int(ns[j])
        return self._mdp.decode(nxt), float(r[j]), bool(self._mdp.terminal[nxt])

    def is_terminal(self, state: Hashable) -> bool:
        return bool(self._mdp.terminal[self._mdp.encode(state)])

    def initial_observation(self, state: Hashable) -> Hashable:
        return "parity", self._mdp.encode(state) % 2  # tells the start's parity

    def observe(self, state: Hashable, action: int, next_state: Hashable,
                rng: np.random.Generator) -> Hashable:
        o = self._obs.sample(int(action), self._mdp.encode(next_state), rng)
        return self._obs.label(o)

    def tabular(self) -> TabularMDP | None:
        return self._mdp if self.options["exported"] else None

    def tabular_observations(self) -> TabularObservationModel | None:
        return self._obs if self.options["exported"] else None


def pomdp_task(seed: int, n_states: int = 5, n_actions: int = 3, n_obs: int = 3,
               horizon: int = 12, exported: bool = True) -> PomdpTask:
    return PomdpTask(spec=(seed, n_states, n_actions, n_obs), horizon=horizon,
                     exported=exported)


def observed_episode(task: Task, policy: Policy, seed_seq: np.random.SeedSequence,
                     index: int, max_steps: int) -> EpisodeRecord:
    """The contract's Python episode loop: the start from the world stream, the policy
    acting on observations (policy stream), steps from the environment stream and the
    observation of a step that did not end the episode from the world stream."""
    from famsec_core.seeding import episode_streams

    streams = episode_streams(seed_seq)
    policy.reset()
    s = task.sample_initial_state(streams.world)
    obs = task.initial_observation(s)  # type: ignore[attr-defined]
    states, actions, rewards, decisions = [s], [], [], []
    total, discounted, disc, steps = 0.0, 0.0, 1.0, 0
    terminal = task.is_terminal(s)
    while steps < max_steps and not terminal:
        a = policy.act(obs, streams.policy)
        decisions.append(policy.last_decision())
        s2, r, terminal = task.step(s, a, streams.environment)
        if not terminal:
            obs = task.observe(s, a, s2, streams.world)  # type: ignore[attr-defined]
        s = s2
        states.append(s)
        actions.append(a)
        rewards.append(r)
        total += r
        discounted += disc * r
        disc *= task.discount
        steps += 1
    return EpisodeRecord(index=index, reward=total, discounted_return=discounted,
                         steps=steps, outcome=task.outcome(s, steps), states=tuple(states),
                         actions=tuple(actions), rewards=tuple(rewards),
                         decisions=tuple(dict(d) for d in decisions))


@pytest.fixture(scope="session")
def tasks() -> SimpleNamespace:
    """The helpers above, for test modules (conftest is not importable by name)."""
    return SimpleNamespace(pomdp=pomdp_task, episode=observed_episode)
