"""The five-factor walk-through in examples/ runs and gives a complete, lossless report."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

from famsec_core import FACTOR_KINDS, SelfConfidenceReport

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "five_factor_report.py"


def test_five_factor_report(tmp_path: Path, capsys) -> None:
    spec = importlib.util.spec_from_file_location("five_factor_report", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = tmp_path / "report.json"
    history = tmp_path / "history.db"
    assert module.main(["--json", str(out), "--history", str(history)]) == 0
    report = SelfConfidenceReport.from_json(json.loads(out.read_text()))
    assert tuple(f.kind for f in report.factors) == ("x_I", "x_M", "x_Q", "x_O", "x_P")
    assert set(FACTOR_KINDS) == {f.kind for f in report.factors}
    assert all(f.in_range for f in report.factors)
    assert report["x_I"].inputs["top"] == "cautious"
    assert report["x_P"].inputs["used"] >= 4 and report["x_P"].label != "no information"
    assert report["x_M"].inputs["window"] > 100
    table = capsys.readouterr().out
    assert all(kind in table for kind in FACTOR_KINDS)
    # a second run reuses the history file without appending to it again
    assert module.main(["--json", str(out), "--history", str(history)]) == 0
    again = SelfConfidenceReport.from_json(json.loads(out.read_text()))
    assert again == report
