"""Networks, generators, roles, features and bad input of the vip-escort task."""

from __future__ import annotations

import math
import re
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from famsec_vip_escort import FEATURE_NAMES, VipEscortTask
from famsec_vip_escort.networks import (
    NetworkError,
    check_connected,
    check_graph,
    default_roles,
    load_named,
)
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import ParameterError, create, get_registry
from famsec_core.input_errors import InputFileError, InputParameterError

ORIGINAL_EDGES = [(1, 2), (1, 10), (2, 3), (2, 9), (3, 4), (4, 5), (4, 7), (5, 6), (6, 7),
                  (6, 8), (7, 8), (7, 11), (8, 12), (8, 13), (9, 10), (9, 11), (10, 12),
                  (11, 12), (12, 13)]


def test_registered() -> None:
    assert get_registry().get("task", "vip-escort") is VipEscortTask


def test_original_network() -> None:
    task = create("task", "vip-escort")
    assert sorted(map(tuple, map(sorted, task.graph.edges))) == ORIGINAL_EDGES
    assert (task.start, task.pursuer_start, task.exit) == (1, 4, 13)
    assert set(task.positions) == set(range(1, 14))


def test_medium_network() -> None:
    task = create("task", "vip-escort", network="medium")
    g = task.graph
    assert g.number_of_nodes() == 45 and g.number_of_edges() == 59
    assert nx.diameter(g) == 11 and max(d for _, d in g.degree()) == 7
    assert task.n_actions == 7 and (task.start, task.pursuer_start, task.exit) == (1, 4, 32)
    net = load_named("medium")
    assert net.positions == load_named("medium").positions  # frozen, not recomputed
    assert all(math.isfinite(c) for xy in net.positions.values() for c in xy)


def test_features() -> None:
    f = create("task", "vip-escort", network="medium", p_trans=0.7).features().as_dict()
    assert tuple(f) == FEATURE_NAMES
    assert f["p_trans"] == 0.7 and f["n_nodes"] == 45 and f["n_edges"] == 59
    assert f["diameter"] == 11 and f["max_degree"] == 7
    assert f["mean_degree"] == pytest.approx(2 * 59 / 45)
    g = load_named("medium").graph
    assert f["start_exit_distance"] == nx.shortest_path_length(g, 1, 32)
    assert f["pursuer_exit_distance"] == nx.shortest_path_length(g, 4, 32)
    assert f["start_pursuer_distance"] == nx.shortest_path_length(g, 1, 4)


@pytest.mark.parametrize("generator", ["watts-strogatz", "erdos-renyi", "random-geometric"])
def test_generators_are_seeded_and_connected(generator: str) -> None:
    kw = dict(network="random", generator=generator, n_nodes=40)
    a = create("task", "vip-escort", **kw, net_seed=5)
    b = create("task", "vip-escort", **kw, net_seed=5)
    c = create("task", "vip-escort", **kw, net_seed=6)
    assert sorted(a.graph.edges) == sorted(b.graph.edges)
    assert sorted(a.graph.edges) != sorted(c.graph.edges)
    assert nx.is_connected(a.graph) and a.n_nodes == 40
    assert (a.start, a.pursuer_start, a.exit) == default_roles(a.graph)
    assert set(a.positions) == set(range(1, 41))


@given(generator=st.sampled_from(["watts-strogatz", "erdos-renyi", "random-geometric"]),
       n=st.integers(5, 30), seed=st.integers(0, 10**6))
def test_random_networks_always_connected(generator: str, n: int, seed: int) -> None:
    task = VipEscortTask(network="random", generator=generator, n_nodes=n, net_seed=seed)
    assert nx.is_connected(task.graph) and nx.number_of_selfloops(task.graph) == 0
    assert task.distance(task.start, task.exit) == nx.diameter(task.graph)
    assert len({task.start, task.pursuer_start, task.exit}) == 3


def test_default_roles_rule() -> None:
    g = nx.path_graph(range(1, 8))
    assert default_roles(g) == (1, 4, 7)  # diameter ends; pursuer mid-path
    g = nx.cycle_graph(range(1, 7))  # diameter 3, smallest pair (1, 4); path 1-2-3-4
    assert default_roles(g) == (1, 2, 4)
    g = nx.complete_graph(range(1, 5))  # diameter 1: no node between the ends
    assert default_roles(g) == (1, 3, 2)
    assert default_roles(nx.path_graph(range(1, 3))) == (1, 2, 2)
    # with a given start and exit, the pursuer goes to the middle of *their* path
    t = VipEscortTask(network=nx.path_graph(range(1, 8)), ugv_start=3, exit=7)
    assert (t.start, t.pursuer_start, t.exit) == (3, 5, 7)
    t = VipEscortTask(network=nx.path_graph(range(1, 8)), exit=3)  # start 1 by default
    assert (t.start, t.pursuer_start, t.exit) == (1, 2, 3)


def test_user_graph_edge_list_and_json(tmp_path) -> None:
    g = nx.cycle_graph(range(1, 9))
    path = tmp_path / "net.txt"
    path.write_text("# a ring\n" + "\n".join(f"{a} {b}" for a, b in g.edges) + "\n")
    from_file = VipEscortTask(network=str(path), exit=5)
    from_graph = VipEscortTask(network=g, exit=5)
    assert set(map(frozenset, from_file.graph.edges)) == set(map(frozenset, g.edges))
    assert list(from_file.graph.nodes) == list(range(1, 9))
    assert set(map(frozenset, from_graph.graph.edges)) == set(map(frozenset, g.edges))
    assert from_file.exit == 5 and from_file.start == 1
    assert from_file.config()["params"]["network"]["sha256"]
    js = tmp_path / "net.json"
    js.write_text('{"edges": [[1, 2], [2, 3], [3, 4]], "start": 2, "pursuer": 4, "exit": 1}')
    t = VipEscortTask(network=str(js))
    assert (t.start, t.pursuer_start, t.exit) == (2, 4, 1)


def test_overrides_and_cli_parsing() -> None:
    spec = VipEscortTask.params
    values = spec.parse_assignments(["network=medium", "p_trans=0.7", "exit=20",
                                     "swap_is_capture=true", "actions=neighbours+stay"])
    task = VipEscortTask(**values)
    assert task.exit == 20 and task.options["swap_is_capture"] and task.n_actions == 8


BAD = [
    (dict(network=nx.Graph([(1, 2), (3, 4)])), "cannot be reached"),
    (dict(network=nx.Graph([(1, 2), (2, 3), (4, 5)]), ugv_start=1, exit=2), "not connected"),
    (dict(ugv_start=13), "UGV start and the exit are both node 13"),
    (dict(ugv_start=4), "both start at node 4"),
    (dict(p_trans=1.5), "'p_trans'"),
    (dict(p_trans=-0.1), "'p_trans'"),
    (dict(p_trans=float("nan")), "'p_trans'"),
    (dict(discount=1.0), "'discount'"),
    (dict(discount=0.0), "'discount'"),
    (dict(rwd_exit=float("inf")), "'rwd_exit'"),
    (dict(rwd_caught=float("nan")), "'rwd_caught'"),
    (dict(rwd_sense=float("-inf")), "'rwd_sense'"),
    (dict(network="orignal"), "did you mean 'original'"),
    (dict(network="random", generator="watts-strogaz"), "did you mean 'watts-strogatz'"),
    (dict(exit=14), "node 14 is not in the graph"),
    (dict(pursuer_start=99), "node 99 is not in the graph"),
    (dict(ugv_start=0), "'ugv_start'"),
    (dict(max_steps=0), "'max_steps'"),
    (dict(network=nx.Graph([(1, 2), (2, 2)])), "self-loop at node 2"),
    (dict(network=nx.empty_graph(range(1, 2))), "at least 2"),
    (dict(network=nx.Graph([("a", "b")])), "not an integer"),
    (dict(network=nx.Graph([(0, 1), (1, 2)])), "exactly 1..3"),
    (dict(network=nx.DiGraph([(1, 2)])), "undirected"),
    (dict(n_nodes=30), "only applies to network='random'"),
    (dict(network="random", n_nodes=4), "n_nodes >= 5"),
    (dict(network="random", n_nodes=2), "'n_nodes'"),
    (dict(actions="neighbors"), "'actions'"),
    (dict(network=12), "expected 'original'"),
]


@pytest.mark.parametrize(("kw", "needle"), BAD)
def test_bad_input(kw: dict, needle: str) -> None:
    with pytest.raises(ParameterError, match=None) as err:
        VipEscortTask(**kw)
    assert needle in str(err.value)


def test_bad_edge_list_file(tmp_path) -> None:
    path = tmp_path / "bad.txt"
    path.write_text("1 2\n2 x\n")
    with pytest.raises(ParameterError) as err:
        VipEscortTask(network=str(path))
    assert f"{path}:2: edge: " in str(err.value)


@pytest.mark.parametrize(("graph", "where"), [
    (nx.empty_graph(range(1, 2)), "check_graph"), (nx.Graph([("a", "b")]), "check_graph"),
    (nx.Graph([(0, 1), (1, 2)]), "check_graph"), (nx.Graph([(1, 2), (2, 2)]), "check_graph"),
    (nx.Graph([(1, 2), (3, 4)]), "check_connected"),
])
def test_graph_checks_report_their_problem_in_parts(graph: nx.Graph, where: str) -> None:
    """A NetworkError carries what is wrong and what is allowed, so a file reader builds
    its own error from them (no message is cut up)."""
    check = check_graph if where == "check_graph" else (
        lambda g, w: check_connected(g, w, None, None))
    with pytest.raises(NetworkError) as err:
        check(graph, "g")
    e = err.value
    assert e.where == "g" and e.problem and e.expected
    assert str(e) == f"g: {e.problem}; expected {e.expected}"


@pytest.mark.parametrize(("name", "text", "line", "field"), [
    ("bad.txt", "1 2\n2 x\n", 2, "edge"),
    ("loop.txt", "1 2\n# c\n3 3\n", 3, "edge"),
    ("split.txt", "1 2\n3 4\n", None, None),  # two components
    ("gap.txt", "1 2\n2 4\n", None, None),  # node 3 missing: nodes are not 1..N
    ("split.json", '{"edges": [[1, 2], [3, 4]]}', None, "edges"),
    ("isolated.json", '{"n_nodes": 4, "edges": [[1, 2], [2, 3]]}', None, "edges"),
    ("twice.json", '{"edges": [[1, 2]], "edges": [[1, 2], [2, 3]]}', None, "edges"),
    ("exit.json", '{"edges": [[1, 2], [2, 3]], "exit": 7}', None, "exit"),
    ("pair.json", '{"edges": [[1, 2], [2]]}', None, "edges[1]"),
])
def test_bad_network_files_name_the_file_line_and_field(tmp_path, name: str, text: str,
                                                         line: int | None,
                                                         field: str | None) -> None:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(InputParameterError) as err:
        VipEscortTask(network=str(path))
    assert (err.value.path, err.value.line, err.value.field) == (str(path), line, field)
    assert err.value.expected


def test_a_graph_from_python_is_not_a_file_error() -> None:
    with pytest.raises(ParameterError) as err:
        VipEscortTask(network=nx.Graph([(1, 2), (3, 4)]))
    assert not isinstance(err.value, InputFileError)


def test_bad_action_in_step() -> None:
    task = create("task", "vip-escort")
    with pytest.raises(ParameterError, match="action 4"):
        task.step(task.initial_state(), 4, np.random.default_rng(0))


@pytest.mark.parametrize("kw", [{}, {"network": "medium", "swap_is_capture": True},
                                {"network": "random", "generator": "random-geometric",
                                 "n_nodes": 12, "actions": "neighbours+stay"}])
def test_conformance(kw: dict) -> None:
    from famsec_core.testing import check_task

    check_task(create("task", "vip-escort", **kw))


def test_docs_table_matches_the_declared_parameters() -> None:
    from pathlib import Path

    root = Path(__file__).resolve().parents[3]
    if not ((root / "docs").is_dir() and (root / "plugins").is_dir()):
        pytest.skip("not a source checkout: no docs folder beside the plugins folder")
    doc = root / "docs" / "vip-escort.md"
    assert doc.is_file(), f"{doc} is missing"
    assert VipEscortTask.params.markdown() in doc.read_text(encoding="utf-8")


@pytest.mark.parametrize("name", ["net.txt", "net.json"])
def test_non_utf8_network_file_names_the_file_and_the_format(tmp_path, name: str) -> None:
    path = tmp_path / name
    path.write_bytes(b"1 2\n\x89PNG\r\n\x1a\n\xff\xfe")
    with pytest.raises(ParameterError) as err:
        VipEscortTask(network=str(path))
    message = str(err.value)
    assert f"{path}: not UTF-8 text" in message
    assert "edge list" in message and "codec" not in message


def _documented_edges() -> dict[str, set[tuple[int, int]]]:
    """The edge lists docs/vip-escort.md states for the shipped networks."""
    page = Path(__file__).resolve().parents[3] / "docs" / "vip-escort.md"
    block = page.read_text(encoding="utf-8").split("The edges (undirected)", 1)[1]
    block = block.split("```", 2)[1]
    lists = re.split(r"^(\w+) \(\d+ nodes\):", block, flags=re.M)[1:]
    return {name: {(int(a), int(b)) for a, b in re.findall(r"(\d+)-(\d+)", text)}
            for name, text in zip(lists[::2], lists[1::2], strict=True)}


def test_the_docs_state_the_shipped_networks_edges() -> None:
    documented = _documented_edges()
    assert set(documented) == {"original", "medium"}
    for name, edges in documented.items():
        net = load_named(name)
        shipped = {tuple(sorted(e)) for e in net.graph.edges()}
        assert edges == shipped, f"docs/vip-escort.md's {name} edges differ from the data"
        assert (len(edges), net.n_nodes) == {"original": (19, 13), "medium": (59, 45)}[name]
