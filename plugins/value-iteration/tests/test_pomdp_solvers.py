"""QMDP and the clairvoyant policy on the escort with sensors: the compiled episodes equal
the engine's Python path draw for draw; the special cases equal value iteration's."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from famsec_value_iteration import ClairvoyantSolver, QmdpPolicy, QmdpSolver
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core.engine import episode_seeds, run_episode
from famsec_core.errors import UnsupportedTaskError

configs = st.fixed_dictionaries({
    "network": st.sampled_from(["original", "original", "medium"]),
    "p_trans": st.sampled_from([0.3, 0.8, 1.0]),
    "tp": st.sampled_from([0.6, 0.85, 1.0]),
    "fp": st.sampled_from([0.0, 0.15, 0.4]),
    "sensors": st.sampled_from([None, "", "4", "2,5,9,13", ",".join(map(str, range(1, 14)))]),
    "world_start": st.sampled_from(["known", "uniform"]),
    "prior": st.sampled_from(["same", "known", "uniform"]),
    "swap_is_capture": st.booleans(),
    "actions": st.sampled_from(["authors", "neighbours+stay"]),
    "max_steps": st.sampled_from([3, 30, 100]),
}).filter(lambda c: c["tp"] >= c["fp"])


def _task(**kw: Any) -> Any:
    return fc.create("task", "vip-escort-sensors", **kw)


def _python(task: Any, solver: Any, seeds: Any, record: bool) -> list[Any]:
    policy = solver.solve(task, 0)
    return [run_episode(task, policy, s, i, task.max_steps, record, solver=solver)
            for i, s in enumerate(seeds)]


def _same(compiled: Any, python: list[Any]) -> None:
    assert len(compiled) == len(python)
    for c, p in zip(compiled, python, strict=True):
        assert (c.index, c.reward, c.discounted_return, c.steps, c.outcome) == \
            (p.index, p.reward, p.discounted_return, p.steps, p.outcome)
        if p.states is not None:
            assert (c.states, c.actions, c.rewards) == (p.states, p.actions, p.rewards)
            assert c.observations == p.observations
            if p.beliefs is None:
                assert c.beliefs is None
            else:
                np.testing.assert_array_equal(np.asarray(c.beliefs), np.asarray(p.beliefs))
    assert compiled == python  # the whole records, every column


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cfg=configs, seed=st.integers(0, 2**31), name=st.sampled_from(["qmdp", "clairvoyant"]),
       record=st.booleans())
def test_compiled_episodes_equal_the_python_path(cfg: dict, seed: int, name: str,
                                                 record: bool) -> None:
    task = _task(**cfg)
    solver = fc.create("solver", name)
    seeds = episode_seeds(seed, 40)
    compiled = solver.run_episodes(task, seeds, task.max_steps, record)
    assert compiled is not None
    _same(compiled, _python(task, solver, seeds, record))


def test_compiled_records_carry_observations_and_beliefs() -> None:
    task = _task(world_start="uniform")
    solver = QmdpSolver()
    seeds = episode_seeds(4, 60)
    table = solver.run_episodes(task, seeds, task.max_steps, True)
    policy = solver.solve(task, 0)
    for i, seq in enumerate(seeds):
        rec = run_episode(task, policy, seq, i, task.max_steps, True, solver=solver)
        obs = table.values("observations", i)
        assert len(obs) == len(rec.states) and obs[0] == (rec.states[0][0], None)
        for j in range(1, len(obs)):
            ended = task.is_terminal(rec.states[j])
            assert (obs[j] is None) == ended
            if not ended:
                assert obs[j][0] == rec.states[j][0] and len(obs[j][1]) == 9
        assert tuple(obs) == tuple(rec.observations)
        np.testing.assert_array_equal(np.asarray(table.values("beliefs", i)),
                                      np.asarray(rec.beliefs))
    # a terminal step gives no observation; an episode cut by max_steps ends with one
    last = [table.values("observations", i)[-1] for i in range(len(table))]
    assert any(o is None for o in last)


@settings(max_examples=20, deadline=None)
@given(cfg=configs, seed=st.integers(0, 2**31))
def test_the_belief_sums_to_one_and_is_zero_at_the_ugv(cfg: dict, seed: int) -> None:
    task = _task(**cfg)
    table = QmdpSolver().run_episodes(task, episode_seeds(seed, 20), task.max_steps, True)
    for i in range(len(table)):
        beliefs = np.asarray(table.values("beliefs", i))
        states = table.values("states", i)
        for b, (u, _) in zip(beliefs, states, strict=False):
            assert abs(b.sum() - 1.0) < 1e-9 and b.min() >= 0.0
            assert b[u - 1] == 0.0


def test_qmdp_with_full_information_is_value_iteration_draw_for_draw() -> None:
    every = ",".join(map(str, range(1, 14)))
    for kw in ({}, {"p_trans": 0.4, "swap_is_capture": True}, {"network": "medium",
                                                               "max_steps": 60}):
        sensors = every if "network" not in kw else ",".join(map(str, range(1, 46)))
        pomdp = _task(sensors=sensors, tp=1.0, fp=0.0, world_start="known", prior="known", **kw)
        mdp = fc.create("task", "vip-escort", **kw)
        seeds = episode_seeds(21, 300)
        q = QmdpSolver().run_episodes(pomdp, seeds, pomdp.max_steps, True)
        v = fc.create("solver", "value-iteration").run_episodes(mdp, seeds, mdp.max_steps, True)
        np.testing.assert_array_equal(q.reward, v.reward)
        np.testing.assert_array_equal(q.steps, v.steps)
        for i in range(len(q)):
            assert q.values("states", i) == v.values("states", i)
            assert q.values("actions", i) == v.values("actions", i)
        # the belief is the true state
        for i in range(5):
            for b, (_, p) in zip(q.values("beliefs", i), q.values("states", i), strict=False):
                assert b[p - 1] == 1.0


@pytest.mark.parametrize("kw", [{}, {"sensors": "", "tp": 0.5, "fp": 0.5},
                                {"network": "medium", "p_trans": 0.6}])
def test_clairvoyant_rewards_equal_value_iteration_on_the_mdp(kw: dict) -> None:
    mdp_kw = {k: v for k, v in kw.items() if k in ("network", "p_trans")}
    seeds = episode_seeds(8, 400)
    c = ClairvoyantSolver().run_episodes(_task(**kw), seeds, 100, False)
    v = fc.create("solver", "value-iteration").run_episodes(
        fc.create("task", "vip-escort", **mdp_kw), seeds, 100, False)
    np.testing.assert_array_equal(c.reward, v.reward)
    np.testing.assert_array_equal(c.steps, v.steps)


def test_qmdp_is_worse_than_the_clairvoyant_on_average_but_not_a_bound_per_episode() -> None:
    task = _task(world_start="uniform")
    seeds = episode_seeds(2, 400)
    q = QmdpSolver().run_episodes(task, seeds, 100, False)
    c = ClairvoyantSolver().run_episodes(task, seeds, 100, False)
    assert q.reward.mean() < c.reward.mean()
    assert (q.reward > c.reward).any()  # per episode the reference is no bound


def test_policy_hooks() -> None:
    task = _task(world_start="uniform", prior="uniform")
    policy = QmdpSolver().solve(task, 0)
    assert isinstance(policy, QmdpPolicy)
    policy.reset()
    assert policy.belief() is None
    a = policy.act((1, None), np.random.default_rng(0))
    b = policy.belief()
    assert 0 <= a < task.n_actions and b is not None
    np.testing.assert_allclose(b, np.r_[0, np.full(11, 1 / 11), 0])
    policy.reset()
    given_belief = np.eye(13)[6]
    policy.start(given_belief)
    policy.act((1, None), np.random.default_rng(0))
    np.testing.assert_array_equal(policy.belief(), given_belief)


@pytest.mark.parametrize(("solver", "task", "fragment"), [
    ("qmdp", "vip-escort", "solver 'qmdp' cannot solve task 'vip-escort': QMDP needs a "
                           "tabular export with a factored layout and a sensor observation "
                           "model"),
    ("clairvoyant", "vip-escort", "solver 'clairvoyant' cannot solve task 'vip-escort': the "
                                  "clairvoyant reference is for partially observed tasks"),
    ("value-iteration", "vip-escort-sensors", "acts on the full state"),
])
def test_refusals_are_one_line(solver: str, task: str, fragment: str) -> None:
    s, t = fc.create("solver", solver), fc.create("task", task)
    assert not s.supports(t)
    with pytest.raises(UnsupportedTaskError) as err:
        s.solve(t, 0)
    assert fragment in str(err.value) and "\n" not in str(err.value)
    assert s.run_episodes(t, episode_seeds(0, 3), 10, False) is None


def test_simulate_runs_the_compiled_path_and_agrees_with_python() -> None:
    task = _task(world_start="uniform")
    for name in ("qmdp", "clairvoyant"):
        solver = fc.create("solver", name)
        dist = fc.simulate(task, solver, episodes=200, seed=9, progress=False)
        assert dist.provenance["path"] == "batch"
        python = [r.reward for r in _python(task, solver, episode_seeds(9, 200), False)]
        np.testing.assert_array_equal(dist.samples, python)


def test_episodes_from_a_given_state_and_belief() -> None:
    task = _task(world_start="uniform")
    belief = np.eye(13)[6]
    dist = fc.simulate(task, QmdpSolver(), episodes=20, seed=1, progress=False, record=True,
                       begin=fc.EpisodeStart((3, 7), steps=2, belief=belief))
    assert dist.provenance["path"] == "python"
    for i in range(dist.n):
        beliefs = dist.table.values("beliefs", i)
        np.testing.assert_array_equal(beliefs[0], belief)   # the first decision's belief
        assert dist.table.values("states", i)[0] == (3, 7)
        assert dist.table.steps[i] <= task.max_steps - 2


def test_the_belief_fallback_is_taken_alike_on_both_paths() -> None:
    # a wrong prior and no false alarms: detections the belief calls impossible
    task = _task(world_start="uniform", prior="known", fp=0.0)
    solver = QmdpSolver()
    seeds = episode_seeds(0, 100)
    policy = solver.solve(task, 0)
    fallbacks = 0
    for i, seq in enumerate(seeds):
        run_episode(task, policy, seq, i, task.max_steps, False, solver=solver)
        fallbacks += policy.flagged
    assert fallbacks > 10
    _same(solver.run_episodes(task, seeds, task.max_steps, True),
          _python(task, solver, seeds, True))
