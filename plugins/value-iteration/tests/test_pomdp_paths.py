"""QMDP and the clairvoyant policy from Python, the command line and an assessment file."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import famsec_core as fc
from famsec_core.assessment import Assessment, Candidate, ComponentChoice, SimulatedTrusted
from famsec_core.cli import main

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "assessments" / \
    "qmdp-vs-clairvoyant.toml"


def test_python_simulate_pairs_the_two_solvers() -> None:
    task = fc.create("task", "vip-escort-sensors", world_start="uniform")
    q = fc.simulate(task, fc.create("solver", "qmdp"), episodes=300, seed=1, progress=False)
    c = fc.simulate(task, fc.create("solver", "clairvoyant"), episodes=300, seed=1,
                    progress=False)
    assert q.n == c.n == 300 and q.mean < c.mean
    again = fc.simulate(task, fc.create("solver", "qmdp"), episodes=300, seed=1,
                        progress=False)
    np.testing.assert_array_equal(q.samples, again.samples)


def test_cli_simulate(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "run.json"
    assert main(["simulate", "--task", "vip-escort-sensors", "-t", "world_start=uniform",
                 "-t", "sensors=1,3,5", "--solver", "qmdp", "--episodes", "50", "--seed",
                 "3", "--no-store", "--json", "--record", "--out", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    task = fc.create("task", "vip-escort-sensors", world_start="uniform", sensors=[1, 3, 5])
    want = fc.simulate(task, fc.create("solver", "qmdp"), episodes=50, seed=3, progress=False)
    assert data["samples"] == want.samples.tolist()
    assert out.stat().st_size > 0


@pytest.mark.parametrize(("args", "fragment"), [
    (["--task", "vip-escort-sensors", "-t", "sensors=2,20", "--solver", "qmdp"],
     "sensor node 20 is not in the network"),
    (["--task", "vip-escort-sensors", "-t", "fp=0.9", "--solver", "qmdp"],
     "parameter 'tp': 0.85 is below fp 0.9"),
    (["--task", "vip-escort", "--solver", "qmdp"],
     "solver 'qmdp' cannot solve task 'vip-escort'"),
    (["--task", "vip-escort-sensors", "--solver", "value-iteration"],
     "acts on the full state"),
])
def test_cli_bad_input_is_one_line(args: list[str], fragment: str,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", *args, "--episodes", "5", "--seed", "0", "--no-store"]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and len(err.splitlines()) == 1


def test_cli_runs_the_example_assessment(capsys: pytest.CaptureFixture[str],
                                         tmp_path: Path) -> None:
    small = tmp_path / "small.toml"
    small.write_text(EXAMPLE.read_text().replace("episodes = 300", "episodes = 20"))
    assert main(["run", str(small), "--no-store", "--quiet", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [(c["label"], c["point"]) for c in data["candidates"]] == \
        [("QMDP", "tp=0.6"), ("QMDP", "tp=0.85"), ("QMDP", "tp=1.0")]
    assert {c["run"]["provenance"]["path"] for c in data["candidates"]} == {"batch"}


def test_the_reverse_assessment_clairvoyant_against_qmdp() -> None:
    a = Assessment(task=ComponentChoice("vip-escort-sensors", {"world_start": "uniform"}),
                   candidates=(Candidate("clairvoyant", "clairvoyant", {}),),
                   trusted=SimulatedTrusted("qmdp", label="QMDP"), episodes=60, seed=2)
    result = a.run(progress=False, store=None)
    x_q = result["clairvoyant"]["x_Q"].value
    assert np.isfinite(x_q)
    text = Assessment.to_toml(a)
    assert 'solver = "qmdp"' in text
