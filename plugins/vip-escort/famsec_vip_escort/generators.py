"""Seeded random road networks, always connected.

Three networkx generators, each with fixed, documented settings:

- ``watts-strogatz``: small world, each node joined to its k = 4 nearest ring
  neighbours, each edge rewired with probability 0.3 (needs n_nodes >= 5);
- ``erdos-renyi``: G(n, p) with p = 3 / (n - 1), an expected mean degree of 3 (sparse,
  like the authors' medium network, mean degree 2.6);
- ``random-geometric``: n points uniform in the unit square, joined when closer than
  r = sqrt(4 / (pi n)), an expected mean degree of about 4 away from the border; the
  points are the drawing positions.

Connectivity rule: a draw that is not connected is joined, not resampled. Components
are taken in order of their smallest node; each is linked to the union of those before
it by one new edge, between two nodes drawn uniformly from ``numpy.random.default_rng``
seeded by ``net_seed`` (for ``random-geometric``: the closest pair of points instead).
Nodes are relabelled ``1..N`` in the generator's order.
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np

from .networks import Network

__all__ = ["GENERATORS", "generate", "connect_components", "min_nodes"]

#: The random-network generators (parameter ``generator``).
GENERATORS = ("watts-strogatz", "erdos-renyi", "random-geometric")

WS_K, WS_P = 4, 0.3
ER_MEAN_DEGREE = 3.0
RGG_MEAN_DEGREE = 4.0


def min_nodes(generator: str) -> int:
    """The smallest ``n_nodes`` the generator accepts."""
    return WS_K + 1 if generator == "watts-strogatz" else 3


def connect_components(g: nx.Graph, rng: np.random.Generator,
                       pos: dict[int, tuple[float, float]] | None = None) -> nx.Graph:
    """Join the components of ``g`` in place (see the module docstring) and return it."""
    comps = sorted((sorted(c) for c in nx.connected_components(g)), key=lambda c: c[0])
    joined = list(comps[0])
    for comp in comps[1:]:
        if pos is None:
            a = joined[int(rng.integers(len(joined)))]
            b = comp[int(rng.integers(len(comp)))]
        else:
            pa = np.array([pos[v] for v in joined])
            pb = np.array([pos[v] for v in comp])
            d2 = ((pa[:, None, :] - pb[None, :, :]) ** 2).sum(axis=2)
            i, j = np.unravel_index(int(np.argmin(d2)), d2.shape)
            a, b = joined[i], comp[j]
        g.add_edge(a, b)
        joined.extend(comp)
    return g


def generate(generator: str, n_nodes: int, net_seed: int) -> Network:
    """A connected random network; the same arguments always give the same graph."""
    if generator not in GENERATORS:
        raise ValueError(f"unknown generator {generator!r}; expected one of {GENERATORS}")
    if n_nodes < min_nodes(generator):
        raise ValueError(f"generator {generator!r} needs n_nodes >= {min_nodes(generator)}, "
                         f"got {n_nodes}")
    rng = np.random.default_rng(net_seed)
    pos = None
    if generator == "watts-strogatz":
        g = nx.watts_strogatz_graph(n_nodes, WS_K, WS_P, seed=net_seed)
    elif generator == "erdos-renyi":
        g = nx.gnp_random_graph(n_nodes, min(1.0, ER_MEAN_DEGREE / (n_nodes - 1)),
                                seed=net_seed)
    else:
        radius = math.sqrt(RGG_MEAN_DEGREE / (math.pi * n_nodes))
        g = nx.random_geometric_graph(n_nodes, radius, seed=net_seed)
        pos = {v: (float(x), float(y)) for v, (x, y) in nx.get_node_attributes(g, "pos").items()}
    plain = nx.Graph()  # without the generator's attributes
    plain.add_nodes_from(range(n_nodes))
    plain.add_edges_from(g.edges)
    connect_components(plain, rng, pos)
    g = nx.Graph()
    g.add_nodes_from(range(1, n_nodes + 1))
    g.add_edges_from((a + 1, b + 1) for a, b in plain.edges)
    positions = {v + 1: xy for v, xy in pos.items()} if pos else None
    return Network(g, f"{generator}(n={n_nodes}, seed={net_seed})", positions=positions)
