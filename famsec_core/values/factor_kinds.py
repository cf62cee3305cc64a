"""The five FaMSeC factor kinds and the range of each kind's values.

x_I, x_M, x_O and x_P lie in [-1, 1]; x_Q in the open interval (0, 2), 1 meaning as good as
the trusted solver (the paper's logistic numerator L = 2). The factor table of the
architecture docs page says what each kind measures and who defines it."""

from __future__ import annotations

import math
from collections.abc import Mapping

import attrs
import numpy as np

__all__ = ["FACTOR_KINDS", "FactorRange", "FACTOR_RANGES"]

#: The five FaMSeC factor kinds, in the order reports list them.
FACTOR_KINDS = ("x_I", "x_M", "x_Q", "x_O", "x_P")


@attrs.frozen
class FactorRange:
    """The range a factor kind's values lie in, open or closed at each end."""

    low: float
    high: float
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, value: object) -> bool:
        if not isinstance(value, (int, float, np.integer, np.floating)) or isinstance(value, bool):
            return False
        x = float(value)
        if not math.isfinite(x):
            return False
        above = x > self.low if self.low_open else x >= self.low
        below = x < self.high if self.high_open else x <= self.high
        return above and below

    def __str__(self) -> str:
        return (f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}"
                f"{')' if self.high_open else ']'}")


#: Factor kind -> the range of its values: x_Q in (0, 2), every other kind in [-1, 1].
FACTOR_RANGES: Mapping[str, FactorRange] = {
    "x_I": FactorRange(-1.0, 1.0),
    "x_M": FactorRange(-1.0, 1.0),
    "x_Q": FactorRange(0.0, 2.0, low_open=True, high_open=True),
    "x_O": FactorRange(-1.0, 1.0),
    "x_P": FactorRange(-1.0, 1.0),
}
