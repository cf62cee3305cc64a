"""famsec plugin hooks: registers the x_P factor."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl

from .factor import SimilarityWeightedFactor

__all__ = ["famsec_register_factors"]


@hookimpl
def famsec_register_factors(registry: Any) -> None:
    registry.add(SimilarityWeightedFactor)
