"""POMCP simulations per second: compiled famsec_pomcp vs pomdp_py's POMCP, same problems.

Settings, one decision per run from the start of an episode (docs/pomcp.md):

- ``escort``: the VIP escort with ground sensors (task ``vip-escort-sensors``) on the
  original network, p_trans 0.8, discount 0.95, rewards 2000 / -2000 / -100, the
  authors' nine sensors with tp 0.85 / fp 0.15, the pursuer's start uniform (so the root
  belief is spread over 11 nodes); depth 20, exploration 1000;
- ``tiger``: Tiger (task ``tiger``), uniform belief; depth 20, exploration 110.

A simulation is one POMCP iteration: a root state drawn from the belief, the descent by
UCB1 with sensor (or hearing) draws at every tree step, one new history node and a random
rollout to the depth limit or a terminal state. Each famsec figure is the median of
``--repeats`` runs of ``--sims`` simulations (CPU time of the search, ``time.thread_time``;
wall time and the best run are reported too). ``steps_per_sim`` is the transitions
sampled per simulation (escort episodes end at the exit or a capture, so simulations are
shorter than the depth).

pomdp_py's POMCP (1.3.5, Cython) runs the same problems with the same number of
simulations, configured as close to this POMCP as it allows (``POMCP_NOTES``). Each of its
runs directly follows a famsec run, and the speed-up is the median of those pairs'
ratios, so both sides of a ratio saw the same machine load.

    .venv/bin/python benchmarks/pomcp_throughput.py [--json] [--sims N] [--repeats R]

Prints a readable summary, or one JSON object with ``--json`` (``sims_per_s``: the
escort at depth 20). The machine is shared: ``conditions`` records its load.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import time
from bisect import bisect_right
from typing import Any

import numpy as np
from pomdp_py_bridge import conditions, paired_rates, planner_run, version

import famsec_core as fc
from famsec_core.observation_model import SensorObservationModel

SETTINGS: dict[str, dict[str, Any]] = {
    "escort": {"task": "vip-escort-sensors",
               "params": {"network": "original", "p_trans": 0.8, "discount": 0.95,
                          "rwd_exit": 2000.0, "rwd_caught": -2000.0, "rwd_sense": -100.0,
                          "tp": 0.85, "fp": 0.15, "world_start": "uniform"},
               "depth": 20, "exploration": 1000.0},
    "tiger": {"task": "tiger", "params": {}, "depth": 20, "exploration": 110.0},
}
#: Issue 17's targets: one core, and the ratio to pomdp_py on the escort.
TARGET_SIMS_PER_S = 300_000
TARGET_SPEEDUP = 100.0

POMCP_NOTES = (
    "pomdp_py 1.3.5 POMCP (Cython) on the same tabular model: transitions by one "
    "random.random() and bisection over the row's cumulative probabilities, observations "
    "drawn as famsec draws them (one random() per sensor; Tiger: one random() over "
    "O[a, s', .]), the initial belief as Particles holding each state of the belief's "
    "support once (both root beliefs are uniform over their support, so a uniform particle "
    "draw is the exact belief), a uniformly random rollout over all actions, discount 0.95, "
    "the same exploration constant, max_depth = depth - 1 (its horizon is max_depth + 1 "
    "steps), num_sims fixed, planning_time off, num_visits_init = 1 and value_init = 0. "
    "Differences it does not let us remove: an untried action scores a finite UCB with one "
    "pretend visit (famsec tries untried actions first); the first rollout step of an "
    "expansion adds a tree node; its rollouts do not stop at terminal states (they absorb "
    "with reward 0, so returns agree) and terminal steps get an observation (a sentinel); "
    "every new history node stores the simulated state as a particle (the particle "
    "belief famsec's exact belief replaces; states are immutable, so their deepcopy "
    "returns the state itself, which only spares pomdp_py work); it draws from Python's "
    "random module.")


def _task(setting: str) -> Any:
    s = SETTINGS[setting]
    return fc.create("task", s["task"], **s["params"])


# -- famsec_pomcp ---------------------------------------------------------------------------

class FamsecRun:
    """One decision of ``sims`` simulations from an episode's start, timed."""

    def __init__(self, setting: str, sims: int) -> None:
        s = SETTINGS[setting]
        self.setting, self.sims = setting, sims
        self.task = _task(setting)
        self.solver = fc.create("solver", "pomcp", depth=s["depth"], iterations=sims,
                                exploration=s["exploration"])
        self.policy = self.solver.solve(self.task, 0)
        start = self.task.sample_initial_state(np.random.default_rng(0))
        self.obs = self.task.initial_observation(start)
        self.policy.act(self.obs, np.random.default_rng(0))  # compile or load the kernels
        self.cpu: list[float] = []
        self.wall: list[float] = []
        self.steps: list[int] = []

    def __call__(self) -> float:
        rng = np.random.default_rng(len(self.cpu) + 1)
        self.policy.reset()
        c0, w0 = time.thread_time(), time.perf_counter()
        self.policy.act(self.obs, rng)
        self.cpu.append(time.thread_time() - c0)
        self.wall.append(time.perf_counter() - w0)
        self.steps.append(self.policy.last_decision()["steps"])
        return self.sims / self.cpu[-1]

    def summary(self) -> dict[str, Any]:
        d = self.policy.last_decision()
        n = self.sims
        return {"setting": self.setting, **SETTINGS[self.setting], "sims": n,
                "repeats": len(self.cpu), "backend": self.policy.info()["backend"],
                "sims_per_s": n / statistics.median(self.cpu),
                "sims_per_s_wall": n / statistics.median(self.wall),
                "sims_per_s_best": n / min(self.cpu),
                "sims_per_s_runs": [n / t for t in self.cpu],
                "steps_per_sim": statistics.median(k / n for k in self.steps),
                "ns_per_step": 1e9 * statistics.median(t / k for t, k in
                                                       zip(self.cpu, self.steps)),
                "tree_size": d["tree_size"], "root_visits": list(d["visits"]),
                "root_q": list(d["q"]), "action": d["action"],
                "belief_entropy": d["entropy"]}


# -- pomdp_py -------------------------------------------------------------------------------

def pomdp_py_run(setting: str, sims: int) -> Any:
    """A callable that plans once with pomdp_py's POMCP on the same model; returns sims/s."""
    s = SETTINGS[setting]
    task = _task(setting)
    mdp = task.tabular()
    terminal = mdp.terminal.tolist()
    sensors = getattr(mdp, "observation_model", None)
    # the escort: code u' * 2**K + bits, as famsec's kernels
    if isinstance(sensors, SensorObservationModel):
        n_hidden = mdp.factored.n_uncontrolled
        sensor_nodes = sensors.sensor_index.tolist()
        tp, fp = float(sensors.tp), float(sensors.fp)

        def observe(i: int, a: int) -> int:
            if terminal[i]:
                return -1
            p, code = i % n_hidden, i // n_hidden
            for node in sensor_nodes:
                code = code * 2 + (random.random() < (tp if node == p else fp))
            return code

        support = [int(i) for i in np.flatnonzero(mdp.agent_prior > 0)]
    else:  # Tiger: one draw over O[a, s', .]
        obs_cdf = task.tabular_observations().cdf.tolist()

        def observe(i: int, a: int) -> int:
            row = obs_cdf[a][i]
            return min(bisect_right(row, random.random()), len(row) - 1)

        support = [int(i) for i in np.flatnonzero(mdp.initial_distribution > 0)]
    return planner_run(mdp, sims=sims, depth=s["depth"], exploration=s["exploration"],
                       planner="POMCP", support=support, observe=observe)


def measure(setting: str, sims: int, repeats: int, pomdp_repeats: int
            ) -> tuple[dict[str, Any], dict[str, Any]]:
    """famsec and pomdp_py rates, paired run by run (:func:`paired_rates`)."""
    ours, theirs = FamsecRun(setting, sims), pomdp_py_run(setting, sims)
    pomdp_rates, ratios = paired_rates(ours, theirs, repeats, pomdp_repeats)
    famsec = ours.summary()
    famsec["speedup_vs_pomdp_py"] = statistics.median(ratios)
    famsec["speedup_vs_pomdp_py_runs"] = ratios
    pomdp = {"setting": setting, "sims": sims, "repeats": pomdp_repeats,
             "sims_per_s": statistics.median(pomdp_rates), "runs": pomdp_rates,
             "notes": POMCP_NOTES, "version": version("pomdp-py")}
    return famsec, pomdp


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--sims", type=int, default=20_000,
                    help="simulations per decision, both planners")
    ap.add_argument("--repeats", type=int, default=7, help="famsec runs (>= 5)")
    ap.add_argument("--pomdp-repeats", type=int, default=5, help="pomdp_py runs")
    args = ap.parse_args(argv)

    before = conditions()
    rates, pomdp = {}, {}
    for k in SETTINGS:
        rates[k], pomdp[k] = measure(k, args.sims, args.repeats, args.pomdp_repeats)
    head = rates["escort"]
    out: dict[str, Any] = {
        "sims_per_s": head["sims_per_s"], "depth": head["depth"], "sims": args.sims,
        "speedup_vs_pomdp_py": head["speedup_vs_pomdp_py"],
        "meets_targets": (head["sims_per_s"] >= TARGET_SIMS_PER_S
                          and head["speedup_vs_pomdp_py"] >= TARGET_SPEEDUP),
        "targets": {"sims_per_s": TARGET_SIMS_PER_S, "speedup_vs_pomdp_py": TARGET_SPEEDUP},
        "settings": rates, "pomdp_py": pomdp,
        "conditions": {"before": before, "after": conditions()},
    }
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    for k, r in rates.items():
        print(f"{k:7s} depth {r['depth']}: {r['sims_per_s'] / 1e6:.2f} M sims/s (median CPU; "
              f"wall {r['sims_per_s_wall'] / 1e6:.2f} M); pomdp_py POMCP "
              f"{pomdp[k]['sims_per_s']:,.0f} sims/s -> {r['speedup_vs_pomdp_py']:,.0f}x "
              f"(paired runs); {r['steps_per_sim']:.1f} steps/sim, {r['ns_per_step']:.0f} "
              f"ns/step, tree {r['tree_size']} nodes")
    print(f"targets: >= {TARGET_SIMS_PER_S:,} sims/s and >= {TARGET_SPEEDUP:.0f}x on the "
          f"escort: {'met' if out['meets_targets'] else 'missed'}")
    print(f"load average {before['load_average'][0]:.2f} before, "
          f"{out['conditions']['after']['load_average'][0]:.2f} after ({before['cpus']} CPUs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
