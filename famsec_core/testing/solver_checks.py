"""``check_solver``: policies, determinism, pickling, and the batch path against Python's."""

from __future__ import annotations

import math
import pickle
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..components import Policy, Solver, Task, observability_refusal
from ..errors import ConformanceError, FamsecError, PluginError
from ..values import EpisodeRecord, EpisodeTable
from .component_checks import component_problems
from .problems import Problems, component_name, is_bool, is_int, json_problem

__all__ = ["check_solver", "python_episode", "python_episodes", "same_episode"]


class _CheckedPolicy(Policy):
    """Delegates to a policy and refuses actions that are not integers in range."""

    def __init__(self, policy: Policy, task: Task) -> None:
        self._policy, self._task = policy, task

    def act(self, state: Any, rng: np.random.Generator) -> int:
        a = self._policy.act(state, rng)
        if not is_int(a) or not 0 <= int(a) < self._task.n_actions:
            raise ConformanceError(component_name(self._policy), [
                f"act({state!r}) returned {a!r}; expected an integer in "
                f"[0, {self._task.n_actions})"])
        return int(a)

    def reset(self) -> None:
        self._policy.reset()

    def start(self, belief: np.ndarray) -> None:
        self._policy.start(belief)

    def belief(self) -> np.ndarray | None:
        return self._policy.belief()

    def last_decision(self) -> Mapping[str, Any] | None:
        return self._policy.last_decision()

    def info(self) -> Mapping[str, Any]:
        return self._policy.info()


def python_episode(task: Task, policy: Policy, seed_seq: np.random.SeedSequence, index: int,
                   max_steps: int, record: bool = False, *, acts_on: str | None = None
                   ) -> EpisodeRecord:
    """One episode stepped in Python by the engine (:func:`famsec_core.engine.run_episode`).

    The episode's streams are ``episode_streams(seed_seq)``; ``policy.reset()``; the start
    is ``task.sample_initial_state(world)``; per step the policy decides
    (``policy.act(x, policy_stream)``, ``x`` the state, or on a partially observed task
    the observation unless ``acts_on`` is ``"true-state"``: its solver's
    :attr:`~famsec_core.components.Solver.acts_on`), then the task steps (``task.step(s,
    a, environment)``) and a partially observed task observes. An action that is not an
    integer in ``[0, n_actions)`` raises :class:`ConformanceError`.
    """
    from ..engine import run_episode

    try:
        return run_episode(task, _CheckedPolicy(policy, task), seed_seq, index, max_steps,
                           record, acts_on=acts_on)
    except PluginError as exc:  # the engine wraps what the checked policy raises
        if isinstance(exc.__cause__, ConformanceError):
            raise exc.__cause__ from None
        raise


def python_episodes(task: Task, policy: Policy, seeds: Sequence[np.random.SeedSequence],
                    max_steps: int, record: bool, *, acts_on: str | None = None
                    ) -> list[EpisodeRecord]:
    """:func:`python_episode` for each seed, indexed in order."""
    return [python_episode(task, policy, ss, i, max_steps, record, acts_on=acts_on)
            for i, ss in enumerate(seeds)]


def same_episode(a: EpisodeRecord, b: EpisodeRecord, actions: bool) -> str | None:
    """None if ``b`` is the episode ``a`` (steps, outcome, rewards; with ``actions`` also
    the actions and states taken and, where both hold them, the observations and the
    beliefs, within 1e-9), else what differs."""
    if a.steps != b.steps or a.outcome != b.outcome:
        return f"steps/outcome {b.steps}/{b.outcome!r} vs {a.steps}/{a.outcome!r}"
    if not math.isclose(a.reward, b.reward, rel_tol=1e-9, abs_tol=1e-9):
        return f"reward {b.reward!r} vs {a.reward!r}"
    if not math.isclose(a.discounted_return, b.discounted_return, rel_tol=1e-9, abs_tol=1e-9):
        return f"discounted return {b.discounted_return!r} vs {a.discounted_return!r}"
    if actions and a.actions is not None and b.actions is not None and \
            tuple(a.actions) != tuple(b.actions):
        return f"actions {b.actions} vs {a.actions}"
    if actions and a.states is not None and b.states is not None and \
            tuple(a.states) != tuple(b.states):
        return "visited states differ"
    if actions and a.observations is not None and b.observations is not None and \
            tuple(a.observations) != tuple(b.observations):
        return "observations differ"
    if actions and a.beliefs is not None and b.beliefs is not None and not _same_beliefs(
            a.beliefs, b.beliefs):
        return "beliefs differ"
    return None


def _same_beliefs(a: Sequence[Any], b: Sequence[Any]) -> bool:
    if len(a) != len(b):
        return False
    for x, y in zip(a, b, strict=True):
        if (x is None) != (y is None):
            return False
        if x is not None and not (np.shape(x) == np.shape(y)
                                  and np.allclose(x, y, rtol=0.0, atol=1e-9)):
            return False
    return True


def check_solver(solver: Solver, task: Task, *, seed: int = 0, episodes: int = 3,
                 max_steps: int | None = None) -> None:
    """Check a Solver on ``task``; raise ConformanceError listing every problem.

    ``solve`` gives a :class:`Policy` whose actions are integers in range; solving twice
    (and solving with a pickled solver) gives the same episodes; ``info`` and
    ``last_decision`` are JSON-able; ``run_episodes`` (if implemented) returns the same
    episodes as stepping the policy in Python for the same seeds. A task the solver does
    not support (``supports(task)`` is False) is not solved: the check is then only that
    ``solve`` refuses it with a FamsecError, and a correct refusal passes (a solver that
    acts on the state is refused on a partially observed task by the core itself, so
    that pair is skipped). The Python path shows the policy what its solver's
    ``acts_on`` says; on a partially observed task the paths must also agree on the
    recorded observations and, where both record them, the beliefs (within 1e-9).

    Episodes run for at most ``max_steps`` steps (default: the task's limit, capped at
    25, to keep the check fast; truncation is the same on every path).
    """
    p = Problems(f"{component_name(solver)} on {component_name(task)}")
    if not p.expect(isinstance(solver, Solver), f"{solver!r} is not a famsec Solver"):
        p.raise_if_any()
    component_problems(solver, p)
    steps = min(task.max_steps, 25) if max_steps is None else max_steps
    seeds = np.random.SeedSequence(seed).spawn(episodes)
    supported = solver.supports(task)
    if not p.expect(is_bool(supported), f"supports() must return a bool; got {supported!r}"):
        p.raise_if_any()
    if not supported and observability_refusal(solver, task) is not None:
        return  # the core refuses a state solver on a partially observed task itself
    if not supported:
        try:
            solver.solve(task, seed)
        except FamsecError:
            pass
        except Exception as exc:
            p.add(f"solve() on an unsupported task must raise a FamsecError; raised "
                  f"{type(exc).__name__}: {exc}")
        else:
            p.add("supports() is False but solve() did not raise a FamsecError")
        p.raise_if_any()
        return  # a correct refusal: the pair is skipped, as Solver.supports documents
    reference: list[EpisodeRecord] = []
    with p.attempt("solve() and stepping the policy"):
        reference = _reference_episodes(solver, task, seed, seeds, steps, p)
    if reference:
        with p.attempt("solving again with the same seed"):
            again = python_episodes(task, solver.solve(task, seed), seeds, steps, record=True,
                                    acts_on=solver.acts_on)
            _compare(reference, again, "solving twice with the same seed", p)
        with p.attempt("solving with a pickled solver"):
            clone = pickle.loads(pickle.dumps(solver))
            again = python_episodes(task, clone.solve(task, seed), seeds, steps, record=True,
                                    acts_on=solver.acts_on)
            _compare(reference, again, "a pickled solver", p)
        with p.attempt("run_episodes()"):
            for record in (False, True):
                batch = solver.run_episodes(task, seeds, steps, record)
                if batch is None:
                    break
                _check_batch(reference, batch, record, p)
    p.raise_if_any()


def _reference_episodes(solver: Solver, task: Task, seed: int,
                        seeds: Sequence[np.random.SeedSequence], steps: int, p: Problems
                        ) -> list[EpisodeRecord]:
    policy = solver.solve(task, seed)
    if not p.expect(isinstance(policy, Policy), f"solve() must return a Policy; got "
                    f"{type(policy).__name__}"):
        return []
    reference = python_episodes(task, policy, seeds, steps, record=True,
                                acts_on=solver.acts_on)
    for ep in reference:
        for d in ep.decisions or ():
            if not p.expect(isinstance(d, Mapping), f"last_decision() must return a mapping "
                            f"or None; got {d!r}"):
                break
            why = json_problem(d)
            if why is not None:
                p.add(f"last_decision() is not JSON-able: {why}")
                break
    info = policy.info()
    if p.expect(isinstance(info, Mapping), f"info() must return a mapping; got {info!r}"):
        why = json_problem(info)
        p.expect(why is None, f"info() is not JSON-able: {why}")
    return reference


def _compare(ref: Sequence[EpisodeRecord], got: Sequence[EpisodeRecord], what: str,
             p: Problems) -> None:
    for a, b in zip(ref, got, strict=True):
        diff = same_episode(a, b, actions=True)
        if diff is not None:
            p.add(f"{what} gives another episode {a.index}: {diff}")
            return


def _check_batch(ref: Sequence[EpisodeRecord], batch: Any, record: bool, p: Problems) -> None:
    where = f"run_episodes(record={record})"
    if isinstance(batch, EpisodeTable):
        batch = batch.records()
    if not p.expect(isinstance(batch, Sequence) and len(batch) == len(ref),
                    f"{where} must return an EpisodeTable or one EpisodeRecord per seed (or "
                    f"None); got "
                    f"{type(batch).__name__} of length "
                    f"{len(batch) if hasattr(batch, '__len__') else '?'}"):
        return
    for i, (a, b) in enumerate(zip(ref, batch, strict=True)):
        if not p.expect(isinstance(b, EpisodeRecord), f"{where}[{i}] is not an EpisodeRecord"):
            return
        if not p.expect(b.index == i, f"{where}[{i}] has index {b.index}; expected {i}"):
            return
        diff = same_episode(a, b, actions=record)
        if diff is not None:
            p.add(f"{where} episode {i} differs from stepping the policy in Python with the "
                  f"same seed: {diff}")
            return
        if record and not p.expect(b.actions is not None and b.states is not None and
                                   b.rewards is not None,
                                   f"{where} episode {i} lacks per-step records"):
            return
        if (record and b.rewards is not None and a.rewards is not None
                and not np.allclose(a.rewards, b.rewards, rtol=1e-9, atol=1e-9)):
            p.add(f"{where} episode {i}: per-step rewards differ from the Python path")
            return
