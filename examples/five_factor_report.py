"""All five FaMSeC factors for one VIP-escort mission: one declared assessment.

The story: an operator tells the UGV "get the VIP out, but no risks: being caught would
be a disaster". One :class:`famsec_core.assessment.Assessment` declares what to assess,
and running it

1. interprets the command (x_I) and configures the task with the profile it read;
2. simulates the candidate solver (MCTS, depth 3) on the agent's model of the world
   (p_trans = 0.8) and compares it with a trusted solver (value iteration) on that
   model (x_Q), and assesses the candidate's outcome distribution (x_O);
3. checks the model against transitions seen in the field, where the UGV in fact slips
   more often (p_trans = 0.7): here the field is *simulated* (the candidate acting in a
   p_trans = 0.7 world), and the report says so (x_M);
4. looks up how runs of the same solver went on similar tasks, recorded in a history
   file by the simulation engine (x_P);

and reports the five factors as a table and as JSON. The same report from the command
line::

    famsec mission --command "Get the VIP out, but no risks: being caught would be a disaster" \\
        -t p_trans=0.8 --solver mcts -s depth=3 -s iterations=200 -s exploration=1000 \\
        --trusted-solver value-iteration --simulate-observations 2000 \\
        --world-param p_trans=0.7 --history FILE --episodes 100 --seed 1 \\
        -F x_Q:resamples=200 -F x_O:resamples=200 -F x_P:resamples=200 --no-store

Run it with

    .venv/bin/python examples/five_factor_report.py [--json FILE] [--history FILE]

It takes a few seconds (the first run of a fresh checkout also compiles MCTS's kernels).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import famsec_core as fc
from famsec_core import HistoryStore, SelfConfidenceReport
from famsec_core.assessment import (
    Assessment,
    Candidate,
    Command,
    ComponentChoice,
    FactorChoice,
    HistoryFile,
    SimulatedField,
    SimulatedTrusted,
)
from famsec_core.engine import simulate

COMMAND = "Get the VIP out, but no risks: being caught would be a disaster"
MODEL_P, WORLD_P = 0.8, 0.7
EPISODES = 100
FIELD_TRANSITIONS = 2000
CANDIDATE = {"depth": 3, "iterations": 200, "exploration": 1000.0}


def fill_history(store: HistoryStore, spec: Mapping[str, Any], solver: fc.Solver) -> None:
    """Earlier missions: the engine appends each run to the store through its sink."""
    for i, p in enumerate((0.65, 0.75, 0.8, 0.85, 0.95)):
        task = fc.create("task", "vip-escort", p_trans=p, **spec)
        simulate(task, solver, episodes=40, seed=100 + i, workers=1, progress=False,
                 sink=store)
    other = fc.create("task", "vip-escort", network="medium", p_trans=0.8, **spec)
    simulate(other, solver, episodes=20, seed=99, workers=1, progress=False, sink=store)


def mission(history_path: Path) -> Assessment:
    """The mission, declared: nothing is built or simulated yet."""
    return Assessment(
        task=ComponentChoice("vip-escort", {"p_trans": MODEL_P}),
        candidates=(Candidate("mcts", "mcts", CANDIDATE),),
        trusted=SimulatedTrusted("value-iteration", label="value iteration"),
        factors={kind: FactorChoice(params={"resamples": 200})
                 for kind in ("x_Q", "x_O", "x_P")},
        evidence={"x_I": Command(COMMAND, "vip-escort-profiles"),
                  "x_M": SimulatedField({"p_trans": WORLD_P}, steps=FIELD_TRANSITIONS),
                  "x_P": HistoryFile(history_path)},
        episodes=EPISODES, seed=1)


def five_factor_report(history_path: Path) -> SelfConfidenceReport:
    """Run the mission (filling a fresh history first); the candidate's report."""
    store = HistoryStore(history_path)
    if len(store) == 0:  # a fresh history: record some earlier missions first
        profile = fc.create("interpreter", "vip-escort-profiles").interpret(COMMAND)
        fill_history(store, profile.task_spec, fc.create("solver", "mcts", **CANDIDATE))
    store.close()
    result = mission(history_path).run(workers=1, progress=False)
    return result.annotated_report()   # the candidate's report, with the run's notes


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", metavar="FILE", help="also write the report as JSON here")
    ap.add_argument("--history", metavar="FILE",
                    help="history store to use (default: a fresh one in a temporary folder)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(args.history) if args.history else Path(tmp) / "history.db"
        report = five_factor_report(path)
    print(report.table())
    text = json.dumps(report.to_json(), indent=2, allow_nan=False)
    if args.json:
        Path(args.json).write_text(text + "\n", encoding="utf-8")
    else:
        print(text)
    assert SelfConfidenceReport.from_json(json.loads(text)) == report  # lossless round trip
    return 0


if __name__ == "__main__":
    sys.exit(main())
