"""The gp surrogate: accuracy on a smooth function, latent (not noisy) uncertainty."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_gp import GaussianProcessSurrogate
from scipy.stats import qmc
from sklearn.gaussian_process import GaussianProcessRegressor

from famsec_core.errors import ParameterError

#: Episode rewards span more than the means do; the uncertainty threshold is relative to r.
META = {"reward_range": (-1500.0, 2500.0)}


def f_mean(X):
    return 1000.0 * np.sin(np.pi * X[:, 0]) + 400.0 * X[:, 1]


def f_std(X):
    return 200.0 + 150.0 * X[:, 0] * X[:, 1]


@pytest.fixture(scope="module")
def fitted():
    X = qmc.Halton(2, seed=0).random(48)
    rng = np.random.default_rng(1)
    y_m = f_mean(X) + rng.normal(0, 15, len(X))
    y_s = f_std(X) + rng.normal(0, 4, len(X))
    gp = GaussianProcessSurrogate(seed=0).fit(X, y_m, y_s, ["a", "b"], metadata=META)
    return gp, X, y_m


def test_recovers_smooth_function(fitted):
    gp, _, _ = fitted
    Xt = 0.05 + 0.9 * qmc.Halton(2, seed=3).random(64)
    p = gp.predict(Xt)
    # Tolerance: RMSE below 2% of each target's range on the interior.
    assert np.sqrt(np.mean((p.mean - f_mean(Xt)) ** 2)) < 0.02 * 1400
    assert np.sqrt(np.mean((p.std - f_std(Xt)) ** 2)) < 0.02 * 150 + 2.0
    assert p.in_domain.all()


def test_reports_latent_sd_not_observation_noise(fitted):
    gp, X, y_m = fitted
    Xt = qmc.Halton(2, seed=5).random(16)
    p = gp.predict(Xt)
    # Rebuild scikit-learn's regressor with the fitted kernel: its return_std includes the
    # White noise; ours must equal sqrt(total variance - noise variance).
    h = gp._state().payload["mean"]
    st = gp._state()
    from famsec_gp.surrogate import _kernels

    _, full = _kernels(h)
    Z = st.x.transform(X)
    ref = GaussianProcessRegressor(full, alpha=gp.options["jitter"], optimizer=None).fit(
        Z, st.mean.transform(y_m[:, None])[:, 0])
    mu, sd_total = ref.predict(st.x.transform(Xt), return_std=True)
    scale = st.mean.scale[0]
    np.testing.assert_allclose(p.mean, st.mean.inverse(mu[:, None])[:, 0], rtol=1e-9)
    latent = np.sqrt(np.maximum(sd_total**2 - h["noise_level"], 0.0)) * scale
    np.testing.assert_allclose(p.mean_sd, latent, rtol=1e-5, atol=1e-6 * scale)
    assert np.all(p.mean_sd < sd_total * scale)


def test_uncertainty_grows_away_from_data(fitted):
    gp, _, _ = fitted
    near, far = gp.predict([[0.5, 0.5], [4.0, 4.0]]).mean_sd
    assert far > 10 * near


def test_bad_length_scale_bounds():
    with pytest.raises(ParameterError, match="length_scale_min 5.0 must be below"):
        GaussianProcessSurrogate(length_scale_min=5.0, length_scale_max=1.0)
