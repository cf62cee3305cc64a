"""The ``vip-escort`` task: a UGV leaving a road network while a pursuer roams it.

The VIP escort of Israelsen et al. 2018 (section 2.3.1), fully observed, as in the
paper's experiments; the vip-escort docs page states the model. States are ``(u, p)``,
the 1-based nodes of the UGV and the pursuer; actions ``0 .. n_actions - 1`` (see
:mod:`famsec_vip_escort.model` for the two action modes). ``step`` draws one
``rng.random()`` and inverts the CDF over the joint outcomes in the tabular row's order,
so generic and compiled solvers see the same trajectory.
"""

from __future__ import annotations

import functools
import hashlib
import os
from collections.abc import Mapping
from typing import Any

import networkx as nx
import numpy as np

from famsec_core import Features, Param, ParameterError, ParamSpec, TabularMDP, Task
from famsec_core.params import suggest
from famsec_core.tabular import sample_row

from . import generators, networks
from .model import ACTION_MODES, Kernels, build_kernels
from .tabular import VipFactored, export, terminal_mask

__all__ = ["VipEscortTask", "NETWORK_NAMES", "FEATURE_NAMES", "DEFAULT_N_NODES"]

NETWORK_NAMES = ("original", "medium", "random")
DEFAULT_N_NODES = 45
DEFAULT_GENERATOR = "watts-strogatz"

#: The names of the task's feature vector (``features()``), the surrogates' inputs.
FEATURE_NAMES = (
    "p_trans", "n_nodes", "n_edges", "diameter", "mean_degree", "max_degree",
    "start_exit_distance", "pursuer_exit_distance", "start_pursuer_distance",
    "exit_degree", "discount", "rwd_exit", "rwd_caught", "rwd_sense", "max_steps",
)


def _check_network(value: Any) -> Any:
    if isinstance(value, nx.Graph):
        return value
    if not isinstance(value, str):
        raise ValueError(f"got {value!r} ({type(value).__name__}); expected 'original', "
                         f"'medium', 'random', a path to an edge-list file or a networkx Graph")
    if value in NETWORK_NAMES or os.path.isfile(value):
        return value
    if os.path.isdir(value):
        raise ValueError(f"got {value!r}, which is a folder; expected a network name "
                         f"('original', 'medium', 'random') or a network file (an edge "
                         f"list or network JSON), not a folder")
    raise ValueError(f"got {value!r}: no such network name or file"
                     f"{suggest(value, NETWORK_NAMES)}; expected 'original', 'medium', "
                     f"'random', a path to an edge-list (or network JSON) file, or a "
                     f"networkx Graph")


def _encode_network(value: Any) -> Any:
    if isinstance(value, nx.Graph):
        return {"graph_sha256": networks.graph_digest(value), "n_nodes": value.number_of_nodes(),
                "n_edges": value.number_of_edges()}
    if value in NETWORK_NAMES:
        return value
    with open(value, "rb") as f:
        return {"file": os.path.abspath(value), "sha256": hashlib.sha256(f.read()).hexdigest()}


def _node(name: str, doc: str) -> Param:
    return Param(name, int, None, doc, low=1, nullable=True)


PARAMS = ParamSpec((
    Param("network", object, "original",
          "`original` (13 nodes), `medium` (45 nodes), `random` (see `generator`), a path "
          "to an edge-list or network JSON file, or (from Python) a networkx Graph on "
          "nodes 1..N", validator=_check_network, encode=_encode_network,
          file_names=NETWORK_NAMES),
    Param("p_trans", float, 0.8, "probability that the UGV reaches the neighbour it heads "
          "for", low=0.0, high=1.0),
    Param("discount", float, 0.95, "discount factor solvers plan with", low=0.0, high=1.0,
          low_open=True, high_open=True),
    Param("rwd_exit", float, 2000.0, "reward on reaching the exit"),
    Param("rwd_caught", float, -2000.0, "reward on being caught (checked before the exit)"),
    Param("rwd_sense", float, -100.0, "reward of any other move (the cost of a step)"),
    Param("max_steps", int, 100, "episode length limit; a longer episode is a timeout",
          low=1),
    _node("ugv_start", "UGV start node (none: the network's default)"),
    _node("pursuer_start", "pursuer start node (none: the network's default)"),
    _node("exit", "exit node (none: the network's default)"),
    Param("swap_is_capture", bool, False, "count UGV and pursuer passing each other on an "
          "edge as a capture"),
    Param("actions", str, "authors", "`authors`: action i heads for the (i+1)-th neighbour, "
          "beyond the degree stays; `neighbours+stay`: action 0 stays, action i heads for "
          "the i-th neighbour", choices=ACTION_MODES),
    Param("n_nodes", int, None, f"number of nodes of a random network (none: "
          f"{DEFAULT_N_NODES}); only with network=random", low=3, nullable=True),
    Param("generator", str, None, f"random-network generator (none: {DEFAULT_GENERATOR}); "
          f"only with network=random", choices=generators.GENERATORS, nullable=True),
    Param("net_seed", int, None, "seed of the random network (none: 0); only with "
          "network=random", low=0, nullable=True),
))


class VipEscortTask(Task):
    """The VIP-escort road-network MDP (Israelsen et al. 2018, section 2.3.1)."""

    name = "vip-escort"
    summary = "UGV escaping a road network through an exit while a pursuer roams (the VIP escort)"
    params = PARAMS
    #: 2: rows stored pursuer-outer, UGV-inner (the same draw moves the pursuer alike
    #: under every action), so episodes differ draw for draw from version 1.
    version = "2"
    #: The labels :meth:`outcome` returns.
    outcomes = ("exit", "caught", "timeout")

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        try:
            self._setup()
        except ValueError as exc:
            if isinstance(exc, ParameterError):
                raise
            raise ParameterError(f"{self.label()}: {exc}") from None

    # -- construction -----------------------------------------------------------------
    def _load_network(self) -> networks.Network:
        o = self.options
        net = o["network"]
        random_only = [k for k in ("n_nodes", "generator", "net_seed") if o[k] is not None]
        if net != "random" and random_only:
            raise ParameterError(f"{self.label()} parameter {random_only[0]!r} only applies to "
                                 f"network='random' (network is {_encode_network(net)!r})")
        if isinstance(net, nx.Graph):
            return networks.from_graph(net)
        if net == "random":
            return generators.generate(o["generator"] or DEFAULT_GENERATOR,
                                       DEFAULT_N_NODES if o["n_nodes"] is None else o["n_nodes"],
                                       0 if o["net_seed"] is None else o["net_seed"])
        if net in networks.NAMED_NETWORKS:
            return networks.load_named(net)
        return networks.load_file(net)

    def _setup(self) -> None:
        o = self.options
        net = self._load_network()
        g, n = net.graph, net.n_nodes
        given = {"ugv_start": o["ugv_start"], "pursuer_start": o["pursuer_start"],
                 "exit": o["exit"]}
        for key, v in given.items():
            if v is not None and not 1 <= v <= n:
                raise ParameterError(f"{self.label()} parameter {key!r}: node {v} is not in "
                                     f"the graph; expected a node id in [1, {n}]")
        start = given["ugv_start"] if given["ugv_start"] is not None else net.start
        exit_ = given["exit"] if given["exit"] is not None else net.exit
        networks.check_connected(g, net.source, start, exit_)
        dist = networks.distance_matrix(g)
        if start is None or exit_ is None:
            d_start, _, d_exit = networks.default_roles(g, dist)
            start = d_start if start is None else start
            exit_ = d_exit if exit_ is None else exit_
        if start == exit_:
            raise ParameterError(f"{self.label()}: the UGV start and the exit are both node "
                                 f"{start}; they must differ")
        pursuer = given["pursuer_start"]
        if pursuer is None:
            pursuer = net.pursuer if net.pursuer is not None else \
                networks.middle_node(dist, start, exit_)
        if start == pursuer:
            raise ParameterError(f"{self.label()}: the UGV and the pursuer both start at node "
                                 f"{start}; they must differ")
        self._network = net
        self._dist = dist
        self._start, self._pursuer, self._exit = int(start), int(pursuer), int(exit_)
        self._kernels = build_kernels(g, o["p_trans"], o["actions"])
        k = self._kernels
        self._n = n
        self._ugv_rows = [list(zip((int(v) + 1 for v in k.ugv_row(u, a)[0]),
                                   k.ugv_row(u, a)[1].tolist(), strict=True))
                          for u in range(n) for a in range(k.n_actions)]
        self._pur_rows = [list(zip((int(v) + 1 for v in k.pursuer_row(p)[0]),
                                   k.pursuer_row(p)[1].tolist(), strict=True))
                          for p in range(n)]
        self._swap = bool(o["swap_is_capture"])
        self._r_exit, self._r_caught = float(o["rwd_exit"]), float(o["rwd_caught"])
        self._r_sense = float(o["rwd_sense"])

    # -- Task interface ---------------------------------------------------------------
    @property
    def n_actions(self) -> int:
        return self._kernels.n_actions

    @property
    def discount(self) -> float:
        return float(self.options["discount"])

    @property
    def max_steps(self) -> int:
        return int(self.options["max_steps"])

    def initial_state(self) -> tuple[int, int]:
        return (self._start, self._pursuer)

    def is_terminal(self, state: tuple[int, int]) -> bool:
        u, p = state
        return u == self._exit or u == p

    def step(self, state: tuple[int, int], action: int, rng: np.random.Generator
             ) -> tuple[tuple[int, int], float, bool]:
        """One transition; a terminal state absorbs (reward 0) without drawing."""
        u, p = int(state[0]), int(state[1])
        if u == self._exit or u == p:
            return (u, p), 0.0, True
        if not 0 <= action < self._kernels.n_actions:
            raise ParameterError(f"action {action!r} is outside [0, {self.n_actions})")
        ugv = self._ugv_rows[(u - 1) * self._kernels.n_actions + int(action)]
        pur = self._pur_rows[p - 1]
        # The joint row in stored order (pursuer outer, UGV inner), read up to the pick.
        k = sample_row((qp * qu for _, qp in pur for _, qu in ugv), rng.random())
        ip, iu = divmod(k, len(ugv))
        return self._transition(u, p, ugv[iu][0], pur[ip][0])

    def _transition(self, u: int, p: int, u2: int, p2: int
                    ) -> tuple[tuple[int, int], float, bool]:
        if u2 == p2:
            return (u2, p2), self._r_caught, True
        if self._swap and u2 == p and p2 == u:
            return (u2, u2), self._r_caught, True
        if u2 == self._exit:
            return (u2, p2), self._r_exit, True
        return (u2, p2), self._r_sense, False

    def outcome(self, state: tuple[int, int], steps: int) -> str:
        """``caught`` (checked first), ``exit`` or ``timeout``."""
        u, p = state
        if u == p:
            return "caught"
        if u == self._exit:
            return "exit"
        return "timeout"

    @functools.cached_property
    def _tabular(self) -> TabularMDP:
        return export(self.factored(), self.initial_state(), self.discount)

    def tabular(self) -> TabularMDP:
        """The TabularMDP (built once per task, then reused); ``factored`` is set."""
        return self._tabular

    def factored(self) -> VipFactored:
        """The factored structure: UGV kernel per action, pursuer kernel, reward rule."""
        return VipFactored(self._kernels, self._exit - 1, self._r_exit, self._r_caught,
                           self._r_sense, self._swap, terminal_mask(self._n, self._exit - 1))

    def features(self) -> Features:
        g, d = self.graph, self._dist
        degrees = np.array([deg for _, deg in g.degree()], dtype=float)
        s, p, e = self._start - 1, self._pursuer - 1, self._exit - 1
        o = self.options
        values = [o["p_trans"], self._n, g.number_of_edges(), d.max(), degrees.mean(),
                  degrees.max(), d[s, e], d[p, e], d[s, p], g.degree(self._exit),
                  o["discount"], o["rwd_exit"], o["rwd_caught"], o["rwd_sense"],
                  o["max_steps"]]
        return Features(FEATURE_NAMES, np.array(values, dtype=float))

    # -- for drawing and inspection ---------------------------------------------------
    @property
    def graph(self) -> nx.Graph:
        """The road network (nodes 1..N). Do not modify it."""
        return self._network.graph

    @property
    def n_nodes(self) -> int:
        return self._n

    @property
    def start(self) -> int:
        return self._start

    @property
    def pursuer_start(self) -> int:
        return self._pursuer

    @property
    def exit(self) -> int:
        return self._exit

    @property
    def network_source(self) -> str:
        return self._network.source

    @property
    def kernels(self) -> Kernels:
        return self._kernels

    def distance(self, a: int, b: int) -> int:
        """Hop distance between nodes ``a`` and ``b``."""
        return int(self._dist[a - 1, b - 1])

    def neighbours(self, node: int) -> list[int]:
        """The neighbours of ``node`` in ascending order (the authors' action order)."""
        return sorted(self.graph.neighbors(node))

    @functools.cached_property
    def positions(self) -> Mapping[int, tuple[float, float]]:
        """Drawing positions: frozen for shipped networks, else a seeded spring layout."""
        if self._network.positions is not None:
            return dict(self._network.positions)
        seed = self.options["net_seed"] or 0
        pos = nx.spring_layout(self.graph, seed=seed)
        return {int(v): (float(x), float(y)) for v, (x, y) in pos.items()}
