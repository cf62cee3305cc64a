"""The recorder's inputs, checked: graphs, episodes, histograms and sweeps as frozen values.

Each ``check_*`` function validates what a ``log_*`` call was given, before anything is
written, and raises a ``FamsecError`` subclass naming the offending value; it returns the
data in the form the drawing needs (node keys, float arrays, bin edges). Nothing here
imports rerun.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Hashable, Iterable, Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from famsec_core.errors import EvidenceError, ParameterError
from famsec_core.recorder import StateToAgents
from famsec_core.values import EpisodeRecord, RewardDistribution, std_text

from .entities import check_timeline
from .geometry import check_color, check_positions, node_key
from .style import TEXT_LEVELS

__all__ = ["GraphInput", "EpisodeInput", "HistogramInput", "SweepInput", "check_graph",
           "check_episode", "check_histogram", "check_sweep", "check_text", "check_document",
           "format_value"]

#: Keys a decision's root visit counts may have (``n`` first).
VISIT_KEYS = ("n", "visits")


@attrs.frozen
class GraphInput:
    """A network: node keys, positions by key, undirected edges (each once), labels, colours."""

    keys: tuple[str, ...]
    positions: Mapping[str, tuple[float, float]]
    edges: tuple[tuple[str, str], ...]
    labels: Mapping[str, str]
    colors: Mapping[str, tuple[int, ...]]


@attrs.frozen
class EpisodeInput:
    """An episode: per step its state, action (or None), reward, agents and decision; on
    a partially observed task also what the agent observed per state and the belief it
    acted on per step."""

    episode: EpisodeRecord
    states: tuple[Any, ...]
    actions: tuple[Any, ...] | None
    rewards: np.ndarray = attrs.field(eq=False)
    agents: tuple[Mapping[str, str], ...]
    positions: Mapping[str, tuple[float, float]]
    decisions: tuple[tuple[np.ndarray, np.ndarray], ...] | None = attrs.field(eq=False)
    observations: tuple[Any, ...] | None = None
    #: (step, belief) for each step whose policy exposed a belief.
    beliefs: tuple[tuple[int, np.ndarray], ...] | None = attrs.field(default=None, eq=False)

    @property
    def steps(self) -> int:
        return int(self.rewards.size)


@attrs.frozen
class HistogramInput:
    """Reward samples binned: counts and edges, and the distribution they came from."""

    distribution: RewardDistribution
    counts: np.ndarray = attrs.field(eq=False)
    edges: np.ndarray = attrs.field(eq=False)


@attrs.frozen
class SweepInput:
    """A series: integer x values, float y values (NaN: a gap), its label and timeline."""

    xs: tuple[int, ...]
    ys: tuple[float, ...]
    label: str
    timeline: str


def format_value(value: Any) -> str:
    """A state or action as text: tuples as ``(1, 4)`` whatever the number types."""
    if isinstance(value, tuple):
        return "(" + ", ".join(format_value(v) for v in value) + ")"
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


# -- graphs ------------------------------------------------------------------------------

def check_graph(entity: str, nodes: Sequence[Hashable],
                edges: Iterable[tuple[Hashable, Hashable]],
                positions: Mapping[Hashable, Sequence[float]],
                labels: Mapping[Hashable, str] | None,
                colors: Mapping[Hashable, Sequence[int]] | None) -> GraphInput:
    """A network's nodes (each once), edges between them, positions for all, labels and
    colours naming only its nodes."""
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
    colour_of = {node_key(n): check_color(f"node {n!r}", c) for n, c in (colors or {}).items()}
    unknown = sorted(set(colour_of) - seen)
    if unknown:
        raise ParameterError(f"colors of graph {entity!r} name unknown node(s) {unknown}")
    return GraphInput(tuple(keys), pos, tuple(edge_keys), label_of, colour_of)


# -- episodes ----------------------------------------------------------------------------

def check_episode(entity: str, episode: EpisodeRecord,
                  positions: Mapping[Hashable, Sequence[float]],
                  state_to_agents: StateToAgents) -> EpisodeInput:
    """A recorded episode: states, actions and rewards that fit together, rewards that sum
    to its reward, well-formed decisions, and every agent on a node with a position."""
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
    decisions = _decisions(episode, n)
    observations = _observations(episode, len(states))
    beliefs = _beliefs(episode, n)
    pos = check_positions(positions)
    agents = tuple(_agents(episode.index, s, state_to_agents, pos) for s in states)
    return EpisodeInput(episode, tuple(states), tuple(actions) if actions is not None else None,
                        rewards, agents, pos, decisions, observations, beliefs)


def _observations(episode: EpisodeRecord, n_states: int) -> tuple[Any, ...] | None:
    if episode.observations is None:
        return None
    if len(episode.observations) != n_states:
        raise EvidenceError(
            f"episode {episode.index} has {len(episode.observations)} observations for "
            f"{n_states} states; expected one per state")
    return tuple(episode.observations)


def _beliefs(episode: EpisodeRecord, n: int) -> tuple[tuple[int, np.ndarray], ...] | None:
    if episode.beliefs is None:
        return None
    if len(episode.beliefs) != n:
        raise EvidenceError(
            f"episode {episode.index} has {len(episode.beliefs)} beliefs for {n} steps")
    out = []
    for t, b in enumerate(episode.beliefs):
        if b is None:  # the policy exposed no belief at this decision: no bars
            continue
        arr = _vector(f"belief {t} of episode {episode.index}", b)
        if not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise EvidenceError(
                f"belief {t} of episode {episode.index} has entries outside [0, inf): "
                "a belief holds probabilities")
        out.append((t, arr))
    return tuple(out)


def _decisions(episode: EpisodeRecord, n: int
               ) -> tuple[tuple[np.ndarray, np.ndarray], ...] | None:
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
    return tuple(out)


def _agents(index: int, state: Any, state_to_agents: StateToAgents,
            pos: Mapping[str, tuple[float, float]]) -> dict[str, str]:
    got = state_to_agents(state)
    if not isinstance(got, Mapping) or not got:
        raise EvidenceError(
            f"state_to_agents({format_value(state)}) returned {got!r}; expected a non-empty "
            "mapping of agent name -> node id")
    out: dict[str, str] = {}
    for name, node in got.items():
        if not isinstance(name, str) or not name:
            raise EvidenceError(
                f"state_to_agents({format_value(state)}) gave agent name {name!r}; names "
                "must be non-empty strings")
        if node_key(node) not in pos:
            raise EvidenceError(
                f"episode {index}: state {format_value(state)} puts {name!r} on node "
                f"{node!r}, which has no position")
        out[name] = node_key(node)
    return out


# -- histograms, sweeps, notes -----------------------------------------------------------

def check_histogram(entity: str, samples: RewardDistribution | Iterable[float],
                    bins: int | Sequence[float]) -> HistogramInput:
    """Samples (a distribution with samples, or numbers) binned by a count or by edges."""
    dist = samples if isinstance(samples, RewardDistribution) else \
        RewardDistribution.from_samples(samples)
    if dist.samples is None:
        raise EvidenceError(
            f"histogram {entity!r} needs reward samples; this distribution is a summary "
            f"(mean {dist.mean:g}, std {std_text(dist.std, 'g')}) only")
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
    return HistogramInput(dist, counts, edges)


def check_sweep(entity: str, xs: Iterable[int], ys: Iterable[float], label: str,
                timeline: str) -> SweepInput:
    """Integer x values, each once, on a timeline other than ``step``; a y per x, finite or
    NaN; a non-empty label."""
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
    return SweepInput(tuple(xi), tuple(yf), label, tl)


def check_text(entity: str, text: str, level: str) -> None:
    """A note must be a string at one of :data:`~famsec_rerun.style.TEXT_LEVELS`."""
    if not isinstance(text, str):
        raise ParameterError(f"text for {entity!r} must be a string, got {type(text).__name__}")
    if level not in TEXT_LEVELS:
        raise ParameterError(f"text level {level!r} must be one of {', '.join(TEXT_LEVELS)}")


def check_document(entity: str, markdown: str) -> None:
    """A document must be a string (Markdown)."""
    if not isinstance(markdown, str):
        raise ParameterError(
            f"document for {entity!r} must be a string, got {type(markdown).__name__}")
