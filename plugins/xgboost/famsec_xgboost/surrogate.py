"""Gradient-boosted-trees surrogate: a seeded bootstrap ensemble of XGBoost models.

Each of ``n_members`` members fits one booster for the trusted mean and one for the
trusted std on a bootstrap resample of the training tasks (its own seed). The prediction
is the members' average; the surrogate's uncertainty is the members' standard deviation
(ddof 1), the bootstrap estimate of the fitted function's sampling error. Quantile
objectives were not used: they estimate the spread of the per-task *targets* around the
function (the Monte-Carlo noise of each training point), not the uncertainty of the
fitted function itself, which is what x_Q's interval needs.

Persistence: each booster in XGBoost's own JSON model format, kept verbatim as a string
inside the famsec model file. xgboost is imported where it is used, so loading the
plugin registry stays cheap.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from famsec_core.errors import ParameterError
from famsec_core.params import Param
from famsec_core.surrogates import COMMON_PARAMS, SurrogateTemplate, ensemble_members

if TYPE_CHECKING:
    import xgboost as xgb

__all__ = ["XGBoostSurrogate"]

_TARGETS = ("mean", "std")


class XGBoostSurrogate(SurrogateTemplate):
    """XGBoost regression trees for mean and std, uncertainty from a bootstrap ensemble."""

    name = "xgboost"
    summary = ("gradient-boosted trees (XGBoost) of the trusted solver's reward mean and "
               "std; uncertainty = spread of a seeded bootstrap ensemble")
    version = "1"
    min_tasks = 10
    params = COMMON_PARAMS.extend(
        Param("n_members", int, 8, "ensemble size (boosters per target)", low=2),
        Param("bagging", bool, True, "fit each member on a bootstrap resample of the "
              "training tasks (otherwise members differ only by seed)"),
        Param("n_estimators", int, 300, "boosting rounds per booster", low=1),
        Param("learning_rate", float, 0.05, "shrinkage per round (eta)", low=0.0,
              low_open=True, high=1.0),
        Param("max_depth", int, 3, "maximum tree depth", low=1),
        Param("min_child_weight", float, 1.0, "minimum hessian sum per leaf", low=0.0),
        Param("subsample", float, 1.0, "row subsample per tree", low=0.0, low_open=True,
              high=1.0),
        Param("reg_lambda", float, 1.0, "L2 regularisation of leaf weights", low=0.0),
    )

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        if not self.options["bagging"] and self.options["subsample"] == 1.0:
            raise ParameterError(f"{self.label()}: with bagging=false and subsample=1 every "
                                 "ensemble member would be the same booster (no uncertainty); "
                                 "set bagging=true or subsample < 1")

    def _booster_params(self, seed: int) -> dict[str, Any]:
        o = self.options
        return {"objective": "reg:squarederror", "tree_method": "hist", "nthread": 1,
                "seed": seed, "eta": o["learning_rate"], "max_depth": o["max_depth"],
                "min_child_weight": o["min_child_weight"], "subsample": o["subsample"],
                "lambda": o["reg_lambda"], "verbosity": 0}

    def _fit_payload(self, Z: np.ndarray, y_mean: np.ndarray, y_std: np.ndarray
                     ) -> dict[str, Any]:
        import xgboost as xgb

        o = self.options
        members = ensemble_members(Z.shape[0], o["n_members"], o["seed"], o["bagging"])
        out: dict[str, Any] = {t: [] for t in _TARGETS}
        for rows, seed in members:
            for target, y in zip(_TARGETS, (y_mean, y_std), strict=True):
                dtrain = xgb.DMatrix(Z[rows], label=y[rows], nthread=1)
                booster = xgb.train(self._booster_params(seed), dtrain,
                                    num_boost_round=o["n_estimators"])
                out[target].append(booster.save_raw(raw_format="json").decode("utf-8"))
        return out

    def _build(self, payload: Mapping[str, Any]) -> dict[str, list[xgb.Booster]]:
        import xgboost as xgb

        models: dict[str, list[xgb.Booster]] = {}
        for target in _TARGETS:
            boosters = []
            for text in payload[target]:
                booster = xgb.Booster(params={"nthread": 1})
                booster.load_model(bytearray(text.encode("utf-8")))
                boosters.append(booster)
            models[target] = boosters
        return models

    def _predict_standardised(self, model: dict[str, list[xgb.Booster]], Z: np.ndarray
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        out = []
        for target in _TARGETS:
            preds = np.stack([b.inplace_predict(Z).astype(float) for b in model[target]])
            out += [preds.mean(axis=0), preds.std(axis=0, ddof=1)]
        return out[0], out[1], out[2], out[3]
