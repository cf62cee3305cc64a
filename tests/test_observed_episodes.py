"""Observed episodes: the file format, its checks, the model check, the converter, and
ObservationEvidence."""

from __future__ import annotations

import json
from pathlib import Path

import attrs
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core import EvidenceError, FamsecError, ObservationEvidence
from famsec_core.input_errors import InputEvidenceError, InputFileError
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


def _refusals(data: object) -> tuple[InputEvidenceError, EvidenceError]:
    """The refusal of ``data`` read from file ``f.json``, and of the same document
    without a file (source ``f.json``)."""
    with pytest.raises(InputEvidenceError) as from_file:
        observed_episodes_from_json(data, "ignored", path="f.json")
    with pytest.raises(EvidenceError) as given_data:
        observed_episodes_from_json(data, "f.json")
    return from_file.value, given_data.value


@pytest.mark.parametrize(("data", "field"), [
    ([], None),
    ({"format": "other", "version": 1, "episodes": []}, "format"),
    ({"version": 1, "episodes": []}, "format"),
    ({"format": OBSERVED_EPISODES_FORMAT, "version": 7, "episodes": []}, "version"),
    ({"format": OBSERVED_EPISODES_FORMAT, "version": True, "episodes": []}, "version"),
    ({"format": OBSERVED_EPISODES_FORMAT, "version": 1, "episodes": []}, "episodes"),
    ({"format": OBSERVED_EPISODES_FORMAT, "version": 1, "task": 3, "episodes": []}, "task"),
    ({"format": OBSERVED_EPISODES_FORMAT, "version": 1, "source": 3, "episodes": []},
     "source"),
    ({"format": OBSERVED_EPISODES_FORMAT, "version": 1, "episodes": [3]}, "episodes[0]"),
    (doc(actions=[0, 1]), "episodes[0].controlled"),
    (doc(actions=[0.5]), "episodes[0].actions[0]"),
    (doc(actions=[-1]), "episodes[0].actions[0]"),
    (doc(actions=[2**64]), "episodes[0].actions[0]"),
    (doc(actions=3), "episodes[0].actions"),
    (doc(controlled=[0, "x"]), "episodes[0].controlled[1]"),
    (doc(bits=["01x000000"]), "episodes[0].bits[0]"),
    (doc(bits=[[0, 2]]), "episodes[0].bits[0]"),
    (doc(bits=[[0, True]]), "episodes[0].bits[0]"),
    (doc(actions=[0, 0], controlled=[0, 1, 0], bits=["000000000", "0000"]),
     "episodes[0].bits[1]"),
    (doc(bits=[]), "episodes[0].bits"),
    (doc(bits="000000000"), "episodes[0].bits"),
    (doc(ended="no"), "episodes[0].ended"),
    (doc(ended=True), "episodes[0].bits"),
    (doc(actions=[], controlled=[0], ended=True, bits=[]), "episodes[0].ended"),
    ({"format": OBSERVED_EPISODES_FORMAT, "version": 1,
      "episodes": [{"actions": []}]}, "episodes[0].controlled"),
])
def test_bad_documents_name_the_file_and_the_key_path(data: object, field: str | None
                                                      ) -> None:
    from_file, given_data = _refusals(data)
    assert (from_file.path, from_file.line, from_file.field) == ("f.json", None, field)
    assert from_file.expected  # every refusal says what is allowed
    assert not isinstance(given_data, InputFileError)  # built in Python: no file to name
    assert str(given_data) == str(from_file) and "\n" not in str(from_file)


@pytest.mark.parametrize("bits", [[[2, 0]], [[-1, 0]], [[0.5, 1]]])
def test_episodes_from_python_refuse_bits_other_than_0_and_1(bits: list) -> None:
    with pytest.raises(EvidenceError, match="other than 0 and 1"):
        ObservedEpisode([0], [0, 1], bits)


def test_bits_of_two_widths_are_refused() -> None:
    data = doc()
    data["episodes"].append({"actions": [0], "controlled": [0, 1], "ended": False,
                             "bits": ["0000"]})
    from_file, _ = _refusals(data)
    assert from_file.field == "episodes[1].bits[0]"
    with pytest.raises(EvidenceError) as err:  # the same, built in Python
        ObservedEpisodes([ObservedEpisode([0], [0, 1], [[0] * 9]),
                          ObservedEpisode([0], [0, 1], [[0] * 4])], source="mine")
    assert not isinstance(err.value, InputFileError)
    assert str(err.value) == str(from_file).replace("f.json", "mine", 1)


def test_file_errors_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(FamsecError, match="does not exist"):
        read_observed_episodes(tmp_path / "none.json")
    with pytest.raises(FamsecError, match="is a folder"):
        read_observed_episodes(tmp_path)
    bad = tmp_path / "bad.json"
    for text, line, field in (("{\n not json", 2, None), ('{"a": 1, "a": 2}', None, "a"),
                              (json.dumps(doc(actions=[0, 0])), None,
                               "episodes[0].controlled")):
        bad.write_text(text)
        with pytest.raises(InputEvidenceError) as err:
            read_observed_episodes(bad)
        assert (err.value.path, err.value.line, err.value.field) == (str(bad), line, field)
    bad.write_bytes(b"\xff\xfe")
    with pytest.raises(InputEvidenceError) as err:
        read_observed_episodes(bad)
    assert (err.value.path, err.value.field) == (str(bad), None)
    with pytest.raises(FamsecError, match="folder .* does not exist"):
        write_observed_episodes(tmp_path / "no" / "e.json", observed_episodes_from_json(doc()))


def test_episodes_read_from_a_file_keep_its_path(tmp_path: Path) -> None:
    path = write_observed_episodes(tmp_path / "e.json", observed_episodes_from_json(doc()))
    assert read_observed_episodes(path).path == str(path)
    assert observed_episodes_from_json(doc()).path is None


# -- the model check ---------------------------------------------------------------------------

def test_walks_pass_the_model_check(mdp: fc.TabularMDP) -> None:
    episodes(mdp, 5).check_against(mdp.factored, sensors())


@pytest.mark.parametrize(("episode", "field"), [
    ({"controlled": [0, 20]}, "episodes[0].controlled[1]"),
    ({"actions": [9]}, "episodes[0].actions[0]"),
    ({"controlled": [0, 12]}, "episodes[0].controlled[1]"),  # a move K_0 cannot make
    ({"controlled": [12, 12]}, "episodes[0].controlled[0]"),  # starts at the exit
    ({"bits": ["0000"]}, "episodes[0].bits[0]"),
])
def test_observations_the_model_cannot_produce(mdp: fc.TabularMDP, episode: dict,
                                               field: str) -> None:
    """From a file: an InputEvidenceError naming it and the key path; the same episodes
    built in Python: an EvidenceError of the same line, the source in place of the file."""
    from_file = observed_episodes_from_json(doc(**episode), path="f.json")
    with pytest.raises(InputEvidenceError) as err:
        from_file.check_against(mdp.factored, sensors())
    assert (err.value.path, err.value.line, err.value.field) == ("f.json", None, field)
    built = ObservedEpisodes(from_file.episodes, source="f.json")
    with pytest.raises(EvidenceError) as plain:
        built.check_against(mdp.factored, sensors())
    assert not isinstance(plain.value, InputFileError)
    assert str(plain.value) == str(err.value)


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
    bad = observed_episodes_from_json(doc(controlled=[0, 12]), path="f.json")
    with pytest.raises(InputEvidenceError) as err:
        ObservationEvidence(bad, mdp.factored, sensors(), prior)
    assert (err.value.path, err.value.field) == ("f.json", "episodes[0].controlled[1]")
    at_start = np.zeros(13)
    at_start[0] = 1.0  # the pursuer on the UGV's start node: the episode is over
    with pytest.raises(EvidenceError) as plain:
        ObservationEvidence(eps, mdp.factored, sensors(), at_start)
    assert not isinstance(plain.value, InputFileError)
    with pytest.raises(InputEvidenceError) as err:
        ObservationEvidence(attrs.evolve(eps, path="w.json"), mdp.factored, sensors(),
                            at_start)
    assert (err.value.path, err.value.field) == ("w.json", "episodes[0].controlled[0]")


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
