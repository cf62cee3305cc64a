"""``TraceRecorder``: write famsec's visual traces to a rerun recording file.

One recorder owns one ``rerun.RecordingStream`` (never rerun's global stream) that streams
into a hidden temporary file beside the target; ``close()`` (or leaving the ``with`` block
normally) finalises it and renames it onto the target in one step, so a failed run leaves
neither a half-written recording nor the temporary file. Every argument is checked before
anything is logged; bad input raises a ``FamsecError`` subclass naming the offending value.
With ``RERUN=off`` the recorder still checks its arguments but writes nothing.
"""

from __future__ import annotations

import contextlib
import logging
import math
import numbers
import os
import uuid
import warnings
import weakref
from collections.abc import Callable, Hashable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
import rerun as rr
from rerun.error_utils import RerunWarning

from famsec_core.errors import EvidenceError, FamsecError, ParameterError
from famsec_core.values import EpisodeRecord, RewardDistribution

from .columns import bar_chart_column
from .entities import check_timeline, child, entity_path
from .geometry import ViewFrame, agent_offset, check_color, check_positions, node_key
from .layout import EpisodeEntry, Layout, build_blueprint
from .paths import check_recording_path, recording_enabled

__all__ = ["TraceRecorder", "TEXT_LEVELS"]

_log = logging.getLogger("famsec_rerun")

#: Levels ``log_text`` accepts (rerun's TextLog levels).
TEXT_LEVELS = ("CRITICAL", "ERROR", "WARN", "INFO", "DEBUG", "TRACE")

#: Keys a decision's root visit counts may have (``n`` first).
VISIT_KEYS = ("n", "visits")

NODE_COLOR = (150, 150, 150)
NODE_RADIUS = 14.0
AGENT_RADIUS = 11.0
AGENT_DISTANCE = 24.0
#: Agents and sweep series take colours from this list in order of first appearance.
PALETTE = ((31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (255, 127, 14),
           (23, 190, 207), (227, 119, 194), (140, 86, 75))
STEP_REWARD_COLOR = (255, 127, 14)
TOTAL_REWARD_COLOR = (31, 119, 180)
Q_COLOR = (44, 160, 44)
VISITS_COLOR = (148, 103, 189)
HISTOGRAM_COLOR = (31, 119, 180)

StateToAgents = Callable[[Any], Mapping[str, Hashable]]


def _remove(path: Path) -> None:
    try:
        path.unlink()
    except OSError:  # already gone, or the folder went away: nothing left to clean
        pass


def _fmt(value: Any) -> str:
    """A state or action as text: tuples as ``(1, 4)`` whatever the number types."""
    if isinstance(value, tuple):
        return "(" + ", ".join(_fmt(v) for v in value) + ")"
    if isinstance(value, np.generic):
        return str(value.item())
    return str(value)


def _vector(what: str, values: Any) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise EvidenceError(f"{what} is {values!r}; expected a list of numbers") from None
    if arr.ndim != 1 or arr.size == 0:
        raise EvidenceError(f"{what} has shape {arr.shape}; expected a non-empty list of numbers")
    return arr


class TraceRecorder:
    """A rerun recording of famsec traces, written atomically to ``path`` (``.rrd``).

    Use as a context manager::

        with TraceRecorder("out/traces.rrd") as rec:
            rec.log_graph("network", nodes, edges, positions)
            rec.log_episode("exp1/depth9/ep0", episode, positions, lambda s: {"ugv": s[0],
                            "pursuer": s[1]})
            rec.log_sweep("exp1/x_Q", depths, xq, "x_Q vs depth 9")

    The path is checked at construction (``ParameterError`` for a missing or unwritable
    folder, a folder, or a name not ending in ``.rrd``) before anything is written. Each
    entity path may be logged once (``log_text`` may repeat a path: notes accumulate).
    """

    def __init__(self, path: str | os.PathLike[str], application_id: str = "famsec", *,
                 recording_name: str | None = None, blueprint: bool = True) -> None:
        self._path = check_recording_path(path)
        if not isinstance(application_id, str) or not application_id.strip():
            raise ParameterError(
                f"application_id {application_id!r} must be a non-empty string such as 'famsec'")
        if recording_name is not None and not isinstance(recording_name, str):
            raise ParameterError(f"recording_name {recording_name!r} must be a string or None")
        self.application_id = application_id
        self._blueprint = bool(blueprint)
        self._layout = Layout()
        self._written: dict[str, str] = {}
        self._closed = False
        self._agent_colours: dict[str, tuple[int, int, int]] = {}
        self._rec: rr.RecordingStream | None = None
        self._tmp: Path | None = None
        self._cleanup: weakref.finalize | None = None
        self._enabled = False
        if not recording_enabled():
            _log.warning("RERUN=off: no rerun recording will be written to %s", self._path)
            return
        tmp = self._path.with_name(f".{self._path.name}.{uuid.uuid4().hex[:12]}.part")
        try:  # created like any new file (mode 0o666 less the umask), exclusively
            os.close(os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
        except OSError as exc:
            raise ParameterError(
                f"cannot write the rerun recording {str(self._path)!r}: "
                f"{exc.strerror or exc}") from None
        self._tmp = tmp
        self._cleanup = weakref.finalize(self, _remove, self._tmp)
        try:
            rec = rr.RecordingStream(application_id, recording_id=uuid.uuid4())
            if not rec.is_enabled():  # rerun read RERUN differently: respect it
                self._discard()
                _log.warning("rerun logging is disabled: no recording will be written to %s",
                             self._path)
                return
            rec.save(self._tmp)
            if recording_name:
                rec.send_recording_name(recording_name)
        except Exception as exc:
            self._discard()
            raise ParameterError(
                f"cannot write the rerun recording {str(self._path)!r}: {exc}") from exc
        self._rec = rec
        self._enabled = True

    # -- state ---------------------------------------------------------------------------

    @property
    def path(self) -> Path:
        """The final recording file (it exists only after a successful ``close()``)."""
        return self._path

    @property
    def enabled(self) -> bool:
        """False under ``RERUN=off``: calls are checked but nothing is written."""
        return self._enabled

    @property
    def closed(self) -> bool:
        return self._closed

    def __enter__(self) -> TraceRecorder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def close(self) -> None:
        """Finalise the recording and move it onto ``path`` (a no-op when closed)."""
        if self._closed:
            return
        self._closed = True
        rec, tmp = self._rec, self._tmp
        if rec is None or tmp is None:
            return
        try:
            if self._blueprint:
                blueprint = build_blueprint(self._layout)
                if blueprint is not None:
                    rec.send_blueprint(blueprint, make_active=True, make_default=True)
            rec.flush()
            rec.disconnect()
            os.replace(tmp, self._path)
        except Exception as exc:
            self._discard()
            if isinstance(exc, FamsecError):
                raise
            raise ParameterError(
                f"cannot write the rerun recording {str(self._path)!r}: {exc}") from exc
        if self._cleanup is not None:
            self._cleanup.detach()
        self._rec = None
        self._tmp = None

    def abort(self) -> None:
        """Drop everything logged; the temporary file goes and ``path`` is left untouched."""
        self._closed = True
        self._discard()

    def _discard(self) -> None:
        rec, self._rec = self._rec, None
        if rec is not None:
            try:
                rec.disconnect()
            except Exception:
                pass
        if self._tmp is not None:
            _remove(self._tmp)
            self._tmp = None
        if self._cleanup is not None:
            self._cleanup.detach()

    # -- bookkeeping ---------------------------------------------------------------------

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

    def _send(self, path: str, *archetypes: Any, static: bool = False) -> None:
        assert self._rec is not None
        for a in archetypes:
            self._rec.log(path, a, static=static, strict=True)

    def _at(self, path: str, timeline: str, t: int, archetype: Any) -> None:
        """Log one row at ``t`` on ``timeline`` without touching the stream's time state."""
        assert self._rec is not None
        self._rec.set_time(timeline, sequence=t)
        try:
            self._rec.log(path, archetype, strict=True)
        finally:
            self._rec.reset_time()

    def _columns(self, path: str, timeline: str, times: Iterable[int], columns: Any) -> None:
        """Send a column batch, one row per time on the sequence ``timeline``."""
        assert self._rec is not None
        self._rec.send_columns(
            path, indexes=[rr.TimeColumn(timeline, sequence=np.fromiter(times, dtype=np.int64))],
            columns=columns, strict=True)

    @staticmethod
    @contextlib.contextmanager
    def _strict(path: str) -> Iterator[None]:
        """Turn rerun's warnings (rerun drops data it rejects) into a famsec error."""
        with warnings.catch_warnings():
            warnings.simplefilter("error", RerunWarning)
            try:
                yield
            except FamsecError:
                raise
            except (RerunWarning, ValueError, TypeError) as exc:
                raise EvidenceError(f"rerun rejected the data for {path!r}: {exc}") from None

    def _colour(self, name: str) -> tuple[int, int, int]:
        c = self._agent_colours.get(name)
        if c is None:
            c = PALETTE[len(self._agent_colours) % len(PALETTE)]
            self._agent_colours[name] = c
        return c

    # -- graphs --------------------------------------------------------------------------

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
        node_list = list(nodes)
        if not node_list:
            raise ParameterError(f"graph {entity!r} has no nodes; give at least one node id")
        keys = [node_key(n) for n in node_list]
        seen: set[str] = set()
        for n, k in zip(node_list, keys, strict=True):
            if k in seen:
                raise ParameterError(f"graph {entity!r} lists node {n!r} twice")
            seen.add(k)
        pos = check_positions(positions, node_list)
        edge_keys: list[tuple[str, str]] = []
        done: set[frozenset[str]] = set()
        for e in edges:
            try:
                a, b = e
            except (TypeError, ValueError):
                raise ParameterError(
                    f"edge {e!r} of graph {entity!r} must be a pair of node ids") from None
            ka, kb = node_key(a), node_key(b)
            for n, k in ((a, ka), (b, kb)):
                if k not in seen:
                    raise ParameterError(
                        f"edge {e!r} of graph {entity!r} names node {n!r}, which is not one "
                        "of its nodes")
            if frozenset((ka, kb)) not in done:
                done.add(frozenset((ka, kb)))
                edge_keys.append((ka, kb))
        label_of = {node_key(n): str(v) for n, v in (labels or {}).items()}
        unknown = sorted(set(label_of) - seen)
        if unknown:
            raise ParameterError(f"labels of graph {entity!r} name unknown node(s) {unknown}")
        colour_of = {node_key(n): check_color(f"node {n!r}", c)
                     for n, c in (colors or {}).items()}
        unknown = sorted(set(colour_of) - seen)
        if unknown:
            raise ParameterError(f"colors of graph {entity!r} name unknown node(s) {unknown}")
        self._claim("graph", [path])
        self._layout.graphs.append(path)
        if self._rec is None:
            return
        frame = ViewFrame.fit(pos.values())
        with self._strict(path):
            self._send(path, rr.GraphNodes(
                node_ids=keys, positions=[frame(pos[k]) for k in keys],
                labels=[label_of.get(k, k) for k in keys],
                colors=[colour_of.get(k, NODE_COLOR) for k in keys],
                radii=[NODE_RADIUS] * len(keys), show_labels=True), static=True)
            if edge_keys:
                self._send(path, rr.GraphEdges(edges=edge_keys, graph_type="undirected"),
                           static=True)

    # -- episodes ------------------------------------------------------------------------

    def log_episode(self, entity: str, episode: EpisodeRecord,
                    positions: Mapping[Hashable, Sequence[float]],
                    state_to_agents: StateToAgents, *, graph: str | None = None) -> None:
        """One recorded episode over the ``step`` timeline.

        At step t: the agents (``state_to_agents(states[t])`` -> agent name -> node id)
        beside their nodes, drawn over ``graph`` (default: the last graph logged); the
        decision made in that state (root Q values and visit counts per action, if the
        episode has ``decisions``); a log line "state, action -> reward". The reward of
        the transition out of step t is plotted at step t + 1 with the cumulative reward
        (0 at step 0); the outcome is a log line at the last step. Pass the same
        ``positions`` as to ``log_graph`` so the agents sit on the drawn network.
        """
        path = entity_path(entity)
        if not isinstance(episode, EpisodeRecord):
            raise ParameterError(
                f"episode for {entity!r} must be a famsec EpisodeRecord, got "
                f"{type(episode).__name__}")
        if not callable(state_to_agents):
            raise ParameterError("state_to_agents must be a function state -> {agent: node}")
        if episode.states is None or episode.rewards is None:
            raise EvidenceError(
                f"episode {episode.index} has no per-step trace (states and rewards are None); "
                "simulate it with record=True")
        rewards = _vector(f"rewards of episode {episode.index}", episode.rewards) \
            if episode.rewards else np.zeros(0)
        n = rewards.size
        states = list(episode.states)
        if len(states) not in (n, n + 1) or not states:
            raise EvidenceError(
                f"episode {episode.index} has {len(states)} states for {n} rewards; expected "
                f"{n + 1} (initial state and one per step) or {n}")
        if not np.all(np.isfinite(rewards)):
            raise EvidenceError(f"episode {episode.index} has a non-finite step reward")
        actions = list(episode.actions) if episode.actions is not None else None
        if actions is not None and len(actions) != n:
            raise EvidenceError(
                f"episode {episode.index} has {len(actions)} actions for {n} rewards")
        total = float(rewards.sum())
        if not math.isclose(total, episode.reward, rel_tol=1e-9, abs_tol=1e-9):
            raise EvidenceError(
                f"episode {episode.index}: its step rewards sum to {total!r} but its reward is "
                f"{episode.reward!r}")
        decisions = self._decisions(episode, n)
        pos = check_positions(positions)
        agents = [self._agents(episode.index, s, state_to_agents, pos) for s in states]
        graph_path = entity_path(graph) if graph is not None else (
            self._layout.graphs[-1] if self._layout.graphs else None)
        parts = {"agents": child(path, "agents"), "step": child(path, "reward", "step"),
                 "total": child(path, "reward", "total"), "q": child(path, "decision", "q"),
                 "visits": child(path, "decision", "visits"), "log": child(path, "log"),
                 "outcome": child(path, "outcome")}
        if decisions is None:
            del parts["q"], parts["visits"]
        self._claim("episode", parts.values())
        self._layout.episodes.append(EpisodeEntry(path, graph_path, decisions is not None))
        if self._rec is None:
            return
        names = list(dict.fromkeys(name for a in agents for name in a))
        colours = {name: self._colour(name) for name in names}
        frame = ViewFrame.fit(pos.values())
        lines = []
        for t in range(n):
            line = f"step {t}: state {_fmt(states[t])}"
            if actions is not None:
                line += f", action {_fmt(actions[t])}"
            lines.append(f"{line} -> reward {rewards[t]:g}")
        outcome = (f"episode {episode.index}: {episode.outcome} after {episode.steps} steps; "
                   f"total reward {episode.reward:g}, discounted return "
                   f"{episode.discounted_return:g}")
        with self._strict(path):
            self._send(parts["step"], rr.SeriesLines(names="reward per step",
                                                     colors=STEP_REWARD_COLOR),
                       rr.SeriesPoints(names="reward per step", colors=STEP_REWARD_COLOR,
                                       marker_sizes=3.0), static=True)
            self._send(parts["total"], rr.SeriesLines(names="cumulative reward",
                                                      colors=TOTAL_REWARD_COLOR), static=True)
            self._send_agents(parts["agents"], agents, names, colours, pos, frame)
            self._columns(parts["total"], "step", range(n + 1), rr.Scalars.columns(
                scalars=np.concatenate(([0.0], np.cumsum(rewards)))))
            if n:
                self._columns(parts["step"], "step", range(1, n + 1),
                              rr.Scalars.columns(scalars=rewards))
                self._columns(parts["log"], "step", range(n),
                              rr.TextLog.columns(text=lines, level=["INFO"] * n))
            self._at(parts["outcome"], "step", n, rr.TextLog(outcome, level="INFO"))
            if decisions:
                self._bar_charts(parts["q"], [q for q, _ in decisions], Q_COLOR)
                self._bar_charts(parts["visits"], [v for _, v in decisions], VISITS_COLOR)

    def _bar_charts(self, path: str, rows: Sequence[np.ndarray],
                    colour: tuple[int, int, int]) -> None:
        """One bar chart per step 0..len(rows)-1, as one column batch when possible."""
        self._send(path, [rr.components.ColorBatch([colour]).described(
            rr.BarChart.descriptor_color())], static=True)
        column = bar_chart_column(rows)
        if column is not None:
            self._columns(path, "step", range(len(rows)), [column])
            return
        for t, row in enumerate(rows):  # rerun's TensorData layout changed: row by row
            self._at(path, "step", t, rr.BarChart(row))

    def _send_agents(self, path: str, agents: Sequence[Mapping[str, str]], names: Sequence[str],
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
        self._send(path, rr.GraphNodes.from_fields(show_labels=False), static=True)
        self._columns(path, "step", range(len(agents)), rr.GraphNodes.columns(
            node_ids=ids, positions=xy, labels=labels, colors=cols,
            radii=[AGENT_RADIUS] * len(ids)).partition(lengths))

    @staticmethod
    def _decisions(episode: EpisodeRecord, n: int
                   ) -> list[tuple[np.ndarray, np.ndarray]] | None:
        if episode.decisions is None:
            return None
        if len(episode.decisions) != n:
            raise EvidenceError(
                f"episode {episode.index} has {len(episode.decisions)} decisions for {n} steps")
        out = []
        for t, d in enumerate(episode.decisions):
            key = next((k for k in VISIT_KEYS if isinstance(d, Mapping) and k in d), None)
            if not isinstance(d, Mapping) or "q" not in d or key is None:
                raise EvidenceError(
                    f"decision {t} of episode {episode.index} must be a mapping with 'q' (root "
                    "Q per action) and 'n' or 'visits' (root visits per action)")
            q = _vector(f"root Q values of decision {t} of episode {episode.index}", d["q"])
            visits = _vector(f"root visit counts of decision {t} of episode {episode.index}",
                             d[key])
            if q.shape != visits.shape:
                raise EvidenceError(
                    f"decision {t} of episode {episode.index} has {q.size} Q values and "
                    f"{visits.size} visit counts; expected one of each per action")
            if not np.all(np.isfinite(visits)) or np.any(visits < 0):
                raise EvidenceError(
                    f"decision {t} of episode {episode.index} has visit counts "
                    f"{visits.tolist()}; they must be finite and >= 0")
            q = np.where(np.isfinite(q), q, np.nan)  # an infinite Q is shown as no bar
            out.append((q, visits))
        return out

    @staticmethod
    def _agents(index: int, state: Any, state_to_agents: StateToAgents,
                pos: Mapping[str, tuple[float, float]]) -> dict[str, str]:
        got = state_to_agents(state)
        if not isinstance(got, Mapping) or not got:
            raise EvidenceError(
                f"state_to_agents({_fmt(state)}) returned {got!r}; expected a non-empty "
                "mapping of agent name -> node id")
        out: dict[str, str] = {}
        for name, node in got.items():
            if not isinstance(name, str) or not name:
                raise EvidenceError(
                    f"state_to_agents({_fmt(state)}) gave agent name {name!r}; names must be "
                    "non-empty strings")
            if node_key(node) not in pos:
                raise EvidenceError(
                    f"episode {index}: state {_fmt(state)} puts {name!r} on node {node!r}, "
                    "which has no position")
            out[name] = node_key(node)
        return out

    # -- distributions and sweeps --------------------------------------------------------

    def log_histogram(self, entity: str, samples: RewardDistribution | Iterable[float],
                      bins: int | Sequence[float] = 20) -> None:
        """A reward histogram: a bar per bin (at its centre, its width) plus a bin table.

        ``bins`` is a count (equal bins over the samples' range) or the bin edges
        (ascending; samples outside them are left out and counted in the table). The
        table, with n, mean and std, goes to ``<entity>/bins`` as a Markdown document.
        """
        path = entity_path(entity)
        dist = samples if isinstance(samples, RewardDistribution) else \
            RewardDistribution.from_samples(samples)
        if dist.samples is None:
            raise EvidenceError(
                f"histogram {entity!r} needs reward samples; this distribution is a summary "
                f"(mean {dist.mean:g}, std {dist.std:g}) only")
        edges_arg: int | np.ndarray
        if isinstance(bins, numbers.Integral) and not isinstance(bins, bool):
            if bins < 1:
                raise ParameterError(f"bins {bins} for histogram {entity!r} must be >= 1")
            edges_arg = int(bins)
        else:
            try:
                edges_arg = np.asarray(bins, dtype=float)
            except (TypeError, ValueError):
                edges_arg = np.zeros(0)
            if (edges_arg.ndim != 1 or edges_arg.size < 2 or not np.all(np.isfinite(edges_arg))
                    or np.any(np.diff(edges_arg) <= 0)):
                raise ParameterError(
                    f"bins {bins!r} for histogram {entity!r} must be a count >= 1 or at least "
                    "two finite, strictly ascending bin edges")
        counts, edges = np.histogram(dist.samples, bins=edges_arg)
        bins_path = child(path, "bins")
        self._claim("histogram", [path, bins_path])
        self._layout.histograms.append(path)
        if self._rec is None:
            return
        centres = (edges[:-1] + edges[1:]) / 2
        outside = dist.n - int(counts.sum())
        rows = "\n".join(f"| {lo:g} | {hi:g} | {c} |"
                         for lo, hi, c in zip(edges[:-1], edges[1:], counts, strict=True))
        doc = (f"**{path}**: n = {dist.n}, mean = {dist.mean:g}, std = {dist.std:g} "
               f"(ddof 1), min = {dist.samples.min():g}, max = {dist.samples.max():g}; "
               f"samples outside the bins: {outside}\n\n"
               f"| from | to | count |\n|---|---|---|\n{rows}\n\n"
               "Bins include their lower edge; the last also its upper edge.")
        with self._strict(path):
            self._send(path, rr.BarChart(counts.astype(np.int64), abscissa=centres,
                                         widths=np.diff(edges), color=HISTOGRAM_COLOR),
                       static=True)
            self._send(bins_path, rr.TextDocument(doc, media_type=rr.MediaType.MARKDOWN),
                       static=True)

    def log_sweep(self, entity: str, xs: Iterable[int], ys: Iterable[float], label: str, *,
                  timeline: str = "depth") -> None:
        """A series ``ys`` over integer ``xs`` on its own sequence timeline (e.g. x_Q per depth).

        Sweeps sharing a timeline are plotted together; a NaN y (an undefined factor) is left
        out, leaving a gap.
        """
        path = entity_path(entity)
        tl = check_timeline(timeline)
        if tl == "step":
            raise ParameterError(
                "timeline 'step' is the episodes' timeline; give the sweep its own, e.g. 'depth'")
        if not isinstance(label, str) or not label.strip():
            raise ParameterError(f"sweep label {label!r} must be a non-empty string")
        xs_l, ys_l = list(xs), list(ys)
        if not xs_l or len(xs_l) != len(ys_l):
            raise ParameterError(
                f"sweep {entity!r} has {len(xs_l)} x values and {len(ys_l)} y values; expected "
                "the same non-zero number")
        xi: list[int] = []
        for x in xs_l:
            ok = isinstance(x, numbers.Real) and not isinstance(x, bool) and \
                math.isfinite(float(x)) and float(x) == int(x)
            if not ok:
                raise ParameterError(
                    f"sweep {entity!r} has x value {x!r}; x values must be integers (they are "
                    f"positions on the sequence timeline {tl!r})")
            xi.append(int(x))
        if len(set(xi)) != len(xi):
            raise ParameterError(f"sweep {entity!r} repeats an x value: {xi}")
        yf: list[float] = []
        for x, y in zip(xi, ys_l, strict=True):
            try:
                v = float(y)
            except (TypeError, ValueError):
                raise ParameterError(f"sweep {entity!r} has y value {y!r} at x = {x}") from None
            if math.isinf(v):
                raise ParameterError(f"sweep {entity!r} has infinite y value at x = {x}")
            yf.append(v)
        self._claim("sweep", [path])
        self._layout.sweeps.append((path, tl))
        if self._rec is None:
            return
        colour = PALETTE[(len(self._layout.sweeps) - 1) % len(PALETTE)]
        points = sorted((x, y) for x, y in zip(xi, yf, strict=True) if not math.isnan(y))
        with self._strict(path):
            self._send(path, rr.SeriesLines(names=label, colors=colour),
                       rr.SeriesPoints(names=label, colors=colour, marker_sizes=4.0),
                       static=True)
            if points:
                self._columns(path, tl, [x for x, _ in points],
                              rr.Scalars.columns(scalars=[y for _, y in points]))

    # -- notes ---------------------------------------------------------------------------

    def log_text(self, entity: str, text: str, *, level: str = "INFO") -> None:
        """A note (a log line); repeated calls on one path accumulate."""
        path = entity_path(entity)
        if not isinstance(text, str):
            raise ParameterError(f"text for {entity!r} must be a string, got {type(text).__name__}")
        if level not in TEXT_LEVELS:
            raise ParameterError(f"text level {level!r} must be one of {', '.join(TEXT_LEVELS)}")
        self._claim("text", [path])
        if path not in self._layout.texts:
            self._layout.texts.append(path)
        if self._rec is not None:
            with self._strict(path):
                self._send(path, rr.TextLog(text, level=level))

    def log_document(self, entity: str, markdown: str) -> None:
        """A Markdown document (e.g. the configuration of a run)."""
        path = entity_path(entity)
        if not isinstance(markdown, str):
            raise ParameterError(
                f"document for {entity!r} must be a string, got {type(markdown).__name__}")
        self._claim("document", [path])
        self._layout.documents.append(path)
        if self._rec is not None:
            with self._strict(path):
                self._send(path, rr.TextDocument(markdown, media_type=rr.MediaType.MARKDOWN),
                           static=True)
