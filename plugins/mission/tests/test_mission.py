"""assess_mission: the five-factor report, its drill-down, missing evidence, bad input."""

from __future__ import annotations

import json
import shutil
import sqlite3
from pathlib import Path

import famsec_mission.mission as mission_mod
import numpy as np
import pytest
from famsec_mission import assess_mission, configure_task

import famsec_core as fc
from famsec_core import (
    FACTOR_KINDS,
    EvidenceError,
    FamsecError,
    HistoryStore,
    ParameterError,
    RewardRange,
    SelfConfidenceReport,
    StoreError,
    Transition,
)
from famsec_core.observations import FieldSimulation, Observations
from famsec_core.values import NOT_UNDERSTOOD

FIELD = FieldSimulation(300, {"p_trans": 0.7})
SMALL = {kind: {"resamples": 100} for kind in ("x_Q", "x_O", "x_P", "x_M")}


def _report(command, candidate, trusted, history, **kw) -> SelfConfidenceReport:
    args = dict(observations=FIELD, history=history, episodes=20, seed=1, workers=1,
                factor_params=SMALL)
    args.update(kw)
    return assess_mission(command, candidate=candidate, trusted=trusted, **args)


@pytest.fixture
def report(command, candidate, trusted, history_file) -> SelfConfidenceReport:
    return _report(command, candidate, trusted, history_file)


def test_all_five_factors_in_range_with_drilldown(report: SelfConfidenceReport) -> None:
    assert tuple(f.kind for f in report.factors) == FACTOR_KINDS
    assert all(f.in_range for f in report.factors), [(f.kind, f.value) for f in report.factors]
    xi, xm, xq, xo, xp = (report[k] for k in FACTOR_KINDS)
    assert xi.inputs["top"] == "cautious" and xi.inputs["known"]
    assert xm.inputs["window"] == 300 and len(xm.inputs["surprise"]) == 300
    assert xm.inputs["source"].startswith("simulated: 300 transitions")
    assert "p_trans=0.7" in xm.inputs["source"]
    assert xm.inputs["model"]["params"]["p_trans"] == 0.8
    assert xq.inputs["trusted_solver"]["name"] == "value-iteration"
    assert xq.inputs["trusted_run"]["n"] == 20 and xq.inputs["candidate_run"]["n"] == 20
    assert xq.inputs["candidate_run"]["seed"] == 1
    rr = xq.inputs["reward_range"]
    low = min(xq.inputs["trusted_run"]["min"], xq.inputs["candidate_run"]["min"])
    high = max(xq.inputs["trusted_run"]["max"], xq.inputs["candidate_run"]["max"])
    assert (rr["low"], rr["high"]) == (low, high) and "both solvers" in rr["source"]
    assert xo.inputs["n"] == 20
    assert xp.inputs["used"] == 3 and xp.label != "no information"
    for f in (xm, xq, xo, xp):
        assert f.interval is not None and f.interval.low <= f.value <= f.interval.high
    # the task is the one the command asked for
    params = report.task["params"]
    assert (params["rwd_exit"], params["rwd_caught"], params["rwd_sense"]) == (2000, -10000, -20)
    assert report.solver["name"] == "mcts"
    assert not any("not assessed" in n for n in report.notes)
    table = report.table()
    assert all(k in table for k in FACTOR_KINDS) and "cautious" in table


def test_json_round_trip(report: SelfConfidenceReport) -> None:
    text = json.dumps(report.to_json(), allow_nan=False)
    again = SelfConfidenceReport.from_json(json.loads(text))
    assert again == report
    assert again.table() == report.table()


def test_same_seed_same_report(report, command, candidate, trusted, history_file) -> None:
    assert _report(command, candidate, trusted, history_file) == report


def test_workers_do_not_change_the_report(report, command, candidate, trusted,
                                          history_file) -> None:
    assert _report(command, candidate, trusted, history_file, workers=2) == report


def test_each_factor_without_evidence_is_left_out_with_a_note(candidate) -> None:
    rep = assess_mission(None, candidate=candidate, episodes=10, seed=0, workers=1)
    assert [f.kind for f in rep.factors] == ["x_O"]
    for kind in ("x_I", "x_M", "x_Q", "x_P"):
        assert kind not in rep
        assert sum(n.startswith(f"{kind} not assessed") for n in rep.notes) == 1, rep.notes


def test_one_missing_factor_leaves_the_others(command, candidate, trusted) -> None:
    rep = _report(command, candidate, trusted, None, observations=None)
    assert [f.kind for f in rep.factors] == ["x_I", "x_Q", "x_O"]
    assert any(n.startswith("x_M not assessed") for n in rep.notes)
    assert any(n.startswith("x_P not assessed") for n in rep.notes)


def test_explicit_task_params_override_the_profile(command, candidate) -> None:
    rep = assess_mission(command, candidate=candidate, task_params={"rwd_sense": -50.0,
                                                                    "p_trans": 0.9},
                         episodes=5, seed=0, workers=1)
    params = rep.task["params"]
    assert (params["rwd_sense"], params["rwd_caught"], params["p_trans"]) == (-50, -10000, 0.9)
    assert any("rwd_sense=-50 given, overriding the profile's -20" in n for n in rep.notes)
    assert any(n == "task: p_trans=0.9 given" for n in rep.notes)


def test_configure_task_without_command_uses_given_params() -> None:
    mt = configure_task(None, task_params={"p_trans": 0.6})
    assert mt.interpretation is None and mt.task.options["p_trans"] == 0.6
    assert mt.task.options["rwd_caught"] == -2000.0  # the task's own default


def test_unknown_command_is_reported_not_refused(candidate) -> None:
    rep = assess_mission("flibber the wotsit quarkly", candidate=candidate, episodes=5,
                         seed=0, workers=1)
    assert not rep["x_I"].inputs["known"] and rep["x_I"].value < 0
    assert [f.code for f in rep.flags] == [NOT_UNDERSTOOD]
    assert rep["x_I"].has_flag(NOT_UNDERSTOOD) and "was not understood" in rep.flags[0].message
    assert f"warning: {rep.flags[0].message}" in rep.table().splitlines()


def test_trusted_surrogate(command, candidate, surrogate_file) -> None:
    rep = _report(command, candidate, surrogate_file, None, observations=None)
    xq = rep["x_Q"]
    s = xq.inputs["surrogate"]
    assert s["name"] == "gp" and s["file"] == str(surrogate_file)
    assert s["inputs"]["p_trans"] == 0.8 and s["in_domain"]
    assert xq.inputs["reward_range"]["source"].startswith("min/max of all trusted")
    assert xq.inputs["candidate_run"]["n"] == 20
    assert any(n.startswith("x_Q: trusted solver: surrogate 'gp'") for n in rep.notes)
    assert 0 < xq.value < 2 and rep["x_O"].inputs["n"] == 20
    assert SelfConfidenceReport.from_json(json.loads(rep.dumps())) == rep


def test_record_history_appends_once(tmp_path, command, candidate) -> None:
    path = tmp_path / "new.db"
    args = dict(candidate=candidate, history=path, record_history=True, episodes=20,
                workers=1, factor_params={"x_O": {"resamples": 0}, "x_P": {"resamples": 0}})
    first = assess_mission(command, seed=1, **args)
    assert path.exists() and len(HistoryStore(path)) == 1
    assert first["x_P"].label == "no information" and first["x_P"].value == 0.0
    assert any("(new, empty)" in n for n in first.notes)
    assert any("appended; the store now holds 1 run" in n for n in first.notes)
    # the identical run again: it is not its own past, and it is not appended twice
    again = assess_mission(command, seed=1, **args)
    assert len(HistoryStore(path)) == 1
    assert any("already recorded; not appended again" in n for n in again.notes)
    assert any("(1 run of" in n for n in again.notes)
    assert any(n.startswith("x_P: left out 1 run identical to this one") for n in again.notes)
    assert again["x_P"].label == "no information" and again["x_P"].value == 0.0
    assert again["x_P"].inputs["history"] == 0 and again["x_P"].inputs["used"] == 0
    assert again["x_P"] == first["x_P"]
    # a genuinely different earlier run (another seed) still counts
    other = assess_mission(command, seed=2, **args)
    assert len(HistoryStore(path)) == 2 and other["x_P"].inputs["used"] == 1
    assert not any("left out" in n for n in other.notes)
    stored = HistoryStore(path).records()[0].outcomes
    assert other["x_P"].inputs["weighted_mean"] == pytest.approx(float(np.mean(stored)))
    # seed 1 once more: the seed-2 run counts, its own earlier record does not
    third = assess_mission(command, seed=1, **args)
    assert len(HistoryStore(path)) == 2
    assert third["x_P"].inputs["history"] == 1 and third["x_P"].inputs["used"] == 1
    assert any(n.startswith("x_P: left out 1 run identical") for n in third.notes)


def test_identical_run_left_out_without_recording(tmp_path, command, candidate,
                                                  history_file) -> None:
    # recorded by hand (not by the mission), then read without --record-history
    path = tmp_path / "past.db"
    shutil.copy(history_file, path)
    args = dict(candidate=candidate, history=path, episodes=20, seed=1, workers=1,
                factor_params={"x_O": {"resamples": 0}, "x_P": {"resamples": 0}})
    before = assess_mission(command, **args)
    assert before["x_P"].inputs["history"] == 3
    run = mission_mod.simulate(configure_task(command).task, candidate, episodes=20, seed=1,
                               workers=1, progress=False)
    with HistoryStore(path) as store:
        store.record_run(configure_task(command).task, candidate, run)
        assert len(store) == 4
    after = assess_mission(command, **args)
    assert after["x_P"] == before["x_P"]
    assert any(n.startswith("x_P: left out 1 run identical") for n in after.notes)


@pytest.mark.parametrize("failure", ["interrupted", "invalid"])
def test_failed_mission_leaves_no_new_history_file(tmp_path, monkeypatch, command, candidate,
                                                   failure) -> None:
    path = tmp_path / "new.db"
    args = dict(candidate=candidate, history=path, record_history=True, episodes=5, seed=0,
                workers=1)
    if failure == "interrupted":
        def interrupt(*a, **k):
            raise KeyboardInterrupt

        monkeypatch.setattr(mission_mod, "simulate", interrupt)
        with pytest.raises(KeyboardInterrupt):
            assess_mission(command, **args)
    else:
        with pytest.raises(ParameterError, match="p_trans"):
            assess_mission(command, task_params={"p_trans": 1.5}, **args)
    assert list(tmp_path.iterdir()) == []


def test_zero_reward_range_leaves_x_q_out(candidate, trusted) -> None:
    # One step from the start can neither exit nor be caught: every episode scores rwd_sense.
    rep = assess_mission(None, candidate=candidate, trusted=trusted,
                         task_params={"max_steps": 1}, episodes=5, seed=0, workers=1)
    assert "x_Q" not in rep and "x_O" in rep
    assert any(n.startswith("x_Q not assessed: every episode of both solvers scored -100")
               for n in rep.notes)
    given = assess_mission(None, candidate=candidate, trusted=trusted,
                           task_params={"max_steps": 1}, episodes=5, seed=0, workers=1,
                           reward_range=RewardRange(-200, 0, source="test"))
    assert given["x_Q"].value == pytest.approx(1.0)
    assert given["x_Q"].inputs["reward_range"]["source"] == "test"


def test_chosen_factor_implementations(command, candidate) -> None:
    rep = assess_mission(command, candidate=candidate, factors={"x_O": "goa"}, episodes=10,
                         seed=0, workers=1, factor_params={"x_O": {"resamples": 0}})
    assert rep["x_O"].factor == "goa"


def test_given_transitions_are_scored_against_the_configured_task(command, candidate) -> None:
    task = configure_task(command).task
    policy = fc.create("solver", "value-iteration").solve(task, 0)
    from famsec_core.engine import episode_seeds, run_episode

    obs = []
    for i, seq in enumerate(episode_seeds(4, 30)):
        ep = run_episode(task, policy, seq, i, task.max_steps, record=True)
        obs += [Transition(s, a, s2) for s, a, s2 in zip(ep.states, ep.actions, ep.states[1:])]
    rep = assess_mission(command, candidate=candidate, observations=obs, episodes=5, seed=0,
                         workers=1)
    assert rep["x_M"].inputs["window"] == len(obs) and rep["x_M"].inputs["source"] == "given"
    assert rep["x_M"].value > 0.5  # drawn from the model itself


# --------------------------------------------------------------------------- bad input


@pytest.fixture
def no_simulation(monkeypatch):
    def boom(*a, **k):
        pytest.fail("simulated before the input was checked")

    monkeypatch.setattr(mission_mod, "simulate", boom)
    monkeypatch.setattr(mission_mod, "simulate_observations", boom)


def _newer_history(tmp_path: Path, history_file: Path) -> Path:
    path = tmp_path / "newer.db"
    shutil.copy(history_file, path)
    conn = sqlite3.connect(path)
    conn.execute("PRAGMA user_version=2")
    conn.close()
    return path


BAD = {
    "empty command": (dict(command="   "), EvidenceError, "is empty"),
    "command not text": (dict(command=42), EvidenceError, "must be a string"),
    "missing history": (dict(history="nope.db"), StoreError, "does not exist"),
    "newer history": ("newer", StoreError, "newer famsec"),
    "bad state": (dict(observations=[Transition((1, 4), 0, (2, 5)),
                                     Transition((1, 99), 0, (2, 4))]),
                  EvidenceError, r"observation 2: state \(1, 99\) is not a state"),
    "bad action": (dict(observations=[Transition((1, 4), 9, (2, 5))]), EvidenceError,
                   "action 9 must be an integer from 0 to 3"),
    "not a transition": (dict(observations=[((1, 4), 0, (2, 5))]), EvidenceError,
                         "expected a famsec Transition"),
    "empty window": (dict(observations=[]), EvidenceError, "window is empty"),
    "candidate by name": (dict(candidate="mcts"), ParameterError, "must be a famsec Solver"),
    "trusted by bad type": (dict(trusted=3), ParameterError, "must be a famsec Solver"),
    "missing surrogate": (dict(trusted="none.json"), StoreError, "does not exist"),
    "unknown interpreter": (dict(interpreter="vip"), FamsecError, "no interpreter named"),
    "bad task param": (dict(task_params={"p_trans": 1.5}), ParameterError, "p_trans"),
    "bad world param": (dict(observations=FieldSimulation(10, {"p_tran": 0.5})),
                        ParameterError, "did you mean 'p_trans'"),
    "world changes actions": (dict(observations=FieldSimulation(
        10, {"actions": "neighbours+stay"})), ParameterError,
        "model: 169 states and 4 actions; world: 169 states and 5 actions"),
    "world changes states": (dict(observations=FieldSimulation(
        10, {"network": "medium"})), ParameterError, "change the task's states or actions"),
    "unknown factor kind": (dict(factor_params={"x_Z": {}}), ParameterError, "'x_Z'"),
    "wrong factor kind": (dict(factors={"x_O": "solver-quality"}), ParameterError,
                          "measures x_Q, not x_O"),
    "wrong evidence": (dict(factors={"x_M": "gaussian-surprise-index"}), ParameterError,
                       "needs GaussianPredictionEvidence"),
    "bad factor param": (dict(factor_params={"x_Q": {"bootstrp": 1}}), ParameterError,
                         "bootstrp"),
    "solver inputs without surrogate": (dict(solver_inputs={"depth": 3}), ParameterError,
                                        "surrogate's inputs"),
    "record without history": (dict(history=None, record_history=True), ParameterError,
                               "needs a history store"),
    "history folder missing": (dict(history="no/such/past.db", record_history=True),
                               StoreError, "folder 'no/such' does not exist"),
    "episodes": (dict(episodes=0), ParameterError, "episodes 0"),
    "seed": (dict(seed=-1), ParameterError, "seed -1"),
    "workers": (dict(workers=0), ParameterError, "workers 0"),
    "save folder missing": (dict(observations=FieldSimulation(
        10, save_to="no/such/folder/obs.jsonl")), FamsecError, "does not exist"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_fails_before_simulating(case, tmp_path, monkeypatch, no_simulation,
                                           command, candidate, trusted, history_file) -> None:
    monkeypatch.chdir(tmp_path)
    changes, error, match = BAD[case]
    if changes == "newer":
        changes = dict(history=_newer_history(tmp_path, history_file))
    args = dict(command=command, candidate=candidate, trusted=trusted, history=history_file,
                episodes=5, seed=0)
    with pytest.raises(error, match=match):
        args.update(changes)
        assess_mission(**args)


def test_bad_observations_file_fails_before_simulating(tmp_path, no_simulation, command,
                                                       candidate) -> None:
    path = tmp_path / "obs.jsonl"
    path.write_text('{"state": [1, 4], "action": 0, "next_state": [2, 5]}\n\n'
                    '{"state": [1, 4], "action": 0, "next_state": [14, 5]}\n')
    with pytest.raises(EvidenceError, match=r"obs.jsonl:3: state \(14, 5\) is not a state"):
        assess_mission(command, candidate=candidate, observations=path, episodes=5)


def test_observations_object_passes_through(command, candidate) -> None:
    window = Observations([Transition((1, 4), 0, (2, 5))] * 30, source="a test window")
    rep = assess_mission(command, candidate=candidate, observations=window, episodes=5,
                         workers=1, factor_params={"x_M": {"resamples": 0}})
    assert rep["x_M"].inputs["source"] == "a test window"
