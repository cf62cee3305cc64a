"""famsec plugin entry point: registers the ``gp`` surrogate."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .surrogate import GaussianProcessSurrogate

__all__ = ["famsec_register_surrogates"]


@hookimpl
def famsec_register_surrogates(registry: Registrar) -> None:
    registry.add(GaussianProcessSurrogate)
