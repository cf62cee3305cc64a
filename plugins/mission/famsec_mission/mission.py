"""All five FaMSeC factors for one mission, in one :class:`~famsec_core.SelfConfidenceReport`.

:func:`assess_mission` composes the installed components:

- x_I: the interpreter reads the command; the factor scores how sharp its reading is;
  the most probable profile's ``task_spec`` configures the task (explicit task
  parameters override it);
- x_Q and x_O: the candidate solver is simulated on that task and compared with a
  trusted solver, either simulated directly (the reward range r then spans both
  solvers' episodes, SPEC section 2) or predicted by a saved surrogate (through
  :func:`famsec_core.pipeline.assess`, the range stored with the surrogate);
- x_M: observed transitions, scored against the agent's model (the configured task's
  tabular export);
- x_P: the similarity-weighted record of past runs in a history store, read *before*
  this run and without any record identical to it (same task configuration, solver
  configuration and outcomes: a rerun of a recorded mission); optionally this run is then
  appended to the store (a new history file is created only then).

A factor without evidence (no command, no trusted reference, no observations, no
history) is left out of the report and a note says so; nothing is made up. Every input
is checked, and every component built, before any simulation starts.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from famsec_core import (
    FACTOR_KINDS,
    EvidenceError,
    Factor,
    FactorResult,
    Flag,
    HistoryEvidence,
    HistoryRecord,
    HistoryStore,
    Interpretation,
    InterpretationEvidence,
    Interpreter,
    OutcomeEvidence,
    ParameterError,
    RewardDistribution,
    RewardRange,
    SelfConfidenceReport,
    Solver,
    SolverQualityEvidence,
    StoreError,
    TabularTransitionModel,
    Task,
    Transition,
    TransitionEvidence,
)
from famsec_core.engine import simulate
from famsec_core.integers import check_integer
from famsec_core.keys import canonical_json
from famsec_core.observations import (
    FieldSimulation,
    Observations,
    check_observations,
    read_observations,
    simulate_observations,
    writable_path,
    write_observations,
)
from famsec_core.pipeline import assess as assess_with_surrogate
from famsec_core.pipeline import predict_trusted
from famsec_core.store import ResultStore
from famsec_core.surrogates import SurrogateTemplate, load_surrogate
from famsec_core.values import NOT_UNDERSTOOD

__all__ = [
    "DEFAULT_TASK",
    "DEFAULT_INTERPRETER",
    "MissionTask",
    "configure_task",
    "build_factors",
    "assess_mission",
]

DEFAULT_TASK = "vip-escort"
DEFAULT_INTERPRETER = "vip-escort-profiles"

#: The evidence the mission supplies to each factor kind.
_EVIDENCE = {"x_I": InterpretationEvidence, "x_M": TransitionEvidence,
             "x_Q": SolverQualityEvidence, "x_O": OutcomeEvidence, "x_P": HistoryEvidence}


def _registry(registry: Any) -> Any:
    from famsec_core.plugins import get_registry

    return registry or get_registry()


def _fmt(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else repr(value) \
        if isinstance(value, str) else str(value)


# --------------------------------------------------------------------------- the task


@attrs.frozen
class MissionTask:
    """The task a command configures, and where each of its settings came from.

    ``from_profile``: the parameters the interpretation set (its ``task_spec``);
    ``given``: the parameters given explicitly; ``overridden``: profile parameters a
    given one replaced, with the profile's value.
    """

    task: Task
    interpretation: Interpretation | None
    from_profile: Mapping[str, Any]
    given: Mapping[str, Any]
    overridden: Mapping[str, Any]

    def notes(self) -> tuple[str, ...]:
        """What the report says about the command and the task's configuration."""
        out: list[str] = []
        it = self.interpretation
        if it is not None:
            out.append(f"command {it.command!r}: {it.message}")
            profile = it.profiles[int(np.argmax(it.probabilities))]
            kept = {k: v for k, v in self.from_profile.items() if k not in self.overridden}
            if kept:
                out.append(f"task: {', '.join(f'{k}={_fmt(v)}' for k, v in kept.items())} "
                           f"from the {profile!r} profile")
        for k, v in self.overridden.items():
            out.append(f"task: {k}={_fmt(self.given[k])} given, overriding the profile's "
                       f"{_fmt(v)}")
        extra = {k: v for k, v in self.given.items() if k not in self.overridden}
        if extra:
            out.append(f"task: {', '.join(f'{k}={_fmt(v)}' for k, v in extra.items())} given")
        return tuple(out)

    def flags(self) -> tuple[Flag, ...]:
        """The report's warnings about the command: not understood (code not-understood)."""
        it = self.interpretation
        if it is None or it.known:
            return ()
        profile = it.profiles[int(np.argmax(it.probabilities))]
        return (Flag(NOT_UNDERSTOOD, f"the command was not understood; the task uses the "
                                     f"closest reading, {profile!r}"),)


def configure_task(command: str | None, *, task: str = DEFAULT_TASK,
                   task_params: Mapping[str, Any] | None = None,
                   interpreter: str | Interpreter = DEFAULT_INTERPRETER,
                   registry: Any = None) -> MissionTask:
    """Interpret ``command`` and build the task it asks for.

    The most probable profile's ``task_spec`` sets its parameters; ``task_params``
    override them. ``command=None`` builds the task from ``task_params`` alone. An
    empty command, a profile parameter the task does not have, or an invalid value is a
    :class:`~famsec_core.FamsecError`.
    """
    reg = _registry(registry)
    cls = reg.entry("task", task).component
    given = dict(task_params or {})
    reading: Interpretation | None = None
    spec: dict[str, Any] = {}
    if command is not None:
        if not isinstance(command, str):
            raise EvidenceError(f"the command must be a string, got {type(command).__name__} "
                                f"{command!r}")
        if not command.strip():
            raise EvidenceError(f"the command {command!r} is empty; say what the mission "
                                "should do, e.g. 'get the VIP out fast'")
        interp = interpreter if isinstance(interpreter, Interpreter) \
            else reg.create("interpreter", interpreter)
        reading = interp.interpret(command)
        spec = dict(reading.task_spec)
        unknown = sorted(set(spec) - set(cls.params.names))
        if unknown:
            raise ParameterError(f"{interp.label()} sets {', '.join(unknown)}, which "
                                 f"{cls.label()} does not have (its parameters: "
                                 f"{', '.join(cls.params.names)})")
    built = cls(**{**spec, **given})
    overridden = {k: v for k, v in spec.items() if k in given}
    return MissionTask(built, reading, spec, given, overridden)


# --------------------------------------------------------------------------- factors


def build_factors(factors: Mapping[str, str | Factor] | None = None,
                  factor_params: Mapping[str, Mapping[str, Any]] | None = None,
                  registry: Any = None) -> dict[str, Factor]:
    """One factor per kind: ``factors[kind]`` (a name or a built factor), else the
    kind's default, built with ``factor_params[kind]``; each must consume the evidence
    the mission supplies for its kind."""
    reg = _registry(registry)
    chosen, params = dict(factors or {}), dict(factor_params or {})
    bad = sorted((set(chosen) | set(params)) - set(FACTOR_KINDS))
    if bad:
        raise ParameterError(f"unknown factor kind(s) {', '.join(map(repr, bad))}; the kinds "
                             f"are {', '.join(FACTOR_KINDS)}")
    out: dict[str, Factor] = {}
    for kind in FACTOR_KINDS:
        spec, values = chosen.get(kind, kind), dict(params.get(kind) or {})
        if isinstance(spec, Factor):
            if values:
                raise ParameterError(f"factor {spec.name!r} is already built; give its "
                                     "parameters when building it")
            factor = spec
        else:
            factor = reg.entry("factor", spec).component(**values)
        if factor.factor_kind != kind:
            raise ParameterError(f"factor {factor.name!r} measures {factor.factor_kind}, "
                                 f"not {kind}")
        if not issubclass(factor.evidence, _EVIDENCE[kind]):
            raise ParameterError(f"{factor.label()} needs {factor.evidence.__name__} evidence; "
                                 f"the mission supplies {_EVIDENCE[kind].__name__} for {kind}")
        out[kind] = factor
    return out


# --------------------------------------------------------------------------- inputs


def _check_solver(solver: Any, task: Task, what: str) -> Solver:
    if not isinstance(solver, Solver):
        raise ParameterError(f"the {what} {solver!r} must be a famsec Solver (e.g. "
                             "famsec_core.create('solver', 'mcts', depth=3))")
    supports = getattr(solver, "supports", None)
    if callable(supports) and not supports(task):
        raise ParameterError(f"the {what}, {solver.label()}, cannot solve {task.label()}")
    return solver


@attrs.frozen
class _Trusted:
    solver: Solver | None = None
    surrogate: SurrogateTemplate | None = None
    path: str | None = None


def _trusted(trusted: Any, task: Task, candidate: Solver, solver_inputs: Mapping[str, Any],
             reward_range: RewardRange | None, registry: Any) -> _Trusted:
    if trusted is None or isinstance(trusted, Solver):
        if solver_inputs:
            given = "no trusted reference" if trusted is None else "a trusted solver"
            raise ParameterError(f"solver_inputs are a surrogate's inputs; with {given} there "
                                 "is no surrogate to give them to")
        if trusted is None:
            return _Trusted()
        return _Trusted(solver=_check_solver(trusted, task, "trusted solver"))
    path = None
    if isinstance(trusted, (str, os.PathLike)):
        path = str(Path(trusted))
        if not Path(trusted).is_file():
            raise StoreError(f"surrogate file {path!r} does not exist" if not
                             Path(trusted).exists() else f"surrogate {path!r} is not a file")
        trusted = load_surrogate(trusted, registry=registry)
    if not isinstance(trusted, SurrogateTemplate):
        raise ParameterError(f"trusted {trusted!r} must be a famsec Solver, a fitted surrogate "
                             "or the path of a saved one")
    if reward_range is None and trusted.metadata.reward_range is None:
        raise EvidenceError(f"surrogate {trusted.name!r} was fitted without a reward range "
                            "(r_L, r_H); fit it on a famsec dataset or give reward_range")
    predict_trusted(trusted, task, candidate, solver_inputs)  # checks its inputs now
    return _Trusted(surrogate=trusted, path=path)


def _observations(observations: Any) -> Observations | FieldSimulation | None:
    if observations is None or isinstance(observations, (Observations, FieldSimulation)):
        return observations
    if isinstance(observations, (str, os.PathLike)):
        return read_observations(observations)
    if isinstance(observations, Sequence) or hasattr(observations, "__iter__"):
        window = Observations(observations, source="given")
        if not len(window):
            raise EvidenceError("the observation window is empty; give at least one "
                                "transition, or observations=None to leave x_M out")
        return window
    raise ParameterError(f"observations {observations!r} must be transitions, a JSON Lines "
                         "file, a FieldSimulation or None")


@attrs.frozen
class _Past:
    """The checked history: its store, or None for a new file not created yet."""

    path: Path
    store: HistoryStore | None
    opened: bool  # opened here from its path, so closed here

    @property
    def new(self) -> bool:
        return self.store is None

    def evidence(self, task: Task, solver: Solver) -> HistoryEvidence:
        """x_P evidence from the history as it is now (empty for a new file)."""
        if self.store is not None:
            return self.store.evidence(task, solver)
        feats = task.features()
        return HistoryEvidence(history=(), feature_names=feats.names, features=feats.values,
                               solver=solver.config())

    def close(self) -> None:
        if self.store is not None and self.opened:
            self.store.close()


def _history(history: Any, record: bool) -> _Past | None:
    """The checked history. A new file is only checked to be creatable here; it is
    created when the run is recorded, so a mission that fails or is interrupted before
    then leaves no file behind."""
    if not isinstance(record, bool):
        raise ParameterError(f"record_history {record!r} must be true or false")
    if history is None:
        if record:
            raise ParameterError("record_history needs a history store to record into")
        return None
    if isinstance(history, HistoryStore):
        return _Past(history.path, history, opened=False)
    if not isinstance(history, (str, os.PathLike)):
        raise ParameterError(f"history {history!r} must be a HistoryStore or the path of a "
                             "history file")
    path = Path(history)
    if path.exists():
        return _Past(path, HistoryStore(path, create=False), opened=True)
    if not record:
        raise StoreError(f"history file {str(path)!r} does not exist; to start a new history, "
                         "record this run into it (record_history=True, or --record-history)")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise StoreError(f"cannot create history {str(path)!r}: folder {str(parent)!r} does "
                         "not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise StoreError(f"cannot create history {str(path)!r}: folder {str(parent)!r} is not "
                         "writable")
    return _Past(path, None, opened=False)


def _same_run(record: HistoryRecord, task_key: str, solver_key: str,
              dist: RewardDistribution) -> bool:
    """Whether ``record`` is this run: same canonical task and solver configuration and
    the same outcome samples."""
    return (canonical_json(record.task) == task_key
            and canonical_json(record.solver) == solver_key
            and dist.samples is not None and np.array_equal(record.outcomes, dist.samples))


def _keys(task: Task, solver: Solver) -> tuple[str, str]:
    return canonical_json(task.config()), canonical_json(solver.config())


def _without_this_run(evidence: HistoryEvidence, task: Task, solver: Solver,
                      dist: RewardDistribution) -> tuple[HistoryEvidence, int]:
    """The evidence without the records identical to this run, and how many were left
    out (a rerun of a recorded mission would otherwise count itself as its own past)."""
    task_key, solver_key = _keys(task, solver)
    kept = tuple(r for r in evidence.history if not _same_run(r, task_key, solver_key, dist))
    return attrs.evolve(evidence, history=kept), len(evidence.history) - len(kept)


def _already_recorded(store: HistoryStore, task: Task, solver: Solver,
                      dist: RewardDistribution) -> bool:
    task_key, solver_key = _keys(task, solver)
    return any(_same_run(r, task_key, solver_key, dist)
               for r in store.records(task_name=task.name, solver=solver.config()))


def _simulate_field(spec: FieldSimulation, model_task: Task, world: Task, solver: Solver,
                    model: TabularTransitionModel, seed: int) -> Observations:
    window = simulate_observations(model_task, world, solver, transitions=int(spec.transitions),
                                   seed=seed if spec.seed is None else int(spec.seed))
    check_observations(window, model)
    if spec.save_to is None:
        return window
    write_observations(spec.save_to, window)
    return attrs.evolve(window, source=f"{window.source}; written to {str(spec.save_to)!r}")


def _n_runs(n: int) -> str:
    return f"{n} run" + ("" if n == 1 else "s")


def _run_summary(dist: RewardDistribution) -> dict[str, Any]:
    """A run's distribution and how it was made (no timings: same inputs, same report)."""
    out = dist.summary()
    for key in ("seed", "episodes", "max_steps"):
        if key in dist.provenance:
            out[key] = dist.provenance[key]
    return out


# --------------------------------------------------------------------------- assessing


def assess_mission(command: str | None = None, *, candidate: Solver,
                   trusted: Solver | SurrogateTemplate | str | os.PathLike[str] | None = None,
                   observations: Observations | FieldSimulation | Sequence[Transition]
                   | str | os.PathLike[str] | None = None,
                   history: HistoryStore | str | os.PathLike[str] | None = None,
                   record_history: bool = False,
                   task: str = DEFAULT_TASK,
                   task_params: Mapping[str, Any] | None = None,
                   interpreter: str | Interpreter = DEFAULT_INTERPRETER,
                   episodes: int = 100, trusted_episodes: int | None = None, seed: int = 0,
                   solver_inputs: Mapping[str, Any] | None = None,
                   factors: Mapping[str, str | Factor] | None = None,
                   factor_params: Mapping[str, Mapping[str, Any]] | None = None,
                   reward_range: RewardRange | None = None,
                   workers: int | None = None,
                   store: ResultStore | str | os.PathLike[str] | None = None,
                   progress: Any = False, registry: Any = None) -> SelfConfidenceReport:
    """The self-confidence report of ``candidate`` on the mission ``command`` asks for.

    ``trusted``: a solver to simulate (``trusted_episodes``, default ``episodes``, from
    the same ``seed``), a fitted surrogate or a surrogate file (``solver_inputs`` are
    its trusted-solver inputs), or None (no x_Q). ``observations``: transitions, an
    :class:`Observations`, a JSON Lines file, a :class:`FieldSimulation`, or None (no
    x_M). ``history``: a :class:`~famsec_core.HistoryStore` or its file
    (which must exist unless ``record_history``), or None (no x_P); x_P leaves out the
    records identical to this run. With ``record_history`` the candidate's run is appended
    after every factor is assessed (unless the identical run is already there); a new
    history file is created only then. ``factors`` / ``factor_params``: per kind, the
    implementation and its parameters. ``reward_range`` overrides r for x_Q.
    ``workers``, ``store`` and ``progress`` go to the engine.
    """
    reg = _registry(registry)
    episodes = check_integer(episodes, "episodes", 1)
    runs = _Simulations(
        episodes,
        episodes if trusted_episodes is None
        else check_integer(trusted_episodes, "trusted_episodes", 1),
        check_integer(seed, "seed"),
        None if workers is None else check_integer(workers, "workers", 1),
        store, progress)
    if reward_range is not None and not isinstance(reward_range, RewardRange):
        raise ParameterError(f"reward_range {reward_range!r} must be a RewardRange")
    built = build_factors(factors, factor_params, reg)
    mission = configure_task(command, task=task, task_params=task_params,
                             interpreter=interpreter, registry=reg)
    the_task = mission.task
    candidate = _check_solver(candidate, the_task, "candidate solver")
    inputs = dict(solver_inputs or {})
    ref = _trusted(trusted, the_task, candidate, inputs, reward_range, reg)
    field = _field(_observations(observations), the_task)
    past = _history(history, record_history)
    try:
        plan = _Plan(mission, built, candidate, ref, field, past,
                     past.evidence(the_task, candidate) if past is not None else None,
                     record_history, runs, inputs, reward_range, reg)
        return _assess(plan)
    finally:
        if past is not None:
            past.close()


@attrs.frozen
class _Plan:
    """Every input of one mission, checked and built; nothing simulated yet."""

    mission: MissionTask
    factors: Mapping[str, Factor]
    candidate: Solver
    ref: _Trusted
    field: _Field | None
    past: _Past | None
    past_evidence: HistoryEvidence | None
    record_history: bool
    runs: _Simulations
    solver_inputs: Mapping[str, Any]
    reward_range: RewardRange | None
    registry: Any


def _assess(plan: _Plan) -> SelfConfidenceReport:
    """Simulate and assess."""
    mission, built, candidate, ref, field = (plan.mission, plan.factors, plan.candidate,
                                             plan.ref, plan.field)
    past, past_evidence, runs, reward_range = (plan.past, plan.past_evidence, plan.runs,
                                               plan.reward_range)
    the_task = mission.task
    notes = list(mission.notes())
    flags = list(mission.flags())
    results: dict[str, FactorResult] = {}
    if mission.interpretation is not None:
        results["x_I"] = built["x_I"].assess(InterpretationEvidence(mission.interpretation))
    else:
        notes.append("x_I not assessed: no command was given")
    if field is not None:
        results["x_M"] = _model_validity(built["x_M"], field, the_task, candidate, runs.seed,
                                         notes)
    else:
        notes.append("x_M not assessed: no observed transitions were given")
    cand = runs.simulate(the_task, candidate, runs.episodes)
    if ref.solver is not None:
        results.update(_direct(built, the_task, ref.solver, cand, runs, reward_range, notes))
    elif ref.surrogate is not None:
        rep = assess_with_surrogate(ref.path or ref.surrogate, the_task, candidate,
                                    episodes=runs.episodes, seed=runs.seed,
                                    solver_inputs=plan.solver_inputs,
                                    factors=(built["x_Q"], built["x_O"]),
                                    reward_range=reward_range, candidate_distribution=cand,
                                    registry=plan.registry)
        results.update((r.kind, r) for r in rep.factors)
        notes += [f"x_Q: {n}" for n in rep.notes]
        flags += rep.flags
    else:
        results["x_O"] = built["x_O"].assess(OutcomeEvidence(cand))
        notes.append("x_Q not assessed: no trusted solver or surrogate was given")
    if past is not None and past_evidence is not None:
        state = "new, empty" if past.new else \
            f"{_n_runs(len(past_evidence.history))} of {the_task.label()}"
        notes.append(f"x_P: history {str(past.path)!r} ({state}) before this run")
        past_evidence, same = _without_this_run(past_evidence, the_task, candidate, cand)
        if same:
            notes.append(f"x_P: left out {_n_runs(same)} identical to this one (same task "
                         "configuration, solver configuration and outcomes): a run is not "
                         "its own past")
        results["x_P"] = built["x_P"].assess(past_evidence)
        if plan.record_history:
            notes.append(_record(past, the_task, candidate, cand))
    else:
        notes.append("x_P not assessed: no history store was given")
    return SelfConfidenceReport(task=the_task.config(), solver=candidate.config(),
                                factors=tuple(results[k] for k in FACTOR_KINDS if k in results),
                                notes=tuple(notes), flags=tuple(flags))


@attrs.frozen
class _Simulations:
    """How the mission's simulations run (the same for the candidate and the trusted)."""

    episodes: int
    trusted_episodes: int
    seed: int
    workers: int | None
    store: Any
    progress: Any

    def simulate(self, task: Task, solver: Solver, episodes: int) -> RewardDistribution:
        return simulate(task, solver, episodes=episodes, seed=self.seed, workers=self.workers,
                        store=self.store, progress=self.progress)


@attrs.frozen
class _Field:
    """Checked x_M inputs: the window (or the simulation to make it), model and world."""

    window: Observations | FieldSimulation
    model: TabularTransitionModel
    world: Task | None = None


def _field(window: Observations | FieldSimulation | None, task: Task) -> _Field | None:
    if window is None:
        return None
    model = TabularTransitionModel.from_task(task)
    if isinstance(window, Observations):
        check_observations(window, model)
        return _Field(window, model)
    world = type(task)(**{**task.options, **window.world_params})
    world_mdp = world.tabular()
    shape = (model.mdp.n_states, model.mdp.n_actions)
    if world_mdp is None or (world_mdp.n_states, world_mdp.n_actions) != shape:
        got = "no tabular export" if world_mdp is None else \
            f"{world_mdp.n_states} states and {world_mdp.n_actions} actions"
        raise ParameterError(f"world parameters {dict(window.world_params)} change the task's "
                             f"states or actions (model: {shape[0]} states and {shape[1]} "
                             f"actions; world: {got}); the simulated world must share them")
    if window.save_to is not None:
        writable_path(window.save_to)
    return _Field(window, model, world)


def _model_validity(factor: Factor, field: _Field, task: Task, candidate: Solver, seed: int,
                    notes: list[str]) -> FactorResult:
    window = field.window
    if isinstance(window, FieldSimulation):
        assert field.world is not None
        window = _simulate_field(window, task, field.world, candidate, field.model, seed)
    xm = factor.assess(TransitionEvidence(window.transitions, field.model))
    notes.append(f"x_M: {len(window)} observed transitions ({window.source}) scored against "
                 f"the model, the transition table of {task.label()}")
    return attrs.evolve(xm, inputs={**xm.inputs, "source": window.source,
                                    "model": task.config()})


def _direct(built: Mapping[str, Factor], task: Task, trusted: Solver,
            cand: RewardDistribution, runs: _Simulations, reward_range: RewardRange | None,
            notes: list[str]) -> dict[str, FactorResult]:
    """x_Q against the trusted solver simulated on the same task, and x_O."""
    ref = runs.simulate(task, trusted, runs.trusted_episodes)
    out = {"x_O": built["x_O"].assess(OutcomeEvidence(cand))}
    rr = reward_range
    if rr is None:
        both = np.concatenate([cand.samples, ref.samples])  # type: ignore[list-item]
        if both.min() == both.max():
            notes.append(f"x_Q not assessed: every episode of both solvers scored "
                         f"{both.min():g}, so the reward range r is 0 (give reward_range to "
                         "set it)")
            return out
        rr = RewardRange.spanning(cand, ref, source="min/max over both solvers' episodes, "
                                                    "direct comparison")
    xq = built["x_Q"].assess(SolverQualityEvidence(candidate=cand, trusted=ref, reward_range=rr))
    out["x_Q"] = attrs.evolve(xq, inputs={**xq.inputs, "trusted_solver": trusted.config(),
                                          "trusted_run": _run_summary(ref),
                                          "candidate_run": _run_summary(cand)})
    notes.append(f"x_Q: trusted solver {trusted.name!r} simulated directly ({ref.n} episodes, "
                 f"seed {runs.seed}); reward range r_L = {rr.low:g}, r_H = {rr.high:g} "
                 f"({rr.source})")
    return out


def _record(past: _Past, task: Task, solver: Solver, dist: RewardDistribution) -> str:
    """Append the candidate's run through the store's RunSink hook, unless it is there;
    a new history file is created now."""
    if past.store is not None:
        return _append(past.store, task, solver, dist)
    store = HistoryStore(past.path, create=True)  # another process may have made it since
    try:
        return _append(store, task, solver, dist)
    finally:
        store.close()


def _append(store: HistoryStore, task: Task, solver: Solver, dist: RewardDistribution) -> str:
    if _already_recorded(store, task, solver, dist):
        return ("history: this run (same task, solver and outcomes) is already recorded; "
                "not appended again")
    store.record_run(task, solver, dist)
    return f"history: this run ({dist.n} episodes) appended; the store now holds " \
        f"{_n_runs(len(store))}"
