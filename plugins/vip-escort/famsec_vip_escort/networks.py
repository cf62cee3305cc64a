"""Road networks: the shipped ones, a user's graph or file, checks and default roles.

A network is an undirected, connected, simple graph on the nodes ``1 .. N`` (N >= 2)
with three roles: the UGV's start, the pursuer's start and the exit. Every function
here raises ``ValueError`` with a message naming the offending value: a
:class:`NetworkError` for a graph that is not a road network (its ``problem`` and
``expected`` say what is wrong and what is allowed) and, for a file, an
:class:`~famsec_core.input_errors.InputParameterError` naming its line or key path and
field. The task turns the others into a ``ParameterError``.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
from collections.abc import Mapping
from importlib import resources
from typing import Any

import attrs
import networkx as nx
import numpy as np

from famsec_core.input_errors import InputParameterError
from famsec_core.input_json import json_kind, load_json
from famsec_core.params import suggest

__all__ = [
    "NAMED_NETWORKS",
    "Network",
    "NetworkError",
    "load_named",
    "load_file",
    "from_graph",
    "check_graph",
    "check_connected",
    "distance_matrix",
    "default_roles",
    "middle_node",
    "graph_digest",
]

class NetworkError(ValueError):
    """A graph that is not a road network: ``where`` names it, ``problem`` says what is
    wrong and ``expected`` what is allowed (the message is ``WHERE: PROBLEM; expected
    EXPECTED``, one line)."""

    def __init__(self, where: str, problem: str, expected: str) -> None:
        self.where, self.problem, self.expected = where, problem, expected
        super().__init__(f"{where}: {problem}; expected {expected}")

    def __reduce__(self) -> tuple[object, ...]:
        return (NetworkError, (self.where, self.problem, self.expected))


#: Networks shipped as data files (``data/<name>.json``).
NAMED_NETWORKS = ("original", "medium")


@attrs.frozen(eq=False)
class Network:
    """A graph on nodes ``1..N`` with its published roles and drawing positions.

    The structure is checked (:func:`check_graph`); connectivity is checked by the
    task, once it knows the roles (:func:`check_connected`). A role that is None has
    no published value and falls to :func:`default_roles`. ``positions`` maps node ->
    (x, y), or is None when none are known (the task computes a seeded layout on
    demand). ``source`` says where the graph came from.
    """

    graph: nx.Graph
    source: str
    start: int | None = None
    pursuer: int | None = None
    exit: int | None = None
    positions: Mapping[int, tuple[float, float]] | None = None

    @property
    def n_nodes(self) -> int:
        return self.graph.number_of_nodes()


def _ordered(nodes: Any, edges: Any) -> nx.Graph:
    """A graph whose nodes iterate in ascending order (edges as given)."""
    try:
        order = sorted(nodes)
    except TypeError:  # mixed labels: check_graph rejects them anyway
        order = list(nodes)
    g = nx.Graph()
    g.add_nodes_from(order)
    g.add_edges_from(edges)
    return g


def _graph_from_edges(edges: Any, n_nodes: int | None, where: str) -> nx.Graph:
    pairs = [(int(u), int(v)) for u, v in edges]
    nodes = set(range(1, n_nodes + 1)) if n_nodes is not None else set()
    nodes.update(v for e in pairs for v in e)
    return _ordered(nodes, pairs)


def _positions(raw: Mapping[str, Any] | None) -> dict[int, tuple[float, float]] | None:
    if raw is None:
        return None
    return {int(k): (float(v[0]), float(v[1])) for k, v in raw.items()}


#: The keys of a network JSON file (docs/file-formats.md has their types).
JSON_KEYS = ("edges", "n_nodes", "start", "pursuer", "exit", "positions", "source", "name",
             "positions_method")


def _id(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _check_json(data: Any, path: str) -> None:
    """An InputParameterError for the first value of a network JSON document not in its schema."""
    if not isinstance(data, dict):
        raise InputParameterError(path, f"the document is {json_kind(data)}",
                                  expected="a JSON object with an 'edges' array")
    for key in data:
        if key not in JSON_KEYS:
            raise InputParameterError(path, f"unknown key{suggest(key, JSON_KEYS)}", field=key,
                                      expected=f"one of {', '.join(JSON_KEYS)}")
    if "edges" not in data:
        raise InputParameterError(path, "missing", field="edges",
                                  expected="an array of [u, v] node-id pairs")
    n = data.get("n_nodes")
    if n is not None and not (_id(n) and n >= 2):
        raise InputParameterError(path, f"{json.dumps(n)} is not an integer >= 2", field="n_nodes",
                                  expected="the number of nodes (the nodes are 1..n_nodes)")
    edges = data["edges"]
    if not isinstance(edges, list):
        raise InputParameterError(path, f"got {json_kind(edges)}", field="edges",
                                  expected="an array of [u, v] node-id pairs")
    for k, e in enumerate(edges):
        if not (isinstance(e, list) and len(e) == 2 and all(_id(v) and v >= 1 for v in e)):
            raise InputParameterError(path, f"got {json.dumps(e)[:40]}", field=f"edges[{k}]",
                                      expected="a pair [u, v] of integer node ids >= 1")
        if e[0] == e[1]:
            raise InputParameterError(path, f"a self-loop at node {e[0]}", field=f"edges[{k}]",
                                      expected="an edge between two different nodes")
    for key in ("source", "name", "positions_method"):
        if key in data and not isinstance(data[key], str):
            raise InputParameterError(path, f"got {json_kind(data[key])}", field=key,
                                      expected="a string")
    pos = data.get("positions")
    if pos is not None and not isinstance(pos, dict):
        raise InputParameterError(path, f"got {json_kind(pos)}", field="positions",
                                  expected='an object {"1": [x, y], ...} (or null)')
    for node, xy in (pos or {}).items():
        if not (node.isdigit() and isinstance(xy, list) and len(xy) == 2 and all(
                isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c)
                for c in xy)):
            raise InputParameterError(path, f"got {json.dumps(xy)[:40]}", field=f"positions.{node}",
                                      expected="a node id mapped to [x, y], two finite numbers")


def _from_json(data: Any, path: str) -> Network:
    _check_json(data, path)
    g = _graph_from_edges(data["edges"], data.get("n_nodes"), path)
    try:
        check_graph(g, path)
        check_connected(g, path, None, None)
    except NetworkError as exc:
        raise InputParameterError(path, exc.problem, field="edges",
                                  expected=f"{exc.expected} (a road network is a connected "
                                  "simple graph on the nodes 1..N)") from None
    roles: dict[str, int | None] = {}
    for k in ("start", "pursuer", "exit"):
        value = data.get(k)
        if value is not None and (not _id(value) or value not in g):
            raise InputParameterError(path, f"{json.dumps(value)} is not a node", field=k,
                                      expected=f"a node id, an integer in 1..{g.number_of_nodes()}")
        roles[k] = value
    positions = data.get("positions")
    if positions is not None:
        stray = sorted(set(map(int, positions)) - set(g.nodes))
        if stray:
            raise InputParameterError(path, f"node {stray[0]} is not in the graph",
                                      field=f"positions.{stray[0]}",
                                      expected=f"positions of nodes 1..{g.number_of_nodes()}")
    return Network(g, str(data.get("source", path)), **roles,
                   positions=_positions(positions))


def load_named(name: str) -> Network:
    """One of :data:`NAMED_NETWORKS`, with its published roles and frozen positions."""
    if name not in NAMED_NETWORKS:
        raise ValueError(f"unknown network {name!r}; expected one of {NAMED_NETWORKS}")
    text = resources.files("famsec_vip_escort").joinpath("data", f"{name}.json").read_text()
    return _from_json(json.loads(text), f"famsec_vip_escort/data/{name}.json")


#: What a network file may hold, for error messages.
_FILE_FORMATS = ("UTF-8 text: a .json network or an edge list with one edge per line, two "
                 "integer node ids separated by whitespace or a comma")


def _read_text(path: str) -> str:
    """The file's text; an InputParameterError naming the file if it is not UTF-8 text."""
    with open(path, "rb") as f:
        raw = f.read()
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputParameterError(path, f"not UTF-8 text (byte {exc.start} is "
                                  f"{raw[exc.start:exc.start + 1]!r})", expected=_FILE_FORMATS
                                  ) from None


def _read_edge_list(path: str) -> list[tuple[int, int]]:
    edges = []
    for lineno, line in enumerate(io.StringIO(_read_text(path), newline=None), 1):
        text = line.split("#", 1)[0].replace(",", " ").strip()
        if not text:
            continue
        parts = text.split()
        if len(parts) != 2 or not all(p.isdigit() and int(p) >= 1 for p in parts):
            # (a third id would be dropped without a word; 1.0 would be read as 1)
            raise InputParameterError(path, f"got {line.strip()!r}", line=lineno, field="edge",
                                      expected="exactly two integer node ids >= 1")
        u, v = int(parts[0]), int(parts[1])
        if u == v:
            raise InputParameterError(path, f"a self-loop at node {u}", line=lineno, field="edge",
                                      expected="an edge between two different nodes")
        edges.append((u, v))
    if not edges:
        raise InputParameterError(path, "holds no edges", expected=_FILE_FORMATS)
    return edges


def load_file(path: str) -> Network:
    """A network from a file: our JSON format (``.json``) or a plain edge list.

    An edge list has one edge per line, two integer node ids separated by whitespace
    or a comma; ``#`` starts a comment; an edge given twice (in either direction) is one
    edge. Roles come from :func:`default_roles`. The whole file is checked; an error
    is an :class:`~famsec_core.input_errors.InputParameterError` naming the file, the line
    (edge lists) or the key path (JSON) and the field.
    """
    if path.lower().endswith(".json"):
        return _from_json(load_json(_read_text(path), path, "a network JSON object",
                                    error=InputParameterError), path)
    g = _graph_from_edges(_read_edge_list(path), None, path)
    try:
        check_graph(g, path)
        check_connected(g, path, None, None)
    except NetworkError as exc:
        raise InputParameterError(path, exc.problem,
                                  expected=f"{exc.expected} (a road network is a connected "
                                  "simple graph on the nodes 1..N)") from None
    return Network(g, os.path.abspath(path))


def from_graph(graph: nx.Graph, source: str = "networkx graph") -> Network:
    """A user's networkx graph (nodes must be the integers 1..N), copied and checked."""
    if not isinstance(graph, nx.Graph):
        raise ValueError(f"expected a networkx Graph, got {type(graph).__name__}")
    if graph.is_directed() or graph.is_multigraph():
        raise ValueError(f"the road network must be a simple undirected nx.Graph, got "
                         f"{type(graph).__name__}")
    g = _ordered(graph.nodes, graph.edges)
    check_graph(g, source)
    pos = {n: graph.nodes[n]["pos"] for n in g} if all("pos" in graph.nodes[n] for n in g) \
        else None
    return Network(g, source,
                   positions={n: (float(x), float(y)) for n, (x, y) in pos.items()}
                   if pos else None)


def check_graph(g: nx.Graph, where: str = "network") -> None:
    """Raise a :class:`NetworkError` unless ``g`` is simple with nodes exactly 1..N,
    N >= 2."""
    n = g.number_of_nodes()
    if n < 2:
        raise NetworkError(where, f"{n} node(s)", "at least 2 nodes")
    bad = [v for v in g.nodes if not isinstance(v, (int, np.integer)) or isinstance(v, bool)]
    if bad:
        raise NetworkError(where, f"node {bad[0]!r} is not an integer",
                           "the nodes 1..N (relabel with networkx.convert_node_labels_to_"
                           "integers(G, first_label=1))")
    missing = sorted(set(range(1, n + 1)) - {int(v) for v in g.nodes})
    if missing:
        extra = sorted({int(v) for v in g.nodes} - set(range(1, n + 1)))
        raise NetworkError(where, f"node(s) {missing[:5]} are missing and {extra[:5]} are "
                           "out of range", f"the nodes exactly 1..{n}")
    loops = sorted(int(v) for v, _ in nx.selfloop_edges(g))
    if loops:
        raise NetworkError(where, f"a self-loop at node {loops[0]}", "no self-loops")


def check_connected(g: nx.Graph, where: str, start: int | None, exit: int | None) -> None:
    """Raise a :class:`NetworkError` if the exit cannot be reached from the start, or
    ``g`` is split."""
    if start is not None and exit is not None and not nx.has_path(g, start, exit):
        raise NetworkError(where, f"the exit {exit} cannot be reached from the UGV start "
                           f"{start}", "a connected graph")
    if not nx.is_connected(g):
        comps = sorted((sorted(c) for c in nx.connected_components(g)), key=lambda c: c[0])
        raise NetworkError(where, f"not connected: {len(comps)} components (nodes "
                           f"{comps[1][:5]} cannot be reached from node 1)",
                           "a connected graph")


def distance_matrix(g: nx.Graph) -> np.ndarray:
    """All-pairs hop distances, ``D[u-1, v-1]``, as an int64 array (-1 = unreachable).

    A breadth-first search from every node at once: row ``s`` of the boolean frontier is
    source ``s``'s frontier, and one level is one ``logical_or.reduceat`` over the
    adjacency in CSR form (no SciPy: its import costs more than the search does on
    road-network sizes).
    """
    n = g.number_of_nodes()
    edges = np.array([(int(a) - 1, int(b) - 1) for a, b in g.edges], dtype=np.int64)
    edges = edges.reshape(-1, 2)
    heads = np.concatenate([edges[:, 0], edges[:, 1]])
    tails = np.concatenate([edges[:, 1], edges[:, 0]])
    neighbours = np.append(tails[np.argsort(heads, kind="stable")], n)  # n: a False column
    degree = np.bincount(heads, minlength=n)
    starts = np.concatenate([[0], np.cumsum(degree)[:-1]])
    out = np.where(np.eye(n, dtype=bool), 0, -1).astype(np.int64)
    frontier = np.eye(n, dtype=bool)
    level = 0
    while frontier.any():
        level += 1
        padded = np.concatenate([frontier, np.zeros((n, 1), dtype=bool)], axis=1)
        reached = np.logical_or.reduceat(padded[:, neighbours], starts, axis=1)
        reached[:, degree == 0] = False  # reduceat reads an empty segment's first element
        frontier = reached & (out < 0)
        out[frontier] = level
    return out


def default_roles(g: nx.Graph, dist: np.ndarray | None = None) -> tuple[int, int, int]:
    """Start, pursuer and exit for a graph without published roles.

    Rule: the start and the exit are the ends of a diameter, the lexicographically
    smallest pair ``(a, b)``, ``a < b``, at the largest hop distance (start = a,
    exit = b); the pursuer is :func:`middle_node` of that pair.
    """
    d = distance_matrix(g) if dist is None else dist
    diam = int(d.max())
    a, b = (int(x) for x in np.argwhere(np.triu(d == diam, 1))[0])
    return a + 1, middle_node(d, a + 1, b + 1), b + 1


def middle_node(dist: np.ndarray, start: int, exit: int) -> int:
    """The default pursuer start for a given start and exit (1-based ids).

    The node other than those two that lies on a shortest start-exit path
    (``d(s, v) + d(v, e) = d(s, e)``) closest to its middle (smallest
    ``|d(s, v) - d(v, e)|``), ties to the lowest id. When no such node exists (adjacent
    start and exit) it is the other node closest to the middle, then with the smallest
    ``d(s, v) + d(v, e)``, then the lowest id. With two nodes it is the exit.
    """
    n = dist.shape[0]
    a, b = start - 1, exit - 1
    if n == 2:
        return exit
    others = np.array([v for v in range(n) if v not in (a, b)])
    off = np.abs(dist[a, others] - dist[others, b])
    through = dist[a, others] + dist[others, b]
    on_path = through == dist[a, b]
    if on_path.any():
        keys = np.where(on_path, off, np.iinfo(np.int64).max)
        v = others[np.lexsort((others, keys))[0]]
    else:
        v = others[np.lexsort((others, through, off))[0]]
    return int(v) + 1


def graph_digest(g: nx.Graph) -> str:
    """A SHA-256 of the sorted edge list: the graph's identity in cache keys."""
    edges = sorted(tuple(sorted((int(a), int(b)))) for a, b in g.edges)
    text = json.dumps([g.number_of_nodes(), edges], separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()
