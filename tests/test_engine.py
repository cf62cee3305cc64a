"""The simulation engine: seeding, paths, workers, executors, provenance, progress, sink.

The testing kit's toy components (a chain, random tabular MDPs, an epsilon solver with a
batch path; a compiled fixed-policy solver is defined here) keep these tests independent
of the plugins; tests with the VIP escort and
value iteration run when those plugins are installed.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
import threading
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import chunk_runner, engine
from famsec_core.components import Policy, Solver, Task
from famsec_core.engine import episode_seeds, outcome_counts, run_episode, simulate
from famsec_core.errors import FamsecError, ParameterError
from famsec_core.params import Param, ParamSpec
from famsec_core.seeding import (
    STREAMS,
    EpisodeSeeds,
    episode_streams,
    pcg64_states,
    stream_seeds,
    stream_states,
)
from famsec_core.store import ResultStore
from famsec_core.testing import ChainTask, EpsilonPolicy, EpsilonSolver, RandomMDPTask
from famsec_core.values import EpisodeRecord

try:  # numba comes with the compiled plugins; famsec_core itself does not need it
    import numba

    from famsec_core.pcg64_numba import next_double_in_place
    from famsec_core.tabular_numba import cumulative_rows, sample_transition
except ImportError:  # pragma: no cover
    numba = None
needs_numba = pytest.mark.skipif(numba is None, reason="numba is not installed")

# -- small tasks and solvers ---------------------------------------------------------------


def RandomSolver(**values: Any) -> EpsilonSolver:
    """The kit's epsilon solver, always exploring: uniformly random actions."""
    return EpsilonSolver(epsilon=1.0, **values)


class FixedPolicy(Policy):
    def __init__(self, actions: np.ndarray) -> None:
        self.actions = actions

    def act(self, state: int, rng: np.random.Generator) -> int:
        return int(self.actions[state])


def _compiled_episodes(states, row_ptr, next_state, cdf, reward, terminal, actions,
                       n_actions, start, max_steps, gamma):
    n = states.shape[0]
    totals = np.zeros(n)
    discs = np.zeros(n)
    steps_out = np.zeros(n, dtype=np.int64)
    finals = np.zeros(n, dtype=np.int64)
    for i in range(n):
        s, total, disc, w, steps = start, 0.0, 0.0, 1.0, 0
        while not terminal[s] and steps < max_steps:
            u = next_double_in_place(states[i])
            j = sample_transition(row_ptr, cdf, s * n_actions + actions[s], u)
            s = next_state[j]
            total += reward[j]
            disc += w * reward[j]
            w *= gamma
            steps += 1
        totals[i], discs[i], steps_out[i], finals[i] = total, disc, steps, s
    return totals, discs, steps_out, finals


if numba is not None:
    _compiled_episodes = numba.njit(cache=True)(_compiled_episodes)


class FixedSolver(Solver):
    """A deterministic policy (action = state mod n_actions); compiled batch path."""

    name = "test-fixed"
    params = ParamSpec((Param("compiled", bool, True, "use the compiled batch path"),))

    def _actions(self, task: Task) -> np.ndarray:
        n = task.tabular().n_states
        return np.arange(n) % task.n_actions

    def solve(self, task: Task, seed: int) -> Policy:
        return FixedPolicy(self._actions(task))

    def run_episodes(self, task: Task, seeds: Any, max_steps: int, record: bool
                     ) -> list[EpisodeRecord] | None:
        if not self.options["compiled"] or record:
            return None
        m = task.tabular()
        # The environment stream of each episode (the start is fixed; the policy draws
        # nothing).
        env = np.ascontiguousarray(stream_states(seeds)[:, 0])
        tot, disc, steps, final = _compiled_episodes(
            env, m.row_ptr, m.next_state, cumulative_rows(m.row_ptr, m.prob),
            m.reward, m.terminal,
            self._actions(task), m.n_actions, m.initial_state, max_steps, m.discount)
        return [EpisodeRecord(i, float(tot[i]), float(disc[i]), int(steps[i]),
                              task.outcome(int(final[i]), int(steps[i])))
                for i in range(len(seeds))]


def _samples(dist: Any) -> list[float]:
    return dist.samples.tolist()


# -- seeding -------------------------------------------------------------------------------


def test_episode_seeds_are_spawn_children():
    seeds = episode_seeds(7, 5)
    ref = np.random.SeedSequence(7).spawn(5)
    assert [s.generate_state(2).tolist() for s in seeds] == \
        [s.generate_state(2).tolist() for s in ref]
    chunk = EpisodeSeeds(7, 2, 5)
    assert [s.spawn_key for s in chunk] == [(2,), (3,), (4,)]
    assert chunk[1].generate_state(4).tolist() == ref[3].generate_state(4).tolist()
    assert chunk[1:] == EpisodeSeeds(7, 3, 5)


@needs_numba
@given(seed=st.integers(0, 2**160), start=st.integers(0, 2**32 - 50), n=st.integers(1, 40))
def test_bulk_pcg64_states_match_numpy(seed, start, n):
    # n <= 16 takes the Python-int path, larger n the array path.
    seeds = EpisodeSeeds(seed, start, start + n)
    bulk = seeds.pcg64_states()
    one_by_one = pcg64_states(list(seeds))
    assert np.array_equal(bulk, one_by_one)
    for i in {0, n // 2, n - 1}:
        ref = np.random.default_rng(seeds[i]).random(3)
        got = [next_double_in_place(bulk[i]) for _ in range(3)]
        assert ref.tolist() == got


@needs_numba
@given(seed=st.integers(0, 2**160), start=st.integers(0, 2**32 - 50), n=st.integers(1, 40))
def test_bulk_stream_states_match_numpy(seed, start, n):
    # Each episode's three streams are the children of its seed sequence, in the order
    # environment, world, policy; bulk (Python-int path below 17, array path above) and
    # one at a time agree with numpy's spawn.
    seeds = EpisodeSeeds(seed, start, start + n)
    bulk = seeds.stream_states()
    assert bulk.shape == (n, len(STREAMS), 4)
    assert np.array_equal(bulk, stream_states(list(seeds)))
    for i in {0, n // 2, n - 1}:
        # SeedSequence(seed).spawn(n)[j] is SeedSequence(seed, spawn_key=(j,)) (tested
        # above); its first spawn(3) are the streams.
        children = np.random.SeedSequence(seed, spawn_key=(start + i,)).spawn(3)
        streams = episode_streams(seeds[i])
        for k, name in enumerate(STREAMS):
            ref = np.random.default_rng(children[k]).random(3).tolist()
            assert [next_double_in_place(bulk[i, k]) for _ in range(3)] == ref
            assert getattr(streams, name).random(3).tolist() == ref


def test_stream_states_of_some_streams_in_the_order_asked():
    seeds = EpisodeSeeds(4, 0, 40)
    full = seeds.stream_states()
    assert np.array_equal(seeds.stream_states(("environment", "world")), full[:, :2])
    assert np.array_equal(stream_states(list(seeds), ("policy", "environment")),
                          full[:, [2, 0]])
    with pytest.raises(ParameterError, match="stream 'env' is not one of environment, "
                                             "world, policy"):
        seeds.stream_states(("env",))


def test_stream_seeds_do_not_depend_on_earlier_spawns():
    seq = episode_seeds(4, 3)[1]
    first = [s.spawn_key for s in stream_seeds(seq)]
    seq.spawn(5)
    assert [s.spawn_key for s in stream_seeds(seq)] == first == [(1, 0), (1, 1), (1, 2)]


def test_stream_states_beyond_32_bit_indices():
    seeds = EpisodeSeeds(3, 2**32 - 2, 2**32 + 2)
    assert np.array_equal(seeds.stream_states(), stream_states(list(seeds)))


def test_pcg64_states_beyond_32_bit_indices():
    seeds = EpisodeSeeds(3, 2**32 - 2, 2**32 + 2)
    assert np.array_equal(seeds.pcg64_states(), pcg64_states(list(seeds)))


def test_episode_seeds_refuses_counts_beyond_the_bound():
    assert episode_seeds(0, 0) == []
    with pytest.raises(ParameterError, match="number of episodes 1000000001 must be an "
                       "integer from 0 to 1000000000"):
        episode_seeds(0, 10**9 + 1)


@pytest.mark.parametrize("bad", [-1, 1.5, "3", None, True])
def test_bad_seed(bad):
    with pytest.raises(ParameterError, match="seed"):
        episode_seeds(bad, 3)


# -- the Python path -----------------------------------------------------------------------


def test_run_episode_records_trajectory():
    task = ChainTask(length=3, slip=0.0)
    rec = run_episode(task, FixedPolicy(np.ones(4, dtype=int)), episode_seeds(0, 1)[0], 3,
                      task.max_steps, True)
    assert rec.index == 3 and rec.steps == 3 and rec.outcome == "goal"
    assert rec.states == (0, 1, 2, 3) and rec.actions == (1, 1, 1)
    assert rec.rewards == (-1.0, -1.0, 10.0) and rec.reward == 8.0
    assert rec.discounted_return == pytest.approx(-1 - 0.9 + 10 * 0.81)
    assert rec.decisions is None  # FixedPolicy reports no per-decision statistics


def test_run_episode_timeout_and_decisions():
    task = ChainTask(length=5, slip=1.0, horizon=5)
    policy = EpsilonPolicy(2, 0, 1.0)
    rec = run_episode(task, policy, episode_seeds(1, 1)[0], 0, 5, True)
    assert rec.steps == 5 and rec.outcome == "timeout" and rec.reward == -5.0
    assert len(rec.decisions) == 5 and rec.decisions[-1] == policy.last_decision()
    assert [d["action"] for d in rec.decisions] == list(rec.actions)


def test_bad_action_is_reported():
    class Bad(Policy):
        def act(self, state, rng):
            return 7

    with pytest.raises(FamsecError, match="action 7"):
        run_episode(ChainTask(), Bad(), episode_seeds(0, 1)[0], 0, 10, False)


# -- determinism across workers, chunks, executors and paths -------------------------------


def test_samples_do_not_depend_on_workers_or_executor(monkeypatch):
    task, solver = RandomMDPTask(n_states=10, mdp_seed=3), RandomSolver()
    base = simulate(task, solver, episodes=41, seed=11, workers=1)
    assert base.n == 41 and [e.index for e in base.episodes] == list(range(41))
    for workers in (2, 3):
        other = simulate(task, solver, episodes=41, seed=11, workers=workers)
        assert _samples(other) == _samples(base)
        assert other.provenance["workers"] == workers
        assert other.provenance["start_method"] == "fork"
        # The parent may steal any chunk no child has taken yet (on a loaded machine all
        # of them), so only the total is fixed: the pilot episode plus the pool's chunks.
        chunks = other.provenance["chunks"]
        pool_chunks = len(chunk_runner._split(1, 41, workers * chunk_runner.CHUNKS_PER_WORKER))
        assert chunks["local"] + chunks["worker"] == 1 + pool_chunks
        assert [e.to_json() for e in other.episodes] == [e.to_json() for e in base.episodes]
    # Without stealing every pool chunk runs in a child: children's records are the same.
    submit_all = chunk_runner._Runner.submit_all
    monkeypatch.setattr(chunk_runner._Runner, "submit_all",
                        lambda self, ex, job, ranges, steal=False: submit_all(self, ex, job,
                                                                               ranges))
    children = simulate(task, solver, episodes=41, seed=11, workers=2)
    assert children.provenance["chunks"] == {"local": 1,
                                             "worker": 2 * chunk_runner.CHUNKS_PER_WORKER}
    assert [e.to_json() for e in children.episodes] == [e.to_json() for e in base.episodes]
    monkeypatch.undo()
    with cf.ThreadPoolExecutor(3) as ex:
        threaded = simulate(task, solver, episodes=41, seed=11, executor=ex)
    assert _samples(threaded) == _samples(base)
    assert threaded.provenance["start_method"] == "executor"
    # a different seed gives different samples
    assert _samples(simulate(task, solver, episodes=41, seed=12, workers=1)) != _samples(base)


@given(first=st.integers(0, 30), size=st.integers(1, 20), seed=st.integers(0, 2**40),
       batch=st.booleans())
def test_a_batch_holds_the_episodes_of_a_longer_run(first, size, seed, batch):
    """Episodes ``first ..`` of a run are those of a run from 0, on either path."""
    task, solver = RandomMDPTask(mdp_seed=2), RandomSolver(batch=batch)
    whole = simulate(task, solver, episodes=first + size, seed=seed, workers=1)
    part = simulate(task, solver, episodes=size, seed=seed, workers=1, first_episode=first)
    assert _samples(part) == _samples(whole)[first:]
    assert [e.to_json() for e in part.episodes] == [e.to_json() for e in whole.episodes[first:]]
    assert part.provenance.get("first_episode", 0) == first


def test_a_batch_on_workers_and_executors_and_in_the_store(tmp_path):
    task, solver = RandomMDPTask(n_states=10, mdp_seed=3), RandomSolver()
    whole = simulate(task, solver, episodes=60, seed=11, workers=1)
    for kwargs in ({"workers": 2}, {"workers": 3}):
        part = simulate(task, solver, episodes=35, seed=11, first_episode=25, **kwargs)
        assert [e.to_json() for e in part.episodes] == \
            [e.to_json() for e in whole.episodes[25:]]
    with cf.ThreadPoolExecutor(2) as ex:
        part = simulate(task, solver, episodes=35, seed=11, first_episode=25, executor=ex)
    assert _samples(part) == _samples(whole)[25:]
    store = ResultStore(tmp_path)
    first = simulate(task, solver, episodes=10, seed=11, first_episode=10, store=store)
    again = simulate(task, solver, episodes=10, seed=11, first_episode=10, store=store)
    assert again.provenance["store"]["hit"] and _samples(again) == _samples(first)
    # A batch has a key of its own; a run from episode 0 keeps the key it always had.
    assert not simulate(task, solver, episodes=10, seed=11, store=store).provenance["store"][
        "hit"]
    assert engine.simulation_key(task, solver, seed=11, episodes=10, first_episode=0) == \
        engine.simulation_key(task, solver, seed=11, episodes=10)
    assert "first_episode" not in engine.simulation_spec(task, solver, seed=1, episodes=2)


def test_process_pool_executor_gets_components_by_options():
    # A user's process pool receives (task, solver) pickled: rebuilt from their options.
    import multiprocessing as mp

    task, solver = ChainTask(slip=0.45), RandomSolver()
    base = simulate(task, solver, episodes=12, seed=5, workers=1)
    with cf.ProcessPoolExecutor(2, mp_context=mp.get_context("fork")) as ex:
        other = simulate(task, solver, episodes=12, seed=5, executor=ex, workers=2)
    assert _samples(other) == _samples(base)
    assert other.provenance["workers"] == 2


@given(episodes=st.integers(1, 30), seed=st.integers(0, 2**40), mdp_seed=st.integers(0, 50))
def test_batch_path_equals_python_path(episodes, seed, mdp_seed):
    task = RandomMDPTask(mdp_seed=mdp_seed)
    py = simulate(task, RandomSolver(batch=False), episodes=episodes, seed=seed, workers=1)
    batch = simulate(task, RandomSolver(batch=True), episodes=episodes, seed=seed, workers=1)
    assert py.provenance["path"] == "python" and batch.provenance["path"] == "batch"
    assert _samples(py) == _samples(batch)
    assert [e.to_json() for e in py.episodes] == [e.to_json() for e in batch.episodes]


@needs_numba
@given(episodes=st.integers(1, 40), seed=st.integers(0, 2**32), mdp_seed=st.integers(0, 50))
def test_compiled_path_equals_python_path(episodes, seed, mdp_seed):
    task = RandomMDPTask(n_states=12, mdp_seed=mdp_seed)
    py = simulate(task, FixedSolver(compiled=False), episodes=episodes, seed=seed, workers=1)
    comp = simulate(task, FixedSolver(compiled=True), episodes=episodes, seed=seed, workers=1)
    assert comp.provenance["path"] == "batch"
    assert [e.to_json() for e in py.episodes] == [e.to_json() for e in comp.episodes]


@needs_numba
def test_compiled_path_on_two_workers(monkeypatch):
    task, solver = RandomMDPTask(n_states=12, mdp_seed=9), FixedSolver()
    one = simulate(task, solver, episodes=300, seed=2, workers=1)
    two = simulate(task, solver, episodes=300, seed=2, workers=2)
    assert two.provenance["workers"] == 2 and two.provenance["path"] == "batch"
    # workers=None: in-process or a pool by the pilot's projected time; pin the rule's
    # threshold both ways (the pilot's timing depends on the machine's load).
    monkeypatch.setattr(chunk_runner, "default_workers", lambda: 2)
    monkeypatch.setattr(chunk_runner, "IN_PROCESS_BELOW_S", math.inf)
    stay = simulate(task, solver, episodes=300, seed=2)
    monkeypatch.setattr(chunk_runner, "IN_PROCESS_BELOW_S", 0.0)
    pooled = simulate(task, solver, episodes=300, seed=2)
    assert stay.provenance["workers"] == 1 and pooled.provenance["workers"] == 2
    assert _samples(one) == _samples(two) == _samples(stay) == _samples(pooled)


def test_auto_workers_uses_a_pool_for_slow_runs(monkeypatch):
    monkeypatch.setattr(chunk_runner, "IN_PROCESS_BELOW_S", 0.0)
    monkeypatch.setattr(chunk_runner, "default_workers", lambda: 2)
    task, solver = ChainTask(), RandomSolver()
    auto = simulate(task, solver, episodes=80, seed=4)
    assert auto.provenance["workers"] == 2
    assert _samples(auto) == _samples(simulate(task, solver, episodes=80, seed=4, workers=1))


def test_record_keeps_trajectories_on_all_paths():
    task, solver = ChainTask(), RandomSolver()
    one = simulate(task, solver, episodes=9, seed=3, workers=1, record=True)
    two = simulate(task, solver, episodes=9, seed=3, workers=2, record=True)
    for a, b in zip(one.episodes, two.episodes, strict=True):
        assert a.to_json() == b.to_json()
        assert len(a.states) == a.steps + 1 and len(a.actions) == a.steps
        assert sum(a.rewards) == pytest.approx(a.reward)


def test_provenance():
    task, solver = ChainTask(slip=0.4), RandomSolver()
    dist = simulate(task, solver, episodes=5, seed=9, workers=1)
    prov = dist.provenance
    assert prov["task"] == task.config() and prov["solver"] == solver.config()
    assert (prov["seed"], prov["episodes"], prov["max_steps"], prov["record"]) == (9, 5, 30,
                                                                                    False)
    versions = prov["versions"]
    assert versions["famsec"]["distribution"] == "famsec"
    assert versions["task"]["class"].endswith("ChainTask")
    assert versions["solver"]["source"] and versions["runtime"]["numpy"] == np.__version__
    assert prov["wall_time_s"] >= 0 and prov["path"] == "python"


def test_outcome_counts_include_declared_outcomes():
    task = ChainTask(slip=0.0, length=2)
    dist = simulate(task, RandomSolver(), episodes=20, seed=0, workers=1)
    counts = outcome_counts(dist, task)
    assert set(counts) == {"goal", "timeout"} and sum(counts.values()) == 20


# -- bad input -----------------------------------------------------------------------------


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"episodes": 0}, "episodes 0"),
    ({"episodes": 2.5}, "episodes"),
    ({"episodes": 10**9 + 1}, "episodes 1000000001 must be an integer from 1 to 1000000000"),
    ({"workers": 0}, "workers 0"),
    ({"seed": -3}, "seed -3"),
    ({"record": "yes"}, "record"),
    ({"executor": object()}, "executor"),
    ({"sink": object()}, "sink"),
    ({"store": 42}, "store"),
    ({"progress": 3}, "progress"),
    ({"first_episode": -1}, "first_episode -1 must be an integer from 0 to 999999997"),
    ({"first_episode": 1.0}, "first_episode 1.0"),
])
def test_bad_arguments_fail_before_work(kwargs, match):
    calls = []

    class Spy(EpsilonSolver):
        name = "spy"

        def solve(self, task, seed):
            calls.append(seed)
            return super().solve(task, seed)

    args = {"episodes": 3, "seed": 0, **kwargs}
    with pytest.raises(ParameterError, match=match):
        simulate(ChainTask(), Spy(), **args)
    assert calls == []


def test_unsupported_task_is_refused():
    class Picky(EpsilonSolver):
        name = "picky"

        def supports(self, task):
            return False

    with pytest.raises(ParameterError, match="cannot solve"):
        simulate(ChainTask(), Picky(), episodes=3, seed=0)


def test_batch_path_with_wrong_record_count():
    class Short(EpsilonSolver):
        name = "short"

        def run_episodes(self, task, seeds, max_steps, record):
            return []

    with pytest.raises(FamsecError, match="0 records for 4 seeds"):
        simulate(ChainTask(), Short(), episodes=4, seed=0, workers=1)


def test_worker_errors_propagate():
    class Boom(EpsilonSolver):
        name = "boom"

        def run_episodes(self, task, seeds, max_steps, record):
            if seeds.start > 0:
                raise FamsecError("boom in a worker")
            return None

    with pytest.raises(FamsecError, match="boom in a worker"):
        simulate(ChainTask(), Boom(), episodes=10, seed=0, workers=2)
    assert threading.active_count() == 1


# -- progress, sink, store -----------------------------------------------------------------


def test_progress_callback_and_silence(capsys):
    seen = []
    simulate(ChainTask(), RandomSolver(), episodes=50, seed=0, workers=1,
             progress=lambda done, total: seen.append((done, total)))
    assert seen[-1] == (50, 50) and len(seen) > 1
    simulate(ChainTask(), RandomSolver(), episodes=50, seed=0, workers=2)
    assert capsys.readouterr().err == ""  # not a terminal: no bar


def test_sink_receives_computed_runs_only(tmp_path):
    class Sink:
        def __init__(self):
            self.runs = []

        def record_run(self, task, solver, distribution):
            self.runs.append((task.name, solver.name, distribution.n))

    sink = Sink()
    assert isinstance(sink, engine.RunSink)
    store = ResultStore(tmp_path)
    first = simulate(ChainTask(), RandomSolver(), episodes=6, seed=1, store=store, sink=sink)
    again = simulate(ChainTask(), RandomSolver(), episodes=6, seed=1, store=store, sink=sink)
    assert sink.runs == [("toy-chain", "toy-epsilon", 6)]
    assert first.provenance["store"]["hit"] is False and again.provenance["store"]["hit"]
    assert _samples(first) == _samples(again)
    assert [e.to_json() for e in again.episodes] == [e.to_json() for e in first.episodes]


def test_store_accepts_a_folder_path(tmp_path):
    dist = simulate(ChainTask(), RandomSolver(), episodes=4, seed=2, store=str(tmp_path))
    assert dist.provenance["store"]["root"] == str(tmp_path)
    assert ResultStore(tmp_path).info().namespaces == {"distributions": 1}


def test_start_method_rule(monkeypatch):
    assert chunk_runner.start_method() == "fork"
    monkeypatch.setenv(chunk_runner.START_METHOD_ENV, "nonsense")
    with pytest.raises(ParameterError, match="nonsense"):
        chunk_runner.start_method()
    monkeypatch.delenv(chunk_runner.START_METHOD_ENV)
    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        assert chunk_runner.start_method() in {"forkserver", "spawn"}
    finally:
        stop.set()
        t.join()


def test_default_workers_bounds():
    assert 1 <= chunk_runner.default_workers() <= min(os.cpu_count() or 1,
                                                      chunk_runner.MAX_AUTO_WORKERS)


# -- store keys ----------------------------------------------------------------------------


def test_simulation_key_changes_with_everything_that_matters():
    base = dict(seed=1, episodes=10, record=False)
    key = engine.simulation_key(ChainTask(), RandomSolver(), **base)
    assert key == engine.simulation_key(ChainTask(), RandomSolver(), **base)
    assert len({
        key,
        engine.simulation_key(ChainTask(slip=0.29), RandomSolver(), **base),
        engine.simulation_key(ChainTask(horizon=31), RandomSolver(), **base),
        engine.simulation_key(ChainTask(), RandomSolver(batch=True), **base),
        engine.simulation_key(ChainTask(), RandomSolver(), **{**base, "seed": 2}),
        engine.simulation_key(ChainTask(), RandomSolver(), **{**base, "episodes": 11}),
        engine.simulation_key(ChainTask(), RandomSolver(), **{**base, "record": True}),
    }) == 7


def test_key_changes_with_code_version(monkeypatch):
    key = engine.simulation_key(ChainTask(), RandomSolver(), seed=1, episodes=3)
    monkeypatch.setattr(ChainTask, "version", "2")
    assert engine.simulation_key(ChainTask(), RandomSolver(), seed=1, episodes=3) != key


def test_unencodable_parameter_is_not_stored(tmp_path):
    class Holder(ChainTask):
        name = "holder"
        params = ChainTask.params.extend(Param("thing", object, None, "anything",
                                               nullable=True))

    dist = simulate(Holder(thing=object()), RandomSolver(), episodes=3, seed=0,
                    store=ResultStore(tmp_path))
    assert "store" not in dist.provenance and ResultStore(tmp_path).info().entries == 0


def test_corrupt_store_entry_is_recomputed(tmp_path):
    store = ResultStore(tmp_path)
    first = simulate(ChainTask(), RandomSolver(), episodes=5, seed=3, store=store)
    path = store.path_for("distributions", first.provenance["store"]["key"])
    path.write_bytes(b"\x1f\x8b garbage")
    with pytest.warns(UserWarning, match="treating it as a miss"):
        again = simulate(ChainTask(), RandomSolver(), episodes=5, seed=3, store=store)
    assert again.provenance["store"]["hit"] is False and _samples(again) == _samples(first)
    assert simulate(ChainTask(), RandomSolver(), episodes=5, seed=3,
                    store=store).provenance["store"]["hit"]



@pytest.mark.parametrize("other", [dict(episodes=3, seed=1), dict(episodes=20, seed=6),
                                   dict(episodes=10, seed=5)])
def test_another_runs_entry_under_a_key_is_recomputed(tmp_path, other):
    """An entry that agrees with itself but holds another run (re-sealed under this key:
    another seed, or samples and provenance cut alike) is a miss, reported once."""
    store = ResultStore(tmp_path)
    wanted = dict(episodes=20, seed=5)
    first = simulate(ChainTask(), RandomSolver(), **wanted, store=store)
    key = first.provenance["store"]["key"]
    foreign = simulate(ChainTask(), RandomSolver(), **other)
    store.put_distribution(key, foreign)
    with pytest.warns(UserWarning, match="another run than its key") as caught:
        again = simulate(ChainTask(), RandomSolver(), **wanted, store=store)
    assert len(caught) == 1 and again.provenance["store"]["hit"] is False
    assert _samples(again) == _samples(first)
    assert simulate(ChainTask(), RandomSolver(), **wanted, store=store).provenance[
        "store"]["hit"]


def test_an_entry_of_a_batch_under_a_whole_runs_key_is_recomputed(tmp_path):
    """A run from episode 0 keys no first_episode; an entry recording one is another run."""
    store = ResultStore(tmp_path)
    first = simulate(ChainTask(), RandomSolver(), episodes=4, seed=2, store=store)
    batch = simulate(ChainTask(), RandomSolver(), episodes=4, seed=2, first_episode=4)
    store.put_distribution(first.provenance["store"]["key"], batch)
    with pytest.warns(UserWarning, match=r"another run than its key \(first_episode"):
        again = simulate(ChainTask(), RandomSolver(), episodes=4, seed=2, store=store)
    assert _samples(again) == _samples(first)

# -- the VIP escort with value iteration ---------------------------------------------------

VIP = {"network": "original", "p_trans": 0.8, "discount": 0.95, "rwd_exit": 2000,
       "rwd_caught": -2000, "rwd_sense": -100, "max_steps": 100}


@pytest.fixture(scope="module")
def vip():
    pytest.importorskip("famsec_vip_escort")
    vi = pytest.importorskip("famsec_value_iteration.solver")
    from famsec_core import create

    class PythonPathVI(vi.ValueIterationSolver):
        """Value iteration without its compiled episodes: the engine steps it in Python."""

        name = "value-iteration-python-path"

        def run_episodes(self, task, seeds, max_steps, record):
            return None

    return create("task", "vip-escort", **VIP), create("solver", "value-iteration"), \
        PythonPathVI()


def test_vip_same_seed_same_samples_for_one_and_two_workers(vip):
    task, solver, python_vi = vip
    one = simulate(task, solver, episodes=400, seed=0, workers=1)
    two = simulate(task, solver, episodes=400, seed=0, workers=2)
    assert one.provenance["path"] == two.provenance["path"] == "batch"
    assert two.provenance["workers"] == 2
    assert _samples(one) == _samples(two)
    py1 = simulate(task, python_vi, episodes=400, seed=0, workers=1)
    py2 = simulate(task, python_vi, episodes=400, seed=0, workers=2)
    assert py1.provenance["path"] == "python"
    assert _samples(py1) == _samples(py2) == _samples(one)
    assert [e.to_json() for e in py2.episodes] == [e.to_json() for e in one.episodes]
    counts = outcome_counts(one, task)
    assert set(counts) == {"exit", "caught", "timeout"} and sum(counts.values()) == 400


@pytest.mark.parametrize("network", ["original", "medium"])
def test_vip_compiled_and_python_trajectories_agree(vip, network):
    from famsec_core import create

    _, solver, python_vi = vip
    task = create("task", "vip-escort", **{**VIP, "network": network, "p_trans": 0.6})
    comp = simulate(task, solver, episodes=60, seed=123, workers=1, record=True)
    py = simulate(task, python_vi, episodes=60, seed=123, workers=1, record=True)
    assert [e.to_json() for e in comp.episodes] == [e.to_json() for e in py.episodes]
    assert comp.episodes[0].states[0] == task.initial_state()


# -- the three streams ----------------------------------------------------------------------


def test_a_random_start_is_drawn_alike_on_both_paths():
    # The start comes from the world stream by the export's initial distribution, on the
    # Python path (Task.sample_initial_state) and the batch path (TabularMDP.sample_initial).
    from famsec_core.testing import check_task

    task = RandomMDPTask(n_states=12, mdp_seed=3, starts=4)
    check_task(task)
    py = simulate(task, EpsilonSolver(epsilon=0.3), episodes=60, seed=2, workers=1,
                  record=True)
    batch = simulate(task, EpsilonSolver(epsilon=0.3, batch=True), episodes=60, seed=2,
                     workers=1, record=True)
    assert batch.provenance["path"] == "batch" and py.provenance["path"] == "python"
    assert [e.to_json() for e in py.episodes] == [e.to_json() for e in batch.episodes]
    assert {e.states[0] for e in py.episodes} == {0, 1, 2, 3}


def test_policy_draws_do_not_move_the_environment():
    # Same seed: a policy that draws once per decision (epsilon tiny: it still bets) and
    # one that never draws face the same coin, episode for episode.
    from famsec_core.testing import CoinTask, ConstantSolver

    task = CoinTask(p=0.5)
    drawing = simulate(task, EpsilonSolver(epsilon=1e-9, action=0), episodes=200, seed=4,
                       workers=1)
    still = simulate(task, ConstantSolver(action=0), episodes=200, seed=4, workers=1)
    assert np.array_equal(drawing.samples, still.samples)
    other = simulate(task, ConstantSolver(action=0), episodes=200, seed=5, workers=1)
    assert not np.array_equal(other.samples, still.samples)


def test_simulate_many_checks_every_request_before_running_any() -> None:
    # A bad first_episode on the last request stops the batch before the first one runs.
    reqs = [engine.SimulationRequest(ChainTask(), EpsilonSolver(), 5, seed=0),
            engine.SimulationRequest(ChainTask(), EpsilonSolver(), 5, seed=0,
                                     first_episode=-1)]
    ran: list[int] = []
    with pytest.raises(ParameterError, match="first_episode"):
        engine.simulate_many(reqs, workers=1, progress=False,
                             on_result=lambda i, _d: ran.append(i))
    assert ran == []
