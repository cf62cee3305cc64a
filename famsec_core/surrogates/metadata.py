"""What a fitted surrogate records about its training data and where it came from."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import attrs

from ..converters import float_tuple, str_tuple
from ..errors import ParameterError
from ..values import FrozenMapping, RewardRange, to_jsonable
from ..versions import package_versions as _package_versions
from .training_data import TrainingData

__all__ = ["SurrogateMetadata", "package_versions"]

_PACKAGES = ("famsec", "numpy", "scipy", "scikit-learn", "xgboost", "xgboost-cpu")


def package_versions() -> dict[str, str]:
    """Versions of Python and of the packages a surrogate's numbers depend on."""
    return _package_versions(_PACKAGES)


def _reward_range(value: Any) -> RewardRange | None:
    if value is None or isinstance(value, RewardRange):
        return value
    if isinstance(value, Mapping):
        return RewardRange(value["low"], value["high"], source=value.get("source", "given"))
    low, high = value
    return RewardRange(low, high, source="given")


_METADATA_KEYS = ("reward_range", "trusted_solver", "task", "inputs", "dataset")


@attrs.frozen
class SurrogateMetadata:
    """What a fitted surrogate knows about where its training data came from.

    ``reward_range`` is (r_L, r_H), the min and max of all trusted episode rewards in the
    training data (the r of x_Q); ``trusted_solver`` and ``task`` are component
    configurations; ``inputs`` says how a new task's inputs are computed (see
    :mod:`famsec_core.datasets`); ``dataset`` is the training data's provenance.
    """

    feature_names: tuple[str, ...] = attrs.field(converter=str_tuple)
    feature_low: tuple[float, ...] = attrs.field(converter=float_tuple)
    feature_high: tuple[float, ...] = attrs.field(converter=float_tuple)
    n_train: int
    mean_range: tuple[float, float] = attrs.field(converter=float_tuple)
    std_range: tuple[float, float] = attrs.field(converter=float_tuple)
    reward_range: RewardRange | None = attrs.field(default=None, converter=_reward_range)
    trusted_solver: Mapping[str, Any] | None = None
    task: Mapping[str, Any] | None = None
    inputs: Mapping[str, Any] | None = None
    dataset: Mapping[str, Any] | None = None
    versions: Mapping[str, str] = attrs.field(factory=package_versions,
                                              converter=FrozenMapping)
    #: Warnings the fitting library raised (e.g. a hyperparameter at its bound).
    fit_notes: tuple[str, ...] = attrs.field(default=(), converter=str_tuple)

    @classmethod
    def build(cls, data: TrainingData, extra: Mapping[str, Any] | None,
              owner: str, fit_notes: Sequence[str] = ()) -> SurrogateMetadata:
        extra = dict(extra or {})
        unknown = sorted(set(extra) - set(_METADATA_KEYS))
        if unknown:
            raise ParameterError(f"{owner}: unknown metadata key(s) {', '.join(unknown)}; "
                                 f"known: {', '.join(_METADATA_KEYS)}")
        return cls(
            feature_names=data.feature_names, feature_low=data.X.min(axis=0),
            feature_high=data.X.max(axis=0), n_train=data.n,
            mean_range=(data.mean.min(), data.mean.max()),
            std_range=(data.std.min(), data.std.max()),
            reward_range=extra.get("reward_range"),
            trusted_solver=_json_copy(extra.get("trusted_solver")),
            task=_json_copy(extra.get("task")), inputs=_json_copy(extra.get("inputs")),
            dataset=_json_copy(extra.get("dataset")), fit_notes=tuple(fit_notes))

    @property
    def uncertainty_scale(self) -> tuple[float, str]:
        """The scale the uncertainty threshold is relative to, and its name."""
        if self.reward_range is not None:
            return self.reward_range.width, "the reward range r_H - r_L"
        return self.mean_range[1] - self.mean_range[0], "the training means' range"

    def to_json(self) -> dict[str, Any]:
        return {
            "feature_names": list(self.feature_names), "feature_low": list(self.feature_low),
            "feature_high": list(self.feature_high), "n_train": self.n_train,
            "mean_range": list(self.mean_range), "std_range": list(self.std_range),
            "reward_range": self.reward_range.to_json() if self.reward_range else None,
            "trusted_solver": self.trusted_solver, "task": self.task, "inputs": self.inputs,
            "dataset": self.dataset, "versions": dict(self.versions),
            "fit_notes": list(self.fit_notes)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> SurrogateMetadata:
        return cls(
            feature_names=data["feature_names"], feature_low=data["feature_low"],
            feature_high=data["feature_high"], n_train=int(data["n_train"]),
            mean_range=data["mean_range"], std_range=data["std_range"],
            reward_range=data.get("reward_range"),
            trusted_solver=data.get("trusted_solver"), task=data.get("task"),
            inputs=data.get("inputs"), dataset=data.get("dataset"),
            versions=data.get("versions") or {}, fit_notes=data.get("fit_notes") or ())


def _json_copy(value: Any) -> Any:
    return None if value is None else json.loads(json.dumps(to_jsonable(value),
                                                            allow_nan=False))
