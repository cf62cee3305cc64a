"""famsec plugin entry point: registers the ``mlp`` surrogate."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .surrogate import MLPSurrogate

__all__ = ["famsec_register_surrogates"]


@hookimpl
def famsec_register_surrogates(registry: Registrar) -> None:
    registry.add(MLPSurrogate)
