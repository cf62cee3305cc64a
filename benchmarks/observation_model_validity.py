"""x_M on observations (``observation-surprise``) on the escort with sensors: detection
curves against the sensors' tp and fp.

The agent's model is the VIP escort on the original network with the authors' nine
sensors (nodes 1, 3, 5, 6, 7, 8, 9, 10, 12), tp 0.85 and fp 0.15, the pursuer's start
known. The world moves as the model (the same MDP) but its sensors have another tp
(0.3 .. 0.95 at fp 0.15) or fp (0.05 .. 0.4 at tp 0.85). Observed episodes are
random-action walks (a uniform action each step, by the tabular sampling convention;
a walk that ends an episode restarts from the start, and the agent's belief with it),
with the world's sensor bits after each step that did not end the episode. Every grid
point uses the same walks and the same uniform draws for the bits and the tie
randomisation (common random numbers), so the curves are smooth in the world's
parameters.

Each walk gives one window of each size (its first 300, 1,000 and 3,000 observed
steps). Per window, statistic and world, the script computes x_M as the factor does
(the same functions: :mod:`famsec_model_validity.observation`; x_M = 2 * 0.95^(log p /
log alpha) - 1 from the test's p-value, alpha = 0.04) and reports the median x_M and
the detection rate, the share of windows with x_M below 0.9. At the model's own tp and
fp that share is the false-alarm rate (at most alpha if calibrated). The smallest
mismatch detected is, per side of the model's value, the smallest |world - model| on
the grid whose detection rate is at least 80%. The factor is also run on a few windows
of the correct model and of the world tp 0.6, to check that it gives the script's
numbers.

    .venv/bin/python benchmarks/observation_model_validity.py [--reps 400] [--quick]
        [--figure docs/images/observation_model_validity.png] [--null-reps N [--no-curve]]

``--null-reps N`` adds a false-alarm check on N further walks at the model's own tp and
fp, at alpha 0.04 (the factor's default) and 0.05 (with ``--no-curve`` it is all the script does).

Prints readable lines to stderr, then a JSON object to stdout.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # small matrices: threads only contend

import numpy as np  # noqa: E402
from famsec_model_validity import ObservationSurpriseFactor, confidence_from_p  # noqa: E402
from famsec_model_validity.observation import (  # noqa: E402
    SensorPredictor,
    joint_surprise,
    sensor_scores,
    sensor_surprise,
)
from famsec_model_validity.observation_factor import STATISTICS  # noqa: E402
from famsec_model_validity.walks import random_action_walks  # noqa: E402
from scipy import stats  # noqa: E402

import famsec_core as fc  # noqa: E402
from famsec_core.observation_model import SensorObservationModel  # noqa: E402
from famsec_core.observed_episodes import ObservedEpisode, ObservedEpisodes  # noqa: E402

SENSOR_NODES = (1, 3, 5, 6, 7, 8, 9, 10, 12)
MODEL_TP, MODEL_FP = 0.85, 0.15
TP_GRID = (0.3, 0.4, 0.5, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95)
FP_GRID = (0.05, 0.075, 0.1, 0.125, 0.15, 0.175, 0.2, 0.25, 0.3, 0.4)
WINDOWS = (300, 1000, 3000)
ALPHA = 0.04


def sensors(tp: float, fp: float, n_nodes: int) -> SensorObservationModel:
    return SensorObservationModel(n_nodes, [s - 1 for s in SENSOR_NODES], tp, fp)


class Walks:
    """``reps`` random-action walks on the model's MDP and the uniforms every world's
    sensor bits and tie randomisation use."""

    def __init__(self, mdp: fc.TabularMDP, reps: int, steps: int, seed: int) -> None:
        rng = np.random.default_rng((seed, 0x6F62))
        n_u = mdp.factored.n_uncontrolled
        length = int(steps * 1.2) + 200
        while True:
            walks = random_action_walks(mdp, reps, length, rng)
            going_on = ~mdp.terminal[walks[:, :, 2]]
            if going_on.sum(axis=1).min() >= steps:
                break
            length = int(length * 1.3)
        self.mdp, self.reps, self.steps, self.length = mdp, reps, steps, length
        self.u = walks[:, :, 0] // n_u
        self.a = walks[:, :, 1]
        self.u_next = walks[:, :, 2] // n_u
        self.p_next = walks[:, :, 2] % n_u
        self.going_on = going_on
        k = len(SENSOR_NODES)
        self.bit_draws = rng.random((reps, length, k))
        self.tie_draws = rng.random((reps, length, k))
        self.joint_draws = rng.random((reps, length))
        self.start_u = mdp.initial_state // n_u
        self.start_p = mdp.initial_state % n_u

    def observed(self, world: SensorObservationModel) -> np.ndarray:
        """The world's bits at every step (shape ``(reps, length, k)``)."""
        on = world.sensor_index[None, None, :] == self.p_next[:, :, None]
        return (self.bit_draws < np.where(on, world.tp, world.fp)).astype(np.uint8)

    def episodes(self, world: SensorObservationModel, rep: int) -> ObservedEpisodes:
        """Walk ``rep``'s first ``steps`` observed steps as observed episodes (to run the
        factor itself on)."""
        bits = self.observed(world)[rep]
        out, acts, us, rows, seen = [], [], [int(self.start_u)], [], 0
        for t in range(self.length):
            acts.append(int(self.a[rep, t]))
            us.append(int(self.u_next[rep, t]))
            if not self.going_on[rep, t]:
                out.append((acts, us, rows, True))
                acts, us, rows = [], [int(self.start_u)], []
                continue
            rows.append(bits[t])
            seen += 1
            if seen == self.steps:
                out.append((acts, us, rows, False))
                break
        return ObservedEpisodes([ObservedEpisode(a, u, np.array(r, np.uint8).reshape(
            len(r), len(SENSOR_NODES)), e) for a, u, r, e in out], source=f"walk {rep}")


def score_world(w: Walks, model: SensorObservationModel, world: SensorObservationModel
                ) -> dict[str, dict[int, np.ndarray]]:
    """x_M of every window of every walk under each statistic."""
    lay = w.mdp.factored
    pr = SensorPredictor(lay, model)
    n_u, k, reps = lay.n_uncontrolled, model.n_sensors, w.reps
    bits_all = w.observed(world)
    prior = np.zeros((reps, n_u))
    prior[:, w.start_p] = 1.0
    start = pr.start(prior, np.full(reps, w.start_u))
    b = start.copy()
    si_s = np.zeros((reps, w.length, k))
    si_j = np.zeros((reps, w.length))
    score = np.zeros((reps, w.length, 2))
    for t in range(w.length):
        ok = w.going_on[:, t]
        pred, fine = pr.predict(b, w.u[:, t], w.u_next[:, t])
        bits = bits_all[:, t]
        post, _, possible = pr.posterior(pred, bits)
        less, tie, _ = sensor_surprise(pr, pred, bits)
        si_s[:, t] = np.minimum(1.0, less + w.tie_draws[:, t] * tie)
        jl, jt, _ = joint_surprise(pr, pred, bits)
        si_j[:, t] = np.minimum(1.0, jl + w.joint_draws[:, t] * jt)
        good = ok & fine & possible
        score[good, t] = sensor_scores(pr, post[good], bits[good])
        b = np.where(ok[:, None], post, start)
    out: dict[str, dict[int, np.ndarray]] = {s: {} for s in STATISTICS}
    order = np.argsort(~w.going_on, axis=1, kind="stable")  # observed steps first, in order
    for n in WINDOWS:
        if n > w.steps:
            continue
        idx = order[:, :n]
        rows = np.arange(reps)[:, None]
        g = score[rows, idx]                                  # (reps, n, 2)
        big_g = g.sum(axis=1)
        info = np.einsum("rti,rtj->rij", g, g)
        x = np.einsum("ri,rij,rj->r", big_g, np.linalg.pinv(info), big_g)
        p_score = stats.chi2.sf(x, 2)
        p_sensor = np.atleast_1d(stats.cramervonmises(
            si_s[rows, idx].reshape(reps, -1), "uniform", axis=-1).pvalue)
        p_joint = np.atleast_1d(stats.cramervonmises(si_j[rows, idx], "uniform",
                                                     axis=-1).pvalue)
        for name, p in (("sensor-score", p_score), ("sensor-surprise", p_sensor),
                        ("joint-surprise", p_joint)):
            out[name][n] = np.array([confidence_from_p(float(v), ALPHA) for v in p])
    return out


def null_check(mdp: fc.TabularMDP, reps: int, seed: int, chunk: int = 200) -> dict:
    """The false-alarm rate (x_M below 0.9 with world = model) of each statistic and
    window over ``reps`` further walks (in chunks, seeds ``(seed, 1000 + c)``)."""
    n_u = mdp.factored.n_uncontrolled
    model = sensors(MODEL_TP, MODEL_FP, n_u)
    # x_M < 0.9 at a level a is p < a, i.e. x_M (computed at ALPHA) below the x_M of p = a
    levels = {a: confidence_from_p(a, ALPHA) for a in (ALPHA, 0.05)}
    below = {(s, n, a): 0 for s in STATISTICS for n in WINDOWS for a in levels}
    done = 0
    for c in range(0, reps, chunk):
        m = min(chunk, reps - c)
        res = score_world(Walks(mdp, m, max(WINDOWS), seed + 1000 + c), model, model)
        for stat, per_window in res.items():
            for n, x in per_window.items():
                for a, cut in levels.items():
                    below[stat, n, a] += int(np.sum(x < cut))
        done += m
    out: dict = {}
    for stat in STATISTICS:
        out[stat] = {}
        for n in WINDOWS:
            entry: dict = {"windows": done}
            for a in levels:
                rate = below[stat, n, a] / done
                tag = "" if a == ALPHA else f"_alpha_{a:g}"
                entry[f"false_alarm{tag}"] = round(rate, 4)
                entry[f"se{tag}"] = round(float(np.sqrt(rate * (1 - rate) / done)), 4)
            out[stat][n] = entry
    return out


def smallest_detected(rows: list[dict], statistic: str, param: str, model: float
                      ) -> dict[str, float | None]:
    out: dict[str, float | None] = {}
    for n in WINDOWS:
        for side, sign in (("below", -1), ("above", 1)):
            hits = sorted(abs(r["world"] - model) for r in rows
                          if r["param"] == param and r["statistic"] == statistic
                          and r["window"] == n and sign * (r["world"] - model) > 1e-9
                          and r["detection_rate"] >= 0.8)
            out[f"{n}_{side}"] = round(hits[0], 4) if hits else None
    return out


def factor_check(w: Walks, lay_model: SensorObservationModel, n_u: int, reps: int
                 ) -> list[dict]:
    """The factor itself on the first ``reps`` walks (correct model and world tp 0.6)."""
    out = []
    mdp = w.mdp
    prior = np.zeros(mdp.n_states)
    prior[mdp.initial_state] = 1.0
    for tp in (MODEL_TP, 0.6):
        world = sensors(tp, MODEL_FP, n_u)
        for stat in STATISTICS:
            values = []
            for r in range(reps):
                ev = fc.ObservationEvidence(w.episodes(world, r), mdp.factored, lay_model,
                                            prior)
                res = ObservationSurpriseFactor(statistic=stat, seed=r).assess(ev)
                values.append(res.value)
            out.append({"world_tp": tp, "statistic": stat, "windows": reps,
                        "window": w.steps, "x_m_median": round(float(np.median(values)), 4),
                        "detection_rate": round(float(np.mean(np.array(values) < 0.9)), 4)})
    return out


def figure(rows: list[dict], path: str, statistic: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    for ax, param, model in ((axes[0], "tp", MODEL_TP), (axes[1], "fp", MODEL_FP)):
        for n, style in zip(WINDOWS, ("-o", "-s", "-^"), strict=False):
            for stat, alpha in ((statistic, 1.0), ("sensor-surprise", 0.35)):
                sub = sorted((r["world"], r["detection_rate"]) for r in rows
                             if r["param"] == param and r["window"] == n
                             and r["statistic"] == stat)
                if not sub:
                    continue
                xs, ys = zip(*sub, strict=True)
                ax.plot(xs, ys, style, alpha=alpha, markersize=3,
                        label=f"{stat}, {n} steps" if param == "tp" else None)
        ax.axvline(model, color="grey", lw=0.8, ls=":")
        ax.axhline(0.8, color="grey", lw=0.8, ls="--")
        ax.axhline(ALPHA, color="grey", lw=0.8, ls="--")
        ax.set_xlabel(f"world {param} (model {model})")
    axes[0].set_ylabel("share of windows with x_M < 0.9")
    fig.legend(loc="lower center", ncol=3, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    fig.savefig(path, dpi=110)


def main(argv: list[str] | None = None) -> int:
    global WINDOWS
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=400, help="walks (windows per size)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true",
                    help="100 walks, windows of 300 and 1,000 steps only")
    ap.add_argument("--factor-reps", type=int, default=20,
                    help="windows the factor itself is run on (0: skip)")
    ap.add_argument("--figure", default=None, help="write the detection curves (PNG)")
    ap.add_argument("--null-reps", type=int, default=0,
                    help="further walks at the model's own tp and fp for the false-alarm "
                         "rate (0: only the curve's own walks)")
    ap.add_argument("--no-curve", action="store_true",
                    help="skip the curve (with --null-reps: only the false-alarm check)")
    args = ap.parse_args(argv)
    reps = 100 if args.quick else args.reps
    if args.quick:
        WINDOWS = (300, 1000)
    t0 = time.perf_counter()
    task = fc.create("task", "vip-escort", network="original")
    mdp = task.tabular()
    n_u = mdp.factored.n_uncontrolled
    walks = Walks(mdp, reps, max(WINDOWS), args.seed) if not args.no_curve else None
    model = sensors(MODEL_TP, MODEL_FP, n_u)
    rows: list[dict] = []
    grids = () if args.no_curve else (("tp", TP_GRID), ("fp", FP_GRID))
    for param, grid in grids:
        for value in grid:
            tp, fp = (value, MODEL_FP) if param == "tp" else (MODEL_TP, value)
            assert walks is not None
            res = score_world(walks, model, sensors(tp, fp, n_u))
            for stat, per_window in res.items():
                for n, x in per_window.items():
                    rows.append({"param": param, "world": value, "statistic": stat,
                                 "window": n, "x_m_median": round(float(np.median(x)), 4),
                                 "x_m_q10": round(float(np.quantile(x, 0.1)), 4),
                                 "detection_rate": round(float(np.mean(x < 0.9)), 4)})
            print(f"world tp {tp:.3f} fp {fp:.3f}: " + "; ".join(
                f"{s} " + " ".join(f"{n}:{np.mean(x < 0.9):.2f}" for n, x in res[s].items())
                for s in STATISTICS), file=sys.stderr)
    result: dict = {"benchmark": "observation_model_validity", "reps": reps,
                    "seed": args.seed, "windows": list(WINDOWS), "alpha": ALPHA,
                    "model": {"tp": MODEL_TP, "fp": MODEL_FP, "sensors": SENSOR_NODES,
                              "network": "original"},
                    "rows": rows, "false_alarm": {}, "smallest_detected": {}}
    for stat in STATISTICS if rows else ():
        result["false_alarm"][stat] = {
            n: next(r["detection_rate"] for r in rows if r["param"] == "tp"
                    and r["world"] == MODEL_TP and r["statistic"] == stat and r["window"] == n)
            for n in WINDOWS}
        result["smallest_detected"][stat] = {
            "tp": smallest_detected(rows, stat, "tp", MODEL_TP),
            "fp": smallest_detected(rows, stat, "fp", MODEL_FP)}
        print(f"{stat}: false alarms {result['false_alarm'][stat]}; smallest |dtp|, |dfp| "
              f"detected in 80%: {result['smallest_detected'][stat]}", file=sys.stderr)
    if args.null_reps > 0:
        result["null"] = null_check(mdp, args.null_reps, args.seed)
        for stat, per in result["null"].items():
            print(f"null, {stat}: " + "; ".join(
                f"{n}: {v['false_alarm']:.4f} (se {v['se']:.4f}; alpha 0.05: "
                f"{v['false_alarm_alpha_0.05']:.4f})" for n, v in per.items())
                + f" over {next(iter(per.values()))['windows']} windows", file=sys.stderr)
    if args.factor_reps > 0:
        short = Walks(mdp, args.factor_reps, WINDOWS[0], args.seed + 1)
        result["factor_check"] = factor_check(short, model, n_u, args.factor_reps)
        for r in result["factor_check"]:
            print(f"factor check, world tp {r['world_tp']}: {r['statistic']} median x_M "
                  f"{r['x_m_median']:+.3f}, detection {r['detection_rate']:.2f}",
                  file=sys.stderr)
    if args.figure and rows:
        figure(rows, args.figure, STATISTICS[0])
    result["seconds"] = round(time.perf_counter() - t0, 1)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
