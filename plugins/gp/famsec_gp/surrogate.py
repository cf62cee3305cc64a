"""Gaussian-process surrogate: one GP for the trusted mean, one for the trusted std.

Kernel: ``C * RBF(per-dimension length scales) + White`` on standardised inputs and
targets, hyperparameters by maximum marginal likelihood (scikit-learn). The reported
uncertainty is the *latent* function's predictive sd, from the kernel without its
White term: the surrogate's uncertainty about the trusted solver's mean (or std) at a
task, not the scatter of the per-task training estimates around it.

Persistence stores the fitted kernel hyperparameters, the standardised training inputs
and the weights ``alpha = K^-1 y``; loading rebuilds the Cholesky factor from them, and a
freshly fitted model predicts through that same rebuilt state, so fitted and reloaded
models predict identically.

scipy and scikit-learn are imported inside the methods that use them, so loading the
plugin registry stays cheap.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np

from famsec_core.errors import ParameterError
from famsec_core.params import Param
from famsec_core.surrogates import COMMON_PARAMS, SurrogateTemplate

__all__ = ["GaussianProcessSurrogate"]

_TARGETS = ("mean", "std")


@attrs.frozen
class _LatentGP:
    """A fitted GP in closed form: predictive mean and latent sd at new inputs."""

    X: np.ndarray
    weights: np.ndarray
    L: np.ndarray
    signal: Any

    def predict(self, Z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        from scipy.linalg import solve_triangular

        Ks = self.signal(Z, self.X)
        mean = Ks @ self.weights
        v = solve_triangular(self.L, Ks.T, lower=True, check_finite=False)
        var = self.signal.diag(Z) - np.einsum("ij,ij->j", v, v)
        return mean, np.sqrt(np.maximum(var, 0.0))


def _kernels(h: Mapping[str, Any]) -> tuple[Any, Any]:
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    signal = ConstantKernel(h["constant"], "fixed") * RBF(np.array(h["length_scale"]), "fixed")
    return signal, signal + WhiteKernel(h["noise_level"], "fixed")


class GaussianProcessSurrogate(SurrogateTemplate):
    """scikit-learn GaussianProcessRegressor (ARD RBF + White) for mean and std."""

    name = "gp"
    summary = ("Gaussian process (per-dimension RBF + white noise) of the trusted solver's "
               "reward mean and std; uncertainty = latent predictive sd")
    version = "1"
    min_tasks = 5
    params = COMMON_PARAMS.extend(
        Param("n_restarts", int, 2, "extra random restarts of the marginal-likelihood "
              "optimiser (seeded by seed)", low=0),
        Param("min_noise", float, 1e-6, "lower bound of the White noise level, in "
              "standardised target units (variance)", low=0.0, low_open=True),
        Param("length_scale_min", float, 1e-2, "lower bound of each RBF length scale, in "
              "standardised input units", low=0.0, low_open=True),
        Param("length_scale_max", float, 1e3, "upper bound of each RBF length scale",
              low=0.0, low_open=True),
        Param("jitter", float, 1e-10, "added to the kernel matrix diagonal (scikit-learn's "
              "alpha)", low=0.0),
    )

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        lo, hi = self.options["length_scale_min"], self.options["length_scale_max"]
        if lo >= hi:
            raise ParameterError(f"{self.label()}: length_scale_min {lo!r} must be below "
                                 f"length_scale_max {hi!r}")

    def _fit_payload(self, Z: np.ndarray, y_mean: np.ndarray, y_std: np.ndarray
                     ) -> dict[str, Any]:
        from scipy.linalg import cho_solve
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

        o = self.options
        out: dict[str, Any] = {"X": Z.tolist(), "jitter": o["jitter"]}
        for target, y in zip(_TARGETS, (y_mean, y_std), strict=True):
            kernel = (ConstantKernel(1.0, (1e-3, 1e3))
                      * RBF(np.ones(Z.shape[1]), (o["length_scale_min"], o["length_scale_max"]))
                      + WhiteKernel(1e-2, (o["min_noise"], 1e1)))
            gp = GaussianProcessRegressor(kernel, alpha=o["jitter"], normalize_y=False,
                                          n_restarts_optimizer=o["n_restarts"],
                                          random_state=o["seed"]).fit(Z, y)
            k = gp.kernel_
            hyper = {"constant": float(k.k1.k1.constant_value),
                     "length_scale": np.atleast_1d(k.k1.k2.length_scale).astype(float).tolist(),
                     "noise_level": float(k.k2.noise_level),
                     "log_marginal_likelihood": float(gp.log_marginal_likelihood_value_)}
            _, full = _kernels(hyper)
            L = _cholesky(full, Z, o["jitter"])
            hyper["weights"] = cho_solve((L, True), y, check_finite=False).tolist()
            out[target] = hyper
        return out

    def _build(self, payload: Mapping[str, Any]) -> dict[str, _LatentGP]:
        X = np.array(payload["X"], dtype=float)
        models = {}
        for target in _TARGETS:
            h = payload[target]
            signal, full = _kernels(h)
            models[target] = _LatentGP(X, np.array(h["weights"], dtype=float),
                                       _cholesky(full, X, payload["jitter"]), signal)
        return models

    def _predict_standardised(self, model: dict[str, _LatentGP], Z: np.ndarray
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        m, m_sd = model["mean"].predict(Z)
        s, s_sd = model["std"].predict(Z)
        return m, m_sd, s, s_sd


def _cholesky(kernel: Any, X: np.ndarray, jitter: float) -> np.ndarray:
    from scipy.linalg import cholesky

    K = kernel(X)
    K[np.diag_indices_from(K)] += jitter
    return cholesky(K, lower=True, check_finite=False)
