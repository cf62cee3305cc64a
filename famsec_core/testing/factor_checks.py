"""``check_factor``: results, ranges, labels, JSON round trips, refusing wrong evidence."""

from __future__ import annotations

import json
from collections.abc import Iterable

from ..components import Factor
from ..errors import EvidenceError
from ..evidence import Evidence
from ..values import FACTOR_KINDS, FACTOR_RANGES, FactorResult
from .component_checks import component_problems
from .examples import EvidenceCase, example_cases
from .problems import Problems, component_name, is_real

__all__ = ["check_factor"]


class _OtherEvidence(Evidence):
    """Evidence of no factor's type, to check that assess() refuses it."""


def check_factor(factor: Factor,
                 evidence: Evidence | EvidenceCase | Iterable[Evidence | EvidenceCase] | None
                 = None) -> None:
    """Check a Factor; raise ConformanceError listing every problem.

    Checked on each piece of evidence: the result carries the factor's name and kind, a
    finite value in the kind's range (:data:`~famsec_core.values.FACTOR_RANGES`), a
    non-empty label, an interval (if any) within the range, a faithful JSON round trip
    of the :class:`FactorResult`, and assessing twice gives the same result; and the wrong
    evidence type raises :class:`~famsec_core.errors.EvidenceError`.

    ``evidence`` defaults to :func:`example_cases` of the factor's evidence class. An
    example the factor cannot use (an x_O factor that reads outcome labels, given the
    unlabelled example) may be refused with an EvidenceError, as long as at least one
    example is assessed; evidence passed explicitly must be assessed.
    """
    p = Problems(component_name(factor))
    if not p.expect(isinstance(factor, Factor), f"{factor!r} is not a famsec Factor"):
        p.raise_if_any()
    component_problems(factor, p)
    kind = getattr(factor, "factor_kind", None)
    ev_cls = getattr(factor, "evidence", None)
    p.expect(kind in FACTOR_KINDS, f"factor_kind {kind!r} is not one of {FACTOR_KINDS}")
    p.expect(isinstance(ev_cls, type) and issubclass(ev_cls, Evidence),
             f"'evidence' must be an Evidence subclass; got {ev_cls!r}")
    if p.items or not (isinstance(ev_cls, type) and issubclass(ev_cls, Evidence)):
        p.raise_if_any()
        return
    may_refuse = evidence is None
    cases = _cases(ev_cls, evidence)
    refused = 0
    for i, case in enumerate(cases):
        where = f"evidence #{i} {case.name!r} ({type(case.evidence).__name__})"
        with p.attempt(f"assess({where})"):
            try:
                _check_result(factor, case.evidence, where, p)
            except EvidenceError:
                if not may_refuse:
                    raise
                refused += 1
    if cases and refused == len(cases):
        p.add(f"every one of the {len(cases)} example cases was refused with an "
              "EvidenceError; pass evidence the factor can assess")
    try:
        factor.assess(_OtherEvidence())
    except EvidenceError:
        pass
    except Exception as exc:
        p.add(f"assess() of the wrong evidence type must raise EvidenceError; raised "
              f"{type(exc).__name__}: {exc}")
    else:
        p.add("assess() accepted evidence of the wrong type")
    p.raise_if_any()


def _cases(ev_cls: type[Evidence],
           evidence: Evidence | EvidenceCase | Iterable[Evidence | EvidenceCase] | None
           ) -> list[EvidenceCase]:
    if evidence is None:
        return list(example_cases(ev_cls))
    items = [evidence] if isinstance(evidence, (Evidence, EvidenceCase)) else list(evidence)
    return [e if isinstance(e, EvidenceCase) else EvidenceCase(f"given #{i}", e)
            for i, e in enumerate(items)]


def _check_result(factor: Factor, ev: Evidence, where: str, p: Problems) -> None:
    """Check one assessment; an EvidenceError from ``assess`` propagates (a refusal)."""
    if not p.expect(isinstance(ev, factor.evidence), f"{where} is not {factor.evidence.__name__}"):
        return
    result = factor.assess(ev)
    if not p.expect(isinstance(result, FactorResult), f"{where}: assess() must return a "
                    f"FactorResult; got {type(result).__name__}"):
        return
    p.expect(result.factor == factor.name, f"{where}: result.factor {result.factor!r} is not "
             f"the factor's name {factor.name!r}")
    p.expect(result.kind == factor.factor_kind, f"{where}: result.kind {result.kind!r} is not "
             f"{factor.factor_kind!r}")
    rng = FACTOR_RANGES[factor.factor_kind]
    p.expect(is_real(result.value) and result.value in rng,
             f"{where}: value {result.value!r} is not a finite number in {rng}")
    p.expect(isinstance(result.label, str) and bool(result.label.strip()),
             f"{where}: label must be a non-empty string; got {result.label!r}")
    if result.interval is not None:
        iv = result.interval
        closed = type(rng)(rng.low, rng.high)
        p.expect(iv.low in closed and iv.high in closed and iv.low <= iv.high,
                 f"{where}: interval [{iv.low}, {iv.high}] is not an interval within {closed}")
    data = result.to_json()
    try:
        text = json.dumps(data, allow_nan=False)
    except (TypeError, ValueError) as exc:
        p.add(f"{where}: FactorResult.to_json() is not strict JSON: {exc}")
        return
    back = FactorResult.from_json(json.loads(text))
    p.expect(back.to_json() == data, f"{where}: the FactorResult does not survive a JSON "
             "round trip")
    p.expect((back.factor, back.kind, back.value, back.label) ==
             (result.factor, result.kind, result.value, result.label),
             f"{where}: factor, kind, value or label change in a JSON round trip")
    p.expect(factor.assess(ev).to_json() == data,
             f"{where}: assessing the same evidence twice gives different results")
