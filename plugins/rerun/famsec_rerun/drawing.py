"""``Painter``: draws checked traces onto a recording file as rerun archetypes.

What goes where (entity paths, archetypes, timelines) is documented in docs/rerun.md.
The inputs arrive checked (:mod:`.inputs`); the painter keeps only the colours it has
given agents so far, so an agent keeps its colour across episodes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import rerun as rr

from famsec_core.values import std_text

from .columns import bar_chart_column
from .geometry import ViewFrame, agent_offset
from .inputs import EpisodeInput, GraphInput, HistogramInput, SweepInput, format_value
from .stream import RecordingFile
from .style import (
    AGENT_DISTANCE,
    AGENT_RADIUS,
    BELIEF_COLOR,
    HISTOGRAM_COLOR,
    NODE_COLOR,
    NODE_RADIUS,
    PALETTE,
    Q_COLOR,
    STEP_REWARD_COLOR,
    TOTAL_REWARD_COLOR,
    VISITS_COLOR,
)

__all__ = ["Painter"]


class Painter:
    """Draws graphs, episodes, histograms, sweeps, notes and documents onto ``out``."""

    def __init__(self, out: RecordingFile) -> None:
        self.out = out
        self._agent_colours: dict[str, tuple[int, int, int]] = {}

    def _colour(self, name: str) -> tuple[int, int, int]:
        c = self._agent_colours.get(name)
        if c is None:
            c = PALETTE[len(self._agent_colours) % len(PALETTE)]
            self._agent_colours[name] = c
        return c

    def graph(self, path: str, g: GraphInput) -> None:
        """Nodes (static) in the graph view's frame, and the undirected edges."""
        frame = ViewFrame.fit(g.positions.values())
        keys = list(g.keys)
        with self.out.strict(path):
            self.out.send(path, rr.GraphNodes(
                node_ids=keys, positions=[frame(g.positions[k]) for k in keys],
                labels=[g.labels.get(k, k) for k in keys],
                colors=[g.colors.get(k, NODE_COLOR) for k in keys],
                radii=[NODE_RADIUS] * len(keys), show_labels=True), static=True)
            if g.edges:
                self.out.send(path, rr.GraphEdges(edges=list(g.edges),
                                                  graph_type="undirected"), static=True)

    def episode(self, path: str, parts: Mapping[str, str], e: EpisodeInput) -> None:
        """Agents, rewards, the per-step log, the outcome and (if any) the decisions."""
        out, n, rewards, ep = self.out, e.steps, e.rewards, e.episode
        names = list(dict.fromkeys(name for a in e.agents for name in a))
        colours = {name: self._colour(name) for name in names}
        frame = ViewFrame.fit(e.positions.values())
        lines = []
        for t in range(n):
            line = f"step {t}: state {format_value(e.states[t])}"
            if e.actions is not None:
                line += f", action {format_value(e.actions[t])}"
            lines.append(f"{line} -> reward {rewards[t]:g}")
        outcome = (f"episode {ep.index}: {ep.outcome} after {ep.steps} steps; "
                   f"total reward {ep.reward:g}, discounted return {ep.discounted_return:g}")
        with out.strict(path):
            out.send(parts["step"], rr.SeriesLines(names="reward per step",
                                                   colors=STEP_REWARD_COLOR),
                     rr.SeriesPoints(names="reward per step", colors=STEP_REWARD_COLOR,
                                     marker_sizes=3.0), static=True)
            out.send(parts["total"], rr.SeriesLines(names="cumulative reward",
                                                    colors=TOTAL_REWARD_COLOR), static=True)
            self._agents(parts["agents"], e.agents, names, colours, e.positions, frame)
            out.columns(parts["total"], "step", range(n + 1), rr.Scalars.columns(
                scalars=np.concatenate(([0.0], np.cumsum(rewards)))))
            if n:
                out.columns(parts["step"], "step", range(1, n + 1),
                            rr.Scalars.columns(scalars=rewards))
                out.columns(parts["log"], "step", range(n),
                            rr.TextLog.columns(text=lines, level=["INFO"] * n))
            out.at(parts["outcome"], "step", n, rr.TextLog(outcome, level="INFO"))
            if e.decisions:
                self._bar_charts(parts["q"], [q for q, _ in e.decisions], Q_COLOR)
                self._bar_charts(parts["visits"], [v for _, v in e.decisions], VISITS_COLOR)
            if e.observations is not None:
                seen = [f"step {t}: observed " + (format_value(o) if o is not None else
                                                  "none (the step ended the episode)")
                        for t, o in enumerate(e.observations)]
                out.columns(parts["observation"], "step", range(len(seen)),
                            rr.TextLog.columns(text=seen, level=["INFO"] * len(seen)))
            if e.beliefs:
                self._bar_charts(parts["belief"], [b for _, b in e.beliefs], BELIEF_COLOR,
                                 [t for t, _ in e.beliefs])

    def _bar_charts(self, path: str, rows: Sequence[np.ndarray],
                    colour: tuple[int, int, int], steps: Sequence[int] | None = None) -> None:
        """One bar chart per step (``steps``, default 0..len(rows)-1), as one column batch
        when possible."""
        at = list(range(len(rows))) if steps is None else list(steps)
        self.out.send(path, [rr.components.ColorBatch([colour]).described(
            rr.BarChart.descriptor_color())], static=True)
        column = bar_chart_column(rows)
        if column is not None:
            self.out.columns(path, "step", at, [column])
            return
        for t, row in zip(at, rows, strict=True):  # rerun's TensorData layout changed
            self.out.at(path, "step", t, rr.BarChart(row))

    def _agents(self, path: str, agents: Sequence[Mapping[str, str]], names: Sequence[str],
                colours: Mapping[str, tuple[int, int, int]],
                pos: Mapping[str, tuple[float, float]], frame: ViewFrame) -> None:
        """Each step's agents as graph nodes beside their network nodes, in one batch."""
        ids: list[str] = []
        xy: list[tuple[float, float]] = []
        labels: list[str] = []
        cols: list[tuple[int, int, int]] = []
        lengths: list[int] = []
        for at in agents:
            present = [nm for nm in names if nm in at]
            for nm in present:
                x, y = frame(pos[at[nm]])
                dx, dy = agent_offset(names.index(nm), AGENT_DISTANCE)
                ids.append(nm)
                xy.append((x + dx, y + dy))
                labels.append(f"{nm} @ {at[nm]}")
                cols.append(colours[nm])
            lengths.append(len(present))
        self.out.send(path, rr.GraphNodes.from_fields(show_labels=False), static=True)
        self.out.columns(path, "step", range(len(agents)), rr.GraphNodes.columns(
            node_ids=ids, positions=xy, labels=labels, colors=cols,
            radii=[AGENT_RADIUS] * len(ids)).partition(lengths))

    def histogram(self, path: str, bins_path: str, h: HistogramInput) -> None:
        """A bar per bin (at its centre, its width) and the bin table as Markdown."""
        counts, edges, dist = h.counts, h.edges, h.distribution
        assert dist.samples is not None
        centres = (edges[:-1] + edges[1:]) / 2
        outside = dist.n - int(counts.sum())
        rows = "\n".join(f"| {lo:g} | {hi:g} | {c} |"
                         for lo, hi, c in zip(edges[:-1], edges[1:], counts, strict=True))
        doc = (f"**{path}**: n = {dist.n}, mean = {dist.mean:g}, std = {std_text(dist.std, 'g')} "
               f"(ddof 1), min = {dist.samples.min():g}, max = {dist.samples.max():g}; "
               f"samples outside the bins: {outside}\n\n"
               f"| from | to | count |\n|---|---|---|\n{rows}\n\n"
               "Bins include their lower edge; the last also its upper edge.")
        with self.out.strict(path):
            self.out.send(path, rr.BarChart(counts.astype(np.int64), abscissa=centres,
                                            widths=np.diff(edges), color=HISTOGRAM_COLOR),
                          static=True)
            self.out.send(bins_path, rr.TextDocument(doc, media_type=rr.MediaType.MARKDOWN),
                          static=True)

    def sweep(self, path: str, s: SweepInput, index: int) -> None:
        """The series on its timeline, in the ``index``-th palette colour; NaN is a gap."""
        colour = PALETTE[index % len(PALETTE)]
        points = sorted((x, y) for x, y in zip(s.xs, s.ys, strict=True) if not math.isnan(y))
        with self.out.strict(path):
            self.out.send(path, rr.SeriesLines(names=s.label, colors=colour),
                          rr.SeriesPoints(names=s.label, colors=colour, marker_sizes=4.0),
                          static=True)
            if points:
                self.out.columns(path, s.timeline, [x for x, _ in points],
                                 rr.Scalars.columns(scalars=[y for _, y in points]))

    def text(self, path: str, text: str, level: str) -> None:
        """A log line on rerun's log time."""
        with self.out.strict(path):
            self.out.send(path, rr.TextLog(text, level=level))

    def document(self, path: str, markdown: str) -> None:
        """A static Markdown document."""
        with self.out.strict(path):
            self.out.send(path, rr.TextDocument(markdown, media_type=rr.MediaType.MARKDOWN),
                          static=True)
