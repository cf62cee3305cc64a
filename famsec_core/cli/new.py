"""``famsec new plugin NAME``: scaffold a third-party plugin distribution."""

from __future__ import annotations

import argparse

from ..scaffold import KINDS, create_plugin
from .paths import output_path

__all__ = ["NAME", "HELP", "add_parser", "run"]

#: The subcommand's name: ``famsec NAME``.
NAME = "new"
#: Its one-line help, shown by ``famsec --help``.
HELP = "create something new: `famsec new plugin NAME` scaffolds a plugin distribution"


def add_parser(p: argparse.ArgumentParser) -> None:
    """Add the subcommand's arguments to its argparse subparser ``p``."""
    sub = p.add_subparsers(dest="what", metavar="WHAT")
    sub.required = True
    plugin = sub.add_parser("plugin", help="a plugin distribution: pyproject with the entry "
                            "point, the plugin module, one skeleton per kind, a README and "
                            "tests using the testing kit",
                            description="Scaffold a third-party famsec plugin in "
                            "DIR/famsec-NAME.")
    plugin.add_argument("name", metavar="NAME",
                        help="the plugin's name, e.g. grid-world (distribution "
                        "famsec-grid-world, package famsec_grid_world)")
    plugin.add_argument("--kinds", default=",".join(KINDS), metavar="KINDS",
                        help=f"comma-separated component kinds to write skeletons for "
                        f"(default: {','.join(KINDS)})")
    plugin.add_argument("--dir", default=".", type=output_path, metavar="DIR",
                        help="the folder to create it in (default: the current one)")


def run(args: argparse.Namespace) -> int:
    """Run the subcommand on parsed ``args``; return its exit status."""
    root = create_plugin(args.name, args.kinds.split(","), args.dir)
    print(f"created {root}")
    print(f"next: cd {root} && pip install -e '.[test]' && famsec check "
          f"{root.name.removeprefix('famsec-')} && pytest")
    return 0
