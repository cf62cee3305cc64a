"""x_M on the VIP escort against a p_trans mismatch dp, for several window sizes.

Transitions are random-action walks on the original network (uniform actions, restart
after every episode). Two designs:

- ``model``: the world has p_trans = P (0.7 by default) and is scored against models with
  p_trans = P + dp (the agent's model is wrong by dp);
- ``world``: the agent's model has p_trans = P and the world's p_trans is P + dp (the
  world drifts away from a fixed model).

For each (dp, window) the script reports, over independent windows, the median, mean and
10%/90% quantiles of x_M and the detection rate (the fraction of windows whose uniformity
test rejects at 5%) for these ways of measuring the distance:

- ``stratified-expected``: the ``surprise-index`` factor's default (strata by tie
  structure, distance averaged over the tie randomisation; test: Fisher's combination of
  the strata's Cramer-von Mises p-values);
- ``stratified-randomised``: the same strata, distance from the randomised indices;
- ``pooled-expected``: all observations pooled, distance averaged over the randomisation;
- ``pooled``: all observations pooled, distance from the randomised indices (the factor
  with ``strata=none estimate=randomised``; test: one Cramer-von Mises test);
- ``pooled-ad``: Anderson-Darling on the pooled indices (detection rate at the limiting
  5% point 2.492; in place of x_M the rows give minus ``(A^2 - 1) / n``, an estimate of
  minus the tail-weighted distance ``int (G - t)^2 / (t (1 - t)) dt``, so that it too
  should fall as the mismatch grows).

The p-values are scipy's (``stats.cramervonmises``, vectorised over windows of one
length), as in the factor. The smallest mismatch a window detects is the smallest |dp| on
the grid, on each side, with a detection rate of at least 80%. ``monotone`` lists, per
variant, design and window, the largest rise of the median x_M as |dp| grows on each side
(0 or negative: monotone). ``null`` checks a correct model over ``--null-reps`` windows
of 100 and 500: each variant's rejection rate, the mean (unbiasedness) and spread of its
distance estimate, and x_M's median, 10% quantile and mean.

    .venv/bin/python benchmarks/model_validity_curve.py [--reps 200] [--p 0.7]

Prints readable lines to stderr, then a JSON object to stdout.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from collections import defaultdict

import numpy as np
from famsec_model_validity import SurpriseIndexFactor
from famsec_model_validity.strata import strata_from_ids, window_distance
from famsec_model_validity.uniformity import (
    cvm_batch,
    expected_cvm,
    fisher_combination,
    to_confidence,
)
from famsec_model_validity.walks import random_action_walks
from scipy import stats

import famsec_core as fc
from famsec_core import TabularTransitionModel

WINDOWS = (100, 200, 500, 1000, 2000)
VARIANTS = ("stratified-expected", "stratified-randomised", "pooled-expected", "pooled",
            "pooled-ad")
AD_CRITICAL_5PCT = 2.492  # upper 5% point of the limiting Anderson-Darling distribution
DEFAULTS = SurpriseIndexFactor().options


def vip(p: float) -> fc.Task:
    return fc.create("task", "vip-escort", network="original", p_trans=float(p))


class Scored:
    """The surprise ingredients and tie-structure ids of a (reps, length) set of walks."""

    def __init__(self, obs: np.ndarray, model: TabularTransitionModel, u: np.ndarray) -> None:
        shape = obs.shape[:2]
        flat = [obs[..., k].ravel() for k in range(3)]
        _, less, tie = model.surprise_parts_indices(*flat)
        self.less, self.tie = less.reshape(shape), tie.reshape(shape)
        self.si = np.minimum(1.0, self.less + u * self.tie)
        ids, self.structures = model.structure_indices(flat[0], flat[1])
        self.ids = ids.reshape(shape)


def _p_values(samples: list[np.ndarray]) -> np.ndarray:
    """scipy's Cramer-von Mises p-value of each sample (batched by length)."""
    out = np.empty(len(samples))
    by_len: dict[int, list[int]] = defaultdict(list)
    for i, x in enumerate(samples):
        by_len[x.size].append(i)
    for which in by_len.values():
        res = stats.cramervonmises(np.stack([samples[i] for i in which]), "uniform", axis=-1)
        out[which] = np.atleast_1d(res.pvalue)
    return out


def _ad(si: np.ndarray) -> np.ndarray:
    s = np.sort(np.clip(si, 1e-12, 1.0 - 1e-12), axis=1)
    n = s.shape[1]
    i = np.arange(1, n + 1)
    return -n - np.mean((2 * i - 1) * (np.log(s) + np.log1p(-s[:, ::-1])), axis=1)


def evaluate(sc: Scored, n: int) -> dict[str, dict[str, np.ndarray]]:
    """x_M (or a distance) and the test's rejection at 5% of each window, per variant."""
    reps = sc.si.shape[0]
    less, tie, si = sc.less[:, :n], sc.tie[:, :n], sc.si[:, :n]
    om = {v: np.empty(reps) for v in VARIANTS}
    samples, owner = [], []
    for r in range(reps):
        strata = strata_from_ids(sc.ids[r, :n], sc.structures,
                                 resolution=DEFAULTS["stratum_resolution"],
                                 min_size=DEFAULTS["min_stratum"])
        for estimate in ("expected", "randomised"):
            om[f"stratified-{estimate}"][r] = window_distance(
                less[r], tie[r], si[r], strata, estimate).omega2
        om["pooled-expected"][r] = expected_cvm(less[r], tie[r])[0]
        for pos in strata.members():
            samples.append(si[r, pos])
            owner.append(r)
    p_strata = _p_values(samples)
    owner_a = np.array(owner)
    fisher = np.array([fisher_combination(p_strata[owner_a == r]) for r in range(reps)])
    _, om["pooled"] = cvm_batch(si)
    p_pooled = np.atleast_1d(stats.cramervonmises(si, "uniform", axis=-1).pvalue)
    a2 = _ad(si)
    om["pooled-ad"] = -(a2 - 1.0) / n
    reject = {"stratified-expected": fisher < 0.05, "stratified-randomised": fisher < 0.05,
              "pooled-expected": p_pooled < 0.05, "pooled": p_pooled < 0.05,
              "pooled-ad": a2 > AD_CRITICAL_5PCT}
    out = {}
    for v in VARIANTS:
        x = om[v] if v == "pooled-ad" else to_confidence(om[v], DEFAULTS["half_distance"])
        out[v] = {"x": x, "omega2": om[v], "reject": reject[v]}
    return out


def shares(sc: Scored) -> dict[str, float]:
    """Share of all observations in each tie structure of the model (as a string)."""
    counts = np.bincount(sc.ids.ravel(), minlength=len(sc.structures)) / sc.ids.size
    out: dict[str, float] = defaultdict(float)
    for st, c in zip(sc.structures, counts):  # structures equal up to rounding merge
        out[str(tuple(round(m, 6) for m in st))] += float(c)
    return {k: round(v, 4) for k, v in out.items()}


def summarise(sc: Scored, dp: float) -> list[dict]:
    rows = [{"variant": "tie-structures", "dp": round(dp, 4), "shares": shares(sc)}]
    for n in WINDOWS:
        for v, res in evaluate(sc, n).items():
            x = res["x"]
            q10, q50, q90 = np.quantile(x, [0.1, 0.5, 0.9])
            rows.append({"variant": v, "dp": round(dp, 4), "window": n,
                         "x_m_median": round(float(q50), 5), "x_m_q10": round(float(q10), 5),
                         "x_m_q90": round(float(q90), 5), "x_m_mean": round(float(x.mean()), 5),
                         "omega2_median": float(np.median(res["omega2"])),
                         "omega2_mean": float(res["omega2"].mean()),
                         "detection_rate": round(float(res["reject"].mean()), 4)})
    return rows


def run_design(design: str, p: float, grid: np.ndarray, reps: int, seed: int) -> list[dict]:
    length = max(WINDOWS)
    rng = np.random.default_rng((seed, 0 if design == "model" else 1))
    rows = []
    if design == "model":
        obs = random_action_walks(vip(p).tabular(), reps, length, rng)
        u = rng.random((reps, length))
        for q in grid:
            rows += summarise(Scored(obs, TabularTransitionModel.from_task(vip(q)), u),
                              float(q) - p)
    else:
        model = TabularTransitionModel.from_task(vip(p))
        for q in grid:
            obs = random_action_walks(vip(q).tabular(), reps, length, rng)
            rows += summarise(Scored(obs, model, rng.random((reps, length))), float(q) - p)
    return rows


def null_check(p: float, reps: int, seed: int) -> list[dict]:
    """A correct model (world = model = P) over ``reps`` windows: per variant and window
    size, the test's rejection rate at 5% and the mean, spread and quantiles of the
    distance estimate and x_M."""
    rng = np.random.default_rng((seed, 2))
    length = 500
    obs = random_action_walks(vip(p).tabular(), reps, length, rng)
    sc = Scored(obs, TabularTransitionModel.from_task(vip(p)), rng.random((reps, length)))
    rows = []
    for n in (100, 500):
        for v, res in evaluate(sc, n).items():
            if v == "pooled-ad":
                continue
            rows.append({"variant": v, "window": n,
                         "rejection_rate": round(float(res["reject"].mean()), 4),
                         "omega2_mean": float(res["omega2"].mean()),
                         "omega2_mean_se": float(res["omega2"].std() / np.sqrt(reps)),
                         "omega2_sd": float(res["omega2"].std()),
                         "x_m_median": round(float(np.median(res["x"])), 4),
                         "x_m_q10": round(float(np.quantile(res["x"], 0.1)), 4),
                         "x_m_mean": round(float(res["x"].mean()), 4)})
    return rows


def smallest_detected(rows: list[dict], variant: str) -> dict[str, float | None]:
    out: dict[str, float | None] = {}
    rows = [r for r in rows if "window" in r]
    for n in WINDOWS:
        for side, sign in (("above", 1), ("below", -1)):
            hits = sorted(abs(r["dp"]) for r in rows if r["window"] == n
                          and r["variant"] == variant and sign * r["dp"] > 0
                          and r["detection_rate"] >= 0.8)
            out[f"{n}_{side}"] = hits[0] if hits else None
    return out


def monotone(rows: list[dict], variant: str) -> dict[str, float]:
    """Largest rise of the median as |dp| grows, per window and side (<= 0: monotone)."""
    out = {}
    rows = [r for r in rows if "window" in r]
    for n in WINDOWS:
        sub = {r["dp"]: r["x_m_median"] for r in rows
               if r["window"] == n and r["variant"] == variant}
        for side, sign in (("above", 1), ("below", -1)):
            path = [sub[dp] for dp in sorted(sub, key=abs) if sign * dp >= 0]
            out[f"{n}_{side}"] = round(max(b - a for a, b in itertools.pairwise(path)), 5)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=200, help="independent windows per point")
    ap.add_argument("--p", type=float, default=0.7, help="the reference p_trans")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--step", type=float, default=0.025, help="grid step of dp")
    ap.add_argument("--span", type=float, default=0.3, help="largest |dp|")
    ap.add_argument("--null-reps", type=int, default=2000,
                    help="windows of a correct model for the null check (0: skip)")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    lo, hi = max(0.0, args.p - args.span), min(1.0, args.p + args.span)
    grid = np.unique(np.round(np.concatenate([np.arange(args.p, lo - 1e-9, -args.step),
                                              np.arange(args.p, hi + 1e-9, args.step)]), 4))
    result: dict = {"benchmark": "model_validity_curve", "p": args.p, "reps": args.reps,
                    "seed": args.seed, "windows": list(WINDOWS), "variants": list(VARIANTS),
                    "factor_options": dict(DEFAULTS), "designs": {}}
    for design in ("model", "world"):
        rows = run_design(design, args.p, grid, args.reps, args.seed)
        entry: dict = {"rows": rows, "smallest_detected": {}, "monotone": {}}
        for v in VARIANTS:
            entry["smallest_detected"][v] = smallest_detected(rows, v)
            entry["monotone"][v] = monotone(rows, v)
        result["designs"][design] = entry
        for v in ("stratified-expected", "pooled"):
            small = entry["smallest_detected"][v]
            for n in WINDOWS:
                sub = {r["dp"]: r for r in rows if r.get("window") == n and r["variant"] == v}
                marks = [dp for dp in sorted(sub) if abs(dp * 10 - round(dp * 10)) < 1e-6]
                line = " ".join(f"{dp:+.1f}:{sub[dp]['x_m_median']:+.2f}" for dp in marks)
                print(f"{design:5s} {v:19s} window {n:4d}: median x_M {line} | 80% detection "
                      f"at |dp| >= {small[f'{n}_below']} below, {small[f'{n}_above']} above",
                      file=sys.stderr)
    if args.null_reps > 0:
        result["null"] = null_check(args.p, args.null_reps, args.seed)
        for r in result["null"]:
            print(f"null  {r['variant']:21s} window {r['window']:4d}: rejects "
                  f"{r['rejection_rate']:.3f}, omega2 mean {r['omega2_mean']:+.1e} "
                  f"(se {r['omega2_mean_se']:.0e}), sd {r['omega2_sd']:.1e}; x_M median "
                  f"{r['x_m_median']:+.2f}, q10 {r['x_m_q10']:+.2f}, mean {r['x_m_mean']:+.2f}",
                  file=sys.stderr)
    result["seconds"] = round(time.perf_counter() - t0, 2)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
