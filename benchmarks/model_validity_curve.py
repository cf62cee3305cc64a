"""x_M on the VIP escort against a p_trans mismatch dp, for several window sizes.

Transitions are random-action walks on the original network (uniform actions, restart
after every episode). Two designs:

- ``model``: the world has p_trans = P (0.7 by default) and is scored against models with
  p_trans = P + dp (the agent's model is wrong by dp);
- ``world``: the agent's model has p_trans = P and the world's p_trans is P + dp (the
  world drifts away from a fixed model, SPEC section 6's example).

For each (dp, window) the script reports the median and 10%/90% quantiles of x_M over
independent windows and the detection rate: the fraction of windows whose
Cramer-von Mises statistic exceeds its 5% critical value (0.46136, the limiting value;
accurate for windows of 100 or more). The smallest mismatch a window detects is the
smallest |dp| on the grid, on each side, with a detection rate of at least 80%.

    .venv/bin/python benchmarks/model_validity_curve.py [--reps 200] [--p 0.7]

Prints one readable line per design and window to stderr, then a JSON object to stdout.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

import famsec_core as fc
from famsec_model_validity import TabularTransitionModel
from famsec_model_validity.factor import DEFAULT_HALF_DISTANCE
from famsec_model_validity.uniformity import CVM_CRITICAL_5PCT, cvm_batch, to_confidence

WINDOWS = (100, 200, 500, 1000, 2000)


def vip(p: float) -> fc.Task:
    return fc.create("task", "vip-escort", network="original", p_trans=float(p))


def walks(task: fc.Task, reps: int, length: int, rng: np.random.Generator) -> np.ndarray:
    """(reps, length, 3) state index, action, next-state index of random-action walks.

    All walks step in lockstep; a step is the tabular sampling convention (one uniform
    draw, inverse CDF over the row in stored order), vectorised by searching the row
    number plus the uniform draw in the row number plus the within-row cumulative sums.
    """
    mdp = task.tabular()
    ptr, m = mdp.row_ptr, mdp.n_actions
    rows_of = np.repeat(np.arange(mdp.n_states * m), np.diff(ptr))
    within = mdp.prob
    cum = np.empty_like(within)
    for r0, r1 in zip(ptr[:-1], ptr[1:]):  # cumulative sums within each row
        cum[r0:r1] = np.cumsum(within[r0:r1])
    key = rows_of + cum
    out = np.empty((reps, length, 3), dtype=np.int64)
    s = np.full(reps, mdp.initial_state, dtype=np.int64)
    for i in range(length):
        a = rng.integers(m, size=reps)
        row = s * m + a
        k = np.searchsorted(key, row + rng.random(reps), side="right")
        k = np.minimum(k, ptr[row + 1] - 1)
        s2 = mdp.next_state[k]
        out[:, i, 0], out[:, i, 1], out[:, i, 2] = s, a, s2
        s = np.where(mdp.terminal[s2], mdp.initial_state, s2)
    return out


def score(obs: np.ndarray, model: TabularTransitionModel, u: np.ndarray) -> np.ndarray:
    reps, length, _ = obs.shape
    _, less, tie = model.surprise_parts_indices(obs[..., 0].ravel(), obs[..., 1].ravel(),
                                                obs[..., 2].ravel())
    return np.minimum(1.0, less.reshape(reps, length) + u * tie.reshape(reps, length))


def summarise(si: np.ndarray, dp: float) -> list[dict]:
    rows = []
    for n in WINDOWS:
        t, omega2 = cvm_batch(si[:, :n])
        x = to_confidence(omega2, DEFAULT_HALF_DISTANCE)
        q10, q50, q90 = np.quantile(x, [0.1, 0.5, 0.9])
        rows.append({"dp": round(dp, 4), "window": n, "x_m_median": round(float(q50), 4),
                     "x_m_q10": round(float(q10), 4), "x_m_q90": round(float(q90), 4),
                     "x_m_mean": round(float(x.mean()), 4),
                     "omega2_mean": float(omega2.mean()),
                     "detection_rate": round(float(np.mean(t > CVM_CRITICAL_5PCT)), 4)})
    return rows


def run_design(design: str, p: float, grid: np.ndarray, reps: int, seed: int) -> list[dict]:
    length = max(WINDOWS)
    rng = np.random.default_rng((seed, 0 if design == "model" else 1))
    rows = []
    if design == "model":
        obs = walks(vip(p), reps, length, rng)
        u = rng.random((reps, length))
        for q in grid:
            si = score(obs, TabularTransitionModel.from_task(vip(q)), u)
            rows += summarise(si, float(q) - p)
    else:
        model = TabularTransitionModel.from_task(vip(p))
        for q in grid:
            obs = walks(vip(q), reps, length, rng)
            si = score(obs, model, rng.random((reps, length)))
            rows += summarise(si, float(q) - p)
    return rows


def smallest_detected(rows: list[dict]) -> dict[str, float | None]:
    out: dict[str, float | None] = {}
    for n in WINDOWS:
        for side, sign in (("above", 1), ("below", -1)):
            hits = sorted(abs(r["dp"]) for r in rows if r["window"] == n
                          and sign * r["dp"] > 0 and r["detection_rate"] >= 0.8)
            out[f"{n}_{side}"] = hits[0] if hits else None
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=200, help="independent windows per point")
    ap.add_argument("--p", type=float, default=0.7, help="the reference p_trans")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--step", type=float, default=0.025, help="grid step of dp")
    ap.add_argument("--span", type=float, default=0.3, help="largest |dp|")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    lo, hi = max(0.0, args.p - args.span), min(1.0, args.p + args.span)
    grid = np.unique(np.round(np.concatenate([np.arange(args.p, lo - 1e-9, -args.step),
                                              np.arange(args.p, hi + 1e-9, args.step)]), 4))
    result: dict = {"benchmark": "model_validity_curve", "p": args.p, "reps": args.reps,
                    "seed": args.seed, "windows": list(WINDOWS),
                    "half_distance": DEFAULT_HALF_DISTANCE, "designs": {}}
    for design in ("model", "world"):
        rows = run_design(design, args.p, grid, args.reps, args.seed)
        small = smallest_detected(rows)
        result["designs"][design] = {"rows": rows, "smallest_detected": small}
        for n in WINDOWS:
            sub = {r["dp"]: r for r in rows if r["window"] == n}
            marks = [dp for dp in sorted(sub) if abs(dp * 10 - round(dp * 10)) < 1e-6]
            line = " ".join(f"{dp:+.1f}:{sub[dp]['x_m_median']:+.2f}" for dp in marks)
            print(f"{design:5s} window {n:4d}: median x_M {line} | 80% detection at |dp| >= "
                  f"{small[f'{n}_below']} below, {small[f'{n}_above']} above", file=sys.stderr)
    result["seconds"] = round(time.perf_counter() - t0, 2)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
