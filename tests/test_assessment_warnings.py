"""Every flag of an assessment's factors shows in its table, HTML report and JSON: here the
x_Q factor's non-Gaussian flag, with both forms' values."""

from __future__ import annotations

import json

import numpy as np

import famsec_core as fc
from famsec_core import RewardDistribution, RewardRange, SolverQualityEvidence
from famsec_core.assessment.result import AssessmentResult, CandidateResult
from famsec_core.reports import assessment_page
from famsec_core.values import SelfConfidenceReport


def _catastrophe(caught: int, n: int = 400) -> RewardDistribution:
    exits = np.resize(np.array([1700.0, 1600.0, 1600.0, 1500.0]), n - caught)
    return RewardDistribution.from_samples([*exits.tolist(), *([-2400.0] * caught)])


def test_the_non_gaussian_flag_shows_in_the_table_the_page_and_the_json() -> None:
    run = _catastrophe(20)
    xq = fc.create("factor", "x_Q", resamples=50).assess(
        SolverQualityEvidence(run, _catastrophe(0), RewardRange(-2400.0, 1700.0)))
    assert xq.has_flag("non-gaussian")
    report = SelfConfidenceReport({"name": "t"}, {"name": "s"}, (xq,))
    result = AssessmentResult("flags", (CandidateResult("risky <b>", "", report, run),), (),
                              RewardRange(-2400.0, 1700.0))
    (message,) = [f.message for f in xq.flags if f.code == "non-gaussian"]
    assert "0.595" in message and "0.912" in message
    assert f"warning: risky <b>: x_Q: {message}" in result.table()
    page = assessment_page(result)
    assert "<h2>Warnings</h2>" in page and "0.595" in page and "0.912" in page
    assert "risky &lt;b&gt;" in page
    data = json.loads(result.dumps())
    flags = data["candidates"][0]["report"]["factors"][0]["flags"]
    assert {"code": "non-gaussian", "message": message} in flags
    assert AssessmentResult.from_json(data)["risky <b>"]["x_Q"].has_flag("non-gaussian")


def test_famsec_factor_prints_each_flag_as_a_warning(capsys) -> None:  # type: ignore[no-untyped-def]
    from pathlib import Path

    from famsec_core.cli import main

    examples = Path(__file__).resolve().parents[1] / "plugins" / "solver-quality" / "examples"
    assert main(["factor", "x_Q", "--trusted", str(examples / "trusted.csv"),
                 "--candidate", str(examples / "candidate.csv")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("x_Q (solver-quality) = 0.6842")
    assert lines[1] == ("warning: the rewards are not Gaussian enough for x_Q's Gaussian form: "
                        "it gives 0.684, the empirical form 0.278 (they differ by 0.406 > 0.1)")
