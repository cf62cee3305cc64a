"""Properties, how one runs under hypothesis, and the report of a suite.

A :class:`Property` is a named check over generated examples. :func:`run_suite` runs a
list of them against one component, each on its own (a failure does not stop the
others), and returns a :class:`SuiteReport`; :meth:`SuiteReport.raise_if_failed` raises
one :class:`~famsec_core.testing.ConformanceError` naming every failed property, with
hypothesis's falsifying example.

Examples: a suite runs ``examples`` examples per property; by default the active
hypothesis profile's ``max_examples`` times the suite's share (``share``: 1 for cheap
properties, less for ones that solve or simulate), at least 1. A property runs
derandomised when the profile is, without hypothesis's example database, without a
deadline, and without hypothesis's explain phase (a failure is shrunk, not explained:
explaining cost more than the rest of a failing suite).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

import attrs
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from ...errors import ConformanceError

__all__ = ["CONTRACT", "REFERENCE", "Property", "PropertyResult", "SuiteReport",
           "PropertySkipped", "examples_for", "run_suite"]

#: A property every implementation of a kind must have (run by default).
CONTRACT = "contract"
#: A property of one method (opt-in: pass it as ``reference=``).
REFERENCE = "reference"


class PropertySkipped(Exception):
    """Raised by a property's setup when it does not apply to the component (the reason)."""


@attrs.frozen
class Property:
    """A named check: ``check(example)`` for each example of ``strategy()``.

    ``strategy`` builds the strategy when the suite runs (so a property that does not
    apply can raise :class:`PropertySkipped` there); ``check`` raises AssertionError (or
    any exception) when the property does not hold. ``share`` scales the examples.
    """

    name: str
    doc: str
    strategy: Callable[[], st.SearchStrategy]
    check: Callable[[Any], None]
    kind: str = CONTRACT
    share: float = 1.0


@attrs.frozen
class PropertyResult:
    """One property's outcome: ``passed``, ``failed`` or ``skipped``, with the detail."""

    property: str
    status: str
    detail: str = ""
    examples: int = 0
    seconds: float = 0.0
    kind: str = CONTRACT


@attrs.frozen
class SuiteReport:
    """The results of one suite on one component."""

    component: str
    suite: str
    results: tuple[PropertyResult, ...]

    @property
    def failures(self) -> tuple[PropertyResult, ...]:
        return tuple(r for r in self.results if r.status == "failed")

    @property
    def ok(self) -> bool:
        return not self.failures

    def raise_if_failed(self) -> None:
        """Raise ConformanceError naming each failed property, if any failed."""
        if self.failures:
            raise ConformanceError(self.component, [
                f"property {r.property!r}: {r.detail}" for r in self.failures])


def examples_for(share: float, examples: int | None = None) -> int:
    """``examples`` if given, else the active profile's max_examples times ``share``."""
    if examples is not None:
        return max(1, int(examples))
    return max(1, round(settings().max_examples * share))


def _describe(exc: BaseException) -> str:
    notes = [n for n in getattr(exc, "__notes__", ()) if n.strip()]
    text = f"{type(exc).__name__}: {exc}".rstrip(": ") if str(exc) else type(exc).__name__
    return "\n".join([text, *notes])


def _run_one(prop: Property, examples: int) -> PropertyResult:
    start = time.perf_counter()
    try:
        strategy = prop.strategy()
    except PropertySkipped as why:
        return PropertyResult(prop.name, "skipped", str(why), 0, 0.0, prop.kind)
    count = [0]

    def body(example: Any) -> None:
        count[0] += 1
        prop.check(example)

    test = settings(settings(), max_examples=examples, deadline=None, database=None,
                    phases=[p for p in settings().phases if p is not Phase.explain],
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.large_base_example,
                                           HealthCheck.filter_too_much])(
        given(strategy)(body))
    try:
        test()
    except PropertySkipped as why:
        return PropertyResult(prop.name, "skipped", str(why), count[0],
                              time.perf_counter() - start, prop.kind)
    except Exception as exc:
        return PropertyResult(prop.name, "failed", _describe(exc), count[0],
                              time.perf_counter() - start, prop.kind)
    return PropertyResult(prop.name, "passed", prop.doc, count[0],
                          time.perf_counter() - start, prop.kind)


def run_suite(component: str, suite: str, properties: Sequence[Property],
              examples: int | None = None) -> SuiteReport:
    """Run each property (``examples`` per property, see the module docstring)."""
    return SuiteReport(component, suite, tuple(
        _run_one(p, examples_for(p.share, examples)) for p in properties))
