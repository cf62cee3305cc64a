"""Registers ``famsec reproduce``."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl

from . import cli


@hookimpl
def famsec_register_commands(registry: Any) -> None:
    registry.add("reproduce", cli.add_parser, cli.run, help=cli.HELP)
