"""How much pairing the trusted and candidate runs narrows x_Q: its sd over seeds.

Two runs with the same seed face the same environment draws episode for episode (each
episode's environment, world and policy streams are spawned from its own seed sequence),
so their rewards are correlated and x_Q, which compares the two distributions, varies
less from seed to seed than when the candidate has a seed of its own. For each seed
``s`` of ``--seeds`` this simulates the trusted solver with seed ``s`` and each candidate
with seed ``s`` (*paired*) and with seed ``s + OFFSET`` (*unpaired*: the candidate's draws
have nothing to do with the trusted run's), and reports, per comparison, the sd of x_Q
over the seeds, paired and unpaired, their ratio, the mean per-episode reward correlation,
and the mean width of x_Q's 95% bootstrap interval (paired runs resampled jointly,
unpaired ones independently, as the factor does).

Settings, at the episode counts the experiments use (250, the paper's):

- ``classes``: the solver-class comparison: original network, p_trans 0.8, discount 0.95,
  rewards 2000 / -2000 / -100, MCTS with 2,000 iterations and exploration 2000 at depths
  3 and 10 against value iteration;
- ``experiment-1``: the paper's experiment 1: original network, p_trans 0.7, discount
  0.9, rewards 2000 / -2000 / -200, MCTS with 100 iterations and exploration 1000, depth 3
  against depth 9.

x_Q's reward range r is held fixed per setting (max - min over every episode of every run
of the setting, all seeds), so the sd measures the sampling noise of the distributions
only (the sweeps' own r, over one sweep's runs, moves a little with the seed as well).

    .venv/bin/python benchmarks/paired_xq.py [--json] [--seeds 20] [--episodes 250]

Prints a readable summary, or one JSON object with ``--json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from typing import Any

import numpy as np

import famsec_core as fc
from famsec_core import RewardDistribution, RewardRange, SolverQualityEvidence
from famsec_core.engine import simulate

#: The unpaired candidate's seed is the trusted seed plus this (never a trusted seed).
OFFSET = 1_000_000

SETTINGS: dict[str, dict[str, Any]] = {
    "classes": {
        "task": {"network": "original", "p_trans": 0.8, "discount": 0.95,
                 "rwd_exit": 2000.0, "rwd_caught": -2000.0, "rwd_sense": -100.0,
                 "max_steps": 100},
        "trusted": ("value iteration", "value-iteration", {}),
        "candidates": [(f"mcts depth {d}", "mcts",
                        {"depth": d, "iterations": 2000, "exploration": 2000.0})
                       for d in (3, 10)],
    },
    "experiment-1": {
        "task": {"network": "original", "p_trans": 0.7, "discount": 0.9,
                 "rwd_exit": 2000.0, "rwd_caught": -2000.0, "rwd_sense": -200.0,
                 "max_steps": 100},
        "trusted": ("mcts depth 9", "mcts", {"depth": 9, "iterations": 100,
                                             "exploration": 1000.0}),
        "candidates": [("mcts depth 3", "mcts", {"depth": 3, "iterations": 100,
                                                 "exploration": 1000.0})],
    },
}


def _run(task: Any, solver: Any, episodes: int, seed: int) -> RewardDistribution:
    return simulate(task, solver, episodes=episodes, seed=seed, workers=1, progress=False)


def _x_q(factor: Any, trusted: RewardDistribution, candidate: RewardDistribution,
         rr: RewardRange) -> Any:
    return factor.assess(SolverQualityEvidence(candidate=candidate, trusted=trusted,
                                               reward_range=rr))


def measure(name: str, seeds: int, episodes: int) -> dict[str, Any]:
    setting = SETTINGS[name]
    task = fc.create("task", "vip-escort", **setting["task"])
    t_label, t_name, t_params = setting["trusted"]
    trusted_solver = fc.create("solver", t_name, **t_params)
    t0 = time.process_time()
    trusted = [_run(task, trusted_solver, episodes, s) for s in range(seeds)]
    runs: dict[str, dict[str, list[RewardDistribution]]] = {}
    for label, solver_name, params in setting["candidates"]:
        solver = fc.create("solver", solver_name, **params)
        runs[label] = {"paired": [_run(task, solver, episodes, s) for s in range(seeds)],
                       "unpaired": [_run(task, solver, episodes, s + OFFSET)
                                    for s in range(seeds)]}
    cpu = time.process_time() - t0
    every = np.concatenate([d.samples for d in trusted] +
                           [d.samples for r in runs.values() for ds in r.values() for d in ds])
    rr = RewardRange(float(every.min()), float(every.max()), source="every episode of the "
                     "setting, all seeds")
    factor = fc.create("factor", "solver-quality")
    out: dict[str, Any] = {"trusted": t_label, "episodes": episodes, "seeds": seeds,
                           "reward_range": [rr.low, rr.high], "cpu_s": round(cpu, 1),
                           "comparisons": {}}
    for label, design in runs.items():
        row: dict[str, Any] = {}
        for kind, cands in design.items():
            results = [_x_q(factor, t, c, rr) for t, c in zip(trusted, cands, strict=True)]
            values = np.array([r.value for r in results])
            widths = np.array([r.interval.high - r.interval.low for r in results])
            corr = [float(np.corrcoef(t.samples, c.samples)[0, 1])
                    if t.std > 0 and c.std > 0 else float("nan")
                    for t, c in zip(trusted, cands, strict=True)]
            row[kind] = {"x_q_mean": float(values.mean()), "x_q_sd": float(values.std(ddof=1)),
                         "interval_width_mean": float(widths.mean()),
                         "reward_correlation_mean": float(np.nanmean(corr)),
                         "bootstrap_paired": all(r.inputs["bootstrap"].get("paired", False)
                                                 for r in results)}
        p, u = row["paired"]["x_q_sd"], row["unpaired"]["x_q_sd"]
        row["sd_ratio_unpaired_over_paired"] = u / p if p > 0 else float("inf")
        row["goal_met"] = bool(u >= 2 * p)
        out["comparisons"][label] = row
    return out


def conditions() -> dict[str, Any]:
    return {"load_average": list(os.getloadavg()), "cpus": os.cpu_count(),
            "python": sys.version.split()[0], "machine": platform.machine()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--seeds", type=int, default=20, help="seeds per design (default 20)")
    ap.add_argument("--episodes", type=int, default=250, help="episodes per run (default 250)")
    ap.add_argument("--settings", default=",".join(SETTINGS),
                    help=f"comma-separated settings (default {','.join(SETTINGS)})")
    args = ap.parse_args(argv)
    names = [n for n in args.settings.split(",") if n]
    unknown = [n for n in names if n not in SETTINGS]
    if unknown or args.seeds < 2 or args.episodes < 2:
        print(f"famsec: error: settings {unknown} unknown (known: {', '.join(SETTINGS)}), or "
              f"--seeds {args.seeds} / --episodes {args.episodes} below 2", file=sys.stderr)
        return 2
    before = conditions()
    out: dict[str, Any] = {"settings": {n: measure(n, args.seeds, args.episodes)
                                        for n in names}}
    out["conditions"] = {"before": before, "after": conditions()}
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    for name, res in out["settings"].items():
        print(f"{name}: trusted {res['trusted']}, {res['episodes']} episodes, {res['seeds']} "
              f"seeds, r = [{res['reward_range'][0]:g}, {res['reward_range'][1]:g}], "
              f"{res['cpu_s']} CPU s")
        for label, row in res["comparisons"].items():
            p, u = row["paired"], row["unpaired"]
            print(f"  {label}: sd of x_Q paired {p['x_q_sd']:.4f}, unpaired {u['x_q_sd']:.4f} "
                  f"(ratio {row['sd_ratio_unpaired_over_paired']:.2f}, goal >= 2: "
                  f"{'met' if row['goal_met'] else 'not met'}); mean x_Q {p['x_q_mean']:.3f} / "
                  f"{u['x_q_mean']:.3f}; reward correlation {p['reward_correlation_mean']:.2f} "
                  f"/ {u['reward_correlation_mean']:.2f}; 95% interval width "
                  f"{p['interval_width_mean']:.3f} / {u['interval_width_mean']:.3f}")
    load = out["conditions"]["after"]["load_average"][0]
    print(f"load average {before['load_average'][0]:.2f} before, {load:.2f} after")
    return 0


if __name__ == "__main__":
    sys.exit(main())
