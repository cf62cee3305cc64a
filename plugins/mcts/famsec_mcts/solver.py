"""The ``mcts`` solver: UCT with the MCTS.jl vanilla semantics (see docs/mcts.md)."""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from famsec_core import (
    EpisodeTable,
    ParameterError,
    Policy,
    Solver,
    TabularMDP,
    Task,
    UnsupportedTaskError,
    observability_refusal,
)

from .config import Leaf, SearchConfig
from .generic import GenericPolicy
from .params import PARAMS

if TYPE_CHECKING:
    from .compiled import CompiledModel

__all__ = ["MCTSSolver"]


class MCTSSolver(Solver):
    """Monte-Carlo tree search (UCT) planning online at every decision.

    Tasks with a tabular export run in compiled code (:mod:`famsec_mcts.kernels`),
    whole episodes included (:meth:`run_episodes`); any other task runs the same
    algorithm in Python through its generative ``step``. Both paths draw the same random
    numbers in the same order and make the same decisions.
    """

    name = "mcts"
    summary = "Monte-Carlo tree search (UCT), MCTS.jl vanilla semantics, compiled with numba"
    params = PARAMS
    #: 2: searches draw from the episode's policy stream and transitions from its
    #: environment stream, so episodes differ draw for draw from version 1.
    version = "2"

    def __init__(self, **values: object) -> None:
        super().__init__(**values)
        # Compiled models of the tasks seen, so run_episodes on chunk after chunk of one
        # run does not rebuild them (or re-solve a value-iteration leaf).
        self._models: weakref.WeakKeyDictionary[Task, CompiledModel] = \
            weakref.WeakKeyDictionary()

    @property
    def config_values(self) -> SearchConfig:
        o = self.options
        return SearchConfig(depth=o["depth"], iterations=o["iterations"],
                            exploration=o["exploration"], reuse_tree=o["reuse_tree"])

    # -- preparation ----------------------------------------------------------------------
    def _tabular(self, task: Task) -> TabularMDP | None:
        backend = self.options["backend"]
        if backend == "python":
            return None
        mdp = task.tabular()
        if mdp is None and backend == "compiled":
            raise ParameterError(f"{self.label()} parameter 'backend': got 'compiled', but "
                                 f"{task.label()} has no tabular export; use 'auto' or "
                                 "'python'")
        if mdp is not None and mdp.n_actions != task.n_actions:
            raise ParameterError(f"{task.label()}'s tabular export has {mdp.n_actions} "
                                 f"actions but the task {task.n_actions}")
        return mdp

    def _leaf(self, task: Task, seed: int, mdp: TabularMDP | None) -> Leaf:
        spec = self.options["leaf"]
        if isinstance(spec, str):
            if spec in ("rollout", "zero"):
                return Leaf(spec)
            return Leaf("values", values=self._value_iteration(task, seed))
        if callable(spec):
            if mdp is not None:  # tabulate once for the compiled path
                values = np.array([float(spec(mdp.decode(i))) for i in range(mdp.n_states)])
                return Leaf("values", values=values, function=spec)
            return Leaf("values", function=spec)
        values = np.asarray(spec, dtype=np.float64)
        table = mdp if mdp is not None else task.tabular()
        if table is None:
            raise ParameterError(f"{self.label()} parameter 'leaf': a value array needs a "
                                 f"task with a tabular export; {task.label()} has none "
                                 "(pass a function state -> value instead)")
        if values.shape != (table.n_states,):
            raise ParameterError(f"{self.label()} parameter 'leaf': got {values.size} values; "
                                 f"{task.label()} has {table.n_states} tabular states")
        return Leaf("values", values=values)

    def _value_iteration(self, task: Task, seed: int) -> np.ndarray:
        # The value-iteration plugin is optional: look it up only when asked for.
        from famsec_core import UnknownComponentError, create

        try:
            vi = create("solver", "value-iteration")
        except UnknownComponentError:
            raise ParameterError(f"{self.label()} parameter 'leaf': 'value-iteration' needs "
                                 "the value-iteration solver plugin, which is not "
                                 "installed") from None
        values = getattr(vi.solve(task, seed), "values", None)
        if values is None:
            raise ParameterError(f"{self.label()} parameter 'leaf': the value-iteration "
                                 "policy exposes no 'values' array")
        return np.asarray(values, dtype=np.float64)

    # -- Solver interface -----------------------------------------------------------------
    def supports(self, task: Task) -> bool:
        """Any task it can simulate from a state (:meth:`refusal` says why not)."""
        return self.refusal(task) is None

    def refusal(self, task: Task) -> str | None:
        """None on a task MCTS can simulate from any state; else why not, in one line.

        MCTS plans by simulating from the state it decides in, so a task that cannot be
        stepped from an arbitrary state (``Task.cannot_simulate``) is refused; the compiled
        backend and value leaves also need a tabular export.
        """
        why = task.cannot_simulate()
        if why is not None:
            return (f"{self.label()} cannot solve {task.label()}: MCTS plans by simulating "
                    f"from a state, and {why}")
        leaf = self.options["leaf"]
        needs_table = (self.options["backend"] == "compiled" or isinstance(leaf, np.ndarray)
                       or (isinstance(leaf, str) and leaf == "value-iteration"))
        if needs_table and task.tabular() is None:
            return (f"{self.label()} cannot solve {task.label()}: its compiled backend and "
                    f"value leaves need a tabular export, and the task has none")
        return None

    def _model(self, task: Task, seed: int, mdp: TabularMDP) -> CompiledModel:
        # The compiled path (numba) loads on first use, so loading the plugin stays cheap.
        from .compiled import CompiledModel

        model = self._models.get(task)
        if model is None or model.mdp is not mdp:
            model = CompiledModel.build(mdp, self._leaf(task, seed, mdp))
            self._models[task] = model
        return model

    def solve(self, task: Task, seed: int) -> Policy:
        """A policy that searches at each decision (MCTS plans online, not here)."""
        hidden = observability_refusal(self, task)  # MCTS acts on the full state
        if hidden is not None:
            raise UnsupportedTaskError(hidden)
        why = task.cannot_simulate()
        if why is not None:
            raise UnsupportedTaskError(self.refusal(task) or why)
        mdp = self._tabular(task)
        if mdp is None:
            return GenericPolicy(task, self.config_values, self._leaf(task, seed, mdp))
        from .compiled import CompiledPolicy

        return CompiledPolicy(task, self._model(task, seed, mdp), self.config_values)

    def run_episodes(self, task: Task, seeds: Sequence[np.random.SeedSequence],
                     max_steps: int, record: bool) -> EpisodeTable | None:
        """Whole episodes in compiled code for tabular tasks, as an episode table; None
        (the engine steps the policy) otherwise.

        The seed only matters to a value-iteration leaf, and value iteration ignores it.
        """
        mdp = self._tabular(task)
        if mdp is None:
            return None
        from .compiled import run_compiled_episodes

        return run_compiled_episodes(task, self._model(task, 0, mdp), self.config_values,
                                     seeds, int(max_steps), bool(record))
