"""How far a window of surprise indices is from Uniform(0, 1), and its map to [-1, 1].

The distance is the Cramer-von Mises one, ``omega^2 = int_0^1 (G(t) - t)^2 dt`` for the
distribution function ``G`` of the surprise indices (0 exactly when the model is right).
From a window ``u_1 <= .. <= u_n`` (sorted), with the empirical distribution ``G_n``::

    T       = 1/(12 n) + sum_i (u_i - (2i - 1)/(2n))^2        the CvM test statistic (n W^2)
    W^2     = T / n                                            plug-in estimate of omega^2
    J       = sum_{i<n} (i/n) (1 - i/n) (u_{i+1} - u_i)          int G_n (1 - G_n) dt
    omega2  = W^2 - J / (n - 1)                                unbiased for omega^2 (n >= 2)

``E[W^2] = omega^2 + (1/n) int G (1 - G) dt``; the correction removes that window-size
term exactly, so the estimate means the same for every window size: only its noise
shrinks with n (the bootstrap interval shows it). The map to [-1, 1]::

    x_M = 2 * 2^(-(max(omega2, 0) / d_half^2)) - 1

is +1 at no departure, falls monotonically, passes 0 at ``omega = d_half`` and tends to
-1; it is flat at 0, so noise in a correct model's estimate hardly moves it.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

__all__ = ["cvm_parts", "cvm_batch", "omega2_hat", "omega2_hat_batch", "to_confidence",
           "uniformity_tests", "bootstrap_confidence", "CVM_CRITICAL_5PCT",
           "half_distance_for_detection"]


def cvm_parts(u: np.ndarray) -> tuple[float, float, float]:
    """``(T, W^2, omega2)`` of one window (``n >= 2``)."""
    s = np.sort(np.asarray(u, dtype=float))
    n = s.size
    if n < 2:
        raise ValueError(f"the Cramer-von Mises distance needs at least 2 values, got {n}")
    i = np.arange(1, n + 1)
    t = 1.0 / (12.0 * n) + float(np.sum((s - (2 * i - 1) / (2.0 * n)) ** 2))
    g = i[:-1] / n
    j = float(np.sum(g * (1.0 - g) * np.diff(s)))
    w2 = t / n
    return t, w2, w2 - j / (n - 1)


def omega2_hat(u: np.ndarray) -> float:
    """The unbiased estimate of ``omega^2`` (may be slightly negative by chance)."""
    return cvm_parts(u)[2]


def cvm_batch(windows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(T, omega2)`` of each row of a 2-D array of windows (all of one length n >= 2)."""
    s = np.sort(np.asarray(windows, dtype=float), axis=1)
    n = s.shape[1]
    i = np.arange(1, n + 1)
    t = 1.0 / (12.0 * n) + np.sum((s - (2 * i - 1) / (2.0 * n)) ** 2, axis=1)
    g = i[:-1] / n
    j = np.sum(g * (1.0 - g) * np.diff(s, axis=1), axis=1)
    return t, t / n - j / (n - 1)


def omega2_hat_batch(windows: np.ndarray) -> np.ndarray:
    """``omega2`` of each row of a 2-D array of windows (all of one length n >= 2)."""
    return cvm_batch(windows)[1]


def to_confidence(omega2: float | np.ndarray, half_distance: float) -> float | np.ndarray:
    """``2 * 2^(-max(omega2, 0) / half_distance^2) - 1``: +1 at no departure, 0 at the half
    distance, towards -1 beyond."""
    excess = np.maximum(np.asarray(omega2, dtype=float), 0.0) / half_distance ** 2
    out = 2.0 * np.exp2(-excess) - 1.0
    return float(out) if np.ndim(out) == 0 else out


def uniformity_tests(u: np.ndarray) -> dict[str, float]:
    """Cramer-von Mises and Kolmogorov-Smirnov tests of Uniform(0, 1) (statistics, p-values)."""
    cvm = stats.cramervonmises(u, "uniform")
    ks = stats.kstest(u, "uniform")
    return {"cvm_statistic": float(cvm.statistic), "p_value": float(cvm.pvalue),
            "ks_statistic": float(ks.statistic), "ks_p_value": float(ks.pvalue)}


def bootstrap_confidence(u: np.ndarray, half_distance: float, resamples: int,
                         rng: np.random.Generator, level: float = 0.95
                         ) -> tuple[float, float]:
    """Basic (reflected) bootstrap interval of x_M over resampled windows of the same size.

    A resample is drawn from the window's empirical distribution ``G_n``, whose own
    distance from uniform is the plug-in ``W^2``, so ``omega2* - W^2`` mimics the
    estimation error ``omega2 - omega^2``; the interval for ``omega^2`` is
    ``[omega2 - e_hi, omega2 - e_lo]`` (error quantiles ``e``), mapped to x_M.
    """
    n = len(u)
    _, w2, est = cvm_parts(u)
    idx = rng.integers(0, n, size=(resamples, n))
    errors = omega2_hat_batch(np.asarray(u)[idx]) - w2
    tail = (1.0 - level) / 2.0
    e_lo, e_hi = np.quantile(errors, [tail, 1.0 - tail])
    return (float(to_confidence(est - e_lo, half_distance)),
            float(to_confidence(est - e_hi, half_distance)))


#: Upper 5% point of the limiting Cramer-von Mises distribution (Anderson and Darling 1952).
CVM_CRITICAL_5PCT = 0.46136


def half_distance_for_detection(window: int) -> float:
    """The distance ``omega`` whose expected CvM statistic at ``window`` observations equals
    the 5% critical value: ``sqrt((T_crit - 1/6) / window)``.

    ``E[T] = n omega^2 + int G(1 - G) dt ~= n omega^2 + 1/6`` for a small departure, so this
    is the departure a window of that size just notices. ``window = 100`` gives 0.0543,
    the default half distance.
    """
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window}")
    return math.sqrt((CVM_CRITICAL_5PCT - 1.0 / 6.0) / window)
