"""The compiled and Python paths draw the same numbers and make the same decisions."""

from __future__ import annotations

import numpy as np
from famsec_pomcp import POMCPSolver
from famsec_pomcp.compiled import CompiledPolicy
from famsec_pomcp.generic import GenericPolicy
from hypothesis import given
from hypothesis import strategies as st

import famsec_core
from famsec_core.engine import run_episode

settings_space = st.fixed_dictionaries({
    "depth": st.integers(1, 6),
    "iterations": st.integers(1, 40),
    "exploration": st.sampled_from([0.0, 0.5, 10.0, 110.0]),
})

#: Tiger's actions (task "tiger"): listen, open the left door, open the right door.
LISTEN, OPEN_LEFT, OPEN_RIGHT = 0, 1, 2


def tiger(**params):
    return famsec_core.create("task", "tiger", **params)


@given(seed=st.integers(0, 10_000), params=settings_space, n_actions=st.integers(1, 4),
       n_obs=st.integers(1, 4))
def test_compiled_and_python_decisions_identical(tasks, seed, params, n_actions, n_obs):
    task = tasks.pomdp(seed, n_states=6, n_actions=n_actions, n_obs=n_obs)
    compiled = POMCPSolver(backend="compiled", **params).solve(task, 0)
    python = POMCPSolver(backend="python", **params).solve(task, 0)
    assert isinstance(compiled, CompiledPolicy) and isinstance(python, GenericPolicy)
    seq = np.random.SeedSequence(seed)
    a = tasks.episode(task, compiled, seq, 0, 8)
    b = tasks.episode(task, python, seq, 0, 8)
    assert a.actions == b.actions and a.states == b.states
    assert a.decisions == b.decisions  # root Q (bit for bit), visits, tree size, entropy
    assert a == b


@given(seed=st.integers(0, 10_000), params=settings_space)
def test_batch_episodes_equal_the_python_episode_loop(tasks, seed, params):
    task = tasks.pomdp(seed, n_states=5, n_actions=3, n_obs=2)
    solver = POMCPSolver(**params)
    seeds = np.random.SeedSequence(seed).spawn(2)
    batch = solver.run_episodes(task, seeds, 7, False)
    recorded = solver.run_episodes(task, seeds, 7, True)
    ref = [tasks.episode(task, solver.solve(task, 0), s, i, 7) for i, s in enumerate(seeds)]
    engine = [run_episode(task, solver.solve(task, 0), s, i, 7, True, solver=solver)
              for i, s in enumerate(seeds)]
    assert [(e.states, e.actions, e.rewards, e.decisions) for e in engine] == \
        [(r.states, r.actions, r.rewards, r.decisions) for r in ref]
    assert list(recorded) == engine
    for full, short, want in zip(recorded, batch, ref):
        assert (full.reward, full.steps, full.outcome) == (want.reward, want.steps,
                                                           want.outcome)
        assert full.discounted_return == want.discounted_return
        assert full.states == want.states and full.actions == want.actions
        assert full.rewards == want.rewards and full.decisions == want.decisions
        assert (short.reward, short.steps) == (want.reward, want.steps)


@given(seed=st.integers(0, 10_000), params=settings_space)
def test_tiger_paths_identical(tasks, seed, params):
    task = tiger(max_steps=6)
    solver = POMCPSolver(**params)
    python = POMCPSolver(backend="python", **params)
    seq = np.random.SeedSequence(seed)
    batch = solver.run_episodes(task, [seq], 6, True)[0]
    a = tasks.episode(task, solver.solve(task, 0), seq, 0, 6)
    b = tasks.episode(task, python.solve(task, 0), seq, 0, 6)
    assert a == b
    assert (batch.actions, batch.states, batch.decisions) == (a.actions, a.states,
                                                             a.decisions)
    engine = run_episode(task, python.solve(task, 0), seq, 0, 6, True, solver=python)
    assert batch == engine  # observations and beliefs recorded alike


def test_other_bit_generators_fall_back_to_the_python_search(tasks):
    task = tasks.pomdp(2, n_states=6, n_actions=3, n_obs=3)
    compiled = POMCPSolver(depth=4, iterations=25, exploration=3.0).solve(task, 0)
    python = POMCPSolver(depth=4, iterations=25, exploration=3.0,
                         backend="python").solve(task, 0)
    r1 = np.random.Generator(np.random.MT19937(3))
    r2 = np.random.Generator(np.random.MT19937(3))
    obs = ("parity", 0)
    assert compiled.act(obs, r1) == python.act(obs, r2)
    assert compiled.last_decision() == python.last_decision()
    assert r1.random() == r2.random()


def test_same_seed_same_episodes_and_batching_does_not_matter(tasks):
    task = tasks.pomdp(4, n_states=7, n_actions=3, n_obs=3, horizon=20)
    solver = POMCPSolver(depth=5, iterations=40, exploration=20.0)
    seeds = np.random.SeedSequence(12).spawn(6)
    first = solver.run_episodes(task, seeds, 20, True)
    again = POMCPSolver(depth=5, iterations=40, exploration=20.0).run_episodes(
        task, seeds, 20, True)
    assert list(first) == list(again)
    assert [r.actions for r in solver.run_episodes(task, seeds[3:], 20, True)] == \
        [r.actions for r in list(first)[3:]]
    assert len({r.actions for r in first}) > 1


escort_space = st.fixed_dictionaries({
    "tp": st.sampled_from([0.6, 0.85, 1.0]),
    "fp": st.sampled_from([0.0, 0.15, 0.4]),
    "world_start": st.sampled_from(["known", "uniform"]),
    "prior": st.sampled_from(["same", "uniform"]),
    "swap_is_capture": st.booleans(),
})


@given(seed=st.integers(0, 10_000), params=settings_space, escort=escort_space)
def test_escort_with_sensors_paths_identical(seed, params, escort):
    """The sensor kind: one draw per sensor, ascending, in the tree and the world; the
    exact belief over the pursuer; compiled batch == compiled policy == Python path."""
    task = famsec_core.create("task", "vip-escort-sensors", allow_inverted=True, **escort)
    params = {**params, "exploration": params["exploration"] * 20}
    solver = POMCPSolver(**params)
    python = POMCPSolver(backend="python", **params)
    assert isinstance(solver.solve(task, 0), CompiledPolicy)
    seq = np.random.SeedSequence(seed)
    a = run_episode(task, solver.solve(task, 0), seq, 0, 6, True, solver=solver)
    b = run_episode(task, python.solve(task, 0), seq, 0, 6, True, solver=python)
    assert a == b
    batch = solver.run_episodes(task, [seq], 6, True)[0]
    assert batch == a  # states, observations, beliefs and decisions
