"""Strata: the surprise indices of rows with the same tie structure, compared separately.

Under a correct model every surprise index is Uniform(0, 1), whatever its row. A wrong
model need not push all rows the same way: on the VIP escort, a model with p_trans = 0.4
(the world's is 0.7) thinks the intended move the *least* likely on a node of degree 2,
so the world's frequent intended moves get small indices, and the *most* likely on a
node of degree 3, where they get large ones. Pooled, the two departures cancel. Grouped
by the model's tie structure (:func:`~famsec_core.surprise.tie_structure`,
the partition of [0, 1] its outcomes' indices fill) they do not: x_M's distance is the
observation-weighted mean of the strata's distances::

    omega2 = sum_g (n_g / n) omega2_g      ( >= the pooled distance, by convexity )

which is 0 exactly when every stratum is uniform, and each ``omega2_g`` is unbiased.
Strata smaller than ``min_size`` are pooled into one "other" stratum (a single left-over
observation joins the largest stratum). The uniformity test combines the strata's
Cramer-von Mises p-values with Fisher's method; the strata are independent under a
correct model (each index is uniform given the past).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np

from .uniformity import (
    cvm_p_value,
    cvm_parts,
    expected_cvm,
    expected_cvm_bootstrap,
    fisher_combination,
    omega2_hat_batch,
    to_confidence,
)

__all__ = ["ESTIMATES", "Strata", "assign_strata", "strata_from_ids", "WindowDistance",
           "window_distance", "stratum_tests", "stratified_bootstrap"]

#: How a stratum's distance is estimated: averaged over the tie randomisation, or from
#: the randomised surprise indices themselves.
ESTIMATES = ("expected", "randomised")

OTHER = "other"
UNKNOWN = "unknown"


@attrs.frozen
class Strata:
    """The stratum of each observation and a description of each stratum.

    ``index[i]`` is observation ``i``'s stratum; ``labels[g]`` is stratum ``g``'s tie
    structure (class masses, rounded to the resolution), ``"other"`` for the pooled
    small strata or ``"unknown"`` for observations whose model gave no structure.
    """

    index: np.ndarray = attrs.field(eq=False)
    labels: tuple[Any, ...]

    @property
    def count(self) -> int:
        return len(self.labels)

    def members(self) -> list[np.ndarray]:
        """Window positions of each stratum."""
        return [np.flatnonzero(self.index == g) for g in range(self.count)]


def assign_strata(structures: Sequence[tuple[float, ...] | None], *, resolution: float,
                  min_size: int) -> Strata:
    """Group observations by tie structure (masses rounded to multiples of ``resolution``).

    Strata are numbered in order of first appearance; those with fewer than ``min_size``
    observations are pooled into one "other" stratum, numbered last.
    """
    distinct: dict[tuple[float, ...] | None, int] = {}
    ids = np.array([distinct.setdefault(st, len(distinct)) for st in structures],
                   dtype=np.int64)
    return strata_from_ids(ids, list(distinct), resolution=resolution, min_size=min_size)


def strata_from_ids(ids: np.ndarray, structures: Sequence[tuple[float, ...] | None], *,
                    resolution: float, min_size: int) -> Strata:
    """:func:`assign_strata` for observations given as indices into ``structures``."""
    keys: dict[Any, int] = {}
    key_of = np.array([keys.setdefault(UNKNOWN if st is None else
                                       tuple(round(m / resolution) for m in st),
                                       len(keys)) for st in structures], dtype=np.int64)
    key_list = list(keys)
    kid = key_of[np.asarray(ids, dtype=np.int64)]
    uniq, first_pos, inverse = np.unique(kid, return_index=True, return_inverse=True)
    order = np.argsort(first_pos, kind="stable")  # renumber by first appearance
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    raw = rank[inverse.ravel()]
    counts = np.bincount(raw, minlength=uniq.size)
    firsts = uniq[order]  # key index of each raw stratum, in order of appearance
    big = np.flatnonzero(counts >= min_size)
    small = np.flatnonzero(counts < min_size)
    new = np.empty(uniq.size, dtype=np.int64)
    new[big] = np.arange(big.size)
    labels: list[Any] = [_label(key_list[firsts[g]], resolution) for g in big]
    if small.size:
        if counts[small].sum() == 1 and big.size:  # one left-over cannot form a stratum
            new[small] = int(np.argmax(counts[big]))
        else:
            new[small] = big.size
            labels.append(_label(key_list[firsts[small[0]]], resolution)
                          if small.size == 1 else OTHER)
    return Strata(new[raw], tuple(labels))


def _label(key: Any, resolution: float) -> Any:
    if key == UNKNOWN:
        return UNKNOWN
    return tuple(round(k * resolution, 12) for k in key)


@attrs.frozen
class WindowDistance:
    """The window's distance from uniform, overall and per stratum.

    ``omega2`` and ``plugin`` are the weighted means of the strata's unbiased and plug-in
    distances; ``per_stratum`` holds one ``(count, omega2, plugin)`` per stratum.
    """

    omega2: float
    plugin: float
    per_stratum: tuple[tuple[int, float, float], ...]


def window_distance(less: np.ndarray, tie: np.ndarray, si: np.ndarray, strata: Strata,
                    estimate: str) -> WindowDistance:
    """The stratified distance of a window (each stratum needs 2 or more observations)."""
    n = si.size
    per = []
    for pos in strata.members():
        if estimate == "expected":
            om, plug = expected_cvm(less[pos], tie[pos])
        else:
            _, plug, om = cvm_parts(si[pos])
        per.append((int(pos.size), float(om), float(plug)))
    omega2 = sum(c * o for c, o, _ in per) / n
    plugin = sum(c * p for c, _, p in per) / n
    return WindowDistance(float(omega2), float(plugin), tuple(per))


def stratum_tests(si: np.ndarray, strata: Strata) -> tuple[list[tuple[float, float]], float]:
    """Per stratum ``(CvM statistic, p-value)`` of the randomised indices, and Fisher's
    combination of the p-values."""
    out = []
    for pos in strata.members():
        t, _, _ = cvm_parts(si[pos])
        out.append((float(t), cvm_p_value(si[pos])))
    return out, fisher_combination(np.array([p for _, p in out]))


def stratified_bootstrap(less: np.ndarray, tie: np.ndarray, si: np.ndarray, strata: Strata,
                         estimate: str, half_distance: float, resamples: int,
                         rng: np.random.Generator, level: float) -> tuple[float, float]:
    """Basic (reflected) bootstrap interval of x_M, resampling within each stratum.

    A resample draws each stratum's observations with replacement (its size fixed), so
    the population it comes from has the plug-in distance; ``omega2* - plugin`` mimics the
    estimation error, and the interval for omega^2 ``[omega2 - e_hi, omega2 - e_lo]`` is
    mapped to x_M.
    """
    base = window_distance(less, tie, si, strata, estimate)
    total = np.zeros(resamples)
    for pos in strata.members():
        if estimate == "expected":
            om = expected_cvm_bootstrap(less[pos], tie[pos], resamples, rng)
        else:
            om = omega2_hat_batch(si[pos][rng.integers(0, pos.size, (resamples, pos.size))])
        total += pos.size * om
    errors = total / si.size - base.plugin
    tail = (1.0 - level) / 2.0
    e_lo, e_hi = np.quantile(errors, [tail, 1.0 - tail])
    return (float(to_confidence(base.omega2 - e_lo, half_distance)),
            float(to_confidence(base.omega2 - e_hi, half_distance)))
