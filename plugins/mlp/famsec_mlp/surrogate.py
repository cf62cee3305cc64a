"""The paper's surrogate: fully connected networks for the trusted mean and std.

Two scikit-learn ``MLPRegressor`` networks, one for the mean and one for the std, each
with three hidden layers by default (the paper's section 5 uses "two generic deep neural
networks with three hidden layers"), on standardised inputs and targets. The
uncertainty comes from a small seeded ensemble: ``n_members`` pairs of networks, each
with its own initialisation seed and (by default) its own bootstrap resample of the
training tasks; prediction = members' average, uncertainty = members' sd (ddof 1).

Persistence stores each network's weight matrices and biases; prediction is a plain
numpy forward pass over them (the same one scikit-learn computes), used both after
fitting and after loading. scikit-learn and scipy are imported where they are used, so
loading the plugin registry stays cheap.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from famsec_core.params import Param
from famsec_core.surrogates import COMMON_PARAMS, SurrogateTemplate, ensemble_members

__all__ = ["MLPSurrogate", "parse_hidden", "forward"]

_TARGETS = ("mean", "std")


def _logistic(a: np.ndarray) -> np.ndarray:
    from scipy.special import expit  # the function scikit-learn's "logistic" uses

    return expit(a)


_ACTIVATIONS = {"tanh": np.tanh, "relu": lambda a: np.maximum(a, 0.0), "logistic": _logistic}


def parse_hidden(text: str) -> tuple[int, ...]:
    """``"32,32,32"`` -> ``(32, 32, 32)``; each layer needs at least one unit."""
    if not re.fullmatch(r"\s*\d+\s*(,\s*\d+\s*)*", text or ""):
        raise ValueError(f"got {text!r}; expected comma-separated layer widths such as "
                         "'32,32,32'")
    sizes = tuple(int(s) for s in text.split(","))
    if min(sizes) < 1:
        raise ValueError(f"got {text!r}; every hidden layer needs at least one unit")
    return sizes


def _check_hidden(text: str) -> None:
    parse_hidden(text)


def forward(weights: Sequence[np.ndarray], biases: Sequence[np.ndarray], activation: str,
            Z: np.ndarray) -> np.ndarray:
    """A fitted MLPRegressor's output for ``Z`` (hidden activation, identity output)."""
    act = _ACTIVATIONS[activation]
    a = Z
    for i, (W, b) in enumerate(zip(weights, biases, strict=True)):
        a = a @ W + b
        if i < len(weights) - 1:
            a = act(a)
    return a[:, 0]


class MLPSurrogate(SurrogateTemplate):
    """Two MLPRegressor networks (mean, std), uncertainty from a seeded ensemble."""

    name = "mlp"
    summary = ("the paper's surrogate: two fully connected networks (three hidden layers) "
               "for the trusted solver's reward mean and std; uncertainty = spread of a "
               "seeded ensemble")
    version = "1"
    min_tasks = 10
    params = COMMON_PARAMS.extend(
        Param("hidden", str, "16,16,16", "hidden layer widths, comma-separated (the paper: "
              "three hidden layers)", validator=_check_hidden),
        Param("activation", str, "tanh", "hidden-layer activation",
              choices=tuple(_ACTIVATIONS)),
        Param("solver", str, "lbfgs", "scikit-learn optimiser", choices=("lbfgs", "adam")),
        Param("alpha", float, 1e-3, "L2 penalty on the weights", low=0.0),
        Param("max_iter", int, 500, "optimiser iterations per network", low=1),
        Param("n_members", int, 5, "ensemble size (network pairs)", low=2),
        Param("bagging", bool, True, "fit each member on a bootstrap resample of the "
              "training tasks (otherwise members differ only by initialisation)"),
    )

    def _fit_payload(self, Z: np.ndarray, y_mean: np.ndarray, y_std: np.ndarray
                     ) -> dict[str, Any]:
        from sklearn.neural_network import MLPRegressor

        o = self.options
        members = ensemble_members(Z.shape[0], o["n_members"], o["seed"], o["bagging"])
        out: dict[str, Any] = {"activation": o["activation"], "mean": [], "std": []}
        for rows, seed in members:
            for target, y in zip(_TARGETS, (y_mean, y_std), strict=True):
                net = MLPRegressor(hidden_layer_sizes=parse_hidden(o["hidden"]),
                                   activation=o["activation"], solver=o["solver"],
                                   alpha=o["alpha"], max_iter=o["max_iter"],
                                   random_state=seed).fit(Z[rows], y[rows])
                out[target].append({"weights": [W.tolist() for W in net.coefs_],
                                    "biases": [b.tolist() for b in net.intercepts_]})
        return out

    def _build(self, payload: Mapping[str, Any]) -> dict[str, Any]:
        nets = {t: [([np.array(W, dtype=float) for W in m["weights"]],
                     [np.array(b, dtype=float) for b in m["biases"]]) for m in payload[t]]
                for t in _TARGETS}
        return {"activation": payload["activation"], **nets}

    def _predict_standardised(self, model: Mapping[str, Any], Z: np.ndarray
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        out = []
        for target in _TARGETS:
            preds = np.stack([forward(W, b, model["activation"], Z) for W, b in model[target]])
            out += [preds.mean(axis=0), preds.std(axis=0, ddof=1)]
        return out[0], out[1], out[2], out[3]
