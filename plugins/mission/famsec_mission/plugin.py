"""famsec plugin hooks: registers the ``famsec mission`` command."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl


@hookimpl
def famsec_register_commands(registry: Any) -> None:
    from . import cli

    registry.add(cli.NAME, cli.add_parser, cli.run, help=cli.HELP)
