"""Contract properties of every component's parameters, and the parameter suite.

From the component's ParamSpec (:mod:`famsec_core.testing.strategies.params`): every
invalid value (out of range, at an open bound, the wrong type, NaN, not a choice, None
where not allowed, a required value missing) is refused with a
:class:`~famsec_core.errors.ParameterError` whose message names the parameter; a set the
declaration allows builds a component whose rebuild from its options has the same
``config()``, or is refused with a ParameterError (a rule across parameters). A
parameter the schema cannot generate keeps its default and is listed as skipped, with
the reason.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hypothesis import strategies as st

from ...components import Component
from ...errors import ParameterError
from ..strategies.params import (
    InvalidParams,
    invalid_cases,
    invalid_params,
    param_coverage,
    valid_params,
)
from .core import Property, PropertyResult, PropertySkipped, SuiteReport, run_suite

__all__ = ["param_properties", "param_suite", "check_param_properties"]


def param_properties(cls: type[Component],
                     strategies: Mapping[str, st.SearchStrategy] | None = None
                     ) -> list[Property]:
    """The contract properties of ``cls``'s parameters."""
    def refused(case: InvalidParams) -> None:
        try:
            cls(**case.values)
        except ParameterError as exc:
            assert repr(case.param) in str(exc), \
                f"{case.why} for {case.param!r} is refused, but the error does not name " \
                f"the parameter: {exc}"
            return
        except Exception as exc:
            raise AssertionError(f"{case.why} for {case.param!r} raised "
                                 f"{type(exc).__name__}: {exc}; expected a ParameterError"
                                 ) from exc
        raise AssertionError(f"{case.why} for {case.param!r} "
                             f"({case.values.get(case.param, '<missing>')!r}) is accepted")

    def accepted(values: dict[str, Any]) -> None:
        try:
            c = cls(**values)
        except ParameterError:
            return  # a rule across parameters
        assert cls(**dict(c.options)).config() == c.config(), \
            f"rebuilt from its options, {values!r} gives another config()"

    def generable(make: Any) -> Any:
        def strategy() -> st.SearchStrategy:
            if make is invalid_params and not invalid_cases(cls):
                raise PropertySkipped("no parameter has a value its declaration refuses")
            stuck = [c for c in param_coverage(cls, strategies)
                     if c.status == "default only" and cls.params[c.param].required]
            if stuck:
                raise PropertySkipped(
                    f"the required parameter {stuck[0].param!r} cannot be generated "
                    f"({stuck[0].reason}); no valid set to start from")
            return make(cls, strategies)
        return strategy

    return [
        Property("invalid values refused", "each invalid value refused, naming the parameter",
                 generable(invalid_params), refused, share=0.5),
        Property("valid values accepted", "declared values build, or a cross rule refuses",
                 generable(valid_params), accepted, share=0.1),
    ]


def param_suite(cls: type[Component],
                strategies: Mapping[str, st.SearchStrategy] | None = None, *,
                examples: int | None = None) -> SuiteReport:
    """Run the parameter properties of ``cls``; parameters kept at their default are
    listed as skipped results, with the reason."""
    report = run_suite(cls.label(), "parameter properties",
                       param_properties(cls, strategies), examples)
    skipped = tuple(PropertyResult(f"generating {c.param!r}", "skipped", c.reason)
                    for c in param_coverage(cls, strategies) if c.status == "default only")
    return SuiteReport(report.component, report.suite, report.results + skipped)


def check_param_properties(cls: type[Component],
                           strategies: Mapping[str, st.SearchStrategy] | None = None, *,
                           examples: int | None = None) -> SuiteReport:
    """:func:`param_suite`, raising ConformanceError naming each failed property."""
    report = param_suite(cls, strategies, examples=examples)
    report.raise_if_failed()
    return report
