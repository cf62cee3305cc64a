"""`famsec mission` end to end: the table, --json, saved observations, one-line errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

import famsec_core as fc
from famsec_core import FACTOR_KINDS, HistoryStore, SelfConfidenceReport
from famsec_core.cli import main
from famsec_core.observations import read_observations

BASE = ["mission", "--solver", "mcts", "-s", "depth=3", "-s", "iterations=60",
        "-s", "exploration=1000", "--trusted-solver", "value-iteration",
        "--episodes", "20", "--seed", "1", "--workers", "1", "--no-store",
        "-F", "x_Q:resamples=100", "-F", "x_O:resamples=100", "-F", "x_P:resamples=100"]


def test_command_is_registered() -> None:
    assert "mission" in {c.name for c in fc.get_registry().commands()}


def test_table_then_json_from_saved_observations(tmp_path, capsys, command,
                                                 history_file) -> None:
    history = tmp_path / "past.db"
    shutil.copy(history_file, history)
    obs = tmp_path / "field.jsonl"
    rc = main([*BASE, "--command", command, "--simulate-observations", "200",
               "--world-param", "p_trans=0.7", "--save-observations", str(obs),
               "--history", str(history), "--record-history"])
    out = capsys.readouterr().out
    assert rc == 0
    lines = out.splitlines()
    assert lines[0] == "task: vip-escort   solver: mcts"
    rows = [line.split()[0] for line in lines[3:8]]
    assert rows == list(FACTOR_KINDS)
    assert "clearly understood" in out and "written to" in out and "appended" in out
    assert len(read_observations(obs)) == 200

    rc = main([*BASE, "--command", command, "--observations", str(obs),
               "--history", str(history), "--json"])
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
    assert any(n.startswith("x_P: left out 1 run identical to this one") for n in report.notes)
    assert report["x_Q"].inputs["trusted_run"]["n"] == 20
    assert report.to_json() == doc


def test_rerun_with_record_history_is_not_its_own_past(tmp_path, capsys, command) -> None:
    # the README's `famsec mission ... --history past.db --record-history`, twice
    history = tmp_path / "past.db"
    args = [*BASE, "--command", command, "--history", str(history), "--record-history",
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
    assert any(n.startswith("x_P: left out 1 run identical") for n in second.notes)


def test_surrogate_and_missing_evidence(capsys, command, surrogate_file) -> None:
    args = [a for a in BASE if a not in ("--trusted-solver", "value-iteration")]
    rc = main([*args, "--command", command, "--surrogate", str(surrogate_file), "--json"])
    report = SelfConfidenceReport.from_json(json.loads(capsys.readouterr().out))
    assert rc == 0
    assert [f.kind for f in report.factors] == ["x_I", "x_Q", "x_O"]
    assert report["x_Q"].inputs["surrogate"]["file"] == str(surrogate_file)
    assert any(n.startswith("x_M not assessed") for n in report.notes)
    assert any(n.startswith("x_P not assessed") for n in report.notes)


@pytest.mark.parametrize("extra, match", [
    (["--command", ""], "is empty"),
    (["--command", "go", "--history", "missing.db"], "does not exist"),
    (["--command", "go", "--observations", "missing.jsonl"], "does not exist"),
    (["--command", "go", "--world-param", "p_trans=0.5"], "go with --simulate-observations"),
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
])
def test_errors_are_one_line_exit_2(tmp_path, monkeypatch, capsys, extra, match) -> None:
    monkeypatch.chdir(tmp_path)
    rc = main([*BASE, *extra])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("famsec: error: ") and match in err, err


def test_unreadable_history_is_one_line(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.db"
    bad.write_text("not a database")
    assert main([*BASE, "--command", "go", "--history", str(bad)]) == 2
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
