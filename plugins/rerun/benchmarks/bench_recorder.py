"""Time writing a recording the size `famsec reproduce --rerun` writes.

A 45-node network, EPISODES synthetic 100-step episodes with MCTS-like decisions over 7
actions, 11 reward histograms of 250 samples and a 10-point sweep. Prints one JSON object
and a readable line. Usage: python plugins/rerun/benchmarks/bench_recorder.py [EPISODES]
"""

from __future__ import annotations

import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from famsec_core.values import EpisodeRecord


def synthetic_episode(index: int, rng: np.random.Generator, n_nodes: int, steps: int,
                      n_actions: int) -> EpisodeRecord:
    states = tuple((int(u), int(p)) for u, p in rng.integers(1, n_nodes + 1, (steps + 1, 2)))
    rewards = tuple(float(r) for r in rng.choice([-200.0, -100.0], steps))
    decisions = tuple({"q": rng.normal(0, 500, n_actions).tolist(),
                       "n": rng.integers(0, 300, n_actions).tolist()} for _ in range(steps))
    return EpisodeRecord(index=index, reward=sum(rewards), discounted_return=0.0, steps=steps,
                         outcome="timeout", states=states, actions=(0,) * steps,
                         rewards=rewards, decisions=decisions)


def run_once(episodes: int, folder: Path) -> dict[str, float]:
    from famsec_rerun import TraceRecorder

    rng = np.random.default_rng(0)
    n = 45
    pos = {i: (float(x), float(y)) for i, (x, y) in enumerate(rng.random((n, 2)), start=1)}
    edges = [(i, i + 1) for i in range(1, n)] + [(1, n)]
    eps = [synthetic_episode(i, rng, n, 100, 7) for i in range(episodes)]
    path = folder / "bench.rrd"
    t0 = time.perf_counter()
    with TraceRecorder(path) as rec:
        rec.log_graph("network", list(pos), edges, pos)
        t1 = time.perf_counter()
        for ep in eps:
            rec.log_episode(f"episodes/ep{ep.index}", ep, pos,
                            lambda s: {"ugv": s[0], "pursuer": s[1]})
        t2 = time.perf_counter()
        for d in range(11):
            rec.log_histogram(f"histograms/d{d}", rng.normal(0, 1000, 250), bins=30)
        rec.log_sweep("sweep", range(1, 11), rng.random(10), "x_Q")
    t3 = time.perf_counter()
    return {"total_s": t3 - t0, "episodes_s": t2 - t1,
            "per_step_ms": 1e3 * (t2 - t1) / (100 * episodes),
            "file_mb": path.stat().st_size / 1e6}


def main() -> None:
    episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    import rerun  # noqa: F401 - import cost is not what we measure

    with tempfile.TemporaryDirectory() as tmp:
        run_once(1, Path(tmp))  # warm-up (rerun's lazy initialisation)
        runs = [run_once(episodes, Path(tmp)) for _ in range(5)]
    result = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    result["episodes"] = episodes
    print(json.dumps(result))
    print(f"{episodes} episodes x 100 steps + 11 histograms + sweep: "
          f"{result['total_s']:.2f} s (median of 5), {result['per_step_ms']:.2f} ms per "
          f"episode step, {result['file_mb']:.1f} MB")


if __name__ == "__main__":
    main()
