"""Assess a candidate solver on a new task against a surrogate of the trusted solver.

Kept only for ``famsec_paper``'s surrogate experiments until they declare assessments;
everything else (``famsec assess``, ``famsec mission``, ``famsec run``) assesses against
a surrogate through :mod:`famsec_core.assessment` (``SurrogateTrusted``), and the
prediction itself is :mod:`famsec_core.trusted_prediction`'s.

The paper's online phase (its section 4.2.2, Fig. 3b): instead of running the trusted
solver S* on the new task, predict its reward distribution with the surrogate M*(T) fitted
offline, simulate the candidate, and compare:

1. the surrogate's inputs for the task are computed as at training time
   (:class:`~famsec_core.surrogates.SurrogateInputs`: the task's features, plus the trusted
   solver's varied parameters, taken from ``solver_inputs`` or else from the candidate's
   parameters of the same name);
2. the surrogate predicts the trusted mean and std, its own uncertainty about each
   (``mean_sd``, ``std_sd``) and whether the task is inside its training domain;
3. the candidate is simulated for ``episodes`` episodes (engine, result store);
4. x_Q compares the candidate's samples with the predicted trusted distribution over the
   reward range r_L, r_H stored with the surrogate; its bootstrap interval resamples the
   candidate's episodes and, in the same resamples, draws the trusted mean and std from
   the surrogate's predictive uncertainty (done by the x_Q factor itself, from the
   trusted distribution's ``prediction``, a
   :class:`~famsec_core.values.SurrogateEstimate`); x_O assesses the candidate's
   outcomes.

The result is a :class:`~famsec_core.values.SelfConfidenceReport`; x_Q's drill-down has a
``surrogate`` section (inputs, prediction, domain, trusted solver) and a ``candidate_run``
section, and an out-of-domain query puts a flag (code ``out-of-domain``) on the factor
result and on the report.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs

from .components import Factor, Solver, Task
from .errors import EvidenceError, ParameterError
from .evidence import OutcomeEvidence, SolverQualityEvidence
from .store import ResultStore
from .surrogates import SurrogateTemplate, load_surrogate
from .trusted_prediction import TrustedPrediction, predict_trusted
from .values import (
    OUT_OF_DOMAIN,
    FactorResult,
    Flag,
    RewardDistribution,
    RewardRange,
    SelfConfidenceReport,
)

__all__ = ["TrustedPrediction", "predict_trusted", "assess", "DEFAULT_FACTORS"]

#: The factors :func:`assess` computes unless told otherwise.
DEFAULT_FACTORS = ("x_Q", "x_O")


def _factor(spec: str | Factor, params: Mapping[str, Any] | None, registry: Any) -> Factor:
    if isinstance(spec, Factor):
        if params:
            raise ParameterError(f"factor {spec.name!r} is already built; give its "
                                 "parameters when building it")
        return spec
    cls = registry.entry("factor", spec).component
    return cls(**dict(params or {}))


def _check_supported(factor: Factor) -> None:
    if not issubclass(factor.evidence, (SolverQualityEvidence, OutcomeEvidence)):
        raise ParameterError(f"factor {factor.name!r} ({factor.factor_kind}) needs "
                             f"{factor.evidence.__name__} evidence; the surrogate pipeline "
                             "supplies x_Q and x_O evidence only")


def _evidence(factor: Factor, candidate: RewardDistribution, trusted: RewardDistribution,
              reward_range: RewardRange) -> Any:
    if issubclass(factor.evidence, SolverQualityEvidence):
        return SolverQualityEvidence(candidate=candidate, trusted=trusted,
                                     reward_range=reward_range)
    return OutcomeEvidence(candidate)


def _run_summary(dist: RewardDistribution) -> dict[str, Any]:
    prov = dist.provenance
    out = dist.summary()
    for key in ("seed", "episodes", "max_steps", "wall_time_s", "workers", "path"):
        if key in prov:
            out[key] = prov[key]
    if prov.get("store"):
        out["store"] = dict(prov["store"])
    return out


def assess(surrogate: SurrogateTemplate | str | os.PathLike[str], task: Task,
           candidate: Solver, *, episodes: int, seed: int,
           solver_inputs: Mapping[str, Any] | None = None,
           factors: Sequence[str | Factor] = DEFAULT_FACTORS,
           factor_params: Mapping[str, Mapping[str, Any]] | None = None,
           reward_range: RewardRange | None = None,
           candidate_distribution: RewardDistribution | None = None,
           workers: int | None = None,
           store: ResultStore | str | os.PathLike[str] | None = None,
           progress: Any = None, registry: Any = None) -> SelfConfidenceReport:
    """x_Q (and x_O) of ``candidate`` on ``task`` against the surrogate's trusted solver.

    ``surrogate`` is a fitted surrogate or the path of a saved one. The reward range is
    the one stored with the surrogate (r_L, r_H of its training data) unless
    ``reward_range`` is given. ``factor_params`` maps a factor name or kind to its
    parameters. ``candidate_distribution`` skips the simulation (an already simulated
    run of ``candidate`` on ``task``). Everything is checked, and the surrogate queried,
    before the candidate is simulated.
    """
    from .engine import simulate
    from .plugins import get_registry

    reg = registry or get_registry()
    path = None
    if isinstance(surrogate, (str, os.PathLike)):
        path = str(Path(surrogate))
        surrogate = load_surrogate(surrogate, registry=reg)
    if not isinstance(surrogate, SurrogateTemplate):
        raise ParameterError(f"surrogate {surrogate!r} must be a fitted famsec surrogate or "
                             "the path of a saved one")
    rr = reward_range or surrogate.metadata.reward_range
    if rr is None:
        raise EvidenceError(f"surrogate {surrogate.name!r} was fitted without a reward range "
                            "(r_L, r_H); fit it on a famsec dataset or pass reward_range")
    fparams = dict(factor_params or {})
    built = [_factor(f, fparams.pop(f if isinstance(f, str) else f.name, None), reg)
             for f in factors]
    for factor in built:
        _check_supported(factor)
    if fparams:
        raise ParameterError(f"factor parameters for {', '.join(sorted(fparams))}, which are "
                             "not among the factors computed "
                             f"({', '.join(f.factor_kind for f in built)})")
    trusted = predict_trusted(surrogate, task, candidate, solver_inputs)
    if candidate_distribution is None:
        cand = simulate(task, candidate, episodes=episodes, seed=seed, workers=workers,
                        store=store, progress=progress)
    else:
        if candidate_distribution.samples is None:
            raise EvidenceError("candidate_distribution needs samples (a simulated run)")
        cand = candidate_distribution
    trusted_dist = trusted.distribution()
    results: list[FactorResult] = []
    for factor in built:
        result = factor.assess(_evidence(factor, cand, trusted_dist, rr))
        if factor.factor_kind == "x_Q":
            flags = result.flags
            if not trusted.in_domain:
                # One domain flag: this one, which names the reason, replaces the x_Q
                # factor's own (it sees only the trusted distribution's estimate).
                flags = (*(f for f in flags if f.code != OUT_OF_DOMAIN),
                         Flag(OUT_OF_DOMAIN, f"surrogate out of domain: {trusted.reason}"))
            result = attrs.evolve(result, flags=flags, inputs={
                **result.inputs, "surrogate": trusted.drilldown(path),
                "candidate_run": _run_summary(cand)})
        results.append(result)
    notes = [f"trusted solver: surrogate {surrogate.name!r}"
             + (f" ({path})" if path else "")
             + f"; reward range r_L = {rr.low:g}, r_H = {rr.high:g} ({rr.source})"]
    flags = () if trusted.in_domain else (Flag(
        OUT_OF_DOMAIN, f"the task is outside the surrogate's training domain: {trusted.reason}"),)
    return SelfConfidenceReport(task=task.config(), solver=candidate.config(),
                                factors=tuple(results), notes=tuple(notes), flags=flags)
