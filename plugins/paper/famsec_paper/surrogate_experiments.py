"""Experiments 3 and 4: a surrogate of the trusted solver, and candidates judged against it.

The trusted solver (MCTS depth 8) is simulated at every point of a design over the varied
parameters (``task.p_trans``, and ``solver.exploration`` in experiment 4); a surrogate
learns its reward mean and std from the task's features plus the varied solver
parameters; the candidates (depths 3 and 1) are simulated at the evaluation points and
compared, by x_Q, with the surrogate's prediction there, with r = r_H - r_L over all
trusted episode rewards of the training data (SPEC section 2). As a check on the
surrogate, the trusted solver is also simulated directly at each evaluation point, and the
report shows x_Q against that direct distribution beside the surrogate-based one.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import attrs
import numpy as np

import famsec_core as fc
from famsec_core.evidence import OutcomeEvidence, SolverQualityEvidence
from famsec_core.store import ResultStore

from . import figures
from .outputs import write_csv, write_json
from .paper_claims import claims_for
from .presets import SurrogateConfig
from .report import Section
from .sweeps import simulate_setting

__all__ = ["PointResult", "SurrogateResult", "run_surrogate_experiment", "design"]

TASK, SOLVER = "task.", "solver."


def design(config: SurrogateConfig, seed: int) -> list[dict[str, float]]:
    """The training points: an even grid in one dimension, scrambled Halton in more."""
    names = list(config.design)
    lows = np.array([config.design[n][0] for n in names])
    highs = np.array([config.design[n][1] for n in names])
    if len(names) == 1:
        unit = np.linspace(0.0, 1.0, config.design_points)[:, None]
    else:
        from scipy.stats import qmc

        unit = qmc.Halton(d=len(names), scramble=True, seed=seed).random(config.design_points)
    pts = lows + unit * (highs - lows)
    return [{n: float(v) for n, v in zip(names, row, strict=True)} for row in pts]


def _split(point: Mapping[str, float]) -> tuple[dict[str, float], dict[str, float]]:
    task = {k[len(TASK):]: v for k, v in point.items() if k.startswith(TASK)}
    solver = {k[len(SOLVER):]: v for k, v in point.items() if k.startswith(SOLVER)}
    return task, solver


def inputs(config: SurrogateConfig, point: Mapping[str, float]) -> fc.Features:
    """The surrogate's inputs at ``point``: task features, then varied solver parameters."""
    task_p, solver_p = _split(point)
    feats = fc.create("task", "vip-escort", **{**config.task, **task_p}).features()
    names = list(feats.names) + [SOLVER + k for k in sorted(solver_p)]
    values = list(feats.values) + [solver_p[k] for k in sorted(solver_p)]
    return fc.Features(tuple(names), np.array(values, dtype=float))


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
    """A surrogate experiment: training data, fitted surrogate, grid and point results."""

    config: SurrogateConfig
    train_points: tuple[Mapping[str, float], ...]
    train_mean: np.ndarray
    train_std: np.ndarray
    surrogate: Any
    reward_range: fc.RewardRange
    grid: Mapping[str, np.ndarray]
    points: tuple[PointResult, ...]
    seed: int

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


def _fit(config: SurrogateConfig, pts: list[dict[str, float]],
         dists: list[fc.RewardDistribution], rr: fc.RewardRange, seed: int) -> Any:
    feats = [inputs(config, p) for p in pts]
    X = np.stack([f.values for f in feats])
    model = fc.create("surrogate", config.surrogate, **{"seed": seed,
                                                        **config.surrogate_params})
    model.fit(X, np.array([d.mean for d in dists]), np.array([d.std for d in dists]),
              feats[0].names, metadata={
                  "reward_range": rr.to_json(),
                  "trusted_solver": {"name": "mcts", "params": dict(config.trusted)},
                  "task": {"name": "vip-escort", "params": dict(config.task)}})
    return model


def _grid(config: SurrogateConfig, model: Any) -> dict[str, np.ndarray]:
    names = list(config.design)
    axes = [np.linspace(*config.design[n], 51 if len(names) == 1 else 31) for n in names]
    mesh = np.meshgrid(*axes, indexing="ij")
    flat = [dict(zip(names, map(float, vals), strict=True))
            for vals in zip(*(m.ravel() for m in mesh), strict=True)]
    X = np.stack([inputs(config, p).values for p in flat])
    pred = model.predict(X)
    shape = mesh[0].shape
    out = {n: a for n, a in zip(names, axes, strict=True)}
    out.update(mean=pred.mean.reshape(shape), std=pred.std.reshape(shape),
               mean_sd=pred.mean_sd.reshape(shape))
    return out


def run_surrogate_experiment(config: SurrogateConfig, *, seed: int = 0,
                             workers: int | None = None, store: ResultStore | None = None,
                             on_setting: Callable[[str], None] | None = None
                             ) -> SurrogateResult:
    """Train the surrogate on the design, then evaluate the candidates at the points."""
    def run(point: Mapping[str, float], solver_params: Mapping[str, Any]
            ) -> fc.RewardDistribution:
        task_p, solver_p = _split(point)
        dist = simulate_setting({**config.task, **task_p}, "mcts",
                                {**solver_params, **solver_p}, episodes=config.episodes,
                                seed=seed, workers=workers, store=store)
        if on_setting is not None:
            on_setting(str(point))
        return dist

    pts = design(config, seed)
    dists = [run(p, config.trusted) for p in pts]
    rr = fc.RewardRange.spanning(*dists, source="min and max of all trusted episode "
                                 "rewards in the surrogate's training data")
    model = _fit(config, pts, dists, rr, seed)
    xq_factor, xo_factor = fc.create("factor", "x_Q"), fc.create("factor", "x_O")
    points = []
    for label, point in config.points:
        pred = model.predict(inputs(config, point).values[None, :])
        predicted = pred.distribution(0)
        direct = run(point, config.trusted)
        cands, xq, xqd, xo = {}, {}, {}, {}
        for cand_label, params in config.candidates:
            d = run(point, params)
            cands[cand_label] = d
            res = xq_factor.assess(SolverQualityEvidence(candidate=d, trusted=predicted,
                                                         reward_range=rr))
            if not bool(pred.in_domain[0]):
                res = attrs.evolve(res, flags=(*res.flags, "surrogate queried outside its "
                                               "training domain"))
            xq[cand_label] = res
            xqd[cand_label] = xq_factor.assess(SolverQualityEvidence(
                candidate=d, trusted=direct, reward_range=rr))
            xo[cand_label] = xo_factor.assess(OutcomeEvidence(d))
        points.append(PointResult(label, dict(point), predicted, bool(pred.in_domain[0]),
                                  direct, cands, xq, xqd, xo))
    return SurrogateResult(config, tuple(pts), np.array([d.mean for d in dists]),
                           np.array([d.std for d in dists]), model, rr, _grid(config, model),
                           tuple(points), seed)


def surrogate_section(folder: Path, result: SurrogateResult, seed: int, seconds: float,
                      summary: Callable[..., dict[str, Any]]) -> Section:
    """Write experiment 3's or 4's data, summary and figures; return its report section."""
    cfg = result.config
    rows = result.rows()
    write_csv(folder / "results.csv", rows)
    write_csv(folder / "training.csv",
              [{**p, "mean": float(m), "std": float(s)} for p, m, s in
               zip(result.train_points, result.train_mean, result.train_std, strict=True)])
    claims = claims_for(cfg.key, result.xq_results())
    rr = result.reward_range
    write_json(folder / "summary.json", summary(
        cfg, seed, seconds, reward_range=rr.to_json(), results=rows,
        points={label: dict(p) for label, p in cfg.points},
        claims=[attrs.asdict(c) for c in claims]))
    if len(cfg.design) == 1:
        figs = [figures.save(figures.surrogate_curve_figure(result), folder / "surrogate.png")]
    else:
        figs = [figures.save(figures.surrogate_heatmap_figure(result),
                             folder / "surrogate.png")]
    figs.append(figures.save(figures.candidates_figure(result), folder / "candidates.png"))
    pts = "; ".join(f"{label}: " + ", ".join(f"{k} = {v:g}" for k, v in p.items())
                    for label, p in cfg.points)
    intro = (f"Trusted solver MCTS depth {cfg.trusted['depth']} "
             f"({cfg.trusted['iterations']} iterations), learned by the {cfg.surrogate} "
             f"surrogate from {cfg.design_points} design points of {cfg.episodes} episodes; "
             f"evaluation points {pts}. Reward range for x_Q: r = {rr.high:g} - "
             f"({rr.low:g}) = {rr.width:g} ({rr.source}). 'x_q_direct' compares with the "
             "trusted solver simulated directly at the point (a check on the surrogate).")
    cols = ["point", "candidate", "mean", "std", "trusted_pred_mean", "trusted_pred_std",
            "trusted_direct_mean", "x_q", "x_q_low", "x_q_high", "x_q_label", "x_q_direct",
            "x_o"]
    return Section(cfg.key, cfg.title, intro, rows, cols, figs, claims, seconds=seconds)
