"""The ``famsec`` command line: built-in subcommands plus those plugins register."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from ..errors import FamsecError
from ..plugins import get_registry
from ._common import fail

__all__ = ["main", "build_parser"]

#: Modules under famsec_core.cli, each with ``NAME``, ``HELP``, ``add_parser`` and ``run``.
BUILTIN_COMMANDS = ("plugins", "factor", "solve", "simulate", "surrogate", "assess", "run",
                    "check", "new")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="famsec", description="Factorized machine self-confidence: assess a "
        "decision-making agent's competence on a task.")
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"famsec {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for modname in BUILTIN_COMMANDS:
        mod = importlib.import_module(f"{__name__}.{modname}")
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_parser(p)
        p.set_defaults(_run=mod.run)
    for cmd in get_registry().commands():
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help)
        cmd.add_parser(p)
        p.set_defaults(_run=cmd.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``famsec`` console script; returns the exit code."""
    command = "famsec"
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        command = f"famsec {args.command}"
        return int(args._run(args) or 0)
    except FamsecError as exc:
        return fail(str(exc))
    except MemoryError as exc:
        detail = f" ({exc})" if str(exc) else ""
        return fail(f"out of memory in {command!r}{detail}: the sizes asked for (episodes, "
                    "iterations, depth, data or grid size) are too large for this machine; "
                    "ask for less")
    except OverflowError as exc:
        return fail(f"a number in {command!r} is too large to compute with ({exc}); "
                    "ask for smaller sizes or values")
    except (OSError, KeyboardInterrupt) as exc:
        if isinstance(exc, KeyboardInterrupt):
            return fail("interrupted", code=130)
        return fail(f"{exc.strerror or exc}: {exc.filename}" if exc.filename else str(exc))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
