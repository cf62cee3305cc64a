"""History store throughput and x_P behaviour on a VIP-escort history.

1. Throughput: appends per second with one writer and with four writer processes (one
   run of 250 outcomes per transaction), and records read per second.
2. x_P cost for a history of 1000 runs.
3. Behaviour: value iteration on the original network at p_trans = 0.50, 0.55, .., 0.95
   (60 episodes each) is recorded through the engine's sink; x_P is then computed for
   new tasks at p_trans 0.6 / 0.8 / 0.9 and for the medium network, at several
   bandwidths, next to the x_O of the new task's own simulated outcomes.

    .venv/bin/python plugins/past-performance/benchmarks/history_store.py

Prints readable lines to stderr and one JSON object to stdout.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import famsec_core as fc
from famsec_core import HistoryRecord, HistoryStore, OutcomeEvidence
from famsec_core.engine import simulate

SOLVER = {"kind": "solver", "name": "bench", "version": "1", "params": {}}


def _records(n: int, offset: int = 0) -> list[HistoryRecord]:
    rng = np.random.default_rng(offset)
    return [HistoryRecord(("p_trans", "n_nodes"), (rng.uniform(0.5, 1.0), 13.0), SOLVER,
                          rng.choice([2000.0, -2000.0, -300.0], size=250), time.time(),
                          {"name": "vip-escort", "i": offset + i}) for i in range(n)]


def _writer(path: str, n: int, offset: int) -> None:
    store = HistoryStore(path)
    for rec in _records(n, offset):
        store.append(rec)


def throughput(tmp: Path) -> dict[str, float]:
    path = str(tmp / "speed.db")
    store = HistoryStore(path)
    recs = _records(300)
    t = time.perf_counter()
    for rec in recs:
        store.append(rec)
    one = len(recs) / (time.perf_counter() - t)
    ctx = mp.get_context("fork")
    procs = [ctx.Process(target=_writer, args=(path, 150, 1000 * (w + 1))) for w in range(4)]
    t = time.perf_counter()
    for p in procs:
        p.start()
    for p in procs:
        p.join()
    four = 600 / (time.perf_counter() - t)
    t = time.perf_counter()
    n = len(store.records())
    read = n / (time.perf_counter() - t)
    factor = fc.create("factor", "x_P", resamples=0)
    ev = fc.HistoryEvidence(store.records()[:1000], ("p_trans", "n_nodes"), (0.8, 13.0), SOLVER)
    t = time.perf_counter()
    factor.assess(ev)
    xp_ms = 1000 * (time.perf_counter() - t)
    return {"append_per_s_1_writer": round(one, 1), "append_per_s_4_writers": round(four, 1),
            "read_records_per_s": round(read, 1), "x_p_ms_1000_runs": round(xp_ms, 2),
            "records": n}


def behaviour(tmp: Path) -> list[dict]:
    store = HistoryStore(tmp / "vip.db")
    solver = fc.create("solver", "value-iteration")
    for i, p in enumerate(np.round(np.arange(0.5, 0.951, 0.05), 2)):
        task = fc.create("task", "vip-escort", p_trans=float(p))
        simulate(task, solver, episodes=60, seed=i, workers=1, progress=False, sink=store)
    rows = []
    for label, params in (("original p=0.6", {"p_trans": 0.6}),
                          ("original p=0.8", {"p_trans": 0.8}),
                          ("original p=0.9", {"p_trans": 0.9}),
                          ("medium p=0.8", {"network": "medium", "p_trans": 0.8})):
        task = fc.create("task", "vip-escort", **params)
        own = simulate(task, solver, episodes=200, seed=999, workers=1, progress=False)
        x_o = fc.create("factor", "x_O", resamples=0).assess(OutcomeEvidence(own)).value
        ev = store.evidence(task, solver)
        for h in (0.02, 0.05, 0.1, 0.2):
            r = fc.create("factor", "x_P", bandwidth=h, resamples=0).assess(ev)
            rows.append({"task": label, "bandwidth": h, "x_p": round(r.value, 3),
                         "label": r.label, "weighted_n": round(r.inputs["weighted_n"], 1),
                         "ess_kish": round(r.inputs["ess_kish"], 1),
                         "runs_used": r.inputs["used"], "x_o_own": round(float(x_o), 3)})
    return rows


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        speed = throughput(Path(tmp))
        rows = behaviour(Path(tmp))
    print(f"history store: {speed['append_per_s_1_writer']} appends/s (1 writer), "
          f"{speed['append_per_s_4_writers']} appends/s (4 writers), "
          f"{speed['read_records_per_s']} records/s read; x_P over 1000 runs "
          f"{speed['x_p_ms_1000_runs']} ms", file=sys.stderr)
    for r in rows:
        print(f"  {r['task']:15s} h={r['bandwidth']:<5} x_P={r['x_p']:+.3f} ({r['label']}, "
              f"weighted n {r['weighted_n']}, Kish {r['ess_kish']}, runs {r['runs_used']}) "
              f"own x_O={r['x_o_own']:+.3f}", file=sys.stderr)
    print(json.dumps({"benchmark": "history_store", **speed, "behaviour": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
