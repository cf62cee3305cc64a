"""The abstract template of a surrogate fitted to data: everything but the learning.

:class:`SurrogateTemplate` implements ``fit``, ``predict``, ``save`` and ``load`` (training
data validation, standardisation, the domain check, the model file) and asks a subclass
only to turn standardised data into a JSON-able payload (``_fit_payload``), a payload into
a model (``_build``) and a model into standardised predictions
(``_predict_standardised``). A fitted surrogate always predicts from the model built from
its payload, so a saved and reloaded one predicts identically.
"""

from __future__ import annotations

import abc
import json
import os
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from ..components import Features, Surrogate, SurrogatePrediction
from ..errors import EvidenceError, FamsecError, StoreError
from ..input_errors import InputStoreError
from ..keys import canonical_json
from ..params import Param, ParamSpec
from .domain import FeatureDomain
from .fit_notes import FitNotes
from .metadata import SurrogateMetadata
from .model_file import ModelFile, read_model_file, write_model_file
from .scaling import Standardizer
from .threads import single_threaded
from .training_data import check_feature_names, validate_query, validate_training_data

__all__ = ["COMMON_PARAMS", "SurrogateTemplate"]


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


class SurrogateTemplate(Surrogate):
    """The abstract template of a surrogate fitted to data: validation, scaling, the domain
    check and the model file built in, the learning method left to the subclass.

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
            ) -> SurrogateTemplate:
        data = validate_training_data(X, mean, std, feature_names, min_tasks=self.min_tasks,
                                      owner=self.label())
        SurrogateMetadata.build(data, metadata, self.label())  # checks keys before fitting
        scalers = {"x": Standardizer.fit(data.X), "mean": Standardizer.fit(data.mean),
                   "std": Standardizer.fit(data.std)}
        with FitNotes() as notes, single_threaded():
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
        Xa = validate_query(X, st.metadata.feature_names, self.label())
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
             ) -> SurrogateTemplate:
        model = read_model_file(path)
        return cls._from_model_file(model, path, expect_features)

    @classmethod
    def _from_model_file(cls, model: ModelFile, path: str | os.PathLike[str],
                         expect_features: Sequence[str] | None) -> SurrogateTemplate:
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
        try:
            obj = cls(**model.params)
        except FamsecError as exc:
            raise InputStoreError(path, f"{exc} (refit the surrogate)",
                                  field="content.params") from None
        for name in _SCALERS:  # each scaler checked on its own, so its key is named
            width = len(model.metadata.feature_names) if name == "x" else 1
            try:
                scaler = Standardizer.from_json(model.scalers[name])
                if len(scaler.loc) != width:
                    raise ValueError(f"{len(scaler.loc)} columns, not {width} (one per "
                                     f"{'feature' if name == 'x' else 'target'})")
            except Exception as exc:
                raise InputStoreError(path, "missing" if name not in model.scalers else
                                      f"{exc}" if isinstance(exc, ValueError) else
                                      f"not a scaler ({type(exc).__name__}: {exc})",
                                      field=f"content.scalers.{name}", expected="the "
                                      "scalers famsec surrogate fit writes (refit it)") from None
        try:
            obj._restore(model.metadata, model.scalers, model.payload)
            obj._probe()
        except Exception as exc:  # a payload that passed its checksum but is not a model
            raise InputStoreError(path, f"a damaged {cls.name!r} model: its payload does not "
                                  f"rebuild or predict ({type(exc).__name__}: {exc})",
                                  field="content.payload", expected="the payload famsec "
                                  "surrogate fit writes (refit it)") from None
        return obj

    def _probe(self) -> None:
        """Predict once at the centre of the training domain: a restored model whose
        arrays have the wrong shapes fails here, at load, not in the middle of a run."""
        meta = self._state().metadata
        centre = (np.asarray(meta.feature_low) + np.asarray(meta.feature_high)) / 2.0
        pred = self.predict(centre[None, :])
        if pred.mean.shape != (1,) or not np.all(np.isfinite(pred.mean)) or \
                not np.all(np.isfinite(pred.std)):
            raise ValueError(f"it predicts mean {pred.mean!r}, std {pred.std!r} at the centre "
                             "of its training domain")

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


#: The scalers a model file holds: of the features, the means and the stds.
_SCALERS = ("x", "mean", "std")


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
