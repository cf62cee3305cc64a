"""Assessment files: every bad value is one line naming the file and the key path; what
`Assessment.to_toml` writes reads back as the same assessment."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from famsec_core.assessment import (
    SCHEMA_VERSION,
    Assessment,
    AssessmentFileError,
    Candidate,
    Command,
    ComponentChoice,
    FactorChoice,
    HistoryFile,
    ObservationsFile,
    ObservedEpisodesFile,
    SimulatedField,
    SimulatedTrusted,
    SurrogateTrusted,
    Sweep,
    dumps,
    load,
    loads,
)
from famsec_core.errors import ParameterError
from famsec_core.values import RewardRange

MINIMAL = """
schema = 1
[task]
name = "vip-escort"
[[candidates]]
solver = "mcts"
"""


def test_a_minimal_file_takes_the_defaults() -> None:
    a = loads(MINIMAL)
    assert a == Assessment(ComponentChoice("vip-escort"), (Candidate("mcts 0", "mcts"),))
    assert (a.episodes, a.seed, a.trusted, a.sweep, dict(a.factors), dict(a.evidence)) == \
        (250, 0, None, None, {}, {})


def test_a_whole_file_reads_every_key(tmp_path: Path) -> None:
    a = loads("""
schema = 1
title = "t"
episodes = 40
seed = 3
[task]
name = "vip-escort"
params = { p_trans = 0.7 }
[[candidates]]
label = "deep"
solver = "mcts"
params = { depth = 9 }
[trusted]
solver = "value-iteration"
label = "vi"
[factors.x_Q]
name = "solver-quality"
params = { level = 0.9 }
[factors.x_O]
params = { theta = 1.0 }
[evidence.x_M]
source = "simulated-field"
world = { p_trans = 0.6 }
steps = 500
[evidence.x_P]
path = "past.db"
record = true
[evidence.x_I]
command = "get out fast"
interpreter = "vip-escort-profiles"
[sweep]
grid = { "solver.depth" = [1, 3] }
points = [{ "task.p_trans" = 0.5 }]
""", base=tmp_path)
    assert a.title == "t" and (a.episodes, a.seed) == (40, 3)
    assert a.task == ComponentChoice("vip-escort", {"p_trans": 0.7})
    assert a.candidates == (Candidate("deep", "mcts", {"depth": 9}),)
    assert a.trusted == SimulatedTrusted("value-iteration", label="vi")
    assert a.factors == {"x_Q": FactorChoice("solver-quality", {"level": 0.9}),
                         "x_O": FactorChoice(None, {"theta": 1.0})}
    assert a.evidence["x_M"] == SimulatedField({"p_trans": 0.6}, 500)
    assert a.evidence["x_P"] == HistoryFile(tmp_path / "past.db", record=True)
    assert a.evidence["x_I"] == Command("get out fast", "vip-escort-profiles")
    assert a.sweep == Sweep({"solver.depth": (1, 3)}, ({"task.p_trans": 0.5},))
    assert [p.label() for p in a.sweep.expand()] == ["depth=1", "depth=3", "p_trans=0.5"]


def test_a_declared_reward_range_is_read_and_written() -> None:
    a = loads("reward_range = { low = -100, high = 50.5 }\n" + MINIMAL)
    assert (a.reward_range.low, a.reward_range.high, a.reward_range.source) == \
        (-100.0, 50.5, "declared")
    assert loads(a.to_toml()) == a


def test_relative_paths_are_relative_to_the_file(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    f = tmp_path / "sub" / "a.toml"
    f.write_text(MINIMAL + '[trusted]\nsurrogate = "../model.json"\n'
                 '[evidence.x_M]\nsource = "observations-file"\npath = "obs.jsonl"\n')
    a = load(f)
    assert a.trusted == SurrogateTrusted(tmp_path / "sub" / ".." / "model.json")
    assert a.evidence["x_M"] == ObservationsFile(tmp_path / "sub" / "obs.jsonl")


def test_observed_episodes_source_is_read_and_written(tmp_path: Path) -> None:
    f = tmp_path / "a.toml"
    f.write_text(MINIMAL + '[evidence.x_M]\nsource = "observed-episodes-file"\n'
                 'path = "field.json"\n')
    a = load(f)
    assert a.evidence["x_M"] == ObservedEpisodesFile(tmp_path / "field.json")
    assert loads(a.to_toml()) == a


def test_a_tasks_file_parameter_is_relative_to_the_file(tmp_path: Path, monkeypatch) -> None:
    # The escort's network names a file unless it is a network's name: a relative path in
    # the assessment file is the file's folder's, as in a sweep, whatever the working folder.
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "roads.txt").write_text("1 2\n2 3\n")
    decoy = tmp_path / "elsewhere"
    decoy.mkdir()
    (decoy / "roads.txt").write_text("1 2\n")
    monkeypatch.chdir(decoy)
    f = tmp_path / "sub" / "a.toml"
    f.write_text('schema = 1\n[task]\nname = "vip-escort"\n[task.params]\n'
                 'network = "roads.txt"\n[[candidates]]\nsolver = "value-iteration"\n'
                 '[sweep]\npoints = [{ "task.network" = "roads.txt" }, '
                 '{ "task.network" = "original" }]\n')
    a = load(f)
    here = str(tmp_path / "sub" / "roads.txt")
    assert a.task.params["network"] == here
    assert [p.task["network"] for p in a.sweep.expand()] == [here, "original"]
    g = tmp_path / "sub" / "b.toml"
    g.write_text('schema = 1\n[task]\nname = "vip-escort"\n[task.params]\n'
                 'network = "medium"\n[[candidates]]\nsolver = "value-iteration"\n')
    assert load(g).task.params["network"] == "medium"  # a name stays a name


BAD = [
    ("schema = 2\n[task]\nname='x'\n[[candidates]]\nsolver='m'",
     "a.toml: schema: got 2; this famsec reads schema 1 (the file is from a newer famsec)"),
    ("[task]\nname='x'\n[[candidates]]\nsolver='m'", "a.toml: schema: is required"),
    ("episodez = 3" + MINIMAL, "a.toml: episodez: unknown key; did you mean 'episodes'?"),
    ("episodes = 0" + MINIMAL, "a.toml: episodes: expected an integer >= 1, got 0"),
    ("episodes = 2.5" + MINIMAL, "a.toml: episodes: expected an integer >= 1, got 2.5"),
    ("seed = -1" + MINIMAL, "a.toml: seed: expected an integer >= 0, got -1"),
    ("episodes = true" + MINIMAL, "a.toml: episodes: expected an integer >= 1, got true"),
    ("schema = 1\n[[candidates]]\nsolver='m'", "a.toml: task: is required"),
    ("schema = 1\ntask = 'x'\n[[candidates]]\nsolver='m'", "a.toml: task: expected a table"),
    ("schema = 1\n[task]\nnam='x'\n[[candidates]]\nsolver='m'",
     "a.toml: task.nam: unknown key; did you mean 'name'?"),
    ("schema = 1\n[task]\nname=''\n[[candidates]]\nsolver='m'",
     "a.toml: task.name: expected a non-empty string"),
    ("schema = 1\n[task]\nname='x'\nparams=3\n[[candidates]]\nsolver='m'",
     "a.toml: task.params: expected a table, got an integer 3"),
    ("schema = 1\n[task]\nname='x'", "a.toml: candidates: is required"),
    ("schema = 1\ncandidates = []\n[task]\nname='x'",
     "a.toml: candidates: expected one or more [[candidates]] tables"),
    (MINIMAL + "[[candidates]]\nsolver='m'\n[[candidates]]\nlabel='mcts 0'\nsolver='m'",
     "a.toml: candidates[2].label: 'mcts 0' is already the label of candidates[0]"),
    (MINIMAL + "[[candidates]]\nsolvr='m'",
     "a.toml: candidates[1].solvr: unknown key; did you mean 'solver'?"),
    (MINIMAL + "[[candidates]]\nlabel='x'", "a.toml: candidates[1].solver: is required"),
    (MINIMAL + "[trusted]\nlabel='x'", "a.toml: trusted: give either solver"),
    (MINIMAL + "[trusted]\nsolver='a'\nsurrogate='b'", "a.toml: trusted: give either solver"),
    (MINIMAL + "[trusted]\nsurrogate='b'\nlabel='x'",
     "a.toml: trusted.label: belongs to a trusted solver, not a surrogate"),
    (MINIMAL + "[trusted]\nsolver='b'\nsolver_inputs={}",
     "a.toml: trusted.solver_inputs: are a surrogate's inputs"),
    (MINIMAL + "[factors.x_q]\nname='a'", "a.toml: factors.x_q: unknown key; did you mean 'x_Q'?"),
    (MINIMAL + "[factors.x_Q]\nnme='a'",
     "a.toml: factors.x_Q.nme: unknown key; did you mean 'name'?"),
    (MINIMAL + "[evidence.x_Q]\nsource='x'", "a.toml: evidence.x_Q: unknown key"),
    (MINIMAL + "[evidence.x_M]\nsource='observation-file'\npath='a'",
     "a.toml: evidence.x_M.source: got \"observation-file\"; expected one of "
     "'observations-file', 'simulated-field', 'observed-episodes-file'; did you mean "
     "'observations-file'?"),
    (MINIMAL + "[evidence.x_M]\nsource='observations-file'",
     "a.toml: evidence.x_M.path: is required"),
    (MINIMAL + "[evidence.x_M]\nsource='simulated-field'\nsteps=0",
     "a.toml: evidence.x_M.steps: expected an integer >= 1, got 0"),
    (MINIMAL + "[evidence.x_P]\npath='h.db'\nrecord='yes'",
     "a.toml: evidence.x_P.record: expected true or false, got \"yes\""),
    (MINIMAL + "[evidence.x_I]\ninterpreter='a'", "a.toml: evidence.x_I.command: is required"),
    (MINIMAL + "[sweep]", "a.toml: sweep: give a grid"),
    (MINIMAL + "[sweep]\ngrid = { depth = [1] }",
     "a.toml: sweep.grid.\"depth\": axis 'depth' must be task.NAME or solver.NAME"),
    (MINIMAL + "[sweep]\ngrid = { \"solver.depth\" = [] }",
     "a.toml: sweep.grid.\"solver.depth\": expected a non-empty array of values"),
    (MINIMAL + "[sweep]\npoints = [{}]", "a.toml: sweep.points[0]: is empty"),
    (MINIMAL + "[sweep]\ngrid = { \"solver.depth\" = [1] }\npointz = []",
     "a.toml: sweep.pointz: unknown key; did you mean 'points'?"),
    ("schema = 1\n[task\n", "a.toml: not valid TOML"),
    ("reward_range = { low = 1 }\n" + MINIMAL, "a.toml: reward_range.high: is required"),
    ("reward_range = { low = 'a', high = 2 }\n" + MINIMAL,
     "a.toml: reward_range.low: expected a finite number, got \"a\""),
    ("reward_range = { low = 3, high = 2 }\n" + MINIMAL,
     "a.toml: reward_range: low 3 must be below high 2"),
    ("reward_range = { low = -inf, high = 2 }\n" + MINIMAL,
     "a.toml: reward_range.low: expected a finite number, got -Infinity"),
]


@pytest.mark.parametrize(("text", "message"), BAD, ids=[m.split(":")[1] for _, m in BAD])
def test_a_bad_file_names_the_key(text: str, message: str) -> None:
    with pytest.raises(AssessmentFileError) as info:
        loads(text, source="a.toml")
    assert str(info.value).startswith(message), str(info.value)
    assert "\n" not in str(info.value)
    assert info.value.source == "a.toml"


def test_a_missing_file_or_a_folder_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="assessment file .* does not exist"):
        load(tmp_path / "nope.toml")
    with pytest.raises(ParameterError, match="assessment file .* is a folder"):
        load(tmp_path)
    binary = tmp_path / "b.toml"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(AssessmentFileError, match="is not a UTF-8 text file"):
        load(binary)


def test_values_toml_cannot_hold_are_refused_naming_the_key() -> None:
    a = Assessment(ComponentChoice("t", {"graph": object()}), (Candidate("c", "s"),))
    with pytest.raises(ParameterError, match=r"cannot write task.params.graph to TOML: it is "
                       r"a object, which TOML cannot hold"):
        a.to_toml()
    b = Assessment(ComponentChoice("t"), (Candidate("c", "s", {"seed": None}),))
    with pytest.raises(ParameterError, match=r"cannot write candidates\[0\].params.seed to "
                       r"TOML: it is no value \(TOML has no null\)"):
        b.to_toml()


_names = st.text(st.characters(min_codepoint=97, max_codepoint=122), min_size=1, max_size=8)
_scalars = st.one_of(st.integers(-10**6, 10**6), st.booleans(),
                     st.floats(allow_nan=False, width=64),
                     st.text(max_size=12))
_params = st.dictionaries(_names, st.one_of(_scalars, st.lists(_scalars, max_size=3)),
                          max_size=4)


@st.composite
def assessments(draw: st.DrawFn) -> Assessment:
    labels = draw(st.lists(_names, min_size=1, max_size=4, unique=True))
    cands = tuple(Candidate(label, draw(_names), draw(_params)) for label in labels)
    trusted = draw(st.one_of(
        st.none(), st.builds(SimulatedTrusted, _names, _params, _names),
        st.builds(SurrogateTrusted, st.just(Path("/m/s.json")), _params)))
    evidence = {}
    if draw(st.booleans()):
        evidence["x_M"] = draw(st.one_of(
            st.builds(ObservationsFile, st.just(Path("/o.jsonl"))),
            st.builds(SimulatedField, _params, st.integers(1, 10**6))))
    if draw(st.booleans()):
        evidence["x_P"] = HistoryFile(Path("/h.db"), draw(st.booleans()))
    if draw(st.booleans()):
        evidence["x_I"] = Command(draw(st.text(min_size=1).filter(str.strip)),
                                  draw(st.one_of(st.none(), _names)))
    factors = draw(st.dictionaries(st.sampled_from(["x_I", "x_M", "x_Q", "x_O", "x_P"]),
                                   st.builds(FactorChoice, st.one_of(st.none(), _names),
                                             _params)))
    sweep = draw(st.one_of(st.none(), st.builds(
        Sweep, st.dictionaries(st.sampled_from(["task.a", "solver.b", "solver.c-d"]),
                               st.lists(_scalars, min_size=1, max_size=3).map(tuple),
                               min_size=1))))
    rr = draw(st.one_of(st.none(), st.tuples(st.floats(-1e9, 1e9), st.floats(1e-3, 1e9)).map(
        lambda lw: RewardRange(lw[0], lw[0] + lw[1], source="declared"))))
    return Assessment(ComponentChoice(draw(_names), draw(_params)), cands, trusted, factors,
                      evidence, sweep, draw(st.integers(1, 10**9)), draw(st.integers(0, 2**63)),
                      draw(st.one_of(st.none(), st.text(min_size=1).filter(str.strip))), rr)


@given(assessments())
def test_to_toml_round_trips(a: Assessment) -> None:
    # Any text, DEL and control characters included, is written as valid TOML.
    text = a.to_toml()
    assert text.startswith(f"schema = {SCHEMA_VERSION}\n")
    assert loads(text) == a
    assert dumps(loads(text)) == text


def test_the_trusted_episodes_are_read_and_written() -> None:
    text = ('schema = 1\nepisodes = 20\n[task]\nname = "vip-escort"\n[[candidates]]\n'
            'solver = "mcts"\n[trusted]\nsolver = "value-iteration"\nepisodes = 50\n')
    a = loads(text)
    assert a.trusted == SimulatedTrusted("value-iteration", episodes=50)
    assert loads(a.to_toml()) == a
    with pytest.raises(AssessmentFileError, match="trusted.episodes: expected an integer >= 1"):
        loads(text.replace("episodes = 50", "episodes = 0"))
    with pytest.raises(AssessmentFileError, match="trusted.episodes: belongs to a trusted "
                                                  "solver"):
        loads(text.replace('solver = "value-iteration"', 'surrogate = "m.json"'))
