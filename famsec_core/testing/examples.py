"""Example evidence of each built-in evidence class: a factor checked without hand-made inputs.

:func:`example_cases` gives named cases (:class:`EvidenceCase`), edge cases included;
:func:`example_evidence` the same evidence without the names. Both are deterministic for
a seed.

The x_O cases carry per-episode records whose ``outcome`` labels are
:data:`EXAMPLE_OUTCOMES` (a reward of +2000 or more ``"goal"``, of -2000 or less
``"caught"``, anything else ``"timeout"``; the small-scale cases label positive rewards
``"goal"``), so a factor that reads outcome labels (``outcomes.outcome_counts()``) is
exercised as well as one that reads the rewards. One case, ``"unlabelled"``, has rewards
only, as ``famsec factor x_O --samples FILE`` gives: a factor that needs labels refuses
it with an :class:`~famsec_core.errors.EvidenceError`.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import attrs
import numpy as np

from ..evidence import (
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
from ..values import EpisodeRecord, RewardDistribution, RewardRange

__all__ = ["EXAMPLE_OUTCOMES", "EvidenceCase", "ChainModel", "example_cases",
           "example_evidence", "labelled_outcomes"]

#: The outcome labels of the x_O example episodes.
EXAMPLE_OUTCOMES = ("goal", "caught", "timeout")


@attrs.frozen
class EvidenceCase:
    """One example: what situation it is (``name``) and the evidence."""

    name: str
    evidence: Evidence


class ChainModel:
    """A three-state transition model (rows of ``P``), the model of the x_M examples."""

    P = np.array([[0.6, 0.3, 0.1], [0.2, 0.5, 0.3], [0.1, 0.2, 0.7]])

    def next_state_distribution(self, state: Hashable, action: int
                                ) -> tuple[Sequence[Hashable], np.ndarray]:
        return (0, 1, 2), self.P[int(state)]  # type: ignore[call-overload]


def _label(reward: float, scale: float) -> str:
    if reward >= scale:
        return "goal"
    if reward <= -scale:
        return "caught"
    return "timeout"


def labelled_outcomes(rewards: Sequence[float] | np.ndarray, labels: Sequence[str] | None = None,
                      *, scale: float = 2000.0) -> RewardDistribution:
    """A RewardDistribution of ``rewards`` with one EpisodeRecord per reward.

    ``labels`` gives each episode's outcome; without it a reward of ``scale`` or more is
    ``"goal"``, of ``-scale`` or less ``"caught"``, else ``"timeout"``.
    """
    values = np.asarray(rewards, dtype=float).ravel()
    names = list(labels) if labels is not None else [_label(float(r), scale) for r in values]
    if len(names) != values.size:
        raise ValueError(f"{len(names)} labels for {values.size} rewards")
    episodes = [EpisodeRecord(i, float(r), float(r), 1, str(o))
                for i, (r, o) in enumerate(zip(values, names, strict=True))]
    return RewardDistribution.from_samples(values, episodes=episodes)


def _solver_quality(rng: np.random.Generator) -> list[EvidenceCase]:
    a = RewardDistribution.from_samples(rng.normal(0.0, 1.0, 100))
    b = RewardDistribution.from_samples(rng.normal(0.5, 2.0, 120))
    point = RewardDistribution.from_samples([1.0] * 20)
    bimodal = RewardDistribution.from_samples(
        np.where(rng.random(200) < 0.7, 2000.0, -2000.0) - rng.integers(0, 30, 200) * 100.0)
    far = RewardDistribution.from_samples(rng.normal(-1500.0, 50.0, 80))
    return [
        EvidenceCase("overlapping", SolverQualityEvidence(a, b, RewardRange.spanning(a, b))),
        EvidenceCase("identical", SolverQualityEvidence(a, a, RewardRange.spanning(a))),
        EvidenceCase("identical point masses",
                     SolverQualityEvidence(point, point, RewardRange(0.0, 2.0))),
        EvidenceCase("point mass against a spread",
                     SolverQualityEvidence(point, a, RewardRange.spanning(point, a))),
        EvidenceCase("far below a bimodal trusted solver",
                     SolverQualityEvidence(far, bimodal, RewardRange.spanning(far, bimodal))),
        EvidenceCase("bimodal above the trusted solver",
                     SolverQualityEvidence(bimodal, far, RewardRange.spanning(far, bimodal))),
    ]


def _outcomes(rng: np.random.Generator) -> list[EvidenceCase]:
    mixed = rng.normal(2.0, 5.0, 150)
    bimodal = (np.where(rng.random(250) < 0.6, 2000.0, -2000.0)
               - 100.0 * rng.integers(0, 20, 250))
    escort = np.concatenate([np.full(40, 1500.0), np.full(25, -2300.0), np.full(15, -1000.0)])
    small = {"goal": 1.0, "caught": -1.0}
    return [
        EvidenceCase("mixed", OutcomeEvidence(labelled_outcomes(
            mixed, ["goal" if r > 0 else "timeout" for r in mixed]))),
        EvidenceCase("all favourable", OutcomeEvidence(labelled_outcomes([10.0], ["goal"]))),
        EvidenceCase("all unfavourable",
                     OutcomeEvidence(labelled_outcomes([-10.0], ["caught"]))),
        EvidenceCase("two outcomes", OutcomeEvidence(labelled_outcomes(
            [-5.0, 25.0], ["caught", "goal"]))),
        EvidenceCase("ties at zero", OutcomeEvidence(labelled_outcomes(
            [0.0, 0.0], ["timeout", "timeout"]))),
        EvidenceCase("bimodal, every label", OutcomeEvidence(labelled_outcomes(bimodal))),
        EvidenceCase("goal without a top reward", OutcomeEvidence(labelled_outcomes(
            escort, ["goal"] * 40 + ["caught"] * 25 + ["timeout"] * 15))),
        EvidenceCase("labels of a coin", OutcomeEvidence(labelled_outcomes(
            list(small.values()) * 3, list(small) * 3))),
        EvidenceCase("unlabelled", OutcomeEvidence(RewardDistribution.from_samples(
            rng.normal(-1.0, 3.0, 60)))),
    ]


def _transitions(rng: np.random.Generator) -> list[EvidenceCase]:
    model = ChainModel()
    good, bad = [], []
    s = 0
    for _ in range(60):
        s2 = int(rng.choice(3, p=model.P[s]))
        good.append(Transition(s, 0, s2))
        bad.append(Transition(s, 0, (s + 2) % 3))
        s = s2
    return [EvidenceCase("drawn from the model", TransitionEvidence(good, model)),
            EvidenceCase("drawn from another model", TransitionEvidence(bad, model)),
            EvidenceCase("one observation", TransitionEvidence(good[:1], model))]


def _gaussian(rng: np.random.Generator) -> list[EvidenceCase]:
    mu = rng.normal(0.0, 3.0, 50)
    sd = rng.uniform(0.5, 2.0, 50)
    return [EvidenceCase("drawn from the predictions",
                         GaussianPredictionEvidence(mu + sd * rng.normal(size=50), mu, sd)),
            EvidenceCase("five sigmas off", GaussianPredictionEvidence(mu + 5 * sd, mu, sd))]


def _history(rng: np.random.Generator) -> list[EvidenceCase]:
    names = ("p_trans", "n_nodes")
    records = [HistoryRecord(names, [pt, 13.0], {"kind": "solver", "name": "mcts"},
                             rng.normal(100.0 * (pt - 0.5), 50.0, 30), time=float(i))
               for i, pt in enumerate(np.linspace(0.1, 0.9, 9))]
    return [EvidenceCase("similar past tasks", HistoryEvidence(records, names, [0.45, 13.0])),
            EvidenceCase("no similar task", HistoryEvidence(records, names, [0.95, 45.0])),
            EvidenceCase("empty history", HistoryEvidence((), names, [0.5, 13.0]))]


def _interpretations(rng: np.random.Generator) -> list[EvidenceCase]:
    profiles = ("aggressive", "cautious")
    return [EvidenceCase(what, InterpretationEvidence(Interpretation(c, profiles, p, known=k)))
            for what, c, p, k in (
                ("sharp", "race to the exit", [0.95, 0.05], True),
                ("ambiguous", "get there somehow", [0.5, 0.5], True),
                ("unknown command", "xyzzy plugh", [0.5, 0.5], False))]


def _observations(rng: np.random.Generator) -> list[EvidenceCase]:
    from .observation_examples import observation_cases

    return [EvidenceCase(name, ev) for name, ev in observation_cases(rng)]


_BUILDERS = {
    SolverQualityEvidence: _solver_quality,
    OutcomeEvidence: _outcomes,
    TransitionEvidence: _transitions,
    GaussianPredictionEvidence: _gaussian,
    HistoryEvidence: _history,
    InterpretationEvidence: _interpretations,
    ObservationEvidence: _observations,
}


def example_cases(evidence_cls: type[Evidence], seed: int = 0) -> tuple[EvidenceCase, ...]:
    """Named example evidence of a built-in evidence class, edge cases included.

    x_Q: overlapping, identical, point-mass, and far-apart distributions (one bimodal);
    x_O: mixed, all-favourable, all-unfavourable, tied and bimodal outcomes, labelled (see
    the module docstring), and one unlabelled case; x_M: observations drawn from the model
    and from another one, a single observation, and Gaussian predictions, and observed
    episodes of a small sensor task (:mod:`.observation_examples`); x_P: a history of
    similar tasks, of dissimilar ones and an empty history; x_I: a sharp, an ambiguous and
    an unknown command. Raises TypeError for another class (pass evidence explicitly).
    """
    build = _BUILDERS.get(evidence_cls)
    if build is None:
        raise TypeError(f"no example evidence for {evidence_cls.__name__}; pass evidence= "
                        "explicitly")
    return tuple(build(np.random.default_rng(seed)))


def example_evidence(evidence_cls: type[Evidence], seed: int = 0) -> tuple[Evidence, ...]:
    """The evidence of :func:`example_cases` (a tuple of instances of ``evidence_cls``)."""
    return tuple(case.evidence for case in example_cases(evidence_cls, seed))
