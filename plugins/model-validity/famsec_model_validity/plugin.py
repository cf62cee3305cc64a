"""famsec plugin hooks: registers the x_M factors."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl

from .factor import GaussianSurpriseFactor, SurpriseIndexFactor
from .observation_factor import ObservationSurpriseFactor


@hookimpl
def famsec_register_factors(registry: Any) -> None:
    registry.add(SurpriseIndexFactor)
    registry.add(GaussianSurpriseFactor)
    registry.add(ObservationSurpriseFactor)
