"""The component interfaces: Task, Solver -> Policy, Surrogate, Factor, Interpreter.

(The recorder kind, ``Recorder``, has its own module: :mod:`famsec_core.recorder`.)

Each is an ``abc.ABC``, so a subclass that misses a method fails when constructed. All
share :class:`Component`: a ``name``, a one-line ``summary`` and a declared
:class:`~famsec_core.params.ParamSpec`; the constructor validates keyword parameters
against it, and :meth:`Component.config` gives the canonical configuration that keys
cached results.
"""

from __future__ import annotations

import abc
import functools
from collections.abc import Hashable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import attrs
import numpy as np

from .converters import str_tuple
from .params import ParamSpec
from .values import (
    FACTOR_KINDS,
    EpisodeRecord,
    EpisodeTable,
    FactorResult,
    RewardDistribution,
    SurrogateEstimate,
    frozen_array,
)

if TYPE_CHECKING:
    from .evidence import Evidence, Interpretation
    from .tabular import TabularMDP

__all__ = [
    "COMPONENT_KINDS",
    "Component",
    "Features",
    "Task",
    "Policy",
    "Solver",
    "SurrogatePrediction",
    "Surrogate",
    "Factor",
    "Interpreter",
    "ACTS_ON",
    "observability_refusal",
    "require_support",
    "support_refusal",
]

#: Component kinds, each with its own registration hook ``famsec_register_<kind>s``.
COMPONENT_KINDS = ("task", "solver", "surrogate", "factor", "interpreter", "recorder")

State = Hashable
Observation = Hashable

#: What a solver's policies act on (:attr:`Solver.acts_on`).
ACTS_ON = ("state", "observation", "true-state")


class Component(abc.ABC):
    """Base of every pluggable component.

    Subclasses set ``name`` (unique within their kind), ``summary`` and ``params``.
    ``Component(**values)`` validates the values (unknown names, types and ranges) and
    stores the resolved mapping, defaults filled in, as ``self.options``.
    """

    kind: ClassVar[str]
    name: ClassVar[str]
    summary: ClassVar[str] = ""
    params: ClassVar[ParamSpec] = ParamSpec()
    #: Bumped by a component's author whenever its results change for the same
    #: parameters; part of every cache key.
    version: ClassVar[str] = "1"

    def __init__(self, **values: Any) -> None:
        self.options: Mapping[str, Any] = self.params.resolve(values, owner=self.label())

    @classmethod
    def label(cls) -> str:
        return f"{cls.kind} {getattr(cls, 'name', cls.__name__)!r}"

    @classmethod
    def describe(cls) -> str:
        """A Markdown section for the docs: name, summary and the parameter table."""
        head = f"### {cls.kind} `{cls.name}`\n\n{cls.summary}\n\n"
        return head + (cls.params.markdown() if len(cls.params) else "No parameters.")

    def config(self) -> dict[str, Any]:
        """Canonical JSON-able configuration: kind, name, version and parameters."""
        return {"kind": self.kind, "name": self.name, "version": self.version,
                "params": self.params.to_json(self.options)}

    def __reduce__(self) -> tuple[Any, ...]:
        # A component is rebuilt from its options, so it pickles to worker processes.
        return (_rebuild, (type(self), dict(self.options)))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.to_json(self.options).items())
        return f"{type(self).__name__}({args})"


def _rebuild(cls: type[Component], options: dict[str, Any]) -> Component:
    return cls(**options)


@attrs.frozen
class Features:
    """A task's feature vector with one name per entry (surrogate inputs)."""

    names: tuple[str, ...] = attrs.field(converter=str_tuple)
    values: np.ndarray = attrs.field(converter=frozen_array,
                                     eq=attrs.cmp_using(eq=np.array_equal))

    def __attrs_post_init__(self) -> None:
        if self.values.ndim != 1 or len(self.names) != self.values.shape[0]:
            raise ValueError(f"{len(self.names)} feature names for values of shape "
                             f"{self.values.shape}")
        dupes = sorted({n for n in self.names if self.names.count(n) > 1})
        if dupes:
            raise ValueError(f"feature names must be unique; repeated: {', '.join(dupes)}")
        if not all(isinstance(n, str) and n for n in self.names):
            raise ValueError("feature names must be non-empty strings")

    def as_dict(self) -> dict[str, float]:
        return dict(zip(self.names, self.values.tolist(), strict=True))


class Task(Component):
    """A sequential decision problem with a fixed action set ``0 .. n_actions - 1``.

    Implement :meth:`initial_state`, :meth:`step`, :meth:`is_terminal` and the
    properties ``n_actions``, ``discount`` and ``max_steps``. Override :meth:`tabular`
    to export a finite MDP for compiled solvers, :meth:`features` for surrogates, and
    :meth:`outcome` to label how an episode ended.

    Randomness: each episode has three generators (:func:`famsec_core.seeding.episode_streams`).
    ``step`` receives the *environment* stream: drawing a transition with a single
    ``rng.random()`` and inverse CDF over the row order of the tabular export (see
    :mod:`famsec_core.tabular`) lets generic and compiled solver paths give identical
    trajectories, and lets two solvers run with the same seed face the same draws.
    :meth:`sample_initial_state` receives the *world* stream.

    Partial observability: a task whose agent does not see the whole state sets
    ``fully_observed = False`` and overrides :meth:`initial_observation` and
    :meth:`observe` (what the agent observes at the start and after each step that does
    not end the episode, drawn from the *world* stream). Fully observed tasks keep the
    defaults: the observation is the state and the engine makes no extra call.
    """

    kind = "task"
    #: False when the agent does not see the whole state (it sees :meth:`observe`'s
    #: observations); solvers whose ``acts_on`` is ``"state"`` are refused then.
    fully_observed: ClassVar[bool] = True
    #: The labels :meth:`outcome` can return (e.g. ``("exit", "caught", "timeout")``), so
    #: reports can show a zero count for an outcome that never happened.
    outcomes: ClassVar[tuple[str, ...]] = ()

    @property
    @abc.abstractmethod
    def n_actions(self) -> int:
        """Number of actions; actions are the integers ``0 .. n_actions - 1``."""

    @property
    @abc.abstractmethod
    def discount(self) -> float:
        """The discount factor in (0, 1) solvers plan with."""

    @property
    @abc.abstractmethod
    def max_steps(self) -> int:
        """Episode length limit (an episode that reaches it is a timeout)."""

    @abc.abstractmethod
    def initial_state(self) -> State:
        """The state episodes start from (for a task that starts from a distribution, the
        state its tabular export names as ``initial_state``)."""

    def sample_initial_state(self, rng: np.random.Generator) -> State:
        """The initial state of an episode, drawn from the episode's *world* stream.

        The convention: one ``rng.random()`` and the inverse CDF over the initial
        distribution's states in ascending order (:meth:`TabularMDP.sample_initial`). The
        draw is made for a fixed start too, so the world's later draws do not move. The
        default is a fixed start, :meth:`initial_state`; a task with an initial
        distribution overrides this (and declares the distribution in its export).
        """
        rng.random()
        return self.initial_state()

    def initial_observation(self, state: State) -> Observation:
        """What the agent observes at the start of an episode in ``state`` (default: the
        state). Called once per episode of a partially observed task; draws nothing."""
        return state

    def observe(self, state: State, action: int, next_state: State,
                rng: np.random.Generator) -> Observation:
        """What the agent observes after ``action`` took ``state`` to ``next_state`` in a
        step that did not end the episode (default: ``next_state``).

        ``rng`` is the episode's *world* stream. The engine calls it after every step of
        a partially observed task whose ``step`` returned ``terminal`` False (the last
        step before the step limit included) and never after a terminal step: a step
        that ends the episode gives no observation.
        """
        return next_state

    def cannot_simulate(self) -> str | None:
        """Why :meth:`step` cannot be called from any state this task produced, or None.

        None (the default) means the task is a simulator: planners (MCTS) may step from a
        state again and again. A live environment that only moves forward from its current
        state (a Gymnasium environment without a published model) returns one line saying
        why; only policies that act run on it, and planners refuse it
        (:meth:`Solver.refusal`).
        """
        return None

    @abc.abstractmethod
    def step(self, state: State, action: int, rng: np.random.Generator
             ) -> tuple[State, float, bool]:
        """Sample ``(next_state, reward, terminal)`` for taking ``action`` in ``state``."""

    @abc.abstractmethod
    def is_terminal(self, state: State) -> bool:
        """Whether ``state`` ends the episode."""

    def tabular(self) -> TabularMDP | None:
        """The finite MDP, or None if this task has no tabular export."""
        return None

    def features(self) -> Features:
        """Named features that describe the task to a surrogate."""
        raise NotImplementedError(f"{self.label()} defines no features")

    def outcome(self, state: State, steps: int) -> str:
        """Label of an episode that ended in ``state`` after ``steps`` steps."""
        return "terminal" if self.is_terminal(state) else "timeout"


class Policy(abc.ABC):
    """Picks an action for what it is shown; may plan online (MCTS) using ``rng``.

    ``act`` receives the observation (the state itself on a fully observed task, or when
    the policy's solver ``acts_on`` ``"state"`` or ``"true-state"``). A policy that keeps
    a belief updates it inside ``act`` from its own previous action and the new
    observation, and exposes it through :meth:`belief`.
    """

    @abc.abstractmethod
    def act(self, state: State, rng: np.random.Generator) -> int:
        """The action to take on ``state`` (an observation, see the class docstring);
        ``rng`` is the episode's *policy* stream (every draw the policy makes, its
        planning simulations included, comes from it)."""

    def reset(self) -> None:  # noqa: B027 - optional hook
        """Forget per-episode memory (called before each episode)."""

    def start(self, belief: np.ndarray) -> None:  # noqa: B027 - optional hook
        """Begin the episode from ``belief`` (called after :meth:`reset` when an episode
        starts from a given belief, :class:`~famsec_core.values.EpisodeStart`)."""

    def belief(self) -> np.ndarray | None:
        """The belief the policy acts on (recorded per decision), or None (default)."""
        return None

    def last_decision(self) -> Mapping[str, Any] | None:
        """Statistics of the most recent :meth:`act` call (e.g. root Q values), if any."""
        return None

    def info(self) -> Mapping[str, Any]:
        """What the solver knows after solving (e.g. value at the start, sweeps, time)."""
        return {}


class Solver(Component):
    """Turns a task into a policy: ``solve(task, seed) -> Policy``.

    Episode-batch extension point: a solver that can simulate whole episodes itself
    (compiled code, no Python call per step) overrides :meth:`run_episodes`; the
    simulation engine calls it first and falls back to stepping the policy in Python
    when it returns None.
    """

    kind = "solver"
    #: What its policies act on: ``"state"`` (the full state; refused on a task with
    #: ``fully_observed`` False), ``"observation"`` (what the task lets the agent observe,
    #: which is the state on a fully observed task) or ``"true-state"`` (a reference shown
    #: the hidden state even on a partially observed task, e.g. a clairvoyant policy).
    acts_on: ClassVar[str] = "state"

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        acts = cls.__dict__.get("acts_on")
        if acts is not None and acts not in ACTS_ON:
            raise TypeError(f"{cls.__name__}.acts_on = {acts!r}; expected one of {ACTS_ON}")
        # The observability check comes first in every override of these methods, so
        # no solver can accept a task its policies cannot act on (``solve`` is checked
        # by require_support, which the engine, the CLI and assessments call first).
        for name in ("supports", "refusal"):
            method = cls.__dict__.get(name)
            if method is not None and not getattr(method, "_checks_observability", False):
                setattr(cls, name, _observability_first(name, method))

    @abc.abstractmethod
    def solve(self, task: Task, seed: int) -> Policy:
        """Prepare a policy for ``task`` (value iteration solves here; MCTS plans later)."""

    def supports(self, task: Task) -> bool:
        """Whether this solver can solve ``task`` (e.g. False without a tabular export).

        ``solve`` on an unsupported task raises a FamsecError; callers that sweep over
        solvers and tasks (the conformance suite) skip unsupported pairs. False on a
        partially observed task for a solver that ``acts_on`` ``"state"``, whatever the
        override.
        """
        return observability_refusal(self, task) is None

    def refusal(self, task: Task) -> str | None:
        """Why this solver cannot solve ``task`` (one line), or None when it can.

        Default: None when :meth:`supports` is True, else a generic line. A solver that
        knows why overrides this (and makes ``supports`` ``refusal(task) is None``).
        Whatever the override, a solver that ``acts_on`` ``"state"`` refuses a task with
        ``fully_observed`` False first (:func:`observability_refusal`).
        """
        why = observability_refusal(self, task)
        if why is not None:
            return why
        if self.supports(task):
            return None
        return f"{self.label()} cannot solve {task.label()}"

    def run_episodes(self, task: Task, seeds: Sequence[np.random.SeedSequence],
                     max_steps: int, record: bool
                     ) -> EpisodeTable | Sequence[EpisodeRecord] | None:
        """Simulate one episode per seed, or return None to let the engine step it.

        Episode ``i`` must draw all its randomness from its three streams,
        :func:`famsec_core.seeding.episode_streams` of ``seeds[i]`` (bulk PCG64 states for
        compiled code: :func:`famsec_core.seeding.stream_states`): the initial state from
        the world stream, every transition from the environment stream, the solver's own
        draws from the policy stream. Then results do not depend on batching and agree
        with stepping the policy in Python. ``record`` asks for per-step states, actions,
        rewards and decision statistics.
        Return an :class:`EpisodeTable` (row ``i`` for ``seeds[i]``: the fast form, no
        object per episode) or, as before tables, one :class:`EpisodeRecord` per seed.

        On a task with ``fully_observed`` False the Python path also draws the
        observations from the world stream (``task.observe`` after each step that did
        not end the episode, in that order after the step's transition), so a batch path
        must draw them the same way even when it does not record them. A recorded table
        then carries what the Python path records: the per-state column
        ``observations`` (the initial observation, one per non-terminal step, None
        after a terminal step; the record field ``observations``) and, when the
        policy exposes a belief, the per-step column ``beliefs`` (the belief acted on at
        each decision: a 2-D float column, one row per step; the record field
        ``beliefs``, one tuple of floats per step). Episodes from a given start
        (:class:`~famsec_core.values.EpisodeStart`) never reach this method.
        """
        return None


def observability_refusal(solver: Solver, task: Task) -> str | None:
    """Why ``solver``'s policies cannot act on ``task``'s observations (one line), or None.

    A solver that ``acts_on`` ``"state"`` cannot solve a task with ``fully_observed``
    False: its policies would need the hidden state.
    """
    if task.fully_observed or solver.acts_on != "state":
        return None
    return (f"{solver.label()} acts on the full state, and {task.label()} is partially "
            "observed (its agent sees observations only); use a solver that acts on "
            "observations")


def support_refusal(solver: Solver, task: Task) -> str | None:
    """Why ``solver`` cannot solve ``task``: :func:`observability_refusal` first, then the
    solver's own :meth:`Solver.refusal`; None when it can."""
    return observability_refusal(solver, task) or solver.refusal(task)


def require_support(solver: Solver, task: Task) -> None:
    """Raise :class:`~famsec_core.errors.UnsupportedTaskError` (:func:`support_refusal`)
    when ``solver`` cannot solve ``task``; checked before any work."""
    from .errors import UnsupportedTaskError

    why = support_refusal(solver, task)
    if why is not None:
        raise UnsupportedTaskError(why)


def _observability_first(name: str, method: Any) -> Any:
    """``method`` (a Solver subclass's ``supports`` or ``refusal``) preceded by
    :func:`observability_refusal`."""
    if name == "supports":
        def supports(self: Solver, task: Task) -> bool:
            return observability_refusal(self, task) is None and bool(method(self, task))
        wrapped: Any = supports
    else:
        def refusal(self: Solver, task: Task) -> str | None:
            return observability_refusal(self, task) or method(self, task)
        wrapped = refusal
    functools.update_wrapper(wrapped, method)
    wrapped._checks_observability = True
    return wrapped


def _bool_array(values: Any) -> np.ndarray:
    return frozen_array(values, bool)


@attrs.frozen
class SurrogatePrediction:
    """A surrogate's prediction of the trusted solver's reward distribution.

    ``mean`` and ``std`` are the predicted distribution; ``mean_sd`` and ``std_sd`` the
    surrogate's own uncertainty about each; ``in_domain`` is False where the query lies
    outside the training domain, with ``reasons`` saying why.
    """

    mean: np.ndarray = attrs.field(converter=frozen_array, eq=attrs.cmp_using(eq=np.array_equal))
    std: np.ndarray = attrs.field(converter=frozen_array, eq=attrs.cmp_using(eq=np.array_equal))
    mean_sd: np.ndarray = attrs.field(converter=frozen_array,
                                      eq=attrs.cmp_using(eq=np.array_equal))
    std_sd: np.ndarray = attrs.field(converter=frozen_array,
                                     eq=attrs.cmp_using(eq=np.array_equal))
    in_domain: np.ndarray = attrs.field(converter=_bool_array,
                                        eq=attrs.cmp_using(eq=np.array_equal))
    reasons: tuple[str, ...] = ()

    def estimate(self, i: int = 0, surrogate: str = "") -> SurrogateEstimate:
        """The surrogate's uncertainty and domain verdict for the i-th query."""
        return SurrogateEstimate(float(self.mean_sd[i]), float(self.std_sd[i]),
                                 bool(self.in_domain[i]),
                                 self.reasons[i] if i < len(self.reasons) else "", surrogate)

    def distribution(self, i: int = 0, surrogate: str = "",
                     provenance: Mapping[str, Any] | None = None) -> RewardDistribution:
        """The i-th prediction as a summary-only RewardDistribution with its estimate."""
        return RewardDistribution.gaussian(float(self.mean[i]), float(self.std[i]),
                                           provenance=provenance,
                                           prediction=self.estimate(i, surrogate))


class Surrogate(Component):
    """Learns inputs -> the trusted solver's reward (mean, std), with its own uncertainty.

    Inputs are task features plus any varied solver parameters, named by
    ``feature_names``. ``save`` and ``load`` must not use pickle.
    """

    kind = "surrogate"

    @abc.abstractmethod
    def fit(self, X: np.ndarray, mean: np.ndarray, std: np.ndarray,
            feature_names: Sequence[str], metadata: Mapping[str, Any] | None = None
            ) -> Surrogate:
        """Fit to ``X`` (n x d) and the trusted solver's per-task mean and std."""

    @abc.abstractmethod
    def predict(self, X: np.ndarray) -> SurrogatePrediction:
        """Predict for each row of ``X``."""

    @abc.abstractmethod
    def save(self, path: str) -> None:
        """Write the fitted model and its metadata (no pickle)."""

    @classmethod
    @abc.abstractmethod
    def load(cls, path: str) -> Surrogate:
        """Read a model written by :meth:`save`; refuse foreign or tampered files."""


class Factor(Component):
    """One implementation of a FaMSeC factor kind (x_I, x_M, x_Q, x_O or x_P).

    ``factor_kind`` is what it measures; ``name`` which implementation it is (``goa`` and
    ``upm-lpm`` are both x_O). ``evidence`` names the evidence class it consumes; set
    ``default = True`` on the implementation a bare kind should pick.
    """

    kind = "factor"
    factor_kind: ClassVar[str]
    evidence: ClassVar[type[Evidence]]
    default: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        fk = cls.__dict__.get("factor_kind")
        if fk is not None and fk not in FACTOR_KINDS:
            raise TypeError(f"{cls.__name__}.factor_kind = {fk!r}; expected one of {FACTOR_KINDS}")

    def assess(self, evidence: Evidence) -> FactorResult:
        """Check the evidence type and its minimums (:mod:`famsec_core.evidence_minimums`:
        too little is refused, or flagged), then :meth:`compute`; check that it gave a
        FactorResult.

        An unexpected exception in ``compute``, or a result that is not a
        :class:`~famsec_core.values.FactorResult`, raises a PluginError naming the factor.
        """
        from . import contracts
        from .errors import EvidenceError
        from .evidence_minimums import apply_minimums, refuse_too_little

        if not isinstance(evidence, self.evidence):
            raise EvidenceError(f"{self.label()} needs {self.evidence.__name__} evidence, got "
                                f"{type(evidence).__name__}")
        refuse_too_little(evidence)
        with contracts.calling(self, "compute()"):
            result = self.compute(evidence)
        if not isinstance(result, FactorResult):
            raise contracts.broken(self, f"compute() returned {type(result).__name__}; "
                                         "expected a FactorResult")
        return apply_minimums(evidence, result)

    @abc.abstractmethod
    def compute(self, evidence: Any) -> FactorResult:
        """Turn the evidence into a FactorResult with value, label and drill-down."""


class Interpreter(Component):
    """Maps a user's command to a distribution over candidate mission profiles (for x_I)."""

    kind = "interpreter"

    @abc.abstractmethod
    def interpret(self, command: str) -> Interpretation:
        """Interpret ``command``; never raises on an unknown command (low confidence)."""
