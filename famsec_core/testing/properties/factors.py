"""Contract properties of every factor, by kind, and the factor suite.

Every kind: the value lies in the kind's range (an interval within its closure, a
non-empty label); assessing twice gives the same result; the value does not depend on
the order of the samples (each sample set permuted on its own; paired samples, such as
an observation and its prediction or a reward and its episode record, permuted
together; transitions are in time order and interpretations have no samples, so those
kinds skip it). x_Q: ``x_Q(S, S) = 1``, and x_Q is unchanged when every reward and the
range are scaled by one positive factor (a power of two, so the scaling is exact in
floating point; examples with a sigma within 1000 times the floor are left out). The
interval of a seeded resampling depends on which sample each index draws, so only the
value is compared under a permutation.

An example the factor refuses with an EvidenceError is not counted (hypothesis draws
another); a factor that refuses every example fails with hypothesis's "unsatisfiable".
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from hypothesis import reject
from hypothesis import strategies as st

from ...components import Factor
from ...errors import EvidenceError
from ...evidence import (
    Evidence,
    GaussianPredictionEvidence,
    HistoryEvidence,
    OutcomeEvidence,
    SolverQualityEvidence,
)
from ...values import FACTOR_RANGES, FactorResult, RewardDistribution, RewardRange
from ..problems import component_name
from ..strategies.evidence import evidence_for, solver_quality_evidence
from .core import Property, PropertySkipped, SuiteReport, run_suite
from .references import reference_properties

__all__ = ["assess_or_reject", "close", "factor_properties", "factor_suite",
           "check_factor_properties"]


def assess_or_reject(factor: Factor, evidence: Evidence) -> FactorResult:
    """``factor.assess(evidence)``; an EvidenceError rejects the example."""
    try:
        return factor.assess(evidence)
    except EvidenceError:
        reject()
        raise  # unreachable: reject() raises


def close(a: float, b: float, rel: float = 1e-9, abs_: float = 1e-12) -> bool:
    """Whether ``a`` and ``b`` agree to a relative ``rel`` or an absolute ``abs_``."""
    return math.isclose(a, b, rel_tol=rel, abs_tol=abs_)


def _check_range(factor: Factor) -> Callable[[Evidence], None]:
    rng = FACTOR_RANGES[factor.factor_kind]

    def check(ev: Evidence) -> None:
        result = assess_or_reject(factor, ev)
        assert result.value in rng, f"value {result.value!r} is not in {rng}"
        assert isinstance(result.label, str) and result.label.strip(), \
            f"label {result.label!r} is empty"
        if result.interval is not None:
            iv = result.interval
            closed = type(rng)(rng.low, rng.high)
            assert iv.low in closed and iv.high in closed, \
                f"interval [{iv.low}, {iv.high}] is not within {closed}"
    return check


def _check_determinism(factor: Factor) -> Callable[[Evidence], None]:
    def check(ev: Evidence) -> None:
        first = assess_or_reject(factor, ev).to_json()
        assert factor.assess(ev).to_json() == first, "two assessments differ"
    return check


def _permuted_distribution(d: RewardDistribution, order: np.ndarray) -> RewardDistribution:
    assert d.samples is not None
    table = None if d.table is None else d.table.take(order).with_index(0)
    return RewardDistribution.from_samples(d.samples[order], provenance=d.provenance,
                                           episodes=table)


def _permute(ev: Evidence, seed: int) -> Evidence:
    rng = np.random.default_rng(seed)
    if isinstance(ev, SolverQualityEvidence):
        c, t = ev.candidate, ev.trusted
        return SolverQualityEvidence(_permuted_distribution(c, rng.permutation(c.n)),
                                     _permuted_distribution(t, rng.permutation(t.n)),
                                     ev.reward_range)
    if isinstance(ev, OutcomeEvidence):
        return OutcomeEvidence(_permuted_distribution(ev.outcomes,
                                                      rng.permutation(ev.outcomes.n)))
    if isinstance(ev, GaussianPredictionEvidence):
        order = rng.permutation(ev.observed.size)
        return GaussianPredictionEvidence(ev.observed[order], ev.mean[order], ev.std[order])
    if isinstance(ev, HistoryEvidence):
        order = rng.permutation(len(ev.history))
        return HistoryEvidence([ev.history[i] for i in order], ev.feature_names,
                               ev.features, ev.solver)
    raise PropertySkipped(f"{type(ev).__name__} has no samples to reorder")


_ORDERED = (SolverQualityEvidence, OutcomeEvidence, GaussianPredictionEvidence,
            HistoryEvidence)


def _check_order(factor: Factor) -> Callable[[tuple[Evidence, int]], None]:
    def check(example: tuple[Evidence, int]) -> None:
        ev, seed = example
        value = assess_or_reject(factor, ev).value
        again = factor.assess(_permute(ev, seed)).value
        assert close(value, again), f"value {value!r} becomes {again!r} with the samples " \
            "reordered"
    return check


def _identity(ev: SolverQualityEvidence) -> SolverQualityEvidence:
    return SolverQualityEvidence(ev.trusted, ev.trusted, ev.reward_range)


def _check_identity(factor: Factor) -> Callable[[SolverQualityEvidence], None]:
    def check(ev: SolverQualityEvidence) -> None:
        value = assess_or_reject(factor, _identity(ev)).value
        assert close(value, 1.0), f"x_Q(S, S) = {value!r}; expected 1"
    return check


def _scaled(d: RewardDistribution, c: float) -> RewardDistribution:
    assert d.samples is not None
    return RewardDistribution.from_samples(d.samples * c, provenance=d.provenance)


def _check_scale(factor: Factor) -> Callable[[tuple[SolverQualityEvidence, int]], None]:
    floor = float(factor.options.get("sigma_floor", 1e-6))

    def check(example: tuple[SolverQualityEvidence, int]) -> None:
        ev, power = example
        r = ev.reward_range.width
        stds = (ev.candidate.std, ev.trusted.std)
        if any(s is None or s <= 1000 * floor * r for s in stds):  # None: one sample
            reject()
        c = 2.0 ** power
        rr = ev.reward_range
        scaled = SolverQualityEvidence(_scaled(ev.candidate, c), _scaled(ev.trusted, c),
                                       RewardRange(rr.low * c, rr.high * c, source=rr.source))
        value = assess_or_reject(factor, ev).value
        again = factor.assess(scaled).value
        assert close(value, again, rel=1e-7, abs_=1e-10), \
            f"x_Q {value!r} becomes {again!r} with rewards and range scaled by 2^{power}"
    return check


def factor_properties(factor: Factor, evidence: st.SearchStrategy | None = None
                      ) -> list[Property]:
    """The contract properties of ``factor``'s kind, over ``evidence`` (default: the
    strategy for its evidence class)."""
    ev_cls = factor.evidence

    def strategy() -> st.SearchStrategy:
        return evidence if evidence is not None else evidence_for(ev_cls)

    def ordered() -> st.SearchStrategy:
        if not issubclass(ev_cls, _ORDERED):
            raise PropertySkipped(f"{ev_cls.__name__}: observations are in time order, or "
                                  "there are no samples to reorder")
        return st.tuples(strategy(), st.integers(0, 2**32 - 1))

    props = [
        Property("range", "values in the kind's range, intervals within it, labels non-empty",
                 strategy, _check_range(factor), share=0.25),
        Property("determinism", "the same evidence gives the same result", strategy,
                 _check_determinism(factor), share=0.1),
        Property("sample order", "the value does not depend on the order of the samples",
                 ordered, _check_order(factor), share=0.1),
    ]
    if factor.factor_kind == "x_Q":
        sq = evidence if evidence is not None else solver_quality_evidence()
        props += [
            Property("x_Q(S, S) = 1", "a solver against itself is as good as itself",
                     lambda: sq, _check_identity(factor), share=0.1),
            Property("scale invariance", "scaling rewards and range together leaves x_Q",
                     lambda: st.tuples(sq, st.integers(-20, 20)), _check_scale(factor),
                     share=0.1),
        ]
    return props


def factor_suite(factor: Factor, *, reference: Sequence[str] = (),
                 evidence: st.SearchStrategy | None = None, examples: int | None = None
                 ) -> SuiteReport:
    """Run the contract properties of ``factor`` and the ``reference`` suites named
    (:data:`~famsec_core.testing.properties.references.REFERENCE_SUITES`)."""
    props = factor_properties(factor, evidence) + reference_properties(factor, reference)
    return run_suite(component_name(factor), "factor properties", props, examples)


def check_factor_properties(factor: Factor, *, reference: Sequence[str] = (),
                            evidence: st.SearchStrategy | None = None,
                            examples: int | None = None) -> SuiteReport:
    """:func:`factor_suite`, raising ConformanceError naming each failed property."""
    report = factor_suite(factor, reference=reference, evidence=evidence, examples=examples)
    report.raise_if_failed()
    return report

