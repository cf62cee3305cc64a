"""QMDP against the clairvoyant reference on the escort with sensors, and their throughput.

Two measurements, both on the original network (13 nodes, the authors' nine sensors) or,
with ``--network medium``, the medium one (45 nodes, its default 31 sensors); tp 0.85, fp
0.15, p_trans 0.8, max_steps 100, the pursuer's start uniform over every node but the UGV's
start and the exit (the agent's prior the same):

1. **Quality**: an assessment with QMDP as the candidate and the clairvoyant policy
   (value iteration shown the pursuer) as the trusted reference, ``--episodes`` episodes
   each from the same seed (paired: both face the same pursuer, slips and sensor draws),
   x_Q with its bootstrap interval (``--resamples``) and the reward range of the two runs;
   the mean rewards with normal 95% intervals (mean +- 1.96 s / sqrt(n)); the outcome
   counts. Also, at the same seed and size, QMDP with the pursuer's start known (the
   paper's MDP start) against the clairvoyant there.
2. **Throughput**: whole compiled episodes per second (``Solver.run_episodes``, not
   recorded, after a warm-up call that compiles and solves) of ``qmdp``, ``clairvoyant``
   and, on the fully observed ``vip-escort`` (same network, known start), the value
   iteration runner; the median of ``--repeats`` runs of ``--batch`` episodes each.

    .venv/bin/python benchmarks/pomdp_solvers.py [--network original|medium] [--episodes N]
        [--batch B] [--repeats R]

Prints one JSON object, then readable lines.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

import numpy as np

import famsec_core as fc
from famsec_core.assessment import Assessment, Candidate, ComponentChoice, SimulatedTrusted
from famsec_core.seeding import EpisodeSeeds


def _interval(samples: np.ndarray) -> list[float]:
    half = 1.96 * float(samples.std(ddof=1)) / float(np.sqrt(samples.size))
    mean = float(samples.mean())
    return [round(mean - half, 1), round(mean + half, 1)]


def quality(network: dict[str, Any], world_start: str, episodes: int, resamples: int,
            seed: int) -> dict[str, Any]:
    """x_Q of QMDP with the clairvoyant policy trusted, and the two runs' summaries."""
    a = Assessment(task=ComponentChoice("vip-escort-sensors",
                                        {**network, "world_start": world_start}),
                   candidates=(Candidate("QMDP", "qmdp", {}),),
                   trusted=SimulatedTrusted("clairvoyant", label="clairvoyant"),
                   factors={"x_Q": ComponentChoice("solver-quality",
                                                   {"resamples": resamples})},
                   episodes=episodes, seed=seed)
    result = a.run(progress=False, store=None)
    x_q = result["QMDP"]["x_Q"]
    task = fc.create("task", "vip-escort-sensors", **network, world_start=world_start)
    out: dict[str, Any] = {"world_start": world_start, "episodes": episodes,
                           "x_Q": x_q.value, "x_Q_label": x_q.label,
                           "x_Q_interval": None if x_q.interval is None else
                           [x_q.interval.low, x_q.interval.high],
                           "reward_range": [x_q.inputs["reward_range"]["low"],
                                            x_q.inputs["reward_range"]["high"]]}
    for name in ("qmdp", "clairvoyant"):
        dist = fc.simulate(task, fc.create("solver", name), episodes=episodes, seed=seed,
                           progress=False)
        out[name] = {"mean": dist.mean, "mean_95": _interval(dist.samples),
                     "std": float(dist.samples.std(ddof=1)),
                     "outcomes": fc.engine.outcome_counts(dist, task)}
    return out


def throughput(network: dict[str, Any], batch: int, repeats: int
               ) -> dict[str, dict[str, float]]:
    """Compiled episodes (and steps) per second of each runner (medians of ``repeats``)."""
    runs = {
        "qmdp": (fc.create("task", "vip-escort-sensors", **network, world_start="uniform"),
                 fc.create("solver", "qmdp")),
        "clairvoyant": (fc.create("task", "vip-escort-sensors", **network,
                                  world_start="uniform"), fc.create("solver", "clairvoyant")),
        "value-iteration (vip-escort)": (fc.create("task", "vip-escort", **network),
                                         fc.create("solver", "value-iteration")),
    }
    out = {}
    for label, (task, solver) in runs.items():
        solver.run_episodes(task, EpisodeSeeds(99, 0, 10), 100, False)  # compile, solve
        rates, step_rates = [], []
        for r in range(repeats):
            seeds = EpisodeSeeds(r, 0, batch)
            t0 = time.perf_counter()
            table = solver.run_episodes(task, seeds, 100, False)
            seconds = time.perf_counter() - t0
            rates.append(batch / seconds)
            step_rates.append(float(table.steps.sum()) / seconds)
        out[label] = {"episodes_per_second": statistics.median(rates),
                      "steps_per_second": statistics.median(step_rates)}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=500)
    ap.add_argument("--resamples", type=int, default=2000)
    ap.add_argument("--batch", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--network", default="original", choices=("original", "medium"))
    args = ap.parse_args()
    network = {"network": args.network, "p_trans": 0.8}
    report = {"network": args.network,
              "quality": [quality(network, w, args.episodes, args.resamples, args.seed)
                          for w in ("uniform", "known")],
              "throughput": throughput(network, args.batch, args.repeats)}
    print(json.dumps(report, indent=1))
    for q in report["quality"]:
        iv, qm, cl = q["x_Q_interval"], q["qmdp"], q["clairvoyant"]
        print(f"start {q['world_start']}: x_Q {q['x_Q']:.3f} [{iv[0]:.3f}, {iv[1]:.3f}] "
              f"({q['x_Q_label']}, range {q['reward_range']}); "
              f"QMDP mean {qm['mean']:.0f} {qm['mean_95']} {qm['outcomes']}, "
              f"clairvoyant mean {cl['mean']:.0f} {cl['mean_95']} {cl['outcomes']}")
    for label, rate in report["throughput"].items():
        print(f"{label}: {rate['episodes_per_second']:,.0f} episodes/s, "
              f"{rate['steps_per_second']:,.0f} steps/s")


if __name__ == "__main__":
    main()
