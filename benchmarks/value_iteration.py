"""Value iteration: famsec against pymdptoolbox on the medium network, and a 500-node run.

1. ``medium``: the VIP escort on the authors' 45-node network (2,025 states, 7 actions),
   experiment-2 settings (p_trans 0.7, d 0.95, rewards 2000 / -2000 / -200). famsec's
   end-to-end time is the tabular export plus value iteration (both methods: ``factored``,
   the default here, and ``csr``); pymdptoolbox's is its ``ValueIteration`` constructor
   plus its ``run`` on the same matrices (``TabularMDP.to_scipy()`` and the expected
   rewards R(s, a), converted beforehand and not timed), run for exactly as many sweeps as
   famsec needed (its span stopping rule disabled). The values of both are compared.
2. ``episodes``: steps per second of the solver's compiled ``run_episodes`` path (the
   greedy policy, records included) on the original and medium networks, one core.
3. ``large``: a 500-node Watts-Strogatz network (k = 4, rewiring 0.3; 250,000 states),
   each run in a fresh subprocess that reports its wall time (task construction, tabular
   export, value iteration) and its peak resident memory (``ru_maxrss``). The subprocess
   first solves the original network once, so numba's cache is loaded outside the timing.

numba kernels are compiled (or loaded from the cache) before any timing. Each figure is
the median of ``--runs`` runs. Prints a readable line per part to stderr and one JSON
object to stdout.

    .venv/bin/python benchmarks/value_iteration.py [--runs 5] [--large-runs 3] [--skip-large]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
import warnings
from typing import Any

import numpy as np

import famsec_core as fc

MEDIUM = dict(network="medium", p_trans=0.7, discount=0.95, rwd_exit=2000.0,
              rwd_caught=-2000.0, rwd_sense=-200.0)
LARGE = dict(network="random", generator="watts-strogatz", n_nodes=500, net_seed=0,
             p_trans=0.8, discount=0.95)


def _median(xs: list[float]) -> float:
    return float(statistics.median(xs))


def _ours(method: str, runs: int) -> dict[str, Any]:
    export, solve, total = [], [], []
    info: dict[str, Any] = {}
    for _ in range(runs):
        task = fc.create("task", "vip-escort", **MEDIUM)
        solver = fc.create("solver", "value-iteration", method=method)
        t0 = time.perf_counter()
        mdp = task.tabular()
        t1 = time.perf_counter()
        policy = solver.solve_mdp(mdp)
        t2 = time.perf_counter()
        export.append(t1 - t0)
        solve.append(t2 - t1)
        total.append(t2 - t0)
        info = dict(policy.info())
        values = policy.values
    sweeps = int(info["sweeps"])
    return {"method": method, "export_s": _median(export), "solve_s": _median(solve),
            "end_to_end_s": _median(total), "sweeps": sweeps,
            "per_sweep_s": _median(solve) / sweeps, "value_at_start": info["value_at_start"],
            "_values": values}


def _toolbox(mdp: fc.TabularMDP, sweeps: int, runs: int) -> dict[str, Any]:
    import mdptoolbox.mdp

    P = mdp.to_scipy()
    R = mdp.expected_reward()
    # its input check compares sparse matrices with 0 and warns about it on every run
    warnings.filterwarnings("ignore", message="Comparing a sparse matrix", module="mdptoolbox")
    ctor, run = [], []
    for _ in range(runs):
        t0 = time.perf_counter()
        vi = mdptoolbox.mdp.ValueIteration(P, R, mdp.discount)
        t1 = time.perf_counter()
        vi.thresh = -1.0  # never stop on the span: run exactly `sweeps` sweeps
        vi.max_iter = sweeps
        vi.run()
        t2 = time.perf_counter()
        ctor.append(t1 - t0)
        run.append(t2 - t1)
    return {"constructor_s": _median(ctor), "run_s": _median(run),
            "end_to_end_s": _median([c + r for c, r in zip(ctor, run, strict=True)]),
            "sweeps": int(vi.iter), "per_sweep_s": _median(run) / sweeps,
            "_values": np.array(vi.V)}


def medium(runs: int) -> dict[str, Any]:
    warm = fc.create("task", "vip-escort", **MEDIUM)
    for method in ("factored", "csr"):  # compile or load the numba kernels
        fc.create("solver", "value-iteration", method=method).solve_mdp(warm.tabular())
    ours = {m: _ours(m, runs) for m in ("factored", "csr")}
    mdp = fc.create("task", "vip-escort", **MEDIUM).tabular()
    tb = _toolbox(mdp, ours["factored"]["sweeps"], max(1, min(runs, 3)))
    diff = max(float(np.abs(o.pop("_values") - tb["_values"]).max()) for o in ours.values())
    tb.pop("_values")
    return {
        "task": MEDIUM, "n_states": mdp.n_states, "n_actions": mdp.n_actions, "nnz": mdp.nnz,
        "famsec": ours, "pymdptoolbox": tb, "max_value_difference": diff,
        "speedup_end_to_end": tb["end_to_end_s"] / ours["factored"]["end_to_end_s"],
        "speedup_end_to_end_csr": tb["end_to_end_s"] / ours["csr"]["end_to_end_s"],
        "speedup_per_sweep": tb["per_sweep_s"] / ours["factored"]["per_sweep_s"],
        "speedup_per_sweep_csr": tb["per_sweep_s"] / ours["csr"]["per_sweep_s"],
    }


def episodes(n: int, runs: int) -> dict[str, Any]:
    """Steps per second of ``run_episodes`` (the compiled path) on one core."""
    from famsec_core.seeding import EpisodeSeeds

    out: dict[str, Any] = {"episodes": n}
    for label, kw in (("original", {"p_trans": 0.8}), ("medium", MEDIUM)):
        task = fc.create("task", "vip-escort", **kw)
        solver = fc.create("solver", "value-iteration")
        solver.run_episodes(task, EpisodeSeeds(0, 0, 10), task.max_steps, False)  # solve, warm
        times, steps = [], 0
        for r in range(runs):
            t0 = time.perf_counter()
            table = solver.run_episodes(task, EpisodeSeeds(r, 0, n), task.max_steps, False)
            times.append(time.perf_counter() - t0)
            steps = int(table.steps.sum())
        out[label] = {"steps": steps, "time_s": _median(times),
                      "steps_per_s": steps / _median(times),
                      "episodes_per_s": n / _median(times)}
    return out


_CHILD = r"""
import json, resource, sys, time
import famsec_core as fc
method, kw = sys.argv[1], json.loads(sys.argv[2])
fc.create("solver", "value-iteration", method=method).solve(fc.create("task", "vip-escort"), 0)
t0 = time.perf_counter()
task = fc.create("task", "vip-escort", **kw)
t1 = time.perf_counter()
mdp = task.tabular()
t2 = time.perf_counter()
info = fc.create("solver", "value-iteration", method=method).solve_mdp(mdp).info()
t3 = time.perf_counter()
print(json.dumps({"construct_s": t1 - t0, "export_s": t2 - t1, "solve_s": t3 - t2,
                  "total_s": t3 - t0, "sweeps": info["sweeps"], "nnz": mdp.nnz,
                  "n_states": mdp.n_states, "n_actions": mdp.n_actions,
                  "value_at_start": info["value_at_start"],
                  "peak_rss_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20}))
"""


def large(runs: int, methods: tuple[str, ...]) -> dict[str, Any]:
    out: dict[str, Any] = {"task": LARGE}
    for method in methods:
        rows = []
        for _ in range(runs):
            proc = subprocess.run([sys.executable, "-c", _CHILD, method, json.dumps(LARGE)],
                                  capture_output=True, text=True, check=True,
                                  env={**os.environ, "PYTHONWARNINGS": "ignore"})
            rows.append(json.loads(proc.stdout.strip().splitlines()[-1]))
        summary = {k: _median([r[k] for r in rows]) for k in
                   ("construct_s", "export_s", "solve_s", "total_s", "peak_rss_gb")}
        summary.update({k: rows[0][k] for k in ("sweeps", "nnz", "n_states", "n_actions",
                                                "value_at_start")})
        summary["per_sweep_s"] = summary["solve_s"] / summary["sweeps"]
        summary["runs"] = rows
        out[method] = summary
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="runs per medium-network figure")
    ap.add_argument("--large-runs", type=int, default=3, help="subprocess runs of the 500-node "
                    "network per method")
    ap.add_argument("--skip-large", action="store_true", help="only the medium network")
    ap.add_argument("--episodes", type=int, default=100_000,
                    help="episodes per run_episodes throughput run")
    ap.add_argument("--large-methods", default="factored,csr",
                    help="comma-separated methods for the 500-node run")
    args = ap.parse_args()
    result: dict[str, Any] = {"load_average": os.getloadavg(), "cpus": os.cpu_count()}
    m = medium(args.runs)
    result["medium"] = m
    f, c, tb = m["famsec"]["factored"], m["famsec"]["csr"], m["pymdptoolbox"]
    print(f"medium ({m['n_states']} states, {f['sweeps']} sweeps): famsec factored "
          f"{f['end_to_end_s'] * 1e3:.2f} ms end to end (export {f['export_s'] * 1e3:.2f} ms, "
          f"{f['per_sweep_s'] * 1e6:.1f} us/sweep), csr {c['end_to_end_s'] * 1e3:.2f} ms "
          f"({c['per_sweep_s'] * 1e6:.1f} us/sweep); pymdptoolbox {tb['end_to_end_s']:.3f} s "
          f"(constructor {tb['constructor_s']:.3f} s, {tb['per_sweep_s'] * 1e6:.1f} us/sweep): "
          f"{m['speedup_end_to_end']:.0f}x end to end ({m['speedup_end_to_end_csr']:.0f}x "
          f"csr), {m['speedup_per_sweep']:.1f}x per sweep; values agree to "
          f"{m['max_value_difference']:.1e}", file=sys.stderr)
    e = episodes(args.episodes, max(1, min(args.runs, 3)))
    result["episodes"] = e
    print("run_episodes (compiled, 1 core): " + "; ".join(
        f"{k} {e[k]['steps_per_s'] / 1e6:.2f} M steps/s ({e[k]['steps'] / e['episodes']:.1f} "
        f"steps per episode)" for k in ("original", "medium")), file=sys.stderr)
    if not args.skip_large:
        methods = tuple(x.strip() for x in args.large_methods.split(",") if x.strip())
        result["large"] = large(args.large_runs, methods)
        for method in methods:
            r = result["large"][method]
            print(f"500-node Watts-Strogatz ({r['n_states']} states, {r['nnz']} transitions, "
                  f"{method}): {r['total_s']:.1f} s total (construct {r['construct_s']:.2f} s, "
                  f"export {r['export_s']:.2f} s, solve {r['solve_s']:.2f} s = "
                  f"{r['sweeps']} sweeps x {r['per_sweep_s'] * 1e3:.1f} ms), peak RSS "
                  f"{r['peak_rss_gb']:.2f} GB", file=sys.stderr)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
