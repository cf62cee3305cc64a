"""famsec plugin entry point: registers the ``xgboost`` surrogate."""

from __future__ import annotations

from typing import Any

from famsec_core import hookimpl

from .surrogate import XGBoostSurrogate

__all__ = ["famsec_register_surrogates"]


@hookimpl
def famsec_register_surrogates(registry: Any) -> None:
    registry.add(XGBoostSurrogate)
