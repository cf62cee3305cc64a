"""Partial observability in the core: the Task, Solver and Policy members, the refusal of
state solvers, the Python path's observation draws, episode starts and the tabular
export's observation model.

The kit's partially observed toy (:class:`~famsec_core.testing.SeekTask`) and small
policies defined here keep these tests independent of the plugins.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core.components import (
    ACTS_ON,
    Policy,
    Solver,
    Task,
    observability_refusal,
    require_support,
    support_refusal,
)
from famsec_core.engine import run_episode, simulate
from famsec_core.episode_runner import run_python_episodes
from famsec_core.errors import EvidenceError, ParameterError, UnsupportedTaskError
from famsec_core.observation_model import SensorObservationModel
from famsec_core.seeding import episode_streams
from famsec_core.testing import ChainTask, ConstantSolver, EpsilonSolver, SeekTask, check_task
from famsec_core.values import EpisodeStart

# -- small policies and solvers -------------------------------------------------------------


class SeenPolicy(Policy):
    """Moves right, then left, alternately (a random choice with ``random``); remembers
    every argument of ``act`` and every belief it was started from."""

    def __init__(self, random: bool = False) -> None:
        self.random = random
        self.seen: list[Any] = []
        self.started: list[np.ndarray] = []
        self.resets = 0

    def reset(self) -> None:
        self.resets += 1

    def start(self, belief: np.ndarray) -> None:
        self.started.append(belief)

    def act(self, state: Any, rng: np.random.Generator) -> int:
        self.seen.append(state)
        if self.random:
            return int(rng.random() * 2)
        return (len(self.seen) + 1) % 2


class ObservationSolver(Solver):
    name = "test-observation-walker"
    acts_on = "observation"

    def solve(self, task: Task, seed: int) -> Policy:
        return SeenPolicy(random=True)


class TrueStateSolver(Solver):
    name = "test-clairvoyant-walker"
    acts_on = "true-state"

    def solve(self, task: Task, seed: int) -> Policy:
        return SeenPolicy(random=True)


class LenientStateSolver(Solver):
    """A state solver whose own checks accept every task (as value iteration's accept any
    task with a tabular export)."""

    name = "test-lenient"

    def supports(self, task: Task) -> bool:
        return True

    def refusal(self, task: Task) -> str | None:
        return None

    def solve(self, task: Task, seed: int) -> Policy:
        return SeenPolicy()


class CountingSeek(SeekTask):
    """The seek toy counting its observation calls."""

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self.calls: list[tuple[Any, ...]] = []

    def initial_observation(self, state: Any) -> Any:
        self.calls.append(("initial", state))
        return super().initial_observation(state)

    def observe(self, state: Any, action: int, next_state: Any, rng: np.random.Generator
                ) -> Any:
        self.calls.append(("observe", state, action, next_state))
        return super().observe(state, action, next_state, rng)


class SilentChain(ChainTask):
    """A fully observed task whose observation members must never be called."""

    def initial_observation(self, state: Any) -> Any:
        raise AssertionError("initial_observation called on a fully observed task")

    def observe(self, state: Any, action: int, next_state: Any, rng: np.random.Generator
                ) -> Any:
        raise AssertionError("observe called on a fully observed task")


def reference_episode(task: SeekTask, seed_seq: np.random.SeedSequence, max_steps: int,
                      true_state: bool = False) -> tuple[list[Any], list[Any], float, int]:
    """The contract's loop written out: (what the policy saw, observations, reward,
    steps) for the random SeenPolicy."""
    streams = episode_streams(seed_seq)
    model = task.tabular().observation_model
    assert model is not None
    state = task.tabular().decode(task.tabular().sample_initial(streams.world))
    obs: Any = (state[0], None)
    seen, observations, total, steps = [], [obs], 0.0, 0
    terminal = state[0] == state[1]
    while not terminal and steps < max_steps:
        seen.append(state if true_state else obs)
        action = int(streams.policy.random() * 2)
        nxt, reward = task.tabular().sample(task.tabular().encode(state), action,
                                            streams.environment)
        state = task.tabular().decode(nxt)
        terminal = state[0] == state[1]
        obs = None if terminal else (state[0], tuple(
            int(b) for b in model.sample(state[1], streams.world)))
        observations.append(obs)
        total += reward
        steps += 1
    return seen, observations, total, steps


# -- the Task, Solver and Policy members ----------------------------------------------------


def test_task_defaults_keep_a_fully_observed_task() -> None:
    task = ChainTask()
    assert task.fully_observed is True
    assert task.initial_observation(3) == 3
    assert task.observe(1, 1, 2, np.random.default_rng(0)) == 2
    assert Solver.acts_on == "state" and ACTS_ON == ("state", "observation", "true-state")
    policy = SeenPolicy()
    assert Policy.belief(policy) is None
    Policy.start(policy, np.ones(1))  # the default hook is a no-op


def test_acts_on_must_be_a_known_value() -> None:
    with pytest.raises(TypeError, match="acts_on"):
        class Bad(Solver):
            name = "bad"
            acts_on = "belief"

            def solve(self, task: Task, seed: int) -> Policy:
                return SeenPolicy()


@pytest.mark.parametrize("solver", [ConstantSolver(), EpsilonSolver(), LenientStateSolver()],
                         ids=["constant", "epsilon", "lenient"])
def test_state_solvers_are_refused_on_a_partially_observed_task(solver: Solver) -> None:
    task = SeekTask()
    why = observability_refusal(solver, task)
    assert why is not None and "\n" not in why
    assert solver.label() in why and task.label() in why
    assert solver.refusal(task) == why and support_refusal(solver, task) == why
    assert not solver.supports(task)
    with pytest.raises(UnsupportedTaskError):
        require_support(solver, task)
    with pytest.raises(UnsupportedTaskError):
        simulate(task, solver, episodes=2, seed=0, workers=1, progress=False)
    # the same solvers still run on a fully observed task
    assert observability_refusal(solver, ChainTask()) is None
    assert solver.refusal(ChainTask()) is None


@pytest.mark.parametrize("solver", [ObservationSolver(), TrueStateSolver()],
                         ids=["observation", "true-state"])
def test_observation_and_true_state_solvers_run_everywhere(solver: Solver) -> None:
    for task in (SeekTask(), ChainTask()):
        assert support_refusal(solver, task) is None and solver.supports(task)
        require_support(solver, task)
        dist = simulate(task, solver, episodes=3, seed=1, workers=1, progress=False)
        assert len(dist.samples) == 3


# -- the Python path ------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), steps=st.integers(1, 12))
def test_python_path_draws_observations_as_the_contract_says(seed: int, steps: int) -> None:
    task = SeekTask(cells=5)
    seq = np.random.SeedSequence(seed)
    for true_state in (False, True):
        policy = SeenPolicy(random=True)
        rec = run_episode(task, policy, seq, 0, steps, True,
                          acts_on="true-state" if true_state else "observation")
        seen, _observations, total, n = reference_episode(task, seq, steps, true_state)
        assert policy.seen == seen
        assert (rec.reward, rec.steps) == (total, n)


def test_observe_is_called_after_every_non_terminal_step_only() -> None:
    task = CountingSeek(cells=4, horizon=30)
    for k, seq in enumerate(np.random.SeedSequence(5).spawn(20)):
        task.calls.clear()
        rec = run_episode(task, SeenPolicy(random=True), seq, k, task.max_steps, True,
                          solver=ObservationSolver())
        assert task.calls[0] == ("initial", rec.states[0])
        observed = task.calls[1:]
        assert all(c[0] == "observe" for c in observed)
        ended = rec.outcome == "found"
        assert len(observed) == rec.steps - (1 if ended else 0)
        for c, s, a, s2 in zip(observed, rec.states, rec.actions, rec.states[1:],
                               strict=False):
            assert c == ("observe", s, a, s2) and not task.is_terminal(s2)


def test_the_solver_decides_what_its_policy_is_shown() -> None:
    task = SeekTask()
    seqs = np.random.SeedSequence(2).spawn(4)
    for solver, shows_state in ((ObservationSolver(), False), (TrueStateSolver(), True)):
        policy = SeenPolicy(random=True)
        table = run_python_episodes(task, policy, seqs, 0, task.max_steps, True,
                                    solver=solver)
        states = [s for k in range(len(table)) for s in table.record(k).states[:-1]]
        assert len(policy.seen) == len(states)
        if shows_state:
            assert policy.seen == states
        else:
            assert all(x[1] is None or len(x[1]) == 2 for x in policy.seen)
            assert [x[0] for x in policy.seen] == [s[0] for s in states]


def test_true_state_policies_face_the_same_world_draws() -> None:
    """The observations are drawn whoever acts, so the world stream is consumed alike:
    an observation policy and a true-state policy making the same choices see the same
    episodes draw for draw."""
    task = CountingSeek()
    seq = np.random.SeedSequence(9)
    a = run_episode(task, SeenPolicy(), seq, 0, 15, True, acts_on="observation")
    calls_a = list(task.calls)
    task.calls.clear()
    b = run_episode(task, SeenPolicy(), seq, 0, 15, True, acts_on="true-state")
    assert a == b and task.calls == calls_a


def test_a_fully_observed_task_makes_no_observation_call() -> None:
    task, plain = SilentChain(), ChainTask()
    solver = EpsilonSolver(epsilon=0.3)
    for k, seq in enumerate(np.random.SeedSequence(4).spawn(10)):
        for record in (False, True):
            got = run_episode(task, solver.solve(task, 0), seq, k, task.max_steps, record,
                              solver=solver)
            want = run_episode(plain, solver.solve(plain, 0), seq, k, plain.max_steps, record)
            assert got == want


def test_acts_on_must_be_known_to_the_runner() -> None:
    with pytest.raises(ParameterError, match="acts_on"):
        run_episode(SeekTask(), SeenPolicy(), np.random.SeedSequence(0), 0, 5, False,
                    acts_on="belief")


# -- episode starts -------------------------------------------------------------------------


def test_episode_start_validates_its_fields() -> None:
    start = EpisodeStart((0, 2), 3, [0.25, 0.75])
    assert start == EpisodeStart((0, 2), 3, np.array([0.25, 0.75]))
    assert start != EpisodeStart((0, 2), 3)
    assert not start.belief.flags.writeable  # type: ignore[union-attr]
    assert start.to_json() == {"state": [0, 2], "steps": 3, "belief": [0.25, 0.75]}
    assert fc.EpisodeStart is EpisodeStart
    for bad in ({"steps": -1}, {"steps": 1.5}, {"steps": True}, {"belief": [0.5, 0.6]},
                {"belief": [[1.0]]}, {"belief": [-0.5, 1.5]}, {"belief": [np.nan, 1.0]}):
        with pytest.raises(ParameterError):
            EpisodeStart((0, 1), **bad)  # type: ignore[arg-type]


def test_an_episode_from_a_start_draws_no_initial_state() -> None:
    task = CountingSeek(cells=5, horizon=12)
    belief = np.full(25, 1 / 25)
    start = EpisodeStart((2, 4), steps=4, belief=belief)
    seq = np.random.SeedSequence(11)
    policy = SeenPolicy(random=True)
    rec = run_episode(task, policy, seq, 0, task.max_steps, True, begin=start,
                      solver=ObservationSolver())
    assert rec.states[0] == (2, 4) and policy.seen[0] == (2, None)
    assert policy.resets == 1 and len(policy.started) == 1
    assert np.array_equal(policy.started[0], belief)
    assert rec.steps <= task.max_steps - start.steps
    # by hand: no initial draw, then the contract's loop
    streams = episode_streams(seq)
    mdp = task.tabular()
    state, total, n = (2, 4), 0.0, 0
    while state[0] != state[1] and n < task.max_steps - 4:
        action = int(streams.policy.random() * 2)
        nxt, reward = mdp.sample(mdp.encode(state), action, streams.environment)
        state = mdp.decode(nxt)
        if state[0] != state[1]:
            assert mdp.observation_model is not None
            mdp.observation_model.sample(state[1], streams.world)
        total, n = total + reward, n + 1
    assert (rec.reward, rec.steps, rec.states[-1]) == (total, n, state)


def test_an_episode_start_without_belief_does_not_call_start() -> None:
    policy = SeenPolicy()
    run_episode(ChainTask(), policy, np.random.SeedSequence(1), 0, 30, False,
                begin=EpisodeStart(2, steps=28))
    assert policy.started == [] and len(policy.seen) <= 2
    with pytest.raises(ParameterError, match="max_steps"):
        run_episode(ChainTask(), policy, np.random.SeedSequence(1), 0, 30, False,
                    begin=EpisodeStart(2, steps=30))
    with pytest.raises(ParameterError, match="EpisodeStart"):
        run_episode(ChainTask(), policy, np.random.SeedSequence(1), 0, 30, False,
                    begin=(2, 0))  # type: ignore[arg-type]


def test_the_outcome_sees_the_total_step_count() -> None:
    seen: list[int] = []

    class Steps(ChainTask):
        def outcome(self, state: Any, steps: int) -> str:
            seen.append(steps)
            return super().outcome(state, steps)

    task = Steps(slip=0.0, length=10)
    rec = run_episode(task, SeenPolicy(), np.random.SeedSequence(0), 0, 30, False,
                      begin=EpisodeStart(0, steps=25))
    assert rec.steps == 5 and seen == [30]


# -- the toy and the tabular export ---------------------------------------------------------


def test_the_seek_toy_passes_the_task_checks() -> None:
    task = SeekTask()
    assert task.fully_observed is False
    check_task(task)
    mdp = task.tabular()
    mdp.check()
    assert mdp.factored is not None and mdp.observation_model is not None
    assert mdp.observation_model.sensors == (1, 3)


def test_the_export_checks_its_observation_model_and_prior() -> None:
    mdp = SeekTask(cells=4).tabular()

    def rebuild(**changes: Any) -> Any:
        import attrs

        return attrs.evolve(mdp, **changes)

    uniform = np.full(16, 1 / 16)
    assert np.array_equal(rebuild(agent_prior=uniform).prior(), uniform)
    assert np.array_equal(mdp.prior(), mdp.initial_distribution)  # type: ignore[arg-type]
    fixed = rebuild(initial_distribution=None).prior()
    assert fixed.sum() == 1.0 and fixed[mdp.initial_state] == 1.0
    assert not fixed.flags.writeable
    with pytest.raises(EvidenceError, match="factored layout"):
        rebuild(factored=None)
    with pytest.raises(EvidenceError, match="covers 5 nodes"):
        rebuild(observation_model=SensorObservationModel(5, (1,)))
    with pytest.raises(EvidenceError, match="agent prior has shape"):
        rebuild(agent_prior=np.full(4, 0.25))
    with pytest.raises(EvidenceError, match="agent prior must hold"):
        rebuild(agent_prior=np.full(16, 0.1))
    with pytest.raises(EvidenceError, match="agent prior must hold"):
        rebuild(agent_prior=np.r_[-1.0, 2.0, np.zeros(14)])
    with pytest.raises(TypeError):
        rebuild(observation_model="sensors")


# -- recording ------------------------------------------------------------------------------


class BeliefPolicy(SeenPolicy):
    """A random policy that exposes a (fixed, uniform) belief over the seek states, or
    None on every other decision with ``gaps``."""

    def __init__(self, n_states: int, gaps: bool = False) -> None:
        super().__init__(random=True)
        self.n_states, self.gaps, self.decided = n_states, gaps, 0

    def reset(self) -> None:
        super().reset()
        self.decided = 0

    def act(self, state: Any, rng: np.random.Generator) -> int:
        self.decided += 1
        return super().act(state, rng)

    def belief(self) -> np.ndarray | None:
        if self.gaps and self.decided % 2:
            return None
        return np.full(self.n_states, 1.0 / self.n_states)


class BeliefSolver(ObservationSolver):
    name = "test-belief-walker"

    def solve(self, task: Task, seed: int) -> Policy:
        return BeliefPolicy(task.tabular().n_states)  # type: ignore[union-attr]


class BatchBeliefSolver(BeliefSolver):
    """A batch path that returns the Python path's table (observations and beliefs
    columns included) for the engine to take as it is."""

    name = "test-batch-belief-walker"

    def run_episodes(self, task: Task, seeds: Any, max_steps: int, record: bool) -> Any:
        return run_python_episodes(task, self.solve(task, 0), seeds, 0, max_steps, record,
                                   solver=self)


def test_a_recorded_partially_observed_run_keeps_observations_and_beliefs() -> None:
    task = SeekTask(cells=4)
    seeds = np.random.SeedSequence(8).spawn(12)
    table = run_python_episodes(task, BeliefPolicy(16), seeds, 0, task.max_steps, True)
    assert set(table.per_state) == {"states", "observations"}
    assert set(table.per_step) == {"actions", "rewards", "beliefs"}
    assert table.per_step["beliefs"].shape == (int(table.steps.sum()), 16)
    for k, seq in enumerate(seeds):
        rec = table.record(k)
        _seen, observations, _total, _n = reference_episode(task, seq, task.max_steps)
        assert rec.observations == tuple(observations)
        assert len(rec.observations) == rec.steps + 1
        assert (rec.observations[-1] is None) == (rec.outcome == "found")
        assert rec.beliefs is not None and len(rec.beliefs) == rec.steps
        assert rec.beliefs[0] == (1 / 16,) * 16
        assert run_episode(task, BeliefPolicy(16), seq, k, task.max_steps, True) == rec


def test_observations_and_beliefs_survive_json_records_and_chunks() -> None:
    import json

    from famsec_core.values import EpisodeRecord, EpisodeTable

    task = SeekTask(cells=5)
    seeds = np.random.SeedSequence(3).spawn(9)
    for gaps in (False, True):
        table = run_python_episodes(task, BeliefPolicy(25, gaps), seeds, 0, 12, True)
        assert (table.per_step["beliefs"].dtype == object) == gaps
        back = EpisodeTable.from_json(json.loads(json.dumps(table.to_json())))
        assert back == table and list(back) == list(table)
        for rec in table:
            assert EpisodeRecord.from_json(json.loads(json.dumps(rec.to_json()))) == rec
        assert EpisodeTable.from_records(list(table)) == table
        parts = [run_python_episodes(task, BeliefPolicy(25, gaps), seeds[lo:hi], lo, 12, True)
                 for lo, hi in ((0, 4), (4, 9))]
        assert EpisodeTable.concatenate(parts) == table


def test_a_fully_observed_run_records_as_before() -> None:
    task = ChainTask()
    table = run_python_episodes(task, SeenPolicy(), np.random.SeedSequence(1).spawn(3), 0,
                                30, True)
    assert set(table.per_state) == {"states"} and "beliefs" not in table.per_step
    rec = table.record(0)
    assert rec.observations is None and rec.beliefs is None
    assert "observations" not in rec.to_json() and "beliefs" not in rec.to_json()


def test_an_episode_without_steps_may_leave_out_beliefs() -> None:
    from famsec_core.values import EpisodeTableBuilder

    builder = EpisodeTableBuilder()
    builder.add(-1.0, -1.0, 1, "timeout", states=((0, 1), (1, 2)), actions=(1,),
                rewards=(-1.0,), observations=((0, None), (1, (0, 0))),
                beliefs=((0.5, 0.5),))
    builder.add(0.0, 0.0, 0, "found", states=((1, 1),), actions=(), rewards=(),
                observations=((1, None),), beliefs=None)
    table = builder.build()
    assert table.record(1).beliefs is None and table.record(0).beliefs == ((0.5, 0.5),)
    with pytest.raises(EvidenceError, match="1 observations for 1 steps"):
        EpisodeTableBuilder().add(0.0, 0.0, 1, "timeout", states=(0, 1), actions=(0,),
                                  rewards=(0.0,), observations=((0, None),))


def test_the_store_keeps_a_partially_observed_run(tmp_path: Any) -> None:
    from famsec_core.store import ResultStore

    task, solver = SeekTask(), BeliefSolver()
    first = simulate(task, solver, episodes=6, seed=2, record=True, workers=1,
                     progress=False, store=ResultStore(tmp_path))
    again = simulate(task, solver, episodes=6, seed=2, record=True, workers=1,
                     progress=False, store=ResultStore(tmp_path))
    assert again.provenance["store"]["hit"] and not first.provenance["store"]["hit"]
    assert again.table == first.table
    assert again.episode(0).observations == first.episode(0).observations is not None


def test_a_batch_path_may_return_observations_and_beliefs() -> None:
    task = SeekTask()
    batch = simulate(task, BatchBeliefSolver(), episodes=5, seed=4, record=True, workers=1,
                     progress=False)
    python = simulate(task, BeliefSolver(), episodes=5, seed=4, record=True, workers=1,
                      progress=False)
    assert batch.provenance["path"] == "batch" and python.provenance["path"] == "python"
    assert batch.table == python.table
    assert "observations" in batch.table.per_state and "beliefs" in batch.table.per_step


# -- episode starts through the engine ------------------------------------------------------


def test_simulate_from_an_episode_start() -> None:
    from famsec_core.engine import SimulationRequest, simulate_many, simulation_key

    task, solver = SeekTask(cells=5, horizon=15), BeliefSolver()
    begin = EpisodeStart((2, 4), steps=5, belief=np.full(25, 1 / 25))
    dist = simulate(task, solver, episodes=7, seed=6, record=True, workers=1,
                    progress=False, begin=begin)
    want = run_python_episodes(task, solver.solve(task, 6), np.random.SeedSequence(6).spawn(7),
                               0, task.max_steps, True, solver=solver, begin=begin)
    assert dist.table == want
    assert dist.provenance["begin"] == begin.to_json()
    assert all(s <= 10 for s in dist.table.steps.tolist())
    keys = {simulation_key(task, solver, seed=6, episodes=7, begin=b)
            for b in (None, begin, EpisodeStart((2, 4), steps=5), EpisodeStart((2, 3), 5))}
    assert len(keys) == 4
    assert simulation_key(task, solver, seed=6, episodes=7) == \
        simulation_key(task, solver, seed=6, episodes=7, begin=None)
    (many,) = simulate_many([SimulationRequest(task, solver, 7, 6, True, begin=begin)],
                            workers=1, progress=False)
    assert many.table == want


def test_an_episode_start_skips_the_batch_path() -> None:
    task = ChainTask(length=6)
    solver = EpsilonSolver(epsilon=0.2, batch=True)
    plain = simulate(task, solver, episodes=4, seed=1, workers=1, progress=False)
    begun = simulate(task, solver, episodes=4, seed=1, workers=1, progress=False,
                     begin=EpisodeStart(3, steps=2))
    assert plain.provenance["path"] == "batch" and begun.provenance["path"] == "python"
    assert "begin" not in plain.provenance


@pytest.mark.parametrize("begin, match", [((3, 0), "EpisodeStart"),
                                          (EpisodeStart(3, steps=30), "max_steps"),
                                          (EpisodeStart("three"), "not a state of"),
                                          (EpisodeStart([3]), "not a state of")])
def test_simulate_refuses_a_bad_episode_start(begin: Any, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        simulate(ChainTask(), EpsilonSolver(), episodes=2, seed=0, begin=begin)
