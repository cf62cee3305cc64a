"""How long a five-factor mission report takes, end to end and per part.

The mission of ``examples/five_factor_report.py`` (the cautious command, MCTS depth 3 with
200 iterations against value iteration, 100 episodes each, 2000 simulated field
transitions, a history of six runs), measured

1. in one process, warm (median of ``--repeat`` runs): the whole assessment (planned and
   run, as ``famsec mission`` does) and its parts timed separately (interpretation, field
   simulation, x_M scoring, candidate and trusted simulation, the factors);
2. as a fresh ``famsec mission`` process (median of three): imports and plugin loading
   included.

    .venv/bin/python plugins/mission/benchmarks/mission_report.py [--repeat 5]

Prints readable lines to stderr and one JSON object to stdout.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import famsec_core as fc
from famsec_core import (
    HistoryStore,
    OutcomeEvidence,
    RewardRange,
    SolverQualityEvidence,
    TabularTransitionModel,
    TransitionEvidence,
)
from famsec_core.assessment import (
    Assessment,
    Candidate,
    Command,
    ComponentChoice,
    HistoryFile,
    SimulatedField,
    SimulatedTrusted,
)
from famsec_core.engine import simulate
from famsec_core.observations import simulate_observations

COMMAND = "Get the VIP out, but no risks: being caught would be a disaster"
EPISODES, FIELD = 100, 2000


def candidate() -> fc.Solver:
    return fc.create("solver", "mcts", depth=3, iterations=200, exploration=1000.0)


def fill(store: HistoryStore, spec: dict[str, Any]) -> None:
    for i, p in enumerate((0.65, 0.75, 0.8, 0.85, 0.95)):
        task = fc.create("task", "vip-escort", p_trans=p, **spec)
        simulate(task, candidate(), episodes=40, seed=100 + i, workers=1, progress=False,
                 sink=store)
    other = fc.create("task", "vip-escort", network="medium", p_trans=0.8, **spec)
    simulate(other, candidate(), episodes=20, seed=99, workers=1, progress=False, sink=store)


def median_time(fn: Callable[[], Any], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    out: dict[str, Any] = {"episodes": EPISODES, "field_transitions": FIELD,
                           "repeat": args.repeat}
    with tempfile.TemporaryDirectory() as tmp:
        history = Path(tmp) / "history.db"
        interpreter = fc.create("interpreter", "vip-escort-profiles")
        spec = dict(interpreter.interpret(COMMAND).task_spec)
        fill(HistoryStore(history), spec)
        trusted = fc.create("solver", "value-iteration")
        mission = Assessment(
            task=ComponentChoice("vip-escort"),
            candidates=(Candidate("mcts", "mcts", dict(candidate().options)),),
            trusted=SimulatedTrusted("value-iteration"),
            evidence={"x_I": Command(COMMAND, "vip-escort-profiles"),
                      "x_M": SimulatedField({"p_trans": 0.7}, FIELD),
                      "x_P": HistoryFile(history)},
            episodes=EPISODES, seed=1)

        def whole() -> Any:
            return mission.run(workers=1, progress=False, store=None)

        whole()  # compile and train once
        out["assessment_s"] = median_time(whole, args.repeat)
        task = fc.create("task", "vip-escort", **spec)
        world = fc.create("task", "vip-escort", **{**task.options, "p_trans": 0.7})
        obs = simulate_observations(task, world, candidate(), transitions=FIELD, seed=1)
        cand = simulate(task, candidate(), episodes=EPISODES, seed=1, workers=1, progress=False)
        ref = simulate(task, trusted, episodes=EPISODES, seed=1, workers=1, progress=False)
        rr = RewardRange.spanning(cand, ref)
        parts = {
            "interpret": lambda: interpreter.interpret(COMMAND),
            "field_simulation": lambda: simulate_observations(task, world, candidate(),
                                                              transitions=FIELD, seed=1),
            "x_M_scoring": lambda: fc.create("factor", "x_M").assess(
                TransitionEvidence(obs.transitions, TabularTransitionModel.from_task(task))),
            "candidate_simulation": lambda: simulate(task, candidate(), episodes=EPISODES,
                                                     seed=1, workers=1, progress=False),
            "trusted_simulation": lambda: simulate(task, trusted, episodes=EPISODES, seed=1,
                                                   workers=1, progress=False),
            "x_Q": lambda: fc.create("factor", "x_Q").assess(
                SolverQualityEvidence(candidate=cand, trusted=ref, reward_range=rr)),
            "x_O": lambda: fc.create("factor", "x_O").assess(OutcomeEvidence(cand)),
            "x_P": lambda: fc.create("factor", "x_P").assess(
                HistoryStore(history).evidence(task, candidate())),
        }
        out["parts_s"] = {name: median_time(fn, args.repeat) for name, fn in parts.items()}
        cli = [sys.executable, "-m", "famsec_core.cli", "mission", "--command", COMMAND,
               "--solver", "mcts", "-s", "depth=3", "-s", "iterations=200",
               "-s", "exploration=1000", "--trusted-solver", "value-iteration",
               "--simulate-observations", str(FIELD), "--world-param", "p_trans=0.7",
               "--history", str(history), "--episodes", str(EPISODES), "--seed", "1",
               "--workers", "1", "--no-store"]
        out["cli_process_s"] = median_time(
            lambda: subprocess.run(cli, check=True, capture_output=True), 3)
    print(f"the assessment (warm, median of {args.repeat}): {out['assessment_s']:.3f} s",
          file=sys.stderr)
    for name, t in out["parts_s"].items():
        print(f"  {name:<24} {t * 1000:8.1f} ms", file=sys.stderr)
    print(f"famsec mission, fresh process (median of 3): {out['cli_process_s']:.2f} s",
          file=sys.stderr)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
