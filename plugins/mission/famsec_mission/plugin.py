"""famsec plugin hooks: registers the ``famsec mission`` command."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl


@hookimpl
def famsec_register_commands(registry: Registrar) -> None:
    from . import cli

    registry.add_command(cli.NAME, cli.add_parser, cli.run, help=cli.HELP)
