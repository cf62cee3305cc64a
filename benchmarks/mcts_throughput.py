"""MCTS simulations per second (compiled famsec_mcts vs pomdp_py's POUCT) and episodes/s.

Settings (the VIP escort of docs/vip-escort.md, the MCTS of docs/mcts.md), each from the
start state, one decision per run:

- ``original``: the original network, p_trans 0.7, discount 0.95, rewards 2000 / -2000 /
  -100, exploration 1000, depth 20;
- ``medium``: the same MDP on the medium network, at experiment 2's depth 28 and
  exploration 2000;
- ``medium-sense200``: as ``medium`` with experiment 2's step cost -200 (information: the
  search then prefers staying put, so nearly every simulation runs the full 28 steps).

A simulation is one MCTS iteration (descent from the root plus rollout). Each figure is the
median of ``--repeats`` runs of ``--iterations`` iterations (CPU time of the search; wall time
is reported as well, and the best run). ``first_call_s`` is the first ``act`` in a fresh
process with numba's disk cache warm; ``compile_s`` the same with an empty cache (forced
compilation).

pomdp_py's POUCT runs the same MDP (``--pomdp-sims`` simulations, median of
``--pomdp-repeats``), configured as close to this UCT as it allows; see ``POUCT_NOTES``.
Each POUCT run directly follows a famsec run, and the speed-up is the median of those
pairs' ratios, so both sides of a ratio saw the same machine load.

Episodes per second: ``famsec_core.engine.simulate`` at the experiment-2 setting (medium
network, rewards 2000 / -2000 / -200, exploration 2000, 1000 iterations per decision, at most
100 steps; depth ``--episode-depth``) on 1 and 2 workers.

A simulation's cost depends on how long it runs (a search that keeps the UGV in place runs
all ``depth`` steps; one that heads for the exit or the pursuer stops earlier), so the rate
varies with the seed; each run uses a different seed and ``tree_steps_per_sim`` is reported.

    .venv/bin/python benchmarks/mcts_throughput.py [--json] [--iterations N] [--repeats R]

Prints a readable summary, or one JSON object with ``--json``. The machine is shared: the
``conditions`` entry records its load; figures taken under load are pessimistic.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any

import numpy as np
from pomdp_py_bridge import conditions, paired_rates, planner_run, version

import famsec_core as fc
from famsec_core.engine import simulate

SETTINGS: dict[str, dict[str, Any]] = {
    "original": {"task": {"network": "original", "p_trans": 0.7, "discount": 0.95,
                          "rwd_exit": 2000.0, "rwd_caught": -2000.0, "rwd_sense": -100.0},
                 "depth": 20, "exploration": 1000.0},
    "medium": {"task": {"network": "medium", "p_trans": 0.7, "discount": 0.95,
                        "rwd_exit": 2000.0, "rwd_caught": -2000.0, "rwd_sense": -100.0},
               "depth": 28, "exploration": 2000.0},
    "medium-sense200": {"task": {"network": "medium", "p_trans": 0.7, "discount": 0.95,
                                 "rwd_exit": 2000.0, "rwd_caught": -2000.0,
                                 "rwd_sense": -200.0},
                        "depth": 28, "exploration": 2000.0},
}
#: Targets of issue 4 (one core), and the hand-written C reference it quotes.
TARGETS = {"original": 1_000_000, "medium": 300_000, "medium-sense200": 300_000}
C_REFERENCE = {"original": "1.7-2.1 M", "medium": "0.6 M", "medium-sense200": "n/a"}
TARGET_SPEEDUP = 100.0

POUCT_NOTES = (
    "pomdp_py 1.3.5 POUCT with observation = next state (fully observable), a random rollout "
    "over all actions, discount 0.95, the same exploration constant, max_depth = depth - 1 "
    "(its horizon is max_depth + 1 steps), num_sims fixed, planning_time off. Differences it "
    "does not let us remove: its tree is keyed by action-observation history, not by state (no "
    "transposition table), so a state reached by two paths is two nodes; untried actions start "
    "with num_visits_init = 1 and value 0 (a finite UCB score, where MCTS.jl's is +inf; 0 would "
    "divide by zero); the first rollout step of each expansion also adds a tree node; rollouts "
    "run to the depth limit without stopping at terminal states (the MDP's terminal states "
    "absorb with reward 0, so returns agree); it draws from Python's random module.")


def _task(setting: str) -> Any:
    return fc.create("task", "vip-escort", **SETTINGS[setting]["task"])


def _solver(setting: str, iterations: int) -> Any:
    s = SETTINGS[setting]
    return fc.create("solver", "mcts", depth=s["depth"], iterations=iterations,
                     exploration=s["exploration"])


# -- famsec_mcts ----------------------------------------------------------------------------

class FamsecRun:
    """One decision of ``iterations`` simulations from the start state, timed."""

    def __init__(self, setting: str, iterations: int) -> None:
        self.setting, self.iterations = setting, iterations
        self.task = _task(setting)
        self.policy = _solver(setting, iterations).solve(self.task, 0)
        self.s0 = self.task.initial_state()
        self.policy.act(self.s0, np.random.default_rng(0))  # compile or load the kernels
        self.cpu: list[float] = []
        self.wall: list[float] = []
        self.steps: list[int] = []

    def __call__(self) -> float:
        rng = np.random.default_rng(len(self.cpu) + 1)
        c0, w0 = time.thread_time(), time.perf_counter()
        self.policy.act(self.s0, rng)
        self.cpu.append(time.thread_time() - c0)
        self.wall.append(time.perf_counter() - w0)
        self.steps.append(self.policy.last_decision()["steps"])
        return self.iterations / self.cpu[-1]

    def summary(self) -> dict[str, Any]:
        d = self.policy.last_decision()
        its = self.iterations
        return {"setting": self.setting, **SETTINGS[self.setting], "iterations": its,
                "repeats": len(self.cpu),
                "sims_per_s": its / statistics.median(self.cpu),
                "sims_per_s_wall": its / statistics.median(self.wall),
                "sims_per_s_best": its / min(self.cpu),
                "sims_per_s_runs": [its / t for t in self.cpu],
                "tree_steps_per_sim": statistics.median(n / its for n in self.steps),
                "ns_per_step": 1e9 * statistics.median(t / n for t, n in
                                                       zip(self.cpu, self.steps)),
                "target": TARGETS[self.setting], "c_reference": C_REFERENCE[self.setting],
                "tree_size": d["tree_size"], "root_visits": list(d["visits"]),
                "action": d["action"]}


_FIRST_CALL = """
import time, numpy as np
t0 = time.perf_counter()
import famsec_core as fc
task = fc.create("task", "vip-escort", network="original", p_trans=0.7)
policy = fc.create("solver", "mcts", depth=20, iterations=100, exploration=1000.0).solve(task, 0)
t1 = time.perf_counter()
policy.act(task.initial_state(), np.random.default_rng(0))
t2 = time.perf_counter()
batch = fc.create("solver", "mcts", depth=20, iterations=100, exploration=1000.0).run_episodes(
    task, np.random.SeedSequence(0).spawn(1), 5, False)
t3 = time.perf_counter()
print(t2 - t1, t3 - t2, t1 - t0)
"""


def first_call(cold: bool) -> dict[str, float]:
    """Seconds of the first ``act`` and first ``run_episodes`` in a fresh process."""
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as tmp:
        if cold:
            env["NUMBA_CACHE_DIR"] = tmp
        out = subprocess.run([sys.executable, "-c", _FIRST_CALL], env=env, check=True,
                             capture_output=True, text=True).stdout.split()
    act, batch, setup = (float(x) for x in out)
    return {"act_s": act, "run_episodes_s": batch, "import_and_setup_s": setup}


# -- pomdp_py -------------------------------------------------------------------------------

def pomdp_py_run(setting: str, sims: int) -> Any:
    """A callable that plans once with POUCT on the same tabular MDP; returns sims/s."""
    s = SETTINGS[setting]
    mdp = _task(setting).tabular()
    return planner_run(mdp, sims=sims, depth=s["depth"], exploration=s["exploration"],
                       planner="POUCT", support=[mdp.initial_state])


def measure(setting: str, iterations: int, repeats: int, pomdp_sims: int,
            pomdp_repeats: int) -> tuple[dict[str, Any], dict[str, Any]]:
    """famsec and pomdp_py rates, paired run by run (:func:`paired_rates`)."""
    ours, theirs = FamsecRun(setting, iterations), pomdp_py_run(setting, pomdp_sims)
    pomdp_rates, ratios = paired_rates(ours, theirs, repeats, pomdp_repeats)
    famsec = ours.summary()
    famsec["speedup_vs_pomdp_py"] = statistics.median(ratios)
    famsec["speedup_vs_pomdp_py_runs"] = ratios
    famsec["meets_target"] = (famsec["sims_per_s"] >= TARGETS[setting]
                              and famsec["speedup_vs_pomdp_py"] >= TARGET_SPEEDUP)
    pomdp = {"setting": setting, "sims": pomdp_sims, "repeats": pomdp_repeats,
             "sims_per_s": statistics.median(pomdp_rates), "runs": pomdp_rates,
             "notes": POUCT_NOTES, "version": version("pomdp-py")}
    return famsec, pomdp


# -- episodes -------------------------------------------------------------------------------

def episode_rate(episodes: int, depth: int, workers: int) -> dict[str, Any]:
    task = _task("medium-sense200")
    solver = fc.create("solver", "mcts", depth=depth, iterations=1000,
                       exploration=SETTINGS["medium"]["exploration"])
    simulate(task, solver, episodes=2, seed=99, workers=1, progress=False)  # warm
    c0, t0 = _cpu_seconds(), time.perf_counter()
    dist = simulate(task, solver, episodes=episodes, seed=0, workers=workers, progress=False)
    wall, cpu = time.perf_counter() - t0, _cpu_seconds() - c0
    steps = int(dist.table.steps.sum())
    return {"workers": workers, "episodes": episodes, "depth": depth, "iterations": 1000,
            "max_steps": 100, "wall_s": wall, "cpu_s": cpu, "episodes_per_s": episodes / wall,
            "episodes_per_cpu_s": episodes / cpu, "decisions_per_s": steps / wall,
            "mean_reward": dist.mean,
            "workers_used": dist.provenance.get("workers"), "samples": dist.samples.tolist()}


def _cpu_seconds() -> float:
    """CPU time of this process and its reaped children (the engine's workers)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--iterations", type=int, default=200_000,
                    help="iterations of the one decision (>= 100000 for the targets)")
    ap.add_argument("--repeats", type=int, default=11)
    ap.add_argument("--pomdp-sims", type=int, default=10_000)
    ap.add_argument("--pomdp-repeats", type=int, default=5)
    ap.add_argument("--episodes", type=int, default=24)
    ap.add_argument("--episode-depth", type=int, default=28)
    ap.add_argument("--skip-episodes", action="store_true")
    args = ap.parse_args(argv)

    before = conditions()
    out: dict[str, Any] = {}
    rates, pomdp = {}, {}
    for k in SETTINGS:
        rates[k], pomdp[k] = measure(k, args.iterations, args.repeats, args.pomdp_sims,
                                     args.pomdp_repeats)
    warm, cold = first_call(cold=False), first_call(cold=True)
    head = rates["original"]
    out.update({"sims_per_s": head["sims_per_s"], "depth": head["depth"],
                "iterations": args.iterations, "first_call_s": warm["act_s"],
                "compile_s": cold["act_s"], "first_call": warm, "cold_cache": cold,
                "settings": rates, "pomdp_py": pomdp})
    if not args.skip_episodes:
        out["episodes"] = [episode_rate(args.episodes, args.episode_depth, w) for w in (1, 2)]
        a, b = (e["samples"] for e in out["episodes"])
        out["episodes_identical_across_workers"] = a == b
        for e in out["episodes"]:
            del e["samples"]
    out["conditions"] = {"before": before, "after": conditions()}

    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    for k, r in rates.items():
        print(f"{k:15s} depth {r['depth']:2d}: {r['sims_per_s'] / 1e6:.2f} M sims/s (median CPU; "
              f"wall {r['sims_per_s_wall'] / 1e6:.2f} M; target {TARGETS[k] / 1e6:.1f} M, C "
              f"{C_REFERENCE[k]}); pomdp_py POUCT {pomdp[k]['sims_per_s']:,.0f} sims/s -> "
              f"{r['speedup_vs_pomdp_py']:,.0f}x (paired runs); {r['tree_steps_per_sim']:.1f} "
              f"steps/sim, {r['ns_per_step']:.0f} ns/step")
    print(f"first call {warm['act_s']:.2f} s with the disk cache, {cold['act_s']:.2f} s "
          f"compiling (run_episodes {warm['run_episodes_s']:.2f} / {cold['run_episodes_s']:.2f} s)")
    for e in out.get("episodes", []):
        print(f"episodes (medium, depth {e['depth']}, 1000 its, <= 100 steps), {e['workers']} "
              f"worker(s): {e['episodes_per_s']:.2f} episodes/s, {e['decisions_per_s']:.0f} "
              f"decisions/s, {e['episodes_per_cpu_s']:.2f} episodes per CPU second")
    print(f"load average {before['load_average'][0]:.2f} before, "
          f"{out['conditions']['after']['load_average'][0]:.2f} after ({before['cpus']} CPUs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
