"""A recording written from synthetic famsec values, read back with rerun's own reader."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from famsec_rerun import TraceRecorder, component_rows, read_recording
from famsec_rerun.geometry import ViewFrame, agent_offset
from famsec_rerun.style import AGENT_DISTANCE

from famsec_core.errors import EvidenceError, FamsecError, ParameterError

DEPTHS = [1, 2, 3, 5, 8]
XQ = [0.41, 0.77, float("nan"), 0.98, 1.0]
EDGES_OF_BINS = [-22000.0, -10000.0, 0.0, 1000.0, 2000.0]


@pytest.fixture
def recording(tmp_path, network, agents_of, episode_exit, episode_caught, distribution):
    path = tmp_path / "traces.rrd"
    with TraceRecorder(path, recording_name="famsec test") as rec:
        rec.log_graph("network", network.nodes, network.edges, network.positions,
                      labels={n: f"n{n}" for n in network.nodes},
                      colors={network.exit: (0, 170, 0)})
        rec.log_episode("exp1/depth8/ep0", episode_exit, network.positions, agents_of)
        rec.log_episode("exp1/depth8/ep1", episode_caught, network.positions, agents_of)
        rec.log_histogram("exp1/histograms/depth8", distribution, bins=EDGES_OF_BINS)
        rec.log_histogram("exp1/histograms/depth8_auto", distribution.samples, bins=4)
        rec.log_sweep("exp1/x_Q", DEPTHS, XQ, "x_Q vs depth 8")
        rec.log_text("notes", "reward range r = 22000 (sweep)")
        rec.log_text("notes", "trusted solver: depth 8", level="WARN")
        rec.log_document("exp1/config", "# experiment 1\nseed 7")
        assert not path.exists()  # written only on close
    return path


def _values(rows):
    return [v for _, v in rows]


def test_expected_entities_and_components(recording):
    got = read_recording(recording)
    assert got.application_id == "famsec"
    assert got.has_blueprint
    assert {"step", "depth"} <= set(got.timelines)
    expected = {
        "/network": {"GraphNodes:node_ids", "GraphNodes:positions", "GraphNodes:labels",
                     "GraphEdges:edges", "GraphEdges:graph_type"},
        "/exp1/histograms/depth8": {"BarChart:values", "BarChart:abscissa", "BarChart:widths"},
        "/exp1/histograms/depth8/bins": {"TextDocument:text"},
        "/exp1/x_Q": {"Scalars:scalars", "SeriesLines:names", "SeriesPoints:names"},
        "/notes": {"TextLog:text", "TextLog:level"},
        "/exp1/config": {"TextDocument:text"},
    }
    for ep in ("/exp1/depth8/ep0", "/exp1/depth8/ep1"):
        expected |= {
            f"{ep}/agents": {"GraphNodes:node_ids", "GraphNodes:positions"},
            f"{ep}/reward/step": {"Scalars:scalars", "SeriesLines:names"},
            f"{ep}/reward/total": {"Scalars:scalars", "SeriesLines:names"},
            f"{ep}/decision/q": {"BarChart:values"},
            f"{ep}/decision/visits": {"BarChart:values"},
            f"{ep}/log": {"TextLog:text"},
            f"{ep}/outcome": {"TextLog:text"},
        }
    for entity, components in expected.items():
        assert components <= set(got.components(entity)), entity


def test_episode_values_round_trip(recording, network, episode_exit, episode_caught):
    for name, ep in (("ep0", episode_exit), ("ep1", episode_caught)):
        base = f"/exp1/depth8/{name}"
        total = component_rows(recording, f"{base}/reward/total", "Scalars:scalars", "step")
        assert [t for t, _ in total] == list(range(ep.steps + 1))
        assert [v[0] for v in _values(total)] == pytest.approx(
            np.concatenate(([0.0], np.cumsum(ep.rewards))))
        assert _values(total)[-1][0] == pytest.approx(ep.reward)
        step = component_rows(recording, f"{base}/reward/step", "Scalars:scalars", "step")
        assert [t for t, _ in step] == list(range(1, ep.steps + 1))
        assert [v[0] for v in _values(step)] == list(ep.rewards)
        q = component_rows(recording, f"{base}/decision/q", "BarChart:values", "step")
        visits = component_rows(recording, f"{base}/decision/visits", "BarChart:values", "step")
        assert [t for t, _ in q] == list(range(ep.steps))
        for (_, qv), (_, nv), d in zip(q, visits, ep.decisions, strict=True):
            want = [x if math.isfinite(x) else math.nan for x in d["q"]]
            np.testing.assert_array_equal(qv[0]["buffer"], want)  # -inf shows as no bar
            assert list(nv[0]["buffer"]) == list(d["n"] if "n" in d else d["visits"])
        outcome = component_rows(recording, f"{base}/outcome", "TextLog:text", "step")
        assert [t for t, _ in outcome] == [ep.steps]
        assert ep.outcome in outcome[0][1][0]
        log = _values(component_rows(recording, f"{base}/log", "TextLog:text", "step"))
        assert len(log) == ep.steps and log[0][0].startswith("step 0: state (1, 4), action")


def test_agents_sit_beside_their_nodes(recording, network, episode_exit):
    nodes = component_rows(recording, "/network", "GraphNodes:positions")[0][1]
    ids = component_rows(recording, "/network", "GraphNodes:node_ids")[0][1]
    where = dict(zip(ids, (np.array(p) for p in nodes), strict=True))
    frame = ViewFrame.fit(network.positions.values())
    assert where["5"] == pytest.approx(frame(network.positions[5]), abs=1e-3)
    rows = component_rows(recording, "/exp1/depth8/ep0/agents", "GraphNodes:positions", "step")
    names = component_rows(recording, "/exp1/depth8/ep0/agents", "GraphNodes:node_ids", "step")
    assert [t for t, _ in rows] == list(range(len(episode_exit.states)))
    for (_, xy), (_, agents), state in zip(rows, names, episode_exit.states, strict=True):
        assert agents == ["ugv", "pursuer"]
        for i, node in enumerate(state):
            offset = np.array(agent_offset(i, AGENT_DISTANCE))
            assert np.array(xy[i]) == pytest.approx(where[str(node)] + offset, abs=1e-3)


def test_graph_edges_are_undirected_and_deduplicated(recording):
    (_, edges), = component_rows(recording, "/network", "GraphEdges:edges")
    pairs = [frozenset((e["first"], e["second"])) for e in edges]
    assert len(pairs) == len(set(pairs)) == 5
    assert frozenset(("1", "2")) in pairs


def test_histograms_and_sweep_round_trip(recording, distribution):
    (_, bars), = component_rows(recording, "/exp1/histograms/depth8", "BarChart:values")
    counts, _ = np.histogram(distribution.samples, bins=EDGES_OF_BINS)
    assert list(bars[0]["buffer"]) == counts.tolist()
    (_, widths), = component_rows(recording, "/exp1/histograms/depth8", "BarChart:widths")
    assert widths == pytest.approx(np.diff(EDGES_OF_BINS).tolist())
    (_, auto), = component_rows(recording, "/exp1/histograms/depth8_auto", "BarChart:values")
    assert sum(auto[0]["buffer"]) == distribution.n
    (_, doc), = component_rows(recording, "/exp1/histograms/depth8/bins", "TextDocument:text")
    assert "| -22000 | -10000 | 1 |" in doc[0] and f"n = {distribution.n}" in doc[0]
    sweep = component_rows(recording, "/exp1/x_Q", "Scalars:scalars", "depth")
    kept = [(x, y) for x, y in zip(DEPTHS, XQ, strict=True) if not math.isnan(y)]
    assert [t for t, _ in sweep] == [x for x, _ in kept]
    assert [v[0] for _, v in sweep] == pytest.approx([y for _, y in kept])
    (_, label), = component_rows(recording, "/exp1/x_Q", "SeriesLines:names")
    assert label == ["x_Q vs depth 8"]


def test_notes_accumulate(recording):
    texts = [v[0] for v in _values(component_rows(recording, "/notes", "TextLog:text",
                                                   "log_time"))]
    assert texts == ["reward range r = 22000 (sweep)", "trusted solver: depth 8"]


def test_rerun_cli_verifies_the_file(recording):
    exe = Path(sys.executable).with_name("rerun")
    if not exe.exists():
        exe = Path(shutil.which("rerun") or "")
    if not exe.is_file():
        pytest.skip("the rerun CLI is not installed next to this Python")
    out = subprocess.run([str(exe), "rrd", "verify", str(recording)], check=False,
                         capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr


def test_no_blueprint_when_asked(tmp_path, network):
    path = tmp_path / "plain.rrd"
    with TraceRecorder(path, blueprint=False) as rec:
        rec.log_graph("net", network.nodes, network.edges, network.positions)
    got = read_recording(path)
    assert not got.has_blueprint and "/net" in got.entities


def test_episode_without_final_state_or_decisions(tmp_path, network, agents_of,
                                                  episode_exit):
    import attrs

    ep = attrs.evolve(episode_exit, states=episode_exit.states[:-1], decisions=None)
    path = tmp_path / "vi.rrd"
    with TraceRecorder(path) as rec:
        rec.log_episode("vi/ep0", ep, network.positions, agents_of)  # no graph: allowed
    got = read_recording(path)
    assert "/vi/ep0/decision/q" not in got.entities
    agents = component_rows(path, "/vi/ep0/agents", "GraphNodes:positions", "step")
    assert [t for t, _ in agents] == [0, 1, 2]
    total = component_rows(path, "/vi/ep0/reward/total", "Scalars:scalars", "step")
    assert total[-1] == (3, [ep.reward])


def test_zero_step_episode(tmp_path, network, agents_of, episode_exit):
    import attrs

    ep = attrs.evolve(episode_exit, reward=0.0, discounted_return=0.0, steps=0,
                      outcome="exit", states=((5, 2),), actions=(), rewards=(), decisions=())
    path = tmp_path / "zero.rrd"
    with TraceRecorder(path) as rec:
        rec.log_episode("ep", ep, network.positions, agents_of)
    assert component_rows(path, "/ep/reward/total", "Scalars:scalars", "step") == [(0, [0.0])]
    assert "/ep/reward/step" in read_recording(path).entities  # its series style only


# -- failures leave nothing behind ---------------------------------------------------------

def _listing(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_failure_inside_with_leaves_nothing(tmp_path, network):
    path = tmp_path / "fail.rrd"
    with pytest.raises(KeyError), TraceRecorder(path) as rec:
        rec.log_graph("net", network.nodes, network.edges, network.positions)
        assert len(_listing(tmp_path)) == 1  # the hidden temporary file
        raise KeyError("experiment failed")
    assert _listing(tmp_path) == []


def test_failure_keeps_an_existing_recording(tmp_path, network):
    path = tmp_path / "keep.rrd"
    path.write_bytes(b"previous run")
    with pytest.raises(RuntimeError), TraceRecorder(path) as rec:
        rec.log_text("note", "new run")
        raise RuntimeError("boom")
    assert path.read_bytes() == b"previous run" and _listing(tmp_path) == ["keep.rrd"]


def test_abort_and_forgotten_recorders_leave_nothing(tmp_path, network):
    rec = TraceRecorder(tmp_path / "a.rrd")
    rec.log_text("note", "x")
    rec.abort()
    assert _listing(tmp_path) == []
    rec2 = TraceRecorder(tmp_path / "b.rrd")
    rec2.log_text("note", "x")
    del rec2
    import gc

    gc.collect()
    assert _listing(tmp_path) == []


def test_closed_recorder_refuses_more(tmp_path):
    rec = TraceRecorder(tmp_path / "c.rrd")
    rec.close()
    rec.close()  # idempotent
    assert rec.closed and (tmp_path / "c.rrd").exists()
    with pytest.raises(RuntimeError, match="closed"):
        rec.log_text("note", "late")


# -- bad paths: a famsec error before anything is written ----------------------------------

@pytest.mark.parametrize("make, match", [
    (lambda d: d / "missing" / "t.rrd", "does not exist"),
    (lambda d: d, "must end in .rrd"),
    (lambda d: d / "t.txt", "must end in .rrd"),
    (lambda d: d / "t", "must end in .rrd"),
    (lambda d: (d / "folder.rrd").mkdir() or d / "folder.rrd", "is a folder"),
    (lambda d: (d / "file").write_text("x") and d / "file" / "t.rrd", "is not a folder"),
])
def test_bad_paths(tmp_path, make, match):
    target = make(tmp_path)
    before = _listing(tmp_path)
    with pytest.raises(ParameterError, match=match):
        TraceRecorder(target)
    assert _listing(tmp_path) == before


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")
def test_unwritable_folder():
    # /proc/self: no one may create a file there, root included (CI runs as root, and
    # root ignores the permission bits of a chmod 0o500 folder).
    folder = Path("/proc/self")
    with pytest.raises(ParameterError, match="not writable"):
        TraceRecorder(folder / "t.rrd")
    assert not (folder / "t.rrd").exists()


def test_folder_that_refuses_the_file(tmp_path, monkeypatch):
    """Creating the file fails although the folder looks writable (e.g. read-only mount)."""
    real_open = os.open

    def refuse(path, *args, **kwargs):
        if str(path).startswith(str(tmp_path)):
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(os, "open", refuse)
    with pytest.raises(ParameterError, match="cannot write the rerun recording.*Permission"):
        TraceRecorder(tmp_path / "t.rrd")
    assert _listing(tmp_path) == []


def test_errors_are_famsec_errors_for_the_cli(tmp_path):
    with pytest.raises(FamsecError):
        TraceRecorder(tmp_path / "nope" / "t.rrd")
    with pytest.raises(ParameterError, match="application_id"):
        TraceRecorder(tmp_path / "t.rrd", application_id="")
    assert _listing(tmp_path) == []


# -- bad data: a clear error, and nothing of that call logged ------------------------------

def test_bad_graphs(tmp_path, network):
    with TraceRecorder(tmp_path / "g.rrd") as rec:
        pos = network.positions
        with pytest.raises(ParameterError, match="names node 9"):
            rec.log_graph("g", network.nodes, [(1, 9)], pos)
        with pytest.raises(ParameterError, match="lack node"):
            rec.log_graph("g", network.nodes, network.edges, {1: (0, 0)})
        with pytest.raises(ParameterError, match="twice"):
            rec.log_graph("g", [1, 1], [], pos)
        with pytest.raises(ParameterError, match="no nodes"):
            rec.log_graph("g", [], [], pos)
        with pytest.raises(ParameterError, match="finite"):
            rec.log_graph("g", [1], [], {1: (0, math.nan)})
        with pytest.raises(ParameterError, match="colour of node 1"):
            rec.log_graph("g", network.nodes, network.edges, pos, colors={1: (0, 300, 0)})
        with pytest.raises(ParameterError, match="part 'bad name'"):
            rec.log_graph("g/bad name", network.nodes, network.edges, pos)
        rec.log_graph("g", network.nodes, network.edges, pos)  # the path was not taken
        with pytest.raises(ParameterError, match="already holds a graph"):
            rec.log_graph("/g", network.nodes, network.edges, pos)
    assert set(read_recording(tmp_path / "g.rrd").entities) == {"/g"}


def test_bad_episodes(tmp_path, network, agents_of, episode_exit):
    import attrs

    pos = network.positions
    with TraceRecorder(tmp_path / "e.rrd") as rec:
        with pytest.raises(EvidenceError, match="record=True"):
            rec.log_episode("e", attrs.evolve(episode_exit, states=None), pos, agents_of)
        with pytest.raises(EvidenceError, match="sum to"):
            rec.log_episode("e", attrs.evolve(episode_exit, reward=1.0), pos, agents_of)
        with pytest.raises(EvidenceError, match="2 states for 3 rewards"):
            rec.log_episode("e", attrs.evolve(episode_exit, states=episode_exit.states[:2]),
                            pos, agents_of)
        bad = list(episode_exit.decisions)
        bad[1] = {"q": [1.0, 2.0, 3.0]}
        with pytest.raises(EvidenceError, match="decision 1 .* 'n' or 'visits'"):
            rec.log_episode("e", attrs.evolve(episode_exit, decisions=tuple(bad)), pos,
                            agents_of)
        bad[1] = {"q": [1.0, 2.0], "n": [1, 2, 3]}
        with pytest.raises(EvidenceError, match="2 Q values and 3 visit counts"):
            rec.log_episode("e", attrs.evolve(episode_exit, decisions=tuple(bad)), pos,
                            agents_of)
        with pytest.raises(EvidenceError, match="2 decisions for 3 steps"):
            rec.log_episode("e", attrs.evolve(episode_exit,
                                              decisions=episode_exit.decisions[:2]),
                            pos, agents_of)
        with pytest.raises(EvidenceError, match="node 5, which has no position"):
            rec.log_episode("e", episode_exit, {k: v for k, v in pos.items() if k != 5},
                            agents_of)
        with pytest.raises(EvidenceError, match="mapping of agent name"):
            rec.log_episode("e", episode_exit, pos, lambda s: s)
        with pytest.raises(ParameterError, match="EpisodeRecord"):
            rec.log_episode("e", {"states": []}, pos, agents_of)
        rec.log_episode("e", episode_exit, pos, agents_of)
    assert "/e/agents" in read_recording(tmp_path / "e.rrd").entities


def test_bad_histograms_and_sweeps(tmp_path, distribution):
    from famsec_core.values import RewardDistribution

    with TraceRecorder(tmp_path / "h.rrd") as rec:
        with pytest.raises(EvidenceError, match="summary"):
            rec.log_histogram("h", RewardDistribution.gaussian(0.0, 1.0))
        with pytest.raises(EvidenceError):
            rec.log_histogram("h", [1.0, math.nan])
        with pytest.raises(ParameterError, match="ascending"):
            rec.log_histogram("h", distribution, bins=[3.0, 1.0])
        with pytest.raises(ParameterError, match=">= 1"):
            rec.log_histogram("h", distribution, bins=0)
        with pytest.raises(ParameterError, match="integers"):
            rec.log_sweep("s", [0.25, 0.75], [1.0, 0.5], "x_Q vs p_trans")
        with pytest.raises(ParameterError, match="same non-zero number"):
            rec.log_sweep("s", [1, 2], [1.0], "x_Q")
        with pytest.raises(ParameterError, match="repeats"):
            rec.log_sweep("s", [1, 1], [1.0, 2.0], "x_Q")
        with pytest.raises(ParameterError, match="episodes' timeline"):
            rec.log_sweep("s", [1], [1.0], "x_Q", timeline="step")
        with pytest.raises(ParameterError, match="timeline name"):
            rec.log_sweep("s", [1], [1.0], "x_Q", timeline="e mcts")
        with pytest.raises(ParameterError, match="label"):
            rec.log_sweep("s", [1], [1.0], "")
        with pytest.raises(ParameterError, match="level"):
            rec.log_text("t", "x", level="LOUD")
        rec.log_sweep("s", [1.0, 4.0], [1.0, 0.5], "x_Q", timeline="its")  # integral floats
    assert set(read_recording(tmp_path / "h.rrd").entities) == {"/s"}


# -- the columnar bar charts and their row-by-row fallback agree ---------------------------

def test_bar_chart_fallback_matches_columns(tmp_path, monkeypatch, network, agents_of,
                                            episode_exit):
    import famsec_rerun.drawing as drawing_module

    def rows(path):
        return [(t, v[0]["buffer"]) for t, v in
                component_rows(path, "/ep/decision/q", "BarChart:values", "step")]

    fast = tmp_path / "fast.rrd"
    with TraceRecorder(fast) as rec:
        rec.log_episode("ep", episode_exit, network.positions, agents_of)
    monkeypatch.setattr(drawing_module, "bar_chart_column", lambda rows: None)
    slow = tmp_path / "slow.rrd"
    with TraceRecorder(slow) as rec:
        rec.log_episode("ep", episode_exit, network.positions, agents_of)
    a, b = rows(fast), rows(slow)
    assert [t for t, _ in a] == [t for t, _ in b] == [0, 1, 2]
    for (_, x), (_, y) in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert read_recording(fast).entities == read_recording(slow).entities


def test_bar_chart_column_handles_ragged_rows(tmp_path):
    import rerun as rr
    from famsec_rerun.columns import bar_chart_column

    vectors = [np.array([1.0, np.nan]), np.array([3.0]), np.arange(5.0)]
    column = bar_chart_column(vectors)
    assert column is not None
    import uuid

    rec = rr.RecordingStream("famsec-test", recording_id=uuid.uuid4())
    rec.save(tmp_path / "b.rrd")
    rec.send_columns("bars", indexes=[rr.TimeColumn("step", sequence=[0, 1, 2])],
                     columns=[column], strict=True)
    rec.flush()
    rec.disconnect()
    got = component_rows(tmp_path / "b.rrd", "/bars", "BarChart:values", "step")
    for (_t, v), want in zip(got, vectors, strict=True):
        assert v[0]["shape"] == [want.size]
        np.testing.assert_array_equal(v[0]["buffer"], want)
