"""``famsec simulate`` and ``famsec solve`` on the VIP escort with value iteration."""

from __future__ import annotations

import json

import numpy as np
import pytest

from famsec_core.cli import main
from famsec_core.store import ResultStore
from famsec_core.values import RewardDistribution

pytest.importorskip("famsec_vip_escort")
pytest.importorskip("famsec_value_iteration")

#: The example of issue 3, on the original network.
EXAMPLE = ["simulate", "--task", "vip-escort", "-t", "network=original", "-t", "p_trans=0.8",
           "-t", "discount=0.95", "-t", "rwd_exit=2000", "-t", "rwd_caught=-2000",
           "-t", "rwd_sense=-100", "-t", "max_steps=100", "--solver", "value-iteration",
           "--episodes", "250", "--seed", "0"]


def _run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def _json(capsys, argv):
    code, out, err = _run(capsys, [*argv, "--json"])
    assert code == 0, err
    return json.loads(out)


def test_issue_example_prints_its_distribution(capsys, tmp_path):
    res = _json(capsys, [*EXAMPLE, "--store", str(tmp_path)])
    assert res["n"] == 250 and len(res["samples"]) == 250
    samples = np.array(res["samples"])
    assert res["mean"] == pytest.approx(samples.mean())
    assert res["std"] == pytest.approx(samples.std(ddof=1))
    assert set(res["outcomes"]) == {"exit", "caught", "timeout"}
    assert sum(res["outcomes"].values()) == 250
    assert res["outcomes"]["exit"] > res["outcomes"]["caught"]
    assert res["path"] == "batch" and res["store"]["hit"] is False
    again = _json(capsys, [*EXAMPLE, "--store", str(tmp_path), "--out",
                           str(tmp_path / "d.json")])
    assert again["store"]["hit"] is True and again["samples"] == res["samples"]
    # An episode of k steps scores the final reward plus k - 1 step costs of -100.
    final = {"exit": 2000, "caught": -2000, "timeout": -100}
    table = json.loads((tmp_path / "d.json").read_text())["episode_table"]
    names = table["outcome_names"]
    for reward, code, steps in zip(table["reward"], table["outcome"], table["steps"],
                                   strict=True):
        assert reward == final[names[code]] - 100 * (steps - 1)


def test_workers_do_not_change_samples(capsys):
    one = _json(capsys, [*EXAMPLE, "--workers", "1", "--no-store"])
    two = _json(capsys, [*EXAMPLE, "--workers", "2", "--no-store"])
    assert one["samples"] == two["samples"] and one["outcomes"] == two["outcomes"]
    assert two["workers"] == 2


def test_text_output_and_out_file(capsys, tmp_path):
    out = tmp_path / "dist.json"
    code, text, err = _run(capsys, [*EXAMPLE, "--no-store", "--record", "--out", str(out),
                                    "--episodes", "20"])
    assert code == 0, err
    assert "20 episodes, seed 0" in text and "outcomes" in text and "mean" in text
    doc = json.loads(out.read_text())
    table = doc["episode_table"]
    assert doc["n"] == 20 and table["n"] == 20 and len(table["steps"]) == 20
    states = table["per_state"]["states"]
    assert states["shape"] == [sum(table["steps"]) + 20, 2] and states["data"][:2] == [1, 4]
    first = RewardDistribution.from_json(doc).episode(0)
    assert len(first.states) == first.steps + 1 and first.states[0] == (1, 4)
    assert doc["provenance"]["record"] is True
    assert doc["provenance"]["versions"]["task"]["distribution"] == "famsec"
    assert [p.name for p in tmp_path.iterdir()] == ["dist.json"]  # no temp file left


def test_no_store_writes_nothing(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("FAMSEC_STORE", str(tmp_path / "default"))
    _json(capsys, [*EXAMPLE, "--episodes", "5", "--no-store"])
    assert not (tmp_path / "default").exists()
    res = _json(capsys, [*EXAMPLE, "--episodes", "5"])
    assert res["store"]["root"] == str(tmp_path / "default")
    assert ResultStore(tmp_path / "default").info().entries == 1


@pytest.mark.parametrize(("change", "message"), [
    (["--episodes", "0"], "--episodes 0 must be an integer from 1 to 1000000000"),
    (["--episodes", "10000000000"], "--episodes 10000000000 must be an integer from 1 to"),
    (["--episodes", "many"], "--episodes 'many' is not an integer"),
    (["--workers", "0"], "--workers 0 must be an integer >= 1"),
    (["--seed", "-1"], "--seed -1 must be an integer >= 0"),
    (["--task", "vip-escrot"], "did you mean 'vip-escort'"),
    (["--solver", "value-iteraton"], "did you mean 'value-iteration'"),
    (["-t", "p_tran=0.5"], "did you mean 'p_trans'"),
    (["-t", "p_trans=1.5"], "p_trans"),
    (["-t", "discount=1"], "discount"),
    (["-s", "epsilon=-1"], "epsilon"),
    (["--out", "/nonexistent-folder/x.json"], "does not exist"),
])
def test_bad_input_is_one_line_exit_2(capsys, tmp_path, change, message):
    code, out, err = _run(capsys, [*EXAMPLE, "--store", str(tmp_path / "s"), *change])
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("famsec: error: ") and message in err
    assert "Traceback" not in err and out == ""
    assert not (tmp_path / "s").exists()  # failed before any work


def test_out_is_a_folder(capsys, tmp_path):
    code, _, err = _run(capsys, [*EXAMPLE, "--no-store", "--out", str(tmp_path)])
    assert code == 2 and "is a folder" in err


def test_store_that_is_a_file(capsys, tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    code, _, err = _run(capsys, [*EXAMPLE, "--store", str(f)])
    assert code == 2 and "is a file" in err


def test_default_store_that_is_a_file_warns_and_runs_without_it(capsys, tmp_path,
                                                               monkeypatch):
    f = tmp_path / "f"
    f.write_text("x")
    monkeypatch.setenv("FAMSEC_STORE", str(f))
    code, out, err = _run(capsys, [*EXAMPLE, "--episodes", "3", "--json"])
    assert code == 0, err
    assert err.startswith("famsec: warning: ") and "is a file" in err
    assert "running without the result store" in err and err.count("\n") == 1
    assert json.loads(out)["store"] is None and f.read_text() == "x"


def test_solve_reports_what_value_iteration_knows(capsys):
    argv = ["solve", "--task", "vip-escort", "-t", "network=original", "-t", "p_trans=0.8",
            "--solver", "value-iteration"]
    code, text, err = _run(capsys, argv)
    assert code == 0, err
    assert "value_at_start" in text and "sweeps" in text and "solved in" in text
    res = _json(capsys, argv)
    info = res["info"]
    assert info["sweeps"] >= 1 and info["converged"] is True
    assert np.isfinite(info["value_at_start"]) and info["solve_time_s"] >= 0
    assert res["task"]["params"]["p_trans"] == 0.8


def test_solve_bad_input(capsys):
    code, _, err = _run(capsys, ["solve", "--task", "vip-escort", "--solver", "nope"])
    assert code == 2 and "no solver named 'nope'" in err
    code, _, err = _run(capsys, ["solve", "--task", "vip-escort", "--solver",
                                 "value-iteration", "-s", "epsilon"])
    assert code == 2 and "KEY=VALUE" in err
