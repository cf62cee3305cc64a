"""Does x_M see the field's slip from simulated observations? It depends on the policy.

``famsec mission --simulate-observations N`` has the *candidate* act in the world, so
the window holds the transitions that policy produces. A transition tells x_M about
p_trans only when the UGV tries to move: after a "stay" action (an action beyond
deg(u)) only the pursuer moves, whose dynamics the model gets right whatever p_trans.
This measures, for the cautious mission (model p_trans = 0.8), the median x_M over
``--seeds`` windows for worlds at p_trans 0.8 / 0.7 / 0.6, windows of 500 and 2000
transitions, acting with the example's MCTS (depth 3, 200 iterations) and with value
iteration, and the fraction of transitions in which the UGV moved.

    .venv/bin/python plugins/mission/benchmarks/field_detection.py [--seeds 10]

Prints a readable table to stderr and one JSON object to stdout.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from typing import Any

import famsec_core as fc
from famsec_core import TabularTransitionModel, TransitionEvidence
from famsec_core.observations import simulate_observations

COMMAND = "Get the VIP out, but no risks: being caught would be a disaster"
WORLDS = (0.8, 0.7, 0.6)
WINDOWS = (500, 2000)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    args = ap.parse_args(argv)
    spec = fc.create("interpreter", "vip-escort-profiles").interpret(COMMAND).task_spec
    model = fc.create("task", "vip-escort", **spec, p_trans=0.8)
    scored = TabularTransitionModel.from_task(model)
    factor = fc.create("factor", "x_M", resamples=0)
    policies = {"mcts": fc.create("solver", "mcts", depth=3, iterations=200,
                                  exploration=1000.0),
                "value-iteration": fc.create("solver", "value-iteration")}
    rows: list[dict[str, Any]] = []
    for name, solver in policies.items():
        for world_p in WORLDS:
            world = fc.create("task", "vip-escort", **{**model.options, "p_trans": world_p})
            for n in WINDOWS:
                values, moved = [], []
                for seed in range(args.seeds):
                    obs = simulate_observations(model, world, solver, transitions=n, seed=seed)
                    values.append(factor.assess(TransitionEvidence(obs.transitions,
                                                                   scored)).value)
                    moved.append(sum(t.state[0] != t.next_state[0] for t in obs.transitions)
                                 / n)
                rows.append({"policy": name, "world_p_trans": world_p, "window": n,
                             "median_x_M": statistics.median(values),
                             "min_x_M": min(values), "max_x_M": max(values),
                             "ugv_moved": statistics.mean(moved)})
    print(f"{'policy':<16} {'world p':>7} {'window':>6} {'median x_M':>10} "
          f"{'range':>15} {'UGV moved':>9}", file=sys.stderr)
    for r in rows:
        print(f"{r['policy']:<16} {r['world_p_trans']:>7} {r['window']:>6} "
              f"{r['median_x_M']:>10.2f} {r['min_x_M']:>7.2f}..{r['max_x_M']:<6.2f} "
              f"{r['ugv_moved']:>9.2f}", file=sys.stderr)
    print(json.dumps({"model_p_trans": 0.8, "seeds": args.seeds, "rows": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
