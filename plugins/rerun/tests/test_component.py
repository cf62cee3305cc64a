"""The recorder as a famsec component: registered as ``rerun``, conforming, documented."""

from __future__ import annotations

from pathlib import Path

from famsec_rerun import TraceRecorder

import famsec_core as fc
from famsec_core.testing import check_recorder

DOCS = Path(__file__).resolve().parents[3] / "docs" / "rerun.md"


def test_registered_as_the_rerun_recorder():
    entry = fc.get_registry().entry("recorder", "rerun")
    assert entry.component is TraceRecorder and entry.plugin == "rerun"


def test_conformance():
    check_recorder(TraceRecorder)
    check_recorder(TraceRecorder, params={"blueprint": False, "recording_name": "check"})


def test_created_from_the_registry(tmp_path):
    with fc.create("recorder", "rerun", path=tmp_path / "t.rrd", application_id="test") as rec:
        rec.log_text("notes", "hello")
    assert rec.application_id == "test" and rec.closed
    assert TraceRecorder.entities(tmp_path / "t.rrd") == ("/notes",)


def test_docs_list_every_parameter_as_declared():
    text = DOCS.read_text(encoding="utf-8")
    for row in TraceRecorder.params.markdown().splitlines()[2:]:
        assert row in text, f"docs/rerun.md lacks or misstates: {row}"
