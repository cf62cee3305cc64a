"""Episode steps per second of the simulation engine with a value-iteration policy.

The VIP escort (by default the issue-3 example, the original network with p_trans 0.8,
and the medium network with p_trans 0.7; discount 0.95, rewards 2000 / -2000 / -100, at
most 100 steps), value iteration solved once, then
``simulate`` on 1 and 2 workers through the solver's compiled ``run_episodes``, and the
engine's Python path (the same policy stepped one ``act``/``step`` at a time) for
comparison. A step is one environment transition; every run returns its episodes as an
``EpisodeTable`` (no record object per episode). Each figure is the median of
``--repeats`` runs; the episode tables (rewards, returns, steps, outcomes) of every run are
checked to be identical across worker counts and paths.

    .venv/bin/python benchmarks/engine_steps.py [--episodes N] [--repeats R]
                                                [--setting NETWORK:P_TRANS ...]

Prints one JSON object, then one readable line. Wall-clock rates suffer from whatever
else runs on the machine, so each result also gives the CPU seconds the run used (this
process plus its reaped workers) and the steps per CPU second; both are medians. The
1-minute load average is printed at the start and at the end.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import sys
import time
from typing import Any

from famsec_core import create
from famsec_core.engine import simulate

TASK = {"discount": 0.95, "rwd_exit": 2000, "rwd_caught": -2000,
        "rwd_sense": -100, "max_steps": 100}


def _python_path_solver() -> Any:
    from famsec_value_iteration.solver import ValueIterationSolver

    class PythonPathVI(ValueIterationSolver):
        name = "value-iteration (Python path)"

        def run_episodes(self, task, seeds, max_steps, record):
            return None

    return PythonPathVI()


def _measure(task: Any, solver: Any, episodes: int, workers: int, repeats: int
             ) -> tuple[dict[str, Any], Any]:
    simulate(task, solver, episodes=min(episodes, 1000), seed=99, workers=workers)  # warm
    times, cpus, steps, table, prov = [], [], 0, None, None
    for r in range(repeats):
        c0, k0 = time.process_time(), _children_cpu()
        t0 = time.perf_counter()
        dist = simulate(task, solver, episodes=episodes, seed=r, workers=workers,
                        progress=False)
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0 + _children_cpu() - k0)
        if r == 0:
            steps = int(dist.table.steps.sum())
            table, prov = dist.table, dist.provenance
    wall, cpu = statistics.median(times), statistics.median(cpus)
    return {"workers": workers, "path": prov["path"], "episodes": episodes,
            "steps": steps, "median_s": round(wall, 4), "runs_s": [round(t, 4) for t in times],
            "steps_per_s": round(steps / wall), "steps_per_s_per_worker":
            round(steps / wall / workers), "us_per_episode": round(wall / episodes * 1e6, 3),
            "median_cpu_s": round(cpu, 4), "steps_per_cpu_s": round(steps / cpu),
            "chunks": prov["chunks"]}, table


def _children_cpu() -> float:
    """CPU seconds of reaped child processes (the pool's workers, after each run)."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _setting(network: str, p_trans: float, args: argparse.Namespace) -> dict[str, Any]:
    task = create("task", "vip-escort", network=network, p_trans=p_trans, **TASK)
    solver = create("solver", "value-iteration")
    solver.solve(task, 0)
    results, tables = [], {}
    for workers in (1, 2):
        res, samp = _measure(task, solver, args.episodes, workers, args.repeats)
        results.append(res)
        tables[workers] = samp
    py, py_table = _measure(task, _python_path_solver(), args.python_episodes, 1,
                              args.repeats)
    results.append(py)
    head = tables[1].take(range(min(args.python_episodes, args.episodes)))
    same = bool(tables[1] == tables[2] and py_table == head)
    return {"network": network, "p_trans": p_trans, "results": results,
            "steps_per_episode": round(results[0]["steps"] / results[0]["episodes"], 3),
            "identical_tables": same}


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200_000)
    ap.add_argument("--python-episodes", type=int, default=10_000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--setting", action="append", metavar="NETWORK:P_TRANS",
                    help="networks and p_trans to run (default original:0.8 and medium:0.7)")
    args = ap.parse_args(argv)
    settings = [(n, float(p)) for n, p in (x.split(":") for x in
                                           (args.setting or ["original:0.8", "medium:0.7"]))]
    t0 = time.perf_counter()
    load_start = round(os.getloadavg()[0], 2)
    runs = [_setting(n, p, args) for n, p in settings]
    out = {
        "benchmark": "engine_steps",
        "task": TASK,
        "solver": "value-iteration (defaults)",
        "cpus": len(os.sched_getaffinity(0)),
        "load_average_1min": {"start": load_start, "end": round(os.getloadavg()[0], 2)},
        "repeats": args.repeats,
        "settings": runs,
        "target_steps_per_s_per_core": 1_000_000,
        "total_s": round(time.perf_counter() - t0, 1),
    }
    print(json.dumps(out, indent=2))
    parts = []
    for run in runs:
        one, two, py = run["results"]
        parts.append(f"{run['network']} p_trans={run['p_trans']} "
                     f"({run['steps_per_episode']:.1f} steps/episode): compiled "
                     f"{one['steps_per_s'] / 1e6:.2f} M steps/s on 1 worker "
                     f"({one['steps_per_cpu_s'] / 1e6:.2f} M per CPU second), "
                     f"{two['steps_per_s'] / 1e6:.2f} M on 2 "
                     f"({two['steps_per_cpu_s'] / 1e6:.2f} M per CPU second); Python path "
                     f"{py['steps_per_s'] / 1e3:.0f} k; identical tables "
                     f"{run['identical_tables']}")
    load = out["load_average_1min"]
    print("engine with value iteration on the VIP escort: " + "; ".join(parts)
          + f" (load {load['start']} -> {load['end']} on {out['cpus']} cpus)")
    return 0 if all(r["identical_tables"] for r in runs) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
