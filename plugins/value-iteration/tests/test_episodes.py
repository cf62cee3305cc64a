"""The compiled episode path gives the same records as the engine's Python path."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_value_iteration import ValueIterationSolver

from famsec_core import create
from famsec_core.engine import episode_seeds, run_episode, simulate
from famsec_core.seeding import EpisodeSeeds


@pytest.mark.parametrize("kw", [
    {}, {"network": "medium", "p_trans": 0.6, "max_steps": 40},
    {"p_trans": 0.3, "swap_is_capture": True, "actions": "neighbours+stay", "max_steps": 7},
])
@pytest.mark.parametrize("record", [False, True])
def test_compiled_episodes_equal_the_python_path(kw: dict, record: bool) -> None:
    task = create("task", "vip-escort", **kw)
    solver = ValueIterationSolver()
    policy = solver.solve(task, 0)
    seeds = episode_seeds(11, 120)
    compiled = solver.run_episodes(task, seeds, task.max_steps, record)
    python = [run_episode(task, policy, s, i, task.max_steps, record)
              for i, s in enumerate(seeds)]
    assert compiled == python
    outcomes = {r.outcome for r in compiled}
    assert outcomes <= {"exit", "caught", "timeout"} and len(outcomes) >= 2
    if record:
        rec = compiled[0]
        assert len(rec.states) == rec.steps + 1 == len(rec.actions) + 1 == len(rec.rewards) + 1
        assert rec.states[0] == task.initial_state()


def test_bulk_seeds_and_shorter_max_steps() -> None:
    task = create("task", "vip-escort", p_trans=0.2)
    solver = ValueIterationSolver()
    policy = solver.solve(task, 0)
    seeds = EpisodeSeeds(3, 40, 90)
    compiled = solver.run_episodes(task, seeds, 5, True)
    python = [run_episode(task, policy, s, 40 + i, 5, True) for i, s in enumerate(seeds)]
    assert compiled == python  # indices are the run's episode indices 40..89
    assert max(r.steps for r in compiled) == 5 and "timeout" in {r.outcome for r in compiled}


def test_simulate_same_samples_for_one_and_two_workers() -> None:
    task = create("task", "vip-escort", p_trans=0.8)
    solver = create("solver", "value-iteration")
    one = simulate(task, solver, episodes=300, seed=5, workers=1, progress=False)
    two = simulate(task, solver, episodes=300, seed=5, workers=2, progress=False)
    np.testing.assert_array_equal(one.samples, two.samples)
    assert one.provenance["path"] == "batch"
    python = [run_episode(task, solver.solve(task, 5), s, i, task.max_steps, False).reward
              for i, s in enumerate(episode_seeds(5, 300))]
    np.testing.assert_array_equal(one.samples, python)


@pytest.mark.parametrize("kw", [{}, {"network": "medium", "p_trans": 0.5}])
def test_conformance(kw: dict) -> None:
    from famsec_core.testing import check_solver

    check_solver(ValueIterationSolver(), create("task", "vip-escort", **kw))
