"""Episodes of a partially observed task: observations as log lines per step and the
belief acted on as one bar chart per step, read back with rerun's own reader."""

from __future__ import annotations

import attrs
import numpy as np
import pytest
from famsec_rerun import TraceRecorder, component_rows, read_recording

from famsec_core.errors import EvidenceError
from famsec_core.values import EpisodeRecord


def _observed(ep: EpisodeRecord, gaps: bool = False) -> EpisodeRecord:
    """``ep`` with sensor observations (u, bits) and a belief over 5 nodes per step."""
    observations = tuple((s[0], None if t == 0 else (t % 2, 0))
                         for t, s in enumerate(ep.states or ()))
    if ep.outcome == "caught":
        observations = (*observations[:-1], None)
    beliefs = tuple(None if gaps and t == 1 else tuple(np.roll([0.4, 0.3, 0.2, 0.1, 0.0], t))
                    for t in range(ep.steps))
    return attrs.evolve(ep, observations=observations, beliefs=beliefs)


def test_observations_and_beliefs_are_drawn_per_step(tmp_path, network, agents_of,
                                                     episode_exit, episode_caught):
    path = tmp_path / "pomdp.rrd"
    eps = {"ep0": _observed(episode_exit), "ep1": _observed(episode_caught),
           "ep2": _observed(episode_exit, gaps=True)}
    with TraceRecorder(path) as rec:
        rec.log_graph("network", network.nodes, network.edges, network.positions)
        for name, ep in eps.items():
            rec.log_episode(f"run/{name}", ep, network.positions, agents_of)
    got = read_recording(path)
    for name, ep in eps.items():
        base = f"/run/{name}"
        assert "TextLog:text" in got.components(f"{base}/observation")
        seen = component_rows(path, f"{base}/observation", "TextLog:text", "step")
        assert [t for t, _ in seen] == list(range(ep.steps + 1))
        assert seen[0][1][0] == "step 0: observed (1, None)"
        if ep.outcome == "caught":
            assert "none" in seen[-1][1][0]
        bars = component_rows(path, f"{base}/belief", "BarChart:values", "step")
        want = [(t, b) for t, b in enumerate(ep.beliefs or ()) if b is not None]
        assert [t for t, _ in bars] == [t for t, _ in want]
        for (_, row), (_, b) in zip(bars, want, strict=True):
            np.testing.assert_allclose(row[0]["buffer"], b)


def test_a_fully_observed_episode_has_no_observation_entities(tmp_path, network, agents_of,
                                                              episode_exit):
    path = tmp_path / "mdp.rrd"
    with TraceRecorder(path) as rec:
        rec.log_episode("ep", episode_exit, network.positions, agents_of)
    entities = read_recording(path).entities
    assert "/ep/observation" not in entities and "/ep/belief" not in entities


@pytest.mark.parametrize("change, match", [
    ({"observations": ((1, None),)}, "1 observations for 4 states"),
    ({"beliefs": ((1.0,),)}, "1 beliefs for 3 steps"),
    ({"beliefs": ((1.0,), (-0.5, 1.5), (1.0,))}, "belief 1 of episode 0"),
])
def test_bad_observations_and_beliefs_are_refused(tmp_path, network, agents_of,
                                                  episode_exit, change, match):
    with TraceRecorder(tmp_path / "bad.rrd") as rec, pytest.raises(EvidenceError,
                                                                   match=match):
        rec.log_episode("ep", attrs.evolve(episode_exit, **change), network.positions,
                        agents_of)
