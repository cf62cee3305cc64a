"""The example assessment files run, at a small size (the paper's shipped files are run by
plugins/paper/tests)."""

from __future__ import annotations

from pathlib import Path

import attrs
import pytest

from famsec_core.assessment import HistoryFile, load

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples" / "assessments")
                  .glob("*.toml"))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_an_example_file_runs_at_a_small_size(path: Path, tmp_path: Path) -> None:
    a = load(path)
    evidence = dict(a.evidence)
    if isinstance(evidence.get("x_P"), HistoryFile):  # record into a history of the test's
        evidence["x_P"] = attrs.evolve(evidence["x_P"], path=tmp_path / "past.db")
    small = attrs.evolve(a, episodes=3, evidence=evidence)
    result = small.run(progress=False, store=None)
    assert len(result.candidates) == sum(len(p.candidates) for p in small.plan().points)
    kinds = {r.kind for c in result.candidates for r in c.report.factors}
    assert {"x_Q", "x_O"} <= kinds
    assert set(evidence) <= kinds  # every declared evidence source gave its factor
