"""famsec surrogate: the paper's fully connected networks (scikit-learn) for the trusted
solver's reward mean and std."""

from .surrogate import MLPSurrogate

__all__ = ["MLPSurrogate"]
