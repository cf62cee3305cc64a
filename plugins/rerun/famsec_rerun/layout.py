"""What a recorder logged, by kind and in order: the input of the viewer layout.

The recorder notes each graph, episode, histogram, sweep and note as it logs them (also
with ``RERUN=off``, so the checks do not depend on it); on close
:func:`~famsec_rerun.blueprint.build_blueprint` turns the :class:`Layout` into the
viewer's default layout. Nothing here imports rerun.
"""

from __future__ import annotations

import attrs

__all__ = ["EpisodeEntry", "Layout"]


@attrs.frozen
class EpisodeEntry:
    """An episode's entity path, the graph it is drawn on and whether it has decisions
    and beliefs."""

    path: str
    graph: str | None
    decisions: bool
    beliefs: bool = False


@attrs.define
class Layout:
    """Entity paths logged so far, by kind, in logging order."""

    graphs: list[str] = attrs.field(factory=list)
    episodes: list[EpisodeEntry] = attrs.field(factory=list)
    histograms: list[str] = attrs.field(factory=list)
    sweeps: list[tuple[str, str]] = attrs.field(factory=list)  # (path, timeline)
    texts: list[str] = attrs.field(factory=list)
    documents: list[str] = attrs.field(factory=list)

    def __bool__(self) -> bool:
        return any((self.graphs, self.episodes, self.histograms, self.sweeps, self.texts,
                    self.documents))
