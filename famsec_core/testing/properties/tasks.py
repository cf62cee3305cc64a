"""Contract properties of every task, and the task suite.

Over generated rng seeds: the same seed gives the same random-action rollout
(determinism per seed); ``step`` follows the sampling convention against the tabular
export on the states a rollout visits (one ``rng.random()`` per step, inverse CDF over the
row in stored order; tasks without an export skip it); and every episode ends with one
of the declared ``outcomes`` (tasks that declare none skip it).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from ...components import Task
from ..problems import component_name
from ..task_checks import random_rollouts, same_traces
from .core import Property, PropertySkipped, SuiteReport, run_suite

__all__ = ["task_properties", "task_suite", "check_task_properties"]

_SEEDS = st.integers(0, 2**63 - 1)


def task_properties(task: Task, *, steps: int = 50) -> list[Property]:
    """The contract properties of ``task``; rollouts last at most ``steps`` steps."""
    horizon = min(task.max_steps, steps)

    def determinism(seed: int) -> None:
        a = random_rollouts(task, seed, horizon, 1)
        assert same_traces(a, random_rollouts(task, seed, horizon, 1)), \
            f"two rollouts with rng seed {seed} differ"

    def convention() -> st.SearchStrategy:
        if task.tabular() is None:
            raise PropertySkipped("no tabular export")
        return st.tuples(_SEEDS, st.integers(0, horizon - 1), st.integers(0, 2**32 - 1))

    def sampling(example: tuple[int, int, int]) -> None:
        seed, k, draw = example
        mdp = task.tabular()
        assert mdp is not None
        (trace,) = random_rollouts(task, seed, horizon, 1)
        if not trace:
            return
        s, a = trace[min(k, len(trace) - 1)][:2]
        got, ref = np.random.default_rng(draw), np.random.default_rng(draw)
        s2, r, term = task.step(s, a, got)
        i, r_ref = mdp.sample(mdp.encode(s), a, ref)
        assert s2 == mdp.decode(i) and math.isclose(float(r), r_ref, rel_tol=1e-9,
                                                    abs_tol=1e-9), \
            f"step({s!r}, {a}) with rng seed {draw} gives ({s2!r}, {r!r}); the export's row " \
            f"by the sampling convention gives ({mdp.decode(i)!r}, {r_ref!r})"
        assert bool(term) == bool(mdp.terminal[i]), f"terminal flags differ at {s2!r}"
        assert got.random() == ref.random(), \
            f"step({s!r}, {a}) consumed other than exactly one rng.random() draw"

    def declared() -> st.SearchStrategy:
        if not task.outcomes:
            raise PropertySkipped("the task declares no outcomes")
        return _SEEDS

    def outcomes(seed: int) -> None:
        (trace,) = random_rollouts(task, seed, task.max_steps, 1)
        final = trace[-1][2] if trace else task.initial_state()
        label = task.outcome(final, len(trace))
        assert label in task.outcomes, \
            f"an episode ended {label!r}, not one of the declared {tuple(task.outcomes)!r}"

    return [
        Property("determinism per seed", "the same rng seed gives the same rollout",
                 lambda: _SEEDS, determinism, share=0.25),
        Property("sampling convention", "step samples the export's rows by the convention",
                 convention, sampling, share=0.25),
        Property("declared outcomes", "every episode ends with a declared outcome",
                 declared, outcomes, share=0.1),
    ]


def task_suite(task: Task, *, examples: int | None = None, steps: int = 50) -> SuiteReport:
    """Run the contract properties of ``task``."""
    return run_suite(component_name(task), "task properties",
                     task_properties(task, steps=steps), examples)


def check_task_properties(task: Task, *, examples: int | None = None, steps: int = 50
                          ) -> SuiteReport:
    """:func:`task_suite`, raising ConformanceError naming each failed property."""
    report = task_suite(task, examples=examples, steps=steps)
    report.raise_if_failed()
    return report
