"""The verbal scale of generalized outcome assessment, on (GOA + 1) / 2.

The labels and default thresholds are those Conlon et al. 2022 use.

The thresholds are ordinary factor parameters (:data:`GOA_SCALE_PARAMS`);
:func:`goa_scale` builds the :class:`~famsec_core.VerbalScale` from a factor's options
and refuses thresholds out of order. (``upm-lpm`` uses the core's outcome scale,
:func:`famsec_core.stats.outcome_scale`, which x_P shares.)
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from famsec_core import Param, VerbalScale
from famsec_core.stats import ordered_thresholds

__all__ = ["GOA_LABELS", "GOA_SCALE_PARAMS", "goa_scale"]

#: GOA labels (on the [0, 1] rescaling of GOA) from the lowest band to the highest.
GOA_LABELS = ("highly unlikely", "unlikely", "even chance", "likely", "highly likely")

GOA_SCALE_PARAMS = (
    Param("unlikely_from", float, 0.1,
          "(GOA + 1) / 2 from this: 'unlikely'; below: 'highly unlikely'", low=0, high=1),
    Param("even_chance_from", float, 0.3, "(GOA + 1) / 2 from this: 'even chance'",
          low=0, high=1),
    Param("likely_from", float, 0.7, "(GOA + 1) / 2 from this: 'likely'", low=0, high=1),
    Param("highly_likely_from", float, 0.9, "(GOA + 1) / 2 from this: 'highly likely'",
          low=0, high=1),
)


def goa_scale(values: Mapping[str, Any] | None = None, owner: str = "") -> VerbalScale:
    """The GOA scale on (GOA + 1) / 2: < 0.1, < 0.3, < 0.7, < 0.9, else (defaults)."""
    bounds = ordered_thresholds(GOA_SCALE_PARAMS, values or {}, owner)
    return VerbalScale(bounds, GOA_LABELS[:-1], GOA_LABELS[-1],
                       strict=(True, True, True, True))
