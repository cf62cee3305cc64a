"""famsec plugin entry point: registers the ``gp`` surrogate."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl

from .surrogate import GaussianProcessSurrogate

__all__ = ["famsec_register_surrogates"]


@hookimpl
def famsec_register_surrogates(registry: Any) -> None:
    registry.add(GaussianProcessSurrogate)
