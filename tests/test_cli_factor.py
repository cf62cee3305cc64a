"""``famsec factor`` end to end: JSON output, --describe, and every bad input of issue 2."""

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
    (["factor", "x_O", "--samples", "{empty}"], "holds no numbers"),
    (["factor", "x_O", "--samples", "{header_only}"], "holds no numbers"),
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
