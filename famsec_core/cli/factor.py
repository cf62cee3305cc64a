"""``famsec factor``: compute one factor of any kind from files or arguments.

The evidence each kind takes (the factor's declared evidence type decides):

- x_Q: ``--trusted FILE --candidate FILE [--reward-range LO HI]`` (reward files);
- x_O: ``--samples FILE`` (a reward file);
- x_M: ``--observations FILE --task NAME [-t KEY=VALUE]``: observed transitions (JSON
  Lines, :mod:`famsec_core.observations`) scored against the task's tabular model; or
  ``--observed-episodes FILE --task NAME [-t ...]``: observed episodes of a partially
  observed task (:mod:`famsec_core.observed_episodes`) against its sensor model. With the
  kind ``x_M``, ``--observed-episodes`` chooses the x_M factor that reads them
  (``observation-surprise``);
- x_P: ``--history FILE --task NAME [-t ...] [--solver NAME [-s ...]]``: the record of
  past runs in a history file, for a new task (and the solver to be used);
- x_I: ``--command TEXT [--interpreter NAME]``: the interpreter's reading of a command.

Reward files are JSON from ``famsec simulate --out``/``--json``, CSV with a ``reward``
column, or one number per line (:mod:`famsec_core.cli.reward_files`). Every input is
checked before the factor runs; an option that the factor's kind does not take is an
error.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping

from ..components import Factor
from ..errors import FamsecError
from ..evidence import (
    Evidence,
    HistoryEvidence,
    InterpretationEvidence,
    ObservationEvidence,
    OutcomeEvidence,
    SolverQualityEvidence,
    TransitionEvidence,
)
from ..plugins import get_registry
from ..values import RewardDistribution, RewardRange
from .helpers import build_component, print_json
from .paths import input_path
from .reward_files import REWARD_FILE_FORMATS, read_rewards

__all__ = ["NAME", "HELP", "OPTIONS_OF_KIND", "add_parser", "run"]

#: The subcommand's name: ``famsec NAME``.
NAME = "factor"
#: Its one-line help, shown by ``famsec --help``.
HELP = ("compute one factor (x_I, x_M, x_Q, x_O, x_P, or an implementation by name) from "
        "files or arguments")

#: The evidence options each factor kind takes (argparse destinations -> option names).
OPTIONS_OF_KIND: Mapping[str, Mapping[str, str]] = {
    "x_Q": {"trusted": "--trusted", "candidate": "--candidate",
            "reward_range": "--reward-range"},
    "x_O": {"samples": "--samples"},
    "x_M": {"observations": "--observations", "observed_episodes": "--observed-episodes",
            "task": "--task", "task_param": "-t"},
    "x_P": {"history": "--history", "task": "--task", "task_param": "-t",
            "solver": "--solver", "solver_param": "-s"},
    "x_I": {"command": "--command", "interpreter": "--interpreter"},
}

#: What each kind needs, for errors.
_NEEDS = {"x_Q": "--trusted FILE and --candidate FILE", "x_O": "--samples FILE",
          "x_M": "--observations FILE (or --observed-episodes FILE) and --task NAME",
          "x_P": "--history FILE and --task NAME",
          "x_I": "--command TEXT"}

_KIND_OF_EVIDENCE: tuple[tuple[type[Evidence], str], ...] = (
    (SolverQualityEvidence, "x_Q"), (OutcomeEvidence, "x_O"), (TransitionEvidence, "x_M"),
    (ObservationEvidence, "x_M"), (HistoryEvidence, "x_P"), (InterpretationEvidence, "x_I"))


def add_parser(p: argparse.ArgumentParser) -> None:
    """Add the subcommand's arguments to its argparse subparser ``p``."""
    p.add_argument("factor", metavar="NAME_OR_KIND",
                   help="a factor kind (x_I, x_M, x_Q, x_O, x_P: its default "
                        "implementation) or an implementation's name")
    p.add_argument("--param", "-p", action="append", default=[], metavar="KEY=VALUE",
                   help="a factor parameter (repeatable); see `famsec factor NAME --describe`")
    p.add_argument("--samples", type=input_path, metavar="FILE",
                   help=f"x_O: the outcome samples ({REWARD_FILE_FORMATS})")
    p.add_argument("--trusted", type=input_path, metavar="FILE",
                   help="x_Q: the trusted solver's rewards (a reward file, as --samples)")
    p.add_argument("--candidate", type=input_path, metavar="FILE",
                   help="x_Q: the candidate solver's rewards (a reward file, as --samples)")
    # Parsed in run(), not by argparse, so a non-number is one `famsec: error:` line.
    p.add_argument("--reward-range", nargs="+", metavar="LO HI",
                   help="x_Q: the global reward range, as LO HI or LO,HI (negative numbers "
                        "as they are: -2000 2000; default: min and max of both files)")
    p.add_argument("--observations", type=input_path, metavar="FILE",
                   help='x_M: observed transitions, JSON Lines: {"state": ..., "action": a, '
                        '"next_state": ...} per line, scored against --task\'s model')
    p.add_argument("--observed-episodes", type=input_path, metavar="FILE",
                   help="x_M: observed episodes of a partially observed task (JSON, format "
                        "famsec-observed-episodes: actions, the observed part and sensor "
                        "bits per step), scored against --task's sensor model")
    p.add_argument("--history", type=input_path, metavar="FILE",
                   help="x_P: a history file of past runs (famsec_core.HistoryStore)")
    p.add_argument("--task", metavar="NAME",
                   help="x_M: the task whose tabular model the observations are scored "
                        "against; x_P: the new task")
    p.add_argument("-t", "--task-param", action="append", default=[], metavar="KEY=VALUE",
                   help="a parameter of --task (repeatable)")
    p.add_argument("--solver", metavar="NAME",
                   help="x_P: the solver to be used on the new task (optional)")
    p.add_argument("-s", "--solver-param", action="append", default=[], metavar="KEY=VALUE",
                   help="a parameter of --solver (repeatable)")
    p.add_argument("--command", metavar="TEXT", help="x_I: the user's command")
    p.add_argument("--interpreter", metavar="NAME",
                   help="x_I: the interpreter that reads it (default: the only one installed)")
    p.add_argument("--describe", action="store_true", help="print the factor's parameters")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def _kind_of(factor: type[Factor], name: str) -> str:
    for evidence, kind in _KIND_OF_EVIDENCE:
        if issubclass(factor.evidence, evidence):
            return kind
    raise FamsecError(f"factor {name!r} ({factor.factor_kind}) needs "
                      f"{factor.evidence.__name__} evidence, which `famsec factor` cannot "
                      "read from files or arguments; use the Python API")


def _check_options(args: argparse.Namespace, kind: str, name: str,
                   factor: type[Factor]) -> None:
    """Every evidence option given belongs to ``kind``; the required ones are there."""
    mine = OPTIONS_OF_KIND[kind]
    for other, options in OPTIONS_OF_KIND.items():
        for dest, option in options.items():
            if dest not in mine and getattr(args, dest) not in (None, []):
                raise FamsecError(f"{option} is {other} evidence; factor {name!r} ({kind}) "
                                  f"takes {_NEEDS[kind]}")
    if args.solver_param and not args.solver:
        raise FamsecError("-s/--solver-param goes with --solver NAME")
    if args.task_param and not args.task:
        raise FamsecError("-t/--task-param goes with --task NAME")
    required = {"x_Q": ("trusted", "candidate"), "x_O": ("samples",),
                "x_M": ("observations", "task"), "x_P": ("history", "task"),
                "x_I": ("command",)}[kind]
    if kind == "x_M":
        observed = issubclass(factor.evidence, ObservationEvidence)
        wrong, right = (("observations", "--observations"), "--observed-episodes FILE") \
            if observed else (("observed_episodes", "--observed-episodes"), "--observations FILE")
        if getattr(args, wrong[0]) is not None:
            raise FamsecError(f"factor {name!r} reads {right}, not {wrong[1]}")
        if observed:
            required = ("observed_episodes", "task")
        needs = f"{right} and --task NAME"
    else:
        needs = _NEEDS[kind]
    if any(getattr(args, dest) is None for dest in required):
        raise FamsecError(f"factor {name!r} ({kind}) needs {needs}")


def _number(text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise FamsecError(f"{what} {text!r} is not a number") from None


def _range_bounds(values: list[str]) -> tuple[float, float]:
    """``--reward-range``'s two numbers: ``LO HI`` or ``LO,HI``."""
    parts = [p for v in values for p in v.split(",")] if len(values) == 1 else list(values)
    if len(parts) != 2 or not all(p.strip() for p in parts):
        raise FamsecError(f"--reward-range {' '.join(values)!r}: expected two numbers, "
                          "LO HI or LO,HI (e.g. -2000 2000)")
    low, high = (_number(v.strip(), f"--reward-range {w}")
                 for v, w in zip(parts, ("LO", "HI"), strict=True))
    for value, text, what in ((low, parts[0], "LO"), (high, parts[1], "HI")):
        if not math.isfinite(value):
            raise FamsecError(f"--reward-range {what} {text.strip()!r} is not a finite "
                              "number; LO and HI must be finite numbers, LO < HI")
    return low, high


def _rewards(path: str) -> RewardDistribution:
    return RewardDistribution.from_samples(read_rewards(path), provenance={"file": path})


def _quality(args: argparse.Namespace) -> SolverQualityEvidence:
    rr = None
    if args.reward_range is not None:
        low, high = _range_bounds(args.reward_range)
        rr = RewardRange(low, high, source="--reward-range")
    trusted, candidate = _rewards(args.trusted), _rewards(args.candidate)
    if rr is None:
        ts, cs = trusted.samples, candidate.samples
        assert ts is not None and cs is not None  # read from files: samples
        low = min(float(ts.min()), float(cs.min()))
        if low == max(float(ts.max()), float(cs.max())):
            raise FamsecError(f"every reward in both files is {low!r}, so their min/max "
                              "range is empty; give --reward-range LO HI")
        rr = RewardRange.spanning(trusted, candidate, source="min/max of both files")
    return SolverQualityEvidence(candidate=candidate, trusted=trusted, reward_range=rr)


def _model_validity(args: argparse.Namespace) -> TransitionEvidence | ObservationEvidence:
    from ..observations import check_observations, read_observations
    from ..tabular_model import TabularTransitionModel

    if args.observed_episodes is not None:
        return _observed(args)
    task = build_component("task", args.task, args.task_param)
    model = TabularTransitionModel.from_task(task)
    window = read_observations(args.observations)
    check_observations(window, model)
    return TransitionEvidence(window.transitions, model)


def _observed(args: argparse.Namespace) -> ObservationEvidence:
    from ..observed_episodes import read_observed_episodes

    task = build_component("task", args.task, args.task_param)
    episodes = read_observed_episodes(args.observed_episodes)
    return ObservationEvidence.from_task(task, episodes)


def _observation_factor(name: str) -> str:
    """The x_M factor that reads observed episodes (for ``famsec factor x_M
    --observed-episodes``): the only one installed, else an error naming them."""
    reg = get_registry()
    names = [n for n in reg.names("factor")
             if issubclass(reg.get("factor", n).evidence, ObservationEvidence)]
    if len(names) != 1:
        raise FamsecError(f"--observed-episodes needs an x_M factor that reads observed "
                          f"episodes; installed: {', '.join(names) or 'none'} (name one "
                          f"instead of {name!r})")
    return names[0]


def _past_performance(args: argparse.Namespace) -> HistoryEvidence:
    from ..history import HistoryStore

    task = build_component("task", args.task, args.task_param)
    solver = build_component("solver", args.solver, args.solver_param) if args.solver else None
    store = HistoryStore(args.history, create=False)
    try:
        store.check()  # every row, also those of other tasks
        return store.evidence(task, solver)
    finally:
        store.close()


def _interpretation(args: argparse.Namespace) -> InterpretationEvidence:
    if not args.command.strip():
        raise FamsecError(f"--command {args.command!r} is empty; give the user's command")
    reg = get_registry()
    name = args.interpreter
    if name is None:
        names = reg.names("interpreter")
        if len(names) != 1:
            raise FamsecError("name the interpreter that reads the command with --interpreter "
                              f"NAME (installed: {', '.join(names) or 'none'})")
        name = names[0]
    return InterpretationEvidence(reg.create("interpreter", name).interpret(args.command))


def run(args: argparse.Namespace) -> int:
    """Run the subcommand on parsed ``args``; return its exit status."""
    entry = get_registry().entry("factor", args.factor)
    if args.factor == "x_M" and args.observed_episodes is not None:
        entry = get_registry().entry("factor", _observation_factor(args.factor))
    cls = get_registry().get("factor", entry.name)
    if args.describe:
        print(f"{entry.name} ({cls.factor_kind}): {cls.summary}\n")
        print(cls.params.markdown())
        return 0
    params = cls.params.parse_assignments(args.param, owner=cls.label())
    factor = cls(**params)
    kind = _kind_of(cls, entry.name)
    _check_options(args, kind, entry.name, cls)
    evidence: Evidence = {"x_Q": _quality, "x_O": lambda a: OutcomeEvidence(_rewards(a.samples)),
                          "x_M": _model_validity, "x_P": _past_performance,
                          "x_I": _interpretation}[kind](args)
    result = factor.assess(evidence)
    if args.json:
        print_json(result.to_json())
    else:
        iv = (f"  {100 * result.interval.level:g}% interval [{result.interval.low:.4f}, "
              f"{result.interval.high:.4f}]" if result.interval else "")
        print(f"{result.kind} ({result.factor}) = {result.value:.4f}  {result.label}{iv}")
        for flag in result.flags:  # what changes the number's meaning is never JSON-only
            print(f"warning: {flag.message}")
    return 0
