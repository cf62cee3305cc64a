"""``famsec assess``: x_Q and x_O of a candidate solver on a task, against a surrogate.

    famsec assess --surrogate exp3-mlp.json --task vip-escort -t p_trans=0.25 \\
        -t rwd_sense=-100 --solver mcts -s depth=3 -s iterations=1000 \\
        -s exploration=1000 --episodes 250 --seed 1

A thin form of ``famsec run``: the options declare one
:class:`~famsec_core.assessment.Assessment` (one candidate, the surrogate as its trusted
reference, no evidence for x_I, x_M and x_P), which is planned and run as a file would be.
``--toml`` prints that declaration instead of running it.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from typing import Any

from ..assessment import Assessment, Candidate, ComponentChoice, FactorChoice, SurrogateTrusted
from ..engine import MAX_EPISODES
from ..errors import ParameterError
from ..plugins import get_registry
from ..values import SelfConfidenceReport
from .helpers import (
    add_component_arguments,
    add_report_arguments,
    add_store_arguments,
    add_workers_arguments,
    parse_component_params,
    parse_factor_params,
    parse_int,
    parse_number_assignments,
    print_json,
    run_one_candidate,
)
from .paths import input_path

__all__ = ["NAME", "HELP", "OPTIONS", "add_parser", "run", "surrogate_lines"]

#: The subcommand's name: ``famsec NAME``.
NAME = "assess"
#: Its one-line help, shown by ``famsec --help``.
HELP = ("simulate a candidate solver on a task and assess it (x_Q, x_O) against a surrogate "
        "of the trusted solver")

#: The assessment's key paths and the options that set them (for one-line errors).
OPTIONS: Mapping[str, str] = {
    "task": "--task/-t", "task.name": "--task", "task.params": "-t/--task-param",
    "candidates[0]": "--solver/-s", "candidates[0].solver": "--solver",
    "candidates[0].params": "-s/--solver-param",
    "trusted": "--surrogate", "trusted.solver_inputs": "--solver-input",
    "factors": "--factor/-F", "episodes": "--episodes",
}


def add_parser(p: argparse.ArgumentParser) -> None:
    """Add the subcommand's arguments to its argparse subparser ``p``."""
    p.add_argument("--surrogate", required=True, type=input_path, metavar="MODEL",
                   help="a model file written by `famsec surrogate fit`")
    add_component_arguments(p)
    p.add_argument("--episodes", required=True, metavar="N", help="candidate episodes (>= 1)")
    p.add_argument("--seed", required=True, metavar="S", help="the candidate run's seed")
    p.add_argument("--solver-input", action="append", default=[], metavar="KEY=VALUE",
                   help="a trusted-solver input of the surrogate (e.g. exploration=100); "
                        "default: the candidate's parameter of the same name")
    p.add_argument("--factor", action="append", default=[], metavar="NAME",
                   help="the implementation of x_Q or x_O by name, e.g. "
                        "solver-quality-empirical (repeatable; default: each kind's default)")
    p.add_argument("--factor-param", "-F", action="append", default=[], metavar="NAME:KEY=VALUE",
                   help="a factor parameter, e.g. x_Q:resamples=2000 or x_O:theta=0 (NAME: "
                        "the kind or the implementation's name)")
    add_workers_arguments(p, "worker processes for the candidate's run")
    add_store_arguments(p)
    add_report_arguments(p)


def _factors(names: Sequence[str], items: Sequence[str]) -> dict[str, FactorChoice]:
    """``--factor NAME`` (an implementation of x_Q or x_O) and ``-F NAME:KEY=VALUE``."""
    reg = get_registry()
    chosen: dict[str, str] = {}
    for name in names:
        kind = reg.get("factor", name).factor_kind
        if kind not in ("x_Q", "x_O"):
            raise ParameterError(f"--factor {name}: factor {name!r} measures {kind}; "
                                 "famsec assess computes x_Q and x_O (all five: famsec "
                                 "mission or famsec run)")
        if kind in chosen:
            raise ParameterError(f"--factor {name}: {kind} is already {chosen[kind]!r}")
        chosen[kind] = name
    known = {kind: chosen.get(kind, kind) for kind in ("x_Q", "x_O")}
    known.update({name: name for name in chosen.values()})
    params = parse_factor_params(items, known, what="NAME")
    out: dict[str, FactorChoice] = {}
    for kind in ("x_Q", "x_O"):
        values = {**params.get(kind, {}), **params.get(chosen.get(kind, kind), {})}
        if kind in chosen or values:
            out[kind] = FactorChoice(chosen.get(kind), values)
    return out


def assessment_of(args: argparse.Namespace) -> Assessment:
    """The assessment ``famsec assess``'s options declare."""
    return Assessment(
        task=ComponentChoice(args.task, parse_component_params("task", args.task,
                                                               args.task_param)),
        candidates=(Candidate(args.solver, args.solver,
                              parse_component_params("solver", args.solver,
                                                     args.solver_param)),),
        trusted=SurrogateTrusted(args.surrogate,
                                 parse_number_assignments(args.solver_input, "--solver-input")),
        factors=_factors(args.factor, args.factor_param),
        episodes=parse_int(args.episodes, "--episodes", low=1, high=MAX_EPISODES),
        seed=parse_int(args.seed, "--seed", low=0))


def surrogate_lines(report: SelfConfidenceReport) -> list[str]:
    """The predicted trusted and the simulated candidate distributions, one line each."""
    if "x_Q" not in report or "surrogate" not in report["x_Q"].inputs:
        return []
    xq = report["x_Q"]
    s, c = xq.inputs["surrogate"], xq.inputs["candidate"]
    run: Mapping[str, Any] = xq.inputs["candidate_run"]
    outcomes = ", ".join(f"{k} {v}" for k, v in (run.get("outcomes") or {}).items())
    return [f"trusted (predicted): mean {s['predicted_mean']:.1f} +- {s['mean_sd']:.1f}, std "
            f"{s['predicted_std']:.1f} +- {s['std_sd']:.1f}   in domain: "
            f"{'yes' if s['in_domain'] else 'NO'}",
            f"candidate (simulated): mean {c['mean']:.1f}, std {c['std']:.1f}, {c['n']} "
            "episodes" + (f" ({outcomes})" if outcomes else "")]


def run(args: argparse.Namespace) -> int:
    """Run the subcommand on parsed ``args``; return its exit status."""
    report = run_one_candidate(args, assessment_of(args), OPTIONS)
    if report is None:  # --toml
        return 0
    if args.json:
        doc = report.to_json()
        doc["surrogate_file"] = args.surrogate
        print_json(doc)
    else:
        print("\n".join([report.table(), *surrogate_lines(report)]))
    return 0
