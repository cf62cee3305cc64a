"""``famsec run FILE.toml``: run a declared assessment (or only check it with ``--check``)."""

from __future__ import annotations

import argparse
import sys

from ..assessment import Assessment, load
from ..assessment.declaration import HistoryFile, ObservationsFile, SurrogateTrusted
from ..assessment.plan import build_plan
from ..assessment.run import run_assessment
from ..atomic_files import atomic_write_text
from .helpers import (
    add_store_arguments,
    check_out_path,
    parse_workers,
    print_json,
    result_store,
)
from .paths import NamedPath, check_distinct, declared_paths, input_path, output_path

__all__ = ["NAME", "HELP", "add_parser", "run"]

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
    p.add_argument("--workers", metavar="W",
                   help="worker processes (default: the CPUs, in-process for small runs)")
    add_store_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress bars")


def _declared_in(assessment: Assessment, source: str) -> list[NamedPath]:
    """The files the assessment itself names: read (a surrogate, observations) or read
    and written (a history it records to), each named by its key in ``source``."""
    out = []
    if isinstance(assessment.trusted, SurrogateTrusted):
        out.append(NamedPath(f"{source}: trusted.surrogate", str(assessment.trusted.path),
                             "input"))
    for kind, evidence in assessment.evidence.items():
        if isinstance(evidence, ObservationsFile):
            out.append(NamedPath(f"{source}: evidence.{kind}.path", str(evidence.path),
                                 "input"))
        elif isinstance(evidence, HistoryFile):
            out.append(NamedPath(f"{source}: evidence.{kind}.path", str(evidence.path),
                                 "update" if evidence.record else "input"))
    return out


def run(args: argparse.Namespace) -> int:
    """Run the subcommand on parsed ``args``; return its exit status."""
    workers = parse_workers(args.workers)
    html = check_out_path(args.html, "--html") if args.html is not None else None
    assessment = load(args.file)
    declared = getattr(args, "_paths", None) or declared_paths(args)
    check_distinct([*declared, *_declared_in(assessment, args.file)])
    plan = build_plan(assessment, source=args.file)
    if args.check:
        plan.close()
        print(plan.describe())
        return 0
    store = result_store(args)
    result = run_assessment(plan, workers=workers, store=store,
                            progress=False if args.quiet else None)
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
