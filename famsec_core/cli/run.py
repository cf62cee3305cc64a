"""``famsec run FILE.toml``: run a declared assessment (or only check it with ``--check``)."""

from __future__ import annotations

import argparse
import sys

from ..assessment import Assessment, load
from ..assessment.adaptive import DEFAULT_BATCH, DEFAULT_CAP, AdaptiveEpisodes, check_rule
from ..assessment.declaration import (
    HistoryFile,
    ObservationsFile,
    ObservedEpisodesFile,
    SurrogateTrusted,
)
from ..assessment.plan import build_plan
from ..assessment.run import check_adaptive, run_assessment
from ..atomic_files import atomic_write_text
from ..errors import ParameterError
from .helpers import (
    add_store_arguments,
    add_workers_arguments,
    check_out_path,
    execution,
    parse_int,
    parse_workers,
    print_json,
    result_store,
)
from .paths import NamedPath, check_distinct, declared_paths, input_path, output_path

__all__ = ["NAME", "HELP", "add_parser", "adaptive_rule", "run"]

#: The subcommand's name: ``famsec NAME``.
NAME = "run"
#: Its one-line help, shown by ``famsec --help``.
HELP = "run an assessment file: every candidate's self-confidence report"


def add_parser(p: argparse.ArgumentParser) -> None:
    """Add the subcommand's arguments to its argparse subparser ``p``."""
    p.add_argument("file", type=input_path, metavar="FILE.toml",
                   help="the assessment file (schema 1)")
    p.add_argument("--check", action="store_true",
                   help="check the file and build every component, print the plan, simulate "
                        "nothing")
    p.add_argument("--json", action="store_true",
                   help="print the result as JSON (it round-trips: AssessmentResult.from_json)")
    p.add_argument("--html", type=output_path, metavar="OUT",
                   help="also write an HTML report to OUT")
    add_workers_arguments(p)
    add_store_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    a = p.add_argument_group("adaptive episode counts (instead of the declared episodes)")
    a.add_argument("--adaptive", metavar="HALF_WIDTH",
                   help="simulate in batches until every x_Q interval's half-width is at most "
                        "HALF_WIDTH (e.g. 0.05), or --cap episodes per run")
    a.add_argument("--batch", metavar="B",
                   help=f"episodes per batch with --adaptive (default {DEFAULT_BATCH})")
    a.add_argument("--cap", metavar="N",
                   help=f"the most episodes per run with --adaptive (default {DEFAULT_CAP})")


def adaptive_rule(args: argparse.Namespace) -> AdaptiveEpisodes | None:
    """The ``--adaptive`` / ``--batch`` / ``--cap`` options as a rule (None without them)."""
    if args.adaptive is None:
        for option in ("batch", "cap"):
            if getattr(args, option) is not None:
                raise ParameterError(f"--{option} {getattr(args, option)!r} needs --adaptive "
                                     "HALF_WIDTH (the target it stops at)")
        return None
    try:
        target = float(str(args.adaptive).strip())
    except ValueError:
        raise ParameterError(f"--adaptive {args.adaptive!r} is not a number; expected a "
                             "finite number > 0: the largest x_Q interval half-width to stop "
                             "at (e.g. 0.05)") from None
    batch = parse_int(args.batch, "--batch") if args.batch is not None else DEFAULT_BATCH
    cap = parse_int(args.cap, "--cap") if args.cap is not None else DEFAULT_CAP
    check_rule(target, batch, cap, names=("--adaptive", "--batch", "--cap"))
    return AdaptiveEpisodes(target, batch, cap)


def _declared_in(assessment: Assessment, source: str) -> list[NamedPath]:
    """The files the assessment itself names: read (a surrogate, observations) or read
    and written (a history it records to), each named by its key in ``source``."""
    out = []
    if isinstance(assessment.trusted, SurrogateTrusted):
        out.append(NamedPath(f"{source}: trusted.surrogate", str(assessment.trusted.path),
                             "input"))
    for kind, evidence in assessment.evidence.items():
        if isinstance(evidence, ObservationsFile | ObservedEpisodesFile):
            out.append(NamedPath(f"{source}: evidence.{kind}.path", str(evidence.path),
                                 "input"))
        elif isinstance(evidence, HistoryFile):
            out.append(NamedPath(f"{source}: evidence.{kind}.path", str(evidence.path),
                                 "update" if evidence.record else "input"))
    return out


def run(args: argparse.Namespace) -> int:
    """Run the subcommand on parsed ``args``; return its exit status."""
    parse_workers(args.workers)
    html = check_out_path(args.html, "--html") if args.html is not None else None
    adaptive = adaptive_rule(args)
    assessment = load(args.file)
    declared = getattr(args, "_paths", None) or declared_paths(args)
    check_distinct([*declared, *_declared_in(assessment, args.file)])
    plan = build_plan(assessment, source=args.file)
    if args.check:
        try:
            if adaptive is not None:
                check_adaptive(plan)
        finally:
            plan.close()
        print(plan.describe())
        if adaptive is not None:
            print(f"adaptive episode counts: {adaptive.describe()}")
        return 0
    store = result_store(args)
    with execution(args) as where:
        result = run_assessment(plan, workers=where.workers, scheduler=where.client,
                                store=store, progress=False if args.quiet else None,
                                adaptive=adaptive)
    if html is not None:
        from ..reports import assessment_page

        atomic_write_text(html, assessment_page(result))
    if args.json:
        print_json(result.to_json())
    else:
        print(result.table())
        if html is not None:
            print(f"\nwrote {html}", file=sys.stdout)
    return 0
