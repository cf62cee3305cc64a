"""Hypothesis strategies for the evidence of every factor kind.

:func:`evidence_for` gives the strategy for an evidence class (the built-in ones and
their subclasses' bases); :data:`~famsec_core.evidence.EVIDENCE_BY_KIND` maps a factor
kind to its classes. Transition models are :class:`TableModel` values: random rows over a
few states, with ties among the probabilities.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence

import attrs
import numpy as np
from hypothesis import strategies as st

from ...evidence import (
    Evidence,
    GaussianPredictionEvidence,
    HistoryEvidence,
    HistoryRecord,
    Interpretation,
    InterpretationEvidence,
    ObservationEvidence,
    OutcomeEvidence,
    SolverQualityEvidence,
    Transition,
    TransitionEvidence,
)
from ...evidence_minimums import MIN_SAMPLES
from ...values import RewardDistribution, RewardRange
from ..examples import EXAMPLE_OUTCOMES
from .rewards import reward_distributions

__all__ = [
    "TableModel",
    "reward_range_for",
    "solver_quality_evidence",
    "outcome_evidence",
    "transition_evidence",
    "gaussian_prediction_evidence",
    "history_evidence",
    "interpretation_evidence",
    "observation_evidence",
    "evidence_for",
]


@attrs.frozen(eq=False)
class TableModel:
    """A transition model over states ``0 .. n-1`` (one action): ``P[s]`` is the row of s."""

    P: np.ndarray

    def next_state_distribution(self, state: Hashable, action: int
                                ) -> tuple[Sequence[Hashable], np.ndarray]:
        return tuple(range(self.P.shape[1])), self.P[int(state)]  # type: ignore[call-overload]


def reward_range_for(*distributions: RewardDistribution, widen: float = 1.0) -> RewardRange:
    """The samples' min and max, widened by ``widen`` (>= 1) around their centre; a
    range of width 1 (times the magnitude) when every sample is equal."""
    allv = np.concatenate([d.samples for d in distributions if d.samples is not None])
    lo, hi = float(allv.min()), float(allv.max())
    if hi <= lo:
        half = max(abs(lo), 1.0) * 0.5
        return RewardRange(lo - half, hi + half, source="strategy")
    mid, half = (lo + hi) / 2, (hi - lo) / 2 * widen
    return RewardRange(min(lo, mid - half), max(hi, mid + half), source="strategy")


@st.composite
def solver_quality_evidence(draw: st.DrawFn, *, max_size: int = 120) -> SolverQualityEvidence:
    """A candidate and a trusted distribution at one scale, each of at least
    :data:`~famsec_core.evidence_minimums.MIN_SAMPLES` samples (x_Q refuses fewer), and a
    range spanning both."""
    scale = draw(st.sampled_from([1e-6, 1.0, 1e3, 1e8]))
    candidate = draw(reward_distributions(min_size=MIN_SAMPLES, max_size=max_size,
                                          scales=[scale]))
    trusted = draw(reward_distributions(min_size=MIN_SAMPLES, max_size=max_size,
                                        scales=[scale]))
    widen = draw(st.sampled_from([1.0, 1.5, 10.0]))
    return SolverQualityEvidence(candidate, trusted, reward_range_for(candidate, trusted,
                                                                      widen=widen))


def outcome_evidence(*, labels: Sequence[str] | None = EXAMPLE_OUTCOMES,
                     max_size: int = 200) -> st.SearchStrategy[OutcomeEvidence]:
    """Outcome samples; with ``labels`` (default :data:`EXAMPLE_OUTCOMES`) each episode is
    labelled with one of them."""
    return reward_distributions(max_size=max_size, labels=labels).map(OutcomeEvidence)


@st.composite
def transition_evidence(draw: st.DrawFn, *, max_size: int = 150) -> TransitionEvidence:
    """Observations of a random :class:`TableModel`, drawn from it or from another model."""
    n = draw(st.integers(2, 5))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, 4, size=(n, n)).astype(float) + (rng.random((n, n)) < 0.2)
    rows[rows.sum(axis=1) == 0, 0] = 1.0
    model = TableModel(rows / rows.sum(axis=1, keepdims=True))
    world = model.P if draw(st.booleans()) else rng.dirichlet(np.ones(n), size=n)
    size = draw(st.integers(1, max_size))
    obs, s = [], 0
    for _ in range(size):
        s2 = int(rng.choice(n, p=world[s]))
        obs.append(Transition(s, 0, s2))
        s = s2
    return TransitionEvidence(obs, model)


@st.composite
def gaussian_prediction_evidence(draw: st.DrawFn, *, max_size: int = 150
                                 ) -> GaussianPredictionEvidence:
    """Observed values and their predicted N(mean, std), calibrated or shifted and scaled."""
    n = draw(st.integers(1, max_size))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    scale = draw(st.sampled_from([1e-6, 1.0, 1e6]))
    mean = rng.normal(0.0, 3.0, n) * scale
    std = rng.uniform(0.1, 2.0, n) * scale
    shift = draw(st.sampled_from([0.0, 0.5, 3.0]))
    spread = draw(st.sampled_from([1.0, 0.3, 3.0]))
    observed = mean + std * (shift + spread * rng.standard_normal(n))
    return GaussianPredictionEvidence(observed, mean, std)


@st.composite
def history_evidence(draw: st.DrawFn, *, max_records: int = 25) -> HistoryEvidence:
    """A history of runs on tasks with two features, and a new task's features."""
    names = ("a", "b")
    k = draw(st.integers(0, max_records))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    solver = {"kind": "solver", "name": "toy", "version": "1", "params": {}}
    records = [HistoryRecord(names, rng.uniform(0, 1, 2), solver,
                             rng.normal(rng.normal(0, 50), 20, int(rng.integers(1, 30))),
                             time=float(i)) for i in range(k)]
    point = rng.uniform(-0.5, 1.5, 2)
    return HistoryEvidence(records, names, point)


@st.composite
def interpretation_evidence(draw: st.DrawFn) -> InterpretationEvidence:
    """A command's interpretation over 1 to 5 profiles, sharp, flat or unknown."""
    k = draw(st.integers(1, 5))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    concentration = draw(st.sampled_from([0.1, 1.0, 100.0]))
    p = rng.dirichlet(np.full(k, concentration))
    p = p / p.sum()
    known = draw(st.booleans())
    profiles = tuple(f"profile-{i}" for i in range(k))
    command = draw(st.text(min_size=1, max_size=30))
    return InterpretationEvidence(Interpretation(command, profiles, p, known=known))


@st.composite
def observation_evidence(draw: st.DrawFn, *, max_steps: int = 120) -> ObservationEvidence:
    """Observed episodes of the kit's small sensor task
    (:mod:`famsec_core.testing.observation_examples`): one to four sensors, the model's
    and the world's tp and fp drawn independently (equal half the time)."""
    from ..observation_examples import N_HIDDEN, observation_evidence_of

    sensors = draw(st.lists(st.integers(0, N_HIDDEN - 1), min_size=1, max_size=N_HIDDEN,
                            unique=True))
    tp, fp = draw(st.floats(0.05, 0.95)), draw(st.floats(0.05, 0.95))
    same = draw(st.booleans())
    world_tp = tp if same else draw(st.floats(0.0, 1.0))
    world_fp = fp if same else draw(st.floats(0.0, 1.0))
    return observation_evidence_of(sensors, tp, fp, world_tp, world_fp,
                                   draw(st.integers(1, max_steps)),
                                   draw(st.integers(0, 2**31 - 1)))


_STRATEGIES: dict[type[Evidence], Callable[[], st.SearchStrategy]] = {
    SolverQualityEvidence: solver_quality_evidence,
    OutcomeEvidence: outcome_evidence,
    TransitionEvidence: transition_evidence,
    GaussianPredictionEvidence: gaussian_prediction_evidence,
    HistoryEvidence: history_evidence,
    InterpretationEvidence: interpretation_evidence,
    ObservationEvidence: observation_evidence,
}


def evidence_for(evidence_cls: type[Evidence]) -> st.SearchStrategy:
    """The strategy for ``evidence_cls`` (a built-in evidence class); TypeError otherwise."""
    make = _STRATEGIES.get(evidence_cls)
    if make is None:
        raise TypeError(f"no evidence strategy for {evidence_cls.__name__}; pass one "
                        "explicitly (evidence=...)")
    return make()
