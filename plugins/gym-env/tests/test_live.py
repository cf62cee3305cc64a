"""Gymnasium environments without a model: live stepping, acting policies, refusals."""

from __future__ import annotations

import random
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core import seeding
from famsec_core.engine import simulate
from famsec_core.seeding import episode_seed
from famsec_core.testing import check_solver, check_task

gymnasium = pytest.importorskip("gymnasium")

from famsec_gym_env.live import GymState, hashable, reset_seed  # noqa: E402

NOISY = "famsec-test/NoisyWalk-v0"


class NoisyWalk(gymnasium.Env):
    """A test environment with a Box observation, actions starting at -1 and a noisy step
    drawn from the environment's own np_random (so its seeding is what is tested)."""

    def __init__(self) -> None:
        self.observation_space = gymnasium.spaces.Box(-10.0, 10.0, shape=(2,), dtype=np.float32)
        self.action_space = gymnasium.spaces.Discrete(3, start=-1)
        self.x = np.zeros(2, dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):  # type: ignore[override]
        super().reset(seed=seed)
        self.x = self.np_random.uniform(-1, 1, size=2).astype(np.float32)
        return self.x.copy(), {}

    def step(self, action: int):  # type: ignore[override]
        assert action in (-1, 0, 1)
        self.x = (self.x + np.float32(action) + self.np_random.normal(0, 0.3, size=2)
                  ).astype(np.float32)
        done = bool(abs(self.x[0]) > 3)
        return self.x.copy(), float(-abs(self.x[1])), done, False, {}


if NOISY not in gymnasium.registry:
    gymnasium.register(id=NOISY, entry_point=NoisyWalk, max_episode_steps=40)

LIVE = {
    "cartpole": dict(id="CartPole-v1"),
    "mountaincar": dict(id="MountainCar-v0"),
    "acrobot": dict(id="Acrobot-v1", max_steps=60),
    "blackjack": dict(id="Blackjack-v1", max_steps=10),   # a Tuple observation space
    "noisy": dict(id=NOISY),
}


def _task(name: str) -> fc.Task:
    return fc.create("task", "gym-env", **LIVE[name])


@pytest.mark.parametrize("name", LIVE)
def test_conformance_and_acting_solvers(name: str) -> None:
    task = _task(name)
    assert task.tabular() is None and task.cannot_simulate() is not None
    check_task(task)
    check_solver(fc.create("solver", "random"), task, episodes=3, max_steps=20)
    check_solver(fc.create("solver", "scripted", actions=[1, 0]), task, episodes=3,
                 max_steps=20)


def test_max_steps_come_from_the_time_limit_unless_given() -> None:
    assert _task("cartpole").max_steps == 500
    assert _task("mountaincar").max_steps == 200
    assert _task("noisy").max_steps == 40
    assert fc.create("task", "gym-env", id="CartPole-v1", max_steps=900).max_steps == 900
    # famsec enforces the limit, so Gymnasium's TimeLimit does not cut a longer one short.
    task = fc.create("task", "gym-env", id="CartPole-v1", max_steps=700)
    lean = fc.create("solver", "scripted", policy="famsec_gym_env.heuristics:cartpole_lean")
    steps = [e.steps for e in simulate(task, lean, episodes=4, seed=0).episodes]
    assert max(steps) > 500


def _start_generator(seed: int, index: int) -> np.random.Generator:
    # The generator the engine hands Task.sample_initial_state for episode ``index``: the
    # episode's world stream where the engine has per-episode streams, else its one
    # generator.
    seq = episode_seed(seed, index)
    streams = getattr(seeding, "episode_streams", None)
    return streams(seq).world if streams is not None else np.random.default_rng(seq)


def _replay(env_id: str, seed: int, index: int, actions: tuple[int, ...]
            ) -> tuple[float, int, tuple[float, ...]]:
    # Gymnasium stepped directly: reset(seed=...) from one draw of the episode's
    # generator, then the episode's recorded actions.
    env = gymnasium.make(env_id).unwrapped
    obs, _ = env.reset(seed=reset_seed(_start_generator(seed, index)))
    first = tuple(np.asarray(obs, dtype=float).ravel().tolist())
    total, steps = 0.0, 0
    start = int(env.action_space.start)
    for a in actions:
        obs, r, term, trunc, _ = env.step(start + a)
        total += float(r)
        steps += 1
        if term or trunc:
            assert steps == len(actions)
            break
    return total, steps, first


@pytest.mark.parametrize("name", ["cartpole", "noisy"])
def test_episodes_are_gymnasiums_own_seeded_from_the_episode_generator(name: str) -> None:
    task = _task(name)
    run = simulate(task, fc.create("solver", "random"), episodes=6, seed=11, record=True,
                   workers=1)
    for e in run.episodes:
        assert e.actions is not None and e.states is not None
        total, steps, first = _replay(LIVE[name]["id"], 11, e.index, e.actions)
        assert (e.reward, e.steps) == (pytest.approx(total, abs=1e-9), steps)
        assert np.allclose(np.asarray(e.states[0][0], dtype=float).ravel(), first)
    starts = {e.states[0] for e in run.episodes if e.states is not None}
    assert len(starts) == 6   # every episode resets with its own seed


@pytest.mark.parametrize("name", ["cartpole", "noisy"])
def test_results_are_identical_for_one_and_two_workers(name: str) -> None:
    task = _task(name)
    for solver in (fc.create("solver", "random"),
                   fc.create("solver", "scripted", actions=[1, 1, 0])):
        one = simulate(task, solver, episodes=24, seed=3, workers=1)
        two = simulate(task, solver, episodes=24, seed=3, workers=2)
        assert one.samples.tolist() == two.samples.tolist()
        assert [e.outcome for e in one.episodes] == [e.outcome for e in two.episodes]


def test_no_global_random_state_is_read() -> None:
    task = _task("noisy")
    solver = fc.create("solver", "random")
    np.random.seed(1)
    random.seed(1)
    a = simulate(task, solver, episodes=8, seed=4, workers=1)
    np.random.seed(2)
    random.seed(2)
    gymnasium.make(NOISY).reset(seed=99)
    b = simulate(task, solver, episodes=8, seed=4, workers=1)
    assert a.samples.tolist() == b.samples.tolist()
    assert simulate(task, solver, episodes=8, seed=5, workers=1).samples.tolist() != \
        a.samples.tolist()


def test_box_observations_are_states_and_the_policy_sees_gymnasiums_array() -> None:
    task = _task("cartpole")
    s0 = task.initial_state()
    assert isinstance(s0, GymState) and hash(s0) == hash(task.initial_state())
    obs = task.observation(s0)
    assert isinstance(obs, np.ndarray) and obs.dtype == np.float32 and obs.shape == (4,)
    lean = fc.create("solver", "scripted", policy="famsec_gym_env.heuristics:cartpole_lean")
    runs = simulate(task, lean, episodes=20, seed=0)
    assert runs.mean > 5 * simulate(task, fc.create("solver", "random"), episodes=20,
                                    seed=0).mean
    swing = fc.create("solver", "scripted", policy="famsec_gym_env.heuristics:mountaincar_swing")
    car = simulate(_task("mountaincar"), swing, episodes=10, seed=0)
    assert {e.outcome for e in car.episodes} == {"terminated"}   # it reaches the flag


def test_a_live_environment_is_stepped_from_its_current_state_only() -> None:
    task = _task("noisy")
    rng = np.random.default_rng(0)
    s0 = task.sample_initial_state(rng)
    s1, _r, _t = task.step(s0, 0, rng)
    with pytest.raises(fc.ParameterError, match="not its current state"):
        task.step(s0, 0, rng)
    task.step(s1, 1, rng)


@pytest.mark.parametrize("solver", ["mcts", "value-iteration"])
def test_planners_are_refused_in_one_line_before_any_work(solver: str) -> None:
    task = _task("cartpole")
    planner = fc.create("solver", solver)
    assert not planner.supports(task)
    why = planner.refusal(task)
    assert why is not None and "\n" not in why
    assert "CartPole-v1 publishes no model" in why and "FrozenLake-v1" in why
    with pytest.raises(fc.UnsupportedTaskError) as err:
        simulate(task, planner, episodes=2, seed=0)
    assert str(err.value) == why
    with pytest.raises(fc.UnsupportedTaskError):
        planner.solve(task, 0)
    # On an environment with a model the same planner is accepted.
    assert planner.refusal(fc.create("task", "gym-env", id="FrozenLake-v1")) is None


def test_the_command_line_refuses_mcts_on_cartpole_with_exit_status_2(
        capsys: pytest.CaptureFixture[str]) -> None:
    from famsec_core.cli import main

    rc = main(["simulate", "--task", "gym-env", "-t", "id=CartPole-v1", "--solver", "mcts",
               "--episodes", "2", "--seed", "0"])
    out = capsys.readouterr()
    assert rc == 2
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("famsec: error: solver 'mcts' cannot solve")
    assert "MCTS plans by simulating from a state" in lines[0] and "Taxi-v4" in lines[0]
    assert out.out == ""


@pytest.mark.parametrize(("params", "expected"), [
    (dict(policy="nosuchmodule:f"), "module 'nosuchmodule' does not import"),
    (dict(policy="famsec_gym_env.heuristics"), "expected an import path 'module:function'"),
    (dict(policy="famsec_gym_env.heuristics:nope"), "has no 'nope'"),
    (dict(policy="famsec_gym_env.heuristics:__all__"), "is a list, not a function"),
    (dict(actions=[]), "expected a non-empty list of integer actions"),
    (dict(actions="[0, -1]"), "expected a non-empty list of integer actions"),
])
def test_scripted_bad_input_is_one_line(params: dict, expected: str) -> None:
    with pytest.raises(fc.ParameterError) as err:
        fc.create("solver", "scripted", **params)
    assert expected in str(err.value) and "\n" not in str(err.value)


def test_scripted_actions_outside_the_task_are_refused() -> None:
    solver = fc.create("solver", "scripted", actions=[0, 5])
    why = solver.refusal(_task("cartpole"))
    assert why is not None and "holds 5" in why and "0..1" in why


def test_x_q_x_o_and_x_p_between_two_acting_policies(tmp_path: Path) -> None:
    from famsec_core.assessment import load

    def write(name: str, max_steps: int) -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(f"""
            schema = 1
            title = "random against the lean heuristic on CartPole"
            episodes = 30
            seed = 0
            [task]
            name = "gym-env"
            params = {{ id = "CartPole-v1", max_steps = {max_steps} }}
            [[candidates]]
            label = "random"
            solver = "random"
            [trusted]
            solver = "scripted"
            params = {{ policy = "famsec_gym_env.heuristics:cartpole_lean" }}
            label = "lean"
            [factors.x_O]
            name = "upm-lpm"
            params = {{ theta = 100.0 }}
            [factors.x_P]
            name = "similarity-weighted"
            params = {{ theta = 100.0, bandwidth = 1.0 }}
            [evidence.x_P]
            source = "history-file"
            path = "past.db"
            record = true
        """))
        return path

    first = load(write("first.toml", 500)).run(progress=False, store=None)
    second = load(write("second.toml", 400)).run(progress=False, store=None)
    for result in (first, second):
        (cand,) = result.candidates
        kinds = {r.kind: r for r in cand.report.factors}
        assert {"x_Q", "x_O"} <= set(kinds) and "x_M" not in kinds and "x_I" not in kinds
        assert kinds["x_Q"].value < 0.5      # random is much less capable than the heuristic
        assert kinds["x_O"].value < -0.9     # random almost never lasts 100 steps
    x_p = {r.kind: r for r in second.candidates[0].report.factors}["x_P"]
    assert x_p.value < -0.5                  # the first file's random runs, recorded


def test_the_cartpole_example_runs_at_a_small_size(tmp_path: Path) -> None:
    import attrs

    from famsec_core.assessment import HistoryFile, load

    a = load(Path(__file__).resolve().parents[3] / "examples" / "cartpole.toml")
    evidence = dict(a.evidence)
    assert isinstance(evidence["x_P"], HistoryFile)
    evidence["x_P"] = attrs.evolve(evidence["x_P"], path=tmp_path / "past.db")
    result = attrs.evolve(a, episodes=5, evidence=evidence).run(progress=False, store=None)
    assert [c.label for c in result.candidates] == ["random", "always right"]
    for c in result.candidates:
        assert {r.kind for r in c.report.factors} == {"x_Q", "x_O", "x_P"}


def test_famsec_run_refuses_mcts_on_cartpole_when_planning(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from famsec_core.cli import main

    path = tmp_path / "bad.toml"
    path.write_text(textwrap.dedent("""
        schema = 1
        episodes = 5
        seed = 0
        [task]
        name = "gym-env"
        params = { id = "CartPole-v1" }
        [[candidates]]
        label = "mcts"
        solver = "mcts"
        [trusted]
        solver = "random"
    """))
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "candidates[0].solver" in err[0]
    assert "MCTS plans by simulating from a state" in err[0]


@given(st.lists(st.floats(-1e6, 1e6, width=32), min_size=4, max_size=4),
       st.sampled_from(["", "terminated", "truncated"]))
def test_a_box_observation_survives_the_state_and_json_round_trip(values: list[float],
                                                                  end: str) -> None:
    import json

    task = _task("cartpole")
    obs = np.array(values, dtype=np.float32)
    state = GymState(hashable(obs), end)
    assert hash(state) == hash(GymState(hashable(obs.copy()), end))
    back = task.observation(state)
    assert back.dtype == np.float32 and np.array_equal(back, obs)
    # Recorded states go through JSON as lists and come back as plain tuples: still equal.
    again = tuple(tuple(v) if isinstance(v, list) else v for v in json.loads(json.dumps(state)))
    assert again == state and hash(again) == hash(state)
    assert task.is_terminal(again) == bool(end)
