"""The reproduction report: one self-contained HTML file and a Markdown twin.

The HTML page is built from the core's report pieces (:mod:`famsec_core.reports.page`), so
it shares the look of every famsec report.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs

from famsec_core.atomic_files import atomic_write_text
from famsec_core.reports.page import badge, details, escape, fmt, page, png_image, table
from famsec_core.values import FactorResult, Flag

from .claims import VERDICT_ORDER, ClaimVerdict

__all__ = ["Section", "Table", "result_flags", "write_report", "markdown", "html_report"]


@attrs.frozen
class Table:
    """A further data table of a section, under a caption of its own."""

    caption: str
    rows: Sequence[Mapping[str, Any]]
    columns: Sequence[str]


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
    #: Further data tables, after the main one.
    tables: Sequence[Table] = ()


def result_flags(where: str, *results: FactorResult) -> list[Flag]:
    """The flags of ``results``, each message prefixed with ``where`` and the factor kind."""
    return [Flag(f.code, f"{where}, {r.kind}: {f.message}") for r in results for f in r.flags]


def _summary_counts(sections: Sequence[Section], paper: bool = True) -> dict[str, int]:
    """Verdict counts over the paper's own claims (``paper``) or over the other checks."""
    counts = dict.fromkeys(VERDICT_ORDER, 0)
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
            lines += _markdown_table(s.table, s.columns)
        for t in s.tables:
            lines += [f"{t.caption[:1].upper()}{t.caption[1:]}:", "",
                      *_markdown_table(t.rows, t.columns)]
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


def _markdown_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> list[str]:
    return ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns),
            *("| " + " | ".join(fmt(row.get(c)) for c in columns) + " |" for row in rows), ""]


def _badges(counts: Mapping[str, int]) -> str:
    return ", ".join(badge(f"{n} {verdict}", verdict) for verdict, n in counts.items())


def _claims_table(claims: Sequence[ClaimVerdict]) -> str:
    def evidence(c: ClaimVerdict) -> str:
        text = "<br>".join(escape(d) for d in c.details)
        return text + (f"<br><i>note: {escape(c.why)}</i>" if c.why else "")

    rows = [{"source": c.source, "claim": c.claim, "verdict": badge(c.verdict, c.verdict),
             "our evidence": evidence(c)} for c in claims]
    columns = ("source", "claim", "verdict", "our evidence")
    return table(columns, rows, left=columns, raw=("verdict", "our evidence"))


def _notes(section: Section) -> str:
    items = [escape(n) for n in section.notes]
    items += [f"<b>warning</b>: {escape(f.message)}" for f in section.flags]
    return "<ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>"


def html_report(sections: Sequence[Section], header: Mapping[str, Any]) -> str:
    counts, other = _summary_counts(sections), _summary_counts(sections, paper=False)
    e = escape
    body = [
        f"<h1>famsec reproduction report <small>({e(header['preset'])} preset)</small></h1>",
        f"<p>Seed {header['seed']}, {header['workers']} worker(s), {header['seconds']:.0f} s; "
        f"famsec {e(header['versions'].get('famsec'))}, Python "
        f"{e(header['versions'].get('python'))}.</p>",
        "<p>The paper's claims: " + _badges(counts) + "<br>Sanity checks and our "
        "expectations: " + _badges({k: v for k, v in other.items() if k != "not tested"})
        + "</p>",
        f"<p>{e(_RULES)}</p><nav>",
        *(f"<a href='#exp-{e(s.key)}'>{e(s.title.split(':')[0])}</a>" for s in sections),
        "</nav>"]
    for s in sections:
        body += [f"<h2 id='exp-{e(s.key)}'>{e(s.title)}</h2>", f"<p>{e(s.intro)}</p>"]
        if s.claims:
            body.append(_claims_table(s.claims))
        body += [png_image(f) for f in s.figures]
        if s.table:
            body.append(details("data table", table(s.columns, s.table)))
        body += [details(t.caption, table(t.columns, t.rows)) for t in s.tables]
        if s.notes or s.flags:
            body.append(_notes(s))
    return page(f"famsec reproduction ({header['preset']})", body)


def write_report(out: Path, sections: Sequence[Section], header: Mapping[str, Any]
                 ) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out``."""
    md = atomic_write_text(out / "report.md", markdown(sections, header, out))
    page = atomic_write_text(out / "report.html", html_report(sections, header))
    return md, page
