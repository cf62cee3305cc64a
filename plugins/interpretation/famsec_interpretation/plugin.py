"""famsec plugin hooks: registers the VIP-escort interpreter and the x_I factor."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl

from .factor import ProfileSharpnessFactor
from .interpreter import VipEscortProfileInterpreter

__all__ = ["famsec_register_factors", "famsec_register_interpreters"]


@hookimpl
def famsec_register_interpreters(registry: Any) -> None:
    registry.add(VipEscortProfileInterpreter)


@hookimpl
def famsec_register_factors(registry: Any) -> None:
    registry.add(ProfileSharpnessFactor)
