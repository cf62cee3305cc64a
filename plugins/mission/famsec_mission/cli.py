"""``famsec mission``: the five-factor self-confidence report for one mission.

    famsec mission --command "get the VIP out, but no risks" \\
        --solver mcts -s depth=3 -s iterations=200 -s exploration=1000 \\
        --trusted-solver value-iteration \\
        --simulate-observations 500 --world-param p_trans=0.7 \\
        --history past.db --episodes 100 --seed 1

The options declare one :class:`~famsec_core.assessment.Assessment` (one candidate; the
VIP escort and its command interpreter unless ``--task`` / ``--interpreter`` say
otherwise), which the core plans and runs. Prints the candidate's
:class:`~famsec_core.SelfConfidenceReport` with the notes, or with ``--json`` the whole
report (every factor's drill-down), which ``SelfConfidenceReport.from_json`` reads back;
``--toml`` prints the assessment as a file for ``famsec run`` instead.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence

from famsec_core import FACTOR_KINDS, ParameterError
from famsec_core.assessment import (
    Assessment,
    Candidate,
    Command,
    ComponentChoice,
    EvidenceSource,
    FactorChoice,
    HistoryFile,
    ObservationsFile,
    ObservedEpisodesFile,
    SimulatedField,
    SimulatedTrusted,
    SurrogateTrusted,
    Trusted,
)
from famsec_core.cli import assess
from famsec_core.cli.helpers import (
    add_report_arguments,
    add_store_arguments,
    add_workers_arguments,
    parse_assignments,
    parse_component_params,
    parse_factor_params,
    parse_int,
    parse_number_assignments,
    print_json,
    run_one_candidate,
)
from famsec_core.cli.paths import (
    NamedPath,
    check_distinct,
    check_writable,
    declared_paths,
    input_path,
)

__all__ = ["NAME", "HELP", "DEFAULT_TASK", "DEFAULT_INTERPRETER", "OPTIONS", "add_parser",
           "assessment_of", "run"]

NAME = "mission"
HELP = ("the five-factor self-confidence report (x_I, x_M, x_Q, x_O, x_P) for one mission: "
        "a command, a candidate solver, a trusted solver or surrogate, observed transitions "
        "and a history of past runs")

#: The task the mission assesses unless ``--task`` names another.
DEFAULT_TASK = "vip-escort"
#: The interpreter that reads the command of a mission on :data:`DEFAULT_TASK`.
DEFAULT_INTERPRETER = "vip-escort-profiles"

#: The assessment's key paths and the options that set them (for one-line errors).
OPTIONS: Mapping[str, str] = {
    **assess.OPTIONS,
    "trusted": "--trusted-solver/--surrogate", "trusted.solver": "--trusted-solver",
    "trusted.params": "--trusted-param", "trusted.surrogate": "--surrogate",
    "trusted.episodes": "--trusted-episodes",
    "evidence.x_I": "--command/--interpreter", "evidence.x_I.command": "--command",
    "evidence.x_I.interpreter": "--interpreter",
    "evidence.x_M": "--observations/--observed-episodes/--simulate-observations",
    "evidence.x_M.path": "--observations/--observed-episodes",
    "evidence.x_M.world": "--world-param",
    "evidence.x_P": "--history", "evidence.x_P.path": "--history",
}


def add_parser(p: argparse.ArgumentParser) -> None:
    p.add_argument("--command", metavar="TEXT",
                   help="the operator's command (interpreted for x_I; its profile sets the "
                        "task's rewards); without it x_I is left out")
    p.add_argument("--task", default=DEFAULT_TASK, metavar="NAME",
                   help=f"the task (default {DEFAULT_TASK}; any installed task)")
    p.add_argument("--interpreter", metavar="NAME",
                   help=f"the command interpreter (default {DEFAULT_INTERPRETER} for the "
                        f"{DEFAULT_TASK} task, else the only one installed)")
    p.add_argument("-t", "--task-param", action="append", default=[], metavar="KEY=VALUE",
                   help="a task parameter (repeatable); overrides the command's profile")
    p.add_argument("--solver", required=True, metavar="NAME", help="the candidate solver")
    p.add_argument("-s", "--solver-param", action="append", default=[], metavar="KEY=VALUE",
                   help="a candidate solver parameter (repeatable)")
    ref = p.add_mutually_exclusive_group()
    ref.add_argument("--trusted-solver", metavar="NAME",
                     help="the trusted solver, simulated on the same task (x_Q's r spans every "
                          "episode of both runs)")
    ref.add_argument("--surrogate", type=input_path, metavar="MODEL",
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
    obs.add_argument("--observations", type=input_path, metavar="FILE",
                     help="observed transitions for x_M, JSON Lines: "
                          '{"state": [u, p], "action": a, "next_state": [u2, p2]} per line')
    obs.add_argument("--observed-episodes", type=input_path, metavar="FILE",
                     help="instead, observed episodes of a partially observed task for x_M "
                          "(JSON, format famsec-observed-episodes: actions, the observed "
                          "part and sensor bits per step), e.g. --task vip-escort-sensors")
    obs.add_argument("--simulate-observations", metavar="N",
                     help="instead, simulate N field transitions: the candidate acting in a "
                          "world set by --world-param (the report says they are simulated)")
    p.add_argument("--world-param", action="append", default=[], metavar="KEY=VALUE",
                   help="how the simulated world differs from the model, e.g. p_trans=0.7 "
                        "(repeatable; with --simulate-observations)")
    p.add_argument("--history", type=input_path, metavar="FILE",
                   help="a history file of past runs for x_P")
    p.add_argument("--record-history", action="store_true",
                   help="append the candidate's run to --history after x_P is assessed "
                        "(creates the file if it does not exist)")
    p.add_argument("--episodes", default="100", metavar="N",
                   help="episodes per run (default 100)")
    p.add_argument("--seed", default="0", metavar="S", help="the run seed (default 0)")
    add_workers_arguments(p, "worker processes for the simulations")
    p.add_argument("--factor", action="append", default=[], metavar="KIND=NAME",
                   help="the implementation of a factor kind, e.g. x_O=goa (repeatable)")
    p.add_argument("-F", "--factor-param", action="append", default=[],
                   metavar="KIND:KEY=VALUE",
                   help="a factor parameter, e.g. x_Q:resamples=2000 (repeatable)")
    add_store_arguments(p)
    add_report_arguments(p)


def _check_combinations(args: argparse.Namespace) -> None:
    if args.trusted_param and not args.trusted_solver:
        raise ParameterError("--trusted-param goes with --trusted-solver")
    if args.trusted_episodes is not None and not args.trusted_solver:
        raise ParameterError("--trusted-episodes goes with --trusted-solver (a surrogate is "
                             "not simulated)")
    if args.solver_input and not args.surrogate:
        raise ParameterError("--solver-input goes with --surrogate")
    if args.world_param and args.simulate_observations is None:
        raise ParameterError("--world-param goes with --simulate-observations N")
    if args.record_history and not args.history:
        raise ParameterError("--record-history needs --history FILE")
    if args.record_history:
        # --history is read, and with --record-history written too: checked as such
        # against every other path of the command before any work.
        declared = getattr(args, "_paths", None) or declared_paths(args)
        paths = [p for p in declared if p.option not in ("--history", "history")]
        paths.append(NamedPath("--history", str(args.history), "update"))
        check_distinct(paths)
        check_writable(paths)
    if args.interpreter is not None and args.command is None:
        raise ParameterError("--interpreter goes with --command TEXT")


def _factors(chosen_items: Sequence[str], param_items: Sequence[str]
             ) -> dict[str, FactorChoice]:
    chosen = parse_assignments(chosen_items, "--factor")
    bad = sorted(set(chosen) - set(FACTOR_KINDS))
    if bad:
        raise ParameterError(f"--factor {bad[0]}={chosen[bad[0]]}: {bad[0]!r} is not a factor "
                             f"kind (kinds: {', '.join(FACTOR_KINDS)})")
    params = parse_factor_params(param_items, {k: chosen.get(k, k) for k in FACTOR_KINDS},
                                 what="KIND")
    return {kind: FactorChoice(chosen.get(kind), params.get(kind, {}))
            for kind in FACTOR_KINDS if kind in chosen or kind in params}


#: The options that supply what a factor kind needs (keyed as
#: :meth:`Assessment.missing_evidence` names it).
_SUPPLIED_BY: Mapping[str, str] = {
    "trusted": "--trusted-solver or --surrogate", "evidence.x_I": "--command TEXT",
    "evidence.x_M": "--observations, --observed-episodes or --simulate-observations",
    "evidence.x_P": "--history"}


def _check_assessed(args: argparse.Namespace, assessment: Assessment) -> None:
    """A ``--factor`` or ``-F`` for a kind the options leave out is refused, not ignored."""
    given = [(f"--factor {item}", item.partition("=")[0]) for item in args.factor]
    given += [(f"-F {item}", item.partition(":")[0]) for item in args.factor_param]
    for option, kind in given:
        missing = assessment.missing_evidence(kind)
        if missing is not None:
            raise ParameterError(f"{option}: {kind} is not assessed: {missing[1]} "
                                 f"declared; give {_SUPPLIED_BY[missing[0]]} to assess it")


def _trusted(args: argparse.Namespace, episodes: int | None) -> Trusted | None:
    if args.trusted_solver:
        return SimulatedTrusted(args.trusted_solver,
                                parse_component_params("solver", args.trusted_solver,
                                                       args.trusted_param),
                                label=args.trusted_solver, episodes=episodes)
    if args.surrogate:
        return SurrogateTrusted(args.surrogate,
                                parse_number_assignments(args.solver_input, "--solver-input"))
    return None


def _evidence(args: argparse.Namespace) -> dict[str, EvidenceSource]:
    out: dict[str, EvidenceSource] = {}
    if args.command is not None:
        interpreter = args.interpreter or (DEFAULT_INTERPRETER if args.task == DEFAULT_TASK
                                           else None)
        out["x_I"] = Command(args.command, interpreter)
    if args.observations is not None:
        out["x_M"] = ObservationsFile(args.observations)
    elif args.observed_episodes is not None:
        out["x_M"] = ObservedEpisodesFile(args.observed_episodes)
    elif args.simulate_observations is not None:
        steps = parse_int(args.simulate_observations, "--simulate-observations", low=1)
        out["x_M"] = SimulatedField(parse_component_params("task", args.task,
                                                           args.world_param), steps)
    if args.history is not None:
        out["x_P"] = HistoryFile(args.history, args.record_history)
    return out


def assessment_of(args: argparse.Namespace) -> Assessment:
    """The assessment ``famsec mission``'s options declare (nothing is built yet)."""
    _check_combinations(args)
    episodes = parse_int(args.episodes, "--episodes", low=1)
    trusted_episodes = (parse_int(args.trusted_episodes, "--trusted-episodes", low=1)
                        if args.trusted_episodes is not None else None)
    assessment = Assessment(
        task=ComponentChoice(args.task, parse_component_params("task", args.task,
                                                               args.task_param)),
        candidates=(Candidate(args.solver, args.solver,
                              parse_component_params("solver", args.solver,
                                                     args.solver_param)),),
        trusted=_trusted(args, trusted_episodes),
        factors=_factors(args.factor, args.factor_param),
        evidence=_evidence(args),
        episodes=episodes,
        seed=parse_int(args.seed, "--seed", low=0))
    _check_assessed(args, assessment)
    return assessment


def run(args: argparse.Namespace) -> int:
    report = run_one_candidate(args, assessment_of(args), OPTIONS)
    if report is None:  # --toml
        return 0
    if args.json:
        print_json(report.to_json())
    else:
        print("\n".join([report.table(), *assess.surrogate_lines(report)]))
    return 0
