"""An assessment's HTML report, checked in a real headless browser."""

from __future__ import annotations

import re
import struct
import zlib
from pathlib import Path

import pytest

from famsec_core.assessment import Assessment, Candidate, ComponentChoice, SimulatedTrusted
from famsec_core.reports import assessment_page
from famsec_core.reports.browser import render


@pytest.fixture(scope="module")
def result():  # type: ignore[no-untyped-def]
    task = ComponentChoice("vip-escort", {"network": "original", "p_trans": 0.8})
    mcts = {"iterations": 60, "exploration": 2000.0}
    a = Assessment(task, (Candidate("depth 2", "mcts", {**mcts, "depth": 2}),
                          Candidate("depth 6 <b>", "mcts", {**mcts, "depth": 6})),
                   SimulatedTrusted("value-iteration", label="value iteration"),
                   episodes=10, seed=1, title="two depths & value iteration")
    return a.run(progress=False, store=None)


def _png_pixels(path: Path) -> tuple[int, int, bytes]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    chunks, pos = [], 8
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        if kind == b"IDAT":
            chunks.append(data[pos + 8:pos + 8 + length])
        pos += 12 + length
    return width, height, zlib.decompress(b"".join(chunks))


def test_the_page_is_self_contained_and_escapes_labels(result) -> None:  # type: ignore[no-untyped-def]
    page = assessment_page(result)
    assert "depth 6 &lt;b&gt;" in page and "<b>" not in page
    assert not re.search(r"(src|href)=['\"](https?:|//)", page)  # nothing fetched
    assert page.count("<circle") == 2 * 2  # x_Q and x_O of two candidates
    assert "two depths &amp; value iteration" in page


def test_the_report_loads_in_a_browser_with_its_figure(
        famsec_browser: str, result, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    page = tmp_path / "report.html"
    page.write_text(assessment_page(result), encoding="utf-8")
    shown = render(page, tmp_path / "report.png", browser=famsec_browser)
    assert "<svg" in shown.dom and "famsec-figure" in shown.dom
    assert shown.dom.count("<circle") == 4
    assert "Drill-down" in shown.dom and "value iteration" in shown.dom
    width, height, pixels = _png_pixels(shown.screenshot)
    assert (width, height) == (1280, 2000)
    assert len(set(pixels[:200_000])) > 10  # something was drawn, not a blank page
