"""``famsec factor`` end to end: every factor kind from files or arguments, JSON output,
--describe, and the bad inputs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from famsec_core.cli import main


def write(path: Path, lines: list[str]) -> str:
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(path)


@pytest.fixture
def files(tmp_path: Path) -> dict[str, str]:
    rng = np.random.default_rng(0)
    t = [f"{v:.0f}" for v in rng.normal(900, 300, 120)]
    c = [f"{v:.0f}" for v in rng.normal(700, 500, 120)]
    return {
        "r": write(tmp_path / "r.csv", ["reward", "-10", "10", "10", "10"]),
        "t": write(tmp_path / "t.csv", ["reward", *t]),
        "c": write(tmp_path / "c.csv", ["reward", *c]),
        "nan": write(tmp_path / "nan.csv", ["reward", "1", "nan", "3"]),
        "inf": write(tmp_path / "inf.csv", ["1", "-inf"]),
        "empty": write(tmp_path / "empty.csv", []),
        "header_only": write(tmp_path / "header.csv", ["reward"]),
        "word": write(tmp_path / "word.csv", ["reward", "1", "two", "3"]),
        "same": write(tmp_path / "same.csv", ["5", "5"]),
        "missing": str(tmp_path / "nope.csv"),
        "ragged": write(tmp_path / "ragged.csv", ["episode,reward", "0,5", "7"]),
        "no_reward": write(tmp_path / "no_reward.csv", ["episode,score", "0,5"]),
        "two_numbers": write(tmp_path / "two.csv", ["0,5", "1,7"]),
        "bad_json": write(tmp_path / "bad.json", ["{samples: [1]}"]),
        "no_samples": write(tmp_path / "none.json", ['{"mean": 3}']),
        "obs": write(tmp_path / "obs.jsonl", ['{"state": [1, 4], "action": 0, '
                                             '"next_state": [2, 5]}'] * 3),
        "bad_obs": write(tmp_path / "bad.jsonl", [
            '{"state": [1, 4], "action": 0, "next_state": [2, 5]}',
            '{"state": [14, 5], "action": 0, "next_state": [2, 5]}']),
    }


def run_json(argv: list[str], capsys) -> dict:
    code = main(argv)
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


def test_x_o_json(files, capsys):
    res = run_json(["factor", "x_O", "--samples", files["r"], "--param", "theta=0",
                    "--json"], capsys)
    assert {"factor", "value", "label", "inputs"} <= set(res)
    assert res["factor"] == "upm-lpm" and res["kind"] == "x_O"
    assert res["value"] == pytest.approx(0.5) and res["label"] == "favourable"
    assert res["inputs"]["UPM"] == 7.5 and res["inputs"]["LPM"] == 2.5


def test_x_q_json(files, capsys):
    res = run_json(["factor", "x_Q", "--trusted", files["t"], "--candidate", files["c"],
                    "--reward-range", "-11100", "1800", "--json"], capsys)
    assert {"factor", "value", "label", "inputs"} <= set(res)
    assert res["factor"] == "solver-quality" and 0 < res["value"] < 1
    i = res["inputs"]
    assert i["reward_range"] == {"low": -11100.0, "high": 1800.0, "width": 12900.0,
                                 "source": "--reward-range"}
    for key in ("mu_t", "s_t", "n_t", "mu_c", "s_c", "n_c", "H2", "dmu", "f", "q"):
        assert key in i
    assert i["n_t"] == i["n_c"] == 120
    assert res["interval"]["low"] <= res["value"] <= res["interval"]["high"]


def test_x_q_default_range_and_named_factors(files, capsys):
    res = run_json(["factor", "solver-quality-empirical", "--trusted", files["t"],
                    "--candidate", files["c"], "--param", "bins=20", "--json"], capsys)
    assert res["inputs"]["reward_range"]["source"] == "min/max of both files"
    assert res["inputs"]["binning"]["bins"] == 20
    res = run_json(["factor", "goa", "--samples", files["r"], "--param", "edges=0",
                    "--json"], capsys)
    assert res["value"] == pytest.approx(0.5)     # 2 P(R >= 0) - 1 = 2 * 3/4 - 1


def test_text_output(files, capsys):
    assert main(["factor", "x_O", "--samples", files["r"]]) == 0
    out = capsys.readouterr().out
    assert out.startswith("x_O (upm-lpm) = 0.5000  favourable  95% interval")
    assert main(["factor", "x_O", "--samples", files["r"], "-p", "level=0.8"]) == 0
    assert "  80% interval [" in capsys.readouterr().out


@pytest.mark.parametrize("name", ["x_Q", "x_O", "solver-quality-empirical", "goa"])
def test_describe(name, capsys):
    assert main(["factor", name, "--describe"]) == 0
    out = capsys.readouterr().out
    assert "| parameter | type | default | allowed | meaning |" in out
    assert "| `resamples` | int | `1000` |" in out


BAD = [
    (["factor", "x_O", "--samples", "{nan}"], "not a finite number"),
    (["factor", "x_O", "--samples", "{inf}"], "not a finite number"),
    (["factor", "x_O", "--samples", "{empty}"], "holds no rewards; expected JSON from"),
    (["factor", "x_O", "--samples", "{header_only}"], "holds no rewards"),
    (["factor", "x_O", "--samples", "{ragged}"],
     "ragged.csv:3: 1 cells; expected 2, as the header has"),
    (["factor", "x_O", "--samples", "{no_reward}"],
     "no_reward.csv:1: the header (episode, score) has no 'reward' column"),
    (["factor", "x_O", "--samples", "{two_numbers}"],
     "two.csv:1: 2 numbers and no header; expected one number per line"),
    (["factor", "x_O", "--samples", "{bad_json}"], "bad.json:1: not valid JSON"),
    (["factor", "x_O", "--samples", "{no_samples}"], "has no 'samples' array"),
    (["factor", "x_O", "--samples", "{r}", "--trusted", "{t}"],
     "--trusted is x_Q evidence; factor 'upm-lpm' (x_O) takes --samples FILE"),
    (["factor", "x_M", "--observations", "{obs}"],
     "needs --observations FILE and --task NAME"),
    (["factor", "x_M", "--observations", "{bad_obs}", "--task", "vip-escort"],
     "bad.jsonl:2: state: [14, 5] is not a state"),
    (["factor", "x_M", "--observations", "{missing}", "--task", "vip-escort"],
     "does not exist"),
    (["factor", "x_M", "--observations", "{obs}", "--task", "vip-escort", "-t", "p_trans=2"],
     "p_trans"),
    (["factor", "x_P", "--history", "{missing}", "--task", "vip-escort"], "does not exist"),
    (["factor", "x_P", "--task", "vip-escort"], "needs --history FILE and --task NAME"),
    (["factor", "x_P", "--history", "{obs}", "--task", "vip-escort", "-s", "depth=3"],
     "-s/--solver-param goes with --solver NAME"),
    (["factor", "x_I"], "needs --command TEXT"),
    (["factor", "x_I", "--command", "  "], "is empty"),
    (["factor", "x_I", "--command", "go", "--interpreter", "vip"], "no interpreter named 'vip'"),
    (["factor", "gaussian-surprise-index", "--observations", "{obs}"],
     "cannot read from files or arguments"),
    (["factor", "x_O", "--samples", "{word}"], "'two' is not a number"),
    (["factor", "x_O", "--samples", "{missing}"], "does not exist"),
    (["factor", "x_Q", "--trusted", "{t}", "--candidate", "{c}", "--reward-range", "5", "5"],
     "LO < HI"),
    (["factor", "x_Q", "--trusted", "{t}", "--candidate", "{c}", "--reward-range", "9", "1"],
     "LO < HI"),
    (["factor", "x_Q", "--trusted", "{t}", "--candidate", "{c}", "--reward-range", "a", "1"],
     "--reward-range LO 'a' is not a number"),
    (["factor", "x_Q", "--trusted", "{t}", "--candidate", "{c}", "--reward-range", "0", "nan"],
     "must be finite"),
    (["factor", "x_Q", "--trusted", "{same}", "--candidate", "{same}"],
     "give --reward-range LO HI"),
    (["factor", "x_Q", "--trusted", "{t}", "--candidate", "{nan}"], "not a finite number"),
    (["factor", "x_Q", "--trusted", "{missing}", "--candidate", "{c}"], "does not exist"),
    (["factor", "x_Q", "--trusted", "{t}"], "needs --trusted FILE and --candidate FILE"),
    (["factor", "x_O"], "needs --samples FILE"),
    (["factor", "x_O", "--samples", "{r}", "--param", "theat=0"], "did you mean 'theta'"),
    (["factor", "x_O", "--samples", "{r}", "--param", "theta=abc"], "cannot parse 'abc'"),
    (["factor", "x_O", "--samples", "{r}", "--param", "theta=nan"], "finite number"),
    (["factor", "x_O", "--samples", "{r}", "--param", "theta"], "expected KEY=VALUE"),
    (["factor", "x_O", "--samples", "{r}", "--param", "k=-1"], "'k'"),
    (["factor", "x_O", "--samples", "{r}", "--param", "form=abs"], "'form'"),
    (["factor", "x_Q", "--trusted", "{t}", "--candidate", "{c}", "--param", "alpha=x"],
     "cannot parse 'x'"),
    (["factor", "x_Q", "--trusted", "{t}", "--candidate", "{c}", "--param",
      "slightly_less_below=0.1"], "must not decrease"),
    (["factor", "goa", "--samples", "{r}", "--param", "edges=1,0"], "strictly ascending"),
    (["factor", "goa", "--samples", "{r}", "--param", "edges=-inf,0"], "not finite"),
    (["factor", "goa", "--samples", "{r}", "--param", "z_star=5"], "z_star"),
    (["factor", "x_W", "--samples", "{r}"], "no factor named 'x_W'"),
]


@pytest.mark.parametrize("argv, message", BAD, ids=[" ".join(a[1:3]) + f" {i}"
                                                      for i, (a, _) in enumerate(BAD)])
def test_bad_input_exits_2_with_one_line(argv, message, files, capsys):
    code = main([a.format(**files) for a in argv])
    out = capsys.readouterr()
    assert code == 2
    lines = out.err.strip().splitlines()
    assert len(lines) == 1, out.err
    assert lines[0].startswith("famsec: error: ") and message in lines[0]
    assert "Traceback" not in out.err and out.out == ""


# --------------------------------------------------------------------------- reward files


def test_a_csv_is_read_by_its_reward_column(tmp_path, files, capsys):
    with_episodes = write(tmp_path / "e.csv", ["episode,reward", "0,-10", "1,10", "2,10",
                                               "3,10"])
    bare = write(tmp_path / "bare.txt", ["# rewards", "-10", "", "10", "10", "10"])
    expected = run_json(["factor", "x_O", "--samples", files["r"], "--json"], capsys)
    for path in (with_episodes, bare):
        res = run_json(["factor", "x_O", "--samples", path, "--json"], capsys)
        assert res["value"] == expected["value"] and res["inputs"]["n"] == 4


def test_the_json_of_famsec_simulate_is_read(tmp_path, capsys):
    out = tmp_path / "run.json"
    sim = ["simulate", "--task", "vip-escort", "--solver", "value-iteration", "--episodes",
           "30", "--seed", "3", "--no-store", "--workers", "1"]
    assert main([*sim, "--out", str(out)]) == 0
    capsys.readouterr()
    samples = run_json([*sim, "--json"], capsys)["samples"]
    csv = write(tmp_path / "run.csv", ["reward", *map(str, samples)])
    from_out = run_json(["factor", "x_O", "--samples", str(out), "--json"], capsys)
    from_csv = run_json(["factor", "x_O", "--samples", csv, "--json"], capsys)
    assert from_out["value"] == from_csv["value"] and from_out["inputs"]["n"] == 30


def test_the_formats_are_listed_in_the_help(capsys):
    with pytest.raises(SystemExit):
        main(["factor", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "JSON from `famsec simulate --out` or `--json`" in text and "'reward' column" in text


# --------------------------------------------------------------------------- x_M, x_P, x_I


def test_x_m_from_an_observations_file(tmp_path, capsys):
    import famsec_core as fc
    from famsec_core.observations import simulate_observations, write_observations

    model = fc.create("task", "vip-escort")
    window = simulate_observations(model, model, fc.create("solver", "value-iteration"),
                                   transitions=300, seed=0)
    path = tmp_path / "field.jsonl"
    write_observations(path, window)
    res = run_json(["factor", "x_M", "--observations", str(path), "--task", "vip-escort",
                    "-p", "resamples=50", "--json"], capsys)
    assert res["kind"] == "x_M" and res["inputs"]["window"] == 300
    assert res["value"] > 0.5  # drawn from the model itself
    slipped = run_json(["factor", "x_M", "--observations", str(path), "--task", "vip-escort",
                        "-t", "p_trans=0.3", "-p", "resamples=50", "--json"], capsys)
    assert slipped["value"] < res["value"]


def test_x_p_from_a_history_file(tmp_path, capsys):
    import famsec_core as fc
    from famsec_core import HistoryStore
    from famsec_core.engine import simulate

    path = tmp_path / "past.db"
    store = HistoryStore(path)
    vi = fc.create("solver", "value-iteration")
    for i, p in enumerate((0.7, 0.8, 0.9)):
        simulate(fc.create("task", "vip-escort", p_trans=p), vi, episodes=20, seed=i,
                 workers=1, progress=False, sink=store)
    store.close()
    res = run_json(["factor", "x_P", "--history", str(path), "--task", "vip-escort",
                    "-t", "p_trans=0.8", "--solver", "value-iteration", "-p", "resamples=50",
                    "--json"], capsys)
    assert res["kind"] == "x_P" and res["inputs"]["used"] == 3
    other = run_json(["factor", "x_P", "--history", str(path), "--task", "vip-escort",
                      "--solver", "mcts", "--json"], capsys)
    assert other["label"] == "no information"  # no run of that solver


def test_x_i_from_a_command(capsys):
    command = "Get the VIP out, but no risks: being caught would be a disaster"
    res = run_json(["factor", "x_I", "--command", command, "--interpreter",
                    "vip-escort-profiles", "--json"], capsys)
    assert res["kind"] == "x_I" and res["inputs"]["top"] == "cautious"
    assert main(["factor", "x_I", "--command", "get the VIP out fast", "--interpreter",
                 "vip-escort-profiles"]) == 0
    assert capsys.readouterr().out.startswith("x_I (")
    # Two interpreters are installed (the escort's and FrozenLake's): a command must name one.
    assert main(["factor", "x_I", "--command", "get the VIP out fast"]) == 2
    assert "installed: frozenlake-commands, vip-escort-profiles" in capsys.readouterr().err
