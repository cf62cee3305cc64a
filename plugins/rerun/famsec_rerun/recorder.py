"""``TraceRecorder``: the ``rerun`` recorder, famsec's visual traces in a rerun recording.

The recorder checks every argument before anything is logged (:mod:`.inputs`), gives each
entity path to one thing, notes what it logged (:mod:`.layout`) and hands the checked data
to a :class:`~famsec_rerun.drawing.Painter` over a
:class:`~famsec_rerun.stream.RecordingFile`, the rerun stream that becomes the ``.rrd``
file on ``close()``. Those two import rerun, so they load only when a recording is really
written: registering the recorder, or recording with ``RERUN=off``, imports no rerun.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Hashable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from famsec_core.errors import ParameterError
from famsec_core.extras import require_extra
from famsec_core.params import Param
from famsec_core.recorder import Recorder, StateToAgents
from famsec_core.values import EpisodeRecord, RewardDistribution

from .entities import child, entity_path
from .inputs import (
    check_document,
    check_episode,
    check_graph,
    check_histogram,
    check_sweep,
    check_text,
)
from .layout import EpisodeEntry, Layout
from .paths import RECORDING_SUFFIX, check_recording_path, recording_enabled

if TYPE_CHECKING:
    from .drawing import Painter

__all__ = ["TraceRecorder"]

_log = logging.getLogger("famsec_rerun")


def _application_id(value: str) -> str:
    if not value.strip():
        raise ValueError(f"application_id {value!r} must be a non-empty string such as "
                         "'famsec'")
    return value


class TraceRecorder(Recorder):
    """A rerun recording of famsec traces, written atomically to ``path`` (``.rrd``).

    Use as a context manager::

        with TraceRecorder("out/traces.rrd") as rec:
            rec.log_graph("network", nodes, edges, positions)
            rec.log_episode("exp1/depth9/ep0", episode, positions, lambda s: {"ugv": s[0],
                            "pursuer": s[1]})
            rec.log_sweep("exp1/x_Q", depths, xq, "x_Q vs depth 9")

    The path is checked at construction (``ParameterError`` for a missing or unwritable
    folder, a folder, or a name not ending in ``.rrd``) before anything is written; without
    rerun-sdk (famsec's ``traces`` extra) construction stops with
    :class:`~famsec_core.MissingExtraError`, while registering the recorder needs nothing. Each
    entity path may be logged once (``log_text`` may repeat a path: notes accumulate).
    With ``RERUN=off`` the recorder still checks its arguments but writes nothing.
    """

    name = "rerun"
    summary = "visual traces (networks, episodes, histograms, sweeps) in a rerun .rrd file"
    suffix = RECORDING_SUFFIX
    params = Recorder.params.extend(
        Param("application_id", str, "famsec", "rerun's application id (the viewer groups "
              "recordings by it)", validator=_application_id),
        Param("recording_name", str, None, "a name the viewer shows for the recording",
              nullable=True),
        Param("blueprint", bool, True, "also send a default viewer layout"),
    )

    def __init__(self, path: str | os.PathLike[str] | None = None, **values: Any) -> None:
        super().__init__(path, **values)
        self._path = self.check_path(self.options["path"])
        self._layout = Layout()
        self._written: dict[str, str] = {}
        self._closed = False
        self._painter: Painter | None = None
        self._enabled = False
        if not recording_enabled():
            _log.warning("RERUN=off: no rerun recording will be written to %s", self._path)
            return
        require_extra("traces", "the rerun trace recorder")
        from .drawing import Painter
        from .stream import RecordingFile

        out = RecordingFile.open(self._path, self.options["application_id"],
                                 self.options["recording_name"])
        if out is None:
            _log.warning("rerun logging is disabled: no recording will be written to %s",
                         self._path)
            return
        self._painter = Painter(out)
        self._enabled = True

    @classmethod
    def check_path(cls, path: str | os.PathLike[str]) -> Path:
        """:func:`~famsec_rerun.paths.check_recording_path`: a ``.rrd`` file in a writable
        folder."""
        return check_recording_path(path)

    @classmethod
    def entities(cls, path: str | os.PathLike[str]) -> tuple[str, ...]:
        """The entity paths of the recording at ``path`` (:func:`~famsec_rerun.read_recording`)."""
        from .reading import read_recording

        return tuple(sorted(read_recording(path).entities))

    # -- state ---------------------------------------------------------------------------

    @property
    def path(self) -> Path:
        """The final recording file (it exists only after a successful ``close()``)."""
        return self._path

    @property
    def application_id(self) -> str:
        return str(self.options["application_id"])

    @property
    def enabled(self) -> bool:
        """False under ``RERUN=off``: calls are checked but nothing is written."""
        return self._enabled

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Finalise the recording and move it onto ``path`` (a no-op when closed)."""
        if self._closed:
            return
        self._closed = True
        painter, self._painter = self._painter, None
        if painter is None:
            return
        blueprint = None
        if self.options["blueprint"]:
            from .blueprint import build_blueprint

            blueprint = build_blueprint(self._layout)
        painter.out.finish(blueprint)

    def abort(self) -> None:
        """Drop everything logged; the temporary file goes and ``path`` is left untouched."""
        self._closed = True
        painter, self._painter = self._painter, None
        if painter is not None:
            painter.out.discard()

    def _claim(self, kind: str, paths: Iterable[str]) -> None:
        """Reserve entity paths for one call; a path may be logged once (texts repeat)."""
        if self._closed:
            raise RuntimeError(f"TraceRecorder for {str(self._path)!r} is closed")
        paths = list(paths)
        for p in paths:
            prev = self._written.get(p)
            if prev is not None and not (prev == kind == "text"):
                raise ParameterError(
                    f"entity path {p!r} already holds a {prev} in this recording; "
                    "give each graph, episode, histogram, sweep and document its own path")
        for p in paths:
            self._written[p] = kind

    # -- logging -------------------------------------------------------------------------

    def log_graph(self, entity: str, nodes: Sequence[Hashable],
                  edges: Iterable[tuple[Hashable, Hashable]],
                  positions: Mapping[Hashable, Sequence[float]],
                  labels: Mapping[Hashable, str] | None = None, *,
                  colors: Mapping[Hashable, Sequence[int]] | None = None) -> None:
        """A road network: nodes drawn at ``positions`` (y up), undirected ``edges``.

        ``labels`` defaults to the node ids; ``colors`` (RGB 0..255) highlights nodes such
        as exits, the rest are grey. Drawing coordinates are centred, scaled and flipped
        into the graph view (the same ``positions`` always give the same frame).
        """
        path = entity_path(entity)
        graph = check_graph(entity, nodes, edges, positions, labels, colors)
        self._claim("graph", [path])
        self._layout.graphs.append(path)
        if self._painter is not None:
            self._painter.graph(path, graph)

    def log_episode(self, entity: str, episode: EpisodeRecord,
                    positions: Mapping[Hashable, Sequence[float]],
                    state_to_agents: StateToAgents, *, graph: str | None = None) -> None:
        """One recorded episode over the ``step`` timeline.

        At step t: the agents (``state_to_agents(states[t])`` -> agent name -> node id)
        beside their nodes, drawn over ``graph`` (default: the last graph logged); the
        decision made in that state (root Q values and visit counts per action, if the
        episode has ``decisions``); a log line "state, action -> reward". The reward of
        the transition out of step t is plotted at step t + 1 with the cumulative reward
        (0 at step 0); the outcome is a log line at the last step. An episode of a
        partially observed task also shows, at step t, what the agent observed there (a
        log line at ``<entity>/observation``; "none" after the step that ended the
        episode) and the belief it acted on (a bar chart at ``<entity>/belief``, one bar
        per entry of the belief). Pass the same ``positions`` as to ``log_graph`` so the
        agents sit on the drawn network.
        """
        path = entity_path(entity)
        checked = check_episode(entity, episode, positions, state_to_agents)
        graph_path = entity_path(graph) if graph is not None else (
            self._layout.graphs[-1] if self._layout.graphs else None)
        parts = {"agents": child(path, "agents"), "step": child(path, "reward", "step"),
                 "total": child(path, "reward", "total"), "q": child(path, "decision", "q"),
                 "visits": child(path, "decision", "visits"), "log": child(path, "log"),
                 "outcome": child(path, "outcome")}
        if checked.decisions is None:
            del parts["q"], parts["visits"]
        if checked.observations is not None:
            parts["observation"] = child(path, "observation")
        if checked.beliefs is not None:
            parts["belief"] = child(path, "belief")
        self._claim("episode", parts.values())
        self._layout.episodes.append(EpisodeEntry(path, graph_path,
                                                  checked.decisions is not None,
                                                  checked.beliefs is not None))
        if self._painter is not None:
            self._painter.episode(path, parts, checked)

    def log_histogram(self, entity: str, samples: RewardDistribution | Iterable[float],
                      bins: int | Sequence[float] = 20) -> None:
        """A reward histogram: a bar per bin (at its centre, its width) plus a bin table.

        ``bins`` is a count (equal bins over the samples' range) or the bin edges
        (ascending; samples outside them are left out and counted in the table). The
        table, with n, mean and std, goes to ``<entity>/bins`` as a Markdown document.
        """
        path = entity_path(entity)
        checked = check_histogram(entity, samples, bins)
        bins_path = child(path, "bins")
        self._claim("histogram", [path, bins_path])
        self._layout.histograms.append(path)
        if self._painter is not None:
            self._painter.histogram(path, bins_path, checked)

    def log_sweep(self, entity: str, xs: Iterable[int], ys: Iterable[float], label: str, *,
                  timeline: str = "depth") -> None:
        """A series ``ys`` over integer ``xs`` on its own sequence timeline (e.g. x_Q per depth).

        Sweeps sharing a timeline are plotted together; a NaN y (an undefined factor) is left
        out, leaving a gap.
        """
        path = entity_path(entity)
        checked = check_sweep(entity, xs, ys, label, timeline)
        self._claim("sweep", [path])
        self._layout.sweeps.append((path, checked.timeline))
        if self._painter is not None:
            self._painter.sweep(path, checked, len(self._layout.sweeps) - 1)

    def log_text(self, entity: str, text: str, *, level: str = "INFO") -> None:
        """A note (a log line); repeated calls on one path accumulate."""
        path = entity_path(entity)
        check_text(entity, text, level)
        self._claim("text", [path])
        if path not in self._layout.texts:
            self._layout.texts.append(path)
        if self._painter is not None:
            self._painter.text(path, text, level)

    def log_document(self, entity: str, markdown: str) -> None:
        """A Markdown document (e.g. the configuration of a run)."""
        path = entity_path(entity)
        check_document(entity, markdown)
        self._claim("document", [path])
        self._layout.documents.append(path)
        if self._painter is not None:
            self._painter.document(path, markdown)
