"""RERUN=off, path checks, entity paths, the view frame, and the plugin's import cost."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
from famsec_rerun import TraceRecorder, check_recording_path, recording_enabled
from famsec_rerun.entities import check_timeline, entity_path
from famsec_rerun.geometry import VIEW_EXTENT, ViewFrame, node_key
from hypothesis import given
from hypothesis import strategies as st

from famsec_core.errors import EvidenceError, ParameterError


@pytest.mark.parametrize("value, on", [
    (None, True), ("", True), ("on", True), ("1", True), ("true", True), ("off", False),
    ("OFF", False), (" Off ", False), ("0", False), ("false", False), ("no", True),
])
def test_recording_enabled_follows_rerun(value, on):
    env = {} if value is None else {"RERUN": value}
    assert recording_enabled(env) is on


@pytest.mark.parametrize("value", ["off", "0", "false"])
def test_rerun_off_writes_nothing_but_still_checks(tmp_path, monkeypatch, network, agents_of,
                                                   episode_exit, value):
    monkeypatch.setenv("RERUN", value)
    path = tmp_path / "off.rrd"
    with TraceRecorder(path) as rec:
        assert not rec.enabled
        rec.log_graph("network", network.nodes, network.edges, network.positions)
        rec.log_episode("ep", episode_exit, network.positions, agents_of)
        rec.log_sweep("sweep", [1, 2], [0.5, 1.0], "x_Q")
        rec.log_text("note", "hi")
        with pytest.raises(EvidenceError, match="sum to"):
            import attrs

            rec.log_episode("ep2", attrs.evolve(episode_exit, reward=3.0), network.positions,
                            agents_of)
        with pytest.raises(ParameterError, match="already holds"):
            rec.log_sweep("sweep", [1], [1.0], "x_Q")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ParameterError, match="does not exist"):
        TraceRecorder(tmp_path / "missing" / "off.rrd")


def test_rerun_off_says_so(tmp_path, monkeypatch, caplog):
    monkeypatch.setenv("RERUN", "off")
    with caplog.at_level("WARNING", logger="famsec_rerun"):
        TraceRecorder(tmp_path / "off.rrd").close()
    assert "RERUN=off" in caplog.text and "off.rrd" in caplog.text


def test_enabled_by_default(tmp_path, monkeypatch):
    monkeypatch.delenv("RERUN", raising=False)
    with TraceRecorder(tmp_path / "on.rrd") as rec:
        assert rec.enabled
    assert (tmp_path / "on.rrd").stat().st_size > 0


def test_check_recording_path_returns_absolute(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert check_recording_path("t.rrd") == tmp_path / "t.rrd"
    with pytest.raises(ParameterError, match="file path"):
        check_recording_path(3)  # type: ignore[arg-type]


def test_entity_paths():
    assert entity_path("a/b") == entity_path("/a/b/") == "/a/b"
    assert entity_path("exp1/depth-9/ep.0") == "/exp1/depth-9/ep.0"
    for bad in ("", "a//b", "a b", "ü", "a/[0]"):
        with pytest.raises(ParameterError):
            entity_path(bad)
    with pytest.raises(ParameterError):
        entity_path(3)  # type: ignore[arg-type]
    assert check_timeline("e_mcts") == "e_mcts"
    for bad in ("1depth", "log_time", "a-b", ""):
        with pytest.raises(ParameterError):
            check_timeline(bad)


def test_node_keys():
    import numpy as np

    assert node_key(3) == node_key(np.int64(3)) == "3"
    assert node_key("exit") == "exit"
    assert node_key(True) == "True"


coords = st.floats(-1e6, 1e6, allow_nan=False)


@given(st.lists(st.tuples(coords, coords), min_size=1, max_size=30))
def test_view_frame_fits_and_flips(points):
    frame = ViewFrame.fit(points)
    mapped = [frame(p) for p in points]
    xs, ys = [m[0] for m in mapped], [m[1] for m in mapped]
    span = max(max(xs) - min(xs), max(ys) - min(ys))
    raw = max(max(p[0] for p in points) - min(p[0] for p in points),
              max(p[1] for p in points) - min(p[1] for p in points))
    scale = max(1.0, *(abs(c) for p in points for c in p))
    if raw > 1e-6 * scale:  # well above float resolution
        assert math.isclose(span, VIEW_EXTENT, rel_tol=1e-6)
        assert math.isclose(-(max(ys) + min(ys)) / 2 + 0.0, 0.0, abs_tol=1e-6 * VIEW_EXTENT)
    # y up in drawing coordinates becomes y down in the view; x keeps its order
    a, b = points[0], (points[0][0] + 1.0, points[0][1] + 1.0)
    fa, fb = frame(a), frame(b)
    assert fb[0] > fa[0] and fb[1] < fa[1]


def test_only_a_writing_recorder_loads_rerun(tmp_path):
    code = ("import os, sys, famsec_rerun.plugin, famsec_rerun, famsec_core as fc; "
            "fc.get_registry().entry('recorder', 'rerun'); "
            "assert 'rerun' not in sys.modules, 'rerun imported by the plugin'; "
            "os.environ['RERUN'] = 'off'; "
            f"fc.create('recorder', 'rerun', path={str(tmp_path / 'off.rrd')!r}).close(); "
            "assert 'rerun' not in sys.modules, 'rerun imported with RERUN=off'; "
            "del os.environ['RERUN']; "
            f"fc.create('recorder', 'rerun', path={str(tmp_path / 'on.rrd')!r}).close(); "
            "assert 'rerun' in sys.modules")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "on.rrd").is_file() and not (tmp_path / "off.rrd").exists()


def test_plugin_registers_without_failure():
    from importlib import metadata

    import famsec_rerun.plugin

    from famsec_core.plugins import load_registry

    (ep,) = [e for e in metadata.entry_points(group="famsec") if e.name == "rerun"]
    assert ep.value == "famsec_rerun.plugin"
    registry = load_registry(entry_points=False, plugins=[("rerun", famsec_rerun.plugin)],
                             warn=False)
    assert registry.failures == []
    assert registry.get("recorder", "rerun") is TraceRecorder
