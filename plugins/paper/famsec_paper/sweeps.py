"""Direct sweeps (experiments 1, 2 and the solver-class comparison).

Every candidate and the trusted solver are simulated on the same task; x_Q compares each
against the trusted distribution with ``r`` over all episode rewards of the sweep (the
authors' rule, SPEC section 7), and x_O scores each distribution against theta = 0.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import attrs
import numpy as np

import famsec_core as fc
from famsec_core.engine import simulate
from famsec_core.evidence import OutcomeEvidence, SolverQualityEvidence
from famsec_core.store import ResultStore

from .presets import SweepConfig

__all__ = ["SettingResult", "SweepResult", "run_sweep"]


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
    """All settings of one sweep, the trusted label and the reward range used."""

    config: SweepConfig
    settings: tuple[SettingResult, ...]
    reward_range: fc.RewardRange
    seed: int

    def __getitem__(self, label: str) -> SettingResult:
        for s in self.settings:
            if s.label == label:
                return s
        raise KeyError(label)

    @property
    def trusted(self) -> SettingResult:
        return self[self.config.trusted]

    def rows(self) -> list[dict[str, Any]]:
        return [s.row() for s in self.settings]


def simulate_setting(task_params: Mapping[str, Any], solver: str,
                     solver_params: Mapping[str, Any], *, episodes: int, seed: int,
                     workers: int | None, store: ResultStore | None) -> fc.RewardDistribution:
    """Simulate one (task, solver) setting through the engine and the result store."""
    task = fc.create("task", "vip-escort", **task_params)
    solv = fc.create("solver", solver, **solver_params)
    return simulate(task, solv, episodes=episodes, seed=seed, workers=workers, store=store,
                    progress=False)


def run_sweep(config: SweepConfig, *, seed: int = 0, workers: int | None = None,
              store: ResultStore | None = None,
              on_setting: Callable[[str], None] | None = None) -> SweepResult:
    """Run every setting of ``config`` (cached settings are read from ``store``)."""
    dists: dict[str, fc.RewardDistribution] = {}
    for label, solver, params in config.solvers:
        dists[label] = simulate_setting(config.task, solver, params, episodes=config.episodes,
                                        seed=seed, workers=workers, store=store)
        if on_setting is not None:
            on_setting(label)
    rr = fc.RewardRange.spanning(*dists.values(),
                                 source="min and max of all episode rewards in the sweep")
    xq, xo = fc.create("factor", "x_Q"), fc.create("factor", "x_O")
    trusted = dists[config.trusted]
    settings = []
    for label, solver, params in config.solvers:
        d = dists[label]
        settings.append(SettingResult(
            label, solver, dict(params), d,
            xq.assess(SolverQualityEvidence(candidate=d, trusted=trusted, reward_range=rr)),
            xo.assess(OutcomeEvidence(d))))
    return SweepResult(config, tuple(settings), rr, seed)


def xq_values(result: SweepResult) -> np.ndarray:
    return np.array([s.x_q.value for s in result.settings])
