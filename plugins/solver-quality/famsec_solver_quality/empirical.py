"""x_Q with H2 computed on the empirical distributions (shared binning).

The paper's form assumes both reward distributions are Gaussian. VIP-escort rewards are
often bimodal (exit vs. caught), where two distributions with different shapes can share
a mean and std. This estimator bins both samples on ONE shared grid and uses the
histogram's Bhattacharyya coefficient::

    p_j, q_j = fraction of trusted / candidate episodes in bin j
    H2       = 1 - sum_j sqrt(p_j q_j)

then the same ``q = sgn(dmu) f^alpha sqrt(H2)`` and ``x_Q = L / (1 + exp(-k q))``.

Binning rule (documented in docs/solver-quality.md): equal-width bins spanning the global reward
range [r_L, r_H] (widened to cover every sample if some fall outside), ``bins`` of them,
by default Rice's rule ``ceil(2 n^(1/3))`` on the smaller sample. Tying the grid to the
reward range makes H2 invariant to shifting and scaling rewards (with r) and gives every
candidate in a sweep the same grid; equal widths keep the narrow exit/caught modes apart.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from famsec_core import (
    EvidenceError,
    FactorResult,
    Interval,
    Param,
    ParameterError,
    SolverQualityEvidence,
)
from famsec_core.stats import bootstrap, percentile_interval, row_counts

from .solver_quality import SolverQualityBase, solver_quality, solver_quality_from_h2

__all__ = [
    "rice_bins",
    "shared_bin_edges",
    "bin_index",
    "hellinger2_binned",
    "hellinger2_empirical",
    "EmpiricalSolverQualityFactor",
]


def rice_bins(n: int) -> int:
    """Rice's rule: ``ceil(2 n^(1/3))`` bins for ``n`` samples (at least 2)."""
    if n < 1:
        raise ParameterError(f"rice_bins needs n >= 1, got {n!r}")
    return max(2, math.ceil(2.0 * n ** (1.0 / 3.0) - 1e-9))


def _samples(name: str, x: Any) -> np.ndarray:
    arr = np.asarray(x, dtype=float).ravel()
    if arr.size == 0:
        raise EvidenceError(f"{name} samples are empty; at least one sample is needed")
    if not np.all(np.isfinite(arr)):
        raise EvidenceError(f"{name} samples hold {float(arr[~np.isfinite(arr)][0])!r}; rewards "
                            "must be finite numbers")
    return arr


def shared_bin_edges(a: Any, b: Any, low: float, high: float, bins: int | None = None
                     ) -> np.ndarray:
    """Equal-width edges over ``[min(low, a, b), max(high, a, b)]``, shared by a and b."""
    a, b = _samples("first", a), _samples("second", b)
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise EvidenceError(f"reward range ({low!r}, {high!r}) must be finite with low < high")
    m = rice_bins(min(a.size, b.size)) if bins is None else int(bins)
    if m < 1:
        raise ParameterError(f"bins = {bins!r}; expected an integer >= 1")
    lo = min(low, float(a.min()), float(b.min()))
    hi = max(high, float(a.max()), float(b.max()))
    return np.linspace(lo, hi, m + 1)


def bin_index(x: Any, edges: np.ndarray) -> np.ndarray:
    """Bin of each value: ``[e_j, e_j+1)``, the last bin closed; outside values clip."""
    m = len(edges) - 1
    return np.clip(np.searchsorted(edges, np.asarray(x, dtype=float), side="right") - 1,
                   0, m - 1)


def hellinger2_binned(counts_a: Any, counts_b: Any) -> np.ndarray:
    """``1 - sum_j sqrt(p_j q_j)`` for histograms on one grid (row-wise over the last axis)."""
    ca, cb = np.asarray(counts_a, dtype=float), np.asarray(counts_b, dtype=float)
    if ca.shape != cb.shape:
        raise EvidenceError(f"histograms of shapes {ca.shape} and {cb.shape} do not share a "
                            "grid")
    if np.any(ca < 0) or np.any(cb < 0):
        raise EvidenceError("histogram counts must be >= 0")
    sa, sb = ca.sum(axis=-1, keepdims=True), cb.sum(axis=-1, keepdims=True)
    if np.any(sa == 0) or np.any(sb == 0):
        raise EvidenceError("a histogram is empty")
    # sum sqrt(ca cb) / sqrt(sa sb): exact for identical integer histograms (BC = 1).
    bc = np.sqrt(ca * cb).sum(axis=-1) / np.sqrt(sa * sb)[..., 0]
    return np.clip(1.0 - bc, 0.0, 1.0)


def hellinger2_empirical(a: Any, b: Any, low: float, high: float, bins: int | None = None
                         ) -> float:
    """Squared Hellinger distance of two samples on their shared grid (see module doc)."""
    edges = shared_bin_edges(a, b, low, high, bins)
    m = len(edges) - 1
    ca = np.bincount(bin_index(a, edges), minlength=m)
    cb = np.bincount(bin_index(b, edges), minlength=m)
    return float(hellinger2_binned(ca, cb))


class EmpiricalSolverQualityFactor(SolverQualityBase):
    """x_Q with H2 on the empirical distributions (shared equal-width bins).

    Needs samples for both solvers; for a summary-only (surrogate) trusted distribution
    use ``solver-quality``. The interval resamples both sets of episodes independently
    and re-bins each resample on the same grid.
    """

    name = "solver-quality-empirical"
    summary = "x_Q with H2 on the empirical distributions (shared equal-width binning)"
    params = SolverQualityBase.params.extend(
        Param("bins", int, None, "equal-width bins over the reward range; none: Rice's "
              "rule ceil(2 n^(1/3)) on the smaller sample", low=1, high=1_000_000,
              nullable=True),
    )

    def compute(self, evidence: SolverQualityEvidence) -> FactorResult:
        t, c, rr = evidence.trusted, evidence.candidate, evidence.reward_range
        if t.samples is None or c.samples is None:
            who = "trusted" if t.samples is None else "candidate"
            raise EvidenceError(f"{self.label()} needs reward samples for both solvers, but "
                                f"the {who} distribution is a summary only; use "
                                "'solver-quality' for a summary (surrogate) distribution")
        o, m = self.options, self._mapping()
        r = rr.width
        edges = shared_bin_edges(t.samples, c.samples, rr.low, rr.high, o["bins"])
        nb = len(edges) - 1
        bt, bc = bin_index(t.samples, edges), bin_index(c.samples, edges)
        ct, cc = np.bincount(bt, minlength=nb), np.bincount(bc, minlength=nb)
        h2 = float(hellinger2_binned(ct, cc))
        dmu = c.mean - t.mean
        x_q, q, f = solver_quality_from_h2(dmu, h2, r, **m)
        gauss = solver_quality(t.mean, t.std, c.mean, c.std, r,
                               sigma_floor=o["sigma_floor"], **m)
        interval, boot = self._interval(evidence, edges, bt, bc)
        inputs = {
            "mu_t": t.mean, "s_t": t.std, "n_t": t.n, "mu_c": c.mean, "s_c": c.std,
            "n_c": c.n, "H2": h2, "dmu": dmu, "f": float(f), "q": float(q),
            "H2_gaussian": float(gauss.h2), "x_Q_gaussian": float(gauss.x_q),
            "binning": {"rule": "Rice ceil(2 n^(1/3))" if o["bins"] is None else "given",
                        "bins": nb, "low": float(edges[0]), "high": float(edges[-1]),
                        "width": float(edges[1] - edges[0]),
                        "trusted_counts": ct.tolist(), "candidate_counts": cc.tolist()},
            "bootstrap": boot,
        }
        return self._result(evidence, float(x_q), inputs, interval)

    def _interval(self, ev: SolverQualityEvidence, edges: np.ndarray, bt: np.ndarray,
                  bc: np.ndarray) -> tuple[Interval | None, dict[str, Any]]:
        o, m = self.options, self._mapping()
        B, r, nb = o["resamples"], ev.reward_range.width, len(edges) - 1
        info: dict[str, Any] = {"resamples": B, "level": o["level"], "seed": o["seed"]}
        if B == 0:
            return None, {**info, "resampled": [], "note": "bootstrap disabled"}
        ts, cs = ev.trusted.samples, ev.candidate.samples

        def stat(it: np.ndarray, ic: np.ndarray) -> np.ndarray:
            h2 = hellinger2_binned(row_counts(bt[it], nb), row_counts(bc[ic], nb))
            dmu = cs[ic].mean(axis=1) - ts[it].mean(axis=1)
            return solver_quality_from_h2(dmu, h2, r, **m)[0]

        values = bootstrap(stat, [len(ts), len(cs)], B, o["seed"])
        info.update(resampled=["trusted", "candidate"],
                    note="trusted and candidate episodes resampled independently, re-binned "
                         "on the same grid")
        method = (f"percentile bootstrap over episodes ({B} resamples of the trusted and "
                  f"candidate samples, seed {o['seed']})")
        return percentile_interval(values, o["level"], method), info
