"""Exact belief updates per second on the escort with ground sensors: numba vs numpy.

On the original network (13 nodes, the authors' nine sensors) and the medium network (45
nodes, the default 31 highest-degree sensors), tp 0.85 and fp 0.15, the updates of true
episodes (uniformly random actions, a uniform prior over the pursuer's node, episodes
restarted when they end) are drawn once; then the same list of updates is run by

- ``numba``: :meth:`ExactBeliefFilter.update` (input checks, then the compiled kernel);
- ``kernel``: the compiled kernel alone (no checks), the cost inside compiled loops;
- ``numpy``: :meth:`ExactBeliefFilter.update_reference` (dense kernel, product
  likelihood).

Every method's beliefs are checked to agree with the numpy reference (max abs difference
below 1e-12). Each figure is the median of ``--repeats`` runs.

    .venv/bin/python benchmarks/belief_update.py [--updates N] [--repeats R]

Prints one JSON object, then one readable line per network.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from famsec_vip_escort.sensors import sensor_model

from famsec_core import create
from famsec_core.beliefs import ExactBeliefFilter
from famsec_core.beliefs.exact_numba import exact_update_kernel


def _updates(task: Any, filt: ExactBeliefFilter, count: int, seed: int
             ) -> list[tuple[np.ndarray, int, int, np.ndarray]]:
    """``count`` (belief, u, u', bits) of true episodes, beliefs from the exact filter."""
    rng = np.random.default_rng(seed)
    out: list[tuple[np.ndarray, int, int, np.ndarray]] = []
    n = task.n_nodes
    while len(out) < count:
        state = task.initial_state()
        belief = filt.start(np.full(n, 1.0 / n), state[0] - 1)
        for _ in range(task.max_steps):
            nxt, _, done = task.step(state, int(rng.integers(task.n_actions)), rng)
            if done:
                break
            bits = filt.sensors.sample(nxt[1] - 1, rng)
            out.append((belief, state[0] - 1, nxt[0] - 1, bits))
            belief = filt.update(belief, state[0] - 1, nxt[0] - 1, bits).belief
            state = nxt
            if len(out) == count:
                break
    return out


def _time(run: Callable[[], list[np.ndarray]], repeats: int) -> tuple[float, list[np.ndarray]]:
    times, beliefs = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        beliefs = run()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), beliefs


def bench(network: str, count: int, repeats: int) -> dict[str, Any]:
    task = create("task", "vip-escort", network=network)
    model = sensor_model(task.graph)
    lay = task.tabular().factored
    filt = ExactBeliefFilter(lay, model)
    work = _updates(task, filt, count, seed=0)
    filt.update(*work[0])  # compile (or load the cache) outside the timing

    def kernel() -> list[np.ndarray]:
        res = []
        for b, u, u2, o in work:
            out = np.empty(b.shape[0])
            exact_update_kernel(b, u, u2, o, lay.uncontrolled_ptr, lay.uncontrolled_next,
                                lay.uncontrolled_prob, lay.terminal, lay.swap_to_diagonal,
                                model.sensor_index, model.tp, model.fp, out)
            res.append(out)
        return res

    runs = {
        "numba": lambda: [filt.update(*w).belief for w in work],
        "kernel": kernel,
        "numpy": lambda: [filt.update_reference(*w).belief for w in work],
    }
    seconds, beliefs = {}, {}
    for name, run in runs.items():
        seconds[name], beliefs[name] = _time(run, repeats)
    for name in ("numba", "kernel"):
        diff = max(float(np.abs(a - b).max()) for a, b in zip(beliefs[name], beliefs["numpy"]))
        if diff > 1e-12:
            raise SystemExit(f"{network}: {name} differs from numpy by {diff}")
    return {"network": network, "n_nodes": task.n_nodes, "n_sensors": model.n_sensors,
            "updates": count, "repeats": repeats,
            "updates_per_second": {k: count / v for k, v in seconds.items()}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--updates", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    results = [bench(net, args.updates, args.repeats) for net in ("original", "medium")]
    print(json.dumps(results))
    for r in results:
        rate = r["updates_per_second"]
        print(f"{r['network']} ({r['n_nodes']} nodes, {r['n_sensors']} sensors): "
              f"numba {rate['numba']:,.0f}/s, kernel {rate['kernel']:,.0f}/s, "
              f"numpy {rate['numpy']:,.0f}/s ({rate['numba'] / rate['numpy']:.1f}x)")


if __name__ == "__main__":
    main()
