"""Experiments 3 and 4: a surrogate of the trusted solver, and candidates judged against it.

The trusted solver (MCTS depth 8) is simulated at every point of a design over the varied
parameters (``task.p_trans``, and ``solver.exploration`` in experiment 4); a surrogate
learns its reward mean and std from the task's features plus the varied solver
parameters and is saved as a model file. An assessment with that file as its trusted
reference (:class:`~famsec_core.assessment.SurrogateTrusted`) and a sweep of the
evaluation points simulates the candidates (depths 3 and 1) and compares them, by x_Q,
with the surrogate's prediction there, with r = r_H - r_L over all trusted episode rewards
of the training data (stored with the surrogate). As a check on the
surrogate, one more assessment per evaluation point simulates the trusted solver itself
there (with the point's exploration constant) and declares the training data's reward
range, so its x_Q (``x_q_direct``) differs from the surrogate-based one only in the
trusted distribution.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from types import ModuleType
from typing import Any

import attrs
import numpy as np

import famsec_core as fc
from famsec_core.assessment import (
    Assessment,
    Candidate,
    ComponentChoice,
    SimulatedTrusted,
    SurrogateTrusted,
    Sweep,
)
from famsec_core.assessment.result import AssessmentResult
from famsec_core.assessment.run import run_assessment
from famsec_core.atomic_files import atomic_write_text
from famsec_core.datasets import Dataset, build_dataset
from famsec_core.designs import Axis
from famsec_core.errors import ParameterError
from famsec_core.store import ResultStore
from famsec_core.trusted_prediction import predict_trusted
from famsec_core.values import OUT_OF_DOMAIN

from .outputs import draw_figures, write_csv, write_json
from .paper_claims import claims_for
from .presets import SurrogateConfig
from .report import Section, result_flags

__all__ = ["PointResult", "SurrogateResult", "run_surrogate_experiment", "axes",
           "surrogate_assessment", "direct_check", "planned_runs", "MODEL_FILE"]

TASK, SOLVER = "task.", "solver."
TRUSTED_SOLVER = "mcts"
#: The fitted surrogate's model file, in the experiment's folder.
MODEL_FILE = "surrogate-model.json"


def axes(config: SurrogateConfig) -> list[Axis]:
    """The design's axes (``task.p_trans``, ``solver.exploration``) as dataset axes."""
    out = []
    for label, (low, high) in config.design.items():
        target, _, name = label.partition(".")
        out.append(Axis(target, name, low, high))
    return out


def _split(point: Mapping[str, float]) -> tuple[dict[str, float], dict[str, float]]:
    task = {k[len(TASK):]: v for k, v in point.items() if k.startswith(TASK)}
    solver = {k[len(SOLVER):]: v for k, v in point.items() if k.startswith(SOLVER)}
    return task, solver


@attrs.frozen
class PointResult:
    """One evaluation point: the surrogate's prediction, the candidates and their factors."""

    label: str
    point: Mapping[str, float]
    predicted: fc.RewardDistribution
    in_domain: bool
    direct: fc.RewardDistribution
    candidates: Mapping[str, fc.RewardDistribution]
    x_q: Mapping[str, fc.FactorResult]
    x_q_direct: Mapping[str, fc.FactorResult]
    x_o: Mapping[str, fc.FactorResult]


@attrs.frozen
class SurrogateResult:
    """A surrogate experiment: training data, the fitted surrogate and its model file, the
    grid of its predictions, the point results and the assessments' own results (the
    surrogate-based one, then one direct check per point)."""

    config: SurrogateConfig
    dataset: Dataset
    surrogate: Any
    reward_range: fc.RewardRange
    grid: Mapping[str, np.ndarray]
    points: tuple[PointResult, ...]
    seed: int
    model_file: Path
    assessment: Assessment
    result: AssessmentResult
    direct_results: tuple[AssessmentResult, ...]

    @property
    def train_points(self) -> list[dict[str, float]]:
        return [{a.label: float(v) for a, v in zip(self.dataset.axes, row, strict=True)}
                for row in self.dataset.design]

    def xq_results(self) -> dict[str, fc.FactorResult]:
        """x_Q per ``"<candidate> @ <point>"``, the labels the claims use."""
        return {f"{c} @ {p.label}": r for p in self.points for c, r in p.x_q.items()}

    def rows(self) -> list[dict[str, Any]]:
        out = []
        for p in self.points:
            for c, dist in p.candidates.items():
                xq, xd, xo = p.x_q[c], p.x_q_direct[c], p.x_o[c]
                out.append({
                    "point": p.label, **p.point, "candidate": c, "mean": dist.mean,
                    "std": dist.std, "trusted_pred_mean": p.predicted.mean,
                    "trusted_pred_std": p.predicted.std, "in_domain": p.in_domain,
                    "trusted_direct_mean": p.direct.mean, "trusted_direct_std": p.direct.std,
                    "x_q": xq.value, "x_q_low": xq.interval.low if xq.interval else None,
                    "x_q_high": xq.interval.high if xq.interval else None,
                    "x_q_label": xq.label, "x_q_direct": xd.value, "x_o": xo.value})
        return out

    def summary_table(self) -> str:
        from .tables import text_table

        rows = [["point", "candidate", "mean", "std", "trusted (pred.)", "x_Q", "x_Q 95%",
                 "x_Q direct", "label"]]
        for r in self.rows():
            iv = (f"[{r['x_q_low']:.2f}, {r['x_q_high']:.2f}]"
                  if r["x_q_low"] is not None else "-")
            rows.append([r["point"], r["candidate"], f"{r['mean']:.0f}", f"{r['std']:.0f}",
                         f"{r['trusted_pred_mean']:.0f} +- {r['trusted_pred_std']:.0f}",
                         f"{r['x_q']:.3f}", iv, f"{r['x_q_direct']:.3f}", r["x_q_label"]])
        return text_table(rows) + (f"\nsurrogate: {self.config.surrogate}; r = "
                                   f"{self.reward_range.width:g} ({self.reward_range.source})")


def _fixed(params: Mapping[str, Any], prefix: str, config: SurrogateConfig
           ) -> dict[str, Any]:
    """``params`` without those the design varies."""
    return {k: v for k, v in params.items() if prefix + k not in config.design}


def _candidates(config: SurrogateConfig, solver_params: Mapping[str, Any]
                ) -> tuple[Candidate, ...]:
    return tuple(Candidate(label, TRUSTED_SOLVER, {**params, **solver_params})
                 for label, params in config.candidates)


def surrogate_assessment(config: SurrogateConfig, model_file: Path, seed: int) -> Assessment:
    """The candidates at every evaluation point against the surrogate in ``model_file``.

    A swept ``solver.exploration`` sets the candidates' exploration constant, and the
    surrogate takes the trusted solver's from the candidate (the same value).
    """
    return Assessment(
        ComponentChoice("vip-escort", config.task), _candidates(config, {}),
        SurrogateTrusted(model_file), sweep=Sweep(points=[p for _, p in config.points]),
        episodes=config.episodes, seed=seed, title=config.title)


def direct_check(config: SurrogateConfig, label: str, point: Mapping[str, float],
                 reward_range: fc.RewardRange, seed: int) -> Assessment:
    """The candidates at ``point`` against the trusted solver simulated there, with the
    surrogate's training range declared as x_Q's reward range."""
    task_p, solver_p = _split(point)
    trusted = {**config.trusted, **solver_p}
    return Assessment(
        ComponentChoice("vip-escort", {**config.task, **task_p}),
        _candidates(config, solver_p),
        SimulatedTrusted(TRUSTED_SOLVER, trusted, label=f"depth {trusted['depth']}"),
        episodes=config.episodes, seed=seed, reward_range=reward_range,
        title=f"{config.title}: the trusted solver simulated at {label}")


def planned_runs(config: SurrogateConfig) -> int:
    """The simulations of an experiment: the design, then the candidates at each point
    (surrogate-based), then the trusted solver and the candidates there (direct check,
    the candidates' runs read back from the store)."""
    per_point = len(config.candidates)
    return config.design_points + len(config.points) * (2 * per_point + 1)


def _grid(config: SurrogateConfig, model: Any) -> dict[str, np.ndarray]:
    """The surrogate's predictions over an even grid of the design's ranges."""
    names = list(config.design)
    grid_axes = [np.linspace(*config.design[n], 51 if len(names) == 1 else 31) for n in names]
    mesh = np.meshgrid(*grid_axes, indexing="ij")
    preds = []
    for values in zip(*(m.ravel() for m in mesh), strict=True):
        task_p, solver_p = _split(dict(zip(names, map(float, values), strict=True)))
        task = fc.create("task", "vip-escort", **{**config.task, **task_p})
        preds.append(predict_trusted(model, task, solver_inputs=solver_p).prediction)
    shape = mesh[0].shape
    out = dict(zip(names, grid_axes, strict=True))
    for key in ("mean", "std", "mean_sd"):
        out[key] = np.array([float(getattr(p, key)[0]) for p in preds]).reshape(shape)
    return out


def _point_results(config: SurrogateConfig, result: AssessmentResult,
                   direct: list[AssessmentResult]) -> tuple[PointResult, ...]:
    """One :class:`PointResult` per evaluation point: the surrogate assessment's task
    points are the evaluation points, in order (their task parameters differ)."""
    out = []
    point_labels = list(dict.fromkeys(c.point for c in result.candidates))
    for (label, point), at, check in zip(config.points, point_labels, direct, strict=True):
        cands = [c for c in result.candidates if c.point == at]
        predicted = next(t.run for t in result.trusted if t.point == at)
        names = [name for name, _ in config.candidates]
        in_domain = not any(f.code == OUT_OF_DOMAIN for c in cands for f in c.report.flags)
        out.append(PointResult(
            label, dict(point), predicted, in_domain, check.trusted[0].run,
            {n: c.run for n, c in zip(names, cands, strict=True)},
            {n: c.report["x_Q"] for n, c in zip(names, cands, strict=True)},
            {n: c.report["x_Q"] for n, c in zip(names, check.candidates, strict=True)},
            {n: c.report["x_O"] for n, c in zip(names, cands, strict=True)}))
    return tuple(out)


def _check_points(config: SurrogateConfig) -> None:
    tasks = [tuple(sorted(_split(p)[0].items())) for _, p in config.points]
    if len(set(tasks)) != len(tasks):
        raise ParameterError(f"experiment {config.key}: evaluation points must differ in "
                             "their task parameters")


def run_surrogate_experiment(config: SurrogateConfig, *, seed: int = 0,
                             workers: int | None = None, store: ResultStore | None = None,
                             folder: Path | None = None,
                             on_run: Callable[[str], Any] | None = None
                             ) -> SurrogateResult:
    """Train the surrogate on the design and save it in ``folder`` (default: a temporary
    folder, removed afterwards), then run the assessments at the evaluation points."""
    _check_points(config)
    if folder is None:
        with tempfile.TemporaryDirectory(prefix="famsec-surrogate-") as tmp:
            return run_surrogate_experiment(config, seed=seed, workers=workers, store=store,
                                            folder=Path(tmp), on_run=on_run)

    def tick(_done: int = 0, _total: int = 0) -> None:
        if on_run is not None:
            on_run("design point")

    ds = build_dataset(
        "vip-escort", TRUSTED_SOLVER, axes(config), points=config.design_points,
        episodes=config.episodes, seed=seed,
        method="grid" if len(config.design) == 1 else "halton",
        task_params=_fixed(config.task, TASK, config), solver_params=_fixed(
            config.trusted, SOLVER, config), store=store, workers=workers, progress=tick)
    model = ds.fit(fc.create("surrogate", config.surrogate,
                             **{"seed": seed, **config.surrogate_params}))
    model_file = folder / MODEL_FILE
    model.save(str(model_file))
    assessment = surrogate_assessment(config, model_file, seed)
    plan = assessment.plan(source=f"experiment {config.key}")
    result = run_assessment(plan, workers=workers, store=store, progress=False,
                            on_run=on_run)
    rr = ds.reward_range
    direct = [run_assessment(direct_check(config, label, point, rr, seed), workers=workers,
                             store=store, progress=False, on_run=on_run,
                             source=f"experiment {config.key}, {label}")
              for label, point in config.points]
    return SurrogateResult(config, ds, plan.surrogate, rr, _grid(config, plan.surrogate),
                           _point_results(config, result, direct), seed, model_file,
                           assessment, result, tuple(direct))


def _write_assessment(path: Path, result: SurrogateResult) -> None:
    """The surrogate-based assessment as a file beside its model file (a relative path
    when they share a folder, so ``famsec run`` can run it again from there)."""
    a = result.assessment
    model = result.model_file
    if isinstance(a.trusted, SurrogateTrusted) and \
            model.parent.resolve() == path.parent.resolve():
        a = attrs.evolve(a, trusted=attrs.evolve(a.trusted, path=Path(model.name)))
    atomic_write_text(path, a.to_toml())


def surrogate_section(folder: Path, result: SurrogateResult, seed: int, seconds: float,
                      summary: Callable[..., dict[str, Any]]) -> Section:
    """Write experiment 3's or 4's data, summary and figures; return its report section."""
    cfg = result.config
    rows = result.rows()
    write_csv(folder / "results.csv", rows)
    _write_assessment(folder / "assessment.toml", result)
    ds = result.dataset
    write_csv(folder / "training.csv",
              [{**p, "seed": int(seed_), "mean": float(m), "std": float(s)} for p, seed_, m, s in
               zip(result.train_points, ds.seeds, ds.mean, ds.std, strict=True)])
    claims = claims_for(cfg.key, result.xq_results())
    rr = result.reward_range
    write_json(folder / "summary.json", summary(
        cfg, seed, seconds, reward_range=rr.to_json(), results=rows,
        points={label: dict(p) for label, p in cfg.points},
        claims=[attrs.asdict(c) for c in claims]))
    def draw(figures: ModuleType) -> list[Path]:
        surrogate = (figures.surrogate_curve_figure if len(cfg.design) == 1
                     else figures.surrogate_heatmap_figure)
        return [figures.save(surrogate(result), folder / "surrogate.png"),
                figures.save(figures.candidates_figure(result), folder / "candidates.png")]

    figs = draw_figures(draw)
    pts = "; ".join(f"{label}: " + ", ".join(f"{k} = {v:g}" for k, v in p.items())
                    for label, p in cfg.points)
    intro = (f"Trusted solver MCTS depth {cfg.trusted['depth']} "
             f"({cfg.trusted['iterations']} iterations), learned by the {cfg.surrogate} "
             f"surrogate from {cfg.design_points} design points of {cfg.episodes} episodes "
             f"(saved as {MODEL_FILE}, the trusted reference of assessment.toml); "
             f"evaluation points {pts}. Reward range for x_Q: r = {rr.high:g} - "
             f"({rr.low:g}) = {rr.width:g} ({rr.source}). 'x_q_direct' compares with the "
             "trusted solver simulated directly at the point (a check on the surrogate).")
    if cfg.key == "4":
        intro += (" A and B are our choice (the paper's figure that places them is lost): a "
                  "slippery network with little exploration and a reliable one with much; B "
                  "was moved from e_mcts 1000 to 800, inside the design, after a first quick "
                  "run. Their verdicts are therefore not independent evidence for the paper's "
                  "claims.")
    notes = [f"{p.label}: P(exit) trusted (direct) {_exit_rate(p.direct):.2f}, "
             + ", ".join(f"{c} {_exit_rate(d):.2f}" for c, d in p.candidates.items())
             for p in result.points]
    cols = ["point", "candidate", "mean", "std", "trusted_pred_mean", "trusted_pred_std",
            "trusted_direct_mean", "x_q", "x_q_low", "x_q_high", "x_q_label", "x_q_direct",
            "x_o"]
    flags = [f for p in result.points for c in p.candidates
             for f in result_flags(f"{c} @ {p.label}", p.x_q[c], p.x_o[c])]
    return Section(cfg.key, cfg.title, intro, rows, cols, figs, claims, notes=notes,
                   seconds=seconds, flags=flags)


def _exit_rate(dist: fc.RewardDistribution) -> float:
    return dist.outcome_counts().get("exit", 0) / max(dist.n, 1)
