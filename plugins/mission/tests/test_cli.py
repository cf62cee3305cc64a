"""`famsec mission` end to end: the table, --json, saved observations, one-line errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

import famsec_core as fc
from famsec_core import FACTOR_KINDS, HistoryStore, SelfConfidenceReport
from famsec_core.assessment import (
    Assessment,
    Candidate,
    Command,
    ComponentChoice,
    FactorChoice,
    HistoryFile,
    SimulatedField,
    SimulatedTrusted,
    loads,
)
from famsec_core.cli import main
from famsec_core.observations import simulate_observations, write_observations

from .conftest import CAUTIOUS, small_mcts

BASE = ["mission", "--solver", "mcts", "-s", "depth=3", "-s", "iterations=60",
        "-s", "exploration=1000", "--trusted-solver", "value-iteration",
        "--episodes", "20", "--seed", "1", "--workers", "1", "--no-store",
        "-F", "x_Q:resamples=100", "-F", "x_O:resamples=100"]
#: x_P's parameter, given with --history only (without it, x_P is not assessed and the
#: option is refused).
X_P = ["-F", "x_P:resamples=100"]


def test_command_is_registered() -> None:
    assert "mission" in {c.name for c in fc.get_registry().commands()}


def test_table_then_json_from_an_observations_file(tmp_path, capsys, command,
                                                   history_file) -> None:
    history = tmp_path / "past.db"
    shutil.copy(history_file, history)
    rc = main([*BASE, "--command", command, "--simulate-observations", "200",
               "--world-param", "p_trans=0.7", "--history", str(history), "--record-history",
               *X_P])
    out = capsys.readouterr().out
    assert rc == 0
    lines = out.splitlines()
    assert lines[0] == "task: vip-escort   solver: mcts"
    rows = [line.split()[0] for line in lines[3:8]]
    assert rows == list(FACTOR_KINDS)
    assert "clearly understood" in out and "simulated: 200 transitions" in out
    assert "history: 'mcts': appended" in out

    model = fc.create("task", "vip-escort", **CAUTIOUS)
    world = fc.create("task", "vip-escort", **CAUTIOUS, p_trans=0.7)
    obs = tmp_path / "field.jsonl"
    write_observations(obs, simulate_observations(model, world, small_mcts(), transitions=200,
                                                  seed=1))
    rc = main([*BASE, "--command", command, "--observations", str(obs),
               "--history", str(history), *X_P, "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0
    report = SelfConfidenceReport.from_json(doc)
    assert tuple(f.kind for f in report.factors) == FACTOR_KINDS
    assert all(f.in_range for f in report.factors)
    assert report["x_M"].inputs["window"] == 200
    assert report["x_M"].inputs["source"] == f"file {str(obs)!r}"
    # the candidate's run is the one the first call recorded: it is not its own past
    assert len(HistoryStore(history)) == 4
    assert report["x_P"].inputs["history"] == 3  # the three earlier runs
    assert any(n.startswith("x_P of 'mcts': left out 1 recorded run(s) identical")
               for n in report.notes)
    assert report["x_Q"].inputs["trusted_run"]["n"] == 20
    assert any(n.startswith("reward range for x_Q: r_L = ") for n in report.notes)
    assert report.to_json() == doc


def test_rerun_with_record_history_is_not_its_own_past(tmp_path, capsys, command) -> None:
    # the README's `famsec mission ... --history past.db --record-history`, twice
    history = tmp_path / "past.db"
    args = [*BASE, *X_P, "--command", command, "--history", str(history), "--record-history",
            "--json"]
    reports = []
    for _ in range(2):
        assert main(args) == 0
        reports.append(SelfConfidenceReport.from_json(json.loads(capsys.readouterr().out)))
    first, second = reports
    assert len(HistoryStore(history)) == 1
    for rep in reports:
        assert rep["x_P"].label == "no information" and rep["x_P"].value == 0.0
    assert second["x_P"] == first["x_P"] and second["x_P"].value != second["x_O"].value
    assert any(n.startswith("x_P of 'mcts': left out 1 recorded run(s) identical")
               for n in second.notes)


def test_surrogate_and_missing_evidence(capsys, command, surrogate_file) -> None:
    args = [a for a in BASE if a not in ("--trusted-solver", "value-iteration")]
    rc = main([*args, "--command", command, "--surrogate", str(surrogate_file), "--json"])
    report = SelfConfidenceReport.from_json(json.loads(capsys.readouterr().out))
    assert rc == 0
    assert [f.kind for f in report.factors] == ["x_I", "x_Q", "x_O"]
    assert report["x_Q"].inputs["surrogate"]["file"] == str(surrogate_file)
    assert "x_M is left out: no observations declared" in report.notes
    assert "x_P is left out: no history declared" in report.notes


@pytest.mark.parametrize("extra, match", [
    (["--command", ""], "is empty"),
    (["--command", "go", "--history", "missing.db"], "does not exist"),
    (["--command", "go", "--observations", "missing.jsonl"], "does not exist"),
    (["--command", "go", "--world-param", "p_trans=0.5"], "goes with --simulate-observations"),
    (["--interpreter", "vip-escort-profiles"], "--interpreter goes with --command"),
    (["--command", "go", "--interpreter", "vip"], "--interpreter: no interpreter named 'vip'"),
    (["--command", "go", "--simulate-observations", "9", "--world-param", "p_tran=0.5"],
     "did you mean 'p_trans'"),
    (["--command", "go", "--simulate-observations", "9", "--world-param", "network=medium"],
     "--world-param: these world parameters change the task's states or actions"),
    (["--command", "go", "--trusted-solver", "mctz"], "did you mean 'mcts'"),
    (["--command", "go", "--history", "no/such/past.db", "--record-history"],
     "--history: cannot create history"),
    (["--command", "go", "--factor", "x_O=solver-quality"],
     "--factor/-F: factor 'solver-quality' measures x_Q, not x_O"),
    (["--command", "go", "--simulate-observations", "x"], "is not an integer"),
    (["--command", "go", "--simulate-observations", "9", "--world-param", "p_trans=2"],
     "p_trans"),
    (["--command", "go", "--record-history"], "needs --history"),
    (["--command", "go", "--solver-input", "depth=3"], "goes with --surrogate"),
    (["--command", "go", "--factor", "x_O"], "expected KEY=VALUE"),
    (["--command", "go", "--factor", "x_X=goa"], "not a factor kind"),
    (["--command", "go", "-F", "x_Q=3"], "expected KIND:KEY=VALUE"),
    (["--command", "go", "-t", "p_trans"], "p_trans"),
    (["--command", "go", "--episodes", "0"], "--episodes 0"),
    (["--command", "go", "--solver", "mctz"], "did you mean 'mcts'"),
    (["--command", "go", "--trusted-episodes", "0"], "--trusted-episodes 0"),
])
def test_errors_are_one_line_exit_2(tmp_path, monkeypatch, capsys, extra, match) -> None:
    monkeypatch.chdir(tmp_path)
    rc = main([*BASE, *extra])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("famsec: error: ") and match in err, err


def test_the_options_declare_one_assessment(tmp_path, capsys, command) -> None:
    history = tmp_path / "past.db"
    args = [*BASE, *X_P, "--command", command, "--trusted-episodes", "40",
            "--simulate-observations", "300", "--world-param", "p_trans=0.7", "--history",
            str(history), "--record-history", "-t", "p_trans=0.8"]
    assert main([*args, "--toml"]) == 0
    declared = loads(capsys.readouterr().out)
    assert declared == Assessment(
        task=ComponentChoice("vip-escort", {"p_trans": 0.8}),
        candidates=(Candidate("mcts", "mcts", {"depth": 3, "iterations": 60,
                                                "exploration": 1000.0}),),
        trusted=SimulatedTrusted("value-iteration", label="value-iteration", episodes=40),
        factors={k: FactorChoice(params={"resamples": 100}) for k in ("x_Q", "x_O", "x_P")},
        evidence={"x_I": Command(command, "vip-escort-profiles"),
                  "x_M": SimulatedField({"p_trans": 0.7}, 300),
                  "x_P": HistoryFile(history, record=True)},
        episodes=20, seed=1)
    assert not history.exists()  # --toml runs nothing


def test_trusted_episodes_and_no_command(capsys) -> None:
    assert main([*BASE, "--trusted-episodes", "30", "--json"]) == 0
    report = SelfConfidenceReport.from_json(json.loads(capsys.readouterr().out))
    assert [f.kind for f in report.factors] == ["x_Q", "x_O"]
    assert report["x_Q"].inputs["trusted_run"]["n"] == 30
    assert report["x_Q"].inputs["candidate_run"]["n"] == 20
    assert "x_I is left out: no command declared" in report.notes


def test_any_task(capsys) -> None:
    if "bandit" not in fc.get_registry().names("task"):
        pytest.skip("needs the example bandit plugin")
    assert main(["mission", "--task", "bandit", "--solver", "epsilon-greedy", "--episodes",
                 "20", "--no-store", "--workers", "1", "--json"]) == 0
    report = SelfConfidenceReport.from_json(json.loads(capsys.readouterr().out))
    assert report.task["name"] == "bandit" and [f.kind for f in report.factors] == ["x_O"]
    assert "x_Q is left out: no trusted reference declared" in report.notes


def test_unreadable_history_is_one_line(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.db"
    bad.write_text("not a database")
    assert main([*BASE, *X_P, "--command", "go", "--history", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not an SQLite database" in err


def test_every_option_is_documented() -> None:
    import argparse

    from famsec_mission import cli

    parser = argparse.ArgumentParser()
    cli.add_parser(parser)
    doc = (Path(__file__).resolve().parents[3] / "docs" / "mission.md").read_text()
    options = [s for a in parser._actions for s in a.option_strings
               if s.startswith("--") and s != "--help"]
    missing = [o for o in options if f"`{o}" not in doc]
    assert not missing, f"docs/mission.md does not document {missing}"


def test_the_same_mission_gives_an_equal_report(tmp_path, capsys, command) -> None:
    args = [a for a in BASE if a != "--no-store"]
    reports = []
    for workers in ("1", "2"):
        argv = [*args, "--store", str(tmp_path / "store"), "--command", command, "--json"]
        argv[argv.index("--workers") + 1] = workers
        assert main(argv) == 0
        reports.append(SelfConfidenceReport.from_json(json.loads(capsys.readouterr().out)))
    assert reports[0] == reports[1]  # served by the store the second time, other workers


def test_history_is_written_only_with_record_history(tmp_path) -> None:
    # Read alone, --history is an input (a history in a read-only place, or the same file
    # as another input, is fine); with --record-history it is checked as written too.
    from famsec_core.cli import build_parser
    from famsec_core.cli.paths import declared_paths

    h = str(tmp_path / "past.db")
    args = build_parser().parse_args(["mission", "--solver", "mcts", "--history", h])
    roles = {p.option: p.role for p in declared_paths(args)}
    assert roles["history"] == "input"
    assert main(["mission", "--solver", "mcts", "--observations", h, "--history", h,
                 "--record-history"]) == 2
