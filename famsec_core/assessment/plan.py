"""Planning an assessment: every input checked and every component built, no episode run.

:func:`build_plan` turns an :class:`~famsec_core.assessment.Assessment` into a
:class:`Plan`: per task point of the sweep (one point without a sweep) the built task, the
trusted reference and the candidate solvers, plus the built factors. Every error names the
key path of the value at fault (``candidates[2].params.depth``) and what is allowed.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from ..components import Factor, Solver, Task, support_refusal
from ..errors import FamsecError
from ..evidence import (
    HistoryEvidence,
    Interpretation,
    InterpretationEvidence,
    ObservationEvidence,
    OutcomeEvidence,
    SolverQualityEvidence,
    TransitionEvidence,
)
from ..input_errors import InputFileError
from ..keys import canonical_json
from ..params import suggest
from ..values import FACTOR_KINDS, Flag
from .builder import Builder, brief
from .declaration import (
    Assessment,
    Candidate,
    ObservedEpisodesFile,
    SimulatedTrusted,
    SurrogateTrusted,
    SweepPoint,
)
from .evidence_plan import (
    Field,
    command_flags,
    interpret_command,
    open_past_runs,
    plan_field,
    read_observed,
    read_window,
)
from .past_runs import PastRuns

__all__ = ["Plan", "TaskPoint", "PlannedCandidate", "Field", "build_plan", "brief",
           "EVIDENCE_OF_KIND"]

#: The evidence an assessment supplies to each factor kind.
EVIDENCE_OF_KIND: Mapping[str, type] = {
    "x_I": InterpretationEvidence, "x_M": TransitionEvidence, "x_Q": SolverQualityEvidence,
    "x_O": OutcomeEvidence, "x_P": HistoryEvidence,
}


@attrs.frozen
class PlannedCandidate:
    """A candidate at one sweep point: its label, its declaration and its built solver."""

    label: str
    declared: Candidate
    solver: Solver
    point: SweepPoint


@attrs.frozen
class TaskPoint:
    """One task of the sweep with its trusted reference, candidates and x_M evidence.

    ``trusted`` is a built solver (simulated) or ``None``; a surrogate reference is the
    plan's own (one for every point).
    """

    label: str
    params: Mapping[str, Any]
    task: Task
    trusted: Solver | None
    candidates: tuple[PlannedCandidate, ...]
    field: Field | None = None


@attrs.frozen
class Plan:
    """What running the assessment will do, built and checked."""

    assessment: Assessment
    points: tuple[TaskPoint, ...]
    factors: Mapping[str, Factor]
    surrogate: Any = None
    surrogate_path: Path | None = None
    interpretation: Interpretation | None = None
    notes: tuple[str, ...] = ()
    flags: tuple[Flag, ...] = ()
    history: PastRuns | None = None

    def _evidence_note(self, kind: str) -> str:
        a = self.assessment
        if kind == "x_Q" and a.trusted is None:
            return " (left out: no trusted reference)"
        if kind in ("x_M", "x_P", "x_I") and kind not in a.evidence:
            return " (left out: no evidence declared)"
        source = a.evidence.get(kind)
        return f" from {source.kind}" if source is not None else ""

    @property
    def runs(self) -> int:
        """How many simulations the assessment makes (before the store serves any)."""
        trusted = sum(p.trusted is not None for p in self.points)
        return trusted + sum(len(p.candidates) for p in self.points)

    def close(self) -> None:
        """Close what planning opened (the history file); running closes it itself."""
        if self.history is not None:
            self.history.close()

    def describe(self) -> str:
        """The plan for people: what will be simulated and which factor computes what."""
        a = self.assessment
        lines = [f"assessment{': ' + a.title if a.title else ''}",
                 f"  {a.episodes} episodes per run, seed {a.seed}; {self.runs} runs"]
        for p in self.points:
            lines.append(f"  task {brief(p.task)}")
            if p.trusted is not None:
                declared = a.trusted
                own = declared.episodes if isinstance(declared, SimulatedTrusted) else None
                lines.append(f"    trusted: {brief(p.trusted)}"
                             + (f", {own} episodes per run" if own is not None else ""))
            elif self.surrogate is not None:
                lines.append(f"    trusted: surrogate {self.surrogate.name!r} "
                             f"({self.surrogate_path})")
            lines += [f"    candidate {c.label!r}: {brief(c.solver)}" for c in p.candidates]
        lines += [f"  {kind}: {brief(factor)}{self._evidence_note(kind)}"
                  for kind, factor in self.factors.items()]
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)


def _task_points(a: Assessment, from_command: Mapping[str, Any]
                 ) -> list[tuple[str, dict[str, Any], list[SweepPoint]]]:
    """The distinct task settings of the sweep, each with its sweep points, in order."""
    points = list(a.sweep.expand()) if a.sweep is not None else [SweepPoint()]
    groups: dict[str, tuple[str, dict[str, Any], list[SweepPoint]]] = {}
    for point in points:
        params = {**from_command, **a.task.params, **point.task}
        key = canonical_json(params)
        label = ", ".join(f"{k}={v}" for k, v in point.task.items())
        groups.setdefault(key, (label, params, []))[2].append(point)
    return list(groups.values())


def _check_sweep(c: Builder, a: Assessment) -> None:
    if a.sweep is None:
        return
    task_cls = c.component_class("task", a.task.name, "task.name")
    solvers = {cand.solver: c.component_class("solver", cand.solver,
                                              f"candidates[{i}].solver")
               for i, cand in enumerate(a.candidates)}
    for name in a.sweep.axis_names():
        target, _, param = name.partition(".")
        if target == "task" and param not in task_cls.params:
            raise c.fail(f'sweep."{name}"', f"{task_cls.label()} has no parameter {param!r}"
                         f"{suggest(param, task_cls.params.names)} (parameters: "
                         f"{', '.join(task_cls.params.names)})")
        if target == "solver" and not any(param in s.params for s in solvers.values()):
            raise c.fail(f'sweep."{name}"', f"no candidate's solver has a parameter "
                         f"{param!r} (candidates' solvers: {', '.join(solvers)})")


def _candidates_at(c: Builder, a: Assessment, points: list[SweepPoint],
                   task: Task) -> tuple[PlannedCandidate, ...]:
    out: dict[str, PlannedCandidate] = {}
    for i, cand in enumerate(a.candidates):
        key = f"candidates[{i}]"
        cls = c.component_class("solver", cand.solver, f"{key}.solver")
        for point in points:
            varied = {k: v for k, v in point.solver.items() if k in cls.params}
            label = _label(c, cand.label, varied, f"{key}.label")
            if label in out:
                continue
            solver = c.build("solver", cand.solver, {**cand.params, **varied}, key)
            _check_supports(c, solver, task, f"{key}.solver")
            out[label] = PlannedCandidate(label, cand, solver, point)
    return tuple(out.values())


def _label(c: Builder, template: str, varied: Mapping[str, Any], key: str) -> str:
    """A candidate's label at a sweep point: ``{name}`` fields filled with the swept values
    (``"depth {depth}"``), else the swept values appended (``"mcts (depth=3)"``)."""
    if "{" not in template:
        if not varied:
            return template
        return f"{template} (" + ", ".join(f"{k}={v}" for k, v in varied.items()) + ")"
    try:
        return template.format_map(varied)
    except (KeyError, IndexError, ValueError) as exc:
        raise c.fail(key, f"label {template!r} has a field that is not a swept parameter of "
                     f"this candidate ({exc}); swept here: "
                     f"{', '.join(varied) or 'none'}") from None


def _check_supports(c: Builder, solver: Solver, task: Task, key: str) -> None:
    why = support_refusal(solver, task)
    if why is not None:
        raise c.fail(key, why)


def _factors(c: Builder, a: Assessment) -> dict[str, Factor]:
    out: dict[str, Factor] = {}
    for kind in FACTOR_KINDS:
        choice = a.factors.get(kind)
        name = choice.name if choice is not None and choice.name is not None else kind
        params = dict(choice.params) if choice is not None else {}
        key = f"factors.{kind}"
        missing = a.missing_evidence(kind)
        if choice is not None and missing is not None:  # an unused choice is never ignored
            raise c.fail(key, f"{kind} is not assessed: {missing[1]} declared; declare "
                         f"{missing[0]} to assess it, or remove {key}")
        supplied = EVIDENCE_OF_KIND[kind]
        if kind == "x_M" and isinstance(a.evidence.get("x_M"), ObservedEpisodesFile):
            supplied = ObservationEvidence
            if name == kind:  # the kind's factor that reads observed episodes
                name = _observation_factor(c, key)
        factor = c.build("factor", name, params, key)
        if factor.factor_kind != kind:
            raise c.fail(f"{key}.name", f"factor {factor.name!r} measures "
                         f"{factor.factor_kind}, not {kind}")
        if not issubclass(factor.evidence, supplied):
            raise c.fail(f"{key}.name", f"{factor.label()} needs {factor.evidence.__name__} "
                         f"evidence; an assessment supplies "
                         f"{supplied.__name__} for {kind}"
                         + (" from this evidence source" if kind == "x_M" else ""))
        out[kind] = factor
    return out


def _observation_factor(c: Builder, key: str) -> str:
    """The installed x_M factor that reads observed episodes (the only one)."""
    names = [n for n in c.registry.names("factor")
             if issubclass(c.registry.get("factor", n).evidence, ObservationEvidence)]
    if len(names) != 1:
        raise c.fail(f"{key}.name", "observed episodes need an x_M factor that reads them; "
                     f"installed: {', '.join(names) or 'none'} (name one)")
    return names[0]


def _check_x_q_minimum(c: Builder, a: Assessment) -> None:
    """x_Q refuses fewer than MIN_SAMPLES episodes of a solver (a sample std needs two;
    :mod:`famsec_core.evidence_minimums`): said now, before any episode is simulated."""
    from ..evidence_minimums import MIN_SAMPLES

    runs = [("episodes", a.episodes)]
    if isinstance(a.trusted, SimulatedTrusted):
        own = a.trusted.episodes
        runs.append(("trusted.episodes" if own is not None else "episodes",
                     own if own is not None else a.episodes))
    for key, episodes in runs:
        if episodes < MIN_SAMPLES:
            raise c.fail(key, f"{episodes} episode{'s' if episodes != 1 else ''} per run; x_Q "
                         f"needs at least {MIN_SAMPLES} of each solver (a sample standard "
                         "deviation needs two)")


def _surrogate(c: Builder, trusted: SurrogateTrusted) -> Any:
    from ..surrogates import load_surrogate

    path = trusted.path
    if not path.is_file():
        what = "is a folder" if path.is_dir() else "does not exist"
        raise c.fail("trusted.surrogate", f"surrogate file {str(path)!r} {what}")
    try:
        surrogate = load_surrogate(path, registry=c.registry)
    except InputFileError:
        raise  # names the model file and the key path of the bad value
    except FamsecError as exc:
        raise c.fail("trusted.surrogate", str(exc)) from None
    if surrogate.metadata.reward_range is None:
        raise c.fail("trusted.surrogate", f"surrogate {surrogate.name!r} was fitted without "
                     "a reward range (r_L, r_H); fit it on a famsec dataset")
    return surrogate


def build_plan(assessment: Assessment, *, registry: Any = None,
               source: str = "assessment") -> Plan:
    """Check ``assessment`` and build its components; raise on the first bad value."""
    from ..plugins import get_registry

    a = assessment
    c = Builder(source, registry or get_registry())
    if not a.candidates:
        raise c.fail("candidates", "give at least one candidate")
    _check_sweep(c, a)
    surrogate = None
    if isinstance(a.trusted, SurrogateTrusted):
        surrogate = _surrogate(c, a.trusted)
    factors = _factors(c, a)
    interpretation, from_command, notes = interpret_command(c, a)
    window = read_window(c, a)
    observed = read_observed(c, a)
    points: list[TaskPoint] = []
    for label, params, sweep_points in _task_points(a, from_command):
        task = c.build("task", a.task.name, params, "task")
        trusted = None
        if isinstance(a.trusted, SimulatedTrusted):
            trusted = c.build("solver", a.trusted.solver, a.trusted.params, "trusted")
            _check_supports(c, trusted, task, "trusted.solver")
        candidates = _candidates_at(c, a, sweep_points, task)
        if isinstance(a.trusted, SurrogateTrusted) and surrogate is not None:
            from ..trusted_prediction import predict_trusted

            for cand in candidates:
                try:  # the surrogate's inputs for this task and candidate, checked now
                    predict_trusted(surrogate, task, cand.solver, a.trusted.solver_inputs)
                except FamsecError as exc:
                    raise c.fail("trusted.solver_inputs", str(exc)) from None
        points.append(TaskPoint(label, params, task, trusted, candidates,
                                plan_field(c, a, task, window, observed)))
    missing = a.missing_evidence("x_Q")
    if missing is not None:
        notes.append(f"x_Q is left out: {missing[1]} declared")
    else:
        _check_x_q_minimum(c, a)
    path = a.trusted.path if isinstance(a.trusted, SurrogateTrusted) else None
    history = open_past_runs(c, a)  # opened last: nothing after it can fail
    return Plan(a, tuple(points), factors, surrogate, path, interpretation, tuple(notes),
                command_flags(interpretation), history)
