"""``famsec factor``: compute one factor from reward samples in files."""

from __future__ import annotations

import argparse

from ..errors import FamsecError
from ..evidence import OutcomeEvidence, SolverQualityEvidence
from ..plugins import get_registry
from ..values import RewardDistribution, RewardRange
from .helpers import print_json, read_numbers

__all__ = ["NAME", "HELP", "add_parser", "run"]

NAME = "factor"
HELP = "compute a factor (x_Q, x_O or an implementation name) from reward samples in files"


def add_parser(p: argparse.ArgumentParser) -> None:
    p.add_argument("factor", metavar="NAME_OR_KIND",
                   help="a factor kind (x_Q, x_O: its default implementation) or a name")
    p.add_argument("--param", "-p", action="append", default=[], metavar="KEY=VALUE",
                   help="a factor parameter (repeatable); see `famsec factor NAME --describe`")
    p.add_argument("--samples", metavar="FILE", help="x_O: the outcome samples")
    p.add_argument("--trusted", metavar="FILE", help="x_Q: the trusted solver's samples")
    p.add_argument("--candidate", metavar="FILE", help="x_Q: the candidate solver's samples")
    # Parsed in run(), not by argparse, so a non-number is one `famsec: error:` line.
    p.add_argument("--reward-range", nargs=2, metavar=("LO", "HI"),
                   help="x_Q: the global reward range (default: min and max of both files)")
    p.add_argument("--describe", action="store_true", help="print the factor's parameters")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def _number(text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise FamsecError(f"{what} {text!r} is not a number") from None


def run(args: argparse.Namespace) -> int:
    entry = get_registry().entry("factor", args.factor)
    cls = entry.component
    if args.describe:
        print(f"{entry.name} ({cls.factor_kind}): {cls.summary}\n")
        print(cls.params.markdown())
        return 0
    params = cls.params.parse_assignments(args.param, owner=cls.label())
    factor = cls(**params)
    if issubclass(cls.evidence, SolverQualityEvidence):
        if not (args.trusted and args.candidate):
            raise FamsecError(f"factor {entry.name!r} ({cls.factor_kind}) needs --trusted FILE "
                              "and --candidate FILE")
        rr = None
        if args.reward_range is not None:
            rr = RewardRange(*(_number(v, f"--reward-range {w}")
                               for v, w in zip(args.reward_range, ("LO", "HI"), strict=True)),
                             source="--reward-range")
        trusted = RewardDistribution.from_samples(read_numbers(args.trusted),
                                                  provenance={"file": args.trusted})
        candidate = RewardDistribution.from_samples(read_numbers(args.candidate),
                                                    provenance={"file": args.candidate})
        if rr is None:
            lo = min(trusted.samples.min(), candidate.samples.min())
            if lo == max(trusted.samples.max(), candidate.samples.max()):
                raise FamsecError(f"every reward in both files is {float(lo)!r}, so their "
                                  "min/max range is empty; give --reward-range LO HI")
            rr = RewardRange.spanning(trusted, candidate, source="min/max of both files")
        evidence = SolverQualityEvidence(candidate=candidate, trusted=trusted, reward_range=rr)
    elif issubclass(cls.evidence, OutcomeEvidence):
        if not args.samples:
            raise FamsecError(f"factor {entry.name!r} ({cls.factor_kind}) needs --samples FILE")
        evidence = OutcomeEvidence(RewardDistribution.from_samples(
            read_numbers(args.samples), provenance={"file": args.samples}))
    else:
        raise FamsecError(f"factor {entry.name!r} ({cls.factor_kind}) needs "
                          f"{cls.evidence.__name__} evidence, which `famsec factor` cannot "
                          "read from files; use `famsec mission` (all five factors for a "
                          "mission) or the Python API")
    result = factor.assess(evidence)
    if args.json:
        print_json(result.to_json())
    else:
        iv = (f"  {100 * result.interval.level:g}% interval [{result.interval.low:.4f}, "
              f"{result.interval.high:.4f}]" if result.interval else "")
        print(f"{result.kind} ({result.factor}) = {result.value:.4f}  {result.label}{iv}")
    return 0
