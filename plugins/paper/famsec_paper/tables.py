"""The plain-text summary printed at the end of ``famsec reproduce``."""

from __future__ import annotations

from typing import Any

__all__ = ["comparison_table", "text_table"]


def text_table(rows: list[list[str]]) -> str:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in
                       enumerate(zip(r, widths, strict=True))) for r in rows]
    lines.insert(1, "-" * len(lines[0]))
    return "\n".join(lines)


def _sweep_table(result: Any) -> list[str]:
    rows = [["solver", "mean", "std", "P(exit)", "P(caught)", "x_Q", "x_Q 95%", "x_O",
             "label"]]
    for s in result.settings:
        iv = s.x_q.interval
        mark = " *" if s.label == result.config.trusted else ""
        rows.append([s.label + mark, f"{s.distribution.mean:.0f}",
                     f"{s.distribution.std:.0f}", f"{s.outcome_rate('exit'):.2f}",
                     f"{s.outcome_rate('caught'):.2f}", f"{s.x_q.value:.3f}",
                     f"[{iv.low:.2f}, {iv.high:.2f}]" if iv else "-",
                     f"{s.x_o.value:.3f}", s.x_q.label])
    return [text_table(rows), f"* trusted; r = {result.reward_range.width:g} "
            f"({result.reward_range.source})"]


def _sensors_table(result: Any) -> list[str]:
    rows = [["solver", "tp", "fp", "mean", "P(exit)", "P(caught)", "x_O", "x_O 95%",
             "label"]]
    for s in result.settings:
        iv = s.x_o.interval
        rows.append([s.label, f"{s.tp:g}", f"{s.fp:g}", f"{s.distribution.mean:.0f}",
                     f"{s.outcome_rate('exit'):.2f}", f"{s.outcome_rate('caught'):.2f}",
                     f"{s.x_o.value:.3f}", f"[{iv.low:.2f}, {iv.high:.2f}]" if iv else "-",
                     s.x_o.label])
    return [text_table(rows)]


def comparison_table(reproduction: Any) -> str:
    """Per experiment: each setting's mean, std, P(exit), P(caught), x_Q and x_O (the pomdp
    sensor sweep: x_O per tp); claims."""
    from .pomdp import PomdpResult
    from .sweeps import SweepResult

    out = []
    for result in reproduction.results.values():
        out.append(f"\n{result.config.title}")
        if isinstance(result, PomdpResult):
            out += _sweep_table(result.comparison)
            out.append(f"\n{result.sensors.config.title}")
            out += _sensors_table(result.sensors)
        elif isinstance(result, SweepResult):
            out += _sweep_table(result)
        else:
            out.append(result.summary_table())
    for section in reproduction.sections:
        for c in section.claims:
            tag = "" if c.source == "paper" else f"  ({c.source})"
            out.append(f"[{section.key}] {c.verdict:>12}: {c.claim}{tag}")
    out.append(f"\nreport: {reproduction.report_html}  ({reproduction.seconds:.0f} s)")
    if reproduction.rerun is not None:
        out.append(f"rerun recording: {reproduction.rerun}  (open with `rerun "
                   f"{reproduction.rerun}`)")
    return "\n".join(out)
