"""What a POMCP policy believes between decisions, and how a simulation draws its root.

Each tracker keeps the agent's belief from the observations it receives (``start`` at the
first decision of an episode, then ``update`` with the previous action and the new
observation) and draws a simulation's root state with :meth:`BeliefTracker.sample_root`,
exactly one ``rng.random()`` (except the particle tracker's own rejection draws, made in
``update``):

- :class:`PointTracker` -- a fully observed task: the observation is the state;
- :class:`TabularTracker` -- a task with a tabular export and a
  :class:`~famsec_core.tabular_observations.TabularObservationModel`: the exact belief
  (:class:`famsec_core.beliefs.tabular.TabularBeliefFilter`), the root drawn by the inverse
  CDF over the states in index order;
- :class:`ParticleTracker` -- any other partially observed task, through the Task API
  only: particles refreshed by rejection (simulate a particle with ``step`` and keep the
  next state if ``observe`` returns the observation received).
"""

from __future__ import annotations

import abc
from collections.abc import Hashable
from typing import Any

import numpy as np

from famsec_core import TabularMDP, Task
from famsec_core.beliefs.tabular import TabularBeliefFilter, belief_entropy
from famsec_core.tabular import sample_row
from famsec_core.tabular_observations import TabularObservationModel

__all__ = ["BeliefTracker", "PointTracker", "TabularTracker", "ParticleTracker",
           "initial_classes"]


class BeliefTracker(abc.ABC):
    """The agent's belief over the hidden state, updated from what it observes."""

    @abc.abstractmethod
    def start(self, observation: Hashable, rng: np.random.Generator) -> None:
        """The belief at the first decision, given the initial observation."""

    @abc.abstractmethod
    def update(self, action: int, observation: Hashable, rng: np.random.Generator) -> None:
        """The belief after ``action`` and the ``observation`` that followed it."""

    @abc.abstractmethod
    def sample_root(self, rng: np.random.Generator) -> Hashable:
        """A simulation's root state drawn from the belief (one ``rng.random()``)."""

    def set(self, belief: Any) -> None:
        """Start from a given belief (``Policy.start``)."""
        raise NotImplementedError(f"{type(self).__name__} cannot start from a given belief")

    def array(self) -> np.ndarray | None:
        """The belief as one probability per tabular state, if it is one."""
        return None

    def entropy(self) -> float:
        """The belief's entropy in nats."""
        return 0.0


class PointTracker(BeliefTracker):
    """A fully observed task: the belief is the observed state."""

    def __init__(self) -> None:
        self.state: Hashable = None

    def start(self, observation: Hashable, rng: np.random.Generator) -> None:
        self.state = observation

    def update(self, action: int, observation: Hashable, rng: np.random.Generator) -> None:
        self.state = observation

    def sample_root(self, rng: np.random.Generator) -> Hashable:
        rng.random()
        return self.state


def initial_classes(task: Task, mdp: TabularMDP) -> tuple[np.ndarray, list[Hashable]]:
    """Per state index, the class of its initial observation (equal observations, equal
    class), and the distinct observations by class."""
    values: list[Hashable] = []
    out = np.empty(mdp.n_states, dtype=np.int64)
    for s in range(mdp.n_states):
        obs = task.initial_observation(mdp.decode(s))  # type: ignore[attr-defined]
        for k, v in enumerate(values):
            if v == obs:
                out[s] = k
                break
        else:
            out[s] = len(values)
            values.append(obs)
    return out, values


class TabularTracker(BeliefTracker):
    """The exact belief of a tabular task seen through a TabularObservationModel."""

    def __init__(self, task: Task, mdp: TabularMDP, model: TabularObservationModel) -> None:
        self.mdp, self.model = mdp, model
        self.filter = TabularBeliefFilter(mdp, model)
        self.classes, self.initial = initial_classes(task, mdp)
        self.belief = self.filter.prior

    def start(self, observation: Hashable, rng: np.random.Generator) -> None:
        matches = [k for k, v in enumerate(self.initial) if v == observation]
        allowed = np.isin(self.classes, matches)
        self.belief = self.filter.start(allowed)

    def update(self, action: int, observation: Hashable, rng: np.random.Generator) -> None:
        self.belief = self.filter.update(self.belief, action,
                                         self.model.index(observation)).belief

    def set(self, belief: Any) -> None:
        self.belief = self.filter.check_belief(belief)

    def sample_root(self, rng: np.random.Generator) -> Hashable:
        return self.mdp.decode(sample_row(self.belief.tolist(), rng.random()))

    def array(self) -> np.ndarray:
        return self.belief

    def entropy(self) -> float:
        return belief_entropy(self.belief)


class ParticleTracker(BeliefTracker):
    """Particles over any simulator, refreshed by rejection through the Task API.

    Start: draw ``sample_initial_state`` until ``n`` particles have the initial
    observation received. Update after ``(a, o)``: pick a particle uniformly
    (``int(random() * n)``), step it by ``a`` and keep the next state when ``observe``
    returns ``o``, until ``n`` are kept. At most ``100 n`` tries; if none is kept the
    particles are the plain predictions (particle deprivation: the observation is
    unexplained). Every draw comes from the policy's stream.
    """

    def __init__(self, task: Task, n_particles: int) -> None:
        self.task, self.n = task, int(n_particles)
        self.particles: list[Hashable] = []
        self.deprived = 0

    def start(self, observation: Hashable, rng: np.random.Generator) -> None:
        task, kept, tries = self.task, [], 0
        while len(kept) < self.n and tries < 100 * self.n:
            tries += 1
            s = task.sample_initial_state(rng)
            if task.initial_observation(s) == observation:  # type: ignore[attr-defined]
                kept.append(s)
        if not kept:
            kept = [task.sample_initial_state(rng) for _ in range(self.n)]
            self.deprived += 1
        self.particles = kept

    def _pick(self, rng: np.random.Generator) -> Hashable:
        i = int(rng.random() * len(self.particles))
        return self.particles[min(i, len(self.particles) - 1)]

    def update(self, action: int, observation: Hashable, rng: np.random.Generator) -> None:
        task, kept, predicted, tries = self.task, [], [], 0
        while len(kept) < self.n and tries < 100 * self.n:
            tries += 1
            s = self._pick(rng)
            s2, _r, terminal = task.step(s, action, rng)
            if terminal:
                continue
            if len(predicted) < self.n:
                predicted.append(s2)
            if task.observe(s, action, s2, rng) == observation:  # type: ignore[attr-defined]
                kept.append(s2)
        if not kept:
            self.deprived += 1
            kept = predicted or list(self.particles)
        self.particles = kept

    def set(self, belief: Any) -> None:
        self.particles = list(belief)

    def sample_root(self, rng: np.random.Generator) -> Hashable:
        return self._pick(rng)

    def entropy(self) -> float:
        """The entropy of the particles' empirical distribution (nats)."""
        counts: dict[Hashable, int] = {}
        for p in self.particles:
            counts[p] = counts.get(p, 0) + 1
        n = len(self.particles)
        return belief_entropy(np.array([c / n for c in counts.values()]))
