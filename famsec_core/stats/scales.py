"""Verbal scales with configurable thresholds, and the outcome scale x_O and x_P share.

A scale is declared once as a tuple of :class:`~famsec_core.Param` (so the thresholds
are ordinary factor parameters, validated, parsed from the CLI and listed in the docs)
and built into a :class:`~famsec_core.VerbalScale` from a factor's options by
:func:`ordered_thresholds`, which checks the thresholds are in order. The outcome scale
(famsec's default bands of x_O, see the outcome-assessment page) labels x_O and x_P alike.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ..errors import ParameterError
from ..params import Param
from ..values import VerbalScale

__all__ = [
    "ordered_thresholds",
    "OUTCOME_LABELS",
    "OUTCOME_SCALE_PARAMS",
    "outcome_scale",
]

#: x_O labels from the lowest band to the highest.
OUTCOME_LABELS = ("very unfavourable", "unfavourable", "even", "favourable",
                  "very favourable")

#: The threshold parameters of the outcome scale (a factor adds them to its ParamSpec).
OUTCOME_SCALE_PARAMS = (
    Param("unfavourable_from", float, -0.5,
          "x_O from this: 'unfavourable'; below: 'very unfavourable'", low=-1, high=1),
    Param("even_from", float, -0.1, "x_O from this: 'even'", low=-1, high=1),
    Param("favourable_above", float, 0.1, "x_O above this: 'favourable'", low=-1, high=1),
    Param("very_favourable_above", float, 0.5, "x_O above this: 'very favourable'",
          low=-1, high=1),
)


def ordered_thresholds(params: Sequence[Param], values: Mapping[str, Any], owner: str = ""
                       ) -> tuple[float, ...]:
    """The thresholds ``params`` take in ``values`` (defaults where absent), in order.

    Raises ParameterError, naming ``owner`` and both parameters, when one is below the
    one before it.
    """
    bounds = tuple(float(values.get(p.name, p.default)) for p in params)
    for i in range(1, len(params)):
        if bounds[i - 1] > bounds[i]:
            raise ParameterError(
                f"{owner + ' ' if owner else ''}parameter {params[i].name!r} = {bounds[i]!r} "
                f"is below {params[i - 1].name!r} = {bounds[i - 1]!r}; verbal-scale "
                "thresholds must not decrease")
    return bounds


def outcome_scale(values: Mapping[str, Any] | None = None, owner: str = "") -> VerbalScale:
    """The x_O scale: < -0.5, < -0.1, <= 0.1, <= 0.5, else (defaults)."""
    bounds = ordered_thresholds(OUTCOME_SCALE_PARAMS, values or {}, owner)
    return VerbalScale(bounds, OUTCOME_LABELS[:-1], OUTCOME_LABELS[-1],
                       strict=(True, True, False, False))
