"""The partially observable escort (``famsec reproduce pomdp``): two shipped assessments.

- ``pomdp.toml``, the solver comparison: on the escort with the authors' ground sensors
  and a pursuer that may start anywhere, POMCP over a grid of depths and iteration budgets,
  QMDP, and the clairvoyant policy (value iteration shown the pursuer), against QMDP as the
  trusted reference; x_Q with ``r`` over every episode of every run (the authors' rule), x_O
  against theta = 0. It runs as a direct sweep (:func:`~famsec_paper.sweeps.run_sweep`).
- ``pomdp-sensors.toml``, the sensor sweep: QMDP and the clairvoyant policy at detection
  probabilities tp 0.6, 0.75, 0.85, 0.95 with false alarms fp = 1 - tp (the agent's model
  the world's), judged by x_O alone (it declares no trusted reference).

The clairvoyant policy is what full information is worth on these episodes: a reference,
never a bound (its discounted value bounds every policy's, its truncated, undiscounted
episode rewards do not), so no claim here compares another policy with it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

import famsec_core as fc
from famsec_core.assessment import Assessment
from famsec_core.assessment.plan import Plan
from famsec_core.assessment.result import AssessmentResult
from famsec_core.assessment.run import run_assessment
from famsec_core.atomic_files import atomic_write_text
from famsec_core.errors import EvidenceError
from famsec_core.stats import bootstrap, partial_moments, percentile_interval, upm_lpm_score
from famsec_core.store import ResultStore
from famsec_core.values import Interval

from .claims import BANDS, Band, Check, ClaimVerdict, judge
from .outputs import draw_figures, write_csv, write_json
from .paper_claims import BY_CONSTRUCTION, EXPECTED
from .presets import PomdpExperiment
from .report import Section, Table, result_flags
from .shipped import ASSESSMENT_FILES
from .sweeps import SweepResult, run_sweep

__all__ = ["SensorsConfig", "SensorSetting", "SensorsResult", "PomdpResult", "run_pomdp",
           "pomdp_claims", "pomdp_section", "x_o_difference", "CLAIRVOYANT", "QMDP",
           "NOTICEABLE_X_O", "pomcp_settings", "planned_runs"]

#: The labels the shipped files give QMDP and the clairvoyant reference.
QMDP = "QMDP"
CLAIRVOYANT = "clairvoyant (sees the pursuer)"


@attrs.frozen
class SensorsConfig:
    """What the sensor sweep runs, as its plan says: the task's declared parameters, the
    solvers' labels, the (tp, fp) points in order and the episodes per setting."""

    title: str
    task: Mapping[str, Any]
    labels: tuple[str, ...]
    points: tuple[tuple[float, float], ...]
    episodes: int

    @classmethod
    def from_plan(cls, plan: Plan) -> SensorsConfig:
        a = plan.assessment
        points = tuple((float(p.task.options["tp"]), float(p.task.options["fp"]))
                       for p in plan.points)
        labels = tuple(c.label for c in plan.points[0].candidates)
        return cls(a.title or "sensor sweep", dict(a.task.params), labels, points,
                   a.episodes)


@attrs.frozen
class SensorSetting:
    """One solver at one sensor accuracy: its distribution and x_O."""

    label: str
    tp: float
    fp: float
    distribution: fc.RewardDistribution
    x_o: fc.FactorResult

    def outcome_rate(self, outcome: str) -> float:
        return self.distribution.outcome_counts().get(outcome, 0) / max(self.distribution.n, 1)

    def row(self) -> dict[str, Any]:
        d, iv = self.distribution, self.x_o.interval
        return {"setting": self.label, "tp": self.tp, "fp": self.fp, "n": d.n,
                "mean": d.mean, "std": d.std, "p_exit": self.outcome_rate("exit"),
                "p_caught": self.outcome_rate("caught"),
                "p_timeout": self.outcome_rate("timeout"), "x_o": self.x_o.value,
                "x_o_low": iv.low if iv else None, "x_o_high": iv.high if iv else None,
                "x_o_label": self.x_o.label}


@attrs.frozen
class SensorsResult:
    """Every (solver, tp) setting of the sensor sweep, and the assessment that ran it."""

    config: SensorsConfig
    settings: tuple[SensorSetting, ...]
    assessment: Assessment
    result: AssessmentResult

    def of(self, label: str) -> tuple[SensorSetting, ...]:
        """``label``'s settings in ascending tp."""
        return tuple(sorted((s for s in self.settings if s.label == label),
                            key=lambda s: s.tp))

    def rows(self) -> list[dict[str, Any]]:
        return [s.row() for s in self.settings]


@attrs.frozen
class PomdpResult:
    """The pomdp experiment: the solver comparison (a sweep against the trusted QMDP) and
    the sensor sweep."""

    config: PomdpExperiment
    comparison: SweepResult
    sensors: SensorsResult
    seed: int

    @property
    def reward_range(self) -> fc.RewardRange:
        """The comparison's reward range (the sensor sweep has no x_Q)."""
        return self.comparison.reward_range


def _sensors(plan: Plan, result: AssessmentResult) -> SensorsResult:
    config = SensorsConfig.from_plan(plan)
    by_point = {p.label: (float(p.task.options["tp"]), float(p.task.options["fp"]))
                for p in plan.points}
    settings = tuple(SensorSetting(c.label, *by_point[c.point], c.run, c.report["x_O"])
                     for c in result.candidates)
    return SensorsResult(config, settings, plan.assessment, result)


def run_pomdp(config: PomdpExperiment, *, seed: int, workers: int | None = None,
              store: ResultStore | None = None, on_run: Callable[[str], Any] | None = None,
              scheduler: Any = None) -> PomdpResult:
    """Run both assessments of ``config`` with ``seed`` (runs in ``store`` are read back;
    ``scheduler``: each assessment's runs at once on a dask cluster)."""
    comparison = run_sweep(config.key, comparison_plan(config, seed), workers=workers,
                           store=store, on_run=on_run, scheduler=scheduler)
    plan = sensors_plan(config, seed)
    result = run_assessment(plan, workers=workers, scheduler=scheduler, store=store,
                            progress=False, on_run=on_run)
    return PomdpResult(config, comparison, _sensors(plan, result), seed)


def comparison_plan(config: PomdpExperiment, seed: int) -> Plan:
    return config.solvers.assessment(seed).plan(source=config.solvers.file)


def sensors_plan(config: PomdpExperiment, seed: int) -> Plan:
    return config.sensors.assessment(seed).plan(source=config.sensors.file)


def planned_runs(config: PomdpExperiment, seed: int = 0) -> int:
    """How many simulations the experiment makes (before the store serves any)."""
    return comparison_plan(config, seed).runs + sensors_plan(config, seed).runs


def pomcp_settings(result: SweepResult) -> list[Any]:
    """The comparison's POMCP settings (those with a depth and an iteration budget)."""
    return [s for s in result.settings if s.solver == "pomcp"]


# -- claims -----------------------------------------------------------------------------

def x_o_difference(high: SensorSetting, low: SensorSetting) -> tuple[float, Interval]:
    """x_O(high) - x_O(low) with a paired percentile bootstrap over episodes.

    Episode i of both runs shares its seed, so it faces the same environment draws and the
    same world uniforms (the pursuer's start, the sensors' draws against a different tp):
    the pairs are resampled together. The moments, theta, k, the resamples, level and
    seed are those of ``high``'s x_O.
    """
    p = high.x_o.params
    theta, k, form = float(p["theta"]), float(p["k"]), str(p["form"])
    a, b = high.distribution.samples, low.distribution.samples
    if a is None or b is None or a.size != b.size:
        raise EvidenceError("a paired x_O difference needs both runs' episodes, as many "
                            "of each")

    def x_o(x: np.ndarray) -> np.ndarray:
        return upm_lpm_score(*partial_moments(x, theta, form), k)

    def stat(i: np.ndarray, j: np.ndarray) -> np.ndarray:
        return x_o(a[i]) - x_o(b[j])

    # x_O's own resamples (1000 if it was computed without an interval).
    resamples, level = int(p["resamples"]) or 1000, float(p["level"])
    values = bootstrap(stat, [a.size, b.size], resamples, int(p["seed"]), paired=True)
    value = float(x_o(a) - x_o(b))
    return value, percentile_interval(values, level, f"paired percentile bootstrap over "
                                      f"episodes ({resamples} resamples)")


#: A noticeable change of x_O: the half-width of its verbal scale's "even" band.
NOTICEABLE_X_O = 0.1


def _rises(claim: str, high: SensorSetting, low: SensorSetting, why: str,
           by: float = NOTICEABLE_X_O) -> ClaimVerdict:
    """x_O rises by more than ``by`` from ``low`` to ``high``: agrees when the difference
    is above ``by``, within noise when it is not but its interval reaches above ``by``,
    else disagrees."""
    d, iv = x_o_difference(high, low)
    text = (f"x_O at tp {high.tp:g} = {high.x_o.value:.3f}, at tp {low.tp:g} = "
            f"{low.x_o.value:.3f}: difference {d:+.3f} [{iv.low:+.3f}, {iv.high:+.3f}]")
    verdict = "agrees" if d > by else "within noise" if iv.high > by else "disagrees"
    return ClaimVerdict(claim, verdict, (f"{text} -> {verdict}",), EXPECTED, why)


def pomdp_claims(result: PomdpResult) -> list[ClaimVerdict]:
    """Our expectations for the pomdp experiment (the paper has none), judged.

    x_Q claims use the bands of :mod:`.claims`; settings the preset did not simulate are
    listed as such. None compares a policy with the clairvoyant reference.
    """
    comparison = result.comparison
    xq = {s.label: s.x_q for s in comparison.settings}
    trusted = comparison.config.trusted
    pomcp = pomcp_settings(comparison)
    deep = [s.label for s in pomcp if s.solver_params["depth"] >= 5
            and s.solver_params["iterations"] >= 1000]
    shallow = [s.label for s in pomcp if s.solver_params["depth"] <= 2]
    few = [s.label for s in pomcp if s.solver_params["iterations"] <= 100
           and s.solver_params["depth"] > 2]
    less = Band("less capable", 0.0, 0.95)
    claims = [
        judge(f"x_Q({trusted}, {trusted}) = 1", [Check(trusted, None, target=1.0)], xq,
              source=BY_CONSTRUCTION),
        judge(f"POMCP at depth 5 or more with 1000 or more iterations is about as capable "
              f"as {trusted}", [Check(s, BANDS["about"]) for s in deep], xq,
              source=EXPECTED,
              why="the sensors are passive (no action changes what they report), so "
              "QMDP's blind spot, never acting to gain information, costs little here, and "
              "a search that sees the exit and has enough simulations should match it"),
        judge(f"POMCP at depth 2 is less capable than {trusted} at every budget",
              [Check(s, less) for s in shallow], xq, source=EXPECTED,
              why="from the UGV's start the exit is 3 moves away (1-10-12-13), beyond a "
              "depth-2 search, whose random rollouts rarely find it"),
        judge(f"POMCP with 100 iterations per decision is less capable than {trusted}",
              [Check(s, less) for s in few], xq, source=EXPECTED,
              why="100 simulations spread over 4 actions and the sensors' 512 possible "
              "readings leave the root's Q values noisy"),
    ]
    qmdp = result.sensors.of(QMDP)
    if len(qmdp) >= 2:
        claims.append(_rises(f"QMDP's x_O rises by more than {NOTICEABLE_X_O:g} as the "
                             f"sensors improve from tp {qmdp[0].tp:g} to {qmdp[-1].tp:g} "
                             "(fp = 1 - tp)", qmdp[-1], qmdp[0],
                             why="a sharper belief about the pursuer should let QMDP steer "
                             "around it, so fewer episodes end in capture; "
                             f"{NOTICEABLE_X_O:g} is the half-width of x_O's 'even' band"))
    return claims


# -- the report section and the files ---------------------------------------------------

def _notes(result: PomdpResult) -> list[str]:
    comparison = result.comparison
    trusted = comparison.trusted
    candidates = [s for s in comparison.settings if s.label != CLAIRVOYANT]
    best = max(candidates, key=lambda s: s.distribution.mean)
    notes = [f"Highest mean reward among POMCP and QMDP in this run: {best.label} "
             f"({best.distribution.mean:.0f}; the trusted {trusted.label}: "
             f"{trusted.distribution.mean:.0f}{_paired(best, trusted)})."]
    try:
        clair = comparison[CLAIRVOYANT]
    except KeyError:
        clair = None
    if clair is not None:
        notes.append(
            f"What full information is worth: the clairvoyant policy, shown the pursuer, has "
            f"mean {clair.distribution.mean:.0f}, P(caught) {clair.outcome_rate('caught'):.2f} "
            f"(the trusted: {trusted.outcome_rate('caught'):.2f}) and x_Q "
            f"{clair.x_q.value:.3f} ({clair.x_q.label}) against {trusted.label}. It is a "
            "reference, not a bound: on truncated, undiscounted episode rewards a policy "
            "may score above it.")
    exits = ", ".join(f"tp {s.tp:g}: {s.outcome_rate('exit'):.2f}"
                      for s in result.sensors.of(QMDP))
    notes.append(f"Sensor sweep, QMDP's P(exit): {exits}. The clairvoyant policy ignores "
                 "the sensors, so its episodes are the same at every tp (the same seeds).")
    return notes


def _paired(a: Any, b: Any) -> str:
    """``; paired difference +76 (standard error 42)`` of two runs' episode rewards."""
    x, y = a.distribution.samples, b.distribution.samples
    if a is b or x is None or y is None or x.size != y.size or x.size < 2:
        return ""
    d = x - y
    return (f"; paired difference {d.mean():+.0f}, standard error "
            f"{d.std(ddof=1) / np.sqrt(d.size):.0f}")


def _sensor_columns() -> list[str]:
    return ["setting", "tp", "fp", "mean", "std", "p_exit", "p_caught", "p_timeout", "x_o",
            "x_o_low", "x_o_high", "x_o_label"]


def pomdp_section(folder: Path, result: PomdpResult, seed: int, seconds: float,
                  summary: Callable[..., dict[str, Any]], notes: Sequence[str],
                  flags: Sequence[fc.Flag]) -> Section:
    """Write the experiment's CSV data, JSON summary, assessments and figures; return its
    report section (``notes`` and ``flags``: the comparison's sweep notes and flags)."""
    comparison, sensors = result.comparison, result.sensors
    rows, sensor_rows = comparison.rows(), sensors.rows()
    write_csv(folder / "results.csv", rows)
    write_csv(folder / "sensors.csv", sensor_rows)
    atomic_write_text(folder / "assessment.toml", comparison.assessment.to_toml())
    atomic_write_text(folder / "sensors-assessment.toml", sensors.assessment.to_toml())
    write_csv(folder / "samples.csv",
              [{"part": part, "setting": label, "tp": tp, "episode": i, "reward": r,
                "outcome": o}
               for part, label, tp, dist in (
                   *(("comparison", s.label, comparison.config.task.get("tp"),
                      s.distribution) for s in comparison.settings),
                   *(("sensors", s.label, s.tp, s.distribution) for s in sensors.settings))
               for i, (r, o) in enumerate(zip(dist.samples.tolist(), _outcomes(dist),
                                              strict=True))])
    claims = pomdp_claims(result)
    rr = comparison.reward_range
    write_json(folder / "summary.json", summary(
        result.config, seed, seconds, reward_range=rr.to_json(),
        trusted=comparison.config.trusted, results=rows, sensors=sensor_rows,
        claims=[attrs.asdict(c) for c in claims]))
    figs = draw_figures(lambda figures: [
        figures.save(figures.pomdp_xq_figure(comparison), folder / "xq.png"),
        figures.save(figures.sweep_distribution_figure(comparison),
                     folder / "distributions.png"),
        figures.save(figures.pomdp_sensors_figure(sensors), folder / "sensors.png")])
    task = ", ".join(f"{k}={v}" for k, v in comparison.config.task.items())
    intro = (f"Not in the paper: the escort as the POMDP the paper first defines, the pursuer "
             f"hidden and sensed by ground sensors at nodes 1, 3, 5, 6, 7, 8, 9, 10, 12 "
             f"(detection tp, false alarm fp). Declared by the shipped assessment files "
             f"{ASSESSMENT_FILES['pomdp']} and {ASSESSMENT_FILES['pomdp-sensors']} (as run "
             f"here: assessment.toml and sensors-assessment.toml). Task: "
             f"{comparison.config.task_name} ({task}); {comparison.config.episodes} episodes "
             f"per setting; trusted solver: {comparison.config.trusted}, the best mean of "
             f"POMCP and QMDP measured at the paper preset pooled over seeds 0-3 (on one "
             f"seed the best of 13 noisy means is chosen by luck; QMDP is also "
             f"deterministic given its belief, and cheap). Reward range "
             f"used for x_Q: r = {rr.high:g} - ({rr.low:g}) = {rr.width:g} ({rr.source}). "
             f"The sensor sweep has no trusted reference and so no x_Q: it is judged by "
             f"x_O (theta = 0).")
    cols = ["setting", "mean", "std", "p_exit", "p_caught", "p_timeout", "x_q", "x_q_low",
            "x_q_high", "x_q_label", "x_o", "x_o_label"]
    sensor_flags = [f for s in sensors.settings
                    for f in result_flags(f"{s.label} at tp {s.tp:g}", s.x_o)]
    extra = (Table("sensor sweep: x_O as the sensors improve (fp = 1 - tp)", sensor_rows,
                   _sensor_columns()),)
    return Section(result.config.key, result.config.title, intro, rows, cols, figs, claims,
                   notes=[*notes, *_notes(result)], seconds=seconds,
                   flags=[*flags, *sensor_flags], tables=extra)


def _outcomes(dist: Any) -> list[str]:
    return dist.table.outcomes() if dist.table is not None else [""] * dist.n
