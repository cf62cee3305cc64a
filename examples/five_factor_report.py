"""All five FaMSeC factors for one VIP-escort mission, step by step.

The story: an operator tells the UGV "get the VIP out, but no risks: being caught would
be a disaster". The agent

1. interprets the command (x_I) and configures the task with the profile it read;
2. plans with its model of the world (p_trans = 0.8) and compares its candidate solver
   (MCTS, depth 3) with a trusted one (value iteration) on that model (x_Q), and
   assesses the candidate's outcome distribution (x_O);
3. checks its model against transitions observed in the field, where the UGV in fact
   slips more often (p_trans = 0.7) (x_M);
4. looks up how runs of the same solver went on similar tasks, recorded in a history
   store by the simulation engine (x_P);

and reports the five factors as a table and as JSON. Run it with

    .venv/bin/python examples/five_factor_report.py [--json FILE] [--history FILE]

It takes a few seconds (the first run of a fresh checkout also compiles MCTS's kernels).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import famsec_core as fc
from famsec_core import (
    InterpretationEvidence,
    OutcomeEvidence,
    RewardRange,
    SelfConfidenceReport,
    SolverQualityEvidence,
    Transition,
    TransitionEvidence,
)
from famsec_core.engine import episode_seeds, run_episode, simulate
from famsec_model_validity import TabularTransitionModel
from famsec_past_performance import HistoryStore

COMMAND = "Get the VIP out, but no risks: being caught would be a disaster"
MODEL_P, WORLD_P = 0.8, 0.7
EPISODES = 100


def interpret(command: str) -> tuple[fc.FactorResult, dict]:
    """x_I, and the task parameters of the profile the command was read as."""
    interpreter = fc.create("interpreter", "vip-escort-profiles")
    reading = interpreter.interpret(command)
    x_i = fc.create("factor", "x_I").assess(InterpretationEvidence(reading))
    return x_i, dict(reading.task_spec)


def fill_history(store: HistoryStore, spec: dict, solver: fc.Solver) -> None:
    """Earlier missions: the engine appends each run to the store through its sink."""
    for i, p in enumerate((0.65, 0.75, 0.8, 0.85, 0.95)):
        task = fc.create("task", "vip-escort", p_trans=p, **spec)
        simulate(task, solver, episodes=40, seed=100 + i, workers=1, progress=False,
                 sink=store)
    other = fc.create("task", "vip-escort", network="medium", p_trans=0.8, **spec)
    simulate(other, solver, episodes=20, seed=99, workers=1, progress=False, sink=store)


def field_transitions(model_task: fc.Task, world_task: fc.Task, episodes: int
                      ) -> list[Transition]:
    """Transitions observed in the world, acting with the policy planned on the model."""
    policy = fc.create("solver", "value-iteration").solve(model_task, seed=0)
    out: list[Transition] = []
    for i, seq in enumerate(episode_seeds(7, episodes)):
        ep = run_episode(world_task, policy, seq, i, world_task.max_steps, record=True)
        out += [Transition(s, a, s2) for s, a, s2 in zip(ep.states, ep.actions, ep.states[1:])]
    return out


def five_factor_report(history_path: Path) -> SelfConfidenceReport:
    x_i, spec = interpret(COMMAND)
    model_task = fc.create("task", "vip-escort", p_trans=MODEL_P, **spec)
    world_task = fc.create("task", "vip-escort", p_trans=WORLD_P, **spec)
    candidate = fc.create("solver", "mcts", depth=3, iterations=200, exploration=1000.0)
    trusted = fc.create("solver", "value-iteration")

    store = HistoryStore(history_path)
    if len(store) == 0:
        fill_history(store, spec, candidate)

    cand = simulate(model_task, candidate, episodes=EPISODES, seed=1, workers=1,
                    progress=False)
    ref = simulate(model_task, trusted, episodes=EPISODES, seed=1, workers=1, progress=False)
    rr = RewardRange.spanning(cand, ref, source="min/max of both solvers' episodes")
    x_q = fc.create("factor", "x_Q", bootstrap=200).assess(
        SolverQualityEvidence(candidate=cand, trusted=ref, reward_range=rr))
    x_o = fc.create("factor", "x_O", bootstrap=200).assess(OutcomeEvidence(cand))

    observed = field_transitions(model_task, world_task, episodes=60)
    x_m = fc.create("factor", "x_M").assess(
        TransitionEvidence(observed, TabularTransitionModel.from_task(model_task)))

    x_p = fc.create("factor", "x_P", bootstrap=200).assess(store.evidence(model_task, candidate))

    notes = (f"command: {COMMAND!r}",
             f"model p_trans = {MODEL_P}; field p_trans = {WORLD_P} "
             f"({len(observed)} observed transitions)",
             f"history: {len(store)} runs in {history_path}")
    return SelfConfidenceReport(task=model_task.config(), solver=candidate.config(),
                                factors=(x_i, x_m, x_q, x_o, x_p), notes=notes)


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
