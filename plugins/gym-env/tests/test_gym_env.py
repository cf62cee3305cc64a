"""The gym-env task against Gymnasium itself: its model, its own step and outside numbers."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import famsec_core as fc
from famsec_core.engine import simulate
from famsec_core.testing import check_solver, check_task

gymnasium = pytest.importorskip("gymnasium")

ENVIRONMENTS = {
    "frozenlake-4x4-slippery": dict(id="FrozenLake-v1"),
    "frozenlake-4x4": dict(id="FrozenLake-v1", kwargs={"is_slippery": False}),
    "frozenlake-8x8-slippery": dict(id="FrozenLake8x8-v1"),
    "frozenlake-8x8": dict(id="FrozenLake-v1", kwargs='{"map_name": "8x8", "is_slippery": false}'),
    "cliffwalking": dict(id="CliffWalking-v1", max_steps=200),
    "cliffwalking-slippery": dict(id="CliffWalkingSlippery-v1", max_steps=200),
    "taxi": dict(id="Taxi-v4", start=42),
    "taxi-distribution": dict(id="Taxi-v4"),
}


def _task(name: str) -> fc.Task:
    return fc.create("task", "gym-env", **ENVIRONMENTS[name])


@pytest.mark.parametrize("name", ENVIRONMENTS)
def test_conformance(name: str) -> None:
    check_task(_task(name))


@pytest.mark.parametrize("name", ENVIRONMENTS)
def test_step_equals_gymnasiums_own_step_draw_for_draw(name: str) -> None:
    # Gymnasium's toy-text step draws one random() from env.np_random and inverts the CDF
    # over P[s][a] in stored order: handed the same generator, it must pick what we pick.
    spec = ENVIRONMENTS[name]
    task = _task(name)
    kwargs = task.options["kwargs"]
    env = gymnasium.make(spec["id"], **kwargs).unwrapped
    env.reset(seed=0)
    actions = np.random.default_rng(1)
    for episode in range(20):
        ours, theirs = np.random.default_rng(episode), np.random.default_rng(episode)
        state = task.initial_state()
        env.s = state
        for _ in range(task.max_steps):
            a = int(actions.integers(task.n_actions))
            nxt, reward, done = task.step(state, a, ours)
            env.np_random = theirs
            obs, g_reward, g_done, _trunc, _info = env.step(a)
            assert (nxt, reward, done) == (int(obs), float(g_reward), bool(g_done))
            state = nxt
            if done:
                break


def test_taxi_starts_from_its_initial_distribution_as_gymnasiums_reset_does() -> None:
    # By default the start is drawn from the world stream: one random() and the inverse
    # CDF over env.unwrapped.initial_state_distrib in state order, which is what
    # Gymnasium's own reset draws from the same generator.
    task = _task("taxi-distribution")
    env = gymnasium.make("Taxi-v4").unwrapped
    env.reset(seed=0)
    starts = []
    for seed in range(200):
        ours, theirs = np.random.default_rng(seed), np.random.default_rng(seed)
        start = task.sample_initial_state(ours)
        env.np_random = theirs
        obs, _info = env.reset()
        assert start == int(obs)
        assert ours.random() == theirs.random()   # one draw each
        starts.append(start)
    assert len(set(starts)) > 100
    fixed = _task("taxi")
    assert fixed.sample_initial_state(np.random.default_rng(0)) == 42


def test_taxi_paths_agree_on_random_starts() -> None:
    # The generic (Python) and compiled (tabular) paths draw the same starts and episodes.
    task = _task("taxi-distribution")
    vi = fc.create("solver", "value-iteration")
    check_solver(vi, task, episodes=6)
    run = simulate(task, vi, episodes=40, seed=1, workers=1, record=True)
    assert run.provenance["path"] == "batch"
    assert len({e.states[0] for e in run.episodes}) > 20


def _numpy_value_iteration(P: dict, n_s: int, n_a: int, gamma: float) -> np.ndarray:
    # An independent computation straight over Gymnasium's P (terminated transitions
    # end the return; no use of famsec's export).
    v = np.zeros(n_s)
    while True:
        q = np.array([[sum(p * (r + (0.0 if d else gamma * v[ns])) for p, ns, r, d in P[s][a])
                       for a in range(n_a)] for s in range(n_s)])
        new = q.max(axis=1)
        if np.max(np.abs(new - v)) < 1e-12:
            return new
        v = new


def test_value_iteration_on_frozenlake_4x4_slippery_against_numpy() -> None:
    gamma = 0.95   # the stated discount of this check
    task = fc.create("task", "gym-env", id="FrozenLake-v1", discount=gamma)
    env = gymnasium.make("FrozenLake-v1").unwrapped
    v_ref = _numpy_value_iteration(env.P, 16, 4, gamma)
    policy = fc.create("solver", "value-iteration", epsilon=1e-10).solve(task, 0)
    values = np.array([policy.value(s) for s in range(16)])
    # Holes and the goal are terminal: worth 0 in both computations.
    np.testing.assert_allclose(values, v_ref, atol=1e-8)
    assert v_ref[0] == pytest.approx(0.1804, abs=1e-3)   # the known value at gamma 0.95
    # The policy's chance of reaching the goal within the 100-step limit, exactly
    # (backwards over the horizon in numpy), against the simulated success rate.
    greedy = np.array([policy.act(s, np.random.default_rng(0)) for s in range(16)])
    goal = np.array([c == "G" for c in env.desc.ravel().astype(str)])
    stop = np.array([c in "GH" for c in env.desc.ravel().astype(str)])
    reach = goal.astype(float)
    for _ in range(100):
        step = np.array([sum(p * reach[ns] for p, ns, _r, _d in env.P[s][greedy[s]])
                         for s in range(16)])
        reach = np.where(stop, goal.astype(float), step)
    rewards = simulate(task, fc.create("solver", "value-iteration"), episodes=4000, seed=3)
    rate = np.mean([e.outcome == "goal" for e in rewards.episodes])
    assert reach[0] == pytest.approx(0.74, abs=0.02)
    assert abs(rate - reach[0]) < 4 * np.sqrt(reach[0] * (1 - reach[0]) / 4000)


@pytest.mark.parametrize("name", ["frozenlake-4x4-slippery", "cliffwalking"])
@pytest.mark.parametrize("solver", ["value-iteration", "mcts"])
def test_solvers_give_the_same_episodes_on_the_generic_and_tabular_paths(name: str,
                                                                        solver: str) -> None:
    params = {"depth": 8, "iterations": 50} if solver == "mcts" else {}
    check_solver(fc.create("solver", solver, **params), _task(name))


def test_results_do_not_depend_on_the_number_of_workers() -> None:
    task = _task("frozenlake-8x8-slippery")
    solver = fc.create("solver", "mcts", depth=6, iterations=30)
    one = simulate(task, solver, episodes=12, seed=5, workers=1)
    two = simulate(task, solver, episodes=12, seed=5, workers=2)
    assert one.samples.tolist() == two.samples.tolist()


def test_max_steps_and_features() -> None:
    assert _task("frozenlake-4x4").max_steps == 100
    assert _task("frozenlake-8x8-slippery").max_steps == 200
    assert _task("taxi").max_steps == 200
    assert fc.create("task", "gym-env", max_steps=7).max_steps == 7
    slippery = _task("frozenlake-4x4-slippery").features()
    plain = _task("frozenlake-4x4").features()
    assert slippery.names == plain.names
    f, g = slippery.as_dict(), plain.as_dict()
    assert f["n_states"] == 16 and f["mean_successors"] == 3 and g["mean_successors"] == 1
    assert f["mean_row_entropy"] == pytest.approx(np.log(3)) and g["mean_row_entropy"] == 0


@pytest.mark.parametrize(("params", "expected"), [
    (dict(id="FrozenLak-v1"), "parameter 'id': no Gymnasium environment 'FrozenLak-v1'; did "
                              "you mean 'FrozenLake-v1'?"),
    (dict(id="Pendulum-v1"), "parameter 'id': Pendulum-v1 has the action space Box"),
    (dict(id="CartPole-v1", start=3), "parameter 'start': got 3, but CartPole-v1 publishes "
                                      "no model"),
    (dict(kwargs={"slippery": True}), "parameter 'kwargs': FrozenLake-v1 rejects "
                                      "{\"slippery\": true}"),
    (dict(kwargs="{is_slippery"), "parameter 'kwargs'"),
    (dict(id="Taxi-v4", start=0), "parameter 'start': got 0; expected a state Taxi-v4 can "
                                  "start from"),
    (dict(id="CliffWalking-v1"), "parameter 'max_steps': CliffWalking-v1 declares no time "
                                 "limit"),
])
def test_bad_input_is_one_line(params: dict, expected: str) -> None:
    with pytest.raises(fc.ParameterError) as err:
        fc.create("task", "gym-env", **params)
    assert expected in str(err.value)
    assert "\n" not in str(err.value)


def test_without_gymnasium_the_task_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "gymnasium", None)
    with pytest.raises(fc.MissingExtraError) as err:
        fc.create("task", "gym-env")
    assert "pip install 'famsec[gym]'" in str(err.value)


@pytest.mark.parametrize("name", ["frozenlake.toml", "frozenlake-4x4.toml"])
def test_the_example_assessments_run_at_a_small_size(name: str, tmp_path: Path) -> None:
    import attrs

    from famsec_core.assessment import HistoryFile, load

    a = load(Path(__file__).resolve().parents[3] / "examples" / name)
    evidence = dict(a.evidence)
    assert isinstance(evidence["x_P"], HistoryFile)
    evidence["x_P"] = attrs.evolve(evidence["x_P"], path=tmp_path / "past.db")
    evidence["x_M"] = attrs.evolve(evidence["x_M"], steps=40)
    result = attrs.evolve(a, episodes=3, evidence=evidence).run(progress=False, store=None)
    assert [c.label for c in result.candidates] == ["MCTS depth 10", "MCTS depth 40",
                                                    "MCTS depth 100"]
    for c in result.candidates:
        assert {r.kind for r in c.report.factors} == {"x_I", "x_M", "x_Q", "x_O", "x_P"}
    # The command picked the map and the ice (the file declares only the discount).
    size = "8x8" if name == "frozenlake.toml" else "4x4"
    assert any(f"from the '{size} slippery' profile" in n for n in result.notes)
