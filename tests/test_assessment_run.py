"""Planning and running assessments: key-path errors before any episode, one trusted run
per task point, one reward range per sweep, results that round-trip."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import famsec_core as fc
from famsec_core.assessment import (
    Assessment,
    AssessmentFileError,
    Candidate,
    Command,
    ComponentChoice,
    FactorChoice,
    SimulatedTrusted,
    SurrogateTrusted,
    Sweep,
    loads,
)
from famsec_core.assessment.result import AssessmentResult
from famsec_core.engine import simulate
from famsec_core.input_errors import InputEvidenceError
from famsec_core.values import NOT_UNDERSTOOD

TASK = ComponentChoice("vip-escort", {"network": "original", "p_trans": 0.8,
                                      "discount": 0.95, "rwd_sense": -100.0})
MCTS = {"iterations": 60, "exploration": 2000.0}


def _assessment(**changes: Any) -> Assessment:
    base = Assessment(TASK, (Candidate("shallow", "mcts", {**MCTS, "depth": 2}),
                             Candidate("deep", "mcts", {**MCTS, "depth": 6})),
                      SimulatedTrusted("value-iteration", label="vi"), episodes=12, seed=4)
    return Assessment(**{**{f: getattr(base, f) for f in
                            ("task", "candidates", "trusted", "factors", "evidence", "sweep",
                             "episodes", "seed", "title", "reward_range")}, **changes})


PLAN_ERRORS = [
    (dict(task=ComponentChoice("vip-escrt")), "task.name: no task named 'vip-escrt'; did "
     "you mean 'vip-escort'?"),
    (dict(task=ComponentChoice("vip-escort", {"p_trns": 0.5})), "task.params.p_trns: task "
     "'vip-escort' has no parameter 'p_trns'; did you mean 'p_trans'?"),
    (dict(task=ComponentChoice("vip-escort", {"p_trans": 1.5})), "task.params.p_trans: "),
    (dict(candidates=(Candidate("a", "mcts"), Candidate("b", "mctz"))),
     "candidates[1].solver: no solver named 'mctz'; did you mean 'mcts'?"),
    (dict(candidates=(Candidate("a", "mcts", {"depth": 0}),)),
     "candidates[0].params.depth: "),
    (dict(candidates=(Candidate("a", "mcts", {"dept": 3}),)),
     "candidates[0].params.dept: solver 'mcts' has no parameter 'dept'; did you mean "
     "'depth'?"),
    (dict(trusted=SimulatedTrusted("value-iteraton")),
     "trusted.solver: no solver named 'value-iteraton'"),
    (dict(trusted=SimulatedTrusted("value-iteration", {"eps": -1.0})),
     "trusted.params.eps: "),
    (dict(factors={"x_Q": FactorChoice("upm-lpm")}),
     "factors.x_Q.name: factor 'upm-lpm' measures x_O, not x_Q"),
    (dict(factors={"x_O": FactorChoice(None, {"thta": 1})}),
     "factors.x_O.params.thta: factor 'upm-lpm' has no parameter 'thta'; did you mean "
     "'theta'?"),
    (dict(sweep=Sweep({"task.p_tran": (0.5,)})), 'sweep."task.p_tran": task \'vip-escort\' '
     "has no parameter 'p_tran'; did you mean 'p_trans'?"),
    (dict(sweep=Sweep({"solver.eps": (0.1,)})), 'sweep."solver.eps": no candidate\'s solver '
     "has a parameter 'eps'"),
    (dict(sweep=Sweep({"solver.depth": (0, 3)})), "candidates[0].params.depth: "),
    (dict(trusted=SurrogateTrusted("/nonexistent/m.json")),
     "trusted.surrogate: surrogate file '/nonexistent/m.json' does not exist"),
    (dict(evidence={"x_I": Command("go", "nope")}),
     "evidence.x_I.interpreter: no interpreter named 'nope'"),
    (dict(evidence={"x_I": Command("   ", "vip-escort-profiles")}),
     "evidence.x_I.command: "),
    (dict(candidates=()), "candidates: give at least one candidate"),
]


@pytest.mark.parametrize(("changes", "message"), PLAN_ERRORS,
                         ids=[m.split(":")[0] for _, m in PLAN_ERRORS])
def test_a_bad_declaration_names_the_key_before_any_episode(
        changes: dict[str, Any], message: str, monkeypatch: pytest.MonkeyPatch) -> None:
    def no_simulation(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("an episode was simulated before every input was checked")

    monkeypatch.setattr("famsec_core.engine.simulate", no_simulation)
    with pytest.raises(AssessmentFileError) as info:
        _assessment(**changes).run(progress=False, store=None)
    assert str(info.value).startswith(f"a.toml: {message}") or \
        str(info.value).startswith(f"assessment: {message}"), str(info.value)


def test_the_source_named_in_errors_is_the_file() -> None:
    with pytest.raises(AssessmentFileError, match=r"^exp\.toml: task\.name: "):
        _assessment(task=ComponentChoice("nope")).plan(source="exp.toml")


def test_a_run_shares_one_trusted_run_and_one_reward_range() -> None:
    a = _assessment()
    result = a.run(progress=False, store=None)
    task = fc.create("task", "vip-escort", **TASK.params)
    trusted = simulate(task, fc.create("solver", "value-iteration"), episodes=12, seed=4)
    runs = {c.label: simulate(task, fc.create("solver", c.solver, **c.params), episodes=12,
                              seed=4) for c in a.candidates}
    assert [t.label for t in result.trusted] == ["vi"]
    np.testing.assert_array_equal(result.trusted[0].run.samples, trusted.samples)
    everything = np.concatenate([trusted.samples, *(r.samples for r in runs.values())])
    assert (result.reward_range.low, result.reward_range.high) == (everything.min(),
                                                                   everything.max())
    xq = fc.create("factor", "x_Q")
    for c in result.candidates:
        np.testing.assert_array_equal(c.run.samples, runs[c.label].samples)
        direct = xq.assess(fc.SolverQualityEvidence(runs[c.label], trusted,
                                                    result.reward_range))
        assert c.report["x_Q"].value == direct.value
        assert c.report["x_Q"].interval == direct.interval
        # Trusted and candidate share the assessment's seed and episode count: a paired
        # design, so x_Q's bootstrap resamples their episodes jointly.
        assert c.report["x_Q"].inputs["bootstrap"]["paired"] is True
        assert [f.kind for f in c.report.factors] == ["x_Q", "x_O"]
    assert result.labels() == ("shallow", "deep")
    assert "x_I is left out: no command declared" in result.notes


def test_a_solver_sweep_shares_the_trusted_run_and_a_task_sweep_does_not() -> None:
    a = _assessment(candidates=(Candidate("d", "mcts", MCTS), Candidate("vi", "value-iteration")),
                    sweep=Sweep({"solver.depth": (1, 3), "task.p_trans": (0.6, 0.9)}))
    plan = a.plan()
    assert [p.label for p in plan.points] == ["p_trans=0.6", "p_trans=0.9"]
    assert [[c.label for c in p.candidates] for p in plan.points] == \
        [["d (depth=1)", "d (depth=3)", "vi"]] * 2
    assert plan.runs == 2 * (1 + 3)
    done: list[str] = []
    result = a.run(progress=False, store=None, on_run=done.append)
    assert done == ["vi", "d (depth=1)", "d (depth=3)", "vi"] * 2  # one call per simulation
    assert len(result.trusted) == 2 and len(result.candidates) == 6
    assert result.labels()[0] == "d (depth=1) @ p_trans=0.6"
    assert result["vi @ p_trans=0.9"]["x_Q"].value == pytest.approx(1.0)


def test_a_command_configures_the_task_and_gives_x_i() -> None:
    a = _assessment(task=ComponentChoice("vip-escort", {"network": "original"}),
                    evidence={"x_I": Command("no risks: being caught would be a disaster",
                                             "vip-escort-profiles")})
    plan = a.plan()
    assert plan.interpretation is not None
    assert plan.points[0].task.options["rwd_caught"] == -10000.0  # the cautious profile
    result = a.run(progress=False, store=None)
    x_i = result["shallow"]["x_I"]
    assert x_i.kind == "x_I" and -1 <= x_i.value <= 1
    assert any("from the 'cautious' profile" in n for n in plan.notes)


def test_a_command_not_understood_is_a_flag_on_every_report() -> None:
    a = _assessment(evidence={"x_I": Command("florble the quux", "vip-escort-profiles")})
    result = a.run(progress=False, store=None)
    for c in result.candidates:
        assert [f.code for f in c.report.flags] == [NOT_UNDERSTOOD]
        assert c.report["x_I"].has_flag(NOT_UNDERSTOOD)
    assert "the command was not understood" in result.table() or \
        "was not understood" in result.candidates[0].report.table()


def test_a_declared_reward_range_is_used_for_every_x_q() -> None:
    rr = fc.RewardRange(-20000.0, 2000.0, source="declared")
    result = _assessment(reward_range=rr).run(progress=False, store=None)
    assert result.reward_range == rr
    assert all(c.report["x_Q"].inputs["reward_range"]["low"] == -20000.0
               for c in result.candidates)


def test_the_result_round_trips_through_json() -> None:
    result = _assessment().run(progress=False, store=None)
    again = AssessmentResult.from_json(result.to_json())
    assert again.to_json() == result.to_json()
    assert again.table() == result.table()


def test_a_file_plan_describes_what_will_run() -> None:
    text = """
schema = 1
episodes = 5
[task]
name = "vip-escort"
[[candidates]]
label = "d"
solver = "mcts"
params = { iterations = 50 }
[trusted]
solver = "value-iteration"
[sweep]
grid = { "solver.depth" = [1, 2] }
"""
    described = loads(text).plan().describe()
    assert "5 episodes per run, seed 0; 3 runs" in described
    assert "candidate 'd (depth=1)': mcts(depth=1, iterations=50)" in described


def test_x_m_from_a_simulated_field_and_from_a_file(tmp_path: Any) -> None:
    from famsec_core.assessment import ObservationsFile, SimulatedField
    from famsec_core.observations import write_observations

    field = _assessment(evidence={"x_M": SimulatedField({"p_trans": 0.5}, 300)})
    result = field.run(progress=False, store=None)
    for c in result.candidates:
        x_m = c.report["x_M"]
        assert x_m.kind == "x_M" and x_m.inputs["source"].startswith("simulated: 300 transitions")
    # The same transitions written to a file give the same x_M for every candidate.
    from famsec_core.observations import simulate_observations

    task = fc.create("task", "vip-escort", **TASK.params)
    world = fc.create("task", "vip-escort", **{**TASK.params, "p_trans": 0.5})
    window = simulate_observations(task, world, fc.create("solver", "mcts", **MCTS, depth=2),
                                   transitions=300, seed=4)
    path = write_observations(tmp_path / "obs.jsonl", window)
    from_file = _assessment(evidence={"x_M": ObservationsFile(path)}).run(progress=False,
                                                                           store=None)
    assert from_file["shallow"]["x_M"].value == result["shallow"]["x_M"].value
    assert from_file["deep"]["x_M"].value == from_file["shallow"]["x_M"].value


def test_x_m_file_errors_name_the_key(tmp_path: Any) -> None:
    from famsec_core.assessment import ObservationsFile, SimulatedField

    bad = tmp_path / "obs.jsonl"
    bad.write_text('{"state": [1, 99], "action": 0, "next_state": [2, 5]}\n')
    with pytest.raises(InputEvidenceError) as err:  # the file's own line, not nested
        _assessment(evidence={"x_M": ObservationsFile(bad)}).plan()
    assert (err.value.path, err.value.line, err.value.field) == (str(bad), 1, "state")
    with pytest.raises(AssessmentFileError, match=r"evidence\.x_M\.world\.p_tran: task "
                       r"'vip-escort' has no parameter 'p_tran'; did you mean 'p_trans'"):
        _assessment(evidence={"x_M": SimulatedField({"p_tran": 0.5}, 10)}).plan()
    with pytest.raises(AssessmentFileError, match=r"evidence\.x_M\.world: these world "
                       "parameters change the task's states"):
        _assessment(evidence={"x_M": SimulatedField({"network": "medium"}, 10)}).plan()


def test_x_p_reads_the_history_before_and_records_after(tmp_path: Any) -> None:
    from famsec_core.assessment import HistoryFile
    from famsec_core.history import HistoryStore

    path = tmp_path / "past.db"
    with pytest.raises(AssessmentFileError, match=r"evidence\.x_P\.path: history file .* does "
                       r"not exist"):
        _assessment(evidence={"x_P": HistoryFile(path)}).plan()
    first = _assessment(evidence={"x_P": HistoryFile(path, record=True)}).run(
        progress=False, store=None)
    assert first["shallow"]["x_P"].value == 0.0  # no past yet: "no information"
    assert len(HistoryStore(path, create=False)) == 2
    # A rerun of the same assessment is not its own past, and is not recorded twice.
    again = _assessment(evidence={"x_P": HistoryFile(path, record=True)}).run(
        progress=False, store=None)
    assert len(HistoryStore(path, create=False)) == 2
    assert any("identical to this one" in n for n in again.notes)
    assert any("already recorded" in n for n in again.notes)
    # Another seed's runs have a past: the two recorded runs on the same task.
    other = _assessment(seed=5, evidence={"x_P": HistoryFile(path)}).run(progress=False,
                                                                        store=None)
    x_p = other["deep"]["x_P"].inputs
    assert (x_p["history"], x_p["used"]) == (2, 1)  # the other solver's run is excluded
