"""famsec surrogate: gradient-boosted trees (XGBoost) of the trusted solver's reward
distribution."""

from .surrogate import XGBoostSurrogate

__all__ = ["XGBoostSurrogate"]
