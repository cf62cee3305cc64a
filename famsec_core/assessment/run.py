"""Running a planned assessment: simulate every run once, then assess every candidate.

The reward range follows the authors' rule for the whole assessment (one sweep): with a
trusted solver simulated directly, r spans every episode of every run (trusted and
candidates, at every task point); with a surrogate as the trusted reference, r is the
range stored with the surrogate (r_L, r_H of its training data). Every candidate's x_Q
uses that one range, so x_Q values are comparable across the sweep.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from concurrent.futures import Executor
from typing import Any

import attrs
import numpy as np

from ..components import Solver, Task
from ..evidence import (
    InterpretationEvidence,
    OutcomeEvidence,
    SolverQualityEvidence,
    TransitionEvidence,
)
from ..observations import simulate_observations
from ..store import ResultStore
from ..values import (
    FACTOR_KINDS,
    OUT_OF_DOMAIN,
    FactorResult,
    Flag,
    RewardDistribution,
    RewardRange,
    SelfConfidenceReport,
)
from .declaration import Assessment, SimulatedTrusted, SurrogateTrusted
from .plan import Plan, TaskPoint, build_plan
from .result import AssessmentResult, CandidateResult, TrustedResult

__all__ = ["run_assessment", "run_summary"]


def run_summary(dist: RewardDistribution) -> dict[str, Any]:
    """A run's summary for drill-downs: n, mean, std, quantiles, outcomes, seed, episodes,
    max_steps. No timings, workers or store details (the run's provenance has them), so
    the same inputs give an equal report however and whenever they ran."""
    prov = dist.provenance
    out = dist.summary()
    for key in ("seed", "episodes", "max_steps"):
        if key in prov:
            out[key] = prov[key]
    return out


@attrs.frozen
class _Runner:
    episodes: int
    seed: int
    workers: int | None
    executor: Executor | None
    store: Any
    progress: Any
    on_run: Callable[[str], Any] | None = None
    scheduler: Any = None

    def simulate_all(self, runs: list[tuple[Task, Solver, str, int | None]]
                     ) -> list[RewardDistribution]:
        """Every (task, solver, label, episodes) run, in order: one after the other on
        this machine, or all at once on the dask ``scheduler``."""
        from ..engine import SimulationRequest, simulate_many

        requests = [SimulationRequest(task, solver, episodes or self.episodes, self.seed)
                    for task, solver, _, episodes in runs]

        def tell(i: int, _dist: RewardDistribution) -> None:
            if self.on_run is not None:
                self.on_run(runs[i][2])

        return simulate_many(requests, workers=self.workers, executor=self.executor,
                             scheduler=self.scheduler, store=self.store,
                             progress=self.progress, on_result=tell,
                             desc=f"{len(requests)} simulations")


def _reward_range(plan: Plan, runs: list[RewardDistribution]) -> RewardRange | None:
    if plan.assessment.reward_range is not None:
        return plan.assessment.reward_range
    if plan.surrogate is not None:
        return plan.surrogate.metadata.reward_range
    if plan.assessment.trusted is None:
        return None
    both = np.concatenate([r.samples for r in runs if r.samples is not None])
    if both.min() == both.max():
        return None
    return RewardRange(float(both.min()), float(both.max()),
                       source="min/max over every episode of the trusted and candidate runs")


def run_assessment(assessment: Assessment | Plan, *, workers: int | None = None,
                   executor: Executor | None = None, scheduler: Any = None,
                   store: ResultStore | str | os.PathLike[str] | None = None,
                   progress: Any = None, on_run: Callable[[str], Any] | None = None,
                   registry: Any = None, source: str = "assessment") -> AssessmentResult:
    """Plan ``assessment`` (unless it is a plan already), simulate, assess.

    ``workers`` / ``executor`` / ``scheduler`` / ``store`` / ``progress`` say how the
    engine runs the simulations (``scheduler``: a dask ``distributed.Client``, an address
    or ``local:N``, which runs every simulation of the assessment at once on the cluster);
    ``on_run(label)`` is called after each simulation (the trusted solver's or a
    candidate's, by label), e.g. to advance a bar of its own. None of them changes the
    numbers.
    """
    from ..plugins import get_registry

    reg = registry or get_registry()
    plan = assessment if isinstance(assessment, Plan) else \
        build_plan(assessment, registry=reg, source=source)
    try:
        return _run(plan, _Runner(plan.assessment.episodes, plan.assessment.seed, workers,
                                  executor, store, progress, on_run, scheduler))
    finally:
        plan.close()


def _run(plan: Plan, runner: _Runner) -> AssessmentResult:
    a = plan.assessment
    notes = list(plan.notes)
    reading = plan.interpretation
    x_i = plan.factors["x_I"].assess(InterpretationEvidence(reading)) \
        if reading is not None else None
    for kind, what in (("x_I", "no command"), ("x_M", "no observations"),
                       ("x_P", "no history")):
        if kind not in a.evidence:
            notes.append(f"{kind} is left out: {what} is declared")
    # x_P reads the history as it is before this assessment's runs (and records after).
    past = {(i, c.label): plan.history.evidence(p.task, c.solver)
            for i, p in enumerate(plan.points) for c in p.candidates} \
        if plan.history is not None else {}
    wanted: list[tuple[Task, Solver, str, int | None]] = []
    for point in plan.points:
        if point.trusted is not None:
            wanted.append((point.task, point.trusted, _trusted_label(a), _trusted_episodes(a)))
        wanted += [(point.task, c.solver, c.label, None) for c in point.candidates]
    done = iter(runner.simulate_all(wanted))
    simulated: list[tuple[TaskPoint, RewardDistribution | None,
                          list[tuple[Any, RewardDistribution]]]] = []
    for point in plan.points:
        trusted = next(done) if point.trusted is not None else None
        cands = [(c, next(done)) for c in point.candidates]
        simulated.append((point, trusted, cands))
    all_runs = [r for _, t, cs in simulated for r in ([t] if t is not None else [])
                + [run for _, run in cs]]
    rr = _reward_range(plan, all_runs)
    if a.trusted is not None and rr is None:
        notes.append("x_Q is left out: every episode of every run scored the same reward, so "
                     "the reward range r is 0")
    results: list[CandidateResult] = []
    trusted_results: list[TrustedResult] = []
    for i, (point, trusted, cands) in enumerate(simulated):
        if trusted is not None and isinstance(a.trusted, SimulatedTrusted):
            trusted_results.append(TrustedResult(a.trusted.label, point.label, trusted))
        shared_x_m = _model_validity(plan, point, None, a.seed, notes) \
            if point.field is not None and point.field.window is not None else None
        for cand, run in cands:
            factors: dict[str, FactorResult] = {}
            if x_i is not None:
                factors["x_I"] = x_i
            if point.field is not None:
                factors["x_M"] = shared_x_m or _model_validity(plan, point, cand.solver, a.seed,
                                                               notes, cand.label)
            quality, flags = _quality_and_outcome(plan, point, cand.solver, run, trusted, rr,
                                                  trusted_results)
            factors.update(quality)
            if plan.history is not None:
                evidence, same = plan.history.without_run(past[(i, cand.label)], point.task,
                                                          cand.solver, run)
                factors["x_P"] = plan.factors["x_P"].assess(evidence)
                if same:
                    notes.append(f"x_P of {cand.label!r}: left out {same} recorded run(s) "
                                 "identical to this one (a run is not its own past)")
            report = SelfConfidenceReport(
                task=point.task.config(), solver=cand.solver.config(),
                factors=tuple(factors[k] for k in FACTOR_KINDS if k in factors),
                flags=(*plan.flags, *flags))
            results.append(CandidateResult(cand.label, point.label, report, run))
    if plan.history is not None:
        h = plan.history
        notes.append(f"x_P: history {str(h.path)!r} ("
                     + ("new, empty" if h.new else "as it was") + ") read before the runs")
        if h.record:
            for (point, _, cands) in simulated:
                for cand, run in cands:
                    notes.append(f"history: {cand.label!r}: "
                                 + h.append(point.task, cand.solver, run))
    return AssessmentResult(a.title, tuple(results), tuple(trusted_results), rr, notes)


def _trusted_episodes(a: Assessment) -> int | None:
    return a.trusted.episodes if isinstance(a.trusted, SimulatedTrusted) else None


def _trusted_label(a: Assessment) -> str:
    return a.trusted.label if isinstance(a.trusted, SimulatedTrusted) else "trusted"


def _model_validity(plan: Plan, point: TaskPoint, solver: Solver | None, seed: int,
                    notes: list[str], label: str | None = None) -> FactorResult:
    """x_M at ``point``: the file's window, or the field ``solver``'s policy makes (and a
    note of where the window came from)."""
    field = point.field
    assert field is not None
    window = field.window
    if window is None:
        assert field.world is not None and solver is not None
        window = simulate_observations(point.task, field.world, solver,
                                       transitions=field.steps, seed=seed)
    xm = plan.factors["x_M"].assess(TransitionEvidence(window.transitions, field.model))
    whose = f" of {label!r}" if label is not None else ""
    notes.append(f"x_M{whose}: {len(window)} transitions ({window.source}) scored against the "
                 f"model, the transition table of {point.task.label()}")
    return attrs.evolve(xm, inputs={**xm.inputs, "source": window.source,
                                    "model": point.task.config()})


def _quality_and_outcome(plan: Plan, point: TaskPoint, solver: Solver,
                         run: RewardDistribution, trusted: RewardDistribution | None,
                         rr: RewardRange | None, trusted_results: list[TrustedResult]
                         ) -> tuple[Mapping[str, FactorResult], tuple[Flag, ...]]:
    """x_O, and x_Q against the trusted run or the surrogate; the report's own flags."""
    out = {"x_O": plan.factors["x_O"].assess(OutcomeEvidence(run))}
    if rr is None:
        return out, ()
    if trusted is not None:
        xq = plan.factors["x_Q"].assess(
            SolverQualityEvidence(candidate=run, trusted=trusted, reward_range=rr))
        out["x_Q"] = attrs.evolve(xq, inputs={
            **xq.inputs, "trusted_solver": point.trusted.config() if point.trusted else None,
            "trusted_run": run_summary(trusted), "candidate_run": run_summary(run)})
        return out, ()
    declared = plan.assessment.trusted
    if plan.surrogate is not None and isinstance(declared, SurrogateTrusted):
        from ..trusted_prediction import predict_trusted

        prediction = predict_trusted(plan.surrogate, point.task, solver, declared.solver_inputs)
        dist = prediction.distribution()
        trusted_results.append(TrustedResult(f"surrogate {plan.surrogate.name!r}",
                                             point.label, dist))
        xq = plan.factors["x_Q"].assess(
            SolverQualityEvidence(candidate=run, trusted=dist, reward_range=rr))
        flags = xq.flags
        if not prediction.in_domain:
            # One domain flag on x_Q, naming the reasons (the factor's own sees only the
            # estimate), and one on the report.
            flags = (*(f for f in flags if f.code != OUT_OF_DOMAIN),
                     Flag(OUT_OF_DOMAIN, f"surrogate out of domain: {prediction.reason}"))
        out["x_Q"] = attrs.evolve(xq, flags=flags, inputs={
            **xq.inputs, "surrogate": prediction.drilldown(str(plan.surrogate_path)),
            "candidate_run": run_summary(run)})
        if not prediction.in_domain:
            return out, (Flag(OUT_OF_DOMAIN, "the task is outside the surrogate's training "
                                             f"domain: {prediction.reason}"),)
    return out, ()
