"""Contract properties of every task, and the task suite.

Over generated rng seeds: the same seed gives the same random-action rollout
(determinism per seed); ``step`` follows the sampling convention against the tabular
export on the states a rollout visits (one ``rng.random()`` per step, inverse CDF over the
row in stored order; tasks without an export skip it); every episode ends with one
of the declared ``outcomes`` (tasks that declare none skip it); and, for a partially
observed task whose export carries an observation model, ``observe`` after a visited
step draws the model's sensor bits by the sensor sampling convention (one
``rng.random()`` per sensor, ascending) with the controlled part observed as at the
start (other tasks skip it).
"""

from __future__ import annotations

import math
from typing import Any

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

    def observed() -> st.SearchStrategy:
        mdp = task.tabular()
        if task.fully_observed or mdp is None or mdp.observation_model is None:
            raise PropertySkipped("not a partially observed task with an observation model")
        return st.tuples(_SEEDS, st.integers(0, horizon - 1), st.integers(0, 2**32 - 1))

    def observing(example: tuple[int, int, int]) -> None:
        seed, k, draw = example
        mdp = task.tabular()
        assert mdp is not None and mdp.observation_model is not None
        assert mdp.factored is not None
        (trace,) = random_rollouts(task, seed, horizon, 1)
        live = [(s, a, s2) for s, a, s2, _r, term in trace if not term]
        if not live:
            return
        s, a, s2 = live[min(k, len(live) - 1)]
        got, ref = np.random.default_rng(draw), np.random.default_rng(draw)
        o: Any = task.observe(s, a, s2, got)
        j = int(mdp.encode(s2)) % mdp.factored.n_uncontrolled
        want = tuple(int(b) for b in mdp.observation_model.sample(j, ref))
        assert isinstance(o, tuple) and len(o) == 2 and tuple(o[1]) == want, \
            f"observe({s!r}, {a}, {s2!r}) with rng seed {draw} gives {o!r}; the export's " \
            f"observation model by the sensor sampling convention gives bits {want!r}"
        assert got.random() == ref.random(), \
            f"observe({s!r}, {a}, {s2!r}) consumed other than one rng.random() per sensor"
        same = [t for t in trace if mdp.encode(t[0]) // mdp.factored.n_uncontrolled
                == mdp.encode(s2) // mdp.factored.n_uncontrolled]
        if same:
            start: Any = task.initial_observation(same[0][0])
            assert start[0] == o[0], \
                f"the controlled part of {same[0][0]!r} is observed as {start[0]!r} at the " \
                f"start and as {o[0]!r} after a step into {s2!r}"

    return [
        Property("determinism per seed", "the same rng seed gives the same rollout",
                 lambda: _SEEDS, determinism, share=0.25),
        Property("sampling convention", "step samples the export's rows by the convention",
                 convention, sampling, share=0.25),
        Property("declared outcomes", "every episode ends with a declared outcome",
                 declared, outcomes, share=0.1),
        Property("observation convention", "observe draws the export's sensor bits by the "
                 "convention, the controlled part observed exactly", observed, observing,
                 share=0.25),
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
