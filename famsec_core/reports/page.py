"""Self-contained HTML pages: one style, verdict badges, tables, embedded images.

Every famsec HTML report (an assessment's, the paper reproduction's) is built from these
pieces, so they share one look and need no file beside them: images are embedded as data
URIs, figures are inline SVG, there is no script and nothing is fetched.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = ["STYLE", "BADGE_COLOURS", "escape", "page", "badge", "table", "details",
           "png_image", "bullet_list", "fmt"]

#: The CSS every famsec report uses.
STYLE = (
    "body{font:14px/1.45 system-ui,sans-serif;max-width:1100px;margin:2em auto;"
    "padding:0 1em;color:#222}table{border-collapse:collapse;margin:.8em 0;font-size:12px}"
    "td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}th{background:#f3f3f3}"
    "td.l,th.l{text-align:left}img,svg{max-width:100%;margin:.5em 0}"
    ".badge{color:#fff;border-radius:3px;padding:1px 6px;font-weight:600;white-space:nowrap}"
    "details{margin:.4em 0}summary{cursor:pointer}nav a{margin-right:1em}"
    ".flag{color:#b35900}.muted{color:#777}"
)

#: Badge colours by verdict or state (green, orange, red, grey).
BADGE_COLOURS: Mapping[str, str] = {
    "agrees": "#2ca02c", "within noise": "#ff7f0e", "disagrees": "#d62728",
    "not tested": "#7f7f7f", "good": "#2ca02c", "caution": "#ff7f0e", "bad": "#d62728",
    "none": "#7f7f7f",
}


def escape(text: Any) -> str:
    """HTML-escaped ``str(text)``."""
    return html.escape(str(text))


def fmt(value: Any) -> str:
    """A table cell's text: floats to 3 decimals (1 when large), None as empty."""
    if isinstance(value, float):
        return f"{value:.3f}" if abs(value) < 1e4 else f"{value:.1f}"
    return "" if value is None else str(value)


def page(title: str, body: Iterable[str]) -> str:
    """A whole HTML document with famsec's style around the ``body`` parts."""
    return "\n".join(["<!doctype html><html><head><meta charset='utf-8'>",
                      f"<title>{escape(title)}</title><style>{STYLE}</style></head><body>",
                      *body, "</body></html>"])


def badge(text: str, state: str) -> str:
    """A coloured label; ``state`` is a key of :data:`BADGE_COLOURS`."""
    return (f"<span class='badge' style='background:{BADGE_COLOURS[state]}'>"
            f"{escape(text)}</span>")


def table(columns: Sequence[str], rows: Iterable[Mapping[str, Any]], *,
          left: Iterable[str] = (), raw: Iterable[str] = ()) -> str:
    """A table of ``rows`` (mappings) over ``columns``; ``left`` columns align left and
    ``raw`` columns hold HTML already (not escaped)."""
    left, raw = set(left), set(raw)

    def cls(c: str) -> str:
        return " class='l'" if c in left else ""

    out = ["<table><tr>" + "".join(f"<th{cls(c)}>{escape(c)}</th>" for c in columns) + "</tr>"]
    for row in rows:
        cells = [row.get(c) if c in raw else escape(fmt(row.get(c))) for c in columns]
        out.append("<tr>" + "".join(f"<td{cls(c)}>{v}</td>"
                                    for c, v in zip(columns, cells, strict=True)) + "</tr>")
    out.append("</table>")
    return "".join(out)


def details(summary: str, inner: str) -> str:
    """A collapsed section: ``summary`` (text) opens ``inner`` (HTML)."""
    return f"<details><summary>{escape(summary)}</summary>{inner}</details>"


def bullet_list(items: Iterable[str], css: str = "") -> str:
    """An unordered list of text items."""
    attr = f" class='{css}'" if css else ""
    return "<ul>" + "".join(f"<li{attr}>{escape(i)}</li>" for i in items) + "</ul>"


def png_image(path: Path) -> str:
    """A PNG file embedded as a data URI."""
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{escape(path.stem)}" src="data:image/png;base64,{data}">'
