"""The ``pomcp`` solver: POMCP (Silver and Veness 2010) as docs/pomcp.md pins it."""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from famsec_core import (
    EpisodeTable,
    ParameterError,
    Policy,
    Solver,
    TabularMDP,
    Task,
    UnsupportedTaskError,
)
from famsec_core.observation_model import SensorObservationModel
from famsec_core.tabular_observations import TabularObservationModel, tabular_observations_of

from .beliefs import (
    BeliefTracker,
    ParticleTracker,
    PointTracker,
    SensorTracker,
    TabularTracker,
    sensor_field,
)
from .config import SearchConfig
from .generic import GenericPolicy
from .params import PARAMS

if TYPE_CHECKING:
    from .compiled import CompiledModel

__all__ = ["POMCPSolver"]


class POMCPSolver(Solver):
    """Partially observable Monte-Carlo planning, online at every decision.

    A tree over histories of (action, observation), simulations rooted in states drawn
    from the agent's belief, UCB1 in the tree and uniformly random rollouts. Tasks with a
    tabular export and an observation model the kernels know (the state itself on a fully
    observed task; a :class:`~famsec_core.tabular_observations.TabularObservationModel`)
    run in compiled code, whole episodes included (:meth:`run_episodes`); any other task
    runs the same algorithm in Python through ``step`` and ``observe``, with a particle
    belief when there is no model to compute the exact one. Both paths draw the same
    random numbers in the same order and make the same decisions.
    """

    name = "pomcp"
    summary = "POMCP (Silver and Veness 2010): Monte-Carlo tree search over histories"
    params = PARAMS
    #: POMCP acts on what the task lets it observe.
    acts_on: ClassVar[str] = "observation"

    def __init__(self, **values: object) -> None:
        super().__init__(**values)
        self._models: weakref.WeakKeyDictionary[Task, CompiledModel] = \
            weakref.WeakKeyDictionary()

    @property
    def config_values(self) -> SearchConfig:
        o = self.options
        return SearchConfig(depth=o["depth"], iterations=o["iterations"],
                            exploration=o["exploration"])

    # -- preparation ----------------------------------------------------------------------
    @staticmethod
    def _partially_observed(task: Task) -> bool:
        return not bool(getattr(task, "fully_observed", True))

    def _observations(self, task: Task) -> tuple[bool, TabularObservationModel | None]:
        """(whether the kernels know how the task is observed, its tabular model)."""
        if not self._partially_observed(task):
            return True, None
        mdp = task.tabular()
        if mdp is not None and sensor_field(mdp):
            return True, None
        model = tabular_observations_of(task)
        return model is not None, model

    def _tabular(self, task: Task) -> TabularMDP | None:
        """The export the compiled path runs on, or None for the Python path."""
        backend = self.options["backend"]
        if backend == "python":
            return None
        mdp = task.tabular()
        known = mdp is not None and self._observations(task)[0]
        if not known:
            if backend == "compiled":
                raise ParameterError(f"{self.label()} parameter 'backend': got 'compiled', "
                                     f"but {task.label()} has no tabular export with an "
                                     "observation model the kernels know; use 'auto' or "
                                     "'python'")
            return None
        assert mdp is not None
        if mdp.n_actions != task.n_actions:
            raise ParameterError(f"{task.label()}'s tabular export has {mdp.n_actions} "
                                 f"actions but the task {task.n_actions}")
        return mdp

    def _tracker(self, task: Task) -> BeliefTracker:
        if not self._partially_observed(task):
            return PointTracker()
        mdp = task.tabular()
        if mdp is not None and mdp.factored is not None and \
                isinstance(getattr(mdp, "observation_model", None), SensorObservationModel):
            return SensorTracker(task, mdp)
        model = tabular_observations_of(task)
        if mdp is not None and model is not None:
            return TabularTracker(task, mdp, model)
        return ParticleTracker(task, self.options["particles"])

    # -- Solver interface -----------------------------------------------------------------
    def supports(self, task: Task) -> bool:
        """Any task it can simulate from a state (:meth:`refusal` says why not)."""
        return self.refusal(task) is None

    def refusal(self, task: Task) -> str | None:
        """None on a task POMCP can simulate from any state; else why not, in one line."""
        why = task.cannot_simulate()
        if why is not None:
            return (f"{self.label()} cannot solve {task.label()}: POMCP plans by simulating "
                    f"from states drawn from its belief, and {why}")
        if self.options["backend"] == "compiled" and (
                task.tabular() is None or not self._observations(task)[0]):
            return (f"{self.label()} cannot solve {task.label()}: its compiled backend needs "
                    "a tabular export with an observation model the kernels know")
        return None

    def _model(self, task: Task, mdp: TabularMDP) -> CompiledModel:
        from .compiled import CompiledModel

        model = self._models.get(task)
        if model is None or model.mdp is not mdp:
            model = CompiledModel.build(task, mdp, self._observations(task)[1])
            self._models[task] = model
        return model

    def solve(self, task: Task, seed: int) -> Policy:
        """A policy that searches at each decision (POMCP plans online, not here)."""
        why = self.refusal(task)
        if why is not None:
            raise UnsupportedTaskError(why)
        mdp = self._tabular(task)
        if mdp is None:
            return GenericPolicy(task, self.config_values, self._tracker(task))
        from .compiled import CompiledPolicy

        return CompiledPolicy(task, self._model(task, mdp), self.config_values)

    def run_episodes(self, task: Task, seeds: Sequence[np.random.SeedSequence],
                     max_steps: int, record: bool) -> EpisodeTable | None:
        """Whole episodes in compiled code where the kernels know the task, as an
        episode table; None (the engine steps the policy) otherwise."""
        mdp = self._tabular(task)
        if mdp is None:
            return None
        from .compiled import run_compiled_episodes

        return run_compiled_episodes(task, self._model(task, mdp), self.config_values,
                                     seeds, int(max_steps), bool(record))
