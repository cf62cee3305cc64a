"""Observed episodes: the file format, its checks, the model check, the converter, and
ObservationEvidence."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core import EvidenceError, FamsecError, ObservationEvidence
from famsec_core.observation_model import SensorObservationModel
from famsec_core.observed_episodes import (
    OBSERVED_EPISODES_FORMAT,
    ObservedEpisode,
    ObservedEpisodes,
    observed_episodes_from_json,
    observed_episodes_of,
    read_observed_episodes,
    split_by_state,
    write_observed_episodes,
)
from famsec_core.values import EpisodeTable

SENSORS = (0, 2, 4, 5, 6, 7, 8, 9, 11)  # the authors' nine on the original, 0-based


@pytest.fixture(scope="module")
def mdp() -> fc.TabularMDP:
    return fc.create("task", "vip-escort", network="original").tabular()


def sensors(tp: float = 0.85, fp: float = 0.15) -> SensorObservationModel:
    return SensorObservationModel(13, SENSORS, tp, fp)


def walk(mdp: fc.TabularMDP, rng: np.random.Generator, steps: int) -> ObservedEpisode:
    """One random-action episode of the escort, observed (bits from the pursuer's node)."""
    lay, n_u = mdp.factored, 13
    s = mdp.initial_state
    acts, us, rows, ended = [], [s // n_u], [], False
    model = sensors()
    for _ in range(steps):
        a = int(rng.integers(mdp.n_actions))
        nxt, prob, _ = mdp.row(s, a)
        s = int(nxt[min(np.searchsorted(np.cumsum(prob), rng.random(), side="right"),
                        len(nxt) - 1)])
        acts.append(a)
        us.append(s // n_u)
        if mdp.terminal[s]:
            ended = True
            break
        rows.append(model.sample(s % n_u, rng))
    assert lay is not None
    return ObservedEpisode(acts, us, np.array(rows, np.uint8).reshape(len(rows), 9), ended)


def episodes(mdp: fc.TabularMDP, n: int = 3, seed: int = 0) -> ObservedEpisodes:
    rng = np.random.default_rng(seed)
    return ObservedEpisodes([walk(mdp, rng, 30) for _ in range(n)], source="walks")


def doc(**episode: object) -> dict:
    base = {"actions": [0], "controlled": [0, 1], "ended": False, "bits": ["000000000"]}
    base.update(episode)
    return {"format": OBSERVED_EPISODES_FORMAT, "version": 1, "episodes": [base]}


# -- the file ----------------------------------------------------------------------------------

@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(1, 4))
def test_round_trip(tmp_path_factory: pytest.TempPathFactory, seed: int, n: int) -> None:
    m = fc.create("task", "vip-escort", network="original").tabular()
    eps = episodes(m, n, seed)
    path = tmp_path_factory.mktemp("eps") / "e.json"
    write_observed_episodes(path, eps)
    again = read_observed_episodes(path)
    assert again.episodes == eps.episodes
    assert json.loads(path.read_text())["format"] == OBSERVED_EPISODES_FORMAT
    assert again.n_observations == eps.n_observations


def test_bits_as_lists_or_strings_read_alike() -> None:
    a = observed_episodes_from_json(doc(bits=["010000001"]))
    b = observed_episodes_from_json(doc(bits=[[0, 1, 0, 0, 0, 0, 0, 0, 1]]))
    assert a.episodes == b.episodes
    assert a.episodes[0].bits.dtype == np.uint8


@pytest.mark.parametrize(("data", "names"), [
    ([], "expected a JSON object"),
    ({"format": "other", "version": 1, "episodes": []}, "'format' is 'other'"),
    ({"format": OBSERVED_EPISODES_FORMAT, "version": 7, "episodes": []}, "'version' is 7"),
    ({"format": OBSERVED_EPISODES_FORMAT, "version": 1, "episodes": []}, "'episodes'"),
    (doc(actions=[0, 1]), "episode 0: 'controlled' has 2 entries for 2 actions"),
    (doc(actions=[0.5]), "episode 0, step 0: 'actions' holds 0.5"),
    (doc(controlled=[0, "x"]), "episode 0, step 1: 'controlled' holds 'x'"),
    (doc(bits=["01x000000"]), "episode 0, step 1: 'bits' '01x000000'"),
    (doc(bits=[[0, 2]]), "episode 0, step 1: 'bits' [0, 2]"),
    (doc(bits=[]), "episode 0: 'bits' has 0 entries; expected 1"),
    (doc(ended="no"), "episode 0: 'ended' = 'no'"),
    (doc(ended=True), "episode 0: 'bits' has 1 entries; expected 0"),
    ({"format": OBSERVED_EPISODES_FORMAT, "version": 1,
      "episodes": [{"actions": []}]}, "episode 0: missing 'controlled', 'ended', 'bits'"),
])
def test_bad_documents_name_episode_step_and_field(data: object, names: str) -> None:
    with pytest.raises(EvidenceError) as err:
        observed_episodes_from_json(data, "f.json")
    line = str(err.value)
    assert "\n" not in line and line.startswith("f.json") and names in line, line


@pytest.mark.parametrize("bits", [[[2, 0]], [[-1, 0]], [[0.5, 1]]])
def test_episodes_from_python_refuse_bits_other_than_0_and_1(bits: list) -> None:
    with pytest.raises(EvidenceError, match="other than 0 and 1"):
        ObservedEpisode([0], [0, 1], bits)


def test_bits_of_two_widths_are_refused() -> None:
    data = doc()
    data["episodes"].append({"actions": [0], "controlled": [0, 1], "ended": False,
                             "bits": ["0000"]})
    with pytest.raises(EvidenceError, match="episode 1, step 1: 'bits' has 4 sensors; "
                                            "earlier episodes have 9"):
        observed_episodes_from_json(data, "f.json")


def test_file_errors_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(FamsecError, match="does not exist"):
        read_observed_episodes(tmp_path / "none.json")
    with pytest.raises(FamsecError, match="is a folder"):
        read_observed_episodes(tmp_path)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(EvidenceError, match="bad.json.*not valid JSON"):
        read_observed_episodes(bad)
    bad.write_text(json.dumps(doc(actions=[0, 0])))
    with pytest.raises(EvidenceError, match=r"bad\.json.*episode 0"):
        read_observed_episodes(bad)
    with pytest.raises(FamsecError, match="folder .* does not exist"):
        write_observed_episodes(tmp_path / "no" / "e.json", observed_episodes_from_json(doc()))


# -- the model check ---------------------------------------------------------------------------

def test_walks_pass_the_model_check(mdp: fc.TabularMDP) -> None:
    episodes(mdp, 5).check_against(mdp.factored, sensors())


@pytest.mark.parametrize(("episode", "names"), [
    ({"controlled": [0, 20]}, "step 1: 'controlled' 20 is outside"),
    ({"actions": [9]}, "step 0: 'actions' 9 is outside"),
    ({"controlled": [0, 12]}, "step 1: 'controlled' 12 after 0 under action 0 is a move"),
    ({"controlled": [12, 12]}, "step 0: 'controlled' 12 ends the episode"),
    ({"bits": ["0000"]}, "step 1: 'bits' has 4 sensors; the task's field has 9"),
])
def test_observations_the_model_cannot_produce(mdp: fc.TabularMDP, episode: dict,
                                               names: str) -> None:
    eps = observed_episodes_from_json(doc(**episode), "f.json")
    with pytest.raises(EvidenceError) as err:
        eps.check_against(mdp.factored, sensors())
    assert names in str(err.value) and str(err.value).startswith("f.json: episode 0")


def test_a_step_to_the_exit_that_goes_on_is_refused(mdp: fc.TabularMDP) -> None:
    lay = mdp.factored
    exit_index = int(np.flatnonzero(lay.terminal.all(axis=1))[0])
    # a controlled move into the exit under some action
    for u in range(lay.n_controlled):
        for a in range(lay.n_actions):
            r = u * lay.n_actions + a
            nxt = lay.controlled_next[lay.controlled_ptr[r]:lay.controlled_ptr[r + 1]]
            if exit_index in nxt and u != exit_index:
                eps = observed_episodes_from_json(
                    doc(actions=[a], controlled=[u, exit_index]), "f.json")
                with pytest.raises(EvidenceError, match="ends the episode whatever"):
                    eps.check_against(lay, sensors())
                ended = observed_episodes_from_json(
                    doc(actions=[a], controlled=[u, exit_index], ended=True, bits=[]))
                ended.check_against(lay, sensors())
                return
    pytest.fail("no move into the exit")


# -- the evidence ------------------------------------------------------------------------------

def test_evidence_checks_prior_and_episodes(mdp: fc.TabularMDP) -> None:
    eps = episodes(mdp)
    prior = np.eye(mdp.n_states)[mdp.initial_state]
    ev = ObservationEvidence(eps, mdp.factored, sensors(), prior)
    assert ev.start_prior(0).sum() == pytest.approx(1.0)
    ObservationEvidence(eps, mdp.factored, sensors(), np.full(13, 1 / 13))
    with pytest.raises(EvidenceError, match="prior has shape"):
        ObservationEvidence(eps, mdp.factored, sensors(), np.ones(5) / 5)
    with pytest.raises(EvidenceError, match="sum to 1"):
        ObservationEvidence(eps, mdp.factored, sensors(), np.full(13, 0.5))
    bad = observed_episodes_from_json(doc(controlled=[0, 12]), "f.json")
    with pytest.raises(EvidenceError, match="f.json: episode 0, step 1"):
        ObservationEvidence(bad, mdp.factored, sensors(), prior)
    at_start = np.zeros(13)
    at_start[0] = 1.0  # the pursuer on the UGV's start node: the episode is over
    with pytest.raises(EvidenceError, match="step 0: the agent's prior gives the start"):
        ObservationEvidence(eps, mdp.factored, sensors(), at_start)


def test_from_task_needs_a_sensor_model() -> None:
    with pytest.raises(EvidenceError, match="has no sensor observation model"):
        ObservationEvidence.from_task(fc.create("task", "vip-escort"),
                                      observed_episodes_from_json(doc()))


# -- the converter -----------------------------------------------------------------------------

def _table(mdp: fc.TabularMDP, n: int, seed: int) -> tuple[EpisodeTable, list[ObservedEpisode]]:
    """A synthetic recorded run: escort states (1-based nodes), actions, observations
    (u, bits) in the contract's form, and the episodes it must convert to."""
    rng = np.random.default_rng(seed)
    model = sensors()
    records, expected, all_obs = [], [], []
    for i in range(n):
        s = mdp.initial_state
        states, acts, obs, us, rows, ended = [mdp.decode(s)], [], [], [s // 13], [], False
        obs.append((mdp.decode(s)[0], None))
        for _ in range(25):
            a = int(rng.integers(mdp.n_actions))
            nxt, prob, _ = mdp.row(s, a)
            s = int(nxt[min(np.searchsorted(np.cumsum(prob), rng.random(), side="right"),
                            len(nxt) - 1)])
            acts.append(a)
            states.append(mdp.decode(s))
            us.append(s // 13)
            if mdp.terminal[s]:
                obs.append(None)
                ended = True
                break
            bits = model.sample(s % 13, rng)
            obs.append((mdp.decode(s)[0], tuple(int(b) for b in bits)))
            rows.append(bits)
        records.append(fc.EpisodeRecord(i, 0.0, 0.0, len(acts), "x", tuple(states),
                                        tuple(acts), tuple(0.0 for _ in acts)))
        expected.append(ObservedEpisode(acts, us, np.array(rows, np.uint8).reshape(-1, 9),
                                        ended))
        all_obs += obs
    table = EpisodeTable.from_records(records)
    per_state = dict(table.per_state)
    column = np.empty(len(all_obs), dtype=object)
    column[:] = all_obs
    per_state["observations"] = column
    table = EpisodeTable(table.index, table.reward, table.discounted_return, table.steps,
                         table.outcome, table.outcome_names, dict(table.per_step), per_state)
    return table, expected


def test_converter_from_a_recorded_run(mdp: fc.TabularMDP) -> None:
    table, expected = _table(mdp, 6, 3)
    eps = observed_episodes_of(table, split_by_state(mdp), source="run")
    assert eps.episodes == tuple(expected)
    assert any(e.ended for e in eps.episodes)
    eps.check_against(mdp.factored, sensors())
    dist = fc.RewardDistribution.from_samples(table.reward, episodes=table)
    assert observed_episodes_of(dist, split_by_state(mdp)).episodes == tuple(expected)


def test_converter_refuses_runs_without_observations(mdp: fc.TabularMDP) -> None:
    table, _ = _table(mdp, 2, 0)
    bare = EpisodeTable(table.index, table.reward, table.discounted_return, table.steps,
                        table.outcome, table.outcome_names, dict(table.per_step),
                        {"states": table.per_state["states"]})
    with pytest.raises(EvidenceError, match="no recorded 'observations'"):
        observed_episodes_of(bare, split_by_state(mdp))
    per_state = dict(table.per_state)
    column = per_state["observations"].copy()
    column[1] = None  # a missing observation in the middle of an episode
    per_state["observations"] = column
    broken = EpisodeTable(table.index, table.reward, table.discounted_return, table.steps,
                          table.outcome, table.outcome_names, dict(table.per_step), per_state)
    with pytest.raises(EvidenceError, match="episode 0, step 1: no observation"):
        observed_episodes_of(broken, split_by_state(mdp))


def test_the_documented_example_file_is_valid(mdp: fc.TabularMDP) -> None:
    text = (Path(__file__).resolve().parents[1] / "docs" / "model-validity.md").read_text()
    block = text.split('```json\n{"format": "famsec-observed-episodes"', 1)[1]
    data = json.loads('{"format": "famsec-observed-episodes"' + block.split("```", 1)[0])
    eps = observed_episodes_from_json(data, "docs")
    eps.check_against(mdp.factored, sensors())
    assert eps.source == "field trial 3" and eps.task["name"] == "vip-escort-sensors"
