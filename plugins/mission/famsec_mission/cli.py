"""``famsec mission``: the five-factor self-confidence report for one VIP-escort mission.

    famsec mission --command "get the VIP out, but no risks" \\
        --solver mcts -s depth=3 -s iterations=200 -s exploration=1000 \\
        --trusted-solver value-iteration \\
        --simulate-observations 500 --world-param p_trans=0.7 \\
        --history past.db --episodes 100 --seed 1

Prints :meth:`~famsec_core.SelfConfidenceReport.table` (with the notes), or with
``--json`` the whole report (every factor's drill-down), which
``SelfConfidenceReport.from_json`` reads back.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from famsec_core import FACTOR_KINDS, ParameterError
from famsec_core.cli.helpers import (
    add_store_arguments,
    build_component,
    parse_assignments,
    parse_factor_params,
    parse_int,
    parse_number_assignments,
    print_json,
    result_store,
)

__all__ = ["NAME", "HELP", "add_parser", "run"]

NAME = "mission"
HELP = ("the five-factor self-confidence report (x_I, x_M, x_Q, x_O, x_P) for one mission: "
        "a command, a candidate solver, a trusted solver or surrogate, observed transitions "
        "and a history of past runs")


def add_parser(p: argparse.ArgumentParser) -> None:
    p.add_argument("--command", required=True, metavar="TEXT",
                   help="the operator's command (interpreted for x_I; its profile sets the "
                        "task's rewards)")
    p.add_argument("--task", default="vip-escort", metavar="NAME",
                   help="the task the command configures (default vip-escort)")
    p.add_argument("--interpreter", default="vip-escort-profiles", metavar="NAME",
                   help="the command interpreter (default vip-escort-profiles)")
    p.add_argument("-t", "--task-param", action="append", default=[], metavar="KEY=VALUE",
                   help="a task parameter (repeatable); overrides the command's profile")
    p.add_argument("--solver", required=True, metavar="NAME", help="the candidate solver")
    p.add_argument("-s", "--solver-param", action="append", default=[], metavar="KEY=VALUE",
                   help="a candidate solver parameter (repeatable)")
    ref = p.add_mutually_exclusive_group(required=True)
    ref.add_argument("--trusted-solver", metavar="NAME",
                     help="the trusted solver, simulated on the same task (x_Q's r spans both "
                          "solvers' episodes)")
    ref.add_argument("--surrogate", metavar="MODEL",
                     help="a surrogate of the trusted solver (`famsec surrogate fit`); r is "
                          "the one stored with it")
    p.add_argument("--trusted-param", action="append", default=[], metavar="KEY=VALUE",
                   help="a trusted solver parameter (repeatable; with --trusted-solver)")
    p.add_argument("--trusted-episodes", metavar="N",
                   help="trusted solver episodes (default: --episodes)")
    p.add_argument("--solver-input", action="append", default=[], metavar="KEY=VALUE",
                   help="a trusted-solver input of the surrogate (with --surrogate; default: "
                        "the candidate's parameter of the same name)")
    obs = p.add_mutually_exclusive_group()
    obs.add_argument("--observations", metavar="FILE",
                     help="observed transitions for x_M, JSON Lines: "
                          '{"state": [u, p], "action": a, "next_state": [u2, p2]} per line')
    obs.add_argument("--simulate-observations", metavar="N",
                     help="instead, simulate N field transitions: the candidate acting in a "
                          "world set by --world-param (the report says they are simulated)")
    p.add_argument("--world-param", action="append", default=[], metavar="KEY=VALUE",
                   help="how the simulated world differs from the model, e.g. p_trans=0.7 "
                        "(repeatable; with --simulate-observations)")
    p.add_argument("--save-observations", metavar="FILE",
                   help="write the simulated transitions to FILE as JSON Lines")
    p.add_argument("--history", metavar="FILE", help="a history store of past runs for x_P")
    p.add_argument("--record-history", action="store_true",
                   help="append this candidate run to --history after x_P is assessed "
                        "(creates the file if it does not exist)")
    p.add_argument("--episodes", default="100", metavar="N",
                   help="candidate episodes (default 100)")
    p.add_argument("--seed", default="0", metavar="S", help="the run seed (default 0)")
    p.add_argument("--workers", metavar="W", help="worker processes for the simulations")
    p.add_argument("--factor", action="append", default=[], metavar="KIND=NAME",
                   help="the implementation of a factor kind, e.g. x_O=goa (repeatable)")
    p.add_argument("-F", "--factor-param", action="append", default=[],
                   metavar="KIND:KEY=VALUE",
                   help="a factor parameter, e.g. x_Q:resamples=2000 (repeatable)")
    add_store_arguments(p)
    p.add_argument("--json", action="store_true",
                   help="print the full report (every factor's drill-down) as JSON")


def _factors(items: Sequence[str]) -> dict[str, str]:
    out = parse_assignments(items, "--factor")
    bad = sorted(set(out) - set(FACTOR_KINDS))
    if bad:
        raise ParameterError(f"--factor {bad[0]}={out[bad[0]]}: {bad[0]!r} is not a factor kind "
                             f"(kinds: {', '.join(FACTOR_KINDS)})")
    return out


def _check_combinations(args: argparse.Namespace) -> None:
    if args.trusted_param and not args.trusted_solver:
        raise ParameterError("--trusted-param goes with --trusted-solver")
    if args.trusted_episodes is not None and not args.trusted_solver:
        raise ParameterError("--trusted-episodes goes with --trusted-solver (a surrogate is "
                             "not simulated)")
    if args.solver_input and not args.surrogate:
        raise ParameterError("--solver-input goes with --surrogate")
    if (args.world_param or args.save_observations) and args.simulate_observations is None:
        raise ParameterError("--world-param and --save-observations go with "
                             "--simulate-observations N")
    if args.record_history and not args.history:
        raise ParameterError("--record-history needs --history FILE")


def run(args: argparse.Namespace) -> int:
    from famsec_core.observations import FieldSimulation
    from famsec_core.plugins import get_registry

    from .mission import assess_mission

    _check_combinations(args)
    episodes = parse_int(args.episodes, "--episodes", low=1)
    seed = parse_int(args.seed, "--seed", low=0)
    workers = parse_int(args.workers, "--workers", low=1) if args.workers else None
    trusted_episodes = (parse_int(args.trusted_episodes, "--trusted-episodes", low=1)
                        if args.trusted_episodes is not None else None)
    factors = _factors(args.factor)
    fparams = parse_factor_params(args.factor_param,
                                  {k: factors.get(k, k) for k in FACTOR_KINDS}, what="KIND")
    task_cls = get_registry().entry("task", args.task).component
    task_params = task_cls.params.parse_assignments(args.task_param, owner=task_cls.label())
    candidate = build_component("solver", args.solver, args.solver_param)
    trusted: Any = (build_component("solver", args.trusted_solver, args.trusted_param)
                    if args.trusted_solver else args.surrogate)
    observations: Any = args.observations
    if args.simulate_observations is not None:
        n = parse_int(args.simulate_observations, "--simulate-observations", low=1)
        world = task_cls.params.parse_assignments(args.world_param, owner=task_cls.label())
        observations = FieldSimulation(n, world, save_to=args.save_observations)
    report = assess_mission(
        args.command, candidate=candidate, trusted=trusted, observations=observations,
        history=args.history, record_history=args.record_history, task=args.task,
        task_params=task_params, interpreter=args.interpreter, episodes=episodes,
        trusted_episodes=trusted_episodes, seed=seed,
        solver_inputs=parse_number_assignments(args.solver_input, "--solver-input"),
        factors=factors, factor_params=fparams, workers=workers, store=result_store(args),
        progress=None)
    if args.json:
        print_json(report.to_json())
    else:
        print(report.table())
    return 0
