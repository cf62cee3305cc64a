"""``famsec plugins``: list every installed component and where it came from."""

from __future__ import annotations

import argparse
import sys

from ..plugins import DISABLE_ENV, get_registry
from .helpers import print_json

#: The subcommand's name: ``famsec NAME``.
NAME = "plugins"
#: Its one-line help, shown by ``famsec --help``.
HELP = "list installed components (kind, name, plugin, distribution, version)"

__all__ = ["NAME", "HELP", "add_parser", "run"]


def add_parser(p: argparse.ArgumentParser) -> None:
    """Add the subcommand's arguments to its argparse subparser ``p``."""
    p.add_argument("--json", action="store_true", help="print a JSON list of objects")
    p.add_argument("--strict", action="store_true",
                   help="exit with status 1 if any plugin failed to load")


def run(args: argparse.Namespace) -> int:
    """Run the subcommand on parsed ``args``; return its exit status."""
    reg = get_registry()
    entries = [e.to_json() for e in reg.entries()]
    entries += [{"kind": "command", "name": c.name, "plugin": c.plugin,
                 "distribution": c.distribution, "version": None, "summary": c.help}
                for c in reg.commands()]
    if args.json:
        print_json(entries)
    else:
        cols = ("kind", "name", "plugin", "distribution", "version")
        rows = [cols] + [tuple(str(e.get(c) or "-") for c in cols) for e in entries]
        widths = [max(len(r[i]) for r in rows) for i in range(len(cols))]
        for r in rows:
            print("  ".join(v.ljust(w) for v, w in zip(r, widths, strict=True)).rstrip())
    for failure in reg.failures:
        print(f"famsec: warning: {failure}", file=sys.stderr)
    for name in reg.disabled:
        print(f"famsec: note: plugin {name!r} is disabled by {DISABLE_ENV}", file=sys.stderr)
    return 1 if (args.strict and reg.failures) else 0
