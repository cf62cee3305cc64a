"""Verbal scales for x_Q, x_O and GOA (SPEC sections 2 and 3), with configurable thresholds.

Each scale is declared once as a tuple of :class:`~famsec_core.Param` (so the
thresholds are ordinary factor parameters, validated, parsed from the CLI and listed in
the docs) and built into a :class:`~famsec_core.VerbalScale` by a function that checks
the thresholds are in order.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from famsec_core import Param, ParameterError, VerbalScale

__all__ = [
    "SOLVER_QUALITY_LABELS",
    "OUTCOME_LABELS",
    "GOA_LABELS",
    "SOLVER_QUALITY_SCALE_PARAMS",
    "OUTCOME_SCALE_PARAMS",
    "GOA_SCALE_PARAMS",
    "solver_quality_scale",
    "outcome_scale",
    "goa_scale",
]

#: x_Q labels from the lowest band to the highest ("... than the trusted solver").
SOLVER_QUALITY_LABELS = (
    "much less capable", "moderately less capable", "slightly less capable",
    "about as capable", "slightly more capable", "moderately more capable",
    "much more capable",
)
#: x_O labels from the lowest band to the highest.
OUTCOME_LABELS = ("very unfavourable", "unfavourable", "even", "favourable",
                  "very favourable")
#: GOA labels (on the [0, 1] rescaling of GOA) from the lowest band to the highest.
GOA_LABELS = ("highly unlikely", "unlikely", "even chance", "likely", "highly likely")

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

OUTCOME_SCALE_PARAMS = (
    Param("unfavourable_from", float, -0.5,
          "x_O from this: 'unfavourable'; below: 'very unfavourable'", low=-1, high=1),
    Param("even_from", float, -0.1, "x_O from this: 'even'", low=-1, high=1),
    Param("favourable_above", float, 0.1, "x_O above this: 'favourable'", low=-1, high=1),
    Param("very_favourable_above", float, 0.5, "x_O above this: 'very favourable'",
          low=-1, high=1),
)

GOA_SCALE_PARAMS = (
    Param("unlikely_from", float, 0.1,
          "(GOA + 1) / 2 from this: 'unlikely'; below: 'highly unlikely'", low=0, high=1),
    Param("even_chance_from", float, 0.3, "(GOA + 1) / 2 from this: 'even chance'",
          low=0, high=1),
    Param("likely_from", float, 0.7, "(GOA + 1) / 2 from this: 'likely'", low=0, high=1),
    Param("highly_likely_from", float, 0.9, "(GOA + 1) / 2 from this: 'highly likely'",
          low=0, high=1),
)


def _ordered(params: tuple[Param, ...], values: Mapping[str, Any], owner: str
             ) -> tuple[float, ...]:
    bounds = tuple(float(values.get(p.name, p.default)) for p in params)
    for i in range(1, len(params)):
        if bounds[i - 1] > bounds[i]:
            raise ParameterError(
                f"{owner + ' ' if owner else ''}parameter {params[i].name!r} = {bounds[i]!r} "
                f"is below {params[i - 1].name!r} = {bounds[i - 1]!r}; verbal-scale "
                "thresholds must not decrease")
    return bounds


def solver_quality_scale(values: Mapping[str, Any] | None = None, owner: str = ""
                         ) -> VerbalScale:
    """The x_Q scale: < 0.25, < 0.6, < 0.95, <= 1.05, <= 1.4, <= 1.75, else (defaults)."""
    bounds = _ordered(SOLVER_QUALITY_SCALE_PARAMS, values or {}, owner)
    return VerbalScale(bounds, SOLVER_QUALITY_LABELS[:-1], SOLVER_QUALITY_LABELS[-1],
                       strict=(True, True, True, False, False, False))


def outcome_scale(values: Mapping[str, Any] | None = None, owner: str = "") -> VerbalScale:
    """The x_O scale: < -0.5, < -0.1, <= 0.1, <= 0.5, else (defaults)."""
    bounds = _ordered(OUTCOME_SCALE_PARAMS, values or {}, owner)
    return VerbalScale(bounds, OUTCOME_LABELS[:-1], OUTCOME_LABELS[-1],
                       strict=(True, True, False, False))


def goa_scale(values: Mapping[str, Any] | None = None, owner: str = "") -> VerbalScale:
    """The GOA scale on (GOA + 1) / 2: < 0.1, < 0.3, < 0.7, < 0.9, else (defaults)."""
    bounds = _ordered(GOA_SCALE_PARAMS, values or {}, owner)
    return VerbalScale(bounds, GOA_LABELS[:-1], GOA_LABELS[-1],
                       strict=(True, True, True, True))
