"""x_M on observations end to end on the escort with sensors: a recorded run converted to
observed episodes, the factor from Python, ``famsec factor`` and an assessment file.

The task comes from the registry (``vip-escort-sensors``, the escort plugin's); these
tests run wherever it is installed.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import famsec_core as fc
from famsec_core import ObservationEvidence, cli
from famsec_core.observed_episodes import (
    observed_episodes_of,
    read_observed_episodes,
    split_by_state,
    write_observed_episodes,
)

pytestmark = pytest.mark.skipif(
    "vip-escort-sensors" not in fc.get_registry().names("task"),
    reason="needs the escort with sensors (task vip-escort-sensors)")


def recorded(tp: float, episodes: int = 40, seed: int = 0) -> fc.RewardDistribution:
    task = fc.create("task", "vip-escort-sensors", tp=tp)
    return fc.simulate(task, fc.create("solver", "qmdp"), episodes=episodes, seed=seed,
                       record=True)


def test_recorded_run_to_evidence_and_x_m(tmp_path: Path) -> None:
    model = fc.create("task", "vip-escort-sensors")
    split = split_by_state(model.tabular())
    good = observed_episodes_of(recorded(0.85), split)
    assert good.n_observations > 0 and good.n_sensors == 9
    path = write_observed_episodes(tmp_path / "e.json", good)
    assert read_observed_episodes(path).episodes == good.episodes
    factor = fc.create("factor", "observation-surprise")
    res = factor.assess(ObservationEvidence.from_task(model, good))
    assert -1.0 <= res.value <= 1.0 and res.inputs["observations"] == good.n_observations
    bad = observed_episodes_of(recorded(0.3, episodes=80), split)
    worse = factor.assess(ObservationEvidence.from_task(model, bad))
    assert worse.value < 0.9 and worse.inputs["z_tp"] < 0


def test_famsec_factor_and_an_assessment_file(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    model = fc.create("task", "vip-escort-sensors")
    eps = observed_episodes_of(recorded(0.85, episodes=20), split_by_state(model.tabular()))
    path = write_observed_episodes(tmp_path / "e.json", eps)
    assert cli.main(["factor", "x_M", "--observed-episodes", str(path), "--task",
                     "vip-escort-sensors", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["factor"] == "observation-surprise" and out["kind"] == "x_M"
    toml = tmp_path / "a.toml"
    toml.write_text('schema = 1\nepisodes = 5\nseed = 0\n[task]\nname = "vip-escort-sensors"\n'
                    '[[candidates]]\nlabel = "qmdp"\nsolver = "qmdp"\n'
                    '[evidence.x_M]\nsource = "observed-episodes-file"\npath = "e.json"\n')
    from famsec_core.assessment import load

    assessment = load(toml)
    report = assessment.run()
    (cand,) = report.candidates
    assert cand.report["x_M"].factor == "observation-surprise"
    assert np.isfinite(cand.report["x_M"].value)
