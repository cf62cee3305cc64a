"""The columnar episode table: records on demand, JSON and store round trips, chunks,
workers, and the compatibility of record-returning batch solvers."""

from __future__ import annotations

import gzip
import itertools
import json
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core.engine import run_episode, simulate
from famsec_core.errors import EvidenceError, PluginError
from famsec_core.seeding import EpisodeSeeds
from famsec_core.store import ResultStore, StoreWarning
from famsec_core.testing.toy_solvers import EpsilonSolver
from famsec_core.testing.toy_tasks import ChainTask
from famsec_core.values import (
    EpisodeRecord,
    EpisodeTable,
    EpisodeTableBuilder,
    RewardDistribution,
)

OUTCOMES = ("exit", "caught", "timeout")
states = st.one_of(st.integers(-5, 5), st.tuples(st.integers(0, 9), st.integers(0, 9)),
                   st.text(max_size=3))


@st.composite
def records(draw: st.DrawFn, recorded: bool | None = None) -> list[EpisodeRecord]:
    """Episode records as the engine's producers make them: traces of every episode or of
    none, ``steps`` actions and rewards and ``steps + 1`` states per recorded episode."""
    n = draw(st.integers(0, 6))
    rec = draw(st.booleans()) if recorded is None else recorded
    decide = rec and draw(st.booleans())
    state_kind = draw(st.sampled_from(["int", "pair", "mixed"]))
    out = []
    for i in range(n):
        steps = draw(st.integers(1 if decide else 0, 4))
        reward = draw(st.floats(-1e6, 1e6))
        fields = {}
        if rec:
            if state_kind == "int":
                visited = draw(st.lists(st.integers(0, 9), min_size=steps + 1,
                                        max_size=steps + 1))
            elif state_kind == "pair":
                visited = draw(st.lists(st.tuples(st.integers(0, 9), st.integers(0, 9)),
                                        min_size=steps + 1, max_size=steps + 1))
            else:
                visited = draw(st.lists(states, min_size=steps + 1, max_size=steps + 1))
            fields = {"states": tuple(visited),
                      "actions": tuple(draw(st.lists(st.integers(0, 3), min_size=steps,
                                                     max_size=steps))),
                      "rewards": tuple(draw(st.lists(st.floats(-10, 10), min_size=steps,
                                                     max_size=steps)))}
            if decide:
                fields["decisions"] = tuple({"q": [float(t), 1.0], "action": t}
                                            for t in range(steps))
        out.append(EpisodeRecord(i, reward, reward * 0.5, steps,
                                 draw(st.sampled_from(OUTCOMES)), **fields))
    return out


@given(records())
def test_records_built_on_demand_equal_the_records_given(recs):
    table = EpisodeTable.from_records(recs)
    assert table.n == len(recs)
    assert table.records() == recs
    assert [table.record(i) for i in range(table.n)] == recs
    if recs:
        dist = RewardDistribution.from_samples([r.reward for r in recs], episodes=recs)
        assert list(dist.episodes) == recs and dist.episode(-1) == recs[-1]


@given(records())
def test_table_round_trips_through_json_and_pickle(recs):
    table = EpisodeTable.from_records(recs)
    back = EpisodeTable.from_json(json.loads(json.dumps(table.to_json(), allow_nan=False)))
    assert back == table
    assert back.records() == table.records()
    assert pickle.loads(pickle.dumps(table)) == table


@given(records(), st.data())
def test_concatenated_chunks_equal_one_table(recs, data):
    whole = EpisodeTable.from_records(recs)
    cuts = sorted(data.draw(st.lists(st.integers(0, len(recs)), max_size=4)))
    bounds = [0, *cuts, len(recs)]
    parts = [EpisodeTable.from_records(recs[a:b]) for a, b in itertools.pairwise(bounds)]
    assert EpisodeTable.concatenate(parts) == whole
    assert EpisodeTable.concatenate(parts).records() == recs


@given(records(recorded=True), st.data())
def test_take_reorders_episodes_with_their_traces(recs, data):
    table = EpisodeTable.from_records(recs)
    order = data.draw(st.permutations(range(len(recs))))
    assert table.take(order).records() == [recs[i] for i in order]


@settings(max_examples=20, deadline=None)
@given(records(recorded=False).filter(bool))
def test_distribution_round_trips_through_the_store(tmp_path_factory, recs):
    store = ResultStore(tmp_path_factory.mktemp("store"))
    d = RewardDistribution.from_samples([r.reward for r in recs], episodes=recs,
                                        provenance={"seed": 1})
    store.put_distribution("k", d)
    back = store.get_distribution("k")
    assert back == d and back.table == d.table
    assert list(back.episodes) == recs


def test_outcome_codes_are_canonical_and_counted():
    t = EpisodeTable([0, 1, 2, 3], [1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0, 4.0], [1, 1, 1, 1],
                     [2, 0, 2, 0], ["timeout", "unused", "exit"])
    assert t.outcome_names == ("exit", "timeout")
    assert t.outcomes() == ["exit", "timeout", "exit", "timeout"]
    assert t.outcome_counts() == {"exit": 2, "timeout": 2}


def test_a_table_refuses_columns_of_the_wrong_length():
    with pytest.raises(EvidenceError, match="per-step column 'actions' has"):
        EpisodeTable([0], [1.0], [1.0], [2], [0], ["exit"], per_step={"actions": [1]})
    with pytest.raises(EvidenceError, match="per-state column 'states' has"):
        EpisodeTable([0], [1.0], [1.0], [2], [0], ["exit"], per_state={"states": [1, 2]})
    with pytest.raises(EvidenceError, match="outcome codes"):
        EpisodeTable([0], [1.0], [1.0], [2], [1], ["exit"])
    with pytest.raises(EvidenceError, match="has 1 actions for 2 steps"):
        EpisodeTable.from_records([EpisodeRecord(0, 1.0, 1.0, 2, "exit", states=(0, 1, 2),
                                                 actions=(1,), rewards=(0.0, 1.0))])
    b = EpisodeTableBuilder()
    b.add(1.0, 1.0, 1, "exit", actions=(0,))
    with pytest.raises(EvidenceError, match="episode 1 has no actions"):
        b.add(1.0, 1.0, 1, "exit")


def test_new_trace_columns_need_no_change_of_consumers():
    """A producer may add a column (e.g. observations, beliefs); it is carried through
    concatenation, JSON and the records of the known fields unchanged."""
    def part(lo):
        return EpisodeTable([lo], [1.0], [1.0], [2], [0], ["exit"],
                            per_step={"actions": [0, 1], "observations": [3, 4]},
                            per_state={"states": [0, 1, 2],
                                       "beliefs": np.full((3, 2), 0.5)})
    both = EpisodeTable.concatenate([part(0), part(1)])
    assert both.trace(1)["beliefs"].shape == (3, 2)
    assert both.values("observations", 1) == (3, 4)
    assert EpisodeTable.from_json(json.loads(json.dumps(both.to_json()))) == both
    assert both.record(1).actions == (0, 1) and both.record(1).states == (0, 1, 2)


# -- the engine's producers ------------------------------------------------------------------

def _task():
    return fc.create("task", "vip-escort", network="original", p_trans=0.8, discount=0.95,
                     rwd_exit=2000, rwd_caught=-2000, rwd_sense=-100, max_steps=100)


@pytest.mark.parametrize("record", [False, True])
def test_records_on_demand_equal_the_old_python_path(record):
    """What ``dist.episode(i)`` builds equals what the engine built per episode before
    tables: ``run_episode`` stepped from the same seed, on both paths."""
    task, vi = _task(), fc.create("solver", "value-iteration")
    policy = vi.solve(task, 3)
    seeds = EpisodeSeeds(3, 0, 30)
    old = [run_episode(task, policy, seeds[i], i, 100, record) for i in range(30)]
    batch = simulate(task, vi, episodes=30, seed=3, workers=1, record=record, progress=False)

    class PythonPath(type(vi)):
        def run_episodes(self, *args):
            return None

    py = simulate(task, PythonPath(), episodes=30, seed=3, workers=1, record=record,
                  progress=False)
    assert [py.episode(i) for i in range(30)] == old
    assert [e.to_json() for e in batch.episodes] == [e.to_json() for e in old]
    assert batch.table == py.table


class _PythonPathVI:
    """Value iteration stepped by the engine's Python path (no run_episodes)."""

    @staticmethod
    def make():
        base = type(fc.create("solver", "value-iteration"))

        class PythonPathVI(base):
            def run_episodes(self, *args):
                return None

        return PythonPathVI()


@pytest.mark.parametrize("path", ["batch", "python"])
@pytest.mark.parametrize("record", [False, True])
def test_any_number_of_workers_gives_the_same_table(record, path):
    task = _task()
    vi = fc.create("solver", "value-iteration") if path == "batch" else _PythonPathVI.make()
    episodes = 400 if path == "batch" else 60
    one = simulate(task, vi, episodes=episodes, seed=8, workers=1, record=record,
                   progress=False)
    assert one.provenance["path"] == path
    for w in (2, 3):
        other = simulate(task, vi, episodes=episodes, seed=8, workers=w, record=record,
                         progress=False)
        assert other.provenance["workers"] == w
        assert other.table == one.table
        assert other.outcome_counts() == one.outcome_counts()


def test_record_returning_batch_solvers_still_work():
    """A third party's ``run_episodes`` that returns EpisodeRecords (the form before
    tables) gives the same table as the Python path."""
    task = ChainTask(slip=0.3)
    batch = EpsilonSolver(action=1, epsilon=0.2, batch=True)
    python = EpsilonSolver(action=1, epsilon=0.2, batch=False)
    for record in (False, True):
        a = simulate(task, batch, episodes=40, seed=2, workers=1, record=record,
                     progress=False)
        b = simulate(task, python, episodes=40, seed=2, workers=1, record=record,
                     progress=False)
        assert a.provenance["path"] == "batch" and b.provenance["path"] == "python"
        assert a.table.outcome_counts() == b.table.outcome_counts()
        assert a.samples.tolist() == b.samples.tolist()


def test_inconsistent_records_from_run_episodes_are_the_plugins_bug():
    class Broken(EpsilonSolver):
        def run_episodes(self, task, seeds, max_steps, record):
            return [EpisodeRecord(0, 1.0, 1.0, 2, "goal", actions=(1,), rewards=(1.0,),
                                  states=(0, 1))] * len(seeds)

    with pytest.raises(PluginError,
                       match="inconsistent records: episode 0 has 2 states for 2 steps"):
        simulate(ChainTask(), Broken(action=1, batch=True), episodes=3, seed=0, workers=1,
                 record=True, progress=False)


# -- the store reads entries written before tables ---------------------------------------

def _old_entry(store: ResultStore, key: str, episodes: list[dict]) -> None:
    """An entry exactly as famsec wrote distributions before episode tables."""
    payload = {"n": len(episodes), "mean": 0.0, "std": 0.0,
               "samples": [e["reward"] for e in episodes], "provenance": {"seed": 1},
               "outcomes": {}, "episodes": episodes}
    path = store.path_for("distributions", key)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {"format": "famsec-store", "format_version": 1, "namespace": "distributions",
           "key": key, "written": "2026-12-01T00:00:00Z", "payload": payload}
    path.write_bytes(gzip.compress(json.dumps(doc).encode()))


_OLD_RECORDS = [
    {"index": 0, "reward": 2.0, "discounted_return": 1.5, "steps": 2, "outcome": "exit",
     "states": [[1, 2], [2, 2], [3, 2]], "actions": [0, 1], "rewards": [1.0, 1.0],
     "decisions": [{"q": [1.0]}, {"q": [2.0]}]},
    {"index": 1, "reward": -1.0, "discounted_return": -1.0, "steps": 1, "outcome": "caught",
     "states": [[1, 2], [2, 3]], "actions": [1], "rewards": [-1.0],
     "decisions": [{"q": [0.0]}]}]


def test_store_recomputes_an_entry_in_the_format_before_tables(tmp_path):
    # Entries before store format 2 carry no checksum (and records, not a table): each is
    # one warning line and a miss, so the engine recomputes it once.
    store = ResultStore(tmp_path)
    _old_entry(store, "old", _OLD_RECORDS)
    with pytest.warns(StoreWarning) as caught:
        assert store.get_distribution("old") is None
    (w,) = caught
    message = str(w.message)
    assert "\n" not in message and "old.json.gz" in message
    assert "it will be recomputed" in message


def test_a_distribution_in_json_before_tables_is_read_into_a_table():
    # e.g. a file that an earlier `famsec simulate --out` wrote: an `episodes` list
    payload = {"samples": [e["reward"] for e in _OLD_RECORDS], "provenance": {"seed": 1},
               "episodes": _OLD_RECORDS}
    back = RewardDistribution.from_json(payload)
    assert back.samples.tolist() == [2.0, -1.0]
    assert [e.to_json() for e in back.episodes] == _OLD_RECORDS
    assert back.episode(0).states == ((1, 2), (2, 2), (3, 2))
    assert back.outcome_counts() == {"caught": 1, "exit": 1}


def test_old_records_that_do_not_fit_a_table_are_refused_in_one_line():
    bad = [{"index": 0, "reward": 2.0, "discounted_return": 1.5, "steps": 3,
            "outcome": "exit", "states": [[1, 2]], "actions": [0], "rewards": [2.0],
            "decisions": None}]
    with pytest.raises(EvidenceError) as caught:
        RewardDistribution.from_json({"samples": [2.0], "episodes": bad})
    message = str(caught.value)
    assert "\n" not in message and "1 states for 3 steps" in message


def test_mcts_keeps_its_decision_statistics_as_flat_arrays():
    task = _task()
    mcts = fc.create("solver", "mcts", depth=3, iterations=20)
    dist = simulate(task, mcts, episodes=4, seed=1, workers=1, record=True, progress=False)
    table = dist.table
    q = table.per_step["decision.q"]
    assert q.dtype == np.float64 and q.shape == (int(table.steps.sum()), task.n_actions)
    assert table.per_step["decision.visits"].dtype == np.int64
    first = dist.episode(0)
    assert first.decisions[0]["q"] == tuple(q[0].tolist())
    assert first.decisions[0]["action"] == first.actions[0]
    back = RewardDistribution.from_json(json.loads(json.dumps(dist.to_json(episodes=True))))
    assert back.table == table and list(back.episodes) == list(dist.episodes)
