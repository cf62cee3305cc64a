"""Episodes that adaptive episode counts need to reach an x_Q interval half-width target.

Settings, each from the paper plugin's shipped assessment files (``famsec_paper/assessments``)
with the MCTS candidate swept over the given depths only (one depth: that setting's own
count; several: one assessment whose runs all grow together until every x_Q meets the
target, with the reward range they share):

- ``classes``: the solver-class comparison (``classes.toml``: the original network, p_trans
  0.8, MCTS with 2,000 iterations against value iteration), MCTS depth 3, depth 10, and
  both in one assessment;
- ``experiment-1``: experiment 1 (``experiment-1.toml``: p_trans 0.7, MCTS with 100
  iterations against MCTS depth 9), depth 3.

Each setting runs ``Assessment.run(adaptive=AdaptiveEpisodes(target, batch, cap))`` for
every seed in ``--seeds``: batches of ``--batch`` episodes until the x_Q interval's
half-width is at most ``--target`` (default 0.05), at most ``--cap`` episodes. x_Q is the
files' own factor (``solver-quality``, 1,000 bootstrap resamples, 95%); the drill-down's
bootstrap note says whether the trusted and candidate episodes were resampled jointly
(paired) or independently, so a re-run after a change to the bootstrap shows which it
measured.

    .venv/bin/python benchmarks/adaptive_counts.py [--json] [--seeds 0 1 2] [--target 0.05]
        [--batch 100] [--cap 20000] [--workers W] [--store DIR]

Prints a readable line per setting and seed, or one JSON object with ``--json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import attrs
from famsec_paper.shipped import load_shipped

import famsec_core as fc
from famsec_core.assessment import AdaptiveEpisodes, Assessment, Sweep

#: (setting, shipped file, MCTS depths of the candidates).
SETTINGS: tuple[tuple[str, str, tuple[int, ...]], ...] = (
    ("classes", "classes.toml", (3,)),
    ("classes", "classes.toml", (10,)),
    ("classes", "classes.toml", (3, 10)),
    ("experiment-1", "experiment-1.toml", (3,)),
)


def mcts_depths(file: str, depths: tuple[int, ...], seed: int) -> Assessment:
    """The shipped assessment ``file`` with its MCTS candidate at ``depths`` only."""
    declared = load_shipped(file)
    mcts = next(c for c in declared.candidates if c.solver == "mcts")
    return attrs.evolve(declared, candidates=(mcts,), sweep=Sweep({"solver.depth": depths}),
                        seed=seed)


def measure(file: str, depths: tuple[int, ...], seed: int, rule: AdaptiveEpisodes,
            workers: int | None, store: str | None) -> dict[str, Any]:
    t0 = time.perf_counter()
    result = mcts_depths(file, depths, seed).run(workers=workers, store=store,
                                                 progress=False, adaptive=rule)
    wall = time.perf_counter() - t0
    outcome = result.adaptive
    assert outcome is not None
    per_x_q = []
    for cand, p in zip(result.candidates, outcome.precisions, strict=True):
        xq = cand.report["x_Q"]
        per_x_q.append({"candidate": cand.label, "x_Q": xq.value, "half_width": p.half_width,
                        "reached": p.reached,
                        "interval": [xq.interval.low, xq.interval.high] if xq.interval
                        else None,
                        "bootstrap": xq.inputs.get("bootstrap", {}).get("note"),
                        "non_gaussian": xq.has_flag("non-gaussian")})
    return {"seed": seed, "episodes": outcome.episodes, "stopped_by": outcome.stopped_by,
            "x_Q": per_x_q,
            "reward_range": [result.reward_range.low, result.reward_range.high]
            if result.reward_range else None,
            "half_widths": [[c.episodes, *c.half_widths] for c in outcome.checks],
            "wall_s": round(wall, 2)}


def conditions() -> dict[str, Any]:
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, cwd=Path(__file__).parent, check=False).stdout.strip()
    except OSError:
        commit = ""
    return {"load_average": list(os.getloadavg()), "cpus": os.cpu_count(),
            "python": platform.python_version(), "famsec": fc.__version__, "commit": commit,
            "note": "the machine is shared with other engineers; the counts do not depend "
                    "on load, only the wall times do"}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--target", type=float, default=0.05)
    ap.add_argument("--batch", type=int, default=100)
    ap.add_argument("--cap", type=int, default=20_000)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--store", default=None, help="a result store folder (default: none)")
    ap.add_argument("--only", choices=sorted({s for s, _, _ in SETTINGS}), default=None,
                    help="one setting only")
    args = ap.parse_args(argv)
    rule = AdaptiveEpisodes(args.target, args.batch, args.cap)
    out: dict[str, Any] = {"rule": rule.to_json(), "seeds": args.seeds, "settings": [],
                           "conditions": conditions(),
                           "command": " ".join([Path(sys.argv[0]).name, *(argv or sys.argv[1:])])}
    for setting, file, depths in SETTINGS:
        if args.only is not None and setting != args.only:
            continue
        runs = []
        name = f"{setting} depth {' and '.join(map(str, depths))}"
        for seed in args.seeds:
            run = measure(file, depths, seed, rule, args.workers, args.store)
            runs.append(run)
            if not args.json:
                xqs = ", ".join(f"{x['candidate']}: x_Q {x['x_Q']:.3f} +- "
                                f"{x['half_width']:.3f}" for x in run["x_Q"])
                print(f"{name} seed {seed}: {run['episodes']} episodes ({run['stopped_by']}); "
                      f"{xqs}; {run['x_Q'][0]['bootstrap']}; {run['wall_s']} s", flush=True)
        counts = [r["episodes"] for r in runs]
        entry = {"setting": setting, "file": file, "depths": list(depths), "runs": runs,
                 "episodes_median": statistics.median(counts), "episodes_min": min(counts),
                 "episodes_max": max(counts),
                 "all_reached": all(r["stopped_by"] == "target" for r in runs)}
        out["settings"].append(entry)
        if not args.json:
            print(f"  -> {name}: median {entry['episodes_median']} episodes "
                  f"(min {entry['episodes_min']}, max {entry['episodes_max']}) to half-width "
                  f"{args.target:g}", flush=True)
    if args.json:
        print(json.dumps(out))
    else:
        print(f"conditions: {json.dumps(out['conditions'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
