"""Matplotlib figures of the experiments, written as PNG files (the Agg backend)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from famsec_core.atomic_files import atomic_write_bytes

if TYPE_CHECKING:
    from .pomdp import SensorsResult
    from .surrogate_experiments import SurrogateResult
    from .sweeps import SweepResult

__all__ = ["sweep_xq_figure", "sweep_distribution_figure", "pomdp_xq_figure",
           "pomdp_sensors_figure", "save"]

TRUSTED = "#1f77b4"
CANDIDATE = "#d62728"
BAND_EDGES = (0.25, 0.6, 0.95, 1.05, 1.4, 1.75)


def save(fig: Any, path: Path) -> Path:
    """Render ``fig`` to PNG bytes and write them atomically."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return atomic_write_bytes(path, buf.getvalue())


def _bands(ax: Any) -> None:
    ax.axhspan(0.95, 1.05, color="#2ca02c", alpha=0.12, lw=0, label="about as capable")
    for y in BAND_EDGES:
        ax.axhline(y, color="0.8", lw=0.6, zorder=0)
    ax.axhline(1.0, color="0.5", lw=0.8, ls="--", zorder=0)
    ax.set_ylim(0, 2)


def sweep_xq_figure(result: SweepResult) -> Any:
    """x_Q per setting with bootstrap intervals; the trusted setting in blue."""
    settings = result.settings
    labels = [s.label.replace("depth ", "") if result.config.varies == "depth" else s.label
              for s in settings]
    x = np.arange(len(settings))
    vals = np.array([s.x_q.value for s in settings])
    lo = np.array([s.x_q.interval.low if s.x_q.interval else s.x_q.value for s in settings])
    hi = np.array([s.x_q.interval.high if s.x_q.interval else s.x_q.value for s in settings])
    colors = [TRUSTED if s.label == result.config.trusted else CANDIDATE for s in settings]
    fig, ax = plt.subplots(figsize=(max(5.0, 0.6 * len(x) + 2), 3.6))
    _bands(ax)
    ax.errorbar(x, vals, yerr=[vals - lo, hi - vals], fmt="none", ecolor="0.3", capsize=3)
    ax.scatter(x, vals, c=colors, s=40, zorder=3)
    ax.set_xticks(x, labels, rotation=0 if len(x) < 12 else 45)
    ax.set_xlabel("MCTS depth" if result.config.varies == "depth" else "solver")
    ax.set_ylabel("x_Q")
    ax.set_title(f"{result.config.title}\ntrusted: {result.config.trusted} (blue); "
                 f"r = {result.reward_range.width:g}", fontsize=9)
    return fig


def sweep_distribution_figure(result: SweepResult) -> Any:
    """Violin plots of every setting's episode rewards, with means marked."""
    settings = result.settings
    data = [s.distribution.samples for s in settings]
    fig, ax = plt.subplots(figsize=(max(5.0, 0.6 * len(data) + 2), 3.6))
    parts = ax.violinplot(data, showextrema=False, widths=0.8)
    for body, s in zip(parts["bodies"], settings, strict=True):
        body.set_facecolor(TRUSTED if s.label == result.config.trusted else CANDIDATE)
        body.set_alpha(0.45)
    ax.scatter(np.arange(1, len(data) + 1), [s.distribution.mean for s in settings],
               color="k", marker="_", s=200, zorder=3, label="mean")
    ax.set_xticks(np.arange(1, len(data) + 1),
                  [s.label.replace("depth ", "d") for s in settings],
                  **({"rotation": 0} if len(data) < 12 else {"rotation": 45, "ha": "right"}))
    ax.set_ylabel("episode reward (undiscounted)")
    ax.set_title(f"{result.config.title}: reward distributions", fontsize=9)
    ax.legend(loc="lower right", fontsize=8)
    return fig


def distributions_with_xq(ax: Any, samples: Sequence[np.ndarray], labels: Sequence[str],
                          annotations: Sequence[str], trusted_index: int | None) -> None:
    """Violin plots with an x_Q annotation above each (used by the surrogate figures)."""
    parts = ax.violinplot([np.asarray(s) for s in samples], showextrema=False, widths=0.8)
    for i, body in enumerate(parts["bodies"]):
        body.set_facecolor(TRUSTED if i == trusted_index else CANDIDATE)
        body.set_alpha(0.45)
    top = max(float(np.max(s)) for s in samples)
    bottom = min(float(np.min(s)) for s in samples)
    span = max(top - bottom, 1.0)
    ax.set_ylim(bottom - 0.05 * span, top + 0.3 * span)
    for i, text in enumerate(annotations, start=1):
        ax.annotate(text, (i, top + 0.04 * span), ha="center", va="bottom", fontsize=7)
    ax.set_xticks(np.arange(1, len(labels) + 1), labels, fontsize=8)


def surrogate_curve_figure(result: SurrogateResult) -> Any:
    """Experiment 3: the surrogate's mean and std of the trusted solver over p_trans."""
    name = next(iter(result.config.design))
    xs = result.grid[name]
    mean, std, sd = result.grid["mean"], result.grid["std"], result.grid["mean_sd"]
    tx = np.array([p[name] for p in result.train_points])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.0, 5.2), sharex=True)
    ax1.fill_between(xs, mean - std, mean + std, color=TRUSTED, alpha=0.15,
                     label="predicted mean +- std")
    ax1.fill_between(xs, mean - 2 * sd, mean + 2 * sd, color=TRUSTED, alpha=0.35,
                     label="surrogate uncertainty (2 sd)")
    ax1.plot(xs, mean, color=TRUSTED)
    ax1.scatter(tx, result.dataset.mean, s=12, color="k", zorder=3, label="training means")
    for p in result.points:
        ax1.axvline(p.point[name], color="0.5", ls=":", lw=1)
        for c, d in p.candidates.items():
            ax1.errorbar(p.point[name], d.mean, yerr=d.std, fmt="o", ms=4, capsize=3,
                         color=CANDIDATE, alpha=0.8)
            ax1.annotate(f"{c}: x_Q={p.x_q[c].value:.2f}", (p.point[name], d.mean),
                         textcoords="offset points", xytext=(5, 0), fontsize=7)
    ax1.set_ylabel("trusted reward mean")
    ax1.legend(fontsize=7, loc="lower right")
    ax2.plot(xs, std, color=TRUSTED, label="predicted std")
    ax2.scatter(tx, result.dataset.std, s=12, color="k", zorder=3, label="training stds")
    ax2.set_xlabel(name.removeprefix("task."))
    ax2.set_ylabel("trusted reward std")
    ax2.legend(fontsize=7)
    ax1.set_title(f"{result.config.title}\nsurrogate: {result.config.surrogate}", fontsize=9)
    return fig


def surrogate_heatmap_figure(result: SurrogateResult) -> Any:
    """Experiment 4: heat maps of the predicted mean and std, points A and B marked."""
    nx_, ny_ = list(result.config.design)
    xs, ys = result.grid[nx_], result.grid[ny_]
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.0))
    for ax, key in zip(axes, ("mean", "std"), strict=True):
        im = ax.pcolormesh(xs, ys, result.grid[key].T, shading="auto", cmap="viridis")
        fig.colorbar(im, ax=ax, label=f"predicted trusted {key}")
        ax.scatter([p[nx_] for p in result.train_points], [p[ny_] for p in result.train_points],
                   s=6, color="w", alpha=0.6)
        for p in result.points:
            ax.scatter(p.point[nx_], p.point[ny_], marker="*", s=160, color=CANDIDATE,
                       edgecolor="k")
            text = p.label + "".join(f"\n{c}: x_Q={r.value:.2f}" for c, r in p.x_q.items())
            high = p.point[ny_] > ys[0] + 0.7 * (ys[-1] - ys[0])
            right = p.point[nx_] > xs[0] + 0.7 * (xs[-1] - xs[0])
            ax.annotate(text, (p.point[nx_], p.point[ny_]), textcoords="offset points",
                        xytext=(-8 if right else 8, -8 if high else 8), fontsize=7,
                        color="w", ha="right" if right else "left",
                        va="top" if high else "bottom",
                        bbox={"boxstyle": "round", "fc": "k", "alpha": 0.45, "lw": 0})
        ax.set_xlabel(nx_.removeprefix("task."))
        ax.set_ylabel(ny_.removeprefix("solver."))
    fig.suptitle(f"{result.config.title} (surrogate: {result.config.surrogate})", fontsize=9)
    fig.tight_layout()
    return fig


def candidates_figure(result: SurrogateResult) -> Any:
    """Per evaluation point: the candidates' simulated distributions with x_Q annotated."""
    fig, axes = plt.subplots(1, len(result.points), figsize=(4.2 * len(result.points), 3.6),
                             squeeze=False)
    for ax, p in zip(axes[0], result.points, strict=True):
        labels = ["trusted (direct)", *p.candidates]
        samples = [p.direct.samples, *(d.samples for d in p.candidates.values())]
        notes = [f"pred. {p.predicted.mean:.0f}+-{p.predicted.std:.0f}",
                 *(f"x_Q={p.x_q[c].value:.2f}\n{p.x_q[c].label}" for c in p.candidates)]
        distributions_with_xq(ax, samples, labels, notes, trusted_index=0)
        ax.set_title(p.label, fontsize=9)
        ax.set_ylabel("episode reward")
    fig.suptitle(result.config.title, fontsize=9)
    fig.tight_layout()
    return fig


def pomdp_xq_figure(result: SweepResult) -> Any:
    """The pomdp comparison: POMCP's x_Q over its iteration budget, one line per depth, with
    intervals; the other settings (QMDP, the clairvoyant reference) as labelled lines."""
    pomcp = [s for s in result.settings if s.solver == "pomcp"]
    others = [s for s in result.settings if s.solver != "pomcp"]
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    _bands(ax)
    depths = sorted({int(s.solver_params["depth"]) for s in pomcp})
    cmap = plt.get_cmap("viridis")
    for i, depth in enumerate(depths):
        row = sorted((s for s in pomcp if s.solver_params["depth"] == depth),
                     key=lambda s: s.solver_params["iterations"])
        its = np.array([s.solver_params["iterations"] for s in row], dtype=float)
        vals = np.array([s.x_q.value for s in row])
        lo = np.array([s.x_q.interval.low if s.x_q.interval else s.x_q.value for s in row])
        hi = np.array([s.x_q.interval.high if s.x_q.interval else s.x_q.value for s in row])
        shift = 1.0 + 0.04 * (i - (len(depths) - 1) / 2)     # keep the error bars apart
        color = cmap(i / max(len(depths) - 1, 1) * 0.85)
        ax.errorbar(its * shift, vals, yerr=[vals - lo, hi - vals], color=color, marker="o",
                    ms=4, capsize=3, label=f"POMCP depth {depth}")
    styles = ("--", ":", "-.")
    for j, s in enumerate(others):
        trusted = s.label == result.config.trusted
        ax.axhline(s.x_q.value, color=TRUSTED if trusted else "0.2", lw=1.2,
                   ls=styles[j % len(styles)],
                   label=f"{s.label}{' (trusted)' if trusted else ''}: {s.x_q.value:.2f}")
    ax.set_xscale("log")
    ax.set_xlabel("POMCP iterations per decision")
    ax.set_ylabel("x_Q")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(f"{result.config.title}\ntrusted: {result.config.trusted}; "
                 f"r = {result.reward_range.width:g}", fontsize=9)
    return fig


def pomdp_sensors_figure(result: SensorsResult) -> Any:
    """The sensor sweep: x_O over tp with intervals (top), P(exit) and P(caught) (bottom),
    per solver; the clairvoyant reference does not use the sensors."""
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.0, 5.4), sharex=True)
    colors = (CANDIDATE, "0.3", TRUSTED)
    for i, label in enumerate(result.config.labels):
        row = result.of(label)
        tp = np.array([s.tp for s in row])
        vals = np.array([s.x_o.value for s in row])
        lo = np.array([s.x_o.interval.low if s.x_o.interval else s.x_o.value for s in row])
        hi = np.array([s.x_o.interval.high if s.x_o.interval else s.x_o.value for s in row])
        color = colors[i % len(colors)]
        ls = "-" if i == 0 else "--"
        ax1.errorbar(tp, vals, yerr=[vals - lo, hi - vals], color=color, ls=ls, marker="o",
                     ms=4, capsize=3, label=label)
        ax2.plot(tp, [s.outcome_rate("exit") for s in row], color=color, ls=ls, marker="o",
                 ms=4, label=f"{label}: P(exit)")
        ax2.plot(tp, [s.outcome_rate("caught") for s in row], color=color, ls=ls, marker="x",
                 ms=5, alpha=0.7, label=f"{label}: P(caught)")
    for y in (-0.5, -0.1, 0.1, 0.5):            # the x_O verbal scale's edges
        ax1.axhline(y, color="0.8", lw=0.6, zorder=0)
    ax1.set_ylim(-1, 1)
    ax1.set_ylabel("x_O (theta = 0)")
    ax1.legend(fontsize=7, loc="lower right")
    ax2.set_ylim(0, 1)
    ax2.set_xlabel("sensor detection probability tp (false alarms fp = 1 - tp)")
    ax2.set_ylabel("outcome rate")
    ax2.legend(fontsize=7, loc="center right")
    ax1.set_title(result.config.title, fontsize=9)
    return fig
