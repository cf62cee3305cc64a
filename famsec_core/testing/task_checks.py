"""``check_task``: a Task's properties, stepping, determinism, outcomes, features, export."""

from __future__ import annotations

import math
import pickle
from typing import Any

import numpy as np

from ..components import Features, Task
from ..errors import ConformanceError
from .component_checks import component_problems
from .observation_checks import observation_problems
from .problems import Problems, component_name, is_bool, is_int, is_real
from .tabular_checks import tabular_problems

__all__ = ["check_task", "outcomes_problem", "random_rollouts", "same_traces", "step_problem"]


def random_rollouts(task: Task, seed: int, steps: int, episodes: int
                    ) -> list[list[tuple[Any, int, Any, float, bool]]]:
    """Random-action rollouts: per episode, (state, action, next, reward, terminal) steps."""
    env = np.random.default_rng(seed)
    pick = np.random.default_rng([seed, 1])
    out = []
    for _ in range(episodes):
        s = task.initial_state()
        trace = []
        for _ in range(steps):
            if task.is_terminal(s):
                break
            a = int(pick.integers(task.n_actions))
            result = task.step(s, a, env)
            problem = step_problem(task, s, a, result)
            if problem is not None:
                raise ConformanceError(component_name(task), [problem])
            s2, r, term = result
            trace.append((s, a, s2, r, term))
            s = s2
        out.append(trace)
    return out


def check_task(task: Task, *, seed: int = 0, steps: int = 30, episodes: int = 3,
               rows: int = 8, draws: int = 12) -> None:
    """Check a Task; raise ConformanceError listing every problem.

    Checked: what every component shares (:func:`check_component`); property types and
    ranges; ``step`` returns ``(hashable state, finite reward, bool terminal)`` with
    ``terminal == is_terminal(next_state)``; the same rng seed gives the same trajectory
    (also after pickling); ``outcome`` is a non-empty label, one of the declared
    ``outcomes`` when the task declares them; features (if any) are finite and stable;
    the tabular export (if any) passes :meth:`TabularMDP.check`, agrees with the task on
    the initial state, the state encoding and the terminal mask, and ``step`` follows
    the sampling convention on a few rows (one ``rng.random()`` draw, inverse CDF over
    the row in stored order), and ``sample_initial_state`` draws from the export's
    initial distribution by the same convention. A task with ``fully_observed`` False
    also has its observations checked (:func:`observation_problems`): hashable,
    deterministic per rng seed, the same after pickling, and against the export's
    observation model when it has one (the controlled part observed exactly, the sensor
    sampling convention, each sensor's detection frequency within a stated tolerance).

    ``steps`` and ``episodes`` size the random-action rollouts; ``rows`` state-action rows
    of the tabular export (from visited states) are each compared with ``step`` for
    ``draws`` seeds.
    """
    p = Problems(component_name(task))
    if not p.expect(isinstance(task, Task), f"{task!r} is not a famsec Task"):
        p.raise_if_any()
    component_problems(task, p)
    with p.attempt("reading n_actions, discount and max_steps"):
        p.expect(is_int(task.n_actions) and task.n_actions >= 1,
                 f"n_actions must be an integer >= 1; got {task.n_actions!r}")
        p.expect(is_real(task.discount) and 0.0 < task.discount < 1.0,
                 f"discount must be a number in (0, 1); got {task.discount!r}")
        p.expect(is_int(task.max_steps) and task.max_steps >= 1,
                 f"max_steps must be an integer >= 1; got {task.max_steps!r}")
    if p.items:
        p.raise_if_any()
    traces: list[list[tuple[Any, int, Any, float, bool]]] = []
    with p.attempt("initial_state() / is_terminal()"):
        s0 = task.initial_state()
        hash(s0)
        p.expect(is_bool(task.is_terminal(s0)), "is_terminal must return a bool")
        p.expect(task.initial_state() == s0, "initial_state() differs between calls")
    with p.attempt("stepping with random actions"):
        traces = random_rollouts(task, seed, steps, episodes)
        again = random_rollouts(task, seed, steps, episodes)
        p.expect(same_traces(traces, again),
                 f"two rollouts with rng seed {seed} differ: step must draw all its "
                 "randomness from the rng it is given")
        clone = pickle.loads(pickle.dumps(task))
        p.expect(same_traces(traces, random_rollouts(clone, seed, steps, episodes)),
                 "a pickled and unpickled task steps differently")
    with p.attempt("outcome()"):
        declared = outcomes_problem(task)
        if declared is not None:
            p.add(declared)
        for trace in traces:
            final = trace[-1][2] if trace else task.initial_state()
            label = task.outcome(final, len(trace))
            if not p.expect(isinstance(label, str) and bool(label),
                            f"outcome() must return a non-empty string; got {label!r}"):
                break
            if declared is None and task.outcomes and not p.expect(
                    label in task.outcomes, f"outcome() returned {label!r}, which is not "
                    f"one of the declared outcomes {tuple(task.outcomes)!r}"):
                break
    with p.attempt("features()"):
        _check_features(task, p)
    with p.attempt("tabular()"):
        mdp = task.tabular()
        if mdp is not None:
            tabular_problems(task, mdp, traces, p, seed=seed, rows=rows, draws=draws)
    with p.attempt("initial_observation() / observe()"):
        observation_problems(task, traces, p, seed=seed, rows=rows, draws=draws)
    p.raise_if_any()


def outcomes_problem(task: Task) -> str | None:
    """What is wrong with the task's declared ``outcomes``, or None.

    ``outcomes`` is optional (empty: undeclared); declared, it is a tuple of distinct
    non-empty strings, the labels :meth:`Task.outcome` can return.
    """
    declared = getattr(type(task), "outcomes", ())
    if not isinstance(declared, tuple) or not all(isinstance(o, str) and o for o in declared):
        return f"outcomes must be a tuple of non-empty strings; got {declared!r}"
    if len(set(declared)) != len(declared):
        return f"outcomes lists a label twice: {declared!r}"
    return None


def same_traces(a: Any, b: Any) -> bool:
    """Whether two lists of rollouts (:func:`random_rollouts`) are step for step equal."""
    if len(a) != len(b):
        return False
    for ta, tb in zip(a, b, strict=True):
        if len(ta) != len(tb):
            return False
        for (s, act, s2, r, t), (s_, act_, s2_, r_, t_) in zip(ta, tb, strict=True):
            if not (s == s_ and act == act_ and s2 == s2_ and r == r_ and bool(t) == bool(t_)):
                return False
    return True


def step_problem(task: Task, s: Any, a: int, out: Any) -> str | None:
    """What is wrong with ``out = task.step(s, a, rng)``, or None."""
    where = f"step({s!r}, {a})"
    if not (isinstance(out, tuple) and len(out) == 3):
        return f"{where} returned {out!r}; expected a tuple (next_state, reward, terminal)"
    s2, r, term = out
    try:
        hash(s2)
    except TypeError:
        return f"{where} returned an unhashable next state {s2!r}"
    if not is_real(r) or not math.isfinite(float(r)):
        return f"{where} returned reward {r!r}; expected a finite number"
    if not is_bool(term):
        return f"{where} returned terminal {term!r}; expected a bool"
    if bool(term) != bool(task.is_terminal(s2)):
        return (f"{where} returned terminal={term!r} but is_terminal({s2!r}) is "
                f"{task.is_terminal(s2)!r}")
    return None


def _check_features(task: Task, p: Problems) -> None:
    try:
        f = task.features()
    except NotImplementedError:
        return  # features are optional
    if not p.expect(isinstance(f, Features), f"features() must return Features; got {f!r}"):
        return
    p.expect(bool(np.all(np.isfinite(f.values))), f"features hold non-finite values: "
             f"{f.as_dict()}")
    p.expect(task.features() == f, "features() differs between calls")
    p.expect(pickle.loads(pickle.dumps(task)).features() == f,
             "a pickled and unpickled task has other features")
