"""The trusted solver predicted by a surrogate: the paper's online phase (section 4.2.2).

Instead of running the trusted solver S* on a new task, :func:`predict_trusted` asks the
surrogate M*(T) fitted offline: the surrogate's inputs for the task are computed as at
training time (:class:`~famsec_core.surrogates.SurrogateInputs`: the task's features, plus
the trusted solver's varied parameters, taken from ``solver_inputs`` or else from the
candidate's parameters of the same name), and the surrogate predicts the trusted mean and
std, its own uncertainty about each (``mean_sd``, ``std_sd``) and whether the task is
inside its training domain. An assessment with a surrogate as its trusted reference
(:class:`~famsec_core.assessment.SurrogateTrusted`) compares each candidate with this
prediction.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs

from .components import Features, Solver, SurrogatePrediction, Task
from .errors import ParameterError
from .surrogates import SurrogateInputs, SurrogateTemplate, check_feature_names
from .values import RewardDistribution

__all__ = ["TrustedPrediction", "predict_trusted"]


@attrs.frozen
class TrustedPrediction:
    """The surrogate's prediction of the trusted solver on one task, with its inputs."""

    features: Features
    prediction: SurrogatePrediction
    solver_inputs: Mapping[str, Any]
    surrogate: SurrogateTemplate

    @property
    def in_domain(self) -> bool:
        return bool(self.prediction.in_domain[0])

    @property
    def reason(self) -> str:
        return self.prediction.reasons[0] if self.prediction.reasons else ""

    def distribution(self) -> RewardDistribution:
        """The predicted trusted distribution: a summary whose ``prediction`` carries the
        surrogate's uncertainty (mean_sd, std_sd) and domain verdict."""
        return self.prediction.distribution(
            0, self.surrogate.name,
            provenance={"trusted_solver": self.surrogate.metadata.trusted_solver})

    def drilldown(self, path: str | None = None) -> dict[str, Any]:
        p, s = self.prediction, self.surrogate
        meta = s.metadata
        return {"name": s.name, "file": path, "params": s.params.to_json(s.options),
                "inputs": self.features.as_dict(), "solver_inputs": dict(self.solver_inputs),
                "predicted_mean": float(p.mean[0]), "predicted_std": float(p.std[0]),
                "mean_sd": float(p.mean_sd[0]), "std_sd": float(p.std_sd[0]),
                "in_domain": self.in_domain, "domain_reasons": self.reason,
                "trusted_solver": meta.trusted_solver, "n_train": meta.n_train,
                "training_ranges": {n: [lo, hi] for n, lo, hi in zip(
                    meta.feature_names, meta.feature_low, meta.feature_high, strict=True)}}


def _inputs_of(surrogate: SurrogateTemplate) -> SurrogateInputs:
    meta = surrogate.metadata
    if meta.inputs is not None:
        return SurrogateInputs.from_json(meta.inputs)
    # Fitted outside famsec's datasets: its features must be the task's own features.
    return SurrogateInputs(meta.feature_names)


def predict_trusted(surrogate: SurrogateTemplate, task: Task, candidate: Solver | None = None,
                    solver_inputs: Mapping[str, Any] | None = None) -> TrustedPrediction:
    """Predict the trusted solver's distribution on ``task``.

    A surrogate whose inputs include trusted-solver parameters (e.g. experiment 4's
    exploration constant) takes each from ``solver_inputs``, else from ``candidate``'s
    parameter of the same name.
    """
    inputs = _inputs_of(surrogate)
    given = dict(solver_inputs or {})
    unknown = sorted(set(given) - set(inputs.solver_params))
    if unknown:
        allowed = ", ".join(inputs.solver_params) or "none"
        raise ParameterError(f"solver input(s) {', '.join(unknown)} are not inputs of this "
                             f"surrogate (its trusted-solver inputs: {allowed})")
    values: dict[str, Any] = {}
    for name in inputs.solver_params:
        if name in given:
            values[name] = given[name]
        elif candidate is not None and name in candidate.options:
            values[name] = candidate.options[name]
        else:
            raise ParameterError(f"the surrogate takes the trusted solver's {name!r} as an "
                                 f"input; give it (solver input {name}=VALUE)")
    features = inputs.features(task, values)
    check_feature_names(surrogate.feature_names, features.names,
                        what=f"the inputs of {task.label()}")
    return TrustedPrediction(features, surrogate.predict(features.values[None, :]), values,
                             surrogate)
