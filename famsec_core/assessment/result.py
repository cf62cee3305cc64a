"""What running an assessment returns: a report per candidate, the trusted runs and the
reward range they share, and every note; a table for people and JSON for machines."""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import attrs

from ..converters import str_tuple
from ..values import RewardDistribution, RewardRange, SelfConfidenceReport
from .adaptive import AdaptiveOutcome

__all__ = ["CandidateResult", "TrustedResult", "AssessmentResult"]


@attrs.frozen
class CandidateResult:
    """One candidate at one task point: its report and its simulated run."""

    label: str
    point: str
    report: SelfConfidenceReport
    run: RewardDistribution

    def to_json(self) -> dict[str, Any]:
        return {"label": self.label, "point": self.point, "report": self.report.to_json(),
                "run": self.run.to_json(episodes=True)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> CandidateResult:
        return cls(data["label"], data["point"], SelfConfidenceReport.from_json(data["report"]),
                   RewardDistribution.from_json(data["run"]))


@attrs.frozen
class TrustedResult:
    """The trusted reference at one task point: a simulated run or a surrogate's prediction
    (a Gaussian summary with the surrogate's drill-down)."""

    label: str
    point: str
    run: RewardDistribution

    def to_json(self) -> dict[str, Any]:
        return {"label": self.label, "point": self.point, "run": self.run.to_json(episodes=True)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> TrustedResult:
        return cls(data["label"], data["point"], RewardDistribution.from_json(data["run"]))


@attrs.frozen
class AssessmentResult:
    """Every candidate's report, the trusted runs, the shared reward range and the notes;
    with adaptive episode counts, what they did (``adaptive``)."""

    title: str | None
    candidates: tuple[CandidateResult, ...]
    trusted: tuple[TrustedResult, ...]
    reward_range: RewardRange | None
    notes: tuple[str, ...] = attrs.field(default=(), converter=str_tuple)
    adaptive: AdaptiveOutcome | None = None

    def __getitem__(self, label: str) -> SelfConfidenceReport:
        """The report of the candidate labelled ``label`` (the only point, or ``label @ point``)."""
        for c in self.candidates:
            if label in (c.label, f"{c.label} @ {c.point}"):
                return c.report
        known = ", ".join(self.labels())
        raise KeyError(f"no candidate labelled {label!r} (candidates: {known})")

    def annotated_report(self, label: str | None = None) -> SelfConfidenceReport:
        """A candidate's report carrying the result's notes: the reward range x_Q used,
        then every note of the run. ``label`` may be left out when there is one candidate."""
        if label is None:
            if len(self.candidates) != 1:
                raise KeyError(f"name the candidate (candidates: {', '.join(self.labels())})")
            report = self.candidates[0].report
        else:
            report = self[label]
        notes = [*report.notes]
        if self.reward_range is not None:
            notes.append(self.reward_range_note())
        return attrs.evolve(report, notes=(*notes, *self.notes))

    def reward_range_note(self) -> str:
        """``reward range for x_Q: r_L = ..., r_H = ... (where it came from)``."""
        rr = self.reward_range
        if rr is None:
            return "no reward range: x_Q is left out"
        return f"reward range for x_Q: r_L = {rr.low:g}, r_H = {rr.high:g} ({rr.source})"

    def labels(self) -> tuple[str, ...]:
        points = {c.point for c in self.candidates}
        if len(points) <= 1:
            return tuple(c.label for c in self.candidates)
        return tuple(f"{c.label} @ {c.point}" for c in self.candidates)

    def summary_table(self) -> str:
        """One line per candidate: each factor's value and verbal label, side by side."""
        kinds = [k for k in ("x_I", "x_M", "x_Q", "x_O", "x_P")
                 if any(k in c.report for c in self.candidates)]
        labels = self.labels()
        columns = [["candidate", *labels]]
        for k in kinds:
            cells = [f"{c.report[k].value:.3f} {c.report[k].label}" if k in c.report else "-"
                     for c in self.candidates]
            columns.append([k, *cells])
        if self.adaptive is not None:
            columns.append(["x_Q episodes", *(self.episodes_cell(c) for c in self.candidates)])
        widths = [max(map(len, col)) for col in columns]
        lines = ["  ".join(col[i].ljust(w) for col, w in zip(columns, widths, strict=True))
                 .rstrip() for i in range(len(labels) + 1)]
        lines.insert(1, "-" * min(len(lines[0]) if len(lines) < 2 else max(map(len, lines)),
                                  100))
        return "\n".join(lines)

    def episodes_cell(self, candidate: CandidateResult) -> str:
        """With adaptive counts: a candidate's x_Q episodes, half-width and why it stopped
        (``600, +-0.048, target`` or ``2000, +-0.071, cap``); ``-`` otherwise."""
        p = None if self.adaptive is None else \
            self.adaptive.precision(candidate.label, candidate.point)
        if p is None:
            return "-"
        hw = "no interval" if p.half_width is None else f"+-{p.half_width:.3f}"
        return f"{p.episodes}, {hw}, {'target' if p.reached else 'cap'}"

    def warnings(self) -> list[str]:
        """Every flag of every candidate's factors and report, as ``label: kind: message``."""
        out = []
        for label, c in zip(self.labels(), self.candidates, strict=True):
            out += [f"{label}: {r.kind}: {f.message}" for r in c.report.factors for f in r.flags]
            out += [f"{label}: {f.message}" for f in c.report.flags]
        return out

    def table(self) -> str:
        """The summary, every flag as a warning, then the shared reward range and every
        note."""
        out = [self.title or "assessment", "", self.summary_table()]
        warnings = self.warnings()
        if warnings:
            out += ["", *(f"warning: {w}" for w in warnings)]
        if self.reward_range is not None:
            out += ["", self.reward_range_note()]
        if self.notes:
            out += ["", *(f"note: {n}" for n in self.notes)]
        return "\n".join(out)

    def __str__(self) -> str:
        return self.table()

    def to_json(self) -> dict[str, Any]:
        return {"format": "famsec-assessment-result", "format_version": 1,
                "title": self.title,
                "candidates": [c.to_json() for c in self.candidates],
                "trusted": [t.to_json() for t in self.trusted],
                "reward_range": None if self.reward_range is None
                else self.reward_range.to_json(),
                "notes": list(self.notes),
                "adaptive": None if self.adaptive is None else self.adaptive.to_json()}

    def dumps(self, **kwargs: Any) -> str:
        return json.dumps(self.to_json(), **kwargs)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> AssessmentResult:
        rr = data.get("reward_range")
        adaptive = data.get("adaptive")
        return cls(data.get("title"),
                   tuple(CandidateResult.from_json(c) for c in data["candidates"]),
                   tuple(TrustedResult.from_json(t) for t in data["trusted"]),
                   None if rr is None else RewardRange(rr["low"], rr["high"],
                                                        rr.get("source", "given")),
                   tuple(data.get("notes", ())),
                   None if adaptive is None else AdaptiveOutcome.from_json(adaptive))
