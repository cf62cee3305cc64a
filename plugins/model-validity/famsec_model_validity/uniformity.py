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
shrinks with n (the bootstrap interval shows it). ``omega2`` is the U-statistic
``sum_{i != j} h(u_i, u_j) / (n (n - 1))`` with ``h(x, y) = int (1[x <= t] - t)(1[y <= t] - t) dt``.

:func:`expected_cvm` averages it over the tie randomisation: observation ``i``'s surprise
index is uniform on ``[less_i, less_i + tie_i]``, with distribution function ``F_i``, so
with ``S = sum_i F_i`` and ``Q = sum_i F_i^2``::

    E[omega2] = int_0^1 (S(t)^2 - Q(t)) / (n (n - 1)) - 2 t S(t) / n + t^2 dt

exactly (pairs ``i != j`` are independent given the observations), computed piecewise
(``S`` is linear and ``Q`` quadratic between the interval ends; two-point Gauss-Legendre
is exact there) in ``O(n log n)``. It estimates the same distance with less noise and
does not depend on the draws. The map to [-1, 1]::

    x_M = 2 * 2^(-(max(omega2, 0) / d_half^2)) - 1

is +1 at no departure, falls monotonically, passes 0 at ``omega = d_half`` and tends to
-1; it is flat at 0, so noise in a correct model's estimate hardly moves it.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["cvm_parts", "cvm_batch", "omega2_hat", "omega2_hat_batch", "expected_cvm",
           "expected_cvm_resampled", "expected_cvm_bootstrap",
           "to_confidence", "uniformity_tests", "cvm_p_value", "fisher_combination",
           "bootstrap_confidence", "CVM_CRITICAL_5PCT", "POINT_WIDTH",
           "half_distance_for_detection"]

#: Tie intervals narrower than this are treated as a point at their centre by
#: :func:`expected_cvm` (keeps its prefix sums of ``1 / tie^2`` well conditioned; the
#: change in the estimate is of the order of the width).
POINT_WIDTH = 1e-6

_GL = 1.0 / math.sqrt(3.0)  # two-point Gauss-Legendre nodes at mid +- half / sqrt(3)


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


def expected_cvm(less: np.ndarray, tie: np.ndarray) -> tuple[float, float]:
    """``(E[omega2], plug-in)`` of a window whose surprise indices are uniform on
    ``[less_i, less_i + tie_i]`` (``tie_i = 0``: a point at ``less_i``), ``n >= 2``.

    ``E[omega2]`` is the unbiased distance ``omega2`` averaged over the tie randomisation;
    the plug-in is ``int (S(t) / n - t)^2 dt``, the distance of the mixture of the
    observations' distributions (the population a bootstrap resamples from). With every
    ``tie_i = 0`` the first equals :func:`omega2_hat` of ``less``.
    """
    a = np.asarray(less, dtype=float).ravel()
    b = np.minimum(a + np.asarray(tie, dtype=float).ravel(), 1.0)
    n = a.size
    if n < 2:
        raise ValueError(f"the Cramer-von Mises distance needs at least 2 values, got {n}")
    point = b - a < POINT_WIDTH
    a = np.where(point, 0.5 * (a + b), a)
    b = np.where(point, a, b)
    x = np.unique(np.clip(np.concatenate(([0.0, 1.0], a, b)), 0.0, 1.0))
    lo, hi = x[:-1], x[1:]
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    t = np.concatenate((mid - half * _GL, mid + half * _GL))
    weight = np.concatenate((half, half))
    done = np.searchsorted(np.sort(b), t).astype(float)  # observations with F_i(t) = 1
    ca, cb = a[~point], b[~point]
    if ca.size:
        inv = 1.0 / (cb - ca)
        terms = np.stack((inv, ca * inv, inv * inv, ca * inv * inv, ca * ca * inv * inv))
        sums = []
        for ends in (ca, cb):  # prefix sums over intervals started (ended) before t
            order = np.argsort(ends, kind="stable")
            cum = np.concatenate((np.zeros((5, 1)), np.cumsum(terms[:, order], axis=1)), axis=1)
            sums.append(cum[:, np.searchsorted(ends[order], t)])
        s1, sa, s2, sa2, saa = sums[0] - sums[1]
    else:
        s1 = sa = s2 = sa2 = saa = np.zeros_like(t)
    big_s = done + t * s1 - sa
    big_q = done + t * t * s2 - 2.0 * t * sa2 + saa
    est = (big_s * big_s - big_q) / (n * (n - 1.0)) - 2.0 * t * big_s / n + t * t
    plug = (big_s / n - t) ** 2
    return float(weight @ est), float(weight @ plug)


class _IntervalTable:
    """The distinct tie intervals of a window, their distribution functions at the
    window's quadrature nodes, and each observation's interval.

    Every resample's breakpoints are among the window's, so a resample's ``S`` and ``Q``
    are its counts of each distinct interval times these distribution functions, exactly.
    """

    def __init__(self, less: np.ndarray, tie: np.ndarray) -> None:
        a = np.asarray(less, dtype=float).ravel()
        b = np.minimum(a + np.asarray(tie, dtype=float).ravel(), 1.0)
        point = b - a < POINT_WIDTH
        a = np.where(point, 0.5 * (a + b), a)
        b = np.where(point, a, b)
        self.a, self.b = a, b
        pairs, which = np.unique(np.stack((a, b), axis=1), axis=0, return_inverse=True)
        self.which = which.ravel()
        self.size = pairs.shape[0]
        self._pairs = pairs
        self._f: np.ndarray | None = None

    def _nodes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        pa, pb = self._pairs[:, 0], self._pairs[:, 1]
        x = np.unique(np.clip(np.concatenate(([0.0, 1.0], pa, pb)), 0.0, 1.0))
        lo, hi = x[:-1], x[1:]
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        t = np.concatenate((mid - half * _GL, mid + half * _GL))
        width = pb - pa
        with np.errstate(divide="ignore", invalid="ignore"):
            f = np.where(width[:, None] > 0.0,
                         np.clip((t[None, :] - pa[:, None]) / width[:, None], 0.0, 1.0),
                         (t[None, :] >= pb[:, None]).astype(float))
        return t, np.concatenate((half, half)), f

    def estimate(self, counts: np.ndarray) -> np.ndarray:
        """``E[omega2]`` of resamples given by their counts of each distinct interval
        (shape ``(B, size)``, each row summing to the resample size m >= 2)."""
        t, weight, f = self._nodes()
        m = counts.sum(axis=1, keepdims=True)
        big_s = counts @ f
        big_q = counts @ (f * f)
        est = (big_s * big_s - big_q) / (m * (m - 1.0)) - 2.0 * t * big_s / m + t * t
        return est @ weight

    def single(self, idx: np.ndarray) -> float:
        return expected_cvm(self.a[idx], self.b[idx] - self.a[idx])[0]


def expected_cvm_resampled(less: np.ndarray, tie: np.ndarray, resamples: np.ndarray,
                           max_table: int = 256) -> np.ndarray:
    """:func:`expected_cvm`'s ``E[omega2]`` of each resample ``less[r], tie[r]`` for the
    rows ``r`` of the index array ``resamples`` (shape ``(B, m)``, ``m >= 2``).

    Windows with at most ``max_table`` distinct intervals are done in one batch (see
    :class:`_IntervalTable`); larger ones loop over the resamples.
    """
    idx = np.asarray(resamples, dtype=np.int64)
    table = _IntervalTable(less, tie)
    if table.size > max_table:
        return np.array([table.single(r) for r in idx])
    flat = (np.arange(idx.shape[0])[:, None] * table.size + table.which[idx]).ravel()
    counts = np.bincount(flat, minlength=idx.shape[0] * table.size).astype(float)
    return table.estimate(counts.reshape(idx.shape[0], table.size))


def expected_cvm_bootstrap(less: np.ndarray, tie: np.ndarray, resamples: int,
                           rng: np.random.Generator, max_table: int = 256) -> np.ndarray:
    """``E[omega2]`` of ``resamples`` bootstrap resamples of the window (drawn with
    replacement, of the window's size ``m >= 2``).

    With at most ``max_table`` distinct intervals a resample is drawn as its counts of
    each (multinomial with the window's frequencies, the same distribution as drawing
    indices), so the cost does not grow with ``m``; otherwise indices are drawn one
    resample at a time.
    """
    table = _IntervalTable(less, tie)
    m = table.which.size
    if table.size > max_table:
        return np.array([table.single(rng.integers(0, m, m)) for _ in range(resamples)])
    freq = np.bincount(table.which, minlength=table.size) / m
    counts = rng.multinomial(m, freq, size=resamples).astype(float)
    return table.estimate(counts)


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
    from scipy import stats

    cvm = stats.cramervonmises(u, "uniform")
    ks = stats.kstest(u, "uniform")
    return {"cvm_statistic": float(cvm.statistic), "p_value": float(cvm.pvalue),
            "ks_statistic": float(ks.statistic), "ks_p_value": float(ks.pvalue)}


def cvm_p_value(u: np.ndarray) -> float:
    """The Cramer-von Mises test's p-value for Uniform(0, 1) (scipy; needs 2 or more values)."""
    from scipy import stats

    return float(stats.cramervonmises(np.asarray(u, dtype=float), "uniform").pvalue)


def fisher_combination(p_values: np.ndarray) -> float:
    """Fisher's combined p-value of independent tests: ``X = -2 sum log p`` against
    chi-square with ``2k`` degrees of freedom (a p-value of 0 gives 0)."""
    from scipy import stats

    p = np.asarray(p_values, dtype=float)
    if p.size == 1:
        return float(p[0])
    if np.any(p <= 0.0):
        return 0.0
    return float(stats.chi2.sf(-2.0 * float(np.log(p).sum()), 2 * p.size))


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
