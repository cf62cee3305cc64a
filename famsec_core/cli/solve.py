"""``famsec solve``: solve a task once and report what the solver knows."""

from __future__ import annotations

import argparse
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from .. import contracts
from ..components import require_support
from ..values import to_jsonable
from .helpers import add_component_arguments, build_component, parse_int, print_json

__all__ = ["NAME", "HELP", "add_parser", "run"]

#: The subcommand's name: ``famsec NAME``.
NAME = "solve"
#: Its one-line help, shown by ``famsec --help``.
HELP = "solve a task once and report what the solver knows (e.g. the value at the start)"


def _text(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return f"array of shape {value.shape}"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)) and len(value) > 8:
        return f"{len(value)} values"
    if isinstance(value, Mapping):
        return ", ".join(f"{k}={_text(v)}" for k, v in value.items())
    return str(value)


def add_parser(p: argparse.ArgumentParser) -> None:
    """Add the subcommand's arguments to its argparse subparser ``p``."""
    add_component_arguments(p)
    p.add_argument("--seed", default="0", metavar="S",
                   help="the seed handed to the solver (default 0)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args: argparse.Namespace) -> int:
    """Run the subcommand on parsed ``args``; return its exit status."""
    seed = parse_int(args.seed, "--seed")
    task = build_component("task", args.task, args.task_param)
    solver = build_component("solver", args.solver, args.solver_param)
    require_support(solver, task)
    t0 = time.perf_counter()
    policy = contracts.solve(solver, task, seed)
    wall = time.perf_counter() - t0
    with contracts.calling(solver, "its policy's info()"):
        info = dict(policy.info())
    if args.json:
        print_json({"task": task.config(), "solver": solver.config(), "seed": seed,
                    "info": to_jsonable(info), "wall_time_s": round(wall, 6)})
        return 0
    print(f"{solver.label()} on {task.label()} (seed {seed}): solved in {wall:.3f} s")
    width = max((len(k) for k in info), default=0)
    for key, value in info.items():
        print(f"  {key.ljust(width)}  {_text(value)}")
    if not info:
        print("  (the policy reports nothing about itself)")
    return 0
