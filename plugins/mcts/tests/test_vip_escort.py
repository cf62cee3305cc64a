"""MCTS on the VIP-escort task: conformance, agreement with value iteration, depth matters."""

from __future__ import annotations

import numpy as np
import pytest

import famsec_core as fc
from famsec_core.engine import run_episode, simulate
from famsec_core.tabular import sample_row
from famsec_core.testing import check_solver

if "vip-escort" not in fc.get_registry().names("task"):
    pytest.skip("the vip-escort task is not installed", allow_module_level=True)


def _needs_value_iteration() -> None:
    if "value-iteration" not in fc.get_registry().names("solver"):
        pytest.skip("the value-iteration solver is not installed")

#: famsec's comparison across solver classes (docs/reproduce.md).
CLASS_TASK = {"network": "original", "p_trans": 0.8, "discount": 0.95, "rwd_exit": 2000.0,
              "rwd_caught": -2000.0, "rwd_sense": -100.0, "max_steps": 100}
CLASS_MCTS = {"iterations": 2000, "exploration": 2000.0}


def vip(**kw):
    return fc.create("task", "vip-escort", **kw)


def mcts(**kw):
    return fc.create("solver", "mcts", **kw)


@pytest.mark.parametrize("params", [
    {"depth": 5, "iterations": 40, "exploration": 1000.0},
    {"depth": 3, "iterations": 20, "exploration": 0.0, "reuse_tree": True},
    {"depth": 4, "iterations": 30, "leaf": "zero"},
    {"depth": 4, "iterations": 30, "backend": "python"},
])
def test_conformance(params):
    check_solver(mcts(**params), vip(network="original", p_trans=0.7))


def test_compiled_episodes_equal_the_python_search_on_the_medium_network():
    task = vip(network="medium", p_trans=0.7)
    seeds = np.random.SeedSequence(3).spawn(2)
    params = {"depth": 6, "iterations": 30, "exploration": 2000.0}
    batch = mcts(**params).run_episodes(task, seeds, 12, True)
    python = mcts(backend="python", **params).solve(task, 0)
    assert list(batch) == [run_episode(task, python, s, i, 12, True) for i, s in enumerate(seeds)]


def test_value_iteration_leaf():
    _needs_value_iteration()
    task = vip(network="original", p_trans=0.7)
    check_solver(mcts(depth=2, iterations=30, leaf="value-iteration"), task)
    # One iteration: action 0, one sampled transition, q = r + d * V*(s').
    values = fc.create("solver", "value-iteration").solve(task, 0).values
    policy = mcts(depth=3, iterations=1, leaf="value-iteration").solve(task, 0)
    mdp = task.tabular()
    policy.act(task.initial_state(), np.random.default_rng(5))
    ns, p, r = mdp.row(mdp.initial_state, 0)
    j = sample_row(p, np.random.default_rng(5).random())
    expected = r[j] + task.discount * (0.0 if mdp.terminal[ns[j]] else values[ns[j]])
    assert policy.last_decision()["q"][0] == expected


def _agrees_with_value_iteration(depths, seeds, exploration=4000.0):
    # p_trans = 1 and the pursuer at node 5, four moves from the UGV: the exit is three
    # moves away (1 -> 10 -> 12 -> 13), so a search of depth 3 or more sees it. (Depths 1
    # and 2 see only step costs, all equal, and pick action 0 or stay.)
    _needs_value_iteration()
    task = vip(network="original", p_trans=1.0, pursuer_start=5)
    s0 = task.initial_state()
    best = fc.create("solver", "value-iteration").solve(task, 0).act(s0, np.random.default_rng(0))
    for depth in depths:
        policy = mcts(depth=depth, iterations=2000, exploration=exploration).solve(task, 0)
        assert [policy.act(s0, np.random.default_rng(k)) for k in seeds] == [best] * len(seeds)


def test_picks_value_iterations_action_with_a_sure_ugv_and_a_far_pursuer():
    _agrees_with_value_iteration((3, 6), range(4))


@pytest.mark.slow
def test_picks_value_iterations_action_at_every_depth_slow():
    _agrees_with_value_iteration((3, 6, 10, 15, 20), range(20))
    _agrees_with_value_iteration((30,), range(20), exploration=8000.0)


def _depth_one_vs_ten(episodes):
    task = vip(**CLASS_TASK)
    shallow = simulate(task, mcts(depth=1, **CLASS_MCTS), episodes=episodes, seed=7, workers=1)
    deep = simulate(task, mcts(depth=10, **CLASS_MCTS), episodes=episodes, seed=7, workers=1)
    counts = deep.outcome_counts()
    assert deep.mean - shallow.mean > 2000.0, (shallow.mean, deep.mean)
    assert counts.get("exit", 0) > 0.8 * episodes
    return shallow, deep


def test_depth_one_is_far_worse_than_depth_ten():
    _depth_one_vs_ten(60)


@pytest.mark.slow
def test_depth_one_is_far_worse_than_depth_ten_paper_scale():
    _depth_one_vs_ten(250)


def test_same_samples_on_one_and_two_workers():
    task = vip(network="original", p_trans=0.7)
    solver = mcts(depth=6, iterations=100, exploration=1000.0)
    one = simulate(task, solver, episodes=16, seed=3, workers=1)
    two = simulate(task, solver, episodes=16, seed=3, workers=2)
    assert np.array_equal(one.samples, two.samples)
