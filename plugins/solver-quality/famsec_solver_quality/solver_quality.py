"""Solver quality x_Q, the paper's Gaussian Hellinger form (Israelsen et al. 2018, 4.2).

::

    H2  = 1 - sqrt(2 s_t s_c / (s_t^2 + s_c^2)) * exp(-(mu_c - mu_t)^2 / (4 (s_t^2 + s_c^2)))
    dmu = mu_c - mu_t,   f = |dmu| / r,   q = sgn(dmu) * f^alpha * sqrt(H2)
    x_Q = L / (1 + exp(-k q))        alpha = 1/2, L = 2, k = 5

Each sigma is floored at ``sigma_floor * r`` so a deterministic outcome does not divide
by zero (identical point masses give H2 = 0 and x_Q = 1).

The numeric functions are vectorised (numpy broadcasting). :class:`SolverQualityFactor`
wraps them as the default x_Q factor; :class:`SolverQualityBase` holds what every x_Q
implementation here shares (parameters, verbal scale, drill-down, flags), so another H2
estimator (see :mod:`famsec_solver_quality.empirical`) only supplies its H2.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np

from famsec_core import (
    EvidenceError,
    Factor,
    FactorResult,
    Flag,
    Interval,
    Param,
    ParameterError,
    ParamSpec,
    RewardDistribution,
    RewardRange,
    SolverQualityEvidence,
)
from famsec_core.stats import (
    BOOTSTRAP_PARAMS,
    bootstrap,
    percentile_interval,
    runs_are_paired,
    sample_std,
)
from famsec_core.values import OUT_OF_DOMAIN

from .non_gaussian import NON_GAUSSIAN_PARAMS, non_gaussian_check
from .scale import SOLVER_QUALITY_SCALE_PARAMS, solver_quality_scale

__all__ = [
    "MAPPING_PARAMS",
    "SolverQuality",
    "hellinger2_gaussian",
    "quality_index",
    "squash",
    "solver_quality",
    "solver_quality_from_h2",
    "SolverQualityBase",
    "SolverQualityFactor",
    "REWARDS_OUTSIDE_RANGE",
    "resampling_design",
]

#: Flag code: a distribution's samples fall outside the reward range [r_L, r_H].
REWARDS_OUTSIDE_RANGE = "rewards-outside-range"

#: The constants of the q -> x_Q mapping (the authors' code's alpha, L, k) and the sigma floor.
MAPPING_PARAMS = (
    Param("alpha", float, 0.5, "exponent of f = |dmu| / r in q", low=0, high=10),
    Param("L", float, 2.0, "numerator of the logistic: x_Q lies in (0, L), L/2 = as good; "
          "at most 2, so x_Q stays in the kind's range (0, 2)", low=0, high=2.0,
          low_open=True),
    Param("k", float, 5.0, "logistic slope: x_Q = L / (1 + exp(-k q)) (the authors' code "
          "multiplies by 5)", low=0, high=1e6, low_open=True),
    Param("sigma_floor", float, 1e-6, "each sigma is floored at sigma_floor * r",
          low=0, high=1, low_open=True),
)


def _as_float(name: str, value: Any) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        bad = float(arr[~np.isfinite(arr)].ravel()[0])
        raise EvidenceError(f"{name} = {bad!r}; expected a finite number")
    return arr


def _check_std(name: str, value: Any) -> np.ndarray:
    arr = _as_float(name, value)
    if np.any(arr < 0):
        raise EvidenceError(f"{name} = {float(arr[arr < 0].ravel()[0])!r}; a standard deviation "
                            "must be >= 0")
    return arr


def _check_range(r: Any) -> np.ndarray:
    arr = _as_float("reward range r", r)
    if np.any(arr <= 0):
        raise EvidenceError(f"reward range r = {float(arr[arr <= 0].ravel()[0])!r}; expected "
                            "r = r_H - r_L > 0")
    return arr


def _check_mapping(alpha: float, L: float, k: float) -> None:
    for name, value, ok in (("alpha", alpha, alpha >= 0), ("L", L, L > 0), ("k", k, k > 0)):
        if not (math.isfinite(value) and ok):
            raise ParameterError(f"parameter {name!r} = {value!r}; expected a finite number "
                                 f"{'>= 0' if name == 'alpha' else '> 0'}")


def hellinger2_gaussian(mu1: Any, s1: Any, mu2: Any, s2: Any) -> np.ndarray:
    """Squared Hellinger distance between N(mu1, s1^2) and N(mu2, s2^2), in [0, 1].

    ``H2 = 1 - sqrt(2 s1 s2 / (s1^2 + s2^2)) exp(-(mu1 - mu2)^2 / (4 (s1^2 + s2^2)))``,
    evaluated as ``-expm1(log BC)`` with both sigmas scaled by the larger one, so it is
    accurate near 0 and neither overflows nor underflows. Needs ``s1, s2 > 0``.
    """
    mu1, mu2 = _as_float("mu1", mu1), _as_float("mu2", mu2)
    s1, s2 = _check_std("s1", s1), _check_std("s2", s2)
    if np.any(s1 == 0) or np.any(s2 == 0):
        raise EvidenceError("hellinger2_gaussian needs both sigmas > 0 (floor them first)")
    m = np.maximum(s1, s2)
    log_m = np.log(m)
    with np.errstate(over="ignore", under="ignore"):   # limits (H2 -> 1) are exact
        ss = (s1 / m) ** 2 + (s2 / m) ** 2                 # in [1, 2]
        log_ratio = math.log(2.0) + (np.log(s1) - log_m) + (np.log(s2) - log_m) - np.log(ss)
        log_bc = 0.5 * log_ratio - ((mu1 - mu2) / m) ** 2 / (4.0 * ss)
        return np.clip(-np.expm1(log_bc), 0.0, 1.0)


def quality_index(dmu: Any, h2: Any, r: Any, alpha: float = 0.5) -> tuple[np.ndarray,
                                                                            np.ndarray]:
    """``(q, f)`` with ``f = |dmu| / r`` and ``q = sgn(dmu) f^alpha sqrt(H2)``."""
    dmu = np.asarray(dmu, dtype=float)
    f = np.abs(dmu) / np.asarray(r, dtype=float)
    q = np.sign(dmu) * f ** alpha * np.sqrt(np.asarray(h2, dtype=float))
    return q, f


def squash(q: Any, L: float = 2.0, k: float = 5.0) -> np.ndarray:
    """``x_Q = L / (1 + exp(-k q))`` (numerically stable logistic)."""
    with np.errstate(over="ignore"):  # k q = +-inf squashes to L or 0, as it should
        z = k * np.asarray(q, dtype=float)
    return L * _logistic(z)


def _logistic(x: np.ndarray) -> np.ndarray:
    """``1 / (1 + exp(-x))`` without overflow: ``exp`` only ever sees ``-|x| <= 0``.

    numpy rather than ``scipy.special.expit`` so that loading the plugin imports no
    scipy; it agrees with ``expit`` to within 2e-16 (checked over 1.3 million points
    including +-inf, +-1e308 and nan).
    """
    e = np.exp(-np.abs(x))
    return np.where(x >= 0, 1.0 / (1.0 + e), e / (1.0 + e))


@attrs.frozen
class SolverQuality:
    """x_Q and the quantities that produced it (arrays, or 0-d arrays for scalars).

    ``sigma_t`` and ``sigma_c`` are the sigmas used, after the floor.
    """

    x_q: np.ndarray
    q: np.ndarray
    f: np.ndarray
    h2: np.ndarray
    dmu: np.ndarray
    sigma_t: np.ndarray
    sigma_c: np.ndarray


def solver_quality_from_h2(dmu: Any, h2: Any, r: Any, alpha: float = 0.5, L: float = 2.0,
                           k: float = 5.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x_Q, q, f)`` from a mean difference, any H2 estimate in [0, 1] and the range r."""
    _check_mapping(alpha, L, k)
    r = _check_range(r)
    h2 = _as_float("H2", h2)
    if np.any((h2 < 0) | (h2 > 1)):
        raise EvidenceError("H2 must lie in [0, 1]")
    q, f = quality_index(_as_float("dmu", dmu), h2, r, alpha)
    return squash(q, L, k), q, f


def solver_quality(mu_t: Any, s_t: Any, mu_c: Any, s_c: Any, r: Any, alpha: float = 0.5,
                   L: float = 2.0, k: float = 5.0, sigma_floor: float = 1e-6
                   ) -> SolverQuality:
    """x_Q of a candidate C ~ (mu_c, s_c) against the trusted T ~ (mu_t, s_t), range r.

    Vectorised: all array arguments broadcast. Raises EvidenceError for a non-finite
    mean, a negative or non-finite std, or ``r <= 0``.
    """
    if not (math.isfinite(sigma_floor) and sigma_floor > 0):
        raise ParameterError(f"parameter 'sigma_floor' = {sigma_floor!r}; expected a finite "
                             "number > 0")
    _check_mapping(alpha, L, k)
    mu_t, mu_c = _as_float("mu_t", mu_t), _as_float("mu_c", mu_c)
    s_t, s_c = _check_std("s_t", s_t), _check_std("s_c", s_c)
    r = _check_range(r)
    floor = sigma_floor * r
    sig_t, sig_c = np.maximum(s_t, floor), np.maximum(s_c, floor)
    dmu = mu_c - mu_t
    h2 = hellinger2_gaussian(mu_t, sig_t, mu_c, sig_c)
    q, f = quality_index(dmu, h2, r, alpha)
    return SolverQuality(squash(q, L, k), q, f, h2, dmu, sig_t, sig_c)


# -- factors --------------------------------------------------------------------------------

def _distribution_inputs(d: RewardDistribution) -> dict[str, Any]:
    """Drill-down summary of one distribution: mean, std, n and where it came from."""
    out: dict[str, Any] = {"mean": d.mean, "std": d.std, "n": d.n,
                           "source": "samples" if d.samples is not None else "summary"}
    est = d.prediction
    if est is not None:
        out.update(surrogate=est.surrogate, mean_sd=est.mean_sd, std_sd=est.std_sd,
                   in_domain=est.in_domain)
    if "file" in d.provenance:
        out["file"] = d.provenance["file"]
    return out


def resampling_design(ev: SolverQualityEvidence) -> tuple[bool, dict[str, Any]]:
    """Whether x_Q's bootstrap resamples the two runs jointly, and the drill-down's words.

    Paired when both runs keep their samples and their provenance shows the same run
    seed and episode count: episode ``i`` of each then faced the same environment draws
    (common random numbers), so episode indices are resampled jointly; otherwise the two
    sets of episodes are resampled independently.
    """
    t, c = ev.trusted, ev.candidate
    if runs_are_paired(t, c):
        return True, {"paired": True, "design": (
            f"paired: both runs have seed {t.provenance['seed']} and {t.n} episodes, so "
            "episode i of each faced the same environment draws; episode indices are "
            "resampled jointly")}
    why = ("the runs' provenance does not show the same seed and episode count"
           if t.samples is not None and c.samples is not None else "not both runs have samples")
    return False, {"paired": False, "design": f"unpaired: {why}; each run's episodes are "
                                              "resampled independently"}


def _range_inputs(rr: RewardRange) -> dict[str, Any]:
    return {"low": rr.low, "high": rr.high, "width": rr.width, "source": rr.source}


class SolverQualityBase(Factor):
    """Shared parameters, verbal scale, drill-down and flags of the x_Q factors here.

    Subclasses implement :meth:`compute` using :meth:`_result`.
    """

    factor_kind = "x_Q"
    evidence = SolverQualityEvidence
    params = ParamSpec(MAPPING_PARAMS + SOLVER_QUALITY_SCALE_PARAMS + BOOTSTRAP_PARAMS
                       + NON_GAUSSIAN_PARAMS)

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._scale = solver_quality_scale(self.options, owner=self.label())

    def _mapping(self) -> dict[str, float]:
        return {k: self.options[k] for k in ("alpha", "L", "k")}

    @staticmethod
    def _flags(ev: SolverQualityEvidence) -> tuple[Flag, ...]:
        flags = []
        rr = ev.reward_range
        for who, d in (("trusted", ev.trusted), ("candidate", ev.candidate)):
            if d.samples is not None and (d.samples.min() < rr.low or d.samples.max() > rr.high):
                flags.append(Flag(REWARDS_OUTSIDE_RANGE,
                                  f"{who} rewards [{d.samples.min():g}, {d.samples.max():g}] "
                                  f"fall outside the reward range [{rr.low:g}, {rr.high:g}]"))
            if d.prediction is not None and not d.prediction.in_domain:
                flags.append(Flag(OUT_OF_DOMAIN, f"{who} distribution is a surrogate "
                                  "prediction outside its training domain"))
        return tuple(flags)

    def _shape_check(self, x_q_gaussian: float, x_q_empirical: float
                     ) -> tuple[dict[str, Any], tuple[Flag, ...]]:
        """The ``non_gaussian`` drill-down entry and flag (module ``non_gaussian``)."""
        inputs, flags = non_gaussian_check(x_q_gaussian, x_q_empirical,
                                           self.options["non_gaussian_gap"])
        return {"non_gaussian": inputs}, flags

    def _result(self, ev: SolverQualityEvidence, x_q: float, inputs: Mapping[str, Any],
                interval: Interval | None, flags: tuple[Flag, ...] = ()) -> FactorResult:
        full = {"trusted": _distribution_inputs(ev.trusted),
                "candidate": _distribution_inputs(ev.candidate),
                "reward_range": _range_inputs(ev.reward_range), **inputs}
        return FactorResult(factor=self.name, kind=self.factor_kind, value=float(x_q),
                            label=self._scale.label(float(x_q)), inputs=full,
                            params=self.params.to_json(self.options), interval=interval,
                            flags=(*self._flags(ev), *flags))


class SolverQualityFactor(SolverQualityBase):
    """x_Q by the paper's Gaussian Hellinger form (Israelsen et al. 2018), the default x_Q.

    The interval is a percentile bootstrap over the episodes: when the two runs are a
    paired design (same run seed and episode count, :func:`resampling_design`) episode
    indices are resampled jointly, otherwise the candidate's and the trusted solver's
    samples are resampled independently. When the trusted distribution
    is a summary (a surrogate prediction, no samples) only the candidate's episodes are
    resampled; if the summary carries the surrogate's own predictive uncertainty
    (``mean_sd``, ``std_sd`` of its ``prediction``) and ``surrogate_uncertainty`` is on, the
    trusted mean and std are also drawn from N(mean, mean_sd) and N(std, std_sd)
    (truncated at 0) in each resample.
    """

    name = "solver-quality"
    summary = "x_Q: the paper's Gaussian Hellinger form, q = sgn(dmu) f^alpha sqrt(H2)"
    default = True
    params = SolverQualityBase.params.extend(
        Param("surrogate_uncertainty", bool, True,
              "with a summary-only trusted distribution, also draw its mean and std from "
              "the surrogate's predictive sd (its prediction's mean_sd, std_sd) in the bootstrap"),
    )

    def compute(self, evidence: SolverQualityEvidence) -> FactorResult:
        t, c, r = evidence.trusted, evidence.candidate, evidence.reward_range.width
        m, floor = self._mapping(), self.options["sigma_floor"]
        res = solver_quality(t.mean, t.std, c.mean, c.std, r, sigma_floor=floor, **m)
        interval, boot = self._interval(evidence)
        inputs = {
            "mu_t": t.mean, "s_t": t.std, "n_t": t.n, "mu_c": c.mean, "s_c": c.std,
            "n_c": c.n, "s_t_used": float(res.sigma_t), "s_c_used": float(res.sigma_c),
            "sigma_floored": {"trusted": bool(t.std < floor * r),
                              "candidate": bool(c.std < floor * r)},
            "H2": float(res.h2), "dmu": float(res.dmu), "f": float(res.f), "q": float(res.q),
            "bootstrap": boot,
        }
        shape: tuple[Flag, ...] = ()
        if t.samples is not None and c.samples is not None:
            from .empirical import hellinger2_empirical

            rr = evidence.reward_range
            h2_emp = hellinger2_empirical(t.samples, c.samples, rr.low, rr.high)
            x_emp = solver_quality_from_h2(res.dmu, h2_emp, r, **m)[0]
            check, shape = self._shape_check(float(res.x_q), float(x_emp))
            inputs.update(check)
        return self._result(evidence, float(res.x_q), inputs, interval, shape)

    def _interval(self, ev: SolverQualityEvidence) -> tuple[Interval | None, dict[str, Any]]:
        o = self.options
        t, c, r = ev.trusted, ev.candidate, ev.reward_range.width
        m, floor, B = self._mapping(), o["sigma_floor"], o["resamples"]
        info: dict[str, Any] = {"resamples": B, "level": o["level"], "seed": o["seed"]}
        if B == 0:
            return None, {**info, "resampled": [], "note": "bootstrap disabled"}
        if c.samples is None:
            return None, {**info, "resampled": [],
                          "note": "no interval: the candidate distribution has no samples"}
        cs = c.samples
        if t.samples is not None:
            ts = t.samples

            def stat(it: np.ndarray, ic: np.ndarray) -> np.ndarray:
                tt, cc = ts[it], cs[ic]
                return solver_quality(tt.mean(axis=1), sample_std(tt), cc.mean(axis=1),
                                      sample_std(cc), r, sigma_floor=floor, **m).x_q

            paired, design = resampling_design(ev)
            values = bootstrap(stat, [t.n, c.n], B, o["seed"], paired=paired)
            info.update(resampled=["trusted", "candidate"], **design,
                        note=("trusted and candidate episodes resampled jointly (paired "
                              "runs)" if paired else
                              "trusted and candidate episodes resampled independently"))
            how = "paired episodes resampled jointly" if paired else \
                "the trusted and candidate samples resampled independently"
            method = f"percentile bootstrap over episodes ({B} resamples, {how}, seed {o['seed']})"
            return percentile_interval(values, o["level"], method), info

        est = t.prediction if o["surrogate_uncertainty"] else None
        mean_sd = est.mean_sd if est is not None else 0.0
        std_sd = est.std_sd if est is not None else 0.0
        parametric = mean_sd > 0 or std_sd > 0

        def draw(rows: int, rngs: list[np.random.Generator]) -> tuple[np.ndarray, np.ndarray]:
            mu = t.mean + mean_sd * rngs[0].standard_normal(rows)
            sd = np.maximum(t.std + std_sd * rngs[1].standard_normal(rows), 0.0)
            return mu, sd

        def stat_c(ic: np.ndarray, mu_t: np.ndarray, s_t: np.ndarray) -> np.ndarray:
            cc = cs[ic]
            return solver_quality(mu_t, s_t, cc.mean(axis=1), sample_std(cc), r,
                                  sigma_floor=floor, **m).x_q

        values = bootstrap(stat_c, [c.n], B, o["seed"], extra_streams=2, extra=draw)
        resampled = ["candidate"] + (["trusted (surrogate predictive sd)"] if parametric else [])
        note = ("trusted distribution is a summary (no samples, e.g. a surrogate prediction): "
                "only the candidate's episodes are resampled"
                + ("; the trusted mean and std are drawn from the surrogate's predictive sd "
                   f"(mean_sd {mean_sd:g}, std_sd {std_sd:g})" if parametric else ""))
        info.update(resampled=resampled, note=note)
        method = (f"percentile bootstrap over the candidate's episodes ({B} resamples, seed "
                  f"{o['seed']})" + (" with the surrogate's predictive uncertainty"
                                     if parametric else "; trusted summary held fixed"))
        return percentile_interval(values, o["level"], method), info
