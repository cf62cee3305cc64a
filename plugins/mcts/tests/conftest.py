"""Small tasks for the MCTS tests: explicit finite MDPs with and without a tabular export."""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from famsec_core import EpisodeRecord, Param, ParamSpec, Policy, TabularMDP, Task
from famsec_core.tabular import sample_row

#: rows[(s, a)] = [(next_state, prob, reward), ...]
Rows = Mapping[tuple[int, int], Sequence[tuple[int, float, float]]]


def build_mdp(n_states: int, n_actions: int, rows: Rows, terminal: Sequence[int],
              initial: int = 0, discount: float = 0.9) -> TabularMDP:
    """A TabularMDP from explicit rows; terminal states absorb, missing rows self-loop."""
    term = np.zeros(n_states, dtype=bool)
    term[list(terminal)] = True
    ptr, nxt, prob, rew = [0], [], [], []
    for s in range(n_states):
        for a in range(n_actions):
            row = [(s, 1.0, 0.0)] if term[s] else rows.get((s, a), [(s, 1.0, 0.0)])
            for s2, p, r in row:
                nxt.append(s2)
                prob.append(p)
                rew.append(r)
            ptr.append(len(nxt))
    return TabularMDP(n_states=n_states, n_actions=n_actions, row_ptr=ptr, next_state=nxt,
                      prob=prob, reward=rew, terminal=term, initial_state=initial,
                      discount=discount, decode=lambda i: ("s", int(i)),
                      encode=lambda st: int(st[1]))


def random_rows(seed: int, n_states: int, n_actions: int, max_branch: int = 3,
                n_terminal: int = 2) -> tuple[Rows, list[int]]:
    """Random sparse rows (no self-loop at state 0) with a few terminal states."""
    rng = np.random.default_rng(seed)
    terminal = sorted(rng.choice(np.arange(1, n_states), size=n_terminal, replace=False)
                      .tolist())
    rows: dict[tuple[int, int], list[tuple[int, float, float]]] = {}
    for s in range(n_states):
        for a in range(n_actions):
            k = int(rng.integers(1, max_branch + 1))
            choices = [x for x in range(n_states) if s != 0 or x != 0]
            targets = rng.choice(choices, size=min(k, len(choices)), replace=False)
            p = rng.dirichlet(np.ones(len(targets)))
            r = rng.choice([-100.0, -10.0, 0.0, 5.0, 50.0], size=len(targets))
            rows[(s, a)] = [(int(t), float(pp), float(rr)) for t, pp, rr in zip(targets, p, r)]
    return rows, terminal


class TableTask(Task):
    """A task given by an explicit finite MDP; ``step`` samples like the tabular row."""

    name = "test-table"
    summary = "explicit finite MDP for tests"
    params = ParamSpec((
        Param("spec", object, None, "(n_states, n_actions, rows, terminal, initial, discount)"),
        Param("horizon", int, 20, "max_steps", low=1),
    ))

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._mdp = build_mdp(*self.options["spec"])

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

    def step(self, state: Hashable, action: int, rng: np.random.Generator
             ) -> tuple[Hashable, float, bool]:
        ns, p, r = self._mdp.row(self._mdp.encode(state), action)
        j = sample_row(p, rng.random())
        nxt = int(ns[j])
        return self._mdp.decode(nxt), float(r[j]), bool(self._mdp.terminal[nxt])

    def is_terminal(self, state: Hashable) -> bool:
        return bool(self._mdp.terminal[self._mdp.encode(state)])

    def tabular(self) -> TabularMDP | None:
        return self._mdp


class GenerativeTask(TableTask):
    """The same MDP without a tabular export (only the generative ``step``)."""

    name = "test-generative"

    def tabular(self) -> TabularMDP | None:
        return None


def table_task(n_states: int, n_actions: int, rows: Rows, terminal: Sequence[int],
               initial: int = 0, discount: float = 0.9, horizon: int = 20,
               generative: bool = False) -> TableTask:
    cls = GenerativeTask if generative else TableTask
    return cls(spec=(n_states, n_actions, rows, tuple(terminal), initial, discount),
               horizon=horizon)


def random_task(seed: int, n_states: int = 8, n_actions: int = 3, generative: bool = False,
                **kw: Any) -> TableTask:
    rows, terminal = random_rows(seed, n_states, n_actions)
    return table_task(n_states, n_actions, rows, terminal, generative=generative, **kw)


def python_episode(task: Task, policy: Policy, seed: Any, index: int, max_steps: int
                   ) -> EpisodeRecord:
    """The engine's Python episode loop (decision, then environment step, one stream)."""
    rng = np.random.default_rng(seed)
    policy.reset()
    s = task.initial_state()
    states, actions, rewards, decisions = [s], [], [], []
    total, discounted, disc, steps = 0.0, 0.0, 1.0, 0
    while steps < max_steps and not task.is_terminal(s):
        a = policy.act(s, rng)
        decisions.append(policy.last_decision())
        s, r, _ = task.step(s, a, rng)
        states.append(s)
        actions.append(a)
        rewards.append(r)
        total += r
        discounted += disc * r
        disc *= task.discount
        steps += 1
    return EpisodeRecord(index=index, reward=total, discounted_return=discounted, steps=steps,
                         outcome=task.outcome(s, steps), states=tuple(states),
                         actions=tuple(actions), rewards=tuple(rewards),
                         decisions=tuple(decisions))


@pytest.fixture(scope="session")
def tasks() -> SimpleNamespace:
    """The helpers above, for test modules (conftest is not importable by name)."""
    return SimpleNamespace(table=table_task, random=random_task, episode=python_episode,
                           build_mdp=build_mdp)


@pytest.fixture
def bandit() -> TableTask:
    """State 0: action 0 -> terminal 1 with reward 1, action 1 -> terminal 2 with reward 5."""
    rows = {(0, 0): [(1, 1.0, 1.0)], (0, 1): [(2, 1.0, 5.0)]}
    return table_task(3, 2, rows, terminal=[1, 2])
