"""A surrogate's inputs: how a (task, trusted solver) pair becomes its named input vector.

The recipe is stored with the training data and with every surrogate fitted on it, so a
new task's inputs are computed the same way.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from ..components import Features, Task
from ..converters import str_tuple
from ..designs import Axis
from ..errors import ParameterError
from .training_data import check_feature_names

__all__ = ["SurrogateInputs"]


@attrs.frozen
class SurrogateInputs:
    """How a (task, trusted solver) pair becomes a surrogate's named input vector.

    The inputs are the task's own :meth:`~famsec_core.Task.features` (all of them, so a
    task unlike the training tasks in any feature is out of the surrogate's domain),
    then each varied task parameter the features do not contain (named ``task.NAME``),
    then each varied solver parameter (named ``solver.NAME``).
    """

    task_features: tuple[str, ...] = attrs.field(converter=str_tuple)
    task_params: tuple[str, ...] = attrs.field(converter=str_tuple, default=())
    solver_params: tuple[str, ...] = attrs.field(converter=str_tuple, default=())

    @property
    def names(self) -> tuple[str, ...]:
        return (self.task_features + tuple(f"task.{p}" for p in self.task_params)
                + tuple(f"solver.{p}" for p in self.solver_params))

    @classmethod
    def for_design(cls, task: Task, axes: Sequence[Axis]) -> SurrogateInputs:
        names = _task_feature_names(task)
        return cls(names,
                   tuple(a.name for a in axes if a.target == "task" and a.name not in names),
                   tuple(a.name for a in axes if a.target == "solver"))

    def features(self, task: Task, solver_values: Mapping[str, Any]) -> Features:
        """The inputs of ``task`` with the trusted solver's varied parameters ``solver_values``."""
        values: list[float] = []
        if self.task_features:
            feats = task.features()
            if tuple(feats.names) != self.task_features:
                check_feature_names(self.task_features, feats.names,
                                    what=f"{task.label()}'s features()")
            values += [float(v) for v in feats.values]
        values += [float(task.options[p]) for p in self.task_params]
        missing = [p for p in self.solver_params if p not in solver_values]
        if missing:
            raise ParameterError(f"the surrogate also takes the trusted solver's "
                                 f"{', '.join(missing)}; give a value for each")
        values += [float(solver_values[p]) for p in self.solver_params]
        return Features(self.names, np.array(values, dtype=float))

    def to_json(self) -> dict[str, Any]:
        return {"task_features": list(self.task_features), "task_params": list(self.task_params),
                "solver_params": list(self.solver_params)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> SurrogateInputs:
        return cls(data["task_features"], data.get("task_params", ()),
                   data.get("solver_params", ()))


def _task_feature_names(task: Task) -> tuple[str, ...]:
    try:
        return tuple(task.features().names)
    except NotImplementedError:
        return ()
