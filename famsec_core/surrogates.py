"""Shared machinery of the surrogate plugins: validation, scaling, domain, file format.

A surrogate M*(T) learns the trusted solver's reward (mean, std) from named inputs (task
features plus any varied solver parameters). Everything that does not depend on the
learning method lives here, once:

- :func:`validate_training_data` -- NaN/inf features or targets, wrong feature count or
  names, too few training tasks, constant targets, negative std targets: one clear
  :class:`~famsec_core.errors.EvidenceError` before any fitting starts;
- :class:`Standardizer` -- per-column ``(x - loc) / scale`` for inputs and targets;
- :class:`FeatureDomain` -- per-feature training ranges with a relative tolerance;
- :class:`SurrogateMetadata` -- feature names and ranges, r_L and r_H, the trusted
  solver's configuration, how inputs are computed, package versions;
- the model file (:func:`write_model_file`, :func:`read_model_file`): one JSON document,
  no pickle, with a format version and a sha256 over its content;
- :class:`FittedSurrogate` -- the template the plugins subclass: it implements ``fit``,
  ``predict``, ``save`` and ``load`` and asks the subclass only to turn standardised data
  into a JSON-able payload (``_fit_payload``), a payload into a model (``_build``) and a
  model into standardised predictions (``_predict_standardised``). A fitted surrogate
  always predicts from the model built from its payload, so a saved and reloaded one
  predicts identically;
- :func:`ensemble_members` -- the seeded bootstrap resamples of ensemble surrogates.
"""

from __future__ import annotations

import abc
import contextlib
import hashlib
import json
import os
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import attrs
import numpy as np

from .components import Features, Surrogate, SurrogatePrediction
from .errors import EvidenceError, ParameterError, StoreError
from .params import Param, ParamSpec
from .store import atomic_write_text, canonical_json
from .values import FrozenMapping, RewardRange, to_jsonable
from .versions import package_versions as _package_versions

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "COMMON_PARAMS",
    "TrainingData",
    "validate_training_data",
    "check_feature_names",
    "Standardizer",
    "FeatureDomain",
    "SurrogateMetadata",
    "ModelFile",
    "package_versions",
    "write_model_file",
    "read_model_file",
    "FittedSurrogate",
    "load_surrogate",
    "ensemble_members",
    "member_seed",
    "single_threaded",
]

#: The ``format`` tag of every surrogate model file.
FORMAT = "famsec-surrogate"
#: Bumped whenever the file layout changes incompatibly; files of another version are refused.
FORMAT_VERSION = 1

#: Parameters every surrogate shares (each plugin extends this spec with its own).
COMMON_PARAMS = ParamSpec((
    Param("seed", int, 0, "seed of every random choice in fitting (same seed, same model)",
          low=0),
    Param("domain_tolerance", float, 0.05,
          "a query is out of domain when a feature lies more than this fraction of its "
          "training range outside that range", low=0.0),
    Param("uncertainty_threshold", float, 0.05,
          "a query is out of domain when the surrogate's own sd of the predicted mean or "
          "std exceeds this fraction of the reward range r_H - r_L (of the training means' "
          "range when no reward range is known)", low=0.0, low_open=True),
))

_PACKAGES = ("famsec", "numpy", "scipy", "scikit-learn", "xgboost", "xgboost-cpu")


# --------------------------------------------------------------------------- validation


@attrs.frozen
class TrainingData:
    """Validated training inputs ``X`` (n x d) and per-task mean and std targets."""

    X: np.ndarray = attrs.field(eq=False)
    mean: np.ndarray = attrs.field(eq=False)
    std: np.ndarray = attrs.field(eq=False)
    feature_names: tuple[str, ...]

    @property
    def n(self) -> int:
        return int(self.X.shape[0])


def _check_names(feature_names: Sequence[str], d: int) -> tuple[str, ...]:
    names = tuple(feature_names)
    if len(names) != d:
        raise EvidenceError(f"{len(names)} feature names {list(names)} for {d} feature "
                            "columns; give one name per column")
    for name in names:
        if not isinstance(name, str) or not name.strip():
            raise EvidenceError(f"feature name {name!r} must be a non-empty string")
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise EvidenceError(f"feature names must be unique; repeated: {', '.join(dupes)}")
    return names


def _first_bad(arr: np.ndarray) -> int | None:
    bad = np.flatnonzero(~np.isfinite(arr))
    return int(bad[0]) if bad.size else None


def validate_training_data(X: Any, mean: Any, std: Any, feature_names: Sequence[str], *,
                           min_tasks: int, owner: str = "surrogate") -> TrainingData:
    """Check training data before fitting; raise :class:`EvidenceError` naming the problem."""
    try:
        Xa = np.array(X, dtype=float)
        ma = np.array(mean, dtype=float).ravel()
        sa = np.array(std, dtype=float).ravel()
    except (TypeError, ValueError) as exc:
        raise EvidenceError(f"{owner}: training data must be numeric arrays ({exc})") from None
    if Xa.ndim != 2:
        raise EvidenceError(f"{owner}: features must be a 2-D array (tasks x features); got "
                            f"shape {Xa.shape}")
    n, d = Xa.shape
    names = _check_names(feature_names, d)
    if ma.shape[0] != n or sa.shape[0] != n:
        raise EvidenceError(f"{owner}: {n} training tasks but {ma.shape[0]} mean and "
                            f"{sa.shape[0]} std targets; give one of each per task")
    if n < min_tasks:
        raise EvidenceError(f"{owner} needs at least {min_tasks} training tasks; got {n}")
    flat = _first_bad(Xa.ravel())
    if flat is not None:
        i, j = divmod(flat, d)
        raise EvidenceError(f"{owner}: feature {names[j]!r} of training task {i} is "
                            f"{float(Xa[i, j])!r}; features must be finite numbers")
    for label, arr in (("mean", ma), ("std", sa)):
        i = _first_bad(arr)
        if i is not None:
            raise EvidenceError(f"{owner}: the {label} target of training task {i} is "
                                f"{float(arr[i])!r}; targets must be finite numbers")
    neg = np.flatnonzero(sa < 0)
    if neg.size:
        raise EvidenceError(f"{owner}: the std target of training task {int(neg[0])} is "
                            f"{float(sa[neg[0]])!r}; a standard deviation must be >= 0")
    for label, arr in (("mean", ma), ("std", sa)):
        if np.all(arr == arr[0]):
            raise EvidenceError(f"{owner}: all {n} {label} targets equal {float(arr[0])!r}; a "
                                "surrogate cannot learn from constant targets")
    if np.all(Xa == Xa[0]):
        raise EvidenceError(f"{owner}: every feature ({', '.join(names)}) is constant across "
                            "the training tasks; vary at least one input")
    return TrainingData(Xa, ma, sa, names)


def _check_query(X: Any, names: tuple[str, ...], owner: str) -> np.ndarray:
    try:
        Xa = np.array(X, dtype=float)
    except (TypeError, ValueError) as exc:
        raise EvidenceError(f"{owner}: query features must be numeric ({exc})") from None
    if Xa.ndim == 1:
        Xa = Xa[None, :]
    if Xa.ndim != 2 or Xa.shape[1] != len(names):
        raise EvidenceError(f"{owner}: queries need {len(names)} features "
                            f"({', '.join(names)}) per row; got shape {Xa.shape}")
    flat = _first_bad(Xa.ravel())
    if flat is not None:
        i, j = divmod(flat, len(names))
        raise EvidenceError(f"{owner}: feature {names[j]!r} of query {i} is {float(Xa[i, j])!r}; "
                            "features must be finite numbers")
    return Xa


def check_feature_names(expected: Sequence[str], got: Sequence[str], *, what: str) -> None:
    """Raise :class:`EvidenceError` unless ``got`` names the same features in order."""
    exp, have = tuple(expected), tuple(got)
    if exp == have:
        return
    missing = [n for n in exp if n not in have]
    extra = [n for n in have if n not in exp]
    detail = []
    if missing:
        detail.append("missing " + ", ".join(missing))
    if extra:
        detail.append("unexpected " + ", ".join(extra))
    if not detail:
        detail.append("same names in another order")
    raise EvidenceError(f"{what} has features ({', '.join(have)}) but ({', '.join(exp)}) are "
                        f"expected: {'; '.join(detail)}")


# --------------------------------------------------------------------------- scaling


def _floats(values: Any) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(values, dtype=float).ravel())


@attrs.frozen
class Standardizer:
    """Per-column ``z = (x - loc) / scale``; a constant column gets scale 1 (z = 0)."""

    loc: tuple[float, ...] = attrs.field(converter=_floats)
    scale: tuple[float, ...] = attrs.field(converter=_floats)

    @classmethod
    def fit(cls, values: np.ndarray) -> Standardizer:
        arr = np.asarray(values, dtype=float)
        arr = arr[:, None] if arr.ndim == 1 else arr
        loc = arr.mean(axis=0)
        scale = arr.std(axis=0)
        tiny = scale <= 1e-12 * np.maximum(np.abs(loc), 1.0)
        scale = np.where(tiny, 1.0, scale)
        return cls(loc, scale)

    def transform(self, values: np.ndarray) -> np.ndarray:
        return (np.asarray(values, dtype=float) - np.array(self.loc)) / np.array(self.scale)

    def inverse(self, z: np.ndarray) -> np.ndarray:
        return np.asarray(z, dtype=float) * np.array(self.scale) + np.array(self.loc)

    def to_json(self) -> dict[str, list[float]]:
        return {"loc": list(self.loc), "scale": list(self.scale)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Standardizer:
        return cls(data["loc"], data["scale"])


@attrs.frozen
class FeatureDomain:
    """The training range of each feature and the relative tolerance around it.

    A query is inside when every feature lies in ``[low - tol * w, high + tol * w]``
    with ``w = high - low``; for a feature that was constant in training,
    ``w = max(|value|, 1)``, so e.g. another network size is outside.
    """

    names: tuple[str, ...] = attrs.field(converter=tuple)
    low: tuple[float, ...] = attrs.field(converter=_floats)
    high: tuple[float, ...] = attrs.field(converter=_floats)
    tolerance: float = attrs.field(converter=float)

    @classmethod
    def from_data(cls, names: Sequence[str], X: np.ndarray, tolerance: float
                  ) -> FeatureDomain:
        return cls(tuple(names), X.min(axis=0), X.max(axis=0), tolerance)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        low, high = np.array(self.low), np.array(self.high)
        width = high - low
        width = np.where(width > 0, width, np.maximum(np.abs(low), 1.0))
        return low - self.tolerance * width, high + self.tolerance * width

    def check(self, X: np.ndarray) -> tuple[np.ndarray, list[list[str]]]:
        """Per row: inside or not, and a reason for each feature outside its range."""
        lo, hi = self.bounds()
        outside = (lo > X) | (hi < X)
        reasons: list[list[str]] = []
        for row, flags in zip(X, outside, strict=True):
            reasons.append([
                f"{self.names[j]} = {row[j]:.6g} is outside the training range "
                f"[{self.low[j]:.6g}, {self.high[j]:.6g}] (tolerance "
                f"{self.tolerance:g} of the range)" for j in np.flatnonzero(flags)])
        return ~outside.any(axis=1), reasons

    def to_json(self) -> dict[str, Any]:
        return {"names": list(self.names), "low": list(self.low), "high": list(self.high),
                "tolerance": self.tolerance}


# --------------------------------------------------------------------------- metadata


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
    training data (SPEC section 2); ``trusted_solver`` and ``task`` are component
    configurations; ``inputs`` says how a new task's inputs are computed (see
    :mod:`famsec_core.datasets`); ``dataset`` is the training data's provenance.
    """

    feature_names: tuple[str, ...] = attrs.field(converter=tuple)
    feature_low: tuple[float, ...] = attrs.field(converter=_floats)
    feature_high: tuple[float, ...] = attrs.field(converter=_floats)
    n_train: int
    mean_range: tuple[float, float] = attrs.field(converter=_floats)
    std_range: tuple[float, float] = attrs.field(converter=_floats)
    reward_range: RewardRange | None = attrs.field(default=None, converter=_reward_range)
    trusted_solver: Mapping[str, Any] | None = None
    task: Mapping[str, Any] | None = None
    inputs: Mapping[str, Any] | None = None
    dataset: Mapping[str, Any] | None = None
    versions: Mapping[str, str] = attrs.field(factory=package_versions,
                                              converter=FrozenMapping)
    #: Warnings the fitting library raised (e.g. a hyperparameter at its bound).
    fit_notes: tuple[str, ...] = attrs.field(default=(), converter=tuple)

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


# --------------------------------------------------------------------------- model file


def _hashed_text(content: Any) -> str:
    """The one serialisation the content hash is computed over (ASCII-only)."""
    return canonical_json(content, ascii=True)


@attrs.frozen
class ModelFile:
    """The content of a surrogate model file (everything the sha256 covers)."""

    surrogate: str
    surrogate_version: str
    params: Mapping[str, Any]
    metadata: SurrogateMetadata
    scalers: Mapping[str, Any]
    payload: Mapping[str, Any]

    def content(self) -> dict[str, Any]:
        return {"surrogate": self.surrogate, "surrogate_version": self.surrogate_version,
                "params": dict(self.params), "metadata": self.metadata.to_json(),
                "scalers": dict(self.scalers), "payload": dict(self.payload)}


def write_model_file(path: str | os.PathLike[str], model: ModelFile) -> None:
    """Write ``model`` as JSON with format tag, version and sha256, atomically."""
    content = model.content()
    text = _hashed_text(content)
    doc = {"format": FORMAT, "format_version": FORMAT_VERSION,
           "sha256": hashlib.sha256(text.encode("ascii")).hexdigest(), "content": content}
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(doc, indent=1, sort_keys=True, allow_nan=False))


def read_model_file(path: str | os.PathLike[str]) -> ModelFile:
    """Read and verify a model file: format tag, format version, then the sha256."""
    p = Path(path)
    if not p.exists():
        raise StoreError(f"surrogate model file {str(p)!r} does not exist")
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise StoreError(f"{str(p)!r} is not a famsec surrogate model file (not JSON: "
                         f"{exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise StoreError(f"{str(p)!r} is not a famsec surrogate model file (no "
                         f"'format': {FORMAT!r} tag)")
    version = doc.get("format_version")
    if version != FORMAT_VERSION:
        raise StoreError(f"{str(p)!r} was written in surrogate format version {version!r}; "
                         f"this famsec reads version {FORMAT_VERSION} only: refit the "
                         "surrogate with this version")
    content = doc.get("content")
    digest = hashlib.sha256(_hashed_text(content).encode("ascii")).hexdigest()
    if digest != doc.get("sha256"):
        raise StoreError(f"{str(p)!r} has been modified since it was written (its sha256 "
                         "does not match its content); refusing to load it")
    try:
        return ModelFile(content["surrogate"], str(content["surrogate_version"]),
                         content["params"], SurrogateMetadata.from_json(content["metadata"]),
                         content["scalers"], content["payload"])
    except (KeyError, TypeError, ValueError) as exc:
        raise StoreError(f"{str(p)!r} is missing part of a surrogate model ({exc})") from None


# --------------------------------------------------------------------------- ensembles


def member_seed(seed: int, member: int) -> int:
    """A 31-bit seed for ensemble member ``member``, derived from ``seed``."""
    state = np.random.SeedSequence(seed, spawn_key=(member,)).generate_state(1, np.uint32)
    return int(state[0] >> 1)


def ensemble_members(n: int, n_members: int, seed: int, bootstrap: bool
                     ) -> list[tuple[np.ndarray, int]]:
    """Per member: the training rows it sees and its model seed.

    With ``bootstrap`` each member fits a resample (with replacement) of the ``n``
    tasks, so the members' spread estimates the surrogate's sampling uncertainty; without
    it every member sees all rows and differs only by its seed.
    """
    out = []
    for m in range(n_members):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(m, 1)))
        rows = np.sort(rng.integers(0, n, size=n)) if bootstrap else np.arange(n)
        out.append((rows, member_seed(seed, m)))
    return out


# --------------------------------------------------------------------------- template


class FittedSurrogate(Surrogate):
    """A surrogate with validation, scaling, domain checks and persistence built in.

    Subclasses set ``name``, ``summary``, ``params`` (extending :data:`COMMON_PARAMS`)
    and ``min_tasks``, and implement the three model hooks. All hooks see standardised
    inputs ``Z`` and standardised targets; ``_predict_standardised`` returns
    ``(mean, mean_sd, std, std_sd)`` in standardised target units.
    """

    min_tasks: ClassVar[int] = 2

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._fitted: _Fitted | None = None

    # -- hooks ----------------------------------------------------------------------------
    @abc.abstractmethod
    def _fit_payload(self, Z: np.ndarray, y_mean: np.ndarray, y_std: np.ndarray
                     ) -> dict[str, Any]:
        """Fit on standardised data; return the JSON-able model state."""

    @abc.abstractmethod
    def _build(self, payload: Mapping[str, Any]) -> Any:
        """Turn a payload into the object ``_predict_standardised`` uses."""

    @abc.abstractmethod
    def _predict_standardised(self, model: Any, Z: np.ndarray
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Standardised (mean, mean_sd, std, std_sd) for standardised queries ``Z``."""

    # -- the Surrogate interface ----------------------------------------------------------
    @property
    def fitted(self) -> bool:
        return self._fitted is not None

    @property
    def metadata(self) -> SurrogateMetadata:
        return self._state().metadata

    @property
    def feature_names(self) -> tuple[str, ...]:
        return self._state().metadata.feature_names

    def fit(self, X: np.ndarray, mean: np.ndarray, std: np.ndarray,
            feature_names: Sequence[str], metadata: Mapping[str, Any] | None = None
            ) -> FittedSurrogate:
        data = validate_training_data(X, mean, std, feature_names, min_tasks=self.min_tasks,
                                      owner=self.label())
        SurrogateMetadata.build(data, metadata, self.label())  # checks keys before fitting
        scalers = {"x": Standardizer.fit(data.X), "mean": Standardizer.fit(data.mean),
                   "std": Standardizer.fit(data.std)}
        with _FitNotes() as notes, single_threaded():
            payload = self._fit_payload(scalers["x"].transform(data.X),
                                        scalers["mean"].transform(data.mean[:, None])[:, 0],
                                        scalers["std"].transform(data.std[:, None])[:, 0])
        meta = SurrogateMetadata.build(data, metadata, self.label(), notes.messages)
        # Round-trip through JSON so the fitted model is exactly the one a file reloads.
        payload = json.loads(canonical_json(payload))
        self._restore(meta, {k: v.to_json() for k, v in scalers.items()}, payload)
        return self

    def predict(self, X: np.ndarray) -> SurrogatePrediction:
        st = self._state()
        Xa = _check_query(X, st.metadata.feature_names, self.label())
        with single_threaded():
            m, m_sd, s, s_sd = self._predict_standardised(st.model, st.x.transform(Xa))
        mean = st.mean.inverse(np.asarray(m)[:, None])[:, 0]
        std = np.maximum(st.std.inverse(np.asarray(s)[:, None])[:, 0], 0.0)
        mean_sd = np.abs(np.asarray(m_sd, dtype=float)) * st.mean.scale[0]
        std_sd = np.abs(np.asarray(s_sd, dtype=float)) * st.std.scale[0]
        _in_range, reasons = st.domain.check(Xa)
        thr = float(self.options["uncertainty_threshold"])
        scale, scale_name = st.metadata.uncertainty_scale
        for i in range(Xa.shape[0]):
            for what, sd in (("mean", mean_sd[i]), ("std", std_sd[i])):
                if sd > thr * scale:
                    reasons[i].append(f"the surrogate's sd of the predicted {what}, {sd:.4g}, "
                                      f"exceeds {thr:g} x {scale_name} ({scale:.4g})")
        in_domain = np.array([not r for r in reasons], dtype=bool)
        return SurrogatePrediction(mean=mean, std=std, mean_sd=mean_sd, std_sd=std_sd,
                                   in_domain=in_domain,
                                   reasons=tuple("; ".join(r) for r in reasons))

    def predict_features(self, features: Features | Mapping[str, float]
                         | Sequence[Features | Mapping[str, float]]) -> SurrogatePrediction:
        """Predict from named inputs; the names must be exactly the training features."""
        rows = [features] if isinstance(features, (Features, Mapping)) else list(features)
        names = self.feature_names
        X = []
        for row in rows:
            mapping = row.as_dict() if isinstance(row, Features) else dict(row)
            if set(mapping) != set(names):
                check_feature_names(names, tuple(mapping), what="the query")
            X.append([mapping[n] for n in names])
        return self.predict(np.array(X, dtype=float))

    def save(self, path: str) -> None:
        st = self._state()
        write_model_file(path, ModelFile(self.name, self.version,
                                         self.params.to_json(self.options), st.metadata,
                                         st.scalers, st.payload))

    @classmethod
    def load(cls, path: str, expect_features: Sequence[str] | None = None
             ) -> FittedSurrogate:
        model = read_model_file(path)
        return cls._from_model_file(model, path, expect_features)

    @classmethod
    def _from_model_file(cls, model: ModelFile, path: str | os.PathLike[str],
                         expect_features: Sequence[str] | None) -> FittedSurrogate:
        where = repr(str(path))
        if model.surrogate != cls.name:
            raise StoreError(f"{where} holds a {model.surrogate!r} surrogate, not "
                             f"{cls.name!r}")
        if model.surrogate_version != cls.version:
            raise StoreError(f"{where} was written by {cls.name!r} surrogate version "
                             f"{model.surrogate_version}; this one is version {cls.version} "
                             "and may predict differently: refit it")
        if expect_features is not None:
            check_feature_names(expect_features, model.metadata.feature_names,
                                what=f"surrogate file {where}")
        obj = cls(**model.params)
        obj._restore(model.metadata, model.scalers, model.payload)
        return obj

    # -- internals ------------------------------------------------------------------------
    def _restore(self, meta: SurrogateMetadata, scalers: Mapping[str, Any],
                 payload: Mapping[str, Any]) -> None:
        domain = FeatureDomain(meta.feature_names, meta.feature_low, meta.feature_high,
                               self.options["domain_tolerance"])
        self._fitted = _Fitted(
            metadata=meta, scalers=dict(scalers), payload=dict(payload),
            x=Standardizer.from_json(scalers["x"]),
            mean=Standardizer.from_json(scalers["mean"]),
            std=Standardizer.from_json(scalers["std"]), domain=domain,
            model=self._build(payload))

    def _state(self) -> _Fitted:
        if self._fitted is None:
            raise EvidenceError(f"{self.label()} is not fitted; call fit() or load() first")
        return self._fitted


def single_threaded() -> contextlib.AbstractContextManager[Any]:
    """Limit BLAS/OpenMP to one thread (if threadpoolctl is installed).

    Surrogate matrices are small; on a busy machine (parallel simulation workers, other
    jobs) multi-threaded BLAS on them is up to ten times slower than one thread.
    """
    global _CONTROLLER
    if _CONTROLLER is None:
        try:
            from threadpoolctl import ThreadpoolController
        except ImportError:  # pragma: no cover - scikit-learn always brings it
            return contextlib.nullcontext()
        _CONTROLLER = ThreadpoolController()  # inspecting the libraries costs ~1 ms: once
    return _CONTROLLER.limit(limits=1)


_CONTROLLER: Any = None


class _FitNotes:
    """Collects the UserWarnings (e.g. sklearn's ConvergenceWarning) raised while fitting.

    Other warning categories are re-issued unchanged when the block ends.
    """

    def __enter__(self) -> _FitNotes:
        self._cm = warnings.catch_warnings(record=True)
        self._records = self._cm.__enter__()
        warnings.simplefilter("always", UserWarning)
        self.messages: list[str] = []
        return self

    def __exit__(self, *exc: Any) -> None:
        self._cm.__exit__(*exc)
        for rec in self._records:
            if issubclass(rec.category, UserWarning):
                text = f"{rec.category.__name__}: {str(rec.message).splitlines()[0]}"
                if text not in self.messages:
                    self.messages.append(text)
            else:
                warnings.warn_explicit(rec.message, rec.category, rec.filename, rec.lineno)


@attrs.frozen
class _Fitted:
    metadata: SurrogateMetadata
    scalers: dict[str, Any]
    payload: dict[str, Any]
    x: Standardizer
    mean: Standardizer
    std: Standardizer
    domain: FeatureDomain
    model: Any


def load_surrogate(path: str | os.PathLike[str], expect_features: Sequence[str] | None = None,
                   registry: Any = None) -> FittedSurrogate:
    """Load any surrogate file, finding its class in the registry by the stored name."""
    from .plugins import get_registry

    model = read_model_file(path)
    cls = (registry or get_registry()).get("surrogate", model.surrogate)
    if not issubclass(cls, FittedSurrogate):
        raise StoreError(f"surrogate {model.surrogate!r} does not use the famsec model file "
                         "format; load it with its own class")
    return cls._from_model_file(model, path, expect_features)
