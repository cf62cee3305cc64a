"""Conformance checkers that plugin authors run against their components.

Modelled on Gymnasium's ``check_env``: each checker exercises one component through the
interface famsec relies on and raises a :class:`ConformanceError` listing every problem
it found (not only the first)::

    from famsec_core.testing import check_task, check_solver

    def test_my_task_conforms():
        check_task(MyTask())

    def test_my_solver_conforms():
        check_solver(MySolver(), MyTask())

What is checked:

- every component (:func:`check_component`): a non-empty ``name``, ``summary`` and
  ``version``; declared parameters resolve (defaults valid, ``options`` resolve to
  themselves); ``config()`` is JSON-able, stable, and the same after rebuilding from
  ``options`` and after a pickle round trip;
- :func:`check_task`: property types and ranges; ``step`` returns ``(hashable state, finite
  reward, bool terminal)`` with ``terminal == is_terminal(next_state)``; the same rng seed
  gives the same trajectory (also after pickling); ``outcome`` is a non-empty label;
  features (if any) are finite and stable; the tabular export (if any) passes
  :meth:`TabularMDP.check`, agrees with the task on the initial state, the state
  encoding and the terminal mask, and ``step`` follows the sampling convention on a
  few rows (one ``rng.random()`` draw, inverse CDF over the row in stored order);
- :func:`check_solver`: ``solve`` gives a :class:`Policy` whose actions are integers in
  range; solving twice (and solving with a pickled solver) gives the same episodes;
  ``info`` and ``last_decision`` are JSON-able; ``run_episodes`` (if implemented) returns
  the same episodes as stepping the policy in Python for the same seeds;
- :func:`check_surrogate`: fit / predict / save / load on synthetic data: prediction
  shapes, types and signs, a sensible fit, out-of-domain queries flagged, no pickle in
  the saved files, identical predictions after loading, foreign and tampered files
  refused with a :class:`~famsec_core.errors.FamsecError`;
- :func:`check_factor`: results carry the factor's name and kind, a finite value in the
  kind's range (:data:`~famsec_core.values.FACTOR_RANGES`), a non-empty label, a JSON
  round trip of the :class:`FactorResult`; assessing twice gives the same result; the
  wrong evidence type raises :class:`~famsec_core.errors.EvidenceError`;
- :func:`check_interpreter`: interpretations of known and unknown commands are valid
  and deterministic, and an unknown command does not raise;
- :func:`check_recorder`: a small synthetic trace (graph, episode, histogram, sweep, notes,
  document) is written whole on ``close()`` and not before, bad input and a reused entity
  path are refused with a ``FamsecError``, an aborted recording leaves no file at all.

:func:`example_evidence` builds representative evidence for every built-in evidence
class, so a factor can be checked without hand-made inputs.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import pickle
import tempfile
from collections.abc import Hashable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .components import (
    Component,
    Factor,
    Features,
    Interpreter,
    Policy,
    Solver,
    Surrogate,
    SurrogatePrediction,
    Task,
)
from .errors import EvidenceError, FamsecError, PluginError
from .evidence import (
    Evidence,
    GaussianPredictionEvidence,
    HistoryEvidence,
    HistoryRecord,
    Interpretation,
    InterpretationEvidence,
    OutcomeEvidence,
    SolverQualityEvidence,
    Transition,
    TransitionEvidence,
)
from .params import ParamSpec
from .recorder import Recorder
from .tabular import TabularMDP
from .values import (
    FACTOR_KINDS,
    FACTOR_RANGES,
    EpisodeRecord,
    FactorResult,
    RewardDistribution,
    RewardRange,
    to_jsonable,
)

__all__ = [
    "ConformanceError",
    "check_component",
    "check_task",
    "check_solver",
    "check_surrogate",
    "check_factor",
    "check_interpreter",
    "check_recorder",
    "example_evidence",
    "python_episode",
]


class ConformanceError(AssertionError):
    """A component does not conform to its interface; ``problems`` lists what is wrong."""

    def __init__(self, component: str, problems: Sequence[str]) -> None:
        self.component = component
        self.problems = tuple(problems)
        lines = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{component} fails {len(self.problems)} conformance "
                         f"check{'s' if len(self.problems) != 1 else ''}:\n{lines}")


class _Problems:
    """Collects problems; ``attempt`` turns an unexpected exception into one."""

    def __init__(self, component: str) -> None:
        self.component = component
        self.items: list[str] = []

    def add(self, message: str) -> None:
        self.items.append(message)

    def expect(self, ok: bool, message: str) -> bool:
        if not ok:
            self.add(message)
        return ok

    @contextlib.contextmanager
    def attempt(self, doing: str) -> Iterator[None]:
        try:
            yield
        except ConformanceError as exc:
            self.items.extend(exc.problems)
        except Exception as exc:
            self.add(f"{doing} raised {type(exc).__name__}: {exc}")

    def raise_if_any(self) -> None:
        if self.items:
            raise ConformanceError(self.component, self.items)


def _name(component: Any) -> str:
    label = getattr(component, "label", None)
    return label() if callable(label) else repr(component)


def _is_int(x: object) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def _is_real(x: object) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and \
        not isinstance(x, (bool, np.bool_))


def _is_bool(x: object) -> bool:
    return isinstance(x, (bool, np.bool_))


def _json_ok(value: Any) -> str | None:
    """None if ``value`` serialises to strict JSON (after :func:`to_jsonable`), else why."""
    try:
        json.dumps(to_jsonable(value), allow_nan=False, sort_keys=True)
    except (TypeError, ValueError) as exc:
        return str(exc)
    return None


# --------------------------------------------------------------------------- components

def check_component(component: Component) -> None:
    """Checks every component kind shares: naming, parameters, config(), pickling."""
    problems = _Problems(_name(component))
    _component_checks(component, problems)
    problems.raise_if_any()


def _component_checks(c: Component, p: _Problems, *, rebuild: bool = True) -> None:
    """The shared checks; ``rebuild=False`` leaves out rebuilding and pickling (a recorder
    owns a file, so it is neither rebuilt nor pickled)."""
    if not p.expect(isinstance(c, Component), f"{c!r} is not a famsec Component"):
        return
    cls = type(c)
    for attr in ("name", "summary", "version"):
        value = getattr(cls, attr, None)
        p.expect(isinstance(value, str) and bool(value.strip()),
                 f"class attribute {attr!r} must be a non-empty string; got {value!r}")
    spec = getattr(cls, "params", None)
    if not p.expect(isinstance(spec, ParamSpec), f"'params' must be a ParamSpec; got {spec!r}"):
        return
    for param in spec:
        if param.default is not None:
            with p.attempt(f"validating the default of parameter {param.name!r}"):
                param.validate(param.default, c.label())
    with p.attempt("resolving options"):
        again = spec.resolve(dict(c.options), owner=c.label())
        p.expect(spec.to_json(again) == spec.to_json(c.options),
                 "options do not resolve to themselves")
    with p.attempt("config()"):
        config = c.config()
        for key in ("kind", "name", "version", "params"):
            p.expect(key in config, f"config() lacks {key!r}")
        p.expect(config.get("kind") == c.kind and config.get("name") == c.name,
                 "config() names another kind or name")
        why = _json_ok(config)
        if why is None:
            p.expect(to_jsonable(config) == config, "config() holds non-JSON values "
                     "(numpy numbers, tuples, ...); it must be plain JSON")
        else:
            p.add(f"config() is not JSON-able: {why}")
        p.expect(c.config() == config, "config() differs between two calls")
        p.expect(list(config.get("params", {})) == list(spec.names),
                 "config()['params'] must list every declared parameter in order")
        if not rebuild:
            return
        with p.attempt("rebuilding from options"):
            p.expect(cls(**dict(c.options)).config() == config,
                     "a component rebuilt from its options has another config()")
        with p.attempt("pickling"):
            back = pickle.loads(pickle.dumps(c))
            p.expect(type(back) is cls and back.config() == config,
                     "a pickled and unpickled component has another config()")
    with p.attempt("repr()"):
        repr(c)


# --------------------------------------------------------------------------------- tasks

def _rollout(task: Task, seed: int, steps: int, episodes: int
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
            problem = _step_problem(task, s, a, result)
            if problem is not None:
                raise ConformanceError(_name(task), [problem])
            s2, r, term = result
            trace.append((s, a, s2, r, term))
            s = s2
        out.append(trace)
    return out


def check_task(task: Task, *, seed: int = 0, steps: int = 30, episodes: int = 3,
               rows: int = 8, draws: int = 12) -> None:
    """Check a Task (see the module docstring); raise ConformanceError listing problems.

    ``steps`` and ``episodes`` size the random-action rollouts; ``rows`` state-action rows
    of the tabular export (from visited states) are each compared with ``step`` for
    ``draws`` seeds.
    """
    p = _Problems(_name(task))
    if not p.expect(isinstance(task, Task), f"{task!r} is not a famsec Task"):
        p.raise_if_any()
    _component_checks(task, p)
    with p.attempt("reading n_actions, discount and max_steps"):
        p.expect(_is_int(task.n_actions) and task.n_actions >= 1,
                 f"n_actions must be an integer >= 1; got {task.n_actions!r}")
        p.expect(_is_real(task.discount) and 0.0 < task.discount < 1.0,
                 f"discount must be a number in (0, 1); got {task.discount!r}")
        p.expect(_is_int(task.max_steps) and task.max_steps >= 1,
                 f"max_steps must be an integer >= 1; got {task.max_steps!r}")
    if p.items:
        p.raise_if_any()
    traces: list[list[tuple[Any, int, Any, float, bool]]] = []
    with p.attempt("initial_state() / is_terminal()"):
        s0 = task.initial_state()
        hash(s0)
        p.expect(_is_bool(task.is_terminal(s0)), "is_terminal must return a bool")
        p.expect(task.initial_state() == s0, "initial_state() differs between calls")
    with p.attempt("stepping with random actions"):
        traces = _rollout(task, seed, steps, episodes)
        again = _rollout(task, seed, steps, episodes)
        p.expect(_same_traces(traces, again),
                 f"two rollouts with rng seed {seed} differ: step must draw all its "
                 "randomness from the rng it is given")
        clone = pickle.loads(pickle.dumps(task))
        p.expect(_same_traces(traces, _rollout(clone, seed, steps, episodes)),
                 "a pickled and unpickled task steps differently")
    with p.attempt("outcome()"):
        for trace in traces:
            final = trace[-1][2] if trace else task.initial_state()
            label = task.outcome(final, len(trace))
            if not p.expect(isinstance(label, str) and bool(label),
                            f"outcome() must return a non-empty string; got {label!r}"):
                break
    with p.attempt("features()"):
        _check_features(task, p)
    with p.attempt("tabular()"):
        mdp = task.tabular()
        if mdp is not None:
            _check_tabular(task, mdp, traces, p, seed=seed, rows=rows, draws=draws)
    p.raise_if_any()


def _same_traces(a: Any, b: Any) -> bool:
    if len(a) != len(b):
        return False
    for ta, tb in zip(a, b, strict=True):
        if len(ta) != len(tb):
            return False
        for (s, act, s2, r, t), (s_, act_, s2_, r_, t_) in zip(ta, tb, strict=True):
            if not (s == s_ and act == act_ and s2 == s2_ and r == r_ and bool(t) == bool(t_)):
                return False
    return True


def _step_problem(task: Task, s: Any, a: int, out: Any) -> str | None:
    """What is wrong with ``out = task.step(s, a, rng)``, or None."""
    where = f"step({s!r}, {a})"
    if not (isinstance(out, tuple) and len(out) == 3):
        return f"{where} returned {out!r}; expected a tuple (next_state, reward, terminal)"
    s2, r, term = out
    try:
        hash(s2)
    except TypeError:
        return f"{where} returned an unhashable next state {s2!r}"
    if not _is_real(r) or not math.isfinite(float(r)):
        return f"{where} returned reward {r!r}; expected a finite number"
    if not _is_bool(term):
        return f"{where} returned terminal {term!r}; expected a bool"
    if bool(term) != bool(task.is_terminal(s2)):
        return (f"{where} returned terminal={term!r} but is_terminal({s2!r}) is "
                f"{task.is_terminal(s2)!r}")
    return None


def _check_features(task: Task, p: _Problems) -> None:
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


def _check_tabular(task: Task, mdp: Any, traces: Any, p: _Problems, *, seed: int, rows: int,
                   draws: int) -> None:
    if not p.expect(isinstance(mdp, TabularMDP), f"tabular() must return a TabularMDP or "
                    f"None; got {type(mdp).__name__}"):
        return
    try:
        mdp.check()
    except FamsecError as exc:
        p.add(f"tabular export fails TabularMDP.check(): {exc}")
        return
    p.expect(mdp.n_actions == task.n_actions,
             f"tabular n_actions {mdp.n_actions} != task n_actions {task.n_actions}")
    p.expect(math.isclose(mdp.discount, task.discount),
             f"tabular discount {mdp.discount} != task discount {task.discount}")
    s0 = task.initial_state()
    p.expect(mdp.decode(mdp.initial_state) == s0,
             f"tabular initial state decodes to {mdp.decode(mdp.initial_state)!r}, "
             f"task starts at {s0!r}")
    p.expect(mdp.encode(s0) == mdp.initial_state,
             f"encode(initial state) = {mdp.encode(s0)!r}; expected {mdp.initial_state}")
    for i in np.unique(np.linspace(0, mdp.n_states - 1, min(mdp.n_states, 64)).astype(int)):
        state = mdp.decode(int(i))
        if not p.expect(mdp.encode(state) == i, f"encode(decode({i})) = "
                        f"{mdp.encode(state)!r}; expected {i}"):
            break
        if not p.expect(bool(mdp.terminal[i]) == bool(task.is_terminal(state)),
                        f"tabular terminal[{i}] = {bool(mdp.terminal[i])} but "
                        f"is_terminal({state!r}) = {task.is_terminal(state)!r}"):
            break
    # The sampling convention, on rows of visited non-terminal states.
    pairs: list[tuple[Hashable, int]] = []
    seen: set[tuple[int, int]] = set()
    for trace in traces:
        for k, (s, *_rest) in enumerate(trace):
            a = k % task.n_actions
            key = (mdp.encode(s), a)
            if key not in seen:
                seen.add(key)
                pairs.append((s, a))
    for s, a in pairs[:rows]:
        for d in range(draws):
            got_rng = np.random.default_rng([seed, 2, d])
            ref_rng = np.random.default_rng([seed, 2, d])
            s2, r, term = task.step(s, a, got_rng)
            i, r_ref = mdp.sample(mdp.encode(s), a, ref_rng)
            s2_ref = mdp.decode(i)
            if s2 != s2_ref or not math.isclose(float(r), r_ref, rel_tol=1e-9, abs_tol=1e-9) \
                    or bool(term) != bool(mdp.terminal[i]):
                p.add(f"step({s!r}, {a}) with rng seed [{seed}, 2, {d}] gives "
                      f"({s2!r}, {r!r}, {term!r}); the tabular row sampled by the convention "
                      f"(one rng.random(), inverse CDF in stored order) gives "
                      f"({s2_ref!r}, {r_ref!r}, {bool(mdp.terminal[i])!r})")
                return
            if got_rng.random() != ref_rng.random():
                p.add(f"step({s!r}, {a}) consumed other than exactly one rng.random() draw; "
                      "the sampling convention is one draw per step")
                return


# ------------------------------------------------------------------------------- solvers

class _CheckedPolicy(Policy):
    """Delegates to a policy and refuses actions that are not integers in range."""

    def __init__(self, policy: Policy, task: Task) -> None:
        self._policy, self._task = policy, task

    def act(self, state: Any, rng: np.random.Generator) -> int:
        a = self._policy.act(state, rng)
        if not _is_int(a) or not 0 <= int(a) < self._task.n_actions:
            raise ConformanceError(_name(self._policy), [
                f"act({state!r}) returned {a!r}; expected an integer in "
                f"[0, {self._task.n_actions})"])
        return int(a)

    def reset(self) -> None:
        self._policy.reset()

    def last_decision(self) -> Mapping[str, Any] | None:
        return self._policy.last_decision()

    def info(self) -> Mapping[str, Any]:
        return self._policy.info()


def python_episode(task: Task, policy: Policy, seed_seq: np.random.SeedSequence, index: int,
                   max_steps: int, record: bool = False) -> EpisodeRecord:
    """One episode stepped in Python by the engine (:func:`famsec_core.engine.run_episode`).

    ``rng = default_rng(seed_seq)``; ``policy.reset()``; per step the policy decides
    (``policy.act(s, rng)``), then the task steps (``task.step(s, a, rng)``). An action
    that is not an integer in ``[0, n_actions)`` raises :class:`ConformanceError`.
    """
    from .engine import run_episode

    try:
        return run_episode(task, _CheckedPolicy(policy, task), seed_seq, index, max_steps,
                           record)
    except PluginError as exc:  # the engine wraps what the checked policy raises
        if isinstance(exc.__cause__, ConformanceError):
            raise exc.__cause__ from None
        raise


def _episodes(task: Task, policy: Policy, seeds: Sequence[np.random.SeedSequence],
              max_steps: int, record: bool) -> list[EpisodeRecord]:
    return [python_episode(task, policy, ss, i, max_steps, record) for i, ss in enumerate(seeds)]


def _same_episode(a: EpisodeRecord, b: EpisodeRecord, actions: bool) -> str | None:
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
    return None


def check_solver(solver: Solver, task: Task, *, seed: int = 0, episodes: int = 3,
                 max_steps: int | None = None) -> None:
    """Check a Solver on ``task`` (see the module docstring); raise ConformanceError.

    Episodes run for at most ``max_steps`` steps (default: the task's limit, capped at
    25, to keep the check fast; truncation is the same on every path).
    """
    p = _Problems(f"{_name(solver)} on {_name(task)}")
    if not p.expect(isinstance(solver, Solver), f"{solver!r} is not a famsec Solver"):
        p.raise_if_any()
    _component_checks(solver, p)
    steps = min(task.max_steps, 25) if max_steps is None else max_steps
    seeds = np.random.SeedSequence(seed).spawn(episodes)
    supported = solver.supports(task)
    if not p.expect(_is_bool(supported), f"supports() must return a bool; got {supported!r}"):
        p.raise_if_any()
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
    reference: list[EpisodeRecord] = []
    with p.attempt("solve() and stepping the policy"):
        reference = _reference_episodes(solver, task, seed, seeds, steps, p)
    if reference:
        with p.attempt("solving again with the same seed"):
            again = _episodes(task, solver.solve(task, seed), seeds, steps, record=True)
            _compare(reference, again, "solving twice with the same seed", p)
        with p.attempt("solving with a pickled solver"):
            clone = pickle.loads(pickle.dumps(solver))
            again = _episodes(task, clone.solve(task, seed), seeds, steps, record=True)
            _compare(reference, again, "a pickled solver", p)
        with p.attempt("run_episodes()"):
            for record in (False, True):
                batch = solver.run_episodes(task, seeds, steps, record)
                if batch is None:
                    break
                _check_batch(reference, batch, record, p)
    p.raise_if_any()


def _reference_episodes(solver: Solver, task: Task, seed: int,
                        seeds: Sequence[np.random.SeedSequence], steps: int, p: _Problems
                        ) -> list[EpisodeRecord]:
    policy = solver.solve(task, seed)
    if not p.expect(isinstance(policy, Policy), f"solve() must return a Policy; got "
                    f"{type(policy).__name__}"):
        return []
    reference = _episodes(task, policy, seeds, steps, record=True)
    for ep in reference:
        for d in ep.decisions or ():
            if not p.expect(isinstance(d, Mapping), f"last_decision() must return a mapping "
                            f"or None; got {d!r}"):
                break
            why = _json_ok(d)
            if why is not None:
                p.add(f"last_decision() is not JSON-able: {why}")
                break
    info = policy.info()
    if p.expect(isinstance(info, Mapping), f"info() must return a mapping; got {info!r}"):
        why = _json_ok(info)
        p.expect(why is None, f"info() is not JSON-able: {why}")
    return reference


def _compare(ref: Sequence[EpisodeRecord], got: Sequence[EpisodeRecord], what: str,
             p: _Problems) -> None:
    for a, b in zip(ref, got, strict=True):
        diff = _same_episode(a, b, actions=True)
        if diff is not None:
            p.add(f"{what} gives another episode {a.index}: {diff}")
            return


def _check_batch(ref: Sequence[EpisodeRecord], batch: Any, record: bool, p: _Problems) -> None:
    where = f"run_episodes(record={record})"
    if not p.expect(isinstance(batch, Sequence) and len(batch) == len(ref),
                    f"{where} must return one EpisodeRecord per seed (or None); got "
                    f"{type(batch).__name__} of length "
                    f"{len(batch) if hasattr(batch, '__len__') else '?'}"):
        return
    for i, (a, b) in enumerate(zip(ref, batch, strict=True)):
        if not p.expect(isinstance(b, EpisodeRecord), f"{where}[{i}] is not an EpisodeRecord"):
            return
        if not p.expect(b.index == i, f"{where}[{i}] has index {b.index}; expected {i}"):
            return
        diff = _same_episode(a, b, actions=record)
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


# ---------------------------------------------------------------------------- surrogates

def _synthetic(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, 1.0, size=(n, 2))
    mean = 100.0 * X[:, 0] - 50.0 * X[:, 1] + 10.0
    std = 5.0 + 20.0 * X[:, 0] * X[:, 1]
    return X, mean, std


@contextlib.contextmanager
def _pickle_forbidden() -> Iterator[None]:
    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("Surrogate.load used pickle")

    saved = {n: getattr(pickle, n) for n in ("load", "loads", "Unpickler")}
    try:
        for n in saved:
            setattr(pickle, n, refuse)
        yield
    finally:
        for n, fn in saved.items():
            setattr(pickle, n, fn)


def _looks_pickled(path: Path) -> bool:
    head = path.read_bytes()[:2]
    return len(head) == 2 and head[0] == 0x80 and 2 <= head[1] <= 5


def check_surrogate(surrogate_cls: type[Surrogate], *, params: Mapping[str, Any] | None = None,
                    n: int = 40, seed: int = 0, metadata: Mapping[str, Any] | None = None,
                    min_r2: float = 0.5) -> None:
    """Check a Surrogate class by fitting synthetic data; raise ConformanceError.

    The data: ``n`` tasks with two features ``a``, ``b`` uniform in [0, 1]; mean
    ``100 a - 50 b + 10`` and std ``5 + 20 a b``. The fitted mean must reach an R^2 of
    ``min_r2`` on the training points.
    """
    label = f"surrogate {getattr(surrogate_cls, 'name', surrogate_cls.__name__)!r}"
    p = _Problems(label)
    if not p.expect(isinstance(surrogate_cls, type) and issubclass(surrogate_cls, Surrogate),
                    f"{surrogate_cls!r} is not a Surrogate subclass"):
        p.raise_if_any()
    kwargs = dict(params or {})
    X, mean, std = _synthetic(n, seed)
    names = ("a", "b")
    far = np.array([[10.0, -10.0]])
    with p.attempt("constructing"):
        model = surrogate_cls(**kwargs)
        _component_checks(model, p)
    if p.items:
        p.raise_if_any()
    with p.attempt("predict() before fit()"):
        try:
            surrogate_cls(**kwargs).predict(X[:2])
        except FamsecError:
            pass
        else:
            p.add("predict() before fit() must raise a FamsecError")
    fitted: Surrogate | None = None
    with p.attempt("fit()"):
        fitted = model.fit(X, mean, std, names, metadata)
        if not p.expect(isinstance(fitted, Surrogate), f"fit() must return the fitted "
                        f"Surrogate; got {type(fitted).__name__}"):
            fitted = None
    if fitted is None:
        p.raise_if_any()
    assert fitted is not None
    query = np.vstack([X[:5], far])
    pred: SurrogatePrediction | None = None
    with p.attempt("predict()"):
        pred = fitted.predict(query)
        _check_prediction(pred, len(query), p)
        train = fitted.predict(X)
        ss = float(np.sum((mean - mean.mean()) ** 2))
        r2 = 1.0 - float(np.sum((np.asarray(train.mean) - mean) ** 2)) / ss
        p.expect(r2 >= min_r2, f"fitted mean reaches R^2 = {r2:.3f} on its own training data "
                 f"(a linear function); expected >= {min_r2}")
        inside = float(np.mean(train.in_domain))
        p.expect(inside >= 0.5, f"only {inside:.0%} of the training points count as in "
                 "domain; expected at least half")
        p.expect(not bool(pred.in_domain[-1]), f"the query {far.tolist()[0]} far outside the "
                 "training domain is not flagged (in_domain must be False there)")
    with tempfile.TemporaryDirectory(prefix="famsec-check-") as tmp:
        path = os.path.join(tmp, "surrogate.json")
        with p.attempt("save() and load()"):
            fitted.save(path)
            written = [f for f in Path(tmp).rglob("*") if f.is_file()]
            p.expect(bool(written), "save() wrote no file")
            for f in written:
                p.expect(not _looks_pickled(f), f"save() wrote a pickle ({f.name}); surrogates "
                         "must save without pickle")
            with _pickle_forbidden():
                loaded = surrogate_cls.load(path)
            p.expect(isinstance(loaded, surrogate_cls), f"load() returned "
                     f"{type(loaded).__name__}; expected {surrogate_cls.__name__}")
            if pred is not None:
                again = loaded.predict(query)
                for field in ("mean", "std", "mean_sd", "std_sd"):
                    a, b = getattr(pred, field), getattr(again, field)
                    p.expect(np.allclose(a, b, rtol=1e-9, atol=1e-12),
                             f"{field} after save/load differs: {b} vs {a}")
                p.expect(np.array_equal(pred.in_domain, again.in_domain),
                         "in_domain after save/load differs")
            _check_refusals(surrogate_cls, Path(path), written, p)
    p.raise_if_any()


def _check_prediction(pred: Any, n: int, p: _Problems) -> None:
    if not p.expect(isinstance(pred, SurrogatePrediction), f"predict() must return a "
                    f"SurrogatePrediction; got {type(pred).__name__}"):
        return
    for field in ("mean", "std", "mean_sd", "std_sd", "in_domain"):
        arr = getattr(pred, field)
        p.expect(arr.shape == (n,), f"prediction {field} has shape {arr.shape}; expected ({n},)")
    for field in ("mean", "std", "mean_sd", "std_sd"):
        arr = getattr(pred, field)
        if not p.expect(bool(np.all(np.isfinite(arr))), f"prediction {field} is not finite"):
            continue
        if field != "mean":
            p.expect(bool(np.all(arr >= 0)), f"prediction {field} has negative entries")
    p.expect(pred.in_domain.dtype == np.bool_, "in_domain must be a bool array")


def _check_refusals(cls: type[Surrogate], path: Path, written: list[Path], p: _Problems) -> None:
    foreign = path.with_name("foreign.json")
    foreign.write_text('{"this is": "not a famsec surrogate"}\n')
    cases: tuple[tuple[Path, str, tuple[type[BaseException], ...]], ...] = (
        (foreign, "a foreign file", (FamsecError,)),
        (path.with_name("missing.json"), "a missing file", (FamsecError, OSError)),
    )
    for bad, what, allowed in cases:
        try:
            cls.load(str(bad))
        except allowed:
            pass
        except Exception as exc:
            p.add(f"load() of {what} must raise a FamsecError; raised {type(exc).__name__}: "
                  f"{exc}")
        else:
            p.add(f"load() of {what} did not refuse it")
    if written == [path]:
        text = path.read_text(encoding="utf-8", errors="replace")
        digits = [i for i, ch in enumerate(text) if ch in "12345678"]
        if digits:
            i = digits[len(digits) // 2]
            tampered = path.with_name("tampered.json")
            tampered.write_text(text[:i] + str(int(text[i]) + 1) + text[i + 1:])
            try:
                cls.load(str(tampered))
            except FamsecError:
                pass
            except Exception as exc:
                p.add(f"load() of a tampered file must raise a FamsecError; raised "
                      f"{type(exc).__name__}: {exc}")
            else:
                p.add("load() accepted a tampered file (one digit changed); check a digest")


# ------------------------------------------------------------------------------- factors

class _ChainModel:
    """A three-state transition model for example x_M evidence."""

    P = np.array([[0.6, 0.3, 0.1], [0.2, 0.5, 0.3], [0.1, 0.2, 0.7]])

    def next_state_distribution(self, state: Hashable, action: int
                                ) -> tuple[Sequence[Hashable], np.ndarray]:
        return (0, 1, 2), self.P[int(state)]  # type: ignore[call-overload]


def example_evidence(evidence_cls: type[Evidence], seed: int = 0) -> list[Evidence]:
    """Representative evidence of a built-in class, including edge cases.

    x_Q: overlapping, identical, point-mass and far-apart distributions; x_O: mixed,
    all-favourable, all-unfavourable and bimodal outcomes; x_M: observations drawn from
    the model and from another one, and Gaussian predictions; x_P: a history of similar
    tasks and an empty history; x_I: a sharp, an ambiguous and an unknown command.
    """
    rng = np.random.default_rng(seed)
    if evidence_cls is SolverQualityEvidence:
        a = RewardDistribution.from_samples(rng.normal(0.0, 1.0, 100))
        b = RewardDistribution.from_samples(rng.normal(0.5, 2.0, 120))
        point = RewardDistribution.from_samples([1.0] * 20)
        bimodal = RewardDistribution.from_samples(
            np.where(rng.random(200) < 0.7, 2000.0, -2000.0) - rng.integers(0, 30, 200) * 100.0)
        far = RewardDistribution.from_samples(rng.normal(-1500.0, 50.0, 80))
        return [
            SolverQualityEvidence(a, b, RewardRange.spanning(a, b)),
            SolverQualityEvidence(a, a, RewardRange.spanning(a)),
            SolverQualityEvidence(point, point, RewardRange(0.0, 2.0)),
            SolverQualityEvidence(point, a, RewardRange.spanning(point, a)),
            SolverQualityEvidence(far, bimodal, RewardRange.spanning(far, bimodal)),
            SolverQualityEvidence(bimodal, far, RewardRange.spanning(far, bimodal)),
        ]
    if evidence_cls is OutcomeEvidence:
        return [OutcomeEvidence(RewardDistribution.from_samples(x)) for x in (
            rng.normal(2.0, 5.0, 150), [10.0], [-10.0], [-5.0, 25.0], [0.0, 0.0],
            np.where(rng.random(250) < 0.6, 2000.0, -2000.0) - 100.0 * rng.integers(0, 20, 250),
        )]
    if evidence_cls is TransitionEvidence:
        model = _ChainModel()
        good, bad = [], []
        s = 0
        for _ in range(60):
            s2 = int(rng.choice(3, p=model.P[s]))
            good.append(Transition(s, 0, s2))
            bad.append(Transition(s, 0, (s + 2) % 3))
            s = s2
        return [TransitionEvidence(good, model), TransitionEvidence(bad, model),
                TransitionEvidence(good[:1], model)]
    if evidence_cls is GaussianPredictionEvidence:
        mu = rng.normal(0.0, 3.0, 50)
        sd = rng.uniform(0.5, 2.0, 50)
        return [GaussianPredictionEvidence(mu + sd * rng.normal(size=50), mu, sd),
                GaussianPredictionEvidence(mu + 5 * sd, mu, sd)]
    if evidence_cls is HistoryEvidence:
        names = ("p_trans", "n_nodes")
        records = [HistoryRecord(names, [pt, 13.0], {"kind": "solver", "name": "mcts"},
                                 rng.normal(100.0 * (pt - 0.5), 50.0, 30), time=float(i))
                   for i, pt in enumerate(np.linspace(0.1, 0.9, 9))]
        return [HistoryEvidence(records, names, [0.45, 13.0]),
                HistoryEvidence(records, names, [0.95, 45.0]),
                HistoryEvidence((), names, [0.5, 13.0])]
    if evidence_cls is InterpretationEvidence:
        profiles = ("aggressive", "cautious")
        return [InterpretationEvidence(Interpretation(c, profiles, p, known=k)) for c, p, k in (
            ("race to the exit", [0.95, 0.05], True),
            ("get there somehow", [0.5, 0.5], True),
            ("xyzzy plugh", [0.5, 0.5], False),
        )]
    raise TypeError(f"no example evidence for {evidence_cls.__name__}; pass evidence= "
                    "explicitly")


class _OtherEvidence(Evidence):
    """Evidence of no factor's type, to check that assess() refuses it."""


def check_factor(factor: Factor, evidence: Evidence | Iterable[Evidence] | None = None) -> None:
    """Check a Factor on ``evidence`` (default: :func:`example_evidence` of its evidence
    class); raise ConformanceError listing problems."""
    p = _Problems(_name(factor))
    if not p.expect(isinstance(factor, Factor), f"{factor!r} is not a famsec Factor"):
        p.raise_if_any()
    _component_checks(factor, p)
    kind = getattr(factor, "factor_kind", None)
    ev_cls = getattr(factor, "evidence", None)
    p.expect(kind in FACTOR_KINDS, f"factor_kind {kind!r} is not one of {FACTOR_KINDS}")
    p.expect(isinstance(ev_cls, type) and issubclass(ev_cls, Evidence),
             f"'evidence' must be an Evidence subclass; got {ev_cls!r}")
    if p.items:
        p.raise_if_any()
    if evidence is None:
        cases: list[Evidence] = example_evidence(ev_cls)
    elif isinstance(evidence, Evidence):
        cases = [evidence]
    else:
        cases = list(evidence)
    for i, ev in enumerate(cases):
        with p.attempt(f"assess(evidence #{i})"):
            _check_result(factor, ev, f"evidence #{i} ({type(ev).__name__})", p)
    try:
        factor.assess(_OtherEvidence())
    except EvidenceError:
        pass
    except Exception as exc:
        p.add(f"assess() of the wrong evidence type must raise EvidenceError; raised "
              f"{type(exc).__name__}: {exc}")
    else:
        p.add("assess() accepted evidence of the wrong type")
    p.raise_if_any()


def _check_result(factor: Factor, ev: Evidence, where: str, p: _Problems) -> None:
    if not p.expect(isinstance(ev, factor.evidence), f"{where} is not {factor.evidence.__name__}"):
        return
    result = factor.assess(ev)
    if not p.expect(isinstance(result, FactorResult), f"{where}: assess() must return a "
                    f"FactorResult; got {type(result).__name__}"):
        return
    p.expect(result.factor == factor.name, f"{where}: result.factor {result.factor!r} is not "
             f"the factor's name {factor.name!r}")
    p.expect(result.kind == factor.factor_kind, f"{where}: result.kind {result.kind!r} is not "
             f"{factor.factor_kind!r}")
    rng = FACTOR_RANGES[factor.factor_kind]
    p.expect(_is_real(result.value) and result.value in rng,
             f"{where}: value {result.value!r} is not a finite number in {rng}")
    p.expect(isinstance(result.label, str) and bool(result.label.strip()),
             f"{where}: label must be a non-empty string; got {result.label!r}")
    if result.interval is not None:
        iv = result.interval
        closed = type(rng)(rng.low, rng.high)
        p.expect(iv.low in closed and iv.high in closed and iv.low <= iv.high,
                 f"{where}: interval [{iv.low}, {iv.high}] is not an interval within {closed}")
    data = result.to_json()
    try:
        text = json.dumps(data, allow_nan=False)
    except (TypeError, ValueError) as exc:
        p.add(f"{where}: FactorResult.to_json() is not strict JSON: {exc}")
        return
    back = FactorResult.from_json(json.loads(text))
    p.expect(back.to_json() == data, f"{where}: the FactorResult does not survive a JSON "
             "round trip")
    p.expect((back.factor, back.kind, back.value, back.label) ==
             (result.factor, result.kind, result.value, result.label),
             f"{where}: factor, kind, value or label change in a JSON round trip")
    p.expect(factor.assess(ev).to_json() == data,
             f"{where}: assessing the same evidence twice gives different results")


# --------------------------------------------------------------------------- interpreters

def check_interpreter(interpreter: Interpreter, commands: Sequence[str] = ()) -> None:
    """Check an Interpreter on ``commands`` plus a gibberish one; raise ConformanceError."""
    p = _Problems(_name(interpreter))
    if not p.expect(isinstance(interpreter, Interpreter), f"{interpreter!r} is not a famsec "
                    "Interpreter"):
        p.raise_if_any()
    _component_checks(interpreter, p)
    for command in (*commands, "xyzzy plugh frobnicate"):
        with p.attempt(f"interpret({command!r})"):
            out = interpreter.interpret(command)
            if not p.expect(isinstance(out, Interpretation), f"interpret({command!r}) must "
                            f"return an Interpretation; got {type(out).__name__}"):
                continue
            p.expect(out.command == command, f"interpret({command!r}).command is "
                     f"{out.command!r}")
            p.expect(_is_bool(out.known), f"interpret({command!r}).known must be a bool")
            p.expect(len(out.profiles) >= 1, f"interpret({command!r}) lists no profiles")
            again = interpreter.interpret(command)
            p.expect(again.profiles == out.profiles and
                     np.array_equal(again.probabilities, out.probabilities),
                     f"interpret({command!r}) differs between two calls")
            why = _json_ok(out.task_spec)
            p.expect(why is None, f"interpret({command!r}).task_spec is not JSON-able: {why}")
    p.raise_if_any()


# ------------------------------------------------------------------------------ recorders

def _trace_episode() -> EpisodeRecord:
    """Two steps on the path 1 - 2 - 3, with decisions (root Q values and visits)."""
    return EpisodeRecord(index=0, reward=9.0, discounted_return=-1.0 + 0.9 * 10.0, steps=2,
                         outcome="exit", states=((1, 3), (2, 3), (3, 3)), actions=(1, 1),
                         rewards=(-1.0, 10.0),
                         decisions=({"q": [0.5, 2.0], "n": [3, 7]},
                                    {"q": [1.0, 9.0], "n": [1, 9]}))


#: What :func:`_record_trace` logs.
_TRACE_ENTITIES = ("network", "episodes/ep0", "histograms/h", "sweeps/x_q", "notes", "config")


def _record_trace(rec: Recorder) -> None:
    nodes, edges = [1, 2, 3], [(1, 2), (2, 3)]
    positions: dict[Hashable, Sequence[float]] = {1: (0.0, 0.0), 2: (1.0, 0.0),
                                                 3: (2.0, 1.0)}
    rec.log_graph("network", nodes, edges, positions, colors={3: (0, 170, 0)})
    rec.log_episode("episodes/ep0", _trace_episode(), positions,
                    lambda s: {"agent": s[0], "other": s[1]}, graph="network")
    rec.log_histogram("histograms/h", RewardDistribution.from_samples([1.0, 2.0, 2.5, 4.0]),
                      bins=3)
    rec.log_sweep("sweeps/x_q", [1, 2, 3], [0.5, float("nan"), 1.2], "x_Q")
    rec.log_text("notes", "first note")
    rec.log_text("notes", "second note")
    rec.log_document("config", "# a run\n\nits settings")


def check_recorder(recorder_cls: type[Recorder], *,
                   params: Mapping[str, Any] | None = None) -> None:
    """Check a Recorder class by recording a small synthetic trace; raise ConformanceError.

    ``params`` are passed besides ``path`` (a file in a fresh temporary folder, named with
    the class's ``suffix``). A recorder that is switched off in this environment
    (``enabled`` False) is checked for writing nothing.
    """
    label = f"recorder {getattr(recorder_cls, 'name', recorder_cls.__name__)!r}"
    p = _Problems(label)
    if not p.expect(isinstance(recorder_cls, type) and issubclass(recorder_cls, Recorder),
                    f"{recorder_cls!r} is not a Recorder subclass"):
        p.raise_if_any()
    kwargs = dict(params or {})
    with tempfile.TemporaryDirectory(prefix="famsec-check-") as tmp:
        folder = Path(tmp)
        target = folder / f"trace{recorder_cls.suffix or '.trace'}"
        with p.attempt("checking paths"):
            p.expect(recorder_cls.check_path(target) == target.absolute(),
                     "check_path() must return the absolute path")
            for bad in (folder, folder / "missing" / target.name):
                try:
                    recorder_cls.check_path(bad)
                except FamsecError:
                    pass
                else:
                    p.add(f"check_path({str(bad)!r}) must raise a FamsecError")
        with p.attempt("recording a trace"):
            rec = recorder_cls(target, **kwargs)
            _component_checks(rec, p, rebuild=False)
            _record_trace(rec)
            p.expect(not target.exists(), "the recording exists before close(); it must "
                     "appear whole, on close()")
            for doing, call in (
                    ("a second graph on a used entity path",
                     lambda: rec.log_graph("network", [1], [], {1: (0.0, 0.0)})),
                    ("a histogram of a summary-only distribution",
                     lambda: rec.log_histogram("histograms/summary",
                                               RewardDistribution.gaussian(0.0, 1.0))),
                    ("a sweep with more x than y values",
                     lambda: rec.log_sweep("sweeps/bad", [1, 2], [1.0], "bad"))):
                try:
                    call()
                except FamsecError:
                    pass
                else:
                    p.add(f"{doing} must raise a FamsecError")
            rec.close()
            rec.close()  # a second close is a no-op
            if rec.enabled:
                p.expect(target.is_file() and target.stat().st_size > 0,
                         "close() wrote no recording (or an empty one)")
                held = recorder_cls.entities(target)
                for entity in _TRACE_ENTITIES:
                    p.expect(any(e.strip("/") == entity or e.strip("/").startswith(entity + "/")
                                 for e in held),
                             f"entities() of the recording lacks {entity!r}: {list(held)}")
            else:
                p.expect(not target.exists(), "a recorder that is switched off wrote a file")
            left = sorted(f.name for f in folder.iterdir() if f != target)
            p.expect(not left, f"close() left other files behind: {left}")
            try:
                rec.log_text("notes", "after close")
            except Exception:  # any error: logging to a closed recorder must not pass
                pass
            else:
                p.add("logging after close() must raise")
        with p.attempt("aborting a trace"):
            aborted = folder / f"aborted{recorder_cls.suffix or '.trace'}"
            try:
                with recorder_cls(aborted, **kwargs) as rec:
                    _record_trace(rec)
                    raise KeyError("stop")
            except KeyError:
                pass
            left = sorted(f.name for f in folder.iterdir() if f != target)
            p.expect(not left, f"an aborted recording left files behind: {left}")
    p.raise_if_any()
