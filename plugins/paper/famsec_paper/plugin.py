"""Registers ``famsec reproduce``."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from . import cli


@hookimpl
def famsec_register_commands(registry: Registrar) -> None:
    registry.add_command("reproduce", cli.add_parser, cli.run, help=cli.HELP)
