"""x_P, past performance: the outcome assessment of similar past runs, weighted by similarity.

For a new task with features ``q`` (names ``F``) and a history of runs ``i`` with
features ``x_i``, outcome samples ``R_i1 .. R_in_i`` and a solver configuration:

1. *Comparable* runs have every feature in ``F`` (matched by name); with
   ``solver_match`` ``config`` (or ``name``) only runs of the same solver configuration
   (or solver name) count. Others are left out and counted in the drill-down.
2. *Distance*, on features scaled by a reference scale that does not depend on the
   history: ``d_i = sqrt(sum_j ((x_ij - q_j) / s_j)^2)`` with ``s_j = max(|q_j|, 1)``
   (a relative difference for features of magnitude >= 1, an absolute one below), or
   the scale given in ``scales``.
3. *Similarity* ``w_i = K(d_i / h)`` with bandwidth ``h``: ``gaussian``
   ``exp(-u^2 / 2)`` for ``u <= cutoff`` and 0 beyond, or ``tricube`` ``(1 - u^3)^3``
   for ``u < 1``. ``w_i`` is in [0, 1] and 1 for an identical task.
4. Every outcome sample of run ``i`` carries weight ``w_i``. The similarity-weighted
   sample count ``m = sum w_i n_i`` is the effective sample size that decides:
   ``m < min_ess`` gives x_P = 0, "no information". (Kish's ``(sum w_i n_i)^2 /
   sum w_i^2 n_i`` is reported too; it is scale-free, so it cannot tell a few far runs
   from a few near ones, and it is never smaller than ``m``.)
5. Otherwise the weighted partial moments ``UPM = sum_i w_i n_i UPM_i / m`` and
   ``LPM = sum_i w_i n_i LPM_i / m`` (``UPM_i``, ``LPM_i`` of each run about ``theta``, by
   :func:`famsec_core.stats.partial_moments`, as x_O computes them) give
   ``x_P = (rho^k - 1) / (rho^k + 1)``, ``rho = UPM / LPM``.

Runs at zero similarity add exactly nothing, so far-away history leaves x_P unchanged;
adding a run moves x_P towards that run's own outcome assessment (the pooled ratio is a
weighted mediant of the two).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np

from famsec_core import (
    EvidenceError,
    Factor,
    FactorResult,
    Flag,
    HistoryEvidence,
    HistoryRecord,
    Interval,
    Param,
    ParameterError,
    ParamSpec,
)
from famsec_core.keys import canonical_json
from famsec_core.stats import (
    BOOTSTRAP_PARAMS,
    OUTCOME_SCALE_PARAMS,
    UPM_LPM_PARAMS,
    bootstrap,
    outcome_scale,
    partial_moments,
    percentile_interval,
    upm_lpm_score,
)
from famsec_core.values import TOO_LITTLE_EVIDENCE

__all__ = ["KERNELS", "SOLVER_MATCH", "NO_INFORMATION", "SimilarityWeightedFactor",
           "kernel_weights", "parse_scales", "ALL_SOLVERS"]

#: The similarity kernels (parameter ``kernel``).
KERNELS = ("gaussian", "tricube")
#: Which past runs count (parameter ``solver_match``): same configuration, same name, any.
SOLVER_MATCH = ("config", "name", "any")
#: The label of x_P (value 0) when the similarity-weighted sample count is below min_ess.
NO_INFORMATION = "no information"
#: Flag code: no solver was given, so past runs of every solver count.
ALL_SOLVERS = "all-solvers"


def parse_scales(text: str) -> dict[str, float]:
    """``"n_nodes=10, p_trans=0.05"`` -> ``{"n_nodes": 10.0, "p_trans": 0.05}`` (> 0)."""
    out: dict[str, float] = {}
    for item in filter(None, (t.strip() for t in text.split(","))):
        name, sep, value = item.partition("=")
        try:
            scale = float(value) if sep else float("nan")
        except ValueError:
            scale = float("nan")
        if not name.strip() or not (np.isfinite(scale) and scale > 0):
            raise ValueError(f"cannot read {item!r}; expected NAME=SCALE with SCALE > 0, "
                             "comma-separated")
        out[name.strip()] = scale
    return out


def _check_scales(text: str) -> None:
    parse_scales(text)


def _names(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def kernel_weights(u: np.ndarray, kernel: str, cutoff: float) -> np.ndarray:
    """Similarity ``K(u)`` of scaled distances ``u = d / h`` (1 at 0, 0 far away)."""
    u = np.asarray(u, dtype=float)
    if kernel == "gaussian":
        return np.where(u <= cutoff, np.exp(-0.5 * u * u), 0.0)
    if kernel == "tricube":
        return np.where(u < 1.0, (1.0 - np.minimum(u, 1.0) ** 3) ** 3, 0.0)
    raise ParameterError(f"kernel {kernel!r}; expected one of {', '.join(KERNELS)}")


_THETA, _K, _FORM = UPM_LPM_PARAMS


class SimilarityWeightedFactor(Factor):
    """x_P: UPM/LPM outcome assessment of past runs weighted by task similarity."""

    name = "similarity-weighted"
    factor_kind = "x_P"
    evidence = HistoryEvidence
    default = True
    summary = ("past performance: the UPM/LPM outcome assessment of past runs, each "
               "weighted by a kernel of its task-feature distance to the new task")
    params = ParamSpec((
        _THETA,
        attrs.evolve(_K, doc="slope: x_P = (rho^k - 1) / (rho^k + 1), as x_O"),
        _FORM,
        Param("bandwidth", float, 0.1, "kernel bandwidth h, in units of the scaled "
              "feature distance", low=0.0, low_open=True),
        Param("kernel", str, "gaussian", "'gaussian': exp(-u^2/2) up to u = cutoff, 0 "
              "beyond; 'tricube': (1 - u^3)^3 for u < 1 (u = distance / bandwidth)",
              choices=KERNELS),
        Param("cutoff", float, 4.0, "gaussian kernel: runs beyond cutoff bandwidths get "
              "weight 0", low=0.0, low_open=True),
        Param("scales", str, "", "per-feature scales NAME=SCALE,... (others: "
              "max(|value of the new task|, 1))", validator=_check_scales),
        Param("features", str, "", "comma-separated feature names to compare on (empty: "
              "all features of the new task)"),
        Param("solver_match", str, "config", "which past runs count: 'config' (same "
              "solver configuration), 'name' (same solver), 'any'; without a solver in "
              "the evidence, any", choices=SOLVER_MATCH),
        Param("min_ess", float, 10.0, "fewer similarity-weighted samples than this: "
              "x_P = 0, 'no information'", low=1.0),
        Param("neighbours", int, 10, "how many of the most similar runs the drill-down "
              "lists", low=0),
        *OUTCOME_SCALE_PARAMS,
        attrs.evolve(BOOTSTRAP_PARAMS[0], doc="bootstrap resamples of each used run's "
                     "outcomes, weights fixed, for the interval (0: no interval)"),
        *BOOTSTRAP_PARAMS[1:],
    ))

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._scale = outcome_scale(self.options, owner=self.label())
        self._scales = parse_scales(self.options["scales"])

    # -- the factor -------------------------------------------------------------------
    def compute(self, evidence: HistoryEvidence) -> FactorResult:
        o = self.options
        names = self._feature_names(evidence)
        query = dict(zip(evidence.feature_names, evidence.features.tolist(), strict=True))
        q = np.array([query[n] for n in names])
        scales = np.array([self._scales.get(n, max(abs(v), 1.0)) for n, v in zip(names, q)])
        unknown = sorted(set(self._scales) - set(names))
        if unknown:
            raise ParameterError(f"{self.label()} parameter 'scales' names "
                                 f"{', '.join(map(repr, unknown))}, not among the compared "
                                 f"features ({', '.join(names)})")

        comparable, excluded = self._select(evidence, names)
        if comparable:
            x = np.array([[dict(zip(r.feature_names, r.features.tolist()))[n] for n in names]
                          for r in comparable])
            d = np.sqrt((((x - q) / scales) ** 2).sum(axis=1))
        else:
            d = np.zeros(0)
        w = kernel_weights(d / o["bandwidth"], o["kernel"], o["cutoff"])
        used = np.flatnonzero(w > 0)
        runs = [comparable[i] for i in used]
        wu, du = w[used], d[used]
        n_i = np.array([r.outcomes.size for r in runs], dtype=float)
        m = float(np.sum(wu * n_i))
        kish = float(m * m / np.sum(wu * wu * n_i)) if m > 0 else 0.0
        kish_runs = float(wu.sum() ** 2 / np.sum(wu * wu)) if m > 0 else 0.0

        inputs: dict[str, Any] = {
            "history": len(evidence.history), "comparable": len(comparable),
            "excluded": excluded, "used": len(runs), "weighted_n": m, "ess": m,
            "ess_kish": kish, "ess_kish_runs": kish_runs, "features": names,
            "query": q.tolist(), "scales": scales.tolist(),
            "nearest_distance": float(d.min()) if d.size else None,
            "neighbours": self._neighbours(runs, wu, du),
            "solver": dict(evidence.solver) if evidence.solver is not None else None,
        }
        params = self.params.to_json(o)
        flags: list[Flag] = []
        if evidence.solver is None and o["solver_match"] != "any":
            flags.append(Flag(ALL_SOLVERS, "no solver given: past runs of every solver count"))
        if m < o["min_ess"]:
            flags.append(Flag(TOO_LITTLE_EVIDENCE, f"similarity-weighted sample count {m:.3g} "
                              f"is below min_ess = {o['min_ess']:g}: the history says nothing "
                              "about this task"))
            return FactorResult(self.name, self.factor_kind, 0.0, NO_INFORMATION, inputs,
                                params, None, tuple(flags))

        upm_i, lpm_i = self._moments(runs)
        upm = float(np.sum(wu * n_i * upm_i) / m)
        lpm = float(np.sum(wu * n_i * lpm_i) / m)
        value = float(upm_lpm_score(upm, lpm, o["k"]))
        inputs.update({"UPM": upm, "LPM": lpm,
                       "rho": (upm / lpm) if lpm > 0 else (None if upm == 0 else "inf"),
                       "theta": o["theta"], "k": o["k"],
                       "weighted_mean": float(np.sum(wu * np.array(
                           [r.outcomes.sum() for r in runs])) / m)})
        interval = self._interval(runs, wu) if o["resamples"] > 0 else None
        return FactorResult(self.name, self.factor_kind, value, self._scale.label(value),
                            inputs, params, interval, tuple(flags))

    # -- steps ------------------------------------------------------------------------
    def _feature_names(self, evidence: HistoryEvidence) -> list[str]:
        chosen = _names(self.options["features"])
        if not chosen:
            if not evidence.feature_names:
                raise EvidenceError("the new task has no features, so no past task can be "
                                    "compared with it")
            return list(evidence.feature_names)
        missing = [n for n in chosen if n not in evidence.feature_names]
        if missing:
            raise ParameterError(f"{self.label()} parameter 'features' names "
                                 f"{', '.join(map(repr, missing))}, which the new task lacks "
                                 f"(it has {', '.join(evidence.feature_names) or 'none'})")
        return chosen

    def _select(self, evidence: HistoryEvidence, names: Sequence[str]
                ) -> tuple[list[HistoryRecord], dict[str, int]]:
        mode = self.options["solver_match"]
        want = evidence.solver
        key = canonical_json(want) if want is not None and mode == "config" else None
        excluded = {"other_features": 0, "other_solver": 0}
        out = []
        for r in evidence.history:
            if not set(names) <= set(r.feature_names):
                excluded["other_features"] += 1
            elif want is not None and (
                    (mode == "config" and canonical_json(r.solver) != key)
                    or (mode == "name" and r.solver.get("name") != want.get("name"))):
                excluded["other_solver"] += 1
            else:
                out.append(r)
        return out, excluded

    def _moments(self, runs: Sequence[HistoryRecord]) -> tuple[np.ndarray, np.ndarray]:
        o = self.options
        pairs = [partial_moments(r.outcomes, o["theta"], o["form"]) for r in runs]
        return (np.array([float(u) for u, _ in pairs]), np.array([float(lpm) for _, lpm in pairs]))

    def _interval(self, runs: Sequence[HistoryRecord], w: np.ndarray) -> Interval:
        o = self.options
        samples = [np.asarray(r.outcomes) for r in runs]
        n_i = np.array([s.size for s in samples], dtype=float)
        m = float(np.sum(w * n_i))

        def stat(*idx: np.ndarray) -> np.ndarray:
            upm = np.zeros(idx[0].shape[0])
            lpm = np.zeros(idx[0].shape[0])
            for wi, ni, s, ix in zip(w, n_i, samples, idx, strict=True):
                u, lo = partial_moments(s[ix], o["theta"], o["form"])
                upm += wi * ni * u
                lpm += wi * ni * lo
            return upm_lpm_score(upm / m, lpm / m, o["k"])

        values = bootstrap(stat, [s.size for s in samples], o["resamples"], o["seed"])
        return percentile_interval(values, o["level"],
                                   f"percentile bootstrap over each run's outcomes "
                                   f"({o['resamples']} resamples, seed {o['seed']})")

    def _neighbours(self, runs: Sequence[HistoryRecord], w: np.ndarray, d: np.ndarray
                    ) -> list[dict[str, Any]]:
        order = np.argsort(-w, kind="stable")[: self.options["neighbours"]]
        return [{"weight": float(w[i]), "distance": float(d[i]), "n": int(runs[i].outcomes.size),
                 "mean": float(runs[i].outcomes.mean()), "time": runs[i].time,
                 "solver": runs[i].solver.get("name"),
                 "features": dict(zip(runs[i].feature_names, runs[i].features.tolist()))}
                for i in order]

