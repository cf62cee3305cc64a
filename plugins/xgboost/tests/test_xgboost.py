"""The xgboost surrogate: accuracy on a smooth function, JSON boosters, ensemble spread."""

from __future__ import annotations

import json

import numpy as np
import pytest
from famsec_xgboost import XGBoostSurrogate
from scipy.stats import qmc

from famsec_core.errors import ParameterError

#: Episode rewards span more than the means do; the uncertainty threshold is relative to r.
META = {"reward_range": (-1500.0, 2500.0)}


def f_mean(X):
    return 1000.0 * np.sin(np.pi * X[:, 0]) + 400.0 * X[:, 1]


def f_std(X):
    return 200.0 + 150.0 * X[:, 0] * X[:, 1]


@pytest.fixture(scope="module")
def fitted():
    X = qmc.Halton(2, seed=0).random(80)
    rng = np.random.default_rng(1)
    return XGBoostSurrogate(seed=0).fit(X, f_mean(X) + rng.normal(0, 15, len(X)),
                                        f_std(X) + rng.normal(0, 4, len(X)), ["a", "b"],
                                        metadata=META)


def test_recovers_smooth_function(fitted):
    Xt = 0.05 + 0.9 * qmc.Halton(2, seed=3).random(64)
    p = fitted.predict(Xt)
    # Trees are piecewise constant: tolerance RMSE below 6% of each target's range.
    assert np.sqrt(np.mean((p.mean - f_mean(Xt)) ** 2)) < 0.06 * 1400
    assert np.sqrt(np.mean((p.std - f_std(Xt)) ** 2)) < 0.06 * 150 + 4.0
    assert p.in_domain.all()


def test_boosters_are_stored_in_xgboost_json(fitted):
    payload = fitted._state().payload
    assert len(payload["mean"]) == len(payload["std"]) == fitted.options["n_members"]
    model = json.loads(payload["mean"][0])
    assert "learner" in model and "version" in model


def test_ensemble_spread_is_positive_and_seeded(fitted):
    p = fitted.predict([[0.3, 0.3]])
    assert p.mean_sd[0] > 0 and p.std_sd[0] > 0
    X = qmc.Halton(2, seed=0).random(30)
    other = XGBoostSurrogate(seed=1, n_estimators=50).fit(X, f_mean(X), f_std(X), ["a", "b"])
    same = XGBoostSurrogate(seed=0, n_estimators=50).fit(X, f_mean(X), f_std(X), ["a", "b"])
    again = XGBoostSurrogate(seed=0, n_estimators=50).fit(X, f_mean(X), f_std(X), ["a", "b"])
    assert same.predict(X) == again.predict(X)
    assert not np.array_equal(other.predict(X).mean, same.predict(X).mean)


def test_members_without_bagging_or_subsample_are_refused():
    with pytest.raises(ParameterError, match="same booster"):
        XGBoostSurrogate(bagging=False)
    XGBoostSurrogate(bagging=False, subsample=0.8)
