"""Frozen value objects that flow between famsec's layers.

Everything here is immutable (``attrs`` frozen classes, read-only numpy arrays) and
serialises to plain JSON, so results can be stored, compared and reloaded.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from .errors import EvidenceError

__all__ = [
    "FACTOR_KINDS",
    "FACTOR_RANGES",
    "FactorRange",
    "FrozenMapping",
    "RewardRange",
    "Interval",
    "EpisodeRecord",
    "RewardDistribution",
    "VerbalScale",
    "FactorResult",
    "SelfConfidenceReport",
    "frozen_array",
    "to_jsonable",
]

#: The five FaMSeC factor kinds, in the order reports list them.
FACTOR_KINDS = ("x_I", "x_M", "x_Q", "x_O", "x_P")


@attrs.frozen
class FactorRange:
    """The range a factor kind's values lie in (SPEC section 1), open or closed at each end."""

    low: float
    high: float
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, value: object) -> bool:
        if not isinstance(value, (int, float, np.integer, np.floating)) or isinstance(value, bool):
            return False
        x = float(value)
        if not math.isfinite(x):
            return False
        above = x > self.low if self.low_open else x >= self.low
        below = x < self.high if self.high_open else x <= self.high
        return above and below

    def __str__(self) -> str:
        return (f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}"
                f"{')' if self.high_open else ']'}")


#: Factor kind -> the range of its values: x_Q in (0, 2), every other kind in [-1, 1].
FACTOR_RANGES: Mapping[str, FactorRange] = {
    "x_I": FactorRange(-1.0, 1.0),
    "x_M": FactorRange(-1.0, 1.0),
    "x_Q": FactorRange(0.0, 2.0, low_open=True, high_open=True),
    "x_O": FactorRange(-1.0, 1.0),
    "x_P": FactorRange(-1.0, 1.0),
}


def frozen_array(values: Any, dtype: Any = float) -> np.ndarray:
    """A read-only copy of ``values`` as a 1-D or n-D numpy array."""
    arr = np.array(values, dtype=dtype, copy=True)
    arr.setflags(write=False)
    return arr


class FrozenMapping(Mapping[str, Any]):
    """A read-only, picklable mapping (``MappingProxyType`` does not pickle)."""

    __slots__ = ("_data",)

    def __init__(self, data: Mapping[str, Any] | None = None) -> None:
        object.__setattr__(self, "_data", dict(data or {}))

    def __getitem__(self, key: str) -> Any:
        return self._data[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        return f"FrozenMapping({self._data!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Mapping) and dict(self.items()) == dict(other.items())

    __hash__ = None  # type: ignore[assignment]

    def __reduce__(self) -> tuple[Any, ...]:
        return (FrozenMapping, (self._data,))


def _frozen_mapping(value: Mapping[str, Any] | None) -> Mapping[str, Any]:
    return value if isinstance(value, FrozenMapping) else FrozenMapping(value)


def to_jsonable(value: Any) -> Any:
    """Recursively turn numpy values, mappings and tuples into JSON-able values."""
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return [to_jsonable(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if hasattr(value, "to_json") and callable(value.to_json):
        return value.to_json()
    return value


def _array_eq(a: Any, b: Any) -> bool:
    if a is None or b is None:
        return a is b
    return bool(np.array_equal(a, b))


@attrs.frozen
class RewardRange:
    """The global reward range ``r = high - low`` that scales x_Q (SPEC section 2)."""

    low: float = attrs.field(converter=float)
    high: float = attrs.field(converter=float)
    source: str = "given"

    def __attrs_post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high)):
            raise EvidenceError(
                f"reward range ({self.low}, {self.high}) must be finite numbers")
        if self.low >= self.high:
            raise EvidenceError(
                f"reward range low {self.low} must be below high {self.high} (LO < HI)")

    @property
    def width(self) -> float:
        return self.high - self.low

    @classmethod
    def spanning(cls, *distributions: RewardDistribution, source: str = "sweep") -> RewardRange:
        """The min and max over all samples of ``distributions`` (the authors' rule)."""
        samples = [d.samples for d in distributions if d.samples is not None]
        if not samples:
            raise EvidenceError("a spanning reward range needs distributions with samples")
        allv = np.concatenate(samples)
        return cls(float(allv.min()), float(allv.max()), source=source)

    def to_json(self) -> dict[str, Any]:
        return {"low": self.low, "high": self.high, "source": self.source}


@attrs.frozen
class Interval:
    """A confidence interval ``[low, high]`` at level ``level`` and how it was made."""

    low: float
    high: float
    level: float = 0.95
    method: str = "bootstrap"

    def __attrs_post_init__(self) -> None:
        if not 0.0 < self.level < 1.0:
            raise EvidenceError(f"interval level {self.level!r} must be in (0, 1)")
        if self.low > self.high:
            raise EvidenceError(f"interval low {self.low!r} is above high {self.high!r}")

    def __contains__(self, x: float) -> bool:
        return self.low <= x <= self.high

    def to_json(self) -> dict[str, Any]:
        return attrs.asdict(self)


@attrs.frozen
class EpisodeRecord:
    """One simulated episode: its total reward, length, outcome and (optionally) trace.

    ``outcome`` is the task's label (``exit``, ``caught``, ``timeout`` for the VIP
    escort). ``states``, ``actions`` and ``rewards`` are per step when recorded;
    ``decisions`` holds a solver's per-decision statistics (e.g. MCTS root Q values and
    visit counts) when asked for.
    """

    index: int
    reward: float
    discounted_return: float
    steps: int
    outcome: str
    states: tuple[Any, ...] | None = None
    actions: tuple[int, ...] | None = None
    rewards: tuple[float, ...] | None = None
    decisions: tuple[Mapping[str, Any], ...] | None = None

    def to_json(self) -> dict[str, Any]:
        return to_jsonable(attrs.asdict(self, recurse=False))

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> EpisodeRecord:
        def tup(x: Any) -> Any:
            if x is None:
                return None
            return tuple(tuple(v) if isinstance(v, list) else v for v in x)

        return cls(
            index=int(data["index"]), reward=float(data["reward"]),
            discounted_return=float(data["discounted_return"]), steps=int(data["steps"]),
            outcome=str(data["outcome"]), states=tup(data.get("states")),
            actions=tup(data.get("actions")), rewards=tup(data.get("rewards")),
            decisions=tuple(data["decisions"]) if data.get("decisions") is not None else None,
        )


def _check_samples(samples: Any) -> np.ndarray:
    arr = np.asarray(samples, dtype=float).ravel()
    if arr.size == 0:
        raise EvidenceError("reward samples are empty; at least one sample is needed")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise EvidenceError(
            f"reward sample {bad[0]} is {float(arr[bad[0]])!r}; rewards must be finite numbers")
    return frozen_array(arr)


@attrs.frozen
class RewardDistribution:
    """A distribution of episode rewards: samples (when simulated) or a Gaussian summary.

    ``std`` is the sample standard deviation with ``n - 1`` in the denominator (as the
    authors' Julia code computes it); a single sample has std 0. Surrogate predictions
    carry no samples, only ``mean`` and ``std``. ``provenance`` says where it came from
    (task and solver configuration, seed, package versions).
    """

    mean: float
    std: float
    samples: np.ndarray | None = attrs.field(default=None, eq=attrs.cmp_using(eq=_array_eq))
    provenance: Mapping[str, Any] = attrs.field(factory=dict, converter=_frozen_mapping,
                                                eq=False)
    episodes: tuple[EpisodeRecord, ...] | None = attrs.field(default=None, eq=False,
                                                             repr=False)

    def __attrs_post_init__(self) -> None:
        if not math.isfinite(self.mean):
            raise EvidenceError(f"distribution mean {self.mean!r} must be a finite number")
        if not math.isfinite(self.std) or self.std < 0:
            raise EvidenceError(
                f"distribution std {self.std!r} must be a finite number >= 0")

    @classmethod
    def from_samples(cls, samples: Iterable[float], *, provenance: Mapping[str, Any] | None
                     = None, episodes: Sequence[EpisodeRecord] | None = None
                     ) -> RewardDistribution:
        """Build from per-episode rewards; rejects empty, NaN or infinite samples."""
        arr = _check_samples(list(samples) if not isinstance(samples, np.ndarray) else samples)
        std = float(arr.std(ddof=1)) if arr.size > 1 else 0.0
        return cls(float(arr.mean()), std, arr, provenance or {},
                   tuple(episodes) if episodes is not None else None)

    @classmethod
    def gaussian(cls, mean: float, std: float, *, provenance: Mapping[str, Any] | None = None
                 ) -> RewardDistribution:
        """A summary-only distribution (e.g. a surrogate's prediction)."""
        return cls(float(mean), float(std), None, provenance or {})

    @property
    def n(self) -> int:
        """Number of samples (0 for a summary-only distribution)."""
        return 0 if self.samples is None else int(self.samples.size)

    def quantiles(self, qs: Sequence[float] = (0.05, 0.25, 0.5, 0.75, 0.95)) -> dict[float, float]:
        """Empirical quantiles (linear interpolation); needs samples."""
        if self.samples is None:
            raise EvidenceError("quantiles need samples; this distribution is a summary only")
        return {float(q): float(np.quantile(self.samples, q)) for q in qs}

    def outcome_counts(self) -> dict[str, int]:
        """Counts of episode outcomes (needs per-episode records)."""
        counts: dict[str, int] = {}
        for ep in self.episodes or ():
            counts[ep.outcome] = counts.get(ep.outcome, 0) + 1
        return counts

    def summary(self) -> dict[str, Any]:
        """Mean, std, n and quantiles, JSON-able."""
        out: dict[str, Any] = {"n": self.n, "mean": self.mean, "std": self.std}
        if self.samples is not None:
            out["quantiles"] = {str(k): v for k, v in self.quantiles().items()}
            out["min"] = float(self.samples.min())
            out["max"] = float(self.samples.max())
        if self.episodes:
            out["outcomes"] = self.outcome_counts()
        return out

    def to_json(self, *, episodes: bool = False) -> dict[str, Any]:
        out = self.summary()
        out["samples"] = None if self.samples is None else self.samples.tolist()
        out["provenance"] = to_jsonable(self.provenance)
        if episodes and self.episodes is not None:
            out["episodes"] = [e.to_json() for e in self.episodes]
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> RewardDistribution:
        episodes = data.get("episodes")
        eps = tuple(EpisodeRecord.from_json(e) for e in episodes) if episodes else None
        if data.get("samples") is not None:
            return cls.from_samples(data["samples"], provenance=data.get("provenance"),
                                    episodes=eps)
        return cls.gaussian(data["mean"], data["std"], provenance=data.get("provenance"))


@attrs.frozen
class VerbalScale:
    """Maps a factor value to words: the first ``(bound, label)`` with value <= bound.

    ``bounds`` ascend; ``strict`` marks bounds compared with ``<`` rather than ``<=``.
    Values above every bound get ``top``.
    """

    bounds: tuple[float, ...]
    labels: tuple[str, ...]
    top: str
    strict: tuple[bool, ...] = ()

    def __attrs_post_init__(self) -> None:
        if len(self.bounds) != len(self.labels):
            raise ValueError("a verbal scale needs one label per bound")
        if list(self.bounds) != sorted(self.bounds):
            raise ValueError("verbal scale bounds must ascend")
        if self.strict and len(self.strict) != len(self.bounds):
            raise ValueError("a verbal scale's strict flags need one entry per bound")
        if not all(isinstance(t, str) and t for t in (*self.labels, self.top)):
            raise ValueError("verbal scale labels must be non-empty strings")

    def to_json(self) -> dict[str, Any]:
        return {"bounds": list(self.bounds), "labels": list(self.labels), "top": self.top,
                "strict": list(self.strict)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> VerbalScale:
        return cls(tuple(float(b) for b in data["bounds"]), tuple(data["labels"]),
                   data["top"], tuple(bool(t) for t in data.get("strict") or ()))

    def label(self, value: float) -> str:
        if math.isnan(value):
            return "undefined"
        strict = self.strict or (False,) * len(self.bounds)
        for bound, label, lt in zip(self.bounds, self.labels, strict, strict=True):
            if (value < bound) if lt else (value <= bound):
                return label
        return self.top


@attrs.frozen
class FactorResult:
    """One factor's value with its verbal label and everything that produced it.

    ``inputs`` is the drill-down record (for x_Q: the means, stds, H2, f, q and the
    reward range). ``interval`` is an optional confidence interval. ``flags`` carries
    warnings that travel into the report (e.g. a surrogate queried outside its domain).
    """

    factor: str
    kind: str
    value: float
    label: str
    inputs: Mapping[str, Any] = attrs.field(factory=dict, converter=_frozen_mapping)
    params: Mapping[str, Any] = attrs.field(factory=dict, converter=_frozen_mapping)
    interval: Interval | None = None
    flags: tuple[str, ...] = ()

    def __attrs_post_init__(self) -> None:
        if self.kind not in FACTOR_KINDS:
            raise ValueError(f"factor kind {self.kind!r} is not one of {FACTOR_KINDS}")

    @property
    def in_range(self) -> bool:
        """Whether ``value`` lies in the range of its kind (:data:`FACTOR_RANGES`)."""
        return self.value in FACTOR_RANGES[self.kind]

    def to_json(self) -> dict[str, Any]:
        return {
            "factor": self.factor, "kind": self.kind, "value": to_jsonable(self.value),
            "label": self.label, "interval": self.interval.to_json() if self.interval else None,
            "inputs": to_jsonable(self.inputs), "params": to_jsonable(self.params),
            "flags": list(self.flags),
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> FactorResult:
        iv = data.get("interval")
        value = data["value"]
        return cls(
            factor=data["factor"], kind=data["kind"],
            value=float("nan") if value is None else float(value), label=data["label"],
            inputs=data.get("inputs") or {}, params=data.get("params") or {},
            interval=Interval(**iv) if iv else None, flags=tuple(data.get("flags") or ()),
        )


def _percent(level: float) -> str:
    """``0.95`` -> ``"95%"``, ``0.975`` -> ``"97.5%"`` (at most 4 significant digits)."""
    return f"{level * 100:.4g}%"


@attrs.frozen
class SelfConfidenceReport:
    """The factors for one task and solver: prints as a table, serialises to JSON."""

    task: Mapping[str, Any] = attrs.field(converter=_frozen_mapping)
    solver: Mapping[str, Any] = attrs.field(converter=_frozen_mapping)
    factors: tuple[FactorResult, ...] = attrs.field(converter=tuple)
    notes: tuple[str, ...] = ()

    def __getitem__(self, key: str) -> FactorResult:
        """The result for a factor kind (``"x_Q"``) or implementation name."""
        for f in self.factors:
            if key in (f.kind, f.factor):
                return f
        raise KeyError(f"no factor {key!r} in this report; it has "
                       + ", ".join(f.kind for f in self.factors))

    def __contains__(self, key: object) -> bool:
        return any(key in (f.kind, f.factor) for f in self.factors)

    def table(self) -> str:
        """A fixed-width table: kind, implementation, value, interval, label, flags.

        The interval column's header names the level when all intervals share one
        (``90% interval``); with several levels each cell names its own.
        """
        order = {k: i for i, k in enumerate(FACTOR_KINDS)}
        levels = {f.interval.level for f in self.factors if f.interval is not None}
        shared = len(levels) == 1
        header = f"{_percent(next(iter(levels)))} interval" if shared else "interval"
        rows = [("factor", "implementation", "value", header, "label")]
        for f in sorted(self.factors, key=lambda f: order[f.kind]):
            iv = "-"
            if f.interval is not None:
                iv = f"[{f.interval.low:.3f}, {f.interval.high:.3f}]"
                if not shared:
                    iv = f"{_percent(f.interval.level)} {iv}"
            label = f.label + (f"  ({'; '.join(f.flags)})" if f.flags else "")
            rows.append((f.kind, f.factor, f"{f.value:.3f}", iv, label))
        widths = [max(len(r[i]) for r in rows) for i in range(4)]
        lines = ["  ".join(c.ljust(w) for c, w in zip(r[:4], widths, strict=True)) + "  " + r[4]
                 for r in rows]
        lines.insert(1, "-" * min(max(len(x) for x in lines), 100))
        head = f"task: {self.task.get('name', '?')}   solver: {self.solver.get('name', '?')}"
        return "\n".join([head, *lines, *self.notes])

    def __str__(self) -> str:
        return self.table()

    def to_json(self) -> dict[str, Any]:
        return {"task": to_jsonable(self.task), "solver": to_jsonable(self.solver),
                "factors": [f.to_json() for f in self.factors], "notes": list(self.notes)}

    def dumps(self, **kwargs: Any) -> str:
        return json.dumps(self.to_json(), **kwargs)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> SelfConfidenceReport:
        return cls(task=data["task"], solver=data["solver"],
                   factors=tuple(FactorResult.from_json(f) for f in data["factors"]),
                   notes=tuple(data.get("notes") or ()))
