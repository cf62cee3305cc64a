"""The mlp surrogate (the paper's): accuracy, the forward pass, the layer parameter."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_mlp import MLPSurrogate
from famsec_mlp.surrogate import forward, parse_hidden
from scipy.stats import qmc
from sklearn.neural_network import MLPRegressor

from famsec_core.errors import ParameterError

#: Episode rewards span more than the means do; the uncertainty threshold is relative to r.
META = {"reward_range": (-1500.0, 2500.0)}


def f_mean(X):
    return 1000.0 * np.sin(np.pi * X[:, 0]) + 400.0 * X[:, 1]


def f_std(X):
    return 200.0 + 150.0 * X[:, 0] * X[:, 1]


def test_recovers_smooth_function():
    X = qmc.Halton(2, seed=0).random(48)
    rng = np.random.default_rng(1)
    mlp = MLPSurrogate(seed=0, n_members=3).fit(
        X, f_mean(X) + rng.normal(0, 15, len(X)), f_std(X) + rng.normal(0, 4, len(X)),
        ["a", "b"], metadata=META)
    Xt = 0.05 + 0.9 * qmc.Halton(2, seed=3).random(64)
    p = mlp.predict(Xt)
    # Tolerance: RMSE below 3% of each target's range on the interior.
    assert np.sqrt(np.mean((p.mean - f_mean(Xt)) ** 2)) < 0.03 * 1400
    assert np.sqrt(np.mean((p.std - f_std(Xt)) ** 2)) < 0.03 * 150 + 4.0
    assert p.in_domain.all()
    assert len(mlp._state().payload["mean"][0]["weights"]) == 4  # three hidden layers


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
@pytest.mark.parametrize("activation", ["tanh", "relu", "logistic"])
def test_forward_pass_matches_scikit_learn(activation):
    rng = np.random.default_rng(0)
    X, y = rng.random((30, 3)), rng.random(30)
    net = MLPRegressor(hidden_layer_sizes=(5, 4, 3), activation=activation, max_iter=50,
                       random_state=0, solver="lbfgs").fit(X, y)
    np.testing.assert_allclose(forward(net.coefs_, net.intercepts_, activation, X),
                               net.predict(X), rtol=1e-12, atol=1e-12)


def test_hidden_layers_parameter():
    assert parse_hidden("32, 16,8") == (32, 16, 8)
    with pytest.raises(ParameterError, match="comma-separated layer widths"):
        MLPSurrogate(hidden="32;32")
    with pytest.raises(ParameterError, match="at least one unit"):
        MLPSurrogate(hidden="4,0")
