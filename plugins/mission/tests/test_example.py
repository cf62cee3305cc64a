"""examples/five_factor_report.py runs on the library and reports all five factors."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

from famsec_core import FACTOR_KINDS, SelfConfidenceReport

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "five_factor_report.py"


def test_example_uses_the_library_and_reports_five_factors(tmp_path: Path, capsys) -> None:
    assert "Assessment(" in EXAMPLE.read_text(encoding="utf-8")
    spec = importlib.util.spec_from_file_location("five_factor_report_mission", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = tmp_path / "report.json"
    assert module.main(["--json", str(out), "--history", str(tmp_path / "h.db")]) == 0
    report = SelfConfidenceReport.from_json(json.loads(out.read_text()))
    assert tuple(f.kind for f in report.factors) == FACTOR_KINDS
    assert all(f.in_range for f in report.factors)
    assert report["x_M"].inputs["source"].startswith("simulated: 2000 transitions")
    assert report["x_Q"].inputs["trusted_solver"]["name"] == "value-iteration"
    out_text = capsys.readouterr().out
    assert all(k in out_text for k in FACTOR_KINDS), out_text
