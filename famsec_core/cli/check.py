"""``famsec check [PLUGIN]``: the testing kit's checks over the installed components.

Per component (per solver and task pair for solvers) it prints what passed, was skipped
and failed -- the conformance checker, then the contract property suites and the
parameter suite when hypothesis is installed (``famsec[test]``) -- and exits with status
1 when anything failed. The property suites run with the kit's hypothesis profile
``famsec-dev`` (30 examples per property) unless ``--profile famsec-ci`` (200, derandomised).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from ..errors import FamsecError
from ..params import suggest
from ..plugins import get_registry
from ..values import to_jsonable

__all__ = ["NAME", "HELP", "add_parser", "run"]

#: The subcommand's name: ``famsec NAME``.
NAME = "check"
#: Its one-line help, shown by ``famsec --help``.
HELP = ("check installed components with the testing kit (conformance and property "
        "suites); exit status 1 on a failure")
_MARK = {"passed": "pass", "skipped": "skip", "failed": "FAIL"}


def add_parser(p: argparse.ArgumentParser) -> None:
    """Add the subcommand's arguments to its argparse subparser ``p``."""
    p.add_argument("plugin", nargs="?", metavar="PLUGIN",
                   help="check only this plugin's components (its name in `famsec plugins`)")
    p.add_argument("--profile", choices=("famsec-dev", "famsec-ci"), default="famsec-dev",
                   help="hypothesis profile of the property suites (default: famsec-dev)")
    p.add_argument("--no-properties", action="store_true",
                   help="run the conformance checkers only")
    p.add_argument("--json", action="store_true", help="print every outcome as JSON")


def _plugins() -> set[str]:
    reg = get_registry()
    return {e.plugin for e in reg.entries()} | {f.plugin for f in reg.failures}


def run(args: argparse.Namespace) -> int:
    """Run the subcommand on parsed ``args``; return its exit status."""
    from ..testing.installed import properties_available

    if args.plugin is not None and args.plugin not in _plugins():
        known = sorted(_plugins())
        raise FamsecError(f"no plugin named {args.plugin!r}{suggest(args.plugin, known)} "
                          f"(plugins: {', '.join(known) or 'none installed'})")
    properties = not args.no_properties
    if properties and not properties_available():
        print("famsec: note: the property suites need hypothesis: pip install "
              "'famsec[test]'; running the conformance checkers only", file=sys.stderr)
        properties = False
    previous = None
    if properties:
        from hypothesis import settings

        from ..testing.profiles import load_profile

        previous = settings.get_current_profile_name()
        load_profile(args.profile)
    try:
        return _check(args, properties)
    finally:
        if previous is not None:  # an in-process caller keeps its own profile
            from hypothesis import settings

            settings.load_profile(previous)


def _check(args: argparse.Namespace, properties: bool) -> int:
    from ..testing.installed import installed_checks

    start = time.perf_counter()
    checks = installed_checks(plugin=args.plugin, properties=properties)
    outcomes = []
    for check in checks:
        done = check.run()
        outcomes += done
        if not args.json:
            _print(check.component, check.plugin, done)
    counts = {s: sum(o.status == s for o in outcomes) for s in ("passed", "skipped", "failed")}
    if args.json:
        print(json.dumps(to_jsonable([{"component": o.component, "check": o.check,
                                       "status": o.status, "detail": o.detail,
                                       "seconds": o.seconds} for o in outcomes]), indent=2))
    else:
        print(f"famsec check: {counts['passed']} passed, {counts['skipped']} skipped, "
              f"{counts['failed']} failed ({len(checks)} components) in "
              f"{time.perf_counter() - start:.1f} s")
    from . import EXIT_FAILED, EXIT_OK

    return EXIT_FAILED if counts["failed"] else EXIT_OK


def _print(component: str, plugin: str, outcomes: list) -> None:
    print(f"{component} (plugin {plugin!r})")
    for o in outcomes:
        note = "" if o.status == "failed" or not o.detail else f"  ({o.detail.splitlines()[0]})"
        print(f"  {_MARK[o.status]}  {o.check:<58} {o.seconds:6.2f} s{note}")
        if o.status == "failed":
            for line in o.detail.splitlines():
                print(f"        {line}")
