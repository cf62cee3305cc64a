"""The bad-input and fault suite (issue 19): every command, every input file format.

Each case is a command line, the exit status it must end with and the class of the error
that reached ``famsec`` (an exception type, recorded as ``main`` maps it to a status;
``SystemExit`` for argparse's usage errors; None for success), never the message's text.
A case may also name a value the one error line must contain (the offending value).
Every failing case must print exactly one ``famsec: error:`` line and no traceback.

The cases run in-process (``famsec_core.cli.main``), so the whole table takes seconds;
the process-level faults (a parent killed under its workers, SIGTERM) are at the end.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import attrs
import numpy as np
import pytest

import famsec_core as fc
from famsec_core import cli, plugins
from famsec_core.cli.paths import PathClashError, UnwritablePathError
from famsec_core.errors import (
    EvidenceError,
    FamsecError,
    ParameterError,
    StoreError,
    UnknownComponentError,
)
from famsec_core.input_errors import (
    InputEvidenceError,
    InputFileError,
    InputParameterError,
    InputStoreError,
)
from famsec_core.store import ResultStore, StoreWarning

OK = None
USAGE = SystemExit


@attrs.frozen
class Case:
    """One command line (``{d}`` is the folder of :func:`files`), what it must end with."""

    id: str
    argv: tuple[str, ...]
    status: int
    error: type[BaseException] | None
    names: str | None = None
    env: tuple[tuple[str, str], ...] = ()


def case(id: str, argv: str, status: int, error: type[BaseException] | None,
         names: str | None = None, **env: str) -> Case:
    return Case(id, tuple(argv.split()), status, error, names, tuple(env.items()))


_TOML = ('schema = 1\nepisodes = 5\nseed = 0\n[task]\nname = "vip-escort"\n'
         '[[candidates]]\nlabel = "vi"\nsolver = "value-iteration"\n')


# -- the files the cases read ----------------------------------------------------------------

@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("faults")
    text = {
        "r.txt": "1\n2\n3\n4\n", "r2.txt": "10\n12\n11\n9\n", "one.txt": "5\n",
        "good.csv": "episode,reward\n0,1\n1,2\n2,3\n",
        "ragged.csv": "episode,reward\n0,1,7\n1,2\n",
        "nocol.csv": "episode,score\n0,1\n1,2\n", "empty.txt": "", "nan.txt": "1\nnan\n3\n",
        "inf.txt": "1\ninf\n", "words.txt": "hello\nworld\n", "huge.txt": "1e308\n-1e308\n",
        "neg.txt": "-5\n-6\n-7\n", **THIN_FILES,
        "garbage.npz": "not an archive", "garbage.json": "{not json",
        "other.json": '{"a": 1}', "obs-bad.jsonl": "not json\n",
        "obs-keys.jsonl": '{"state": [1, 1], "act": 0}\n', "hist.db": "not a database",
        "bad.toml": "schema = [", "unknown.toml": "schema = 1\nbogus = 3\n",
        "net-exit.json": '{"n_nodes": 3, "edges": [[1, 2], [2, 3]], "start": 1, "exit": 9}',
        "net-noedges.json": '{"n_nodes": 3}', "edges3.txt": "1 2 3\n2 3\n",
        "edges-word.txt": "1 x\n", "binary.txt": "",
        "past.toml": _TOML + '[evidence.x_P]\nsource = "history-file"\npath = "past.db"\n'
                     'record = true\n',
        "one-episode.toml": _TOML.replace("episodes = 5", "episodes = 1")
        + '[trusted]\nsolver = "value-iteration"\n',
        "oe-bad.json": '{"format": "famsec-observed-episodes", "version": 1, "episodes": '
                       '[{"actions": [0, 1], "controlled": [0], "ended": false, "bits": []}]}',
        "oe-version.json": '{"format": "famsec-observed-episodes", "version": 9}',
        "oe-good.json": '{"format": "famsec-observed-episodes", "version": 1, "episodes": '
                        '[{"actions": [0], "controlled": [3, 2], "ended": false, '
                        '"bits": ["000000000"]}]}',
        "oe.toml": _TOML + '[evidence.x_M]\nsource = "observed-episodes-file"\n'
                   'path = "oe-bad.json"\n',
        "oe-missing.toml": _TOML + '[evidence.x_M]\nsource = "observed-episodes-file"\n'
                           'path = "oe-none.json"\n',
        "oe-fully-observed.toml": _TOML + '[evidence.x_M]\nsource = '
                                  '"observed-episodes-file"\npath = "oe-good.json"\n',
        "unassessed-x-q.toml": _TOML + "[factors.x_Q]\nparams = {resamples = 10}\n",
        "unassessed-x-p.toml": _TOML + '[factors.x_P]\nname = "past-performance"\n',
        "oe-wrong-factor.toml": _TOML + '[factors.x_M]\nname = "surprise-index"\n'
                                '[evidence.x_M]\nsource = "observed-episodes-file"\n'
                                'path = "oe-good.json"\n',
    }
    for name, content in text.items():
        (d / name).write_text(content)
    (d / "binary.txt").write_bytes(b"\xff\xfe\x00\x01")
    (d / "folder").mkdir()
    (d / "afile").write_text("a regular file")
    np.save(d / "array.npy", np.arange(4.0))
    np.savez(d / "foreign.npz", x=np.arange(3))
    raw = (d / "foreign.npz").read_bytes()
    (d / "truncated.npz").write_bytes(raw[: len(raw) // 2])
    (d / "link.txt").symlink_to(d / "r.txt")
    _model_files(d)
    _schema_files(d)
    return d


def _model_files(d: Path) -> None:
    """A real model file, one edited (checksum fails) and one whose payload is emptied
    with its checksum recomputed (passes the checksum, cannot rebuild)."""
    from famsec_core.surrogates.model_file import _hashed_text

    rng = np.random.default_rng(0)
    X = rng.uniform(0, 1, size=(12, 2))
    model = fc.create("surrogate", "gp", n_restarts=0).fit(
        X, X.sum(axis=1), 0.1 + X[:, 0], ("a", "b"), metadata={"reward_range": (0.0, 3.0)})
    model.save(str(d / "model.json"))
    doc = json.loads((d / "model.json").read_text())
    edited = json.loads(json.dumps(doc))
    edited["content"]["params"]["seed"] = 12345
    (d / "model-edited.json").write_text(json.dumps(edited))
    for name, payload in (("model-empty.json", {}), ("model-shape.json", None)):
        damaged = json.loads(json.dumps(doc))
        if payload is None:  # every array of the payload cut to its first element
            damaged["content"]["payload"] = {
                k: (v[:1] if isinstance(v, list) else v)
                for k, v in damaged["content"]["payload"].items()}
        else:
            damaged["content"]["payload"] = payload
        damaged["sha256"] = hashlib.sha256(
            _hashed_text(damaged["content"]).encode("ascii")).hexdigest()
        (d / name).write_text(json.dumps(damaged))
    for name, scalers in (("model-no-scaler.json", lambda sc: sc.pop("x")),
                          ("model-bad-scaler.json", lambda sc: sc.update(mean={"loc": 1})),
                          ("model-zero-scale.json", lambda sc: sc["x"].update(
                              scale=[0.0] * len(sc["x"]["scale"])))):
        damaged = json.loads(json.dumps(doc))
        scalers(damaged["content"]["scalers"])
        damaged["sha256"] = hashlib.sha256(
            _hashed_text(damaged["content"]).encode("ascii")).hexdigest()
        (d / name).write_text(json.dumps(damaged))


# -- the table ---------------------------------------------------------------------------------

VI = "--task vip-escort --solver value-iteration"
SIM = f"simulate {VI} --episodes 5 --seed 0 --no-store"
XQ = "factor x_Q --trusted {d}/r.txt --candidate {d}/r2.txt"
DS = f"surrogate dataset {VI} --vary p_trans=0.6:0.9 --points 2 --episodes 2 --no-store"
ASSESS = f"assess --surrogate {{d}}/model.json {VI} --episodes 5 --seed 0 --no-store"
MISSION = "mission --solver value-iteration --trusted-solver value-iteration --episodes 5 " \
          "--no-store"

REWARD_FILES = [  # (file, exception, a value the line names)
    ("empty.txt", FamsecError, "empty.txt"), ("nan.txt", FamsecError, "nan"),
    ("inf.txt", FamsecError, "inf"), ("words.txt", FamsecError, "hello"),
    ("ragged.csv", FamsecError, "ragged.csv"), ("nocol.csv", FamsecError, "reward"),
    ("folder", FamsecError, "folder"), ("missing.txt", FamsecError, "missing.txt"),
    ("binary.txt", FamsecError, "binary.txt"),
]
BAD_COUNTS = [("abc", "'abc'"), ("-3", "-3"), ("0", "0"), ("1.5", "1.5"),
              ("1e400", "1e400"), ("10000000000000000000000000", "1000000000")]

CASES: list[Case] = []

# reward files, through every option that reads one
for option, base in (("--samples", "factor x_O"), ("--trusted", "factor x_Q --candidate "
                                                               "{d}/r.txt"),
                     ("--candidate", "factor x_Q --trusted {d}/r.txt")):
    for name, error, names in REWARD_FILES:
        CASES.append(case(f"reward-file-{option[2:]}-{name}", f"{base} {option} {{d}}/{name}",
                          2, error, names))

# counts and seeds, on every command that takes them
for command, option, base in (
        ("simulate", "--episodes", f"simulate {VI} --seed 0 --no-store"),
        ("simulate", "--workers", f"{SIM}"),
        ("simulate", "--seed", f"simulate {VI} --episodes 5 --no-store"),
        ("dataset", "--points", f"surrogate dataset {VI} --vary p_trans=0.6:0.9 --episodes 2 "
                                "--no-store --out {d}/ds.npz"),
        ("dataset", "--episodes", f"surrogate dataset {VI} --vary p_trans=0.6:0.9 --points 2 "
                                  "--no-store --out {d}/ds.npz"),
        ("assess", "--episodes", f"assess --surrogate {{d}}/model.json {VI} --seed 0 "
                                 "--no-store"),
        ("assess", "--workers", ASSESS),
        ("mission", "--episodes", MISSION.replace("--episodes 5 ", "")),
        ("mission", "--workers", MISSION),
        ("reproduce", "--workers", "reproduce 1 --out {d}/rep --store {d}/store")):
    for value, names in BAD_COUNTS:
        if option == "--seed" and value in ("0", "10000000000000000000000000"):
            continue  # a seed may be 0, or any integer below 2**128
        CASES.append(case(f"{command}{option}={value}", f"{base} {option} {value}", 2,
                          ParameterError, names if option != "--seed" else None))
    CASES.append(case(f"{command}{option}-missing-value", f"{base} {option}", 2, USAGE))

# more workers than the machine allows: one line saying the limit
for command, base in (("simulate", SIM), ("assess", ASSESS), ("mission", MISSION),
                      ("run", "run {d}/none.toml"), ("dataset", DS + " --out {d}/ds.npz"),
                      ("reproduce", "reproduce 1 --out {d}/rep --store {d}/store")):
    CASES.append(case(f"{command}-workers-400", f"{base} --workers 400", 2, ParameterError,
                      "400"))

# x_Q's reward range: negative numbers parse, in both spellings; bad ones are one line
for spelling in ("-100 100", "-100,100", "-1e4 1e4", "-1e4,1e4", "-.5e3 5e3", "0 10"):
    CASES.append(case(f"reward-range-ok-{spelling}", f"{XQ} --reward-range {spelling}", 0,
                      OK))
for spelling, error, names in (
        ("1 2 3", FamsecError, "1 2 3"), ("a,b", FamsecError, "a"),
        ("5 1", FamsecError, "5"), ("3 3", FamsecError, "3"), ("-inf 3", FamsecError, "inf"),
        ("-1e4", FamsecError, "-1e4"), ("1,", FamsecError, "1,"), ("nan 1", FamsecError,
                                                                    "nan")):
    CASES.append(case(f"reward-range-bad-{spelling}", f"{XQ} --reward-range {spelling}", 2,
                      error, names))

# too little evidence: refused in one line, or flagged in the table
CASES += [
    case("xq-one-candidate-episode", "factor x_Q --trusted {d}/r.txt --candidate "
         "{d}/one.txt", 2, EvidenceError, "one.txt"),
    case("xq-one-trusted-episode", "factor x_Q --trusted {d}/one.txt --candidate {d}/r.txt",
         2, EvidenceError, "one.txt"),
    case("xq-range-excludes-every-reward", f"{XQ} --reward-range 100 200", 0, OK),
    case("xo-one-episode", "factor x_O --samples {d}/one.txt", 0, OK),
    case("xo-good-csv", "factor x_O --samples {d}/good.csv", 0, OK),
    case("xq-symlinked-inputs", "factor x_Q --trusted {d}/link.txt --candidate {d}/r.txt",
         0, OK),
    case("xo-huge-values", "factor x_O --samples {d}/huge.txt", 2, FamsecError),
    case("xq-huge-values", "factor x_Q --trusted {d}/huge.txt --candidate {d}/r.txt", 2,
         FamsecError),
    case("simulate-one-episode-ok", f"{SIM.replace('--episodes 5', '--episodes 1')}", 0, OK),
    case("mission-one-episode", MISSION.replace("--episodes 5", "--episodes 1"), 2,
         ParameterError, "--episodes"),
    case("mission-one-trusted-episode", f"{MISSION} --trusted-episodes 1", 2, ParameterError,
         "--trusted-episodes"),
    case("mission-one-episode-x-o-only", "mission --solver value-iteration --episodes 1 "
         "--no-store", 0, OK),
]

# thin evidence and misleading messages: no spread, an undefined std, overflowing sums,
# a text file named .npz, a folder as a network, -nan as a reward range bound
THIN_FILES = {
    "same.txt": "reward\n100\n100\n", "same2.txt": "reward\n100\n100\n",
    "huge-sum.txt": "1e308\n1e308\n", "huge-sum.json": '{"samples": [1e308, 1e308], '
    '"mean": 1e308}', "text.npz": "1\n2\n3\n", "spaced.txt": "-100 200\n",
}
CASES += [
    case("xq-no-spread", "factor x_Q --trusted {d}/same.txt --candidate {d}/same2.txt "
         "--reward-range 0 1000", 0, OK),
    case("xo-no-spread", "factor x_O --samples {d}/same.txt", 0, OK),
    case("simulate-one-episode-std", f"{SIM.replace('--episodes 5', '--episodes 1')} --json",
         0, OK),
    case("xo-sum-overflows", "factor x_O --samples {d}/huge-sum.txt", 2, InputEvidenceError,
         "huge-sum.txt"),
    case("xo-sum-overflows-json", "factor x_O --samples {d}/huge-sum.json", 2,
         InputEvidenceError, "huge-sum.json"),
    case("xq-sum-overflows", "factor x_Q --trusted {d}/r.txt --candidate {d}/huge-sum.txt",
         2, InputEvidenceError, "huge-sum.txt"),
    case("xo-spread-overflows", "factor x_O --samples {d}/huge.txt", 2, EvidenceError,
         "huge.txt"),
    case("fit-dataset-text.npz", "surrogate fit --surrogate gp --dataset {d}/text.npz --out "
         "{d}/fitted.json", 2, InputStoreError, "text.npz"),
    case("network-folder", f"solve {VI} -t network={{d}}/folder", 2, ParameterError,
         "folder"),
    case("xo-numbers-split-by-spaces", "factor x_O --samples {d}/spaced.txt", 2,
         InputEvidenceError, "spaced.txt:1"),
    case("solver-name-in-the-wrong-case", "solve --task vip-escort --solver MCTS", 2,
         UnknownComponentError, "did you mean 'mcts'"),
    *(case(f"reward-range-bad-{spelling}", f"{XQ} --reward-range {spelling}", 2,
           FamsecError, names)
      for spelling, names in (("-nan 1", "-nan"), ("-nan,1", "-nan"), ("0 -nan", "-nan"),
                              ("-inf,1", "-inf"), ("0 -NaN", "-NaN"))),
]

# factor options of another kind, and the evidence each kind needs
CASES += [
    case("xo-with-trusted", "factor x_O --samples {d}/r.txt --trusted {d}/r.txt", 2,
         FamsecError, "--trusted"),
    case("xo-with-reward-range", "factor x_O --samples {d}/r.txt --reward-range 0 1", 2,
         FamsecError, "--reward-range"),
    case("xq-with-samples", f"{XQ} --samples {{d}}/r.txt", 2, FamsecError, "--samples"),
    case("xq-without-candidate", "factor x_Q --trusted {d}/r.txt", 2, FamsecError,
         "--candidate"),
    case("xo-without-samples", "factor x_O", 2, FamsecError, "--samples"),
    case("xm-without-task", "factor x_M --observations {d}/obs-bad.jsonl", 2, FamsecError,
         "--task"),
    case("xm-bad-observations", "factor x_M --observations {d}/obs-bad.jsonl --task "
         "vip-escort", 2, FamsecError, "obs-bad.jsonl"),
    case("xm-observation-keys", "factor x_M --observations {d}/obs-keys.jsonl --task "
         "vip-escort", 2, FamsecError, "obs-keys.jsonl"),
    case("xm-missing-observations", "factor x_M --observations {d}/none.jsonl --task "
         "vip-escort", 2, FamsecError, "none.jsonl"),
    case("xm-episodes-without-task", "factor x_M --observed-episodes {d}/oe-good.json", 2,
         FamsecError, "--task"),
    case("xm-bad-episodes", "factor x_M --observed-episodes {d}/oe-bad.json --task "
         "vip-escort", 2, InputEvidenceError, "{d}/oe-bad.json: episodes[0].controlled"),
    case("xm-episodes-version", "factor x_M --observed-episodes {d}/oe-version.json --task "
         "vip-escort", 2, InputEvidenceError, "{d}/oe-version.json: version"),
    case("xm-missing-episodes", "factor x_M --observed-episodes {d}/oe-none.json --task "
         "vip-escort", 2, FamsecError, "oe-none.json"),
    case("xm-episodes-folder", "factor x_M --observed-episodes {d}/folder --task "
         "vip-escort", 2, FamsecError, "folder"),
    case("xm-episodes-and-transitions", "factor x_M --observed-episodes {d}/oe-good.json "
         "--observations {d}/obs-bad.jsonl --task vip-escort", 2, FamsecError,
         "--observations"),
    case("xm-transition-factor-with-episodes", "factor surprise-index --observed-episodes "
         "{d}/oe-good.json --task vip-escort", 2, FamsecError, "--observed-episodes"),
    case("xm-episodes-on-a-fully-observed-task", "factor x_M --observed-episodes "
         "{d}/oe-good.json --task vip-escort", 2, EvidenceError, "vip-escort"),
    case("mission-bad-observed-episodes", f"{MISSION} --observed-episodes {{d}}/oe-bad.json",
         2, InputEvidenceError, "{d}/oe-bad.json: episodes[0].controlled"),
    case("mission-observed-episodes-and-transitions", f"{MISSION} --observed-episodes "
         "{d}/oe-good.json --observations {d}/obs-bad.jsonl", 2, USAGE),
    case("xq-with-observed-episodes", f"{XQ} --observed-episodes {{d}}/oe-good.json", 2,
         FamsecError, "--observed-episodes"),
    case("xp-not-a-database", "factor x_P --history {d}/hist.db --task vip-escort", 2,
         FamsecError, "hist.db"),
    case("xp-missing-history", "factor x_P --history {d}/none.db --task vip-escort", 2,
         FamsecError, "none.db"),
    case("xp-history-folder", "factor x_P --history {d}/folder --task vip-escort", 2,
         FamsecError, "folder"),
    case("xi-empty-command", "factor x_I --command", 2, USAGE),
    case("xi-blank-command", "factor x_I --command=", 2, FamsecError),
    case("factor-unknown-kind", "factor x_Z --samples {d}/r.txt", 2, UnknownComponentError,
         "x_Z"),
    case("factor-bad-param", "factor x_O --samples {d}/r.txt -p bogus=1", 2, ParameterError,
         "bogus"),
    case("factor-param-range", f"{XQ} -p resamples=-1", 2, ParameterError, "resamples"),
    case("factor-param-not-kv", f"{XQ} -p resamples", 2, ParameterError, "resamples"),
    case("factor-describe", "factor x_Q --describe", 0, OK),
]

# unknown components and parameters, on every command that builds them
for command, base in (("solve", "solve --task {task} --solver {solver}"),
                      ("simulate", "simulate --task {task} --solver {solver} --episodes 2 "
                                   "--seed 0 --no-store"),
                      ("assess", "assess --surrogate {{d}}/model.json --task {task} --solver "
                                 "{solver} --episodes 2 --seed 0 --no-store"),
                      ("mission", "mission --task {task} --solver {solver} --trusted-solver "
                                  "value-iteration --episodes 2 --no-store"),
                      ("dataset", "surrogate dataset --task {task} --solver {solver} --vary "
                                  "p_trans=0.6:0.9 --points 2 --episodes 2 --no-store --out "
                                  "{{d}}/ds.npz")):
    CASES += [
        case(f"{command}-unknown-task", base.format(task="vip-escrot",
                                                    solver="value-iteration"),
             2, UnknownComponentError, "vip-escrot"),
        case(f"{command}-unknown-solver", base.format(task="vip-escort", solver="valu"), 2,
             UnknownComponentError, "valu"),
        case(f"{command}-unknown-task-param", base.format(task="vip-escort",
                                                          solver="value-iteration")
             + " -t p_tran=0.8", 2, ParameterError, "p_tran"),
        case(f"{command}-task-param-out-of-range", base.format(
            task="vip-escort", solver="value-iteration") + " -t p_trans=1.5", 2,
            ParameterError, "1.5"),
        case(f"{command}-solver-param-not-a-number", base.format(
            task="vip-escort", solver="value-iteration") + " -s epsilon=abc", 2,
            ParameterError, "abc"),
    ]

# the road network file of the vip-escort task
for name, names in (("net-exit.json", "9"), ("net-noedges.json", "edges"),
                    ("edges3.txt", "1 2 3"), ("edges-word.txt", "1 x"),
                    ("garbage.json", "garbage.json"), ("binary.txt", "binary.txt"),
                    ("missing-net.txt", "missing-net.txt")):
    CASES.append(case(f"network-{name}", f"solve {VI} -t network={{d}}/{name}", 2,
                      ParameterError if name.startswith("missing") else InputParameterError,
                      names))

# datasets and model files, tampered, truncated or of another kind
for name, names in (("garbage.npz", "garbage.npz"), ("array.npy", "array.npy"),
                    ("foreign.npz", "foreign.npz"), ("truncated.npz", "truncated.npz"),
                    ("folder", "folder"), ("missing.npz", "missing.npz"),
                    ("model.json", "model.json")):
    CASES.append(case(f"fit-dataset-{name}", f"surrogate fit --surrogate gp --dataset "
                      f"{{d}}/{name} --out {{d}}/fitted.json", 2, StoreError, names))
for name in ("garbage.json", "other.json", "model-edited.json", "model-empty.json",
             "model-shape.json", "folder", "missing.json", "r.txt"):
    in_file = name not in ("folder", "missing.json")  # a bad value in the file itself
    CASES.append(case(f"show-model-{name}", f"surrogate show {{d}}/{name}", 2,
                      InputStoreError if in_file else StoreError, name))
    CASES.append(case(f"assess-model-{name}", ASSESS.replace("model.json", name), 2,
                      InputStoreError if in_file else ParameterError, name))
CASES.append(case("show-model-ok", "surrogate show {d}/model.json", 0, OK))

# assessment files
for name, error in (("bad.toml", FamsecError), ("unknown.toml", FamsecError),
                    ("none.toml", FamsecError), ("folder", FamsecError),
                    ("r.txt", FamsecError)):
    CASES.append(case(f"run-{name}", f"run {{d}}/{name}", 2, error, name))
for name, names in (("oe.toml", "oe-bad.json"), ("oe-missing.toml", "oe-none.json"),
                    ("oe-fully-observed.toml", "evidence.x_M.path"),
                    ("oe-wrong-factor.toml", "factors.x_M.name")):
    CASES.append(case(f"run-{name}", f"run {{d}}/{name} --no-store", 2, FamsecError, names))

# a model file whose scalers passed the checksum but are missing or malformed: the key named
CASES += [case("show-model-model-no-scaler.json", "surrogate show {d}/model-no-scaler.json", 2,
               InputStoreError, "content.scalers.x: missing"),
          case("show-model-model-bad-scaler.json", "surrogate show {d}/model-bad-scaler.json",
               2, InputStoreError, "content.scalers.mean"),
          case("show-model-model-zero-scale.json", "surrogate show {d}/model-zero-scale.json",
               2, InputStoreError, "content.scalers.x")]

# no command writes over its own input or another of its outputs (links resolved)
CASES += [
    case("clash-fit-dataset-out", "surrogate fit --surrogate gp --dataset {d}/foreign.npz "
         "--out {d}/foreign.npz", 2, PathClashError, "foreign.npz"),
    case("clash-fit-through-link", "surrogate fit --surrogate gp --dataset {d}/r.txt "
         "--out {d}/link.txt", 2, PathClashError, "link.txt"),
    case("clash-run-html-over-toml", "run {d}/bad.toml --html {d}/bad.toml", 2,
         PathClashError, "bad.toml"),
    case("clash-mission-history-observations", f"{MISSION} --observations {{d}}/h.db "
         "--history {d}/h.db --record-history", 2, PathClashError, "h.db"),
    case("clash-mission-history-surrogate", "mission --solver value-iteration --surrogate "
         "{d}/model.json --history {d}/model.json --record-history --no-store", 2,
         PathClashError, "model.json"),
    case("clash-reproduce-rerun-store", "reproduce 1 --out {d}/rep --rerun {d}/st "
         "--store {d}/st", 2, PathClashError, "st"),
    case("clash-reproduce-out-store", "reproduce 1 --out {d}/st --store {d}/st", 2,
         PathClashError, "st"),
    case("clash-simulate-out-store", f"simulate {VI} --episodes 2 --seed 0 --store "
         "{d}/st --out {d}/st", 2, PathClashError, "st"),
    case("clash-simulate-out-inside-store", f"simulate {VI} --episodes 2 --seed 0 --store "
         "{d}/st --out {d}/st/distributions/00/entry.json.gz", 2, PathClashError, "st"),
    case("clash-reproduce-rerun-inside-store", "reproduce 1 --out {d}/rep --rerun "
         "{d}/st/distributions/t.rrd --store {d}/st", 2, PathClashError, "st"),
    case("clash-reproduce-out-folder-in-store", "reproduce 1 --out {d}/st/distributions "
         "--store {d}/st", 2, PathClashError, "distributions"),
    case("store-beside-a-users-folder-ok", f"simulate {VI} --episodes 2 --seed 0 --store "
         "{d} --out {d}/folder/beside-the-store.json", 0, OK),
    case("clash-dataset-out-store", f"surrogate dataset {VI} --vary p_trans=0.6:0.9 --points 2 "
         "--episodes 2 --store {d}/st --out {d}/st", 2, PathClashError, "st"),
    case("clash-assess-store-surrogate", f"assess --surrogate {{d}}/model.json {VI} "
         "--episodes 2 --seed 0 --store {d}/model.json", 2, PathClashError, "model.json"),
    case("clash-run-html-over-its-history", "run {d}/past.toml --html {d}/past.db "
         "--no-store", 2, PathClashError, "past.db"),
    case("run-one-episode-with-x-q", "run {d}/one-episode.toml --no-store", 2, FamsecError,
         "episodes"),
    case("two-inputs-one-file-ok", "factor x_Q --trusted {d}/r.txt --candidate {d}/r.txt",
         0, OK),
]

# outputs that cannot be written: under a regular file, in /proc (refused by root too),
# said before any work
U = UnwritablePathError
CASES += [
    case("simulate-out-under-a-file", f"{SIM} --out {{d}}/afile/x.json", 2, U, "afile"),
    case("simulate-out-folder", f"{SIM} --out {{d}}/folder", 2, FamsecError, "folder"),
    case("simulate-out-in-proc", f"{SIM} --out /proc/self/x.json", 2, U, "/proc/self"),
    case("dataset-out-under-a-file", f"{DS} --out {{d}}/afile/ds.npz", 2, U, "afile"),
    case("fit-out-under-a-file", "surrogate fit --surrogate gp --dataset {d}/foreign.npz "
         "--out {d}/afile/m.json", 2, U, "afile"),
    case("fit-out-in-proc", "surrogate fit --surrogate gp --dataset {d}/foreign.npz "
         "--out /proc/self/m.json", 2, U, "/proc/self"),
    case("run-html-under-a-file", "run {d}/bad.toml --html {d}/afile/r.html", 2, U, "afile"),
    case("reproduce-out-under-a-file", "reproduce 1 --out {d}/afile/rep --store {d}/st", 2,
         U, "afile"),
    case("reproduce-rerun-in-proc", "reproduce 1 --out {d}/rep --rerun /proc/self/t.rrd "
         "--store {d}/st", 2, U, "/proc/self"),
    case("mission-history-in-proc", f"{MISSION} --history /proc/self/h.db --record-history",
         2, U, "/proc/self"),
    case("store-is-a-file", f"simulate {VI} --episodes 2 --seed 0 --store {{d}}/afile", 2,
         StoreError, "afile"),
    case("store-in-proc", f"simulate {VI} --episodes 2 --seed 0 --store /proc/self/st", 2,
         U, "/proc/self"),
    case("store-under-a-file", f"simulate {VI} --episodes 2 --seed 0 --store "
         "{d}/afile/st", 2, U, "afile"),
]

# memory: a run that cannot fit is refused before it starts
CASES.append(case("simulate-episodes-beyond-memory", f"simulate {VI} --episodes 1000000000 "
                  "--seed 0 --no-store", 2, ParameterError, "1000000000"))

# plugins disabled, or named wrongly in FAMSEC_DISABLE_PLUGINS
CASES += [
    case("disabled-factor-kind", "factor x_O --samples {d}/r.txt", 2, UnknownComponentError,
         "factor kind 'x_O' is disabled", FAMSEC_DISABLE_PLUGINS="outcome-assessment"),
    case("disabled-factor-kind-by-distribution", "factor x_O --samples {d}/r.txt", 2,
         UnknownComponentError, "disabled by 'famsec'", FAMSEC_DISABLE_PLUGINS="famsec"),
    case("disabled-solver", "solve --task vip-escort --solver mcts", 2,
         UnknownComponentError, "mcts", FAMSEC_DISABLE_PLUGINS="mcts"),
    case("disabled-task", f"solve {VI}", 2, UnknownComponentError, "vip-escort",
         FAMSEC_DISABLE_PLUGINS="vip-escort"),
    case("disabled-misspelt-still-runs", "factor x_O --samples {d}/r.txt", 0, OK,
         FAMSEC_DISABLE_PLUGINS="mctz"),
    case("disabled-by-distribution-name", "factor x_O --samples {d}/r.txt", 2,
         UnknownComponentError, "x_O", FAMSEC_DISABLE_PLUGINS="famsec"),
    case("disabled-task-by-distribution-name", f"solve {VI}", 2, UnknownComponentError,
         "disabled by 'famsec'", FAMSEC_DISABLE_PLUGINS="famsec"),
    case("disabled-command", "mission --solver mcts", 2, UnknownComponentError,
         "command 'mission' is disabled", FAMSEC_DISABLE_PLUGINS="mission"),
    case("disabled-command-of-paper", "reproduce 1", 2, UnknownComponentError,
         "plugin 'paper'", FAMSEC_DISABLE_PLUGINS="paper"),
    case("disabled-command-by-distribution-name", "reproduce 1", 2, UnknownComponentError,
         "disabled by 'famsec'", FAMSEC_DISABLE_PLUGINS="famsec"),
    case("disabled-command-after-an-option", "--traceback mission --solver mcts", 2,
         UnknownComponentError, "'mission'", FAMSEC_DISABLE_PLUGINS="mission",
         FAMSEC_DEBUG="0"),
    case("disabled-plugin-unknown-command", "mision --solver mcts", 2, USAGE,
         FAMSEC_DISABLE_PLUGINS="mission"),
    case("disabled-plugin-other-command-runs", "factor x_O --samples {d}/r.txt", 0, OK,
         FAMSEC_DISABLE_PLUGINS="mission"),
]

# usage errors and the rest of the commands
CASES += [
    case("no-command", "", 2, USAGE),
    case("unknown-command", "simulat", 2, USAGE),
    case("unknown-option", f"{SIM} --episodez 3", 2, USAGE),
    case("plugins-ok", "plugins", 0, OK),
    case("plugins-json-ok", "plugins --json", 0, OK),
    case("check-unknown-plugin", "check no-such-plugin --no-properties", 2, FamsecError,
         "no-such-plugin"),
    case("new-unknown-kind", "new plugin demo --kinds wheel --dir {d}/new", 2, FamsecError,
         "wheel"),
    case("new-dir-under-a-file", "new plugin demo --dir {d}/afile/x", 2, UnwritablePathError,
         "afile"),
    case("reproduce-unknown-experiment", "reproduce 9 --out {d}/rep --store {d}/store", 2,
         FamsecError, "9"),
    case("reproduce-unknown-preset", "reproduce 1 --preset huge --out {d}/rep --store "
         "{d}/store", 2, FamsecError, "huge"),
    case("mission-world-param-alone", f"{MISSION} --world-param p_trans=0.7", 2,
         ParameterError, "--world-param"),
    case("mission-trusted-param-alone", "mission --solver value-iteration --trusted-param "
         "epsilon=0.1 --no-store", 2, ParameterError, "--trusted-param"),
    case("mission-bad-simulated-observations", f"{MISSION} --simulate-observations -4", 2,
         ParameterError, "-4"),
    # a factor option for a kind the options leave out is refused, not ignored
    case("mission-factor-param-without-trusted", "mission --solver value-iteration "
         "--episodes 3 --no-store -F x_Q:resamples=10", 2, ParameterError,
         "x_Q:resamples=10"),
    case("mission-factor-param-without-history", f"{MISSION} -F x_P:min_ess=3", 2,
         ParameterError, "x_P:min_ess=3"),
    case("mission-factor-without-observations", f"{MISSION} --factor x_M=surprise-index", 2,
         ParameterError, "x_M=surprise-index"),
    case("mission-factor-without-command", f"{MISSION} --factor x_I=profile-sharpness", 2,
         ParameterError, "x_I=profile-sharpness"),
    case("mission-factor-options-unassessed-toml", "mission --solver value-iteration "
         "--episodes 3 -F x_Q:resamples=10 --toml", 2, ParameterError, "x_Q:resamples=10"),
    case("mission-factor-options-assessed", f"{MISSION} -F x_Q:resamples=10 --factor "
         "x_M=surprise-index --simulate-observations 20 -F x_O:resamples=10", 0, OK),
    case("mission-x-p-param-with-history", f"{MISSION} --history {{d}}/h.db "
         "-F x_P:min_ess=3", 0, OK),
    case("run-factor-without-trusted", "run {d}/unassessed-x-q.toml --no-store", 2,
         FamsecError, "factors.x_Q"),
    case("run-factor-without-history", "run {d}/unassessed-x-p.toml --no-store", 2,
         FamsecError, "factors.x_P"),
    case("assess-unknown-solver-input", f"{ASSESS} --solver-input bogus=1", 2,
         FamsecError, "bogus"),
    case("solve-bad-seed", f"solve {VI} --seed x", 2, ParameterError, "x"),
]


# -- input file schemas: each bad value named by file, line (or key path) and field -----------
#
# (id, file name, content, command with {f} for the file, what the one error line names:
# {f} then ":LINE: FIELD" or ": FIELD"). Text files here; the binary ones (datasets,
# histories, model files) are made by _schema_files.

_OBS = '{"state": [1, 4], "action": 0, "next_state": [2, 5]}'
_OE = "factor x_M --task vip-escort-sensors --observed-episodes {f}"


def _oe(fmt: str = "famsec-observed-episodes", version: int = 1, drop: str | None = None,
        **episode: str) -> str:
    """An observed-episodes file of vip-escort-sensors (one step from its start, node 1:
    controlled index 0, to index 1), with ``episode``'s keys replaced by JSON text."""
    keys = {"actions": "[0]", "controlled": "[0, 1]", "ended": "false",
            "bits": '["000000000"]', **episode}
    body = ", ".join(f'"{k}": {v}' for k, v in keys.items() if k != drop)
    return (f'{{"format": "{fmt}", "version": {version}, "episodes": [{{{body}}}]}}')
_NET = "solve " + VI + " -t network={f}"
SCHEMA_TEXT = [
    # reward files (CSV, JSON, one number per line): factor x_O / x_Q
    ("csv-header-twice", "twice.csv", "reward,reward\n1,2\n3,4\n", "factor x_O --samples {f}",
     "{f}:1"),
    ("csv-empty-reward", "emptycell.csv", "episode,reward\n0,\n1,2\n",
     "factor x_O --samples {f}", "{f}:2: reward"),
    ("csv-word-reward", "word.csv", "episode,reward\n0,1\n1,two\n",
     "factor x_O --samples {f}", "{f}:3: reward"),
    ("csv-ragged-row", "ragged2.csv", "episode,reward\n0,1\n1,2,9\n",
     "factor x_Q --trusted {f} --candidate {d}/r.txt", "{f}:3"),
    ("lines-two-numbers", "two.txt", "1\n2 3\n", "factor x_O --samples {f}", "{f}:2"),
    ("lines-nan", "nan2.txt", "# rewards\n1\n\nnan\n", "factor x_O --samples {f}", "{f}:4"),
    ("json-string-number", "strnum.json", '["1", "2", "3"]', "factor x_O --samples {f}",
     "{f}: [0]"),
    ("json-boolean", "bool.json", '{"samples": [1, true]}', "factor x_O --samples {f}",
     "{f}: samples[1]"),
    ("json-nested", "nested.json", '{"samples": [[1, 2]]}', "factor x_O --samples {f}",
     "{f}: samples[0]"),
    ("json-infinity", "infinity.json", '{"samples": [1, Infinity]}',
     "factor x_O --samples {f}", "{f}: samples[1]"),
    ("json-key-twice", "dupkey.json", '{"samples": [1, 2], "samples": [3, 4, 5]}',
     "factor x_O --samples {f}", "{f}: samples"),
    ("json-samples-cut", "cut.json", '{"n": 5, "samples": [1, 2, 3]}',
     "factor x_O --samples {f}", "{f}: n"),
    ("json-episodes-cut", "cut2.json", '{"episodes": 4, "samples": [1, 2, 3]}',
     "factor x_Q --trusted {d}/r.txt --candidate {f}", "{f}: episodes"),
    ("json-sample-edited", "edited.json", '{"n": 3, "mean": 2.0, "samples": [1, 2, 30]}',
     "factor x_O --samples {f}", "{f}: mean"),
    ("json-max-edited", "edited2.json", '{"max": 3, "samples": [1, 2, 30]}',
     "factor x_O --samples {f}", "{f}: max"),
    ("json-no-samples", "nosamples.json", '{"mean": 1}', "factor x_O --samples {f}",
     "{f}: samples"),
    ("json-syntax-line", "syntax.json", '{"samples": [1,\n 2,,\n 3]}',
     "factor x_O --samples {f}", "{f}:2"),
    # observed transitions (JSON Lines): factor x_M and the mission
    ("obs-key-twice", "obs-dup.jsonl", _OBS + '\n{"state": [1, 4], "state": [2, 5], '
     '"action": 0, "next_state": [2, 5]}\n', "factor x_M --task vip-escort --observations {f}",
     "{f}:2: state"),
    ("obs-state-item", "obs-item.jsonl", '{"state": [1, 4.5], "action": 0, '
     '"next_state": [2, 5]}\n', "factor x_M --task vip-escort --observations {f}",
     "{f}:1: state[1]"),
    ("obs-nan", "obs-nan.jsonl", '{"state": [NaN, 4], "action": 0, "next_state": [2, 5]}\n',
     "factor x_M --task vip-escort --observations {f}", "{f}:1: state[0]"),
    ("obs-missing-key", "obs-miss.jsonl", _OBS + "\n" + _OBS + '\n{"state": [1, 4], '
     '"action": 0}\n', "factor x_M --task vip-escort --observations {f}", "{f}:3: next_state"),
    ("obs-action-type", "obs-act.jsonl", '{"state": [1, 4], "action": "up", '
     '"next_state": [2, 5]}\n', "factor x_M --task vip-escort --observations {f}",
     "{f}:1: action"),
    ("obs-not-an-object", "obs-arr.jsonl", _OBS + "\n[1, 2, 3]\n",
     "factor x_M --task vip-escort --observations {f}", "{f}:2"),
    ("obs-action-out-of-range", "obs-range.jsonl", _OBS + '\n{"state": [1, 4], "action": 9, '
     '"next_state": [2, 5]}\n', "factor x_M --task vip-escort --observations {f}",
     "{f}:2: action"),
    ("obs-next-state-unknown", "obs-next.jsonl", '{"state": [1, 4], "action": 0, '
     '"next_state": [99, 5]}\n', "factor x_M --task vip-escort --observations {f}",
     "{f}:1: next_state"),
    ("mission-obs-state-item", "obs-item2.jsonl", '{"state": [1, "x"], "action": 0, '
     '"next_state": [2, 5]}\n' * 2, "mission --solver value-iteration --episodes 2 "
     "--no-store --observations {f}", "{f}:1: state"),
    # road networks (edge list, JSON): the vip-escort task's network parameter
    ("edges-float-id", "edges-float.txt", "1.0 2\n2 3\n", _NET, "{f}:1: edge"),
    ("edges-self-loop", "edges-loop.txt", "1 2\n# comment\n2 2\n", _NET, "{f}:3: edge"),
    ("edges-zero-id", "edges-zero.txt", "0 1\n1 2\n", _NET, "{f}:1: edge"),
    ("net-n-nodes-string", "net-n.json", '{"n_nodes": "3", "edges": [[1, 2], [2, 3]]}', _NET,
     "{f}: n_nodes"),
    ("net-edge-not-a-pair", "net-e1.json", '{"edges": [[1, 2], 3]}', _NET, "{f}: edges[1]"),
    ("net-edge-float", "net-e2.json", '{"edges": [[1.5, 2], [2, 3]]}', _NET, "{f}: edges[0]"),
    ("net-edge-string", "net-e3.json", '{"edges": [["a", 2], [2, 3]]}', _NET,
     "{f}: edges[0]"),
    ("net-unknown-key", "net-k.json", '{"edges": [[1, 2], [2, 3]], "exits": 3}', _NET,
     "{f}: exits"),
    ("net-positions", "net-p.json", '{"edges": [[1, 2], [2, 3]], "positions": {"2": "x"}}',
     _NET, "{f}: positions.2"),
    ("net-key-twice", "net-d.json", '{"edges": [[1, 2]], "edges": [[1, 2], [2, 3]]}', _NET,
     "{f}: edges"),
    ("net-not-an-object", "net-a.json", '[[1, 2], [2, 3]]', _NET, "{f}"),
    # assessment files (TOML)
    ("toml-candidate-solver", "c.toml", _TOML + '[[candidates]]\nsolver = 5\n', "run {f}",
     "{f}: candidates[1].solver"),
    ("toml-episodes-float", "e.toml", _TOML.replace("episodes = 5", "episodes = 5.5"),
     "run {f}", "{f}: episodes"),
    ("toml-observations-inside", "obs.toml", _TOML + '[evidence.x_M]\nsource = '
     '"observations-file"\npath = "obs-item.jsonl"\n', "run {f} --no-store",
     "obs-item.jsonl:1: state[1]"),
    ("toml-network-inside", "net.toml", _TOML.replace('name = "vip-escort"\n',
     'name = "vip-escort"\nparams = { network = "edges-split.txt" }\n'), "run {f} --no-store",
     "edges-split.txt: "),
    # a road network that is not one connected graph
    ("edges-split", "edges-split.txt", "1 2\n3 4\n", _NET, "{f}: not connected"),
    ("edges-gap", "edges-gap.txt", "1 2\n2 4\n", _NET, "{f}: node(s) [3]"),
    ("net-isolated-node", "net-iso.json", '{"n_nodes": 4, "edges": [[1, 2], [2, 3]]}', _NET,
     "{f}: edges"),
    # observed episodes of a partially observed task (JSON): factor x_M, the mission, run
    ("oe-format", "oe-f.json", _oe(fmt="famsec-observed-episode"), _OE, "{f}: format"),
    ("oe-version", "oe-v.json", _oe(version=2), _OE, "{f}: version"),
    ("oe-missing-key", "oe-m.json", _oe(drop="bits"), _OE, "{f}: episodes[0].bits"),
    ("oe-ended", "oe-e.json", _oe(ended='"no"'), _OE, "{f}: episodes[0].ended"),
    ("oe-action-float", "oe-af.json", _oe(actions="[0.5]"), _OE, "{f}: episodes[0].actions[0]"),
    ("oe-bit-2", "oe-b2.json", _oe(bits='["000200000"]'), _OE, "{f}: episodes[0].bits[0]"),
    ("oe-ragged-bits", "oe-r.json", _oe(actions="[0, 1]", controlled="[0, 1, 0]",
                                        bits='["000000000", "00000000"]'), _OE,
     "{f}: episodes[0].bits[1]"),
    ("oe-counts", "oe-c.json", _oe(controlled="[0]"), _OE, "{f}: episodes[0].controlled"),
    ("oe-key-twice", "oe-k.json", _oe().replace('"version": 1,', '"version": 1, "version": 1,'),
     _OE, "{f}: version"),
    ("oe-syntax", "oe-s.json", _oe().replace('"episodes"', '\n"episodes",'), _OE, "{f}:2"),
    ("oe-cannot-follow", "oe-cf.json", _oe(controlled="[0, 5]"), _OE,
     "{f}: episodes[0].controlled[1]"),
    ("oe-action-range", "oe-ar.json", _oe(actions="[7]"), _OE, "{f}: episodes[0].actions[0]"),
    ("oe-controlled-range", "oe-cr.json", _oe(controlled="[0, 13]"), _OE,
     "{f}: episodes[0].controlled[1]"),
    ("oe-sensor-count", "oe-sc.json", _oe(bits='["0000"]'), _OE, "{f}: episodes[0].bits[0]"),
    ("oe-start-prior", "oe-sp.json", _oe(actions="[0]", controlled="[3, 2]"), _OE,
     "{f}: episodes[0].controlled[0]"),
    ("mission-oe-cannot-follow", "oe-cf2.json", _oe(controlled="[0, 5]"),
     "mission --task vip-escort-sensors --solver qmdp --episodes 2 --no-store "
     "--observed-episodes {f}", "{f}: episodes[0].controlled[1]"),
    ("mission-oe-bit-2", "oe-b22.json", _oe(bits='[[0, 0, 2, 0, 0, 0, 0, 0, 0]]'),
     "mission --task vip-escort-sensors --solver qmdp --episodes 2 --no-store "
     "--observed-episodes {f}", "{f}: episodes[0].bits[0]"),
    ("toml-oe-action-range", "oe-range.toml", _TOML.replace('"vip-escort"', '"vip-escort-sensors"')
     .replace('"value-iteration"', '"qmdp"') + '[evidence.x_M]\nsource = '
     '"observed-episodes-file"\npath = "oe-ar.json"\n', "run {f} --no-store",
     "oe-ar.json: episodes[0].actions[0]"),
]
SCHEMA_BINARY = [  # (id, file made by _schema_files, command, names)
    ("dataset-nan-sample", "ds-nan.npz", "surrogate fit --surrogate gp --dataset {f} --out "
     "{d}/fit.json", "{f}: samples[0, 0]"),
    ("dataset-seeds-cut", "ds-seeds.npz", "surrogate fit --surrogate gp --dataset {f} --out "
     "{d}/fit.json", "{f}: seeds"),
    ("dataset-task-not-an-object", "ds-task.npz", "surrogate fit --surrogate gp --dataset {f} "
     "--out {d}/fit.json", "{f}: metadata.task"),
    ("dataset-mean-edited", "ds-mean.npz", "surrogate fit --surrogate gp --dataset {f} --out "
     "{d}/fit.json", "{f}: mean[1]"),
    ("dataset-counts", "ds-counts.npz", "surrogate fit --surrogate gp --dataset {f} --out "
     "{d}/fit.json", "{f}: outcome_counts[0]"),
    ("dataset-axis", "ds-axis.npz", "surrogate fit --surrogate gp --dataset {f} --out "
     "{d}/fit.json", "{f}: metadata.axes[0]"),
    ("model-params", "m-param.json", "surrogate show {f}", "{f}: content.params"),
    ("model-metadata-lengths", "m-names.json", "surrogate show {f}",
     "{f}: content.metadata.feature_low"),
    ("model-reward-range", "m-rr.json", "surrogate show {f}",
     "{f}: content.metadata.reward_range"),
    ("model-unknown-surrogate", "m-surr.json", "surrogate show {f}", "{f}: content.surrogate"),
    ("model-unknown-key", "m-key.json", "surrogate show {f}", "{f}: content.extra"),
    ("assess-model-params", "m-param.json", ASSESS.replace("{d}/model.json", "{f}"),
     "{f}: content.params"),
    ("history-features-json", "h-feat.db", "factor x_P --history {f} --task vip-escort",
     "{f}: runs[id=2].features"),
    ("history-features-length", "h-featlen.db", "factor x_P --history {f} --task vip-escort",
     "{f}: runs[id=2].features"),
    ("history-task-config", "h-task.db", "factor x_P --history {f} --task vip-escort",
     "{f}: runs[id=2].task_config"),
    ("history-solver-config", "h-solver.db", "factor x_P --history {f} --task vip-escort",
     "{f}: runs[id=1].solver_key"),
    ("history-outcomes", "h-nan.db", "factor x_P --history {f} --task vip-escort",
     "{f}: runs[id=2].outcomes"),
    ("mission-history-row", "h-task.db", "mission --solver value-iteration --episodes 2 "
     "--no-store --history {f}", "{f}: runs[id=2].task_config"),
    ("history-row-of-another-task", "h-other.db", "factor x_P --history {f} --task "
     "vip-escort", "{f}: runs[id=3].features"),
]
#: The InputFileError subclass of each schema case, by the start of its id: evidence
#: (rewards, transitions, observed episodes), files a parameter names (networks,
#: assessment files), files famsec wrote (datasets, model files, histories).
SCHEMA_ERRORS: dict[str, type[InputFileError]] = {
    "csv-": InputEvidenceError, "lines-": InputEvidenceError, "json-": InputEvidenceError,
    "obs-": InputEvidenceError, "mission-obs-": InputEvidenceError,
    "oe-": InputEvidenceError, "mission-oe-": InputEvidenceError,
    "toml-oe-": InputEvidenceError, "toml-observations-": InputEvidenceError,
    "edges-": InputParameterError, "net-": InputParameterError, "toml-": InputParameterError,
    "dataset-": InputStoreError, "model-": InputStoreError, "assess-model-": InputStoreError,
    "history-": InputStoreError, "mission-history-": InputStoreError,
}


def _schema_error(case_id: str) -> type[InputFileError]:
    return SCHEMA_ERRORS[max((k for k in SCHEMA_ERRORS if case_id.startswith(k)), key=len)]


for _id, _name, _content, _argv, _names in SCHEMA_TEXT:
    CASES.append(case(f"schema-{_id}", _argv.replace("{f}", "{d}/" + _name), 2,
                      _schema_error(_id), _names.replace("{f}", "{d}/" + _name)))
for _id, _name, _argv, _names in SCHEMA_BINARY:
    CASES.append(case(f"schema-{_id}", _argv.replace("{f}", "{d}/" + _name), 2,
                      _schema_error(_id), _names.replace("{f}", "{d}/" + _name)))


def _schema_files(d: Path) -> None:
    """The files of SCHEMA_TEXT and SCHEMA_BINARY: damaged copies of real ones."""
    import shutil
    import sqlite3

    from famsec_core.datasets import build_dataset
    from famsec_core.history import HistoryStore
    from famsec_core.surrogates.model_file import _hashed_text

    for _, name, content, _, _ in SCHEMA_TEXT:
        (d / name).write_text(content, encoding="utf-8")
    ds = build_dataset("vip-escort", "value-iteration", ["p_trans=0.6:0.9"], points=2,
                       episodes=3, seed=0)
    ds.save(d / "ds.npz")
    with np.load(d / "ds.npz") as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays["metadata"]))

    def dataset(name: str, **changes: Any) -> None:
        np.savez(d / name, **{**arrays, **changes})

    nan = arrays["samples"].copy()
    nan[0, 0] = np.nan
    dataset("ds-nan.npz", samples=nan)
    dataset("ds-seeds.npz", seeds=arrays["seeds"][:1])
    dataset("ds-task.npz", metadata=np.array(json.dumps({**meta, "task": "x"})))
    dataset("ds-mean.npz", mean=arrays["mean"] + np.array([0.0, 1.0]))
    dataset("ds-counts.npz", outcome_counts=arrays["outcome_counts"] + 1)
    dataset("ds-axis.npz", metadata=np.array(json.dumps({**meta, "axes": [{"name": "p"}]})))
    doc = json.loads((d / "model.json").read_text())

    def model(name: str, change: Any) -> None:
        damaged = json.loads(json.dumps(doc))
        change(damaged["content"])
        damaged["sha256"] = hashlib.sha256(
            _hashed_text(damaged["content"]).encode("ascii")).hexdigest()
        (d / name).write_text(json.dumps(damaged))

    model("m-param.json", lambda c: c["params"].update(bogus=1))
    model("m-names.json", lambda c: c["metadata"].update(feature_names=["a"]))
    model("m-rr.json", lambda c: c["metadata"].update(reward_range="x"))
    model("m-surr.json", lambda c: c.update(surrogate="nope"))
    model("m-key.json", lambda c: c.update(extra=1))
    task = fc.create("task", "vip-escort")
    feats = task.features()
    with HistoryStore(d / "h.db") as store:
        for i in range(2):
            store.append(fc.HistoryRecord(feature_names=feats.names, features=feats.values,
                                          solver={"name": "value-iteration", "params": {}},
                                          outcomes=np.array([1.0, 2.0 + i]),
                                          task=task.config()))
    for name, sql, args in (
            ("h-feat.db", "UPDATE runs SET features = '[1, 2' WHERE id = 2", ()),
            ("h-featlen.db", "UPDATE runs SET features = '[1]' WHERE id = 2", ()),
            ("h-task.db", "UPDATE runs SET task_config = '3' WHERE id = 2", ()),
            ("h-solver.db", "UPDATE runs SET solver_key = '[]' WHERE id = 1", ()),
            ("h-other.db", "INSERT INTO runs (time, task_name, task_config, feature_names, "
             "features, solver_name, solver_key, n_outcomes, outcomes, outcome_labels, "
             "provenance) SELECT time, 'other-task', task_config, feature_names, '[1]', "
             "solver_name, solver_key, n_outcomes, outcomes, outcome_labels, provenance "
             "FROM runs WHERE id = 1", ()),
            ("h-nan.db", "UPDATE runs SET outcomes = ? WHERE id = 2",
             (np.array([np.nan, 1.0]).tobytes(),))):
        shutil.copy(d / "h.db", d / name)
        conn = sqlite3.connect(d / name)
        conn.execute("DROP TRIGGER runs_append_only_update")  # hand-edited, as a user could
        conn.execute(sql, args)
        conn.commit()
        conn.close()


# -- running a case ------------------------------------------------------------------------------

@pytest.fixture()
def famsec(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
           tmp_path: Path) -> Iterator[Any]:
    """``famsec(argv, env) -> (status, error class, stderr)``, in-process."""
    monkeypatch.setenv("FAMSEC_STORE", str(tmp_path / "default-store"))
    seen: list[type[BaseException]] = []
    real = cli._exit_status

    def spy(exc: BaseException, command: str, args: Any) -> tuple[int, str]:
        seen.append(type(exc))
        return real(exc, command, args)

    monkeypatch.setattr(cli, "_exit_status", spy)

    def run(argv: list[str], env: tuple[tuple[str, str], ...] = ()) -> tuple[
            int, type[BaseException] | None, str]:
        seen.clear()
        for key, value in env:
            monkeypatch.setenv(key, value)
        if env:  # the registry reads FAMSEC_DISABLE_PLUGINS when it loads
            monkeypatch.setattr(plugins, "_default", None)
        try:
            status = cli.main(argv)
        except SystemExit as exc:
            status = int(exc.code or 0)
            seen.append(SystemExit)
        finally:
            if env:
                plugins.reset_registry()
        captured = capsys.readouterr()
        run.out = captured.out  # type: ignore[attr-defined]
        return status, (seen[0] if seen else None), captured.err

    yield run


def test_the_suite_has_150_cases_across_every_command() -> None:
    assert len(CASES) >= 150, len(CASES)
    assert len({c.id for c in CASES}) == len(CASES), "case ids must be unique"
    commands = {c.argv[0] for c in CASES if c.argv}
    assert commands >= {"plugins", "factor", "solve", "simulate", "surrogate", "assess", "run",
                        "check", "new", "mission", "reproduce"}, commands


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("c", CASES, ids=[c.id for c in CASES])
def test_fault(c: Case, files: Path, famsec: Any) -> None:
    argv = [a.replace("{d}", str(files)) for a in c.argv]
    status, error, err = famsec(argv, c.env)
    assert "Traceback" not in err, err
    assert status == c.status, (status, err)
    if c.error is None:
        assert error is None, err
        assert "famsec: error:" not in err
        return
    assert error is not None and issubclass(error, c.error), (error, err)
    if c.error is SystemExit:
        return
    lines = [line for line in err.splitlines() if line.startswith("famsec: error:")]
    assert len(lines) == 1 and len(err.splitlines()) <= 2 + len(
        [x for x in err.splitlines() if x.startswith("famsec: warning:")]), err
    if c.names is not None:
        assert c.names.replace("{d}", str(files)) in lines[0], lines[0]


@pytest.mark.parametrize("command", [
    f"simulate {VI} --episodes 2 --seed 0", "surrogate dataset " + VI + " --vary "
    "p_trans=0.6:0.9 --points 2 --episodes 2"])
def test_an_output_inside_the_default_store_is_refused(tmp_path: Path, famsec: Any,
                                                      command: str) -> None:
    """The store of $FAMSEC_STORE (no --store given) is checked like a declared one;
    with --no-store the folder is the user's."""
    store = tmp_path / "env-store"
    (store / "distributions").mkdir(parents=True)
    out = store / "distributions" / "x.json"
    status, error, err = famsec([*command.split(), "--out", str(out)],
                                (("FAMSEC_STORE", str(store)),))
    assert (status, error) == (2, PathClashError) and "$FAMSEC_STORE" in err, err
    assert not out.exists()
    status, _, err = famsec([*command.split(), "--no-store", "--out", str(out)],
                            (("FAMSEC_STORE", str(store)),))
    assert status == 0 and out.exists(), err


# -- outputs of the successful cases ------------------------------------------------------------

def test_range_excluding_every_reward_is_flagged_in_the_table(files: Path, famsec: Any
                                                             ) -> None:
    status, _, _ = famsec(["factor", "x_Q", "--trusted", f"{files}/r.txt", "--candidate",
                           f"{files}/r2.txt", "--reward-range", "100", "200"])
    out = famsec.out
    assert status == 0
    # every flag of the result (its --json form) is printed too, one warning line each
    import json

    argv = ["factor", "x_Q", "--trusted", f"{files}/r.txt", "--candidate", f"{files}/r2.txt",
            "--reward-range", "100", "200"]
    status, _, _ = famsec([*argv, "--json"])
    flags = json.loads(famsec.out)["flags"]
    assert "range-excludes-rewards" in {f["code"] for f in flags}
    for flag in flags:
        assert f"warning: {flag['message']}" in out.splitlines(), out


def test_one_outcome_episode_is_flagged_and_has_no_interval(files: Path) -> None:
    from famsec_core.cli.reward_files import read_rewards

    d = fc.RewardDistribution.from_samples(read_rewards(str(files / "one.txt")))
    result = fc.create("factor", "x_O").assess(fc.OutcomeEvidence(d))
    assert result.has_flag(fc.values.TOO_LITTLE_EVIDENCE) and result.interval is None


def test_no_spread_is_flagged_in_the_table_and_json(files: Path, famsec: Any) -> None:
    for argv in (["factor", "x_Q", "--trusted", f"{files}/same.txt", "--candidate",
                  f"{files}/same2.txt", "--reward-range", "0", "1000"],
                 ["factor", "x_O", "--samples", f"{files}/same.txt"]):
        assert famsec(argv)[0] == 0
        text = famsec.out
        assert famsec([*argv, "--json"])[0] == 0
        flags = json.loads(famsec.out)["flags"]
        codes = [f["code"] for f in flags]
        assert codes.count("no-spread") == (2 if "x_Q" in argv else 1), codes
        for flag in flags:
            assert f"warning: {flag['message']}" in text.splitlines(), text


def test_one_episode_std_is_undefined_in_text_and_json(famsec: Any) -> None:
    base = SIM.replace("--episodes 5", "--episodes {n}")
    assert famsec(base.format(n=1).split())[0] == 0
    assert "std n/a" in famsec.out, famsec.out
    assert famsec([*base.format(n=1).split(), "--json"])[0] == 0
    assert json.loads(famsec.out)["std"] is None
    assert famsec([*base.format(n=2).split(), "--json"])[0] == 0
    doc = json.loads(famsec.out)
    assert doc["std"] == float(np.std(doc["samples"], ddof=1))


def test_dataset_and_npz_errors_show_plain_values(files: Path, famsec: Any) -> None:
    """Numbers as Python writes them, not numpy reprs; a text file named .npz is said not
    to be an archive, without numpy's advice to load it as a pickle."""
    status, _, err = famsec(["surrogate", "fit", "--surrogate", "gp", "--dataset",
                             f"{files}/ds-mean.npz", "--out", f"{files}/fit.json"])
    assert status == 2 and re.search(r"mean\[1\]: -?\d+(\.\d+)?, but the samples give "
                                     r"-?\d+(\.\d+)?", err), err
    assert "np." not in err and "float64" not in err, err
    status, _, err = famsec(["surrogate", "fit", "--surrogate", "gp", "--dataset",
                             f"{files}/text.npz", "--out", f"{files}/fit.json"])
    assert status == 2 and "text.npz: not an NPZ archive" in err, err
    assert "pickle" not in err.lower(), err


def test_overflowing_samples_give_no_numpy_warning(files: Path, famsec: Any) -> None:
    for name in ("huge-sum.txt", "huge.txt"):
        _, _, err = famsec(["factor", "x_O", "--samples", f"{files}/{name}"])
        assert err.count("famsec: error:") == 1 and "warning" not in err, err


# -- the result store: a corrupted entry is reported, recomputed, never used -----------------

def _store_entry(root: Path) -> Path:
    (entry,) = [p for p in (root / "distributions").rglob("*.json*") if p.is_file()]
    return entry


@pytest.mark.parametrize("damage", ["edit-sample", "cut-samples", "truncate", "empty"])
def test_corrupted_store_entry_is_reported_and_recomputed(tmp_path: Path, damage: str,
                                                          capsys: Any) -> None:
    import base64
    import gzip

    root = tmp_path / "store"
    argv = ["simulate", "--task", "vip-escort", "--solver", "value-iteration", "--episodes",
            "20", "--seed", "3", "--store", str(root), "--json"]
    assert cli.main(argv) == 0
    first = json.loads(capsys.readouterr().out)
    entry = _store_entry(root)
    raw = gzip.decompress(entry.read_bytes())
    # The entry is one JSON document whose samples are the base64 of their bytes, followed
    # by the checksum of the payload.
    mark = b'"samples":{"dtype":"<f8","n":20,"base64":"'
    payload_at = raw.index(b',"payload":') + len(b',"payload":')
    trailer_at = raw.rindex(b',"checksum":"sha256:')
    if damage == "edit-sample":
        at = raw.index(mark) + len(mark)  # a bit of sample 0 changed, still valid base64
        doc = raw[:at] + (b"B" if raw[at:at + 1] != b"B" else b"C") + raw[at + 1:]
    elif damage == "cut-samples":
        payload = json.loads(raw[payload_at:trailer_at])
        cut = base64.b64decode(payload["samples"]["base64"])[:10 * 8]
        payload["samples"] = {"dtype": "<f8", "n": 10, "base64": base64.b64encode(cut).decode()}
        doc = raw[:payload_at] + json.dumps(payload).encode() + raw[trailer_at:]
    elif damage == "truncate":
        doc = raw[: len(raw) // 2]
    else:
        doc = b""
    entry.write_bytes(gzip.compress(doc))
    with pytest.warns(StoreWarning, match="treating it as a miss"):
        assert cli.main(argv) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["samples"] == first["samples"]  # recomputed, the same numbers
    assert again["store"]["hit"] is False
    assert ResultStore(root).get_distribution(_store_entry(root).name.split(".")[0]) \
        is not None  # and written back whole


def test_store_entry_that_disagrees_with_itself_is_a_miss(tmp_path: Path) -> None:
    """An entry re-checksummed after an edit still fails the consistency check."""
    store = ResultStore(tmp_path)
    d = fc.RewardDistribution.from_samples([1.0, 2.0, 3.0], provenance={"episodes": 3})
    store.put_distribution("k", d)
    payload = store.get("distributions", "k")
    payload["samples"] = payload["samples"][:2]
    store.put("distributions", "k", payload)  # a valid checksum over a cut payload
    with pytest.warns(StoreWarning, match="2 samples for a run of 3 episodes"):
        assert store.get_distribution("k") is None


# -- warnings, one line each -------------------------------------------------------------------

def test_python_warnings_are_one_line(capsys: Any) -> None:
    import warnings

    from famsec_core.cli.signals import one_line_warnings

    with one_line_warnings(force=True):
        warnings.warn("two\nlines", RuntimeWarning, stacklevel=1)
        np.array([1e308]) * 10  # numpy's overflow warning
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("famsec: warning: two lines (RuntimeWarning")  # one line
    assert err[1].startswith("famsec: warning: overflow encountered")
    assert len(err) == 2


def test_warning_line_from_famsec_has_no_category() -> None:
    from famsec_core.cli.signals import warning_line

    line = warning_line("x", UserWarning, "/a/site-packages/famsec_core/store.py")
    assert line == "famsec: warning: x"
    assert warning_line("y", RuntimeWarning, "/a/site-packages/numpy/core/x.py") == \
        "famsec: warning: y (RuntimeWarning from numpy)"


@pytest.mark.slow
def test_warnings_print_one_line_through_the_console_script(tmp_path: Path) -> None:
    famsec = Path(sys.executable).with_name("famsec")
    proc = subprocess.run([str(famsec), "solve", "--task", "vip-escort", "--solver",
                           "value-iteration", "-s", "max_iterations=1"], capture_output=True,
                          text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert lines and all(line.startswith("famsec: warning:") for line in lines), lines
    assert "max_iterations=1" in lines[0]


# -- negative numbers: argparse's rule, widened ----------------------------------------------

@pytest.mark.parametrize("token", ["-2000", "-1e4", "-.5", "-inf", "-2000,2000", "-1E+3",
                                   "-nan", "-NaN", "-inf,5"])
def test_negative_numbers_are_values_not_options(token: str) -> None:
    parser = cli.build_parser()
    args = parser.parse_args(["factor", "x_Q", "--trusted", "a", "--candidate", "b",
                              "--reward-range", token, "5"])
    assert args.reward_range == [token, "5"]


# -- workers die with their parent; SIGTERM is Ctrl-C --------------------------------------------

_LONG = ["simulate", "--task", "vip-escort", "--solver", "value-iteration", "--episodes",
         "3000000", "--seed", "1", "--workers", "2", "--no-store"]


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True,
                         text=True, check=False).stdout
    return [int(x) for x in out.split()]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    return not (stat.exists() and stat.read_text().split(") ", 1)[1].startswith("Z"))


def _start_with_workers(tmp_path: Path, extra: list[str] | None = None
                        ) -> tuple[subprocess.Popen[bytes], list[int]]:
    famsec = Path(sys.executable).with_name("famsec")
    proc = subprocess.Popen([str(famsec), *_LONG, *(extra or [])], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, env={**os.environ,
                                                         "FAMSEC_STORE": str(tmp_path)})
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        kids = [k for k in _children(proc.pid) if _alive(k)]
        if kids:
            return proc, kids
        time.sleep(0.2)
    proc.kill()
    pytest.fail("no worker process started within 90 s")


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc and ps")
def test_workers_die_when_the_parent_is_killed(tmp_path: Path) -> None:
    proc, kids = _start_with_workers(tmp_path)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_alive(k) for k in kids):
        time.sleep(0.1)
    assert not any(_alive(k) for k in kids), "a worker outlived its killed parent"


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc and ps")
def test_sigterm_is_handled_like_ctrl_c(tmp_path: Path) -> None:
    out = tmp_path / "result.json"
    proc, kids = _start_with_workers(tmp_path, ["--out", str(out)])
    t0 = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    elapsed = time.monotonic() - t0
    assert proc.returncode == cli.EXIT_TERMINATED, err
    assert err.decode().strip().splitlines()[-1] == "famsec: error: terminated (SIGTERM)"
    assert elapsed < 20, elapsed
    assert not out.exists() and not list(tmp_path.glob(".*.tmp"))  # no partial file
    time.sleep(0.5)
    assert not any(_alive(k) for k in kids)


def test_die_with_parent_uses_the_kernel_on_linux() -> None:
    from famsec_core.parent_death import die_with_parent

    code = ("import os, sys; from famsec_core.parent_death import die_with_parent; "
            "print(die_with_parent(os.getppid()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=False)
    expected = "prctl" if sys.platform.startswith("linux") else "watchdog"
    assert out.stdout.strip() == expected, out.stderr
    assert callable(die_with_parent)


# -- a local worker killed under its run -------------------------------------------------------

_RUN = ["simulate", "--task", "vip-escort", "--solver", "value-iteration", "--episodes",
        "2000000", "--seed", "1", "--workers", "2", "--json"]


def _famsec(argv: list[str], store: Path, kills: int = 0, delay: float = 0.5
            ) -> tuple[int, str, str, list[int]]:
    """Run famsec; ``kills`` times, kill -9 a worker process once it has run ``delay`` s.
    Its temporary files go to ``store/../tmp``."""
    famsec = Path(sys.executable).with_name("famsec")
    tmp = store.parent / "tmp"
    tmp.mkdir(exist_ok=True)
    proc = subprocess.Popen([str(famsec), *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env={**os.environ, "FAMSEC_STORE": str(store),
                                                         "TMPDIR": str(tmp)})
    killed: list[int] = []
    deadline = time.monotonic() + 240
    while len(killed) < kills and proc.poll() is None and time.monotonic() < deadline:
        kids = [k for k in _children_now(proc.pid) if _alive(k) and k not in killed]
        if kids:
            time.sleep(delay)
            if proc.poll() is None and _alive(kids[0]):
                os.kill(kids[0], signal.SIGKILL)
                killed.append(kids[0])
        time.sleep(0.01)
    out, err = proc.communicate(timeout=600)
    return proc.returncode, out.decode(), err.decode(), killed


def _children_now(pid: int) -> list[int]:
    """Children of ``pid`` from /proc (faster than ps, for pools that live a moment)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(") ", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


@pytest.fixture(scope="module")
def undisturbed(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The run of _RUN with no worker killed."""
    status, out, err, _ = _famsec([*_RUN, "--no-store"], tmp_path_factory.mktemp("st"))
    assert status == 0, err
    return dict(json.loads(out))


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc and ps")
def test_a_killed_local_worker_is_replaced_and_the_run_is_unchanged(
        tmp_path: Path, undisturbed: dict[str, Any]) -> None:
    status, out, err, killed = _famsec([*_RUN, "--no-store"], tmp_path / "st", kills=1)
    assert len(killed) == 1 and status == 0, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("famsec: warning: a local worker process "
                                                   f"(pid {killed[0]}) was killed by "
                                                   "SIGKILL"), err
    assert json.loads(out)["samples"] == undisturbed["samples"]  # the same numbers


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc and ps")
def test_workers_killed_in_every_pool_stop_the_run_and_a_rerun_resumes(
        tmp_path: Path, undisturbed: dict[str, Any]) -> None:
    """A worker of the first pool and one of its replacement are killed. A kill can land
    on a pool whose chunks have all returned (the run then completes, unchanged), so the
    attempt is repeated, each in a fresh folder, until the run stopped (at most 5)."""
    for attempt in range(5):
        root = tmp_path / str(attempt)
        store, result = root / "store", root / "out" / "run.json"
        result.parent.mkdir(parents=True)
        argv = [*_RUN, "--store", str(store), "--out", str(result)]
        status, out, err, killed = _famsec(argv, store, kills=2, delay=0.1)
        lines = err.strip().splitlines()
        assert not list((root / "tmp").iterdir()), "chunk files left behind"
        if status == 0:  # the second kill came after its pool's work: nothing lost
            assert json.loads(out)["samples"] == undisturbed["samples"]
            assert all(x.startswith("famsec: warning: a local worker") for x in lines), err
            continue
        assert len(killed) == 2, err
        assert status == 2 and lines[-1].startswith("famsec: error: a local worker "
                                                    "process"), err
        assert f"(pid {killed[1]}) was killed by SIGKILL" in lines[-1]
        assert len([x for x in lines if x.startswith("famsec: error:")]) == 1
        assert all(x.startswith("famsec: warning:") for x in lines[:-1]), err
        # nothing half-written: no output, no stored entry, no temporary file anywhere
        assert not result.exists() and not list(root.rglob("*.tmp"))
        assert not (store / "distributions").exists() or not [
            p for p in (store / "distributions").rglob("*") if p.is_file()]
        status, out, err, _ = _famsec(argv, store)  # the rerun
        assert status == 0, err
        assert json.loads(out)["samples"] == undisturbed["samples"]
        assert json.loads(result.read_text())["samples"] == undisturbed["samples"]
        return
    pytest.fail("no run stopped in 5 attempts")


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc and ps")
def test_reproduce_with_a_killed_worker_gives_the_undisturbed_results(tmp_path: Path
                                                                     ) -> None:
    """Each setting of a sweep runs on its own short-lived pool, so a kill can land on a
    pool whose chunks have all returned (nothing lost, nothing said): the attempt is
    repeated, each in a fresh store, until a kill broke a pool (at most 5 attempts)."""
    def reproduce(name: str, kills: int) -> tuple[int, str, list[int], Path]:
        out = tmp_path / name
        status, _, err, killed = _famsec(["reproduce", "1", "--preset", "quick",
                                          "--workers", "2", "--quiet", "--out", str(out),
                                          "--store", str(tmp_path / f"{name}-store")],
                                         tmp_path / f"{name}-store", kills=kills, delay=0.0)
        return status, err, killed, out

    def files(out: Path) -> dict[str, str]:
        return {f: (out / "experiment-1" / f).read_text()
                for f in ("results.csv", "samples.csv")}

    status, err, _, out = reproduce("clean", 0)
    assert status == 0, err
    clean = files(out)
    for attempt in range(5):
        status, err, killed, out = reproduce(f"killed-{attempt}", 1)
        assert killed, "no worker process seen"
        lines = err.strip().splitlines()
        if status == 2:  # a setting lost both its pools: one line, and a rerun resumes
            assert len(lines) == 2 and lines[-1].startswith("famsec: error: a local worker "
                                                            "process"), err
            status, err, _, out = reproduce(f"killed-{attempt}", 0)
        assert status == 0, err
        assert files(out) == clean  # the results of the undisturbed sweep
        if lines:
            assert lines[0].startswith("famsec: warning: a local worker process"), err
            return
    pytest.fail("no kill broke a pool in 5 attempts")


@pytest.mark.parametrize("method", ["fork", "forkserver", "spawn"])
def test_every_start_method_runs_its_workers(method: str, monkeypatch: pytest.MonkeyPatch
                                             ) -> None:
    """A forkserver's workers are the server's children: they die with the server (which
    dies with famsec), where they once exited at start for not being famsec's."""
    import multiprocessing

    if method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"no {method} here")
    task = fc.create("task", "vip-escort")
    solver = fc.create("solver", "value-iteration")
    one = fc.simulate(task, solver, episodes=400, seed=5, workers=1)
    monkeypatch.setenv("FAMSEC_START_METHOD", method)
    two = fc.simulate(task, solver, episodes=400, seed=5, workers=2)
    assert two.provenance["start_method"] == method
    assert np.array_equal(one.samples, two.samples)


def test_chunk_folders_of_a_killed_famsec_are_removed(tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """A local pool's chunk tables travel through files in a folder of its own; one that a
    famsec killed with ``kill -9`` left is removed when the next pool starts."""
    import tempfile

    from famsec_core import chunk_runner

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    gone = subprocess.Popen(["true"])
    gone.wait()
    stale = tmp_path / f"famsec-chunks-{gone.pid}-abc"
    stale.mkdir()
    (stale / "0.pickle").write_bytes(b"a chunk")
    alive = tmp_path / f"famsec-chunks-{os.getpid()}-def"
    alive.mkdir()
    other = tmp_path / "famsec-chunks-of-another-kind"
    other.mkdir()
    new = Path(chunk_runner._spill_folder())
    assert not stale.exists() and alive.exists() and other.exists()
    assert new.parent == tmp_path and new.name.startswith(f"famsec-chunks-{os.getpid()}-")
    task = fc.create("task", "vip-escort")
    fc.simulate(task, fc.create("solver", "value-iteration"), episodes=200, seed=1, workers=2)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([alive.name, other.name,
                                                                new.name])

# -- the one form of an input-file error ---------------------------------------------------------

def test_input_file_error_has_one_form_and_pickles() -> None:
    import pickle

    from famsec_core.input_errors import InputEvidenceError, InputFileError, place

    err = InputEvidenceError("a.csv", "'x' is not a number", line=3, field="reward",
                             expected="a finite number")
    assert str(err) == "a.csv:3: reward: 'x' is not a number; expected a finite number"
    assert isinstance(err, EvidenceError) and isinstance(err, InputFileError)
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is InputEvidenceError and str(back) == str(err)
    assert (back.path, back.line, back.field) == ("a.csv", 3, "reward")
    assert place("m.json", field="content.params") == "m.json: content.params"
    assert str(InputFileError("n.txt", "holds no edges")) == "n.txt: holds no edges"
