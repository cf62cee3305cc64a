"""famsec factor x_P: past performance from a SQLite history of similar tasks.

- :class:`HistoryStore`: the append-only SQLite history (WAL mode, schema-versioned),
  also the engine's ``RunSink``: ``simulate(..., sink=store)`` appends every run;
- :class:`SimilarityWeightedFactor` (``similarity-weighted``, the x_P default): the
  UPM/LPM outcome assessment of past outcomes weighted by task similarity.
"""

from .factor import (
    KERNELS,
    NO_INFORMATION,
    SOLVER_MATCH,
    SimilarityWeightedFactor,
    kernel_weights,
    parse_scales,
)
from .store import APPLICATION_ID, SCHEMA_VERSION, HistoryStore, canonical_json

__all__ = [
    "HistoryStore", "SCHEMA_VERSION", "APPLICATION_ID", "canonical_json",
    "SimilarityWeightedFactor", "KERNELS", "SOLVER_MATCH", "NO_INFORMATION",
    "kernel_weights", "parse_scales",
]
