"""``famsec simulate``: a solver's reward distribution on a task, from the engine."""

from __future__ import annotations

import argparse
from typing import Any

from ..atomic_files import atomic_writer
from ..components import Solver, Task
from ..engine import MAX_EPISODES, outcome_counts, simulate
from ..errors import ParameterError
from ..json_arrays import batched, iter_json
from ..values import RewardDistribution, std_text, to_jsonable
from .helpers import (
    add_component_arguments,
    add_store_arguments,
    add_workers_arguments,
    build_component,
    check_out_path,
    execution,
    parse_int,
    parse_workers,
    print_json,
    result_store,
)
from .paths import output_path

__all__ = ["NAME", "HELP", "add_parser", "run", "result_json"]

#: The subcommand's name: ``famsec NAME``.
NAME = "simulate"
#: Its one-line help, shown by ``famsec --help``.
HELP = "simulate a solver on a task for N episodes and print its reward distribution"


def add_parser(p: argparse.ArgumentParser) -> None:
    """Add the subcommand's arguments to its argparse subparser ``p``."""
    add_component_arguments(p)
    p.add_argument("--episodes", required=True, metavar="N", help="episodes to simulate (>= 1)")
    p.add_argument("--seed", required=True, metavar="S", help="the run's seed (an integer >= 0)")
    add_workers_arguments(p)
    p.add_argument("--record", action="store_true",
                   help="keep each episode's trajectory and decisions (written by --out)")
    p.add_argument("--out", type=output_path, metavar="FILE",
                   help="write the full distribution with episode records as JSON")
    add_store_arguments(p)
    p.add_argument("--json", action="store_true",
                   help="print n, mean, std, samples, outcomes and provenance as JSON")


def result_json(dist: RewardDistribution, task: Task) -> dict[str, Any]:
    """The ``--json`` object: summary, samples in episode order, outcomes, provenance."""
    prov = dist.provenance
    out = dist.summary()
    out["outcomes"] = outcome_counts(dist, task)
    out["samples"] = dist.samples  # an array: print_json writes it a chunk at a time
    for key in ("task", "solver", "seed", "episodes", "max_steps", "record", "wall_time_s",
                "workers", "start_method", "path"):
        out[key] = to_jsonable(prov.get(key))
    out["store"] = to_jsonable(prov.get("store"))
    return out


def _describe(component: Any) -> str:
    params = component.config()["params"]
    inner = ", ".join(f"{k}={v}" for k, v in params.items())
    return f"{component.name} ({inner})" if inner else component.name


def _print_text(dist: RewardDistribution, task: Task, solver: Solver) -> None:
    prov = dist.provenance
    print(f"{_describe(solver)} on {_describe(task)}")
    print(f"{dist.n} episodes, seed {prov['seed']}, at most {prov['max_steps']} steps each")
    samples = dist.samples
    assert samples is not None  # a simulated run has its samples
    print(f"  mean {dist.mean:.4g}   std {std_text(dist.std)}   min {samples.min():.4g}"
          f"   max {samples.max():.4g}")
    qs = "   ".join(f"{float(q) * 100:g}% {v:.4g}" for q, v in dist.quantiles().items())
    print(f"  quantiles  {qs}")
    counts = outcome_counts(dist, task)
    print("  outcomes   " + "   ".join(f"{k} {v}" for k, v in counts.items()))
    store = prov.get("store")
    if store and store.get("hit"):
        print(f"  from the result store ({store['root']}, key {store['key'][:12]})")
    else:
        where = f"; stored in {store['root']}" if store else ""
        on = f" of {prov['scheduler']}" if prov.get("scheduler") else ""
        print(f"  {prov['wall_time_s']:.3f} s, {prov['workers']} worker(s){on} "
              f"({prov['start_method']}, {prov['path']} path){where}")


def run(args: argparse.Namespace) -> int:
    """Run the subcommand on parsed ``args``; return its exit status."""
    episodes = parse_int(args.episodes, "--episodes", low=1, high=MAX_EPISODES)
    seed = parse_int(args.seed, "--seed", low=0)
    parse_workers(args.workers)
    out = check_out_path(args.out) if args.out is not None else None
    task = build_component("task", args.task, args.task_param)
    solver = build_component("solver", args.solver, args.solver_param)
    store = result_store(args)
    with execution(args) as where:
        dist = simulate(task, solver, episodes=episodes, seed=seed, workers=where.workers,
                        scheduler=where.client, record=args.record, store=store)
    if out is not None:
        doc = dist.to_json(episodes=True, arrays=True)
        doc["outcomes"] = outcome_counts(dist, task)
        try:  # written as it is encoded: the columns a chunk of values at a time
            with atomic_writer(out) as fh:
                for block in batched(iter_json(to_jsonable(doc, arrays=True), indent=1)):
                    fh.write(block)
        except OSError as exc:
            raise ParameterError(f"cannot write --out {args.out!r}: "
                                 f"{exc.strerror or exc}") from None
    if args.json:
        print_json(result_json(dist, task))
    else:
        _print_text(dist, task, solver)
        if out is not None:
            print(f"  wrote {out}")
    return 0
