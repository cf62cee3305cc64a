"""Direct sweeps (experiments 1, 2, the solver-class comparison and the pomdp experiment's
solver comparison) as assessments.

Each is a shipped assessment file (:mod:`.shipped`) at a preset's size: every candidate and
the trusted solver are simulated on the same task; the assessment's x_Q compares each with
the trusted run, with ``r`` over every episode reward of the sweep (the authors'
rule), and x_O scores each run against theta = 0. This module reads what the
plan declares (:class:`SweepConfig`) and what the run returned (:class:`SweepResult`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import attrs

import famsec_core as fc
from famsec_core.assessment import Assessment, SimulatedTrusted
from famsec_core.assessment.plan import Plan, PlannedCandidate
from famsec_core.assessment.result import AssessmentResult
from famsec_core.assessment.run import run_assessment
from famsec_core.errors import EvidenceError
from famsec_core.store import ResultStore

__all__ = ["SweepConfig", "SettingResult", "SweepResult", "run_sweep"]


def _solver_params(candidate: PlannedCandidate) -> dict[str, Any]:
    """The declared and swept parameters of ``candidate``, in the solver's own order."""
    given = {**candidate.declared.params,
             **{k: v for k, v in candidate.point.solver.items()
                if k in candidate.solver.params}}
    return {k: given[k] for k in candidate.solver.params.names if k in given}


@attrs.frozen
class SweepConfig:
    """What a direct experiment runs, as its plan says: the task's parameters, each
    setting's ``(label, solver name, solver params)``, the trusted setting's label, the
    episodes per setting, what varies (``depth`` or ``solver``) and the task's name."""

    key: str
    title: str
    task: Mapping[str, Any]
    solvers: tuple[tuple[str, str, Mapping[str, Any]], ...]
    trusted: str
    episodes: int
    varies: str
    task_name: str = "vip-escort"

    @classmethod
    def from_plan(cls, key: str, plan: Plan) -> SweepConfig:
        a = plan.assessment
        if len(plan.points) != 1 or not isinstance(a.trusted, SimulatedTrusted):
            raise EvidenceError(f"experiment {key}: a direct sweep has one task and a "
                                "simulated trusted solver")
        (point,) = plan.points
        solvers = tuple((c.label, c.declared.solver, _solver_params(c))
                        for c in point.candidates)
        varies = "depth" if all("depth" in p for _, _, p in solvers) else "solver"
        return cls(key, a.title or f"experiment {key}", dict(point.params), solvers,
                   a.trusted.label, a.episodes, varies, a.task.name)

    def labels(self) -> tuple[str, ...]:
        return tuple(label for label, _, _ in self.solvers)


@attrs.frozen
class SettingResult:
    """One solver setting of a sweep: its distribution and its factors."""

    label: str
    solver: str
    solver_params: Mapping[str, Any]
    distribution: fc.RewardDistribution
    x_q: fc.FactorResult
    x_o: fc.FactorResult

    def outcome_rate(self, outcome: str) -> float:
        counts = self.distribution.outcome_counts()
        return counts.get(outcome, 0) / max(self.distribution.n, 1)

    def row(self) -> dict[str, Any]:
        d = self.distribution
        iv = self.x_q.interval
        return {
            "setting": self.label, "solver": self.solver,
            **{f"solver.{k}": v for k, v in self.solver_params.items()},
            "n": d.n, "mean": d.mean, "std": d.std,
            "p_exit": self.outcome_rate("exit"), "p_caught": self.outcome_rate("caught"),
            "p_timeout": self.outcome_rate("timeout"),
            "x_q": self.x_q.value, "x_q_low": iv.low if iv else None,
            "x_q_high": iv.high if iv else None, "x_q_label": self.x_q.label,
            "x_o": self.x_o.value, "x_o_label": self.x_o.label,
        }


@attrs.frozen
class SweepResult:
    """All settings of one sweep, the reward range used, the seed, and the assessment
    that ran it with its result."""

    config: SweepConfig
    settings: tuple[SettingResult, ...]
    reward_range: fc.RewardRange
    seed: int
    assessment: Assessment
    result: AssessmentResult

    def __getitem__(self, label: str) -> SettingResult:
        for s in self.settings:
            if s.label == label:
                return s
        raise KeyError(label)

    @property
    def trusted(self) -> SettingResult:
        """The setting whose solver is the trusted one (x_Q = 1 by construction)."""
        return self[self.config.trusted]

    def rows(self) -> list[dict[str, Any]]:
        return [s.row() for s in self.settings]


def run_sweep(key: str, plan: Plan, *, workers: int | None = None,
              store: ResultStore | None = None,
              on_run: Callable[[str], Any] | None = None,
              scheduler: Any = None) -> SweepResult:
    """Run the planned assessment of experiment ``key`` (runs in ``store`` are read back;
    ``scheduler``: every setting at once on a dask cluster)."""
    config = SweepConfig.from_plan(key, plan)
    result = run_assessment(plan, workers=workers, scheduler=scheduler, store=store,
                            progress=False, on_run=on_run)
    if result.reward_range is None:
        raise EvidenceError(f"experiment {key}: " + "; ".join(result.notes))
    settings = tuple(
        SettingResult(c.label, solver, params, c.run, c.report["x_Q"], c.report["x_O"])
        for c, (_, solver, params) in zip(result.candidates, config.solvers, strict=True))
    return SweepResult(config, settings, result.reward_range, plan.assessment.seed,
                       plan.assessment, result)
