"""famsec factor x_P: past performance from a history of similar tasks.

- :class:`SimilarityWeightedFactor` (``similarity-weighted``, the x_P default): the
  UPM/LPM outcome assessment of past outcomes weighted by task similarity.

The history itself is the core's :class:`famsec_core.HistoryStore` (an append-only
SQLite file, also the engine's ``RunSink``), whose ``evidence()`` gives this factor its
:class:`~famsec_core.HistoryEvidence`.
"""

from .factor import (
    KERNELS,
    NO_INFORMATION,
    SOLVER_MATCH,
    SimilarityWeightedFactor,
    kernel_weights,
    parse_scales,
)

__all__ = [
    "SimilarityWeightedFactor", "KERNELS", "SOLVER_MATCH", "NO_INFORMATION",
    "kernel_weights", "parse_scales",
]
