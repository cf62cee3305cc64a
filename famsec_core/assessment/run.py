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
from typing import TYPE_CHECKING, Any

import attrs
import numpy as np

from ..components import Solver, Task
from ..errors import ParameterError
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
from .adaptive import (
    EPISODE_CAP,
    AdaptiveEpisodes,
    AdaptiveOutcome,
    XQPrecision,
    half_width,
    join_batches,
    run_batches,
)
from .declaration import Assessment, SimulatedTrusted, SurrogateTrusted
from .plan import Plan, PlannedCandidate, TaskPoint, build_plan
from .result import AssessmentResult, CandidateResult, TrustedResult

if TYPE_CHECKING:
    from ..trusted_prediction import TrustedPrediction

__all__ = ["run_assessment", "run_summary", "check_adaptive"]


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

    def simulate_all(self, runs: list[tuple[Task, Solver, str, int | None]], *,
                     first_episode: int = 0, announce: bool = True
                     ) -> list[RewardDistribution]:
        """Every (task, solver, label, episodes) run from episode ``first_episode``, in
        order: one after the other on this machine, or all at once on the dask
        ``scheduler``; ``announce`` tells ``on_run`` each label as its run is ready."""
        from ..engine import SimulationRequest, simulate_many

        requests = [SimulationRequest(task, solver, episodes or self.episodes, self.seed,
                                      first_episode=first_episode)
                    for task, solver, _, episodes in runs]

        def tell(i: int, _dist: RewardDistribution) -> None:
            self.announce(runs[i][2])

        return simulate_many(requests, workers=self.workers, executor=self.executor,
                             scheduler=self.scheduler, store=self.store,
                             progress=self.progress, on_result=tell if announce else None,
                             desc=f"{len(requests)} simulations")

    def announce(self, label: str) -> None:
        if self.on_run is not None:
            self.on_run(label)


#: Per task point: the point, its trusted run (None without one) and each candidate's run.
_Simulated = list[tuple[TaskPoint, RewardDistribution | None,
                        list[tuple[PlannedCandidate, RewardDistribution]]]]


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
                   adaptive: AdaptiveEpisodes | None = None,
                   registry: Any = None, source: str = "assessment") -> AssessmentResult:
    """Plan ``assessment`` (unless it is a plan already), simulate, assess.

    ``workers`` / ``executor`` / ``scheduler`` / ``store`` / ``progress`` say how the
    engine runs the simulations (``scheduler``: a dask ``distributed.Client``, an address
    or ``local:N``, which runs every simulation of the assessment at once on the cluster);
    ``on_run(label)`` is called after each simulation (the trusted solver's or a
    candidate's, by label), e.g. to advance a bar of its own. None of them changes the
    numbers. ``adaptive`` (an :class:`AdaptiveEpisodes`) replaces the declared episode
    counts by batches that stop once every x_Q interval is narrow enough.
    """
    from ..plugins import get_registry

    if adaptive is not None and not isinstance(adaptive, AdaptiveEpisodes):
        raise ParameterError(f"adaptive {adaptive!r} must be an AdaptiveEpisodes(target, "
                             "batch, cap) or None")
    reg = registry or get_registry()
    plan = assessment if isinstance(assessment, Plan) else \
        build_plan(assessment, registry=reg, source=source)
    try:
        runner = _Runner(plan.assessment.episodes, plan.assessment.seed, workers, executor,
                         store, progress, on_run, scheduler)
        if adaptive is None:
            return _assess(plan, _simulate(plan, runner), None)
        check_adaptive(plan)
        simulated, outcome, last = _simulate_adaptive(plan, runner, adaptive)
        return _assess(plan, simulated, outcome, last)
    finally:
        plan.close()


def _simulate(plan: Plan, runner: _Runner, episodes: int | None = None,
              first_episode: int = 0, announce: bool = True) -> _Simulated:
    """Every run once, per point the trusted, then each candidate (all at once on a dask
    scheduler): with the declared episodes, or ``episodes`` each from ``first_episode``
    (a batch of adaptive counts)."""
    a = plan.assessment
    trusted_episodes = _trusted_episodes(a) if episodes is None else episodes
    wanted: list[tuple[Task, Solver, str, int | None]] = []
    for point in plan.points:
        if point.trusted is not None:
            wanted.append((point.task, point.trusted, _trusted_label(a), trusted_episodes))
        wanted += [(point.task, c.solver, c.label, episodes) for c in point.candidates]
    done = iter(runner.simulate_all(wanted, first_episode=first_episode, announce=announce))
    simulated: _Simulated = []
    for point in plan.points:
        trusted = next(done) if point.trusted is not None else None
        cands = [(c, next(done)) for c in point.candidates]
        simulated.append((point, trusted, cands))
    return simulated


def _all_runs(simulated: _Simulated) -> list[RewardDistribution]:
    return [r for _, t, cs in simulated for r in ([t] if t is not None else [])
            + [run for _, run in cs]]


def check_adaptive(plan: Plan) -> None:
    """Refuse, before any episode, an assessment whose x_Q cannot steer the batches."""
    if plan.assessment.trusted is None:
        raise ParameterError("adaptive episode counts stop on x_Q's interval, but the "
                             "assessment declares no trusted reference, so it has no x_Q")
    # A tiny made-up comparison shows whether the declared x_Q factor gives an interval.
    probe = plan.factors["x_Q"].assess(SolverQualityEvidence(
        candidate=RewardDistribution.from_samples([0.0, 1.0, 2.0]),
        trusted=RewardDistribution.from_samples([0.0, 1.0, 3.0]),
        reward_range=RewardRange(0.0, 3.0, source="adaptive probe")))
    if probe.interval is None:
        raise ParameterError(f"adaptive episode counts stop on x_Q's interval, but the x_Q "
                             f"factor {probe.factor!r} as declared gives none (e.g. "
                             "resamples = 0 in factors.x_Q.params)")


#: The x_Q results and surrogate predictions of the last adaptive batch, by (point index,
#: candidate index); the report reuses them rather than computing them again.
_LastBatch = tuple[dict[tuple[int, int], FactorResult],
                   dict[tuple[int, int], "TrustedPrediction"]]


def _simulate_adaptive(plan: Plan, runner: _Runner, rule: AdaptiveEpisodes
                       ) -> tuple[_Simulated, AdaptiveOutcome, _LastBatch]:
    """Every run in batches of the same seed, all runs in step, until ``rule`` stops;
    also the last batch's x_Q results and surrogate predictions (the report's own: the
    same evidence, so the same numbers)."""
    a = plan.assessment
    trusted_parts: list[list[RewardDistribution]] = [[] for _ in plan.points]
    cand_parts: list[list[list[RewardDistribution]]] = [[[] for _ in p.candidates]
                                                        for p in plan.points]
    predicted: dict[tuple[int, int], TrustedPrediction | None] = {}
    current: list[_Simulated] = [[]]
    last_xq: dict[tuple[int, int], FactorResult] = {}

    def simulate_batch(first: int, size: int) -> list[float | None]:
        batch = _simulate(plan, runner, size, first, announce=False)
        simulated: _Simulated = []
        for i, (point, trusted_batch, cand_batches) in enumerate(batch):
            trusted = None
            if trusted_batch is not None:
                trusted_parts[i].append(trusted_batch)
                trusted = join_batches(trusted_parts[i])
            cands = []
            for j, (c, run) in enumerate(cand_batches):
                cand_parts[i][j].append(run)
                cands.append((c, join_batches(cand_parts[i][j])))
            simulated.append((point, trusted, cands))
        current[0] = simulated
        rr = _reward_range(plan, _all_runs(simulated))
        widths: list[float | None] = []
        last_xq.clear()
        for i, (point, trusted, cands) in enumerate(simulated):
            for j, (cand, run) in enumerate(cands):
                reference = trusted
                if reference is None:
                    prediction = _predicted_trusted(plan, point, cand.solver, predicted,
                                                    (i, j))
                    reference = None if prediction is None else prediction.distribution()
                if rr is None or reference is None:
                    widths.append(None)
                    continue
                xq = plan.factors["x_Q"].assess(SolverQualityEvidence(
                    candidate=run, trusted=reference, reward_range=rr))
                last_xq[(i, j)] = xq
                widths.append(half_width(xq))
        return widths

    checks, stopped_by = run_batches(rule, simulate_batch)
    simulated = current[0]
    for _, trusted, cands in simulated:
        if trusted is not None:
            runner.announce(_trusted_label(a))
        for cand, _ in cands:
            runner.announce(cand.label)
    episodes = checks[-1].episodes
    pairs = [(point, cand) for point, _, cands in simulated for cand, _ in cands]
    precisions = tuple(
        XQPrecision(cand.label, point.label, episodes, w, w is not None and w <= rule.target)
        for (point, cand), w in zip(pairs, checks[-1].half_widths, strict=True))
    outcome = AdaptiveOutcome(rule, episodes, stopped_by, precisions, checks)
    found = {k: p for k, p in predicted.items() if p is not None}
    return simulated, outcome, (dict(last_xq), found)


def _predicted_trusted(plan: Plan, point: TaskPoint, solver: Solver,
                       cache: dict[tuple[int, int], TrustedPrediction | None],
                       key: tuple[int, int]) -> TrustedPrediction | None:
    """The surrogate's prediction of the trusted distribution for one candidate (once)."""
    declared = plan.assessment.trusted
    if plan.surrogate is None or not isinstance(declared, SurrogateTrusted):
        return None
    if key not in cache:
        from ..trusted_prediction import predict_trusted

        cache[key] = predict_trusted(plan.surrogate, point.task, solver,
                                     declared.solver_inputs)
    return cache[key]


def _assess(plan: Plan, simulated: _Simulated, adaptive: AdaptiveOutcome | None,
            last: _LastBatch | None = None) -> AssessmentResult:
    """The result of the simulated runs; ``last`` (an adaptive run's last batch) gives
    x_Q results and surrogate predictions already computed on these very runs."""
    a = plan.assessment
    notes = list(plan.notes)
    reading = plan.interpretation
    x_i = plan.factors["x_I"].assess(InterpretationEvidence(reading)) \
        if reading is not None else None
    for kind in ("x_I", "x_M", "x_P"):
        missing = a.missing_evidence(kind)
        if missing is not None:
            notes.append(f"{kind} is left out: {missing[1]} declared")
    if adaptive is not None:
        notes.append(adaptive.describe())
        declared = [f"episodes = {a.episodes}"]
        if _trusted_episodes(a) is not None:
            declared.append(f"trusted.episodes = {_trusted_episodes(a)}")
        notes.append(f"adaptive episode counts replace the declared {' and '.join(declared)}")
    # x_P reads the history as it is before this assessment's runs (and records after).
    past = {(i, c.label): plan.history.evidence(p.task, c.solver)
            for i, p in enumerate(plan.points) for c in p.candidates} \
        if plan.history is not None else {}
    rr = _reward_range(plan, _all_runs(simulated))
    if a.trusted is not None and rr is None:
        notes.append("x_Q is left out: every episode of every run scored the same reward, so "
                     "the reward range r is 0")
    results: list[CandidateResult] = []
    trusted_results: list[TrustedResult] = []
    for i, (point, trusted, cands) in enumerate(simulated):
        if trusted is not None and isinstance(a.trusted, SimulatedTrusted):
            trusted_results.append(TrustedResult(a.trusted.label, point.label, trusted))
        shared_x_m = _model_validity(plan, point, None, a.seed, notes) \
            if point.field is not None and (point.field.window is not None
                                            or point.field.observed is not None) else None
        for j, (cand, run) in enumerate(cands):
            factors: dict[str, FactorResult] = {}
            if x_i is not None:
                factors["x_I"] = x_i
            if point.field is not None:
                factors["x_M"] = shared_x_m or _model_validity(plan, point, cand.solver, a.seed,
                                                               notes, cand.label)
            done = None if last is None else (last[0].get((i, j)), last[1].get((i, j)))
            quality, flags = _quality_and_outcome(plan, point, cand.solver, run, trusted, rr,
                                                  trusted_results, done)
            factors.update(quality)
            if adaptive is not None and "x_Q" in factors:
                factors["x_Q"] = _with_precision(factors["x_Q"], adaptive, cand.label,
                                                 point.label)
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
    return AssessmentResult(a.title, tuple(results), tuple(trusted_results), rr, notes,
                            adaptive)


def _with_precision(xq: FactorResult, adaptive: AdaptiveOutcome, label: str, point: str
                    ) -> FactorResult:
    """x_Q with its adaptive count in the drill-down, and a flag if the cap stopped it."""
    p = adaptive.precision(label, point)
    if p is None:
        return xq
    inputs = {**xq.inputs, "adaptive": {**p.to_json(), **adaptive.rule.to_json(),
                                        "stopped_by": adaptive.stopped_by}}
    flags = xq.flags
    if not p.reached:
        flags = (*flags, Flag(EPISODE_CAP, "x_Q's interval is wider than the adaptive target "
                                           f"after the cap: {p.describe(adaptive.rule.target)}"))
    return attrs.evolve(xq, inputs=inputs, flags=flags)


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
    if field.observed is not None:
        ev = field.observed
        xm = plan.factors["x_M"].assess(ev)
        notes.append(f"x_M: {ev.episodes.n_observations} observed steps in "
                     f"{len(ev.episodes)} episodes ({ev.episodes.source}) scored against the "
                     f"sensor model of {point.task.label()}")
        return attrs.evolve(xm, inputs={**xm.inputs, "model": point.task.config()})
    assert field.model is not None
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
                         rr: RewardRange | None, trusted_results: list[TrustedResult],
                         done: tuple[FactorResult | None, TrustedPrediction | None] | None
                         = None) -> tuple[Mapping[str, FactorResult], tuple[Flag, ...]]:
    """x_O, and x_Q against the trusted run or the surrogate; the report's own flags.

    ``done``: x_Q's result and the surrogate's prediction already computed on these very
    runs and this range (an adaptive run's last batch), used instead of computing them
    again (each ``None`` where not computed)."""
    xq_done, prediction_done = done if done is not None else (None, None)
    out = {"x_O": plan.factors["x_O"].assess(OutcomeEvidence(run))}
    if rr is None:
        return out, ()
    if trusted is not None:
        xq = xq_done if xq_done is not None else plan.factors["x_Q"].assess(
            SolverQualityEvidence(candidate=run, trusted=trusted, reward_range=rr))
        out["x_Q"] = attrs.evolve(xq, inputs={
            **xq.inputs, "trusted_solver": point.trusted.config() if point.trusted else None,
            "trusted_run": run_summary(trusted), "candidate_run": run_summary(run)})
        return out, ()
    declared = plan.assessment.trusted
    if plan.surrogate is not None and isinstance(declared, SurrogateTrusted):
        from ..trusted_prediction import predict_trusted

        prediction = prediction_done if prediction_done is not None else predict_trusted(
            plan.surrogate, point.task, solver, declared.solver_inputs)
        dist = prediction.distribution()
        trusted_results.append(TrustedResult(f"surrogate {plan.surrogate.name!r}",
                                             point.label, dist))
        xq = xq_done if xq_done is not None else plan.factors["x_Q"].assess(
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
