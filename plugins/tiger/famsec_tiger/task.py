"""The Tiger POMDP (Kaelbling, Littman and Cassandra 1998) as a famsec task.

Two doors; a tiger behind one of them (the hidden state: ``"tiger-left"`` or
``"tiger-right"``, indices 0 and 1), a treasure behind the other. Actions: 0 listen, 1 open
the left door, 2 open the right door.

- listen: reward ``rwd_listen`` (-1); the tiger stays; the agent hears the tiger's side
  correctly with probability ``accuracy`` (0.85) -- ``"hear-left"`` or ``"hear-right"``;
- open a door: reward ``rwd_tiger`` (-100) if the tiger is behind it, else
  ``rwd_treasure`` (+10); the problem resets, the tiger behind each door with probability
  0.5, and what the agent hears after opening is uninformative (each side with
  probability 0.5).

No state is terminal: an episode runs to ``max_steps``. Discount 0.95. Episodes start
with the tiger behind each door with probability 0.5 (the world draws it), and the agent
starts from the uniform belief; it observes nothing at the start
(:meth:`TigerTask.initial_observation` is None).

Sampling (the tabular conventions): a step is one environment ``random()`` and the
inverse CDF over the export's row (listen: the one successor; open: tiger-left, then
tiger-right); an observation one world ``random()`` and the inverse CDF over
``hear-left, hear-right`` (:class:`famsec_core.tabular_observations.TabularObservationModel`).
"""

from __future__ import annotations

import functools
from collections.abc import Hashable
from typing import ClassVar

import numpy as np

from famsec_core import Features, Param, ParamSpec, TabularMDP, Task
from famsec_core.errors import ParameterError
from famsec_core.tabular import sample_row
from famsec_core.tabular_observations import TabularObservationModel

__all__ = ["TigerTask", "PARAMS", "STATES", "ACTIONS", "OBSERVATIONS", "LISTEN", "OPEN_LEFT",
           "OPEN_RIGHT", "FEATURE_NAMES"]

#: The hidden states, by index.
STATES = ("tiger-left", "tiger-right")
#: The actions, by index.
ACTIONS = ("listen", "open-left", "open-right")
#: What the agent can hear, by observation index.
OBSERVATIONS = ("hear-left", "hear-right")
#: Action 0: listen.
LISTEN = 0
#: Action 1: open the left door.
OPEN_LEFT = 1
#: Action 2: open the right door.
OPEN_RIGHT = 2

#: The task's declared parameters (accuracy, rewards, discount, max_steps).
PARAMS = ParamSpec((
    Param("accuracy", float, 0.85, "probability that listening hears the tiger's side "
          "correctly (below 0.5 the labels would swap)", low=0.5, high=1.0),
    Param("rwd_listen", float, -1.0, "reward of listening"),
    Param("rwd_tiger", float, -100.0, "reward of opening the tiger's door"),
    Param("rwd_treasure", float, 10.0, "reward of opening the other door"),
    Param("discount", float, 0.95, "discount factor solvers plan with", low=0.0, high=1.0,
          low_open=True, high_open=True),
    Param("max_steps", int, 100, "episode length (no state is terminal)", low=1),
))

#: The names of :meth:`TigerTask.features`.
FEATURE_NAMES = ("accuracy", "rwd_listen", "rwd_tiger", "rwd_treasure", "discount",
                 "max_steps")


class TigerTask(Task):
    """Tiger: listen (-1, hears the tiger's side with probability 0.85) or open a door."""

    name = "tiger"
    summary = "Tiger (Kaelbling et al. 1998): listen or open one of two doors, tiger hidden"
    params = PARAMS
    outcomes = ("timeout",)
    #: The agent never sees the tiger: it acts on what it hears.
    fully_observed: ClassVar[bool] = False

    # -- Task interface -----------------------------------------------------------------
    @property
    def n_actions(self) -> int:
        return 3

    @property
    def discount(self) -> float:
        return float(self.options["discount"])

    @property
    def max_steps(self) -> int:
        return int(self.options["max_steps"])

    def initial_state(self) -> Hashable:
        """``"tiger-left"``: the export's ``initial_state`` (episodes start uniformly,
        :meth:`sample_initial_state`)."""
        return STATES[0]

    def sample_initial_state(self, rng: np.random.Generator) -> Hashable:
        """The tiger's door: one world ``random()``, inverse CDF over (0.5, 0.5)."""
        return STATES[sample_row((0.5, 0.5), rng.random())]

    def step(self, state: Hashable, action: int, rng: np.random.Generator
             ) -> tuple[Hashable, float, bool]:
        ns, p, r = self.tabular().row(self._encode(state), int(action))
        j = sample_row(p.tolist(), rng.random())
        return STATES[int(ns[j])], float(r[j]), False

    def is_terminal(self, state: Hashable) -> bool:
        self._encode(state)
        return False

    def initial_observation(self, state: Hashable) -> Hashable:
        """Nothing is heard before the first action: None."""
        return None

    def observe(self, state: Hashable, action: int, next_state: Hashable,
                rng: np.random.Generator) -> Hashable:
        """What the agent hears after ``action`` led to ``next_state``: one ``random()``
        from ``rng`` (the world stream in an episode), inverse CDF over
        ``hear-left, hear-right``."""
        model = self.tabular_observations()
        return OBSERVATIONS[model.sample(int(action), self._encode(next_state), rng)]

    def tabular(self) -> TabularMDP:
        return self._tabular

    def tabular_observations(self) -> TabularObservationModel:
        """The observation model ``O[a, s', o]`` (actions, states, observations by
        index as in :data:`ACTIONS`, :data:`STATES`, :data:`OBSERVATIONS`)."""
        return self._observations

    def features(self) -> Features:
        o = self.options
        return Features(FEATURE_NAMES, np.array([float(o[k]) for k in FEATURE_NAMES]))

    # -- the model ----------------------------------------------------------------------
    @staticmethod
    def _encode(state: Hashable) -> int:
        try:
            return STATES.index(state)  # type: ignore[arg-type]
        except ValueError:
            raise ParameterError(f"tiger state {state!r} is not one of {list(STATES)}") from None

    @functools.cached_property
    def _tabular(self) -> TabularMDP:
        o = self.options
        ptr, nxt, prob, rew = [0], [], [], []
        for s in range(2):
            for a in range(3):
                if a == LISTEN:
                    row = [(s, 1.0, o["rwd_listen"])]
                else:
                    opened = 0 if a == OPEN_LEFT else 1
                    r = o["rwd_tiger"] if opened == s else o["rwd_treasure"]
                    row = [(0, 0.5, r), (1, 0.5, r)]
                for s2, p, r in row:
                    nxt.append(s2)
                    prob.append(p)
                    rew.append(r)
                ptr.append(len(nxt))
        return TabularMDP(n_states=2, n_actions=3, row_ptr=ptr, next_state=nxt, prob=prob,
                          reward=rew, terminal=np.zeros(2, dtype=bool), initial_state=0,
                          discount=self.discount, decode=_decode, encode=self._encode,
                          initial_distribution=np.array([0.5, 0.5]),
                          observation_model=self._observations)

    @functools.cached_property
    def _observations(self) -> TabularObservationModel:
        acc = float(self.options["accuracy"])
        probs = np.full((3, 2, 2), 0.5)
        probs[LISTEN] = [[acc, 1.0 - acc], [1.0 - acc, acc]]
        return TabularObservationModel(probs, OBSERVATIONS)


def _decode(index: int) -> Hashable:
    return STATES[int(index)]
