"""Evidence: what each factor kind consumes.

| kind | evidence class |
|---|---|
| x_Q | :class:`SolverQualityEvidence` (candidate and trusted distributions, reward range) |
| x_O | :class:`OutcomeEvidence` (the candidate's outcome distribution) |
| x_M | :class:`TransitionEvidence` (observed transitions, the agent's model) |
| x_M | :class:`GaussianPredictionEvidence` (observations, Gaussian predictions) |
| x_M | :class:`ObservationEvidence` (observed episodes, the agent's sensor model) |
| x_P | :class:`HistoryEvidence` (past records and the new task's features) |
| x_I | :class:`InterpretationEvidence` (a command and its :class:`Interpretation`) |
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

import attrs
import numpy as np

from .converters import item_tuple
from .errors import EvidenceError
from .observation_model import SensorObservationModel
from .observed_episodes import ObservedEpisodes
from .tabular import FactoredLayout
from .values import RewardDistribution, RewardRange, frozen_array

__all__ = [
    "EVIDENCE_BY_KIND",
    "Evidence",
    "SolverQualityEvidence",
    "OutcomeEvidence",
    "Transition",
    "TransitionModel",
    "TransitionEvidence",
    "GaussianPredictionEvidence",
    "HistoryRecord",
    "HistoryEvidence",
    "Interpretation",
    "InterpretationEvidence",
    "ObservationEvidence",
]

_arr_eq = attrs.cmp_using(eq=np.array_equal)


class Evidence:
    """Marker base class of all evidence types."""


@attrs.frozen
class SolverQualityEvidence(Evidence):
    """x_Q evidence: a candidate's and the trusted solver's distributions on one task."""

    candidate: RewardDistribution
    trusted: RewardDistribution
    reward_range: RewardRange


@attrs.frozen
class OutcomeEvidence(Evidence):
    """x_O evidence: the outcome (cumulative reward) samples of a policy."""

    outcomes: RewardDistribution

    def __attrs_post_init__(self) -> None:
        if self.outcomes.samples is None:
            raise EvidenceError("outcome assessment needs reward samples, not a summary")


@attrs.frozen
class Transition:
    """One observed transition ``(state, action, next_state)``."""

    state: Hashable
    action: int
    next_state: Hashable


@runtime_checkable
class TransitionModel(Protocol):
    """The agent's model: a discrete next-state distribution per (state, action)."""

    def next_state_distribution(self, state: Hashable, action: int
                                ) -> tuple[Sequence[Hashable], np.ndarray]:
        """(possible next states, their probabilities)."""
        ...


@attrs.frozen
class TransitionEvidence(Evidence):
    """x_M evidence: a window of observed transitions scored against a model."""

    observations: tuple[Transition, ...] = attrs.field(converter=item_tuple)
    model: TransitionModel

    def __attrs_post_init__(self) -> None:
        if not self.observations:
            raise EvidenceError("the observation window is empty; at least one transition "
                                "is needed")


@attrs.frozen
class GaussianPredictionEvidence(Evidence):
    """x_M evidence for continuous predictions: observed values and predicted N(mean, std)."""

    observed: np.ndarray = attrs.field(converter=frozen_array, eq=_arr_eq)
    mean: np.ndarray = attrs.field(converter=frozen_array, eq=_arr_eq)
    std: np.ndarray = attrs.field(converter=frozen_array, eq=_arr_eq)

    def __attrs_post_init__(self) -> None:
        n = self.observed.shape
        if n[0] == 0:
            raise EvidenceError("the observation window is empty")
        if self.mean.shape != n or self.std.shape != n:
            raise EvidenceError(f"observed {n}, mean {self.mean.shape} and std "
                                f"{self.std.shape} must have one shape")
        for name in ("observed", "mean", "std"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise EvidenceError(f"{name} holds a non-finite value")
        if np.any(self.std <= 0):
            raise EvidenceError("predicted std must be > 0")


def _check_features(names: tuple[str, ...], values: np.ndarray, what: str) -> None:
    if values.shape != (len(names),):
        raise EvidenceError(f"{what} has {len(names)} feature names for features of shape "
                            f"{values.shape}")
    if not np.all(np.isfinite(values)):
        raise EvidenceError(f"{what} has a non-finite feature value")


@attrs.frozen
class HistoryRecord:
    """One past run: task features, solver configuration, outcome samples, time."""

    feature_names: tuple[str, ...] = attrs.field(converter=item_tuple)
    features: np.ndarray = attrs.field(converter=frozen_array, eq=_arr_eq)
    solver: Mapping[str, Any]
    outcomes: np.ndarray = attrs.field(converter=frozen_array, eq=_arr_eq)
    time: float = 0.0
    task: Mapping[str, Any] = attrs.field(factory=dict)

    def __attrs_post_init__(self) -> None:
        _check_features(self.feature_names, self.features, "history record")
        if self.outcomes.size == 0:
            raise EvidenceError("a history record needs at least one outcome sample")
        if not np.all(np.isfinite(self.outcomes)):
            raise EvidenceError("history record outcomes must be finite numbers")


@attrs.frozen
class HistoryEvidence(Evidence):
    """x_P evidence: the history and the new task's named features."""

    history: tuple[HistoryRecord, ...] = attrs.field(converter=item_tuple)
    feature_names: tuple[str, ...] = attrs.field(converter=item_tuple)
    features: np.ndarray = attrs.field(converter=frozen_array, eq=_arr_eq)
    solver: Mapping[str, Any] | None = None

    def __attrs_post_init__(self) -> None:
        _check_features(self.feature_names, self.features, "the new task")


@attrs.frozen
class Interpretation:
    """An interpreter's reading of a command: a distribution over mission profiles.

    ``task_spec`` is the task configuration of the most probable profile; ``message``
    says, in words, what was understood.
    """

    command: str
    profiles: tuple[str, ...] = attrs.field(converter=item_tuple)
    probabilities: np.ndarray = attrs.field(converter=frozen_array, eq=_arr_eq)
    task_spec: Mapping[str, Any] = attrs.field(factory=dict)
    message: str = ""
    known: bool = True

    def __attrs_post_init__(self) -> None:
        p = self.probabilities
        if p.shape != (len(self.profiles),):
            raise EvidenceError(f"{len(self.profiles)} profiles for {p.shape} probabilities")
        if len(p) and (np.any(p < 0) or not math.isclose(float(p.sum()), 1.0, abs_tol=1e-6)):
            raise EvidenceError("profile probabilities must be >= 0 and sum to 1")


@attrs.frozen
class InterpretationEvidence(Evidence):
    """x_I evidence: the interpreter's output for one command."""

    interpretation: Interpretation




def _prior(value: Any) -> np.ndarray:
    return frozen_array(np.asarray(value, dtype=np.float64))


@attrs.frozen
class ObservationEvidence(Evidence):
    """x_M evidence of a partially observed task: observed episodes and the agent's model.

    The model is the task's :class:`~famsec_core.tabular.FactoredLayout` (the controlled
    part observed, the uncontrolled part hidden), its
    :class:`~famsec_core.observation_model.SensorObservationModel` over the hidden part,
    and the agent's ``prior``: either over the hidden part (``n_uncontrolled`` numbers,
    the belief at every episode's start) or over the task's states (``n_controlled *
    n_uncontrolled`` numbers, state ``(i, j)`` at ``i * n_uncontrolled + j``; an episode
    starting at the observed ``i`` begins from row ``i`` normalised). Construction checks
    the episodes against the model
    (:meth:`~famsec_core.observed_episodes.ObservedEpisodes.check_against`) and that
    every episode's start has prior mass on a hidden node that does not end it.
    """

    episodes: ObservedEpisodes
    layout: FactoredLayout
    sensors: SensorObservationModel
    prior: np.ndarray = attrs.field(converter=_prior, eq=_arr_eq)

    def __attrs_post_init__(self) -> None:
        lay, p = self.layout, self.prior
        n_c, n_u = lay.n_controlled, lay.n_uncontrolled
        if p.shape not in ((n_u,), (n_c * n_u,)):
            raise EvidenceError(f"the agent's prior has shape {p.shape}; expected ({n_u},) "
                                f"over the hidden part or ({n_c * n_u},) over the states")
        if not np.all(np.isfinite(p)) or np.any(p < 0) or abs(float(p.sum()) - 1) > 1e-6:
            raise EvidenceError("the agent's prior must hold finite probabilities >= 0 "
                                f"that sum to 1; they sum to {float(p.sum())!r}")
        self.episodes.check_against(lay, self.sensors)
        for i, ep in enumerate(self.episodes.episodes):
            u = int(ep.controlled[0])
            if not (self.start_prior(u) * ~lay.terminal[u]).sum() > 0:
                raise self.episodes.error(f"episodes[{i}].controlled[0]",
                                          f"the agent's prior gives the start {u} no hidden "
                                          "node that lets the episode go on",
                                          "a start the prior gives a chance to go on")

    def start_prior(self, u: int) -> np.ndarray:
        """The agent's prior over the hidden part at a start with controlled index ``u``
        (not yet restricted to the non-terminal nodes; may be all zeros)."""
        n_u = self.layout.n_uncontrolled
        if self.prior.shape == (n_u,):
            return self.prior
        row = self.prior[u * n_u:(u + 1) * n_u]
        total = float(row.sum())
        return row / total if total > 0 else row

    @classmethod
    def from_task(cls, task: Any, episodes: ObservedEpisodes) -> ObservationEvidence:
        """The evidence of ``episodes`` under ``task``'s model: its tabular export's
        ``factored`` layout and ``observation_model``, and its ``prior()`` over states
        (``agent_prior``; None: the ``initial_distribution``, else the fixed
        ``initial_state``)."""
        mdp = task.tabular()
        label = task.label() if hasattr(task, "label") else type(task).__name__
        model = mdp.observation_model if mdp is not None else None
        if mdp is None or mdp.factored is None or model is None:
            raise EvidenceError(f"{label} has no sensor observation model in its tabular "
                                "export; x_M on observations needs a partially observed "
                                "tabular task (e.g. vip-escort-sensors)")
        return cls(episodes, mdp.factored, model, mdp.prior())


#: Factor kind -> the evidence classes defined for it (a factor's ``evidence`` is one of
#: these, or a subclass).
EVIDENCE_BY_KIND: Mapping[str, tuple[type[Evidence], ...]] = {
    "x_I": (InterpretationEvidence,),
    "x_M": (TransitionEvidence, GaussianPredictionEvidence,
            ObservationEvidence),
    "x_Q": (SolverQualityEvidence,),
    "x_O": (OutcomeEvidence,),
    "x_P": (HistoryEvidence,),
}
