"""The ``famsec`` command line: built-in subcommands plus those plugins register.

Exit statuses (docs/cli.md): 0 success; 1 a check that ran and failed; 2 bad input; 3 a
bug (a plugin breaking its contract, or an unexpected exception); 130 interrupted (Ctrl-C),
143 terminated (SIGTERM, handled as Ctrl-C is). Every error is one line ``famsec: error:
...`` and every warning one line ``famsec: warning: ...`` (Python warnings from famsec,
numpy, scikit-learn and the rest included); ``FAMSEC_DEBUG=1`` or ``--traceback`` adds the
traceback. Before a command runs, the paths it declared (:mod:`famsec_core.cli.paths`) are
checked: none it writes may name a file it reads or another it writes.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
import traceback
from collections.abc import Sequence

from .. import contracts
from ..errors import FamsecError, PluginError, UnknownComponentError
from ..plugins import get_registry
from .helpers import fail
from .paths import check_distinct, check_writable, declared_paths, implicit_paths
from .signals import Terminated, one_line_warnings, sigterm_as_interrupt

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_FAILED", "EXIT_BAD_INPUT", "EXIT_BUG",
           "EXIT_INTERRUPTED", "EXIT_TERMINATED", "DEBUG_ENV"]

#: Modules under famsec_core.cli, each with ``NAME``, ``HELP``, ``add_parser`` and ``run``.
BUILTIN_COMMANDS = ("plugins", "factor", "solve", "simulate", "surrogate", "assess", "run",
                    "check", "new")

#: Success.
EXIT_OK = 0
#: A check or assessment ran and failed (e.g. ``famsec plugins --strict``).
EXIT_FAILED = 1
#: Bad input: a FamsecError (parameters, evidence, files), an argparse error, sizes too large.
EXIT_BAD_INPUT = 2
#: A bug: a plugin's component broke its contract or raised unexpectedly (PluginError).
EXIT_BUG = 3
#: Interrupted (Ctrl-C).
EXIT_INTERRUPTED = 130
#: Terminated by SIGTERM (128 + 15), handled as Ctrl-C is: finished work kept, no partial file.
EXIT_TERMINATED = 143
#: Set to 1 to print the traceback of an error after its one-line message.
DEBUG_ENV = "FAMSEC_DEBUG"


def build_parser() -> argparse.ArgumentParser:
    """The ``famsec`` argument parser, with the built-in and the plugins' subcommands."""
    parser = argparse.ArgumentParser(
        prog="famsec", description="Factorized machine self-confidence: assess a "
        "decision-making agent's competence on a task.")
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"famsec {__version__}")
    parser.add_argument("--traceback", action="store_true",
                        help=f"print the traceback of an error (as {DEBUG_ENV}=1 does)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for modname in BUILTIN_COMMANDS:
        mod = importlib.import_module(f"{__name__}.{modname}")
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_parser(p)
        p.set_defaults(_run=mod.run, _command=None)
    for cmd in get_registry().commands():
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help)
        cmd.add_parser(p)
        p.set_defaults(_run=cmd.run, _command=cmd)
    _accept_negative_numbers(parser)
    return parser


#: What argparse takes for a negative number rather than an option: ``-2000``, ``-1e4``,
#: ``-.5``, ``-inf``, ``-nan``, ``-2000,2000``, ``-inf,0`` (no famsec option starts with a
#: digit or is spelt ``inf`` or ``nan``); the option's own check then refuses what it must.
_NEGATIVE_NUMBER = re.compile(r"^-(\.?\d|(inf|infinity|nan)(,|$))", re.IGNORECASE)


def _accept_negative_numbers(parser: argparse.ArgumentParser) -> None:
    """Let option values be negative numbers in any float spelling (``--reward-range -1e4
    1e4``): argparse's own rule only knows ``-123`` and ``-1.5``, and takes ``-1e4`` for an
    unknown option. The rule is argparse's ``_negative_number_matcher``, on every parser."""
    parser._negative_number_matcher = _NEGATIVE_NUMBER
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                _accept_negative_numbers(sub)


def _refuse_disabled_command(parser: argparse.ArgumentParser, argv: Sequence[str]) -> None:
    """A subcommand of a plugin ``FAMSEC_DISABLE_PLUGINS`` names is refused as disabled
    (argparse would call it an invalid choice); a command the parser has, and any other
    unknown one, are left to argparse, so the disabled plugins are looked at only for a
    name no installed command has. The command is the first argument that is not an
    option (``famsec``'s own options take no value)."""
    name = next((a for a in argv if not a.startswith("-")), None)
    known = {n for action in parser._actions if isinstance(action, argparse._SubParsersAction)
             for n in action.choices}
    if name is None or name in known:
        return
    owner = get_registry().disabled_command(name)
    if owner is not None:
        raise UnknownComponentError(f"command {name!r} is disabled: {owner.reason()}")


def _debug(args: argparse.Namespace | None) -> bool:
    return os.environ.get(DEBUG_ENV, "") not in ("", "0") or bool(
        getattr(args, "traceback", False))


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``famsec`` console script; returns the exit code."""
    command = "famsec"
    args: argparse.Namespace | None = None
    try:
        with one_line_warnings(), sigterm_as_interrupt():
            parser = build_parser()
            _refuse_disabled_command(parser, sys.argv[1:] if argv is None else argv)
            args = parser.parse_args(argv)
            command = f"famsec {args.command}"
            # kept for a command that adds more
            args._paths = [*declared_paths(args, parser), *implicit_paths(args)]
            check_distinct(args._paths)
            check_writable(args._paths)
            return int(args._run(args) or 0)
    except BrokenPipeError:
        # The reader stopped reading (``famsec plugins | head``): not an error. Later writes,
        # and the interpreter's flush at exit, go nowhere instead of failing again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except (Exception, KeyboardInterrupt) as exc:  # argparse's SystemExit passes (2, or 0)
        code, message = _exit_status(exc, command, args)
        if _debug(args) and code not in (EXIT_INTERRUPTED, EXIT_TERMINATED):
            traceback.print_exception(exc, file=sys.stderr)
        return fail(message, code=code)


def _exit_status(exc: BaseException, command: str, args: argparse.Namespace | None
                 ) -> tuple[int, str]:
    """The exit status and the one-line message for an exception that reached ``main``."""
    hint = "" if _debug(args) else f" (set {DEBUG_ENV}=1 for the traceback)"
    if isinstance(exc, PluginError):
        return EXIT_BUG, f"{exc}{hint}"
    if isinstance(exc, FamsecError):
        return EXIT_BAD_INPUT, str(exc)
    if isinstance(exc, MemoryError):
        detail = f" ({exc})" if str(exc) else ""
        return EXIT_BAD_INPUT, (f"out of memory in {command!r}{detail}: the sizes asked for "
                                "(episodes, iterations, depth, data or grid size) are too "
                                "large for this machine; ask for less")
    if isinstance(exc, OverflowError):
        return EXIT_BAD_INPUT, (f"a number in {command!r} is too large to compute with "
                                f"({exc}); ask for smaller sizes or values")
    if isinstance(exc, Terminated):
        return EXIT_TERMINATED, "terminated (SIGTERM)"
    if isinstance(exc, KeyboardInterrupt):
        return EXIT_INTERRUPTED, "interrupted"
    if isinstance(exc, OSError):
        return EXIT_BAD_INPUT, (f"{exc.strerror or exc}: {exc.filename}" if exc.filename
                                else str(exc))
    blamed = contracts.unexpected(exc, getattr(args, "_command", None))
    if blamed is not None:
        return EXIT_BUG, f"{blamed}{hint}"
    detail = f"{type(exc).__name__}" + (f": {exc}" if str(exc) else "")
    return EXIT_BUG, f"internal error in {command!r}: {detail}; this is a bug in famsec{hint}"


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
