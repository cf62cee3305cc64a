"""``famsec assess``: x_Q and x_O of a candidate solver on a task, against a surrogate.

    famsec assess --surrogate exp3-mlp.json --task vip-escort -t p_trans=0.25 \\
        -t rwd_sense=-100 --solver mcts -s depth=3 -s iterations=1000 \\
        -s exploration=1000 --episodes 250 --seed 1
"""

from __future__ import annotations

import argparse
from typing import Any

from ..engine import MAX_EPISODES
from ..pipeline import DEFAULT_FACTORS, assess
from ..surrogates import load_surrogate
from .helpers import (
    add_component_arguments,
    add_store_arguments,
    build_component,
    parse_factor_params,
    parse_int,
    parse_number_assignments,
    print_json,
    result_store,
)

__all__ = ["NAME", "HELP", "add_parser", "run"]

NAME = "assess"
HELP = ("simulate a candidate solver on a task and assess it (x_Q, x_O) against a surrogate "
        "of the trusted solver")


def add_parser(p: argparse.ArgumentParser) -> None:
    p.add_argument("--surrogate", required=True, metavar="MODEL",
                   help="a model file written by `famsec surrogate fit`")
    add_component_arguments(p)
    p.add_argument("--episodes", required=True, metavar="N", help="candidate episodes (>= 1)")
    p.add_argument("--seed", required=True, metavar="S", help="the candidate run's seed")
    p.add_argument("--solver-input", action="append", default=[], metavar="KEY=VALUE",
                   help="a trusted-solver input of the surrogate (e.g. exploration=100); "
                        "default: the candidate's parameter of the same name")
    p.add_argument("--factor", action="append", default=None, metavar="NAME",
                   help="a factor to compute (repeatable; default "
                        f"{' and '.join(DEFAULT_FACTORS)})")
    p.add_argument("--factor-param", "-F", action="append", default=[], metavar="NAME:KEY=VALUE",
                   help="a factor parameter, e.g. x_Q:resamples=2000 or x_O:theta=0")
    p.add_argument("--workers", metavar="W", help="worker processes for the candidate's run")
    add_store_arguments(p)
    p.add_argument("--json", action="store_true",
                   help="print the full report (every factor's drill-down) as JSON")


def _text(report: Any) -> str:
    lines = [report.table()]
    xq = report["x_Q"] if "x_Q" in report else None
    if xq is not None:
        s, c = xq.inputs["surrogate"], xq.inputs["candidate"]
        lines.append(f"trusted (predicted): mean {s['predicted_mean']:.1f} +- "
                     f"{s['mean_sd']:.1f}, std {s['predicted_std']:.1f} +- {s['std_sd']:.1f}"
                     f"   in domain: {'yes' if s['in_domain'] else 'NO'}")
        run = xq.inputs["candidate_run"]
        outcomes = ", ".join(f"{k} {v}" for k, v in (run.get("outcomes") or {}).items())
        lines.append(f"candidate (simulated): mean {c['mean']:.1f}, std {c['std']:.1f}, "
                     f"{c['n']} episodes" + (f" ({outcomes})" if outcomes else ""))
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    episodes = parse_int(args.episodes, "--episodes", low=1, high=MAX_EPISODES)
    seed = parse_int(args.seed, "--seed", low=0)
    workers = parse_int(args.workers, "--workers", low=1) if args.workers else None
    factors = tuple(args.factor or DEFAULT_FACTORS)
    fparams = parse_factor_params(args.factor_param, {f: f for f in factors})
    surrogate = load_surrogate(args.surrogate)
    task = build_component("task", args.task, args.task_param)
    solver = build_component("solver", args.solver, args.solver_param)
    inputs = parse_number_assignments(args.solver_input, "--solver-input")
    report = assess(surrogate, task, solver, episodes=episodes, seed=seed,  # type: ignore[arg-type]
                    solver_inputs=inputs, factors=factors, factor_params=fparams,
                    workers=workers, store=result_store(args))
    if args.json:
        doc = report.to_json()
        doc["surrogate_file"] = args.surrogate
        print_json(doc)
    else:
        print(_text(report))
    return 0
