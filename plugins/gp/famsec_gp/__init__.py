"""famsec surrogate: Gaussian process (scikit-learn) of the trusted solver's reward distribution."""

from .surrogate import GaussianProcessSurrogate

__all__ = ["GaussianProcessSurrogate"]
