"""Hypothesis strategies for a component's parameters, generated from its ParamSpec.

:func:`valid_params` draws keyword sets the declaration allows; :func:`invalid_params`
draws a valid set with exactly one value made invalid (below or above a bound, at an open
bound, NaN or infinite, the wrong type, not one of the choices, None where it is not
allowed, or a required value left out), as an :class:`InvalidParams`.

What the schema cannot generate -- an ``object`` parameter (a graph, a callback) or a
free-form string, whose valid values only its validator knows -- takes a strategy the
component supplies: an optional classmethod ``param_strategies()`` returning
``{name: strategy}`` (or ``strategies=`` given here). Without one such a parameter keeps
its default, and :func:`param_coverage` says so (with the reason) for the report.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs
from hypothesis import strategies as st

from ...components import Component
from ...params import Param

__all__ = ["InvalidParams", "ParamCoverage", "component_strategies", "param_coverage",
           "param_values", "valid_params", "invalid_params", "invalid_cases"]

#: How far an unbounded numeric side reaches from the default (or the other bound).
_REACH = 1000


@attrs.frozen
class ParamCoverage:
    """How a parameter is generated: ``status`` is ``generated``, ``supplied`` (by the
    component's strategy) or ``default only``, with the reason for the last."""

    param: str
    status: str
    reason: str = ""


@attrs.frozen
class InvalidParams:
    """A keyword set that must be refused: ``values`` with ``param`` invalid (``why``)."""

    values: Mapping[str, Any]
    param: str
    why: str


def component_strategies(cls: type[Component],
                         strategies: Mapping[str, st.SearchStrategy] | None = None
                         ) -> dict[str, st.SearchStrategy]:
    """The component's own ``param_strategies()`` (if any), updated with ``strategies``."""
    own = getattr(cls, "param_strategies", None)
    out = dict(own() if callable(own) else {})
    out.update(strategies or {})
    unknown = sorted(set(out) - set(cls.params.names))
    if unknown:
        raise TypeError(f"{cls.label()} has no parameter {', '.join(unknown)} to take a "
                        "strategy for")
    return out


def _numeric(p: Param) -> st.SearchStrategy:
    centre = p.default if p.default is not None else 0
    lo = p.low if p.low is not None else min(centre, p.high if p.high is not None
                                             else centre) - _REACH
    hi = p.high if p.high is not None else max(centre, lo) + _REACH
    if p.type is int:
        ilo, ihi = math.ceil(lo), math.floor(hi)
        if p.low is not None and p.low_open and ilo == lo:
            ilo += 1
        if p.high is not None and p.high_open and ihi == hi:
            ihi -= 1
        return st.integers(int(ilo), int(ihi))
    return st.floats(float(lo), float(hi), exclude_min=p.low is not None and p.low_open,
                     exclude_max=p.high is not None and p.high_open, allow_nan=False,
                     allow_infinity=False)


def param_values(p: Param, supplied: st.SearchStrategy | None = None) -> st.SearchStrategy:
    """Values ``p`` accepts by its declaration (and None if nullable); None when the
    schema cannot generate one (see :func:`param_coverage`)."""
    if supplied is not None:
        base = supplied
    elif p.choices is not None:
        base = st.sampled_from(list(p.choices))
    elif p.type is bool:
        base = st.booleans()
    elif p.type in (int, float):
        base = _numeric(p)
        if p.default is not None:
            base = st.just(p.default) | base
    elif p.default is not None:
        base = st.just(p.default)
    else:
        return st.none() if p.nullable else st.nothing()
    return (st.none() | base) if p.nullable else base


def param_coverage(cls: type[Component],
                   strategies: Mapping[str, st.SearchStrategy] | None = None
                   ) -> tuple[ParamCoverage, ...]:
    """For each parameter of ``cls``, whether its values are generated (and why not)."""
    supplied = component_strategies(cls, strategies)
    out = []
    for p in cls.params:
        if p.name in supplied:
            out.append(ParamCoverage(p.name, "supplied"))
        elif p.choices is not None or p.type in (bool, int, float):
            out.append(ParamCoverage(p.name, "generated"))
        else:
            what = "an object" if p.type is object else "a free-form string"
            out.append(ParamCoverage(p.name, "default only",
                                     f"{what}: only its validator knows the valid values; "
                                     "supply a strategy with param_strategies()"))
    return tuple(out)


def valid_params(cls: type[Component],
                 strategies: Mapping[str, st.SearchStrategy] | None = None
                 ) -> st.SearchStrategy[dict[str, Any]]:
    """Keyword sets ``cls`` accepts by its declaration: every required parameter, and any
    subset of the others (the rest take their defaults)."""
    supplied = component_strategies(cls, strategies)
    required = {p.name: param_values(p, supplied.get(p.name)) for p in cls.params
                if p.required}
    optional = {p.name: param_values(p, supplied.get(p.name)) for p in cls.params
                if not p.required}
    return st.fixed_dictionaries(required, optional=optional)


def _invalid_values(p: Param) -> list[tuple[Any, str]]:
    """(value, why) pairs the declaration of ``p`` refuses."""
    out: list[tuple[Any, str]] = []
    if not p.nullable:
        out.append((None, "None where it is not allowed"))
    if p.type is object:
        return out
    if p.choices is not None:
        out.append((_not_a_choice(p), "not one of the choices"))
    if p.type in (int, float):
        out += [("a string", "the wrong type (a string)"), ([1], "the wrong type (a list)"),
                (True, "the wrong type (a bool)")]
        if p.type is float:
            out += [(math.nan, "NaN"), (math.inf, "infinite"), (-math.inf, "-infinite")]
        else:
            out += [(0.5, "a fractional number")]
        if p.low is not None:
            below = p.low if p.low_open else (p.low - (1 if p.type is int else
                                                       max(abs(p.low), 1.0) * 1e-6))
            out.append((below, f"{'at the open' if p.low_open else 'below the'} lower bound"))
        if p.high is not None:
            above = p.high if p.high_open else (p.high + (1 if p.type is int else
                                                          max(abs(p.high), 1.0) * 1e-6))
            out.append((above, f"{'at the open' if p.high_open else 'above the'} upper "
                               "bound"))
    elif p.type is bool:
        out += [(2, "the wrong type (an integer)"), ("maybe", "not a boolean word")]
    elif p.type is str:
        out += [(3, "the wrong type (an integer)"), (["x"], "the wrong type (a list)")]
    return [(v, why) for v, why in out if not _accepted(p, v)]


def _not_a_choice(p: Param) -> Any:
    choices = tuple(p.choices or ())
    if p.type is str:
        return "-".join(str(c) for c in choices) + "-not-a-choice"
    if p.type in (int, float):
        return max((float(c) for c in choices), default=0.0) + 1 if p.type is float else \
            max((int(c) for c in choices), default=0) + 1
    return object()


def _accepted(p: Param, value: Any) -> bool:
    from ...errors import ParameterError

    try:
        p.validate(value)
    except ParameterError:
        return False
    return True


@st.composite
def invalid_params(draw: st.DrawFn, cls: type[Component],
                   strategies: Mapping[str, st.SearchStrategy] | None = None
                   ) -> InvalidParams:
    """A valid keyword set of ``cls`` with one parameter's value invalid, or a required
    one left out."""
    base = dict(draw(valid_params(cls, strategies)))
    cases = invalid_cases(cls)
    if not cases:
        return draw(st.nothing())
    name, value, why = draw(st.sampled_from(cases))
    if value is _MISSING:
        base.pop(name, None)
    else:
        base[name] = value
    return InvalidParams(base, name, why)


_MISSING = object()


def invalid_cases(cls: type[Component]) -> list[tuple[str, Any, str]]:
    """Every ``(parameter, invalid value, why)`` of ``cls``'s declaration (a required
    parameter also with a marker for "left out")."""
    cases = [(p.name, v, why) for p in cls.params for v, why in _invalid_values(p)]
    return cases + [(p.name, _MISSING, "a required value left out") for p in cls.params
                    if p.required]
