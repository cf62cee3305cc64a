"""famsec on a dask LocalCluster against the local process pool, with 2 workers and with 1.

    .venv/bin/python benchmarks/distributed.py [--preset paper] [--points 256]
        [--episodes 250] [--only sweep|design] [--json]

Two workloads, each run four ways with the result store off: on the local pool
(``workers=2``: this process and one forked child; ``workers=1``: in-process) and on a
``LocalCluster`` of 2 and of 1 worker processes (one thread each, no dashboard; the
scheduler and this client share the machine). The workloads are the preset's experiment 2
sweep (MCTS depths against depth 25 on the medium network; the paper preset is the
paper's: ten depths, 250 episodes each) and a surrogate design of ``--points`` points over
experiment 4's axes (p_trans and the trusted solver's exploration; depth-8 MCTS,
``--episodes`` episodes per point). Before each timed run the workers are warmed (compiled
code loaded: once per worker process) and the cluster's start-up is reported apart; each
way runs in a fresh process. Every run's numbers are checked identical to the local
pool's. Prints, per workload: the wall
time of each way, dask's overhead over the pool (percent of the pool's wall time, and per
dask task), and the speed-up of 2 workers over 1 for each.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

# This file is named like the library it measures: run as a script, its folder comes first
# on sys.path and would shadow ``distributed`` (here and in the spawned workers).
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

import numpy as np  # noqa: E402


def _warm(task_network: str) -> float:
    """Load the compiled MCTS in this process (what the first chunk on a worker pays)."""
    import famsec_core as fc
    from famsec_core.engine import simulate

    t0 = time.perf_counter()
    task = fc.create("task", "vip-escort", network=task_network)
    simulate(task, fc.create("solver", "mcts", depth=2, iterations=20), episodes=2, seed=0,
             workers=1, progress=False)
    return time.perf_counter() - t0


def _sweep(preset: str) -> tuple[Any, Any]:
    from famsec_paper.presets import preset as get_preset

    plan_of = get_preset(preset).experiments["2"]

    def run(**how: Any) -> tuple[Any, int]:
        from famsec_core.assessment.run import run_assessment

        result = run_assessment(plan_of.assessment(0).plan(), store=None, progress=False,
                                **how)
        runs = [c.run for c in result.candidates] + [t.run for t in result.trusted]
        values = [(c.label, f.kind, f.value) for c in result.candidates
                  for f in c.report.factors]
        return values, sum(r.provenance["chunks"]["worker"] for r in runs)

    return run, "medium"


def _design(points: int, episodes: int, preset: str) -> tuple[Any, Any]:
    from famsec_paper.presets import preset as get_preset
    from famsec_paper.surrogate_experiments import SOLVER, TASK, TRUSTED_SOLVER, _fixed, axes

    config = get_preset(preset).experiments["4"]

    def run(**how: Any) -> tuple[Any, int]:
        from famsec_core.datasets import build_dataset

        ds = build_dataset("vip-escort", TRUSTED_SOLVER, axes(config), points=points,
                           episodes=episodes, seed=0, method="halton",
                           task_params=_fixed(config.task, TASK, config),
                           solver_params=_fixed(config.trusted, SOLVER, config), store=None,
                           progress=False, **how)
        client = how.get("scheduler")
        if client is None:
            return ds.samples, 0
        from famsec_core.cluster_runs import chunks_per_setting
        from famsec_core.scheduler import cluster_slots

        return ds.samples, points * chunks_per_setting(points, episodes, cluster_slots(client))

    return run, "original"


def _digest(values: Any) -> str:
    import hashlib

    if isinstance(values, np.ndarray):
        return hashlib.sha256(values.tobytes()).hexdigest()
    return hashlib.sha256(repr(values).encode()).hexdigest()


def one(workload: Any, network: str, way: str, workers: int) -> dict[str, Any]:
    """One timed run in this process: ``way`` is ``pool`` or ``dask``."""
    out: dict[str, Any] = {"warm_s": round(_warm(network), 2)}
    if way == "pool":
        t0 = time.perf_counter()
        values, tasks = workload(workers=workers)
        out["wall_s"] = time.perf_counter() - t0
    else:
        from distributed import Client

        from famsec_core.scheduler import local_cluster

        t0 = time.perf_counter()
        with local_cluster(workers) as cluster, Client(cluster) as client:
            out["start_s"] = round(time.perf_counter() - t0, 2)
            out["warm_s"] = round(max(client.run(_warm, network).values()), 2)
            t0 = time.perf_counter()
            values, tasks = workload(scheduler=client)
            out["wall_s"] = time.perf_counter() - t0
    out["tasks"] = tasks
    out["digest"] = _digest(values)
    return out


def measure(name: str, argv: list[str]) -> dict[str, Any]:
    """Every way, each in a fresh process (a dask client leaves threads behind, after
    which the local pool could no longer fork its workers)."""
    import os
    import subprocess

    out: dict[str, Any] = {"workload": name, "load_average": os.getloadavg()[0]}
    for way in ("pool", "dask"):
        for workers in (2, 1):
            proc = subprocess.run([sys.executable, __file__, *argv, "--one",
                                   f"{way}:{workers}"], check=True, capture_output=True,
                                  text=True)
            r = json.loads(proc.stdout.strip().splitlines()[-1])
            for k, v in r.items():
                out[f"{way}_{workers}_{k}"] = round(v, 2) if isinstance(v, float) else v
    for workers in (2, 1):
        assert out[f"dask_{workers}_digest"] == out["pool_2_digest"] == \
            out[f"pool_{workers}_digest"], f"{name}: the numbers differ"
        over = out[f"dask_{workers}_wall_s"] - out[f"pool_{workers}_wall_s"]
        out[f"dask_{workers}_overhead_pct"] = round(100 * over / out[f"pool_{workers}_wall_s"],
                                                    1)
        out[f"dask_{workers}_overhead_per_task_ms"] = round(
            1000 * over / max(1, out[f"dask_{workers}_tasks"]), 1)
    out["pool_speedup_2_over_1"] = round(out["pool_1_wall_s"] / out["pool_2_wall_s"], 2)
    out["dask_speedup_2_over_1"] = round(out["dask_1_wall_s"] / out["dask_2_wall_s"], 2)
    out["identical"] = True
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--preset", default="paper", help="experiment 2's preset (default paper)")
    ap.add_argument("--points", type=int, default=256, help="design points (default 256)")
    ap.add_argument("--episodes", type=int, default=250,
                    help="episodes per design point (default 250)")
    ap.add_argument("--only", choices=("sweep", "design"), help="one workload only")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--one", metavar="WAY:W", help=argparse.SUPPRESS)
    args = ap.parse_args()
    base = ["--preset", args.preset, "--points", str(args.points), "--episodes",
            str(args.episodes)]
    if args.one is not None:
        way, workers = args.one.split(":")
        run, net = _sweep(args.preset) if args.only == "sweep" else \
            _design(args.points, args.episodes, args.preset)
        print(json.dumps(one(run, net, way, int(workers))))
        return
    results = []
    if args.only in (None, "sweep"):
        results.append(measure(f"experiment 2 sweep ({args.preset} preset)",
                               [*base, "--only", "sweep"]))
    if args.only in (None, "design"):
        results.append(measure(f"{args.points}-point design x {args.episodes} episodes",
                               [*base, "--only", "design"]))
    if args.json:
        print(json.dumps(results, indent=2))
        return
    for r in results:
        print(r["workload"])
        for w in (2, 1):
            print(f"  {w} worker(s): pool {r[f'pool_{w}_wall_s']:.1f} s, dask "
                  f"{r[f'dask_{w}_wall_s']:.1f} s"
                  f" ({r[f'dask_{w}_tasks']} tasks): overhead {r[f'dask_{w}_overhead_pct']:+.1f}%"
                  f" ({r[f'dask_{w}_overhead_per_task_ms']:+.1f} ms per task); cluster start "
                  f"{r[f'dask_{w}_start_s']:.1f} s, worker warm-up "
                  f"{r[f'dask_{w}_warm_s']:.1f} s (not in the times)")
        print(f"  numbers identical in all four: {r['identical']}; load average at the start "
              f"{r['load_average']:.1f}")
        print(f"  speed-up of 2 workers over 1: pool {r['pool_speedup_2_over_1']:.2f}x, "
              f"dask {r['dask_speedup_2_over_1']:.2f}x")


if __name__ == "__main__":
    main()
