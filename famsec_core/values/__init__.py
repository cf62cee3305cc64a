"""Frozen value objects that flow between famsec's layers.

Everything here is immutable (``attrs`` frozen classes, read-only numpy arrays) and
serialises to plain JSON, so results can be stored, compared and reloaded. One module per
concept; every public name is re-exported here (``from famsec_core.values import X``).
"""

from __future__ import annotations

from .distribution import RewardDistribution, std_text
from .episode import EpisodeRecord, EpisodeStart
from .episode_table import EpisodeRecords, EpisodeTable, EpisodeTableBuilder, as_column
from .factor_kinds import FACTOR_KINDS, FACTOR_RANGES, FactorRange
from .factor_result import FactorResult
from .flag import NOT_UNDERSTOOD, OUT_OF_DOMAIN, TOO_LITTLE_EVIDENCE, Flag
from .frozen import FrozenMapping, frozen_array
from .interval import Interval
from .jsonable import to_jsonable
from .report import SelfConfidenceReport
from .reward_range import RewardRange
from .surrogate_estimate import SurrogateEstimate
from .verbal_scale import VerbalScale

__all__ = [
    "FACTOR_KINDS",
    "FACTOR_RANGES",
    "FactorRange",
    "FrozenMapping",
    "RewardRange",
    "Interval",
    "EpisodeRecord",
    "EpisodeStart",
    "EpisodeTable",
    "EpisodeTableBuilder",
    "EpisodeRecords",
    "as_column",
    "RewardDistribution",
    "std_text",
    "SurrogateEstimate",
    "VerbalScale",
    "Flag",
    "OUT_OF_DOMAIN",
    "TOO_LITTLE_EVIDENCE",
    "NOT_UNDERSTOOD",
    "FactorResult",
    "SelfConfidenceReport",
    "frozen_array",
    "to_jsonable",
]
