"""famsec plugin entry point: registers the x_O factors of this package."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .goa import GoaFactor
from .outcome import UpmLpmFactor

__all__ = ["FACTORS", "famsec_register_factors"]

#: Every factor this plugin provides, in registration order.
FACTORS = (UpmLpmFactor, GoaFactor)


@hookimpl
def famsec_register_factors(registry: Registrar) -> None:
    """Register upm-lpm and goa (x_O)."""
    for factor in FACTORS:
        registry.add(factor)
