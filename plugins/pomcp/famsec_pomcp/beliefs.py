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
- :class:`SensorTracker` -- a factored tabular task with a sensor field over its
  uncontrolled part (the escort with sensors): the exact belief over the hidden part
  (:class:`famsec_core.beliefs.ExactBeliefFilter`), the root's hidden node drawn by the
  inverse CDF in node order, the observed part from the observation;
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
from famsec_core.beliefs import ExactBeliefFilter
from famsec_core.beliefs.tabular import TabularBeliefFilter, belief_entropy
from famsec_core.tabular import sample_row
from famsec_core.tabular_observations import TabularObservationModel

__all__ = ["BeliefTracker", "PointTracker", "TabularTracker", "SensorTracker",
           "ParticleTracker", "initial_classes", "agent_prior", "sensor_field"]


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

    def resume(self, observation: Hashable) -> None:  # noqa: B027 - optional hook
        """The first observation after :meth:`set` (the belief is kept as given)."""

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


def agent_prior(mdp: TabularMDP) -> np.ndarray:
    """The agent's prior over states: the export's ``agent_prior``, else its initial
    distribution, else its fixed initial state."""
    prior = getattr(mdp, "agent_prior", None)
    if prior is None:
        prior = mdp.initial_distribution
    if prior is None:
        prior = np.zeros(mdp.n_states)
        prior[mdp.initial_state] = 1.0
    return np.ascontiguousarray(prior, dtype=np.float64)


def sensor_field(mdp: TabularMDP) -> bool:
    """Whether the export is a factored task with a sensor field the kernels can code:
    an observation's code ``u' * 2**K + bits`` must fit in 63 bits."""
    from famsec_core.observation_model import SensorObservationModel
    from famsec_core.tabular import FactoredLayout

    model = getattr(mdp, "observation_model", None)
    layout = mdp.factored
    if not isinstance(model, SensorObservationModel) or not isinstance(layout,
                                                                       FactoredLayout):
        return False
    return model.n_sensors + int(layout.n_controlled).bit_length() <= 62


class SensorTracker(BeliefTracker):
    """The exact belief over the hidden part of a factored task with a sensor field.

    Observations are ``(u, bits)`` with ``u`` the observed part as the task names it and
    ``bits`` None at the start; the start belief is the agent's prior at the observed
    ``u`` (its block of states ``u * N + p``), zero where ``(u, p)`` is terminal,
    normalised in node order (uniform over the non-terminal ``p`` if it has no mass).
    """

    def __init__(self, task: Task, mdp: TabularMDP) -> None:
        from famsec_core.tabular import FactoredLayout

        layout, sensors = mdp.factored, mdp.observation_model
        assert isinstance(layout, FactoredLayout) and sensors is not None
        self.mdp, self.layout = mdp, layout
        self.n = layout.n_uncontrolled
        self.filter = ExactBeliefFilter(layout, sensors)
        self.prior = agent_prior(mdp)
        self._hidden0 = mdp.decode(0)[1]  # type: ignore[index]
        self.u = -1
        self.belief = np.zeros(self.n)

    def _controlled(self, u: Hashable) -> int:
        return int(self.mdp.encode((u, self._hidden0))) // self.n

    def start(self, observation: Hashable, rng: np.random.Generator) -> None:
        from famsec_core.beliefs.exact_numba import start_block_kernel

        u_obs, _bits = observation  # type: ignore[misc]
        self.u = self._controlled(u_obs)
        out = np.empty(self.n)
        start_block_kernel(self.prior, self.u, self.n, self.mdp.terminal, out)
        self.belief = out

    def update(self, action: int, observation: Hashable, rng: np.random.Generator) -> None:
        u_obs, bits = observation  # type: ignore[misc]
        u2 = self._controlled(u_obs)
        self.belief = self.filter.update(self.belief, self.u, u2, bits).belief
        self.u = u2

    def set(self, belief: Any) -> None:
        self.belief = self.filter.check_belief(belief).copy()
        self.u = -2  # the observed part comes with the first observation

    def resume(self, observation: Hashable) -> None:
        """With a given belief, the first observation names the observed part only."""
        self.u = self._controlled(observation[0])  # type: ignore[index]

    def sample_root(self, rng: np.random.Generator) -> Hashable:
        p = sample_row(self.belief.tolist(), rng.random())
        return self.mdp.decode(self.u * self.n + p)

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
