"""The ``vip-escort-sensors`` task: the VIP escort with unattended ground sensors (a POMDP).

The escort's original form (Israelsen et al. 2018, section 2.3.1; the authors' POMDPX
setup, Aitken 2016): the state ``(u, p)``, the moves, rewards, terminal states and
``max_steps`` of :class:`~famsec_vip_escort.task.VipEscortTask`, but the pursuer's node
``p`` is hidden. The agent observes the UGV's node and, after each step that does not end
the episode, one bit per sensor (:mod:`famsec_vip_escort.sensors`): the sensor at ``s``
fires with probability ``tp`` if ``p' = s`` and ``fp`` otherwise, independently.

- observation after a step into ``(u', p')``: ``(u', bits)``, ``bits`` a tuple of 0/1 ints
  in ascending sensor-node order, drawn with one world ``random()`` per sensor
  (:meth:`~famsec_core.observation_model.SensorObservationModel.sample`); the initial
  observation is ``(u0, None)``; a step that ends the episode gives none;
- the world's start (``world_start``): ``known`` (the pursuer's start node) or
  ``uniform`` (every node but the UGV's start and the exit); drawn with one world
  ``random()`` and the inverse CDF in node order, for ``known`` too;
- the agent's prior (``prior``): ``same`` (the world's), ``known`` or ``uniform``.

Its tabular export is the MDP's with ``initial_distribution`` (the world's start),
``observation_model`` and ``agent_prior`` set.
"""

from __future__ import annotations

import functools
from collections.abc import Hashable
from typing import ClassVar

import attrs
import numpy as np

from famsec_core import Features, Param, ParameterError, ParamSpec, TabularMDP
from famsec_core.observation_model import SensorObservationModel
from famsec_core.tabular import sample_row

from .sensors import SENSOR_PARAMS, sensor_nodes
from .tabular import export
from .task import FEATURE_NAMES, PARAMS, VipEscortTask

__all__ = ["VipEscortSensorsTask", "START_MODES", "PRIOR_MODES", "SENSOR_FEATURE_NAMES"]

#: The world's start of the pursuer (parameter ``world_start``).
START_MODES = ("known", "uniform")
#: The agent's prior over the pursuer (parameter ``prior``); ``same`` is the world's.
PRIOR_MODES = ("same", "known", "uniform")
#: Feature names: the MDP's, then the sensor field's and the start/prior modes (0 known,
#: 1 uniform).
SENSOR_FEATURE_NAMES = (*FEATURE_NAMES, "sensor_coverage", "tp", "fp", "world_start_uniform",
                        "prior_uniform")

SENSORS_PARAMS = ParamSpec((
    *PARAMS,
    *SENSOR_PARAMS,
    Param("world_start", str, "known", "the pursuer's start in the world: `known` (its start "
          "node) or `uniform` (every node but the UGV's start and the exit)",
          choices=START_MODES),
    Param("prior", str, "same", "the agent's prior over the pursuer's start: `same` (the "
          "world's), `known` or `uniform`", choices=PRIOR_MODES),
))


class VipEscortSensorsTask(VipEscortTask):
    """The VIP escort with a hidden pursuer sensed by unattended ground sensors."""

    name = "vip-escort-sensors"
    summary = ("the VIP escort as a POMDP: the pursuer hidden, sensed by unattended ground "
               "sensors with detections and false alarms")
    params = SENSORS_PARAMS
    version = "1"
    fully_observed: ClassVar[bool] = False

    def _setup(self) -> None:
        super()._setup()
        o = self.options
        nodes = sensor_nodes(self.graph, o["sensors"])
        tp, fp = float(o["tp"]), float(o["fp"])
        if tp < fp and not o["allow_inverted"]:
            raise ParameterError(f"{self.label()} parameter 'tp': {tp!r} is below fp {fp!r} "
                                 "(a sensor that fires more often when the pursuer is "
                                 "elsewhere); expected tp >= fp, or allow_inverted=true")
        self._sensors = nodes
        self._model = SensorObservationModel(self._n, [s - 1 for s in nodes], tp, fp,
                                             bool(o["allow_inverted"]))
        self._world = self._start_distribution(o["world_start"])
        prior = o["world_start"] if o["prior"] == "same" else o["prior"]
        self._prior_mode = prior
        self._prior = self._start_distribution(prior)
        support = np.flatnonzero(self._world > 0)
        self._support = [int(p) + 1 for p in support]
        self._support_prob = self._world[support].tolist()

    def _start_distribution(self, mode: str) -> np.ndarray:
        """The pursuer's start as one probability per node (0-based)."""
        n = self._n
        out = np.zeros(n)
        if mode == "known":
            out[self._pursuer - 1] = 1.0
            return out
        allowed = [v for v in range(n) if v not in (self._start - 1, self._exit - 1)]
        if not allowed:
            raise ParameterError(f"{self.label()} parameter 'world_start': 'uniform' needs a "
                                 "node that is neither the UGV's start nor the exit")
        out[allowed] = 1.0 / len(allowed)
        return out

    # -- partial observability ----------------------------------------------------------
    def initial_state(self) -> tuple[int, int]:
        """``(start, pursuer start)`` when the world may start there, else the first
        state of the world's start distribution (node order)."""
        p = self._pursuer if self._world[self._pursuer - 1] > 0 else self._support[0]
        return (self._start, p)

    def sample_initial_state(self, rng: np.random.Generator) -> tuple[int, int]:
        """One world ``random()``, inverse CDF over the start nodes in node order."""
        return (self._start, self._support[sample_row(self._support_prob, rng.random())])

    def initial_observation(self, state: Hashable) -> tuple[int, None]:
        """``(u, None)``: the UGV's node, no sensor reading yet."""
        return (int(state[0]), None)  # type: ignore[index]

    def observe(self, state: Hashable, action: int, next_state: Hashable,
                rng: np.random.Generator) -> tuple[int, tuple[int, ...]]:
        """``(u', bits)`` after a step into ``next_state`` that did not end the episode:
        one world ``random()`` per sensor, ascending node order."""
        u2, p2 = int(next_state[0]), int(next_state[1])  # type: ignore[index]
        bits = self._model.sample(p2 - 1, rng)
        return (u2, tuple(int(b) for b in bits))

    @property
    def sensors(self) -> tuple[int, ...]:
        """The sensor nodes (ids 1..N, ascending)."""
        return self._sensors

    @property
    def observation_model(self) -> SensorObservationModel:
        """The sensor field over the pursuer's node (0-based indices)."""
        return self._model

    def world_start_distribution(self) -> np.ndarray:
        """The world's start of the pursuer, one probability per node (0-based)."""
        return self._world.copy()

    def prior_distribution(self) -> np.ndarray:
        """The agent's prior over the pursuer's start, one probability per node (0-based)."""
        return self._prior.copy()

    # -- exports ------------------------------------------------------------------------
    @functools.cached_property
    def _tabular(self) -> TabularMDP:
        n, s0 = self._n, self._start - 1
        mdp = export(self.factored(), self.initial_state(), self.discount)
        world = np.zeros(n * n)
        world[s0 * n:(s0 + 1) * n] = self._world
        prior = np.zeros(n * n)
        prior[s0 * n:(s0 + 1) * n] = self._prior
        return attrs.evolve(mdp, initial_distribution=world, observation_model=self._model,
                            agent_prior=prior)

    def features(self) -> Features:
        """The MDP's features, then ``sensor_coverage`` (share of nodes with a sensor),
        ``tp``, ``fp``, ``world_start_uniform`` and ``prior_uniform`` (0 known, 1 uniform)."""
        base = super().features()
        o = self.options
        extra = [len(self._sensors) / self._n, float(o["tp"]), float(o["fp"]),
                 float(o["world_start"] == "uniform"), float(self._prior_mode == "uniform")]
        return Features(SENSOR_FEATURE_NAMES, np.concatenate([base.values, extra]))
