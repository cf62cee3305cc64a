"""Contract properties of every solver on a task, and the solver suite.

Over generated solve and episode seeds: solving twice with one seed gives the same
episodes (determinism); ``run_episodes``, where the solver has a batch path for the
task, gives the episodes stepping the policy in Python gives (identical episodes on
both paths); a solver and task sent through pickle, as the engine sends them to worker
processes, give the same episodes. A task the solver does not support skips them all.
"""

from __future__ import annotations

import pickle

import numpy as np
from hypothesis import strategies as st

from ...components import Solver, Task
from ..problems import component_name
from ..solver_checks import python_episodes, same_episode
from .core import Property, PropertySkipped, SuiteReport, run_suite

__all__ = ["solver_properties", "solver_suite", "check_solver_properties"]

_SEEDS = st.tuples(st.integers(0, 2**31 - 1), st.integers(0, 2**63 - 1))


def solver_properties(solver: Solver, task: Task, *, episodes: int = 2,
                      max_steps: int = 15) -> list[Property]:
    """The contract properties of ``solver`` on ``task``."""
    steps = min(task.max_steps, max_steps)

    def run(s: Solver, t: Task, seeds: tuple[int, int], record: bool = True) -> list:
        solve_seed, episode_seed = seeds
        spawned = np.random.SeedSequence(episode_seed).spawn(episodes)
        return python_episodes(t, s.solve(t, solve_seed), spawned, steps, record,
                               acts_on=s.acts_on)

    def compare(a: list, b: list, what: str) -> None:
        for x, y in zip(a, b, strict=True):
            diff = same_episode(x, y, actions=True)
            assert diff is None, f"{what}: episode {x.index} differs ({diff})"

    def supported() -> st.SearchStrategy:
        if not solver.supports(task):
            raise PropertySkipped(f"{component_name(solver)} does not support "
                                  f"{component_name(task)}")
        return _SEEDS

    def determinism(seeds: tuple[int, int]) -> None:
        compare(run(solver, task, seeds), run(solver, task, seeds),
                f"solving twice with seeds {seeds}")

    def batch() -> st.SearchStrategy:
        strategy = supported()
        probe = solver.run_episodes(task, np.random.SeedSequence(0).spawn(1), 1, False)
        if probe is None:
            raise PropertySkipped("no batch path for this task (run_episodes returns None)")
        return strategy

    def paths(seeds: tuple[int, int]) -> None:
        spawned = np.random.SeedSequence(seeds[1]).spawn(episodes)
        python = python_episodes(task, solver.solve(task, seeds[0]), spawned, steps, True,
                                 acts_on=solver.acts_on)
        for record in (False, True):
            got = solver.run_episodes(task, spawned, steps, record)
            assert got is not None and len(got) == len(python), \
                f"run_episodes(record={record}) gave {got!r}"
            for x, y in zip(python, got, strict=True):
                diff = same_episode(x, y, actions=record)
                assert diff is None, f"run_episodes(record={record}) episode {x.index} " \
                    f"differs from the Python path with seeds {seeds}: {diff}"

    def pickled(seeds: tuple[int, int]) -> None:
        s2, t2 = pickle.loads(pickle.dumps(solver)), pickle.loads(pickle.dumps(task))
        compare(run(solver, task, seeds), run(s2, t2, seeds),
                f"a pickled solver and task with seeds {seeds}")

    return [
        Property("determinism", "one seed, one set of episodes", supported, determinism,
                 share=0.05),
        Property("batch equals Python", "run_episodes gives the Python path's episodes",
                 batch, paths, share=0.05),
        Property("pickling to workers", "pickled solver and task give the same episodes",
                 supported, pickled, share=0.025),
    ]


def solver_suite(solver: Solver, task: Task, *, examples: int | None = None,
                 episodes: int = 2, max_steps: int = 15) -> SuiteReport:
    """Run the contract properties of ``solver`` on ``task``."""
    return run_suite(f"{component_name(solver)} on {component_name(task)}",
                     "solver properties",
                     solver_properties(solver, task, episodes=episodes, max_steps=max_steps),
                     examples)


def check_solver_properties(solver: Solver, task: Task, *, examples: int | None = None,
                            episodes: int = 2, max_steps: int = 15) -> SuiteReport:
    """:func:`solver_suite`, raising ConformanceError naming each failed property."""
    report = solver_suite(solver, task, examples=examples, episodes=episodes,
                          max_steps=max_steps)
    report.raise_if_failed()
    return report
