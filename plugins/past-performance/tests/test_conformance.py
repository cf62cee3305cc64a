"""The x_P factor passes the core's conformance checker; the docs table matches."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from famsec_past_performance import SimilarityWeightedFactor

from famsec_core import HistoryEvidence, HistoryRecord
from famsec_core.testing import check_factor

DOCS = Path(__file__).resolve().parents[3] / "docs" / "past-performance.md"
SOLVER = {"kind": "solver", "name": "s", "version": "1", "params": {}}


def test_conformance() -> None:
    check_factor(SimilarityWeightedFactor(resamples=50))
    rng = np.random.default_rng(2)
    history = [HistoryRecord(("p", "n"), (0.7 + 0.01 * i, 13.0), SOLVER,
                             rng.choice([2000.0, -2000.0], size=30), float(i), {"name": "t"})
               for i in range(5)]
    check_factor(SimilarityWeightedFactor(resamples=50), [
        HistoryEvidence(history, ("p", "n"), (0.72, 13.0), SOLVER),
        HistoryEvidence(history, ("p", "n"), (0.1, 99.0), SOLVER),   # no information
        HistoryEvidence((), ("p", "n"), (0.72, 13.0), None),
    ])


def test_docs_parameter_table_matches_the_declaration() -> None:
    docs = DOCS.read_text(encoding="utf-8")
    assert SimilarityWeightedFactor.params.markdown() in docs
