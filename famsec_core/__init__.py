"""famsec_core: interfaces, data model, plugin system and engine of famsec.

Quick use::

    import famsec_core as fc
    task = fc.create("task", "vip-escort", network="original", p_trans=0.8)
    solver = fc.create("solver", "value-iteration")
    xq = fc.create("factor", "x_Q")            # a kind picks its default implementation
"""

from __future__ import annotations

from typing import Any, Literal, overload

from .compat import PLUGIN_API_VERSION
from .components import (
    COMPONENT_KINDS,
    Component,
    Factor,
    Features,
    Interpreter,
    Policy,
    Solver,
    Surrogate,
    SurrogatePrediction,
    Task,
    observability_refusal,
    require_support,
    support_refusal,
)
from .engine import RunSink, episode_seeds, run_episode, simulate, simulation_key
from .errors import (
    ConformanceError,
    DuplicateComponentError,
    EvidenceError,
    FamsecError,
    ParameterError,
    PluginError,
    StoreError,
    UnknownComponentError,
    UnsupportedTaskError,
    WorkerLostError,
    WorkerStartError,
)
from .evidence import (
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
    TransitionModel,
)
from .extras import MissingExtraError, has_extra, require_extra
from .history import HistoryStore
from .hookspecs import hookimpl
from .observed_episodes import ObservedEpisodes
from .params import Param, ParamSpec
from .plugins import get_registry, load_registry, reset_registry
from .recorder import Recorder
from .registry import Registrar, Registry
from .seeding import EpisodeSeeds
from .store import ResultStore, StoreWarning
from .surprise import SurpriseModel, SurpriseParts
from .tabular import TabularMDP
from .tabular_model import TabularTransitionModel
from .values import (
    FACTOR_KINDS,
    EpisodeRecord,
    EpisodeStart,
    EpisodeTable,
    FactorResult,
    Flag,
    Interval,
    RewardDistribution,
    RewardRange,
    SelfConfidenceReport,
    SurrogateEstimate,
    VerbalScale,
)


def _version() -> str:
    from importlib import metadata

    try:
        return metadata.version("famsec")
    except metadata.PackageNotFoundError:  # run from a source tree that is not installed
        return "0+unknown"


#: The installed famsec's version (``0+unknown`` in a source tree that is not installed).
__version__ = _version()

__all__ = [
    "COMPONENT_KINDS", "FACTOR_KINDS", "Component", "Task", "Policy", "Solver", "Surrogate",
    "SurrogatePrediction", "Factor", "Interpreter", "Recorder", "Features", "TabularMDP",
    "Param", "ParamSpec", "RewardRange", "RewardDistribution", "EpisodeRecord", "EpisodeStart",
    "EpisodeTable",
    "Interval",
    "VerbalScale", "Flag", "FactorResult", "SelfConfidenceReport", "SurrogateEstimate",
    "Evidence", "SolverQualityEvidence", "OutcomeEvidence", "Transition", "TransitionModel",
    "TransitionEvidence", "TabularTransitionModel", "SurpriseParts", "SurpriseModel",
    "GaussianPredictionEvidence", "HistoryRecord", "HistoryEvidence",
    "Interpretation", "InterpretationEvidence", "ObservationEvidence", "ObservedEpisodes",
    "FamsecError", "ParameterError", "EvidenceError", "UnknownComponentError",
    "DuplicateComponentError", "PluginError", "StoreError", "ConformanceError",
    "UnsupportedTaskError", "WorkerLostError", "WorkerStartError", "require_support",
    "support_refusal", "observability_refusal",
    "hookimpl", "Registry", "Registrar", "get_registry", "load_registry", "reset_registry",
    "create",
    "simulate", "run_episode", "episode_seeds", "simulation_key", "RunSink", "EpisodeSeeds",
    "ResultStore", "StoreWarning", "HistoryStore",
    "MissingExtraError", "has_extra", "require_extra", "PLUGIN_API_VERSION",
    "__version__",
]


@overload
def create(kind: Literal["task"], name: str, **params: Any) -> Task: ...
@overload
def create(kind: Literal["solver"], name: str, **params: Any) -> Solver: ...
@overload
def create(kind: Literal["surrogate"], name: str, **params: Any) -> Surrogate: ...
@overload
def create(kind: Literal["factor"], name: str, **params: Any) -> Factor: ...
@overload
def create(kind: Literal["interpreter"], name: str, **params: Any) -> Interpreter: ...
@overload
def create(kind: Literal["recorder"], name: str, **params: Any) -> Recorder: ...
@overload
def create(kind: str, name: str, **params: Any) -> Any: ...


def create(kind: str, name: str, **params: Any) -> Any:
    """Instantiate an installed component by kind and name (factors also by kind); typed
    by kind (``create("task", ...)`` is a :class:`Task`)."""
    return get_registry().create(kind, name, **params)
