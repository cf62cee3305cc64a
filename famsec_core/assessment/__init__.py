"""Assessments: one declared, task-agnostic factor pipeline, from Python or a TOML file.

An :class:`Assessment` declares the task, the candidates, the trusted reference, which
implementation computes each factor kind, the evidence for x_M, x_P and x_I, an optional
sweep, episodes and seed. :meth:`Assessment.plan` checks every input and builds every
component before any episode; :meth:`Assessment.run` then simulates and assesses, and
returns one result with a report per candidate, the trusted run and the reward range they
share; with ``adaptive=AdaptiveEpisodes(target)`` it simulates in batches until every x_Q
interval is narrow enough. :func:`load` reads the same declaration from a TOML file.
"""

from __future__ import annotations

from .adaptive import AdaptiveEpisodes, AdaptiveOutcome, BatchCheck, XQPrecision
from .declaration import (
    AXIS_TARGETS,
    Assessment,
    Candidate,
    Command,
    ComponentChoice,
    EvidenceSource,
    FactorChoice,
    HistoryFile,
    ObservationsFile,
    ObservedEpisodesFile,
    SimulatedField,
    SimulatedTrusted,
    SurrogateTrusted,
    Sweep,
    SweepPoint,
    Trusted,
)
from .toml_reader import SCHEMA_VERSION, AssessmentFileError, load, loads
from .toml_writer import dumps

__all__ = [
    "Assessment", "ComponentChoice", "Candidate", "SimulatedTrusted", "SurrogateTrusted",
    "Trusted", "FactorChoice", "ObservationsFile", "ObservedEpisodesFile", "SimulatedField",
    "HistoryFile", "Command",
    "EvidenceSource", "Sweep", "SweepPoint", "AXIS_TARGETS",
    "SCHEMA_VERSION", "AssessmentFileError", "load", "loads", "dumps",
    "AdaptiveEpisodes", "AdaptiveOutcome", "BatchCheck", "XQPrecision",
]
