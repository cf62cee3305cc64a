"""A distribution of episode rewards: simulated samples or a (predicted) Gaussian summary."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from ..errors import EvidenceError
from .episode import EpisodeRecord
from .episode_table import EpisodeRecords, EpisodeTable
from .frozen import frozen_array, frozen_mapping
from .jsonable import to_jsonable
from .surrogate_estimate import SurrogateEstimate

__all__ = ["RewardDistribution", "std_text"]

#: How a text or HTML table shows an undefined std (a single sample's).
UNDEFINED_STD = "n/a"


def std_text(std: float | None, spec: str = ".4g") -> str:
    """``std`` formatted with ``spec``, or ``n/a`` when it is undefined (None: one sample)."""
    return UNDEFINED_STD if std is None else format(std, spec)


def _array_eq(a: Any, b: Any) -> bool:
    if a is None or b is None:
        return a is b
    return bool(np.array_equal(a, b))


def _check_samples(samples: Any) -> np.ndarray:
    arr = np.asarray(samples, dtype=float).ravel()
    if arr.size == 0:
        raise EvidenceError("reward samples are empty; at least one sample is needed")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise EvidenceError(
            f"reward sample {bad[0]} is {float(arr[bad[0]])!r}; rewards must be finite numbers")
    return frozen_array(arr)


def _check_table(_instance: Any, _attribute: Any, value: Any) -> None:
    if value is not None and not isinstance(value, EpisodeTable):
        raise EvidenceError(f"episode table {value!r} must be an EpisodeTable or None")


def _as_table(episodes: Sequence[EpisodeRecord] | EpisodeTable | None) -> EpisodeTable | None:
    if episodes is None or isinstance(episodes, EpisodeTable):
        return episodes
    if isinstance(episodes, EpisodeRecords):
        return episodes.table
    return EpisodeTable.from_records(episodes)


def _check_prediction(_instance: Any, _attribute: Any, value: Any) -> None:
    if value is not None and not isinstance(value, SurrogateEstimate):
        raise EvidenceError(f"prediction {value!r} must be a SurrogateEstimate or None")


@attrs.frozen
class RewardDistribution:
    """A distribution of episode rewards: samples (when simulated) or a Gaussian summary.

    ``std`` is the sample standard deviation with ``n - 1`` in the denominator (as the
    authors' Julia code computes it); a single sample has none, so its ``std`` is None
    (``null`` in JSON; :func:`std_text` shows it as ``n/a``). Surrogate predictions
    carry no samples, only ``mean`` and ``std``, and ``prediction``: the surrogate's own
    uncertainty and domain (:class:`SurrogateEstimate`). ``provenance`` says where it
    came from (task and solver configuration, seed, package versions).

    Simulated runs keep their episodes as columns, ``table`` (an :class:`EpisodeTable`:
    per-episode rewards, returns, steps, outcome codes, and per-step data when recorded).
    ``episodes`` is a sequence view that builds an :class:`EpisodeRecord` when an episode
    is indexed or iterated; ``episode(i)`` builds one.
    """

    mean: float
    std: float | None
    samples: np.ndarray | None = attrs.field(default=None, eq=attrs.cmp_using(eq=_array_eq))
    provenance: Mapping[str, Any] = attrs.field(factory=dict, converter=frozen_mapping,
                                                eq=False)
    table: EpisodeTable | None = attrs.field(default=None, eq=False, repr=False,
                                             validator=_check_table)
    prediction: SurrogateEstimate | None = attrs.field(default=None,
                                                       validator=_check_prediction)

    def __attrs_post_init__(self) -> None:
        if not math.isfinite(self.mean):
            raise EvidenceError(f"distribution mean {self.mean!r} must be a finite number")
        one = self.samples is not None and self.samples.size == 1
        if self.std is None:
            if not one:
                raise EvidenceError(f"distribution std is None for {self.n} samples; only a "
                                    "single sample has no std")
        elif one:
            raise EvidenceError(f"distribution std {self.std!r} given for a single sample, "
                                "which has none; expected None")
        elif not math.isfinite(self.std) or self.std < 0:
            raise EvidenceError(
                f"distribution std {self.std!r} must be a finite number >= 0")
        if self.table is not None and self.table.n != self.n:
            raise EvidenceError(f"the episode table has {self.table.n} episodes for "
                                f"{self.n} samples; expected one per sample")

    @classmethod
    def from_samples(cls, samples: Iterable[float], *, provenance: Mapping[str, Any] | None
                     = None, episodes: Sequence[EpisodeRecord] | EpisodeTable | None = None
                     ) -> RewardDistribution:
        """Build from per-episode rewards; rejects empty, NaN or infinite samples.

        ``episodes``: one :class:`EpisodeRecord` per sample, or an :class:`EpisodeTable`.
        """
        arr = _check_samples(list(samples) if not isinstance(samples, np.ndarray) else samples)
        with np.errstate(over="ignore", invalid="ignore"):
            mean = float(arr.mean())
            std = float(arr.std(ddof=1)) if arr.size > 1 else None
        if not math.isfinite(mean) or (std is not None and not math.isfinite(std)):
            file = (provenance or {}).get("file")
            where = f" in {file}" if isinstance(file, str) else ""
            what = "mean" if not math.isfinite(mean) else "standard deviation"
            raise EvidenceError(
                f"the {arr.size} reward samples{where} (largest magnitude "
                f"{float(np.abs(arr).max()):g}) overflow: their {what} is beyond the largest "
                "float; rewards must be finite numbers whose mean and spread are finite "
                "floats too (magnitudes well below 1e308)")
        return cls(mean, std, arr, provenance or {}, _as_table(episodes))

    @classmethod
    def from_table(cls, table: EpisodeTable, *, provenance: Mapping[str, Any] | None = None
                   ) -> RewardDistribution:
        """Build from an :class:`EpisodeTable`; the samples are its episodes' rewards."""
        return cls.from_samples(table.reward, provenance=provenance, episodes=table)

    @classmethod
    def gaussian(cls, mean: float, std: float, *, provenance: Mapping[str, Any] | None = None,
                 prediction: SurrogateEstimate | None = None) -> RewardDistribution:
        """A summary-only distribution (e.g. a surrogate's prediction)."""
        if std is None:
            raise EvidenceError("distribution std is None for a summary without samples; "
                                "expected a finite number >= 0")
        return cls(float(mean), float(std), None, provenance or {}, prediction=prediction)

    @property
    def episodes(self) -> EpisodeRecords | None:
        """The episodes as :class:`EpisodeRecord` objects, built when read (None without a
        table)."""
        return None if self.table is None else EpisodeRecords(self.table)

    def episode(self, i: int) -> EpisodeRecord:
        """Episode ``i`` as an :class:`EpisodeRecord`; needs a table."""
        if self.table is None:
            raise EvidenceError("this distribution keeps no episodes")
        return self.table.record(i)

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
        """Counts of episode outcomes (empty without an episode table)."""
        return {} if self.table is None else self.table.outcome_counts()

    def summary(self) -> dict[str, Any]:
        """Mean, std (None for a single sample), n and quantiles, JSON-able."""
        out: dict[str, Any] = {"n": self.n, "mean": self.mean, "std": self.std}
        if self.samples is not None:
            out["quantiles"] = {str(k): v for k, v in self.quantiles().items()}
            out["min"] = float(self.samples.min())
            out["max"] = float(self.samples.max())
        if self.table is not None and self.table.n:
            out["outcomes"] = self.outcome_counts()
        return out

    def to_json(self, *, episodes: bool = False, arrays: bool = False) -> dict[str, Any]:
        """Summary, samples, provenance, prediction; with ``episodes`` also the episode
        table's columns (``episode_table``, :meth:`EpisodeTable.to_json`). ``arrays``: the
        samples and numeric columns stay numpy arrays (for the result store's writer)."""
        out = self.summary()
        out["samples"] = None if self.samples is None else \
            self.samples if arrays else self.samples.tolist()
        out["provenance"] = to_jsonable(self.provenance)
        if self.prediction is not None:
            out["prediction"] = self.prediction.to_json()
        if episodes and self.table is not None:
            out["episode_table"] = self.table.to_json(arrays=arrays)
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> RewardDistribution:
        """The inverse of :meth:`to_json`; also reads the record list (``episodes``) that
        famsec wrote before episode tables."""
        table = data.get("episode_table")
        episodes = data.get("episodes")
        eps: EpisodeTable | None = None
        if table is not None:
            eps = EpisodeTable.from_json(table)
        elif episodes:
            eps = EpisodeTable.from_records(EpisodeRecord.from_json(e) for e in episodes)
        samples = data.get("samples")
        if samples is not None:
            if isinstance(samples, np.ndarray) and samples.dtype != np.float64:
                raise EvidenceError(f"reward samples have dtype {samples.dtype}; expected "
                                    "float64")
            return cls.from_samples(samples, provenance=data.get("provenance"),
                                    episodes=eps)
        pred = data.get("prediction")
        return cls.gaussian(data["mean"], data["std"], provenance=data.get("provenance"),
                            prediction=SurrogateEstimate.from_json(pred) if pred else None)
