"""The pluggy hook specifications a famsec plugin may implement.

One ``famsec_register_<kind>s(registry)`` hook per component kind, plus
``famsec_register_commands`` for CLI subcommands. Each receives a
:class:`~famsec_core.registry.Registrar` bound to that kind: call
``registry.add(ComponentClass)`` for each component you provide (commands:
``registry.add_command(name, add_parser, run, help=...)``). Implement them with the
``famsec_core.hookimpl`` marker::

    from famsec_core import Registrar, hookimpl

    @hookimpl
    def famsec_register_solvers(registry: Registrar) -> None:
        registry.add(MySolver)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pluggy

if TYPE_CHECKING:
    from .registry import Registrar

__all__ = ["PROJECT", "hookspec", "hookimpl", "HOOKS"]

#: The pluggy project name the hooks are registered under.
PROJECT = "famsec"
#: The marker of the hook specifications below.
hookspec = pluggy.HookspecMarker(PROJECT)
#: The marker of a plugin's hook implementation: ``@hookimpl def famsec_register_tasks(...)``.
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def famsec_register_tasks(registry: Registrar) -> None:
    """Register Task subclasses: ``registry.add(MyTask)``."""


@hookspec
def famsec_register_solvers(registry: Registrar) -> None:
    """Register Solver subclasses: ``registry.add(MySolver)``."""


@hookspec
def famsec_register_surrogates(registry: Registrar) -> None:
    """Register Surrogate subclasses: ``registry.add(MySurrogate)``."""


@hookspec
def famsec_register_factors(registry: Registrar) -> None:
    """Register Factor subclasses (any of x_I, x_M, x_Q, x_O, x_P): ``registry.add(MyFactor)``."""


@hookspec
def famsec_register_interpreters(registry: Registrar) -> None:
    """Register Interpreter subclasses (command -> mission profiles, for x_I)."""


@hookspec
def famsec_register_recorders(registry: Registrar) -> None:
    """Register Recorder subclasses (visual traces of a run): ``registry.add(MyRecorder)``."""


@hookspec
def famsec_register_commands(registry: Registrar) -> None:
    """Register CLI subcommands: ``registry.add_command(name, add_parser, run, help="...")``.

    ``add_parser(parser)`` adds arguments to an ``argparse`` subparser; ``run(args)``
    executes the command and returns an exit code.
    """


#: Hook name -> the component kind it registers.
HOOKS = {
    "famsec_register_tasks": "task",
    "famsec_register_solvers": "solver",
    "famsec_register_surrogates": "surrogate",
    "famsec_register_factors": "factor",
    "famsec_register_interpreters": "interpreter",
    "famsec_register_recorders": "recorder",
    "famsec_register_commands": "command",
}
