"""The viewer's default layout (a rerun blueprint), built from what a recorder logged.

One tab per episode (the network with the agents on it beside its rewards, root Q values,
visit counts, beliefs and log, the observations included), a tab of reward histograms, one
tab per sweep timeline and a tab of notes.
"""

from __future__ import annotations

import rerun.blueprint as rrb

from .layout import EpisodeEntry, Layout

__all__ = ["build_blueprint"]


def _episode_tab(ep: EpisodeEntry) -> rrb.Container:
    contents = [f"{ep.path}/agents"]
    if ep.graph is not None:
        contents.insert(0, f"{ep.graph}/**")
    graph = rrb.GraphView(origin="/", contents=contents,
                          name=f"{ep.graph} and agents" if ep.graph else "agents")
    panels: list[rrb.Container | rrb.View] = [
        rrb.TimeSeriesView(origin=f"{ep.path}/reward", name="reward")]
    if ep.decisions:
        panels.append(rrb.Horizontal(
            rrb.BarChartView(origin=f"{ep.path}/decision/q", name="root Q per action"),
            rrb.BarChartView(origin=f"{ep.path}/decision/visits", name="root visits per action"),
        ))
    if ep.beliefs:
        panels.append(rrb.BarChartView(origin=f"{ep.path}/belief", name="belief"))
    panels.append(rrb.TextLogView(origin=ep.path, name="log"))
    return rrb.Horizontal(graph, rrb.Vertical(*panels), column_shares=[3, 2],
                          name=ep.path.lstrip("/"))


def build_blueprint(layout: Layout) -> rrb.Blueprint | None:
    """The default viewer layout for what ``layout`` records (None when nothing was logged)."""
    tabs: list[rrb.Container | rrb.View] = [_episode_tab(ep) for ep in layout.episodes]
    drawn = {ep.graph for ep in layout.episodes}
    tabs += [rrb.GraphView(origin=g, name=g.lstrip("/")) for g in layout.graphs
             if g not in drawn]
    if layout.histograms:
        tabs.append(rrb.Grid(*(rrb.BarChartView(origin=h, contents=h, name=h.lstrip("/"))
                               for h in layout.histograms), name="reward histograms"))
    timelines = list(dict.fromkeys(tl for _, tl in layout.sweeps))
    for tl in timelines:
        tabs.append(rrb.TimeSeriesView(
            origin="/", contents=[p for p, t in layout.sweeps if t == tl],
            name=f"sweeps over {tl}"))
    notes: list[rrb.View] = []
    if layout.texts:
        notes.append(rrb.TextLogView(origin="/", contents=list(layout.texts), name="notes"))
    notes += [rrb.TextDocumentView(origin=d, name=d.lstrip("/")) for d in layout.documents]
    if notes:
        tabs.append(rrb.Vertical(*notes, name="notes"))
    if not tabs:
        return None
    timeline = "step" if layout.episodes else (timelines[0] if timelines else None)
    parts: list[rrb.BlueprintPart] = [rrb.Tabs(*tabs)]
    if timeline is not None:
        parts.append(rrb.TimePanel(timeline=timeline))
    return rrb.Blueprint(*parts)
