"""The escort's unattended ground sensors: which nodes carry one, and their model.

Node ids are the plugin's, 1..N (the paper's and the authors' numbering); the core's
:class:`~famsec_core.observation_model.SensorObservationModel` indexes nodes from 0, so
node ``s`` is index ``s - 1`` there.

- On the original network the sensors are the authors' nine,
  ``1, 3, 5, 6, 7, 8, 9, 10, 12`` (their POMDPX setup, Aitken 2016: the nodes marked
  ``feature = 'sensor'`` of ``test_roadnetwork``, which numbers the nodes and edges as the
  paper's Fig. 5a). Any graph with the original's edges gets them, however it was given.
- On any other network the default is the ``k = round(9/13 * N)`` nodes of highest degree
  (ties to the lower id), listed ascending: the authors' coverage (9 of 13 nodes) on the
  nodes the pursuer visits most, since its walk (uniform over its node and its
  neighbours) has the stationary distribution ``pi(p) ∝ deg(p) + 1``.
- An explicit list overrides both.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import networkx as nx

from famsec_core import Param
from famsec_core.observation_model import (
    DEFAULT_FALSE_POSITIVE,
    DEFAULT_TRUE_POSITIVE,
    SensorObservationModel,
)

from .networks import graph_digest, load_named

__all__ = ["AUTHORS_SENSORS", "DEFAULT_COVERAGE", "SENSOR_PARAMS", "default_sensors",
           "sensor_nodes", "sensor_model", "parse_sensors"]

#: The authors' sensor nodes on the original network (Aitken 2016).
AUTHORS_SENSORS = (1, 3, 5, 6, 7, 8, 9, 10, 12)
#: Share of nodes that carry a sensor by default off the original network (the authors').
DEFAULT_COVERAGE = len(AUTHORS_SENSORS) / 13


def _original_digest() -> str:
    return graph_digest(load_named("original").graph)


def default_sensors(graph: nx.Graph) -> tuple[int, ...]:
    """The default sensor nodes of ``graph`` (nodes 1..N; see the module docstring)."""
    if graph_digest(graph) == _original_digest():
        return AUTHORS_SENSORS
    n = graph.number_of_nodes()
    k = min(n, max(1, math.floor(DEFAULT_COVERAGE * n + 0.5)))
    ranked = sorted((int(v) for v in graph.nodes), key=lambda v: (-graph.degree(v), v))
    return tuple(sorted(ranked[:k]))


def parse_sensors(value: Any) -> tuple[int, ...] | None:
    """A ``sensors`` value: None, a sequence of node ids, or text ``"1,3,5"`` (``""``:
    no sensors). ValueError naming the value otherwise."""
    if value is None:
        return None
    items: Iterable[Any]
    if isinstance(value, str):
        text = value.strip()
        if text.lower() in ("none", "null", "default"):
            return None
        items = [t for t in text.replace(";", ",").replace(" ", ",").split(",") if t]
    elif isinstance(value, Sequence) or hasattr(value, "__iter__"):
        items = list(value)
    else:
        raise ValueError(f"got {value!r}; expected a list of node ids such as 1,3,5")
    out = []
    for item in items:
        try:
            ok = not isinstance(item, bool) and float(item) == int(float(item))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ValueError(f"sensor node {item!r} is not an integer node id; expected a "
                             "list of node ids such as 1,3,5")
        out.append(int(float(item)))
    return tuple(out)


def sensor_nodes(graph: nx.Graph, sensors: Any = None) -> tuple[int, ...]:
    """The sensor nodes, ascending: ``sensors`` checked against ``graph``, or the default."""
    given = parse_sensors(sensors)
    if given is None:
        return default_sensors(graph)
    n = graph.number_of_nodes()
    for s in given:
        if not 1 <= s <= n:
            raise ValueError(f"sensor node {s} is not in the network; expected node ids in "
                             f"[1, {n}]")
    seen: set[int] = set()
    for s in given:
        if s in seen:
            raise ValueError(f"sensor node {s} is listed twice; expected each node at most "
                             "once")
        seen.add(s)
    return tuple(sorted(given))


def sensor_model(graph: nx.Graph, sensors: Any = None, tp: float = DEFAULT_TRUE_POSITIVE,
                 fp: float = DEFAULT_FALSE_POSITIVE, allow_inverted: bool = False
                 ) -> SensorObservationModel:
    """The core's sensor model of ``graph`` (0-based indices: node ``s`` is ``s - 1``)."""
    nodes = sensor_nodes(graph, sensors)
    if tp < fp and not allow_inverted:
        raise ValueError(f"tp {tp!r} is below fp {fp!r} (a sensor that fires more often "
                         "when the pursuer is elsewhere); expected tp >= fp, or "
                         "allow_inverted=true")
    return SensorObservationModel(graph.number_of_nodes(), [s - 1 for s in nodes], tp, fp,
                                  allow_inverted)


def _check_sensor_list(value: Any) -> Any:
    return parse_sensors(value)


def _encode_sensors(value: Any) -> Any:
    nodes = parse_sensors(value)
    return None if nodes is None else sorted(nodes)


#: The sensor field's declared parameters, for the escort with sensors to add to its own.
SENSOR_PARAMS = (
    Param("sensors", object, None, "sensor nodes as node ids (`1,3,5` on the command line; "
          "an empty value: none); none: the authors' nine on the original network, else "
          "the round(9/13 N) nodes of highest degree", nullable=True,
          validator=_check_sensor_list, encode=_encode_sensors),
    Param("tp", float, DEFAULT_TRUE_POSITIVE, "probability that a sensor detects the "
          "pursuer on its node", low=0.0, high=1.0),
    Param("fp", float, DEFAULT_FALSE_POSITIVE, "probability that a sensor reports the "
          "pursuer when it is elsewhere (a false alarm)", low=0.0, high=1.0),
    Param("allow_inverted", bool, False, "accept tp below fp (a sensor that fires more "
          "often when the pursuer is elsewhere)"),
)
