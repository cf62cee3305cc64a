"""Validation of the surrogates on the paper's experiment 3: accuracy, speed, x_Q.

Experiment 3: the original network, p_trans in [0, 1], discount 0.95, rewards
2000 / -2000 / -100, at most 100 steps; trusted solver MCTS depth 8, 1000 iterations,
exploration 1000; candidates MCTS depth 3 and depth 1 (same iterations and exploration).

1. Training data: a scrambled Sobol design of ``--points`` p_trans values, ``--episodes``
   trusted episodes each (seed ``--seed``).
2. Held-out tasks: a grid of ``--heldout`` p_trans values in [0.02, 0.98], simulated
   directly with the trusted solver (another seed).
3. For each surrogate (gp, xgboost, mlp at their defaults): fit time, predict time (median
   of ``--repeats``), held-out R^2 and RMSE of the mean and std against the directly
   simulated values, and the RMSE that Monte-Carlo noise of the held-out estimates alone
   would give (sqrt of the mean of s^2 / E for the mean, s^2 / (2 (E - 1)) for the std);
   the coverage of the surrogate's own 95% band (predicted +- 1.96 sqrt(sd^2 + MC var)).
4. x_Q agreement: at every held-out task, each candidate is simulated once; x_Q is
   computed (a) directly against the held-out trusted samples and (b) against the
   surrogate's prediction (``famsec_core.trusted_prediction.predict_trusted``, with the same
   candidate samples), both with the surrogate's reward range. dx_Q = (b) - (a). Monte-Carlo
   noise of (a) is measured by bootstrapping the trusted samples with the candidate fixed
   (sd_mc); |dx_Q| / sd_mc tells surrogate error (large) from noise (about 1 or less).
   Also: whether (b) falls inside (a)'s 95% bootstrap interval.
5. The paper's two evaluation points, p_trans = 0.25 and 0.75 (section 5, experiment 3):
   x_Q of each candidate via each surrogate, and directly, with their verbal labels.
6. With ``--scaling``: fit and predict times on synthetic one-feature data of 250, 1000
   and 2000 tasks (the GP's cost grows as n^3).

Simulations go through the result store, so a rerun only refits and recomputes.

    .venv/bin/python benchmarks/surrogate_validation.py [--points 64] [--episodes 250]
        [--heldout 21] [--quick] [--surrogates gp,xgboost,mlp] [--out FILE]

Prints one JSON object, then readable lines. Timings taken while other jobs run on the
machine are pessimistic.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from typing import Any

import numpy as np

import famsec_core as fc
from famsec_core.datasets import build_dataset, point_seed
from famsec_core.engine import simulate
from famsec_core.evidence import SolverQualityEvidence
from famsec_core.store import ResultStore
from famsec_core.trusted_prediction import predict_trusted
from famsec_core.values import RewardDistribution, to_jsonable

TASK = {"network": "original", "discount": 0.95, "rwd_exit": 2000.0, "rwd_caught": -2000.0,
        "rwd_sense": -100.0, "max_steps": 100}
TRUSTED = {"depth": 8, "iterations": 1000, "exploration": 1000.0}
CANDIDATES = {"depth 3": {"depth": 3, "iterations": 1000, "exploration": 1000.0},
              "depth 1": {"depth": 1, "iterations": 1000, "exploration": 1000.0}}


def _r2(y: np.ndarray, p: np.ndarray) -> float:
    return 1.0 - float(np.sum((y - p) ** 2)) / float(np.sum((y - y.mean()) ** 2))


def _rmse(y: np.ndarray, p: np.ndarray) -> float:
    return float(np.sqrt(np.mean((y - p) ** 2)))


def _xq_mc_sd(trusted: np.ndarray, cand: RewardDistribution, r: float, B: int = 1000,
              seed: int = 0) -> float:
    """sd of the direct x_Q over bootstrap resamples of the trusted samples only."""
    from famsec_solver_quality.solver_quality import solver_quality

    rng = np.random.default_rng(seed)
    idx = rng.integers(0, trusted.size, size=(B, trusted.size))
    tt = trusted[idx]
    xq = solver_quality(tt.mean(axis=1), tt.std(axis=1, ddof=1), cand.mean, cand.std, r).x_q
    return float(np.std(xq, ddof=1))


def accuracy(sur: Any, held: Any, repeats: int) -> dict[str, Any]:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        pred = sur.predict(held.X)
        times.append(time.perf_counter() - t0)
    E = held.episodes
    m, s = held.mean, held.std
    mc_mean = np.sqrt(s**2 / E)
    mc_std = np.sqrt(s**2 / (2 * (E - 1)))
    cover_m = np.abs(pred.mean - m) <= 1.96 * np.sqrt(pred.mean_sd**2 + mc_mean**2)
    cover_s = np.abs(pred.std - s) <= 1.96 * np.sqrt(pred.std_sd**2 + mc_std**2)
    return {
        "predict_ms": 1e3 * statistics.median(times), "n_heldout": held.n,
        "mean": {"r2": _r2(m, pred.mean), "rmse": _rmse(m, pred.mean),
                 "rmse_mc_noise": float(np.sqrt(np.mean(mc_mean**2))),
                 "coverage95": float(cover_m.mean()),
                 "median_sd": float(np.median(pred.mean_sd))},
        "std": {"r2": _r2(s, pred.std), "rmse": _rmse(s, pred.std),
                "rmse_mc_noise": float(np.sqrt(np.mean(mc_std**2))),
                "coverage95": float(cover_s.mean()),
                "median_sd": float(np.median(pred.std_sd))},
        "in_domain": float(np.mean(pred.in_domain)),
    }


def agreement(sur: Any, held: Any, cands: dict[str, RewardDistribution], tasks: list[Any],
              solvers: dict[str, Any], rr: fc.RewardRange, xq: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for label, runs in cands.items():
        rows = []
        for i, task in enumerate(tasks):
            cand = runs[i]
            trusted = RewardDistribution.from_samples(held.samples[i])
            direct = xq.assess(SolverQualityEvidence(candidate=cand, trusted=trusted,
                                                     reward_range=rr))
            predicted = predict_trusted(sur, task, solvers[label]).distribution()
            via = xq.assess(SolverQualityEvidence(candidate=cand, trusted=predicted,
                                                  reward_range=sur.metadata.reward_range))
            sd_mc = _xq_mc_sd(held.samples[i], cand, rr.width, seed=i)
            rows.append({"p_trans": float(held.design[i, 0]), "direct": direct.value,
                         "direct_label": direct.label, "surrogate_label": via.label,
                         "direct_interval": [direct.interval.low, direct.interval.high],
                         "surrogate": via.value,
                         "surrogate_interval": [via.interval.low, via.interval.high],
                         "dx": via.value - direct.value, "sd_mc": sd_mc,
                         "in_direct_interval": direct.interval.low <= via.value
                         <= direct.interval.high,
                         "in_domain": via.inputs["surrogate"]["in_domain"]})
        dx = np.array([r["dx"] for r in rows])
        z = dx / np.maximum([r["sd_mc"] for r in rows], 1e-12)
        out[label] = {
            "frac_abs_dx_lt_0.05": float(np.mean(np.abs(dx) < 0.05)),
            "median_abs_dx": float(np.median(np.abs(dx))), "max_abs_dx": float(np.abs(dx).max()),
            "frac_in_direct_interval": float(np.mean([r["in_direct_interval"] for r in rows])),
            "median_sd_mc": float(np.median([r["sd_mc"] for r in rows])),
            "frac_abs_dx_lt_2sd_mc": float(np.mean(np.abs(z) < 2)),
            "rows": rows}
    return out


def scaling(names: list[str], repeats: int) -> dict[str, Any]:
    """Fit and predict times on synthetic one-feature data of growing size."""
    out: dict[str, Any] = {}
    for n in (250, 1000, 2000):
        rng = np.random.default_rng(n)
        X = rng.random((n, 1))
        mean = 1500 * np.sin(3 * X[:, 0]) + rng.normal(0, 100, n)
        std = 800 + 500 * X[:, 0] + rng.normal(0, 50, n)
        for name in names:
            t0 = time.perf_counter()
            sur = fc.create("surrogate", name).fit(X, mean, std, ["x"])
            fit_s = time.perf_counter() - t0
            times = []
            for _ in range(repeats):
                t1 = time.perf_counter()
                sur.predict(X[:100])
                times.append(time.perf_counter() - t1)
            out.setdefault(name, {})[str(n)] = {"fit_s": fit_s,
                                               "predict_ms_100": 1e3 * statistics.median(times)}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, default=64)
    ap.add_argument("--episodes", type=int, default=250)
    ap.add_argument("--heldout", type=int, default=21)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=5, help="predict timings (median)")
    ap.add_argument("--fit-repeats", type=int, default=3, help="fit timings (median)")
    ap.add_argument("--scaling", action="store_true", help="also time 250/1000/2000 tasks")
    ap.add_argument("--surrogates", default="gp,xgboost,mlp")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--quick", action="store_true",
                    help="16 points, 60 episodes, 6 held-out tasks, 100 MCTS iterations")
    ap.add_argument("--out", help="also write the JSON object to this file")
    args = ap.parse_args(argv)
    trusted, candidates = dict(TRUSTED), {k: dict(v) for k, v in CANDIDATES.items()}
    if args.quick:
        args.points, args.episodes, args.heldout = 16, 60, 6
        for cfg in (trusted, *candidates.values()):
            cfg["iterations"] = 100
    store = ResultStore()
    common = dict(task_params=TASK, solver_params=trusted, store=store, workers=args.workers,
                  progress=None)
    t0 = time.perf_counter()
    train = build_dataset("vip-escort", "mcts", ["p_trans=0:1"], points=args.points,
                          episodes=args.episodes, seed=args.seed, method="sobol", **common)
    held = build_dataset("vip-escort", "mcts", ["p_trans=0.02:0.98"], points=args.heldout,
                         episodes=args.episodes, seed=args.seed + 1000, method="grid",
                         **common)
    paper = build_dataset("vip-escort", "mcts", ["p_trans=0.25:0.75"], points=2,
                          episodes=args.episodes, seed=args.seed + 3000, method="grid",
                          **common)
    solvers = {k: fc.create("solver", "mcts", **v) for k, v in candidates.items()}

    def tasks_of(ds: Any) -> list[Any]:
        return [fc.create("task", "vip-escort", **TASK, p_trans=float(p))
                for p in ds.design[:, 0]]

    def candidates_on(tasks: list[Any], seed: int) -> dict[str, list[RewardDistribution]]:
        return {k: [simulate(t, solvers[k], episodes=args.episodes, seed=point_seed(seed, i),
                             store=store, workers=args.workers, progress=False)
                    for i, t in enumerate(tasks)] for k in solvers}

    tasks, paper_tasks = tasks_of(held), tasks_of(paper)
    cands = candidates_on(tasks, args.seed + 2000)
    paper_cands = candidates_on(paper_tasks, args.seed + 4000)
    sim_s = time.perf_counter() - t0
    rr = train.reward_range
    xq = fc.create("factor", "x_Q")
    result: dict[str, Any] = {
        "experiment": 3, "points": args.points, "episodes": args.episodes,
        "heldout": args.heldout, "seed": args.seed, "quick": args.quick,
        "trusted": trusted, "candidates": candidates, "task": TASK,
        "reward_range": rr.to_json(), "simulation_s": sim_s, "surrogates": {}}
    for name in args.surrogates.split(","):
        fit_times = []
        for _ in range(max(1, args.fit_repeats)):
            sur = fc.create("surrogate", name)
            t1 = time.perf_counter()
            train.fit(sur)
            fit_times.append(time.perf_counter() - t1)
        entry = {"fit_s": statistics.median(fit_times), "fit_s_all": fit_times,
                 "params": sur.params.to_json(sur.options),
                 "fit_notes": list(sur.metadata.fit_notes)}
        entry.update(accuracy(sur, held, args.repeats))
        entry["x_Q"] = agreement(sur, held, cands, tasks, solvers, rr, xq)
        entry["paper_points"] = agreement(sur, paper, paper_cands, paper_tasks, solvers, rr, xq)
        result["surrogates"][name] = entry
    if args.scaling:
        result["scaling"] = scaling(args.surrogates.split(","), args.repeats)
    text = json.dumps(to_jsonable(result), indent=1, allow_nan=False)
    print(text)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
    for name, e in result["surrogates"].items():
        line = (f"{name}: fit {e['fit_s']:.2f} s, predict {e['predict_ms']:.2f} ms/"
                f"{e['n_heldout']} tasks; held-out mean R^2 {e['mean']['r2']:.3f} RMSE "
                f"{e['mean']['rmse']:.0f} (MC noise {e['mean']['rmse_mc_noise']:.0f}), std R^2 "
                f"{e['std']['r2']:.3f} RMSE {e['std']['rmse']:.0f} (MC noise "
                f"{e['std']['rmse_mc_noise']:.0f})")
        for label, a in e["x_Q"].items():
            line += (f"; x_Q {label}: |dx|<0.05 on {a['frac_abs_dx_lt_0.05']:.0%}, median "
                     f"|dx| {a['median_abs_dx']:.3f}, in direct CI "
                     f"{a['frac_in_direct_interval']:.0%}")
        print(line)
        for label, a in e["paper_points"].items():
            print("  " + label + ": " + "; ".join(
                f"p_trans {r['p_trans']:.2f} x_Q {r['surrogate']:.3f} ({r['surrogate_label']}) "
                f"vs direct {r['direct']:.3f} ({r['direct_label']})" for r in a["rows"]))
    for name, sizes in result.get("scaling", {}).items():
        print(f"{name} scaling: " + ", ".join(f"n={n} fit {v['fit_s']:.2f} s"
                                              for n, v in sizes.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
