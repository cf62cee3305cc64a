"""Observed transitions: the JSON Lines file, checks against the model, field simulation."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core import (
    EvidenceError,
    FamsecError,
    ParameterError,
    TabularTransitionModel,
    Transition,
)
from famsec_core.input_errors import InputEvidenceError, InputFileError
from famsec_core.observations import (
    Observations,
    check_observations,
    read_observations,
    simulate_observations,
    transitions_of,
    write_observations,
)

node = st.integers(1, 13)
state = st.tuples(node, node)
transition = st.builds(Transition, state, st.integers(0, 3), state)


@given(st.lists(transition, min_size=1, max_size=30))
def test_write_then_read_round_trip(tmp_path_factory, items) -> None:
    path = tmp_path_factory.mktemp("obs") / "obs.jsonl"
    write_observations(path, items)
    back = read_observations(path)
    assert back.transitions == tuple(items)
    assert back.source == f"file {str(path)!r}" and len(back.locations) == len(items)
    # one JSON object per line, in the documented shape
    first = json.loads(path.read_text().splitlines()[0])
    assert first == {"state": list(items[0].state), "action": items[0].action,
                     "next_state": list(items[0].next_state)}


def test_blank_lines_and_extra_keys_are_allowed(tmp_path: Path) -> None:
    path = tmp_path / "obs.jsonl"
    path.write_text('\n{"t": 0.5, "state": [1, 4], "action": 1, "next_state": [10, 3]}\n\n'
                    '{"state": [10, 3], "action": 0.0, "next_state": [1.0, 4]}\n')
    obs = read_observations(path)
    assert obs.transitions == (Transition((1, 4), 1, (10, 3)), Transition((10, 3), 0, (1, 4)))
    assert obs.locations == (f"{path}:2", f"{path}:4")


@pytest.mark.parametrize("line, field", [  # field None: the line as a whole
    ("[1, 2, 3]", None),
    ('{"state": [1, 4], "action": 0', None),
    ('{"state": [1, 4], "next_state": [2, 5]}', "action"),
    ('{"state": [1, 4], "action": "up", "next_state": [2, 5]}', "action"),
    ('{"state": [1, 4], "action": true, "next_state": [2, 5]}', "action"),
    ('{"state": [1, 4], "action": 0.5, "next_state": [2, 5]}', "action"),
    ('{"state": [], "action": 0, "next_state": [2, 5]}', "state"),
    ('{"state": [1, 4.5], "action": 0, "next_state": [2, 5]}', "state[1]"),
    ('{"state": {"u": 1}, "action": 0, "next_state": [2, 5]}', "state"),
    ('{"state": [1, 4], "action": 0, "next_state": [2, null]}', "next_state[1]"),
    ('{"state": [1, 4], "state": [1, 4], "action": 0, "next_state": [2, 5]}', "state"),
])
def test_file_errors_name_the_line_and_field(tmp_path: Path, line: str, field: str | None
                                             ) -> None:
    from famsec_core.input_errors import InputFileError

    path = tmp_path / "obs.jsonl"
    path.write_text('{"state": [1, 4], "action": 0, "next_state": [2, 5]}\n' + line + "\n")
    with pytest.raises(EvidenceError) as err:
        read_observations(path)
    assert isinstance(err.value, InputFileError)
    assert (err.value.path, err.value.line, err.value.field) == (str(path), 2, field)
    prefix = f"{path}:2: {field}: " if field else f"{path}:2: "
    assert str(err.value).startswith(prefix), str(err.value)


def test_a_byte_order_mark_is_allowed(tmp_path: Path) -> None:
    path = tmp_path / "obs.jsonl"
    path.write_text('\ufeff{"state": [1, 4], "action": 0, "next_state": [2, 5]}\n',
                    encoding="utf-8")
    assert read_observations(path).transitions == (Transition((1, 4), 0, (2, 5)),)


def test_missing_empty_and_folder_files(tmp_path: Path) -> None:
    with pytest.raises(FamsecError, match="does not exist"):
        read_observations(tmp_path / "none.jsonl")
    with pytest.raises(FamsecError, match="is a folder"):
        read_observations(tmp_path)
    (tmp_path / "empty.jsonl").write_text("\n\n")
    with pytest.raises(EvidenceError, match="holds no transitions"):
        read_observations(tmp_path / "empty.jsonl")
    (tmp_path / "bin.jsonl").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(EvidenceError, match="not UTF-8"):
        read_observations(tmp_path / "bin.jsonl")
    with pytest.raises(FamsecError, match="does not exist"):
        write_observations(tmp_path / "no" / "obs.jsonl", [Transition((1, 4), 0, (2, 5))])


def test_check_observations_names_the_offending_transition() -> None:
    """A window from a file: an InputEvidenceError with the file, the line and the field;
    the same window built in Python: an EvidenceError of the same line, its location
    in place of the file and line."""
    model = TabularTransitionModel.from_task(fc.create("task", "vip-escort"))
    good = Transition((1, 4), 0, (2, 5))
    check_observations(Observations([good]), model)
    for bad, field in [(Transition((0, 4), 0, (2, 5)), "state"),
                       (Transition((1, 4), 4, (2, 5)), "action"),
                       (Transition((1, 4), 0, "exit"), "next_state")]:
        with pytest.raises(InputEvidenceError) as from_file:
            check_observations(Observations([good, bad], locations=("f.jsonl:1", "f.jsonl:7"),
                                            path="f.jsonl", lines=(1, 7)), model)
        assert (from_file.value.path, from_file.value.line, from_file.value.field) == \
            ("f.jsonl", 7, field)
        with pytest.raises(EvidenceError) as built:
            check_observations(Observations([good, bad], locations=("f.jsonl:1",
                                                                    "f.jsonl:7")), model)
        assert not isinstance(built.value, InputFileError)
        assert str(built.value) == str(from_file.value)


def _tasks(world_p: float) -> tuple[fc.Task, fc.Task]:
    return (fc.create("task", "vip-escort", p_trans=0.8),
            fc.create("task", "vip-escort", p_trans=world_p))


def test_simulated_observations_are_deterministic_and_exactly_n() -> None:
    model, world = _tasks(0.7)
    vi = fc.create("solver", "value-iteration")
    a = simulate_observations(model, world, vi, transitions=123, seed=5)
    b = simulate_observations(model, world, vi, transitions=123, seed=5)
    c = simulate_observations(model, world, vi, transitions=123, seed=6)
    assert len(a) == 123 and a == b and a.transitions != c.transitions
    assert "p_trans=0.7" in a.source and "seed 5" in a.source
    check_observations(a, TabularTransitionModel.from_task(model))
    # consecutive transitions chain within an episode; episodes start at the start state
    starts = [i for i in range(1, 123) if a.transitions[i].state != a.transitions[i - 1].next_state]
    assert starts and all(a.transitions[i].state == model.initial_state() for i in starts)


def test_x_m_sees_a_world_that_differs_from_the_model() -> None:
    vi = fc.create("solver", "value-iteration")
    xm = fc.create("factor", "x_M", resamples=0)
    values = {}
    for world_p in (0.8, 0.4):
        model, world = _tasks(world_p)
        obs = simulate_observations(model, world, vi, transitions=300, seed=0)
        values[world_p] = xm.assess(fc.TransitionEvidence(
            obs.transitions, TabularTransitionModel.from_task(model))).value
    assert values[0.8] > 0.5 and values[0.4] < 0.0, values


def test_simulation_input_errors() -> None:
    model, world = _tasks(0.7)
    vi = fc.create("solver", "value-iteration")
    with pytest.raises(ParameterError, match="transitions 0"):
        simulate_observations(model, world, vi, transitions=0, seed=0)
    other = fc.create("task", "vip-escort", actions="neighbours+stay")
    with pytest.raises(ParameterError, match="actions"):
        simulate_observations(model, other, vi, transitions=5, seed=0)
    class Stuck(type(model)):  # starts at the exit (the VIP-escort task refuses that)
        def initial_state(self):
            return (13, 4)

    stuck = Stuck()
    with pytest.raises(EvidenceError, match="starts in a terminal state"):
        simulate_observations(model, stuck, vi, transitions=5, seed=0)


def test_transitions_of_a_recorded_run_follow_its_episodes() -> None:
    from famsec_core.engine import simulate

    task = fc.create("task", "vip-escort", network="original")
    run = simulate(task, fc.create("solver", "value-iteration"), episodes=3, seed=2,
                   record=True)
    window = transitions_of(run)
    steps = sum(ep.steps for ep in run.episodes)
    assert len(window) == steps and window.source.startswith(f"recorded: {steps} transitions")
    first = run.episodes[0]
    assert window.transitions[0] == Transition(first.states[0], first.actions[0],
                                               first.states[1])
    check_observations(window, TabularTransitionModel.from_task(task))
    with pytest.raises(EvidenceError, match="simulate with record=True"):
        transitions_of(simulate(task, fc.create("solver", "value-iteration"), episodes=2,
                                seed=2))
