"""An assessment's HTML report: the candidates side by side, a figure of x_Q and x_O with
their intervals, the shared reward range, the notes, and each candidate's drill-down."""

from __future__ import annotations

import json
from typing import Any

from ..values import FACTOR_KINDS, FACTOR_RANGES, FactorResult, std_text, to_jsonable
from .figures import IntervalPanel, IntervalRow, interval_chart
from .page import bullet_list, details, escape, page, table

__all__ = ["assessment_page", "FIGURE_KINDS"]

#: The factors the report's figure shows, with the reference line of each.
FIGURE_KINDS = {"x_Q": 1.0, "x_O": 0.0}


def _cell(result: FactorResult) -> str:
    text = f"{result.value:.3f} {escape(result.label)}"
    if result.interval is not None:
        text += (f" <span class='muted'>[{result.interval.low:.3f}, "
                 f"{result.interval.high:.3f}]</span>")
    if result.flags:
        messages = "; ".join(f.message for f in result.flags)
        text += f" <span class='flag' title='{escape(messages)}'>!</span>"
    return text


def _panel(result: Any, kind: str) -> IntervalPanel | None:
    rows = []
    for label, c in zip(result.labels(), result.candidates, strict=True):
        if kind not in c.report:
            continue
        r = c.report[kind]
        iv = r.interval
        rows.append(IntervalRow(label, r.value, iv.low if iv else None, iv.high if iv else None))
    if not rows:
        return None
    rng = FACTOR_RANGES[kind]
    return IntervalPanel(f"{kind} ({rng.low:g} to {rng.high:g})", (rng.low, rng.high),
                         FIGURE_KINDS[kind], rows)


def _drilldown(label: str, c: Any) -> str:
    rows = []
    for r in c.report.factors:
        rows.append({"factor": r.kind, "implementation": r.factor,
                     "value": r.value, "label": r.label,
                     "interval": "" if r.interval is None else
                     f"[{r.interval.low:.3f}, {r.interval.high:.3f}] ({r.interval.level:g}, "
                     f"{r.interval.method})",
                     "flags": "; ".join(f.message for f in r.flags)})
    inputs = {r.kind: to_jsonable(r.inputs) for r in c.report.factors}
    run = c.run.summary()
    inner = (f"<p>solver {escape(json.dumps(to_jsonable(c.report.solver)))}<br>"
             f"task {escape(json.dumps(to_jsonable(c.report.task)))}<br>"
             f"run: {run['n']} episodes, mean {run['mean']:.4g}, std {std_text(run['std'])}</p>"
             + table(["factor", "implementation", "value", "label", "interval", "flags"],
                     rows, left=["factor", "implementation", "label", "interval", "flags"])
             + details("inputs of each factor (JSON)",
                       f"<pre>{escape(json.dumps(inputs, indent=1, default=str))}</pre>"))
    return details(f"{label}: drill-down", inner)


def assessment_page(result: Any) -> str:
    """The whole self-contained HTML page of an
    :class:`~famsec_core.assessment.AssessmentResult`."""
    title = result.title or "famsec assessment"
    kinds = [k for k in FACTOR_KINDS if any(k in c.report for c in result.candidates)]
    adaptive = getattr(result, "adaptive", None)
    columns = [*kinds, *(["x_Q episodes"] if adaptive is not None else [])]
    rows = []
    for label, c in zip(result.labels(), result.candidates, strict=True):
        row: dict[str, Any] = {"candidate": escape(label)}
        for k in kinds:
            row[k] = _cell(c.report[k]) if k in c.report else "-"
        if adaptive is not None:
            row["x_Q episodes"] = escape(result.episodes_cell(c))
        rows.append(row)
    body = [f"<h1>{escape(title)}</h1>",
            "<p>Each candidate's self-confidence: five factors of Factorized Machine "
            "Self-Confidence, higher is more confident. x_Q compares the candidate with the "
            "trusted reference on the same task (1: as capable), x_O says how favourable its "
            "outcomes are (0: neutral); intervals are the factors' bootstrap intervals.</p>",
            table(["candidate", *columns], rows, left=["candidate", *columns],
                  raw=["candidate", *columns])]
    if adaptive is not None:
        body.append(f"<p>{escape(adaptive.describe())}. The x_Q episodes column gives each "
                    "candidate's episodes, its x_Q interval's half-width and whether it met "
                    "the target or the cap stopped it.</p>")
    panels = [p for k in FIGURE_KINDS if (p := _panel(result, k)) is not None]
    if panels:
        body.append(interval_chart(panels, title="x_Q and x_O per candidate"))
    if result.reward_range is not None:
        rr = result.reward_range
        body.append(f"<p>Reward range for x_Q: r_L = {rr.low:g}, r_H = {rr.high:g}, r = "
                    f"{rr.width:g} ({escape(rr.source)}).</p>")
    if result.trusted:
        trows = [{"trusted": t.label, "point": t.point, "n": t.run.n, "mean": t.run.mean,
                  "std": std_text(None) if t.run.std is None else t.run.std}
                 for t in result.trusted]
        body.append(table(["trusted", "point", "n", "mean", "std"], trows,
                          left=["trusted", "point"]))
    warnings = result.warnings()
    if warnings:
        body += ["<h2>Warnings</h2>", bullet_list(warnings, "flag")]
    if result.notes:
        body += ["<h2>Notes</h2>", bullet_list(result.notes)]
    body.append("<h2>Drill-down</h2>")
    body += [_drilldown(label, c)
             for label, c in zip(result.labels(), result.candidates, strict=True)]
    return page(title, body)
