"""The verbal scale of x_Q in the paper's words (famsec's thresholds), configurable.

The thresholds are ordinary factor parameters (:data:`SOLVER_QUALITY_SCALE_PARAMS`);
:func:`solver_quality_scale` builds the :class:`~famsec_core.VerbalScale` from a factor's
options and refuses thresholds out of order.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from famsec_core import Param, VerbalScale
from famsec_core.stats import ordered_thresholds

__all__ = ["SOLVER_QUALITY_LABELS", "SOLVER_QUALITY_SCALE_PARAMS", "solver_quality_scale"]

#: x_Q labels from the lowest band to the highest ("... than the trusted solver").
SOLVER_QUALITY_LABELS = (
    "much less capable", "moderately less capable", "slightly less capable",
    "about as capable", "slightly more capable", "moderately more capable",
    "much more capable",
)

SOLVER_QUALITY_SCALE_PARAMS = (
    Param("much_less_below", float, 0.25, "x_Q below this: 'much less capable'", low=0),
    Param("moderately_less_below", float, 0.6,
          "x_Q below this: 'moderately less capable'", low=0),
    Param("slightly_less_below", float, 0.95, "x_Q below this: 'slightly less capable'",
          low=0),
    Param("about_equal_upto", float, 1.05, "x_Q up to this: 'about as capable'", low=0),
    Param("slightly_more_upto", float, 1.4, "x_Q up to this: 'slightly more capable'",
          low=0),
    Param("moderately_more_upto", float, 1.75,
          "x_Q up to this: 'moderately more capable'; above: 'much more capable'", low=0),
)


def solver_quality_scale(values: Mapping[str, Any] | None = None, owner: str = ""
                         ) -> VerbalScale:
    """The x_Q scale: < 0.25, < 0.6, < 0.95, <= 1.05, <= 1.4, <= 1.75, else (defaults)."""
    bounds = ordered_thresholds(SOLVER_QUALITY_SCALE_PARAMS, values or {}, owner)
    return VerbalScale(bounds, SOLVER_QUALITY_LABELS[:-1], SOLVER_QUALITY_LABELS[-1],
                       strict=(True, True, True, False, False, False))
