"""The reproduction report: one self-contained HTML file and a Markdown twin."""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs

from famsec_core.atomic_files import atomic_write_text
from famsec_core.values import FactorResult, Flag

from .claims import ClaimVerdict

__all__ = ["Section", "result_flags", "write_report"]

_BADGE = {"agrees": "#2ca02c", "within noise": "#ff7f0e", "disagrees": "#d62728",
          "not tested": "#7f7f7f"}


@attrs.frozen
class Section:
    """One experiment's part of the report."""

    key: str
    title: str
    intro: str
    table: Sequence[Mapping[str, Any]]
    columns: Sequence[str]
    figures: Sequence[Path]
    claims: Sequence[ClaimVerdict]
    notes: Sequence[str] = ()
    seconds: float = 0.0
    #: Warnings (their messages are shown after the notes).
    flags: Sequence[Flag] = ()


def result_flags(where: str, *results: FactorResult) -> list[Flag]:
    """The flags of ``results``, each message prefixed with ``where`` and the factor kind."""
    return [Flag(f.code, f"{where}, {r.kind}: {f.message}") for r in results for f in r.flags]


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.3f}" if abs(value) < 1e4 else f"{value:.1f}"
    return "" if value is None else str(value)


def _summary_counts(sections: Sequence[Section], paper: bool = True) -> dict[str, int]:
    """Verdict counts over the paper's own claims (``paper``) or over the other checks."""
    counts = dict.fromkeys(_BADGE, 0)
    for s in sections:
        for c in s.claims:
            if (c.source == "paper") == paper:
                counts[c.verdict] += 1
    return counts


_RULES = ("A claim *agrees* when our point value lies in the paper's band, is *within noise* "
          "when it does not but our 95% interval reaches the band, and *disagrees* when the "
          "whole interval lies outside it (a numeric claim: within 0.05 of the paper's value; "
          "'no other depth is about as capable': outside the 'about as capable' band). "
          "Sanity checks (x_Q of the trusted solver against itself is 1 by construction) and "
          "our own expectations are counted apart from the paper's claims.")


def markdown(sections: Sequence[Section], header: Mapping[str, Any], root: Path) -> str:
    counts, other = _summary_counts(sections), _summary_counts(sections, paper=False)
    lines = [f"# famsec reproduction report ({header['preset']} preset)", "",
             f"Seed {header['seed']}, {header['workers']} worker(s), "
             f"{header['seconds']:.0f} s. famsec {header['versions'].get('famsec')}, "
             f"Python {header['versions'].get('python')}.", "",
             f"The paper's claims: {counts['agrees']} agree, {counts['within noise']} within "
             f"noise, {counts['disagrees']} disagree, {counts['not tested']} not tested by this "
             f"preset. Sanity checks and expectations: {other['agrees']} agree, "
             f"{other['within noise']} within noise, {other['disagrees']} disagree.", "",
             _RULES, ""]
    for s in sections:
        lines += [f"## {s.title}", "", s.intro, ""]
        if s.table:
            lines.append("| " + " | ".join(s.columns) + " |")
            lines.append("|" + "---|" * len(s.columns))
            for row in s.table:
                lines.append("| " + " | ".join(_fmt(row.get(c)) for c in s.columns) + " |")
            lines.append("")
        for fig in s.figures:
            lines += [f"![{fig.stem}]({fig.relative_to(root).as_posix()})", ""]
        if s.claims:
            lines += ["| source | claim | verdict | our evidence |", "|---|---|---|---|"]
            for c in s.claims:
                ev = "; ".join(c.details) + (f". Note: {c.why}" if c.why else "")
                lines.append(f"| {c.source} | {c.claim} | **{c.verdict}** | {ev} |")
            lines.append("")
        lines += [f"- {n}" for n in s.notes]
        lines += [f"- **warning**: {f.message}" for f in s.flags]
        lines.append("")
    return "\n".join(lines)


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'


def html_report(sections: Sequence[Section], header: Mapping[str, Any]) -> str:
    counts, other = _summary_counts(sections), _summary_counts(sections, paper=False)
    e = html.escape
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>famsec reproduction ({e(header['preset'])})</title><style>",
        "body{font:14px/1.45 system-ui,sans-serif;max-width:1100px;margin:2em auto;"
        "padding:0 1em;color:#222}table{border-collapse:collapse;margin:.8em 0;font-size:12px}"
        "td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}th{background:#f3f3f3}"
        "td.l,th.l{text-align:left}img{max-width:100%;margin:.5em 0}"
        ".badge{color:#fff;border-radius:3px;padding:1px 6px;font-weight:600;white-space:nowrap}"
        "details{margin:.4em 0}summary{cursor:pointer}nav a{margin-right:1em}",
        "</style></head><body>",
        f"<h1>famsec reproduction report <small>({e(header['preset'])} preset)</small></h1>",
        f"<p>Seed {header['seed']}, {header['workers']} worker(s), {header['seconds']:.0f} s; "
        f"famsec {e(str(header['versions'].get('famsec')))}, Python "
        f"{e(str(header['versions'].get('python')))}.</p>",
        "<p>The paper's claims: " + ", ".join(
            f"<span class='badge' style='background:{_BADGE[k]}'>{v} {e(k)}</span>"
            for k, v in counts.items()) + "<br>Sanity checks and our expectations: "
        + ", ".join(f"<span class='badge' style='background:{_BADGE[k]}'>{v} {e(k)}</span>"
                    for k, v in other.items() if k != "not tested") + "</p>",
        f"<p>{e(_RULES)}</p><nav>",
        *(f"<a href='#exp-{e(s.key)}'>{e(s.title.split(':')[0])}</a>" for s in sections),
        "</nav>"]
    for s in sections:
        parts += [f"<h2 id='exp-{e(s.key)}'>{e(s.title)}</h2>", f"<p>{e(s.intro)}</p>"]
        if s.claims:
            parts.append("<table><tr><th class='l'>source</th><th class='l'>claim</th>"
                         "<th class='l'>verdict</th><th class='l'>our evidence</th></tr>")
            for c in s.claims:
                detail = "<br>".join(e(d) for d in c.details)
                if c.why:
                    detail += f"<br><i>note: {e(c.why)}</i>"
                parts.append(
                    f"<tr><td class='l'>{e(c.source)}</td><td class='l'>{e(c.claim)}</td>"
                    f"<td class='l'><span class='badge' style='background:{_BADGE[c.verdict]}'>"
                    f"{e(c.verdict)}</span></td><td class='l'>{detail}</td></tr>")
            parts.append("</table>")
        parts += [_img(f) for f in s.figures]
        if s.table:
            parts.append("<details><summary>data table</summary><table><tr>"
                         + "".join(f"<th>{e(c)}</th>" for c in s.columns) + "</tr>")
            for row in s.table:
                parts.append("<tr>" + "".join(f"<td>{e(_fmt(row.get(c)))}</td>"
                                              for c in s.columns) + "</tr>")
            parts.append("</table></details>")
        if s.notes or s.flags:
            parts.append("<ul>" + "".join(f"<li>{e(n)}</li>" for n in s.notes)
                         + "".join(f"<li><b>warning</b>: {e(f.message)}</li>" for f in s.flags)
                         + "</ul>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(out: Path, sections: Sequence[Section], header: Mapping[str, Any]
                 ) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out``."""
    md = atomic_write_text(out / "report.md", markdown(sections, header, out))
    page = atomic_write_text(out / "report.html", html_report(sections, header))
    return md, page
