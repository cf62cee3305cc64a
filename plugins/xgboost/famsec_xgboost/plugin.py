"""famsec plugin entry point: registers the ``xgboost`` surrogate."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .surrogate import XGBoostSurrogate

__all__ = ["famsec_register_surrogates"]


@hookimpl
def famsec_register_surrogates(registry: Registrar) -> None:
    registry.add(XGBoostSurrogate)
