"""Adaptive episode counts: simulate in batches until every x_Q interval is narrow enough.

An :class:`AdaptiveEpisodes` rule says how: batches of ``batch`` episodes of the same run
seed, episodes ``[k B, (k + 1) B)`` for k = 0, 1, ... (the last one cut at ``cap``), so
that after N episodes every run holds exactly the episodes of a fixed-count run of N.
After each batch every x_Q is computed on everything simulated so far, with the reward
range as it stands then, and the rule stops at the first count where every x_Q interval's
half-width ``(high - low) / 2`` is at most ``target``, or at ``cap`` episodes.

:func:`run_batches` is the loop itself, given a function that simulates one batch and
returns the half-widths after it; the count it reaches depends only on those half-widths,
so on the seed, the rule and the declaration, never on how the batches were simulated.
:class:`AdaptiveOutcome` is what a run reports: the rule, the count reached, why it
stopped, each x_Q's episodes, half-width and whether it met the target, and every check.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from ..converters import item_tuple
from ..errors import ParameterError
from ..integers import MAX_EPISODES, check_integer
from ..values import EpisodeTable, FactorResult, RewardDistribution

__all__ = [
    "AdaptiveEpisodes", "BatchCheck", "XQPrecision", "AdaptiveOutcome", "run_batches",
    "half_width", "join_batches", "check_rule", "EPISODE_CAP", "STOPPED_BY",
    "DEFAULT_BATCH", "DEFAULT_CAP",
]

#: Flag code: the cap stopped an adaptive count before this x_Q's interval met the target.
EPISODE_CAP = "episode-cap"
#: Why an adaptive count stopped: every x_Q met the target, or the cap was reached.
STOPPED_BY = ("target", "cap")
#: Episodes per batch unless given.
DEFAULT_BATCH = 100
#: At most this many episodes per run unless given.
DEFAULT_CAP = 10_000


def _as_float(value: Any) -> Any:
    """An int target as a float; anything else is left for the check to judge."""
    return float(value) if isinstance(value, int) and not isinstance(value, bool) else value


def check_rule(target: Any, batch: Any, cap: Any, *,
               names: tuple[str, str, str] = ("adaptive target", "adaptive batch",
                                              "adaptive cap")) -> None:
    """Refuse a bad rule with one line naming the value (``names``: how to call the
    target, the batch and the cap in it, e.g. the command line's options)."""
    t_name, b_name, c_name = names
    if isinstance(target, bool) or not isinstance(target, (int, float)) \
            or not math.isfinite(target) or target <= 0:
        raise ParameterError(f"{t_name} {target!r} must be a finite number > 0: the largest "
                             "x_Q interval half-width to stop at (x_Q lies in (0, 2); e.g. "
                             "0.05)")
    check_integer(batch, b_name, 2, MAX_EPISODES, reason="episodes per batch; a std needs 2")
    check_integer(cap, c_name, int(batch), MAX_EPISODES,
                  reason=f"the most episodes per run: at least one batch of {batch}")


@attrs.frozen
class AdaptiveEpisodes:
    """Simulate in batches of ``batch`` episodes until every x_Q interval's half-width is at
    most ``target``, or ``cap`` episodes per run (the last batch is cut at the cap).

    Bad values are refused when the rule is made, with one line naming the value
    (:func:`check_rule`).
    """

    target: float = attrs.field(converter=_as_float)
    batch: int = DEFAULT_BATCH
    cap: int = DEFAULT_CAP

    def __attrs_post_init__(self) -> None:
        check_rule(self.target, self.batch, self.cap)

    def batches(self) -> Iterator[tuple[int, int]]:
        """``(first episode, episodes)`` of each batch, in order, up to the cap."""
        first = 0
        while first < self.cap:
            size = min(self.batch, self.cap - first)
            yield first, size
            first += size

    def decide(self, episodes: int, half_widths: Sequence[float | None]) -> str | None:
        """After ``episodes`` per run: ``"target"`` if every half-width is at most the
        target (a missing one, ``None``, is not), else ``"cap"`` at the cap, else
        ``None`` (simulate another batch)."""
        if half_widths and all(w is not None and w <= self.target for w in half_widths):
            return "target"
        if episodes >= self.cap:
            return "cap"
        return None

    def describe(self) -> str:
        return (f"batches of {self.batch} episodes until every x_Q interval's half-width "
                f"is at most {self.target:g}, at most {self.cap} episodes per run")

    def to_json(self) -> dict[str, Any]:
        return {"target": self.target, "batch": self.batch, "cap": self.cap}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> AdaptiveEpisodes:
        return cls(float(data["target"]), int(data["batch"]), int(data["cap"]))


def half_width(result: FactorResult | None) -> float | None:
    """``(high - low) / 2`` of a factor's interval; ``None`` without a result or interval."""
    if result is None or result.interval is None:
        return None
    return (result.interval.high - result.interval.low) / 2.0


#: Provenance keys of one batch that do not describe the joined run.
_BATCH_ONLY = ("first_episode", "episodes", "wall_time_s", "store", "chunks")


def join_batches(batches: Sequence[RewardDistribution]) -> RewardDistribution:
    """Consecutive batches of one run (episodes ``0 ..``, in order) as one run.

    Its samples and episode records are those of a fixed-count run of as many episodes;
    its provenance is the first batch's with ``episodes`` the total, ``wall_time_s``
    summed, and ``batches``: each batch's first episode, episodes and whether the result
    store served it.
    """
    if not batches:
        raise ParameterError("join_batches needs at least one batch")
    expected = 0
    for b in batches:
        first = int(b.provenance.get("first_episode", 0))
        if b.samples is None or first != expected:
            raise ParameterError(f"batch starting at episode {first} does not follow episode "
                                 f"{expected - 1}; batches must be consecutive runs with "
                                 "samples, from episode 0")
        expected = first + b.n
    head = batches[0].provenance
    prov: dict[str, Any] = {k: v for k, v in head.items() if k not in _BATCH_ONLY}
    prov["episodes"] = expected
    prov["wall_time_s"] = round(sum(float(b.provenance.get("wall_time_s", 0.0))
                                    for b in batches), 6)
    prov["batches"] = [{"first_episode": int(b.provenance.get("first_episode", 0)),
                        "episodes": b.n,
                        "store_hit": bool((b.provenance.get("store") or {}).get("hit", False))}
                       for b in batches]
    samples = np.concatenate([b.samples for b in batches if b.samples is not None])
    table = None
    if all(b.table is not None for b in batches):
        table = EpisodeTable.concatenate([b.table for b in batches if b.table is not None])
    return RewardDistribution.from_samples(samples, provenance=prov, episodes=table)


def _width_json(w: float | None) -> float | None:
    return None if w is None or not math.isfinite(w) else float(w)


@attrs.frozen
class BatchCheck:
    """The check after one batch: episodes per run so far and each x_Q's half-width
    (``None`` where x_Q could not be computed yet), in the order of the candidates."""

    episodes: int
    half_widths: tuple[float | None, ...] = attrs.field(converter=item_tuple)

    def to_json(self) -> dict[str, Any]:
        return {"episodes": self.episodes,
                "half_widths": [_width_json(w) for w in self.half_widths]}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> BatchCheck:
        return cls(int(data["episodes"]), tuple(data["half_widths"]))


@attrs.frozen
class XQPrecision:
    """One x_Q of an adaptive run: its candidate and task point, the episodes it used,
    its final half-width and whether that met the target."""

    label: str
    point: str
    episodes: int
    half_width: float | None
    reached: bool

    def describe(self, target: float) -> str:
        hw = "no interval" if self.half_width is None else f"half-width {self.half_width:.3f}"
        return (f"{self.episodes} episodes, {hw}: target {target:g} reached" if self.reached
                else f"{self.episodes} episodes, {hw}: stopped by the cap before the target "
                     f"{target:g}")

    def to_json(self) -> dict[str, Any]:
        return {"label": self.label, "point": self.point, "episodes": self.episodes,
                "half_width": _width_json(self.half_width), "reached": self.reached}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> XQPrecision:
        hw = data.get("half_width")
        return cls(data["label"], data["point"], int(data["episodes"]),
                   None if hw is None else float(hw), bool(data["reached"]))


@attrs.frozen
class AdaptiveOutcome:
    """What an adaptive count did: the rule, the episodes per run it reached, whether the
    target or the cap stopped it, each x_Q's precision and the check after every batch."""

    rule: AdaptiveEpisodes
    episodes: int
    stopped_by: str = attrs.field(validator=attrs.validators.in_(STOPPED_BY))
    precisions: tuple[XQPrecision, ...] = attrs.field(converter=item_tuple)
    checks: tuple[BatchCheck, ...] = attrs.field(converter=item_tuple)

    def describe(self) -> str:
        """One line: the rule and where it stopped."""
        why = "every x_Q met the target" if self.stopped_by == "target" else \
            "the cap stopped it before every x_Q met the target"
        return (f"adaptive episode counts ({self.rule.describe()}): {self.episodes} "
                f"episodes per run after {len(self.checks)} batch(es); {why}")

    def precision(self, label: str, point: str) -> XQPrecision | None:
        """The precision of the x_Q of candidate ``label`` at task point ``point``."""
        for p in self.precisions:
            if (p.label, p.point) == (label, point):
                return p
        return None

    def to_json(self) -> dict[str, Any]:
        return {"rule": self.rule.to_json(), "episodes": self.episodes,
                "stopped_by": self.stopped_by,
                "precisions": [p.to_json() for p in self.precisions],
                "checks": [c.to_json() for c in self.checks]}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> AdaptiveOutcome:
        return cls(AdaptiveEpisodes.from_json(data["rule"]), int(data["episodes"]),
                   data["stopped_by"],
                   tuple(XQPrecision.from_json(p) for p in data["precisions"]),
                   tuple(BatchCheck.from_json(c) for c in data["checks"]))


def run_batches(rule: AdaptiveEpisodes,
                simulate_batch: Callable[[int, int], Sequence[float | None]]
                ) -> tuple[tuple[BatchCheck, ...], str]:
    """Call ``simulate_batch(first, episodes)`` for each batch of ``rule`` in order, each
    returning every x_Q's half-width after it, until ``rule.decide`` stops; returns every
    check and why it stopped (``"target"`` or ``"cap"``)."""
    if not isinstance(rule, AdaptiveEpisodes):
        raise ParameterError(f"adaptive {rule!r} must be an AdaptiveEpisodes(target, batch, "
                             "cap) or None")
    checks: list[BatchCheck] = []
    for first, size in rule.batches():
        widths = tuple(simulate_batch(first, size))
        checks.append(BatchCheck(first + size, widths))
        stop = rule.decide(first + size, widths)
        if stop is not None:
            return tuple(checks), stop
    raise AssertionError("the batches end at the cap, where decide() stops")  # unreachable
