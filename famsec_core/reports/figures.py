"""Figures as inline SVG: no plotting library, nothing to fetch, readable in any browser."""

from __future__ import annotations

import math
from collections.abc import Sequence

import attrs

from .page import escape

__all__ = ["IntervalRow", "IntervalPanel", "interval_chart"]


@attrs.frozen
class IntervalRow:
    """One labelled point estimate with an optional interval."""

    label: str
    value: float
    low: float | None = None
    high: float | None = None


@attrs.frozen
class IntervalPanel:
    """A panel: a factor's values on its own axis, with a reference line (e.g. x_Q = 1)."""

    title: str
    axis: tuple[float, float]
    reference: float | None
    rows: Sequence[IntervalRow]


_ROW, _TOP, _LABEL, _WIDTH, _GAP = 26, 34, 180, 300, 40


def _ticks(lo: float, hi: float) -> list[float]:
    step = (hi - lo) / 4
    return [lo + i * step for i in range(5)]


def interval_chart(panels: Sequence[IntervalPanel], *, title: str = "") -> str:
    """Panels side by side, one row per label: a dot at the value, a bar over the interval."""
    n_rows = max((len(p.rows) for p in panels), default=0)
    height = _TOP + n_rows * _ROW + 40
    width = _LABEL + len(panels) * (_WIDTH + _GAP)
    out = [f"<svg xmlns='http://www.w3.org/2000/svg' role='img' class='famsec-figure' "
           f"width='{width}' height='{height}' viewBox='0 0 {width} {height}' "
           f"font-family='system-ui,sans-serif' font-size='12'>",
           f"<title>{escape(title or ', '.join(p.title for p in panels))}</title>"]
    labels = [r.label for r in panels[0].rows] if panels else []
    for i, label in enumerate(labels):
        y = _TOP + i * _ROW + _ROW / 2
        out.append(f"<text x='{_LABEL - 8}' y='{y + 4:.1f}' text-anchor='end'>"
                   f"{escape(label)}</text>")
    for k, panel in enumerate(panels):
        x0 = _LABEL + k * (_WIDTH + _GAP)
        lo, hi = panel.axis

        def sx(v: float, x0: float = x0, lo: float = lo, hi: float = hi) -> float:
            v = min(max(v, lo), hi)
            return x0 + (v - lo) / (hi - lo) * _WIDTH

        bottom = _TOP + n_rows * _ROW
        out.append(f"<text x='{x0 + _WIDTH / 2}' y='18' text-anchor='middle' "
                   f"font-weight='600'>{escape(panel.title)}</text>")
        out.append(f"<rect x='{x0}' y='{_TOP}' width='{_WIDTH}' height='{n_rows * _ROW}' "
                   "fill='#fafafa' stroke='#ccc'/>")
        for t in _ticks(lo, hi):
            out.append(f"<line x1='{sx(t):.1f}' x2='{sx(t):.1f}' y1='{bottom}' "
                       f"y2='{bottom + 4}' stroke='#555'/>")
            out.append(f"<text x='{sx(t):.1f}' y='{bottom + 16}' text-anchor='middle'>"
                       f"{t:g}</text>")
        if panel.reference is not None:
            out.append(f"<line x1='{sx(panel.reference):.1f}' x2='{sx(panel.reference):.1f}' "
                       f"y1='{_TOP}' y2='{bottom}' stroke='#888' stroke-dasharray='4 3'/>")
        for i, row in enumerate(panel.rows):
            y = _TOP + i * _ROW + _ROW / 2
            if row.low is not None and row.high is not None and all(
                    map(math.isfinite, (row.low, row.high))):
                out.append(f"<line x1='{sx(row.low):.1f}' x2='{sx(row.high):.1f}' y1='{y}' "
                           f"y2='{y}' stroke='#1f77b4' stroke-width='3' "
                           "stroke-linecap='round' opacity='0.6'/>")
            if math.isfinite(row.value):
                out.append(f"<circle cx='{sx(row.value):.1f}' cy='{y}' r='5' fill='#1f77b4'>"
                           f"<title>{escape(row.label)}: {row.value:.3f}</title></circle>")
    out.append("</svg>")
    return "".join(out)
