"""Episode steps per second of the simulation engine with a value-iteration policy.

The VIP escort on the original network (the issue-3 example: p_trans 0.8, discount 0.95,
rewards 2000 / -2000 / -100, at most 100 steps), value iteration solved once, then
``simulate`` on 1 and 2 workers through the solver's compiled ``run_episodes``, and the
engine's Python path (the same policy stepped one ``act``/``step`` at a time) for
comparison. A step is one environment transition; every run also builds one
``EpisodeRecord`` per episode. Each figure is the median of ``--repeats`` runs; the samples
of every run are checked to be identical across worker counts and paths.

    .venv/bin/python benchmarks/engine_steps.py [--episodes N] [--repeats R] [--p-trans P]

Prints one JSON object, then one readable line. The machine's other load makes the
figures pessimistic: they are medians, not best cases.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from typing import Any

from famsec_core import create
from famsec_core.engine import simulate

TASK = {"network": "original", "discount": 0.95, "rwd_exit": 2000, "rwd_caught": -2000,
        "rwd_sense": -100, "max_steps": 100}


def _python_path_solver() -> Any:
    from famsec_value_iteration.solver import ValueIterationSolver

    class PythonPathVI(ValueIterationSolver):
        name = "value-iteration (Python path)"

        def run_episodes(self, task, seeds, max_steps, record):  # noqa: ANN001
            return None

    return PythonPathVI()


def _measure(task: Any, solver: Any, episodes: int, workers: int, repeats: int
             ) -> tuple[dict[str, Any], list[float]]:
    simulate(task, solver, episodes=min(episodes, 1000), seed=99, workers=workers)  # warm
    times, steps, samples, prov = [], 0, None, None
    for r in range(repeats):
        t0 = time.perf_counter()
        dist = simulate(task, solver, episodes=episodes, seed=r, workers=workers,
                        progress=False)
        times.append(time.perf_counter() - t0)
        if r == 0:
            steps = sum(e.steps for e in dist.episodes)
            samples, prov = dist.samples.tolist(), dist.provenance
    wall = statistics.median(times)
    return {"workers": workers, "path": prov["path"], "episodes": episodes,
            "steps": steps, "median_s": round(wall, 4), "runs_s": [round(t, 4) for t in times],
            "steps_per_s": round(steps / wall), "steps_per_s_per_worker":
            round(steps / wall / workers), "us_per_episode": round(wall / episodes * 1e6, 3)
            }, samples


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200_000)
    ap.add_argument("--python-episodes", type=int, default=20_000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--p-trans", type=float, default=0.8)
    args = ap.parse_args(argv)

    task = create("task", "vip-escort", p_trans=args.p_trans, **TASK)
    solver = create("solver", "value-iteration")
    solver.solve(task, 0)
    results, samples = [], {}
    for workers in (1, 2):
        res, samp = _measure(task, solver, args.episodes, workers, args.repeats)
        results.append(res)
        samples[workers] = samp
    py, py_samples = _measure(task, _python_path_solver(), args.python_episodes, 1,
                              args.repeats)
    results.append(py)
    same = samples[1] == samples[2] and py_samples == samples[1][: args.python_episodes]
    out = {
        "benchmark": "engine_steps",
        "task": task.config()["params"],
        "solver": solver.config(),
        "cpus": len(os.sched_getaffinity(0)),
        "load_average_1min": round(os.getloadavg()[0], 2),
        "repeats": args.repeats,
        "results": results,
        "identical_samples": same,
        "target_steps_per_s_per_core": 1_000_000,
    }
    print(json.dumps(out, indent=2))
    one, two = results[0], results[1]
    print(f"engine, VIP escort original p_trans={args.p_trans}, value iteration: "
          f"compiled {one['steps_per_s'] / 1e6:.2f} M steps/s on 1 worker, "
          f"{two['steps_per_s'] / 1e6:.2f} M on 2 ({two['steps_per_s_per_worker'] / 1e6:.2f} M "
          f"per worker); Python path {py['steps_per_s'] / 1e3:.0f} k steps/s; "
          f"{one['steps'] / one['episodes']:.2f} steps per episode; samples identical: {same}; "
          f"load {out['load_average_1min']} on {out['cpus']} cpus")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
