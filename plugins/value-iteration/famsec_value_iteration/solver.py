"""The ``value-iteration`` solver: the exact reference on tabular tasks.

Jacobi value iteration from ``V = 0``, stopped when the sup-norm Bellman residual
``max_s |V_{k+1}(s) - V_k(s)|`` is below ``epsilon (1 - d) / (2 d)``: the greedy policy
of ``V_{k+1}`` is then epsilon-optimal and ``|V_{k+1} - V*| < epsilon / 2`` (Puterman,
Theorem 6.3.1). ``epsilon`` is absolute, in the task's reward units.

The compiled kernels (numba) are imported on first use, so loading the plugin stays cheap.
"""

from __future__ import annotations

import os
import sys
import time
import warnings
import weakref
from collections.abc import Callable, Hashable, Mapping, Sequence
from typing import Any

import numpy as np

from famsec_core import (
    EpisodeTable,
    Param,
    ParameterError,
    ParamSpec,
    Policy,
    Solver,
    Task,
    require_support,
)
from famsec_core.seeding import EpisodeSeeds, stream_states
from famsec_core.tabular import FactoredLayout, TabularMDP
from famsec_core.values import as_column

__all__ = ["ValueIterationSolver", "ValueIterationPolicy", "NotConvergedWarning",
           "METHODS", "stopping_threshold"]

#: The backup methods (parameter ``method``).
METHODS = ("auto", "csr", "factored")

_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
#: Seconds each task's first tabular export took here (``supports``, ``solve`` or
#: ``run_episodes``, whichever asked first); tasks cache their export, so later calls
#: cost nothing and would report ~1 microsecond.
_EXPORT_TIMES: weakref.WeakKeyDictionary[Task, float] = weakref.WeakKeyDictionary()


class NotConvergedWarning(RuntimeWarning):
    """Value iteration hit ``max_iterations`` before the stopping rule was met."""


def stopping_threshold(epsilon: float, discount: float) -> float:
    """The residual below which the greedy policy is epsilon-optimal."""
    return epsilon * (1.0 - discount) / (2.0 * discount)


class ValueIterationPolicy(Policy):
    """The greedy policy of the converged values; ``act`` draws no random numbers."""

    def __init__(self, values: np.ndarray, policy: np.ndarray, encode: Callable[[Hashable], int],
                 decode: Callable[[int], Hashable], info: Mapping[str, Any],
                 q: np.ndarray | None = None) -> None:
        self.values = values
        self.policy = policy
        #: Q[state, action] of the converged values (QMDP's table), when kept.
        self.q = q
        self.encode = encode
        self.decode = decode
        self._info = dict(info)
        for arr in (self.values, self.policy, self.q):
            if arr is not None:
                arr.setflags(write=False)

    def act(self, state: Hashable, rng: np.random.Generator) -> int:
        return int(self.policy[self.encode(state)])

    def value(self, state: Hashable) -> float:
        """The converged value of ``state``."""
        return float(self.values[self.encode(state)])

    def info(self) -> Mapping[str, Any]:
        """``value_at_start``, ``sweeps``, ``residual``, ``threshold``, ``converged``,
        ``method``, ``solve_time_s``, ``export_time_s``, ``n_states``, ``n_actions``."""
        return dict(self._info)


class ValueIterationSolver(Solver):
    """Exact value iteration on any task with a tabular export."""

    name = "value-iteration"
    summary = "exact value iteration on tabular tasks, stopped on the sup-norm residual"
    params = ParamSpec((
        Param("epsilon", float, 1e-6, "target optimality gap of the greedy policy, in reward "
              "units: stop when the residual < epsilon (1 - d) / (2 d)", low=0.0,
              low_open=True),
        Param("max_iterations", int, 100_000, "sweep limit; reaching it warns and reports "
              "converged = false", low=1),
        Param("method", str, "auto", "`csr`: sweeps over the sparse rows; `factored`: the "
              "backup over the export's FactoredLayout (e.g. the VIP escort's), O(N^2 d) per "
              "sweep; `auto`: factored when the export carries a FactoredLayout",
              choices=METHODS),
    ))
    #: 2: episodes draw from the per-episode streams (environment, world, policy), so
    #: their numbers differ draw for draw from version 1.
    version = "2"

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._memo: tuple[str, ValueIterationPolicy, TabularMDP] | None = None
        self._cdf: tuple[TabularMDP, np.ndarray] | None = None

    def supports(self, task: Task) -> bool:
        return self.refusal(task) is None

    def refusal(self, task: Task) -> str | None:
        """None on a task with a tabular export; else why not (with the task's own reason
        when it cannot be simulated either). A partially observed task is refused first
        (the core's observability check: value iteration acts on the full state)."""
        if _export(task, quiet=True) is not None:
            return None
        why = task.cannot_simulate()
        return (f"{self.label()} cannot solve {task.label()}: value iteration needs the "
                f"task's model (a tabular export)" + (f", and {why}" if why else
                                                      f", and {task.label()} has none"))

    def solve(self, task: Task, seed: int = 0) -> ValueIterationPolicy:
        """Solve ``task`` (deterministic: ``seed`` is unused)."""
        require_support(self, task)
        return self._solve(task)[0]

    def _solve(self, task: Task) -> tuple[ValueIterationPolicy, TabularMDP]:
        key = repr(task.config())
        if self._memo is not None and self._memo[0] == key:
            return self._memo[1], self._memo[2]
        mdp, export_time_s = _export_timed(task)
        policy = self.solve_mdp(mdp, export_time_s=export_time_s)
        self._memo = (key, policy, mdp)
        return policy, mdp

    def solve_mdp(self, mdp: TabularMDP, export_time_s: float = 0.0) -> ValueIterationPolicy:
        """Value iteration on an exported MDP."""
        if not 0.0 < mdp.discount < 1.0:
            raise ParameterError(f"{self.label()} needs a discount in (0, 1); the task has "
                                 f"{mdp.discount!r}")
        from . import kernels

        o = self.options
        threshold = stopping_threshold(o["epsilon"], mdp.discount)
        method = o["method"]
        structured = isinstance(mdp.factored, FactoredLayout)
        if method == "factored" and not structured:
            raise ParameterError(f"{self.label()} parameter 'method': 'factored' needs a task "
                                 f"whose tabular export carries a FactoredLayout; use 'csr' "
                                 f"or 'auto'")
        use_factored = structured and method in ("auto", "factored")
        t0 = time.perf_counter()
        if use_factored:
            values, sweeps, residual, q = _solve_factored(mdp, threshold, o["max_iterations"])
        else:
            values, sweeps, residual, q = _solve_csr(mdp, threshold, o["max_iterations"])
        policy = kernels.greedy(q)
        elapsed = time.perf_counter() - t0
        converged = residual < max(threshold,
                                   kernels.ULP_FLOOR * float(np.max(np.abs(values), initial=0)))
        if not converged:
            warnings.warn(f"{self.label()} stopped after max_iterations={sweeps} sweeps with "
                          f"residual {residual:.3g} >= {threshold:.3g}; the policy is not "
                          f"certified epsilon-optimal", NotConvergedWarning,
                          stacklevel=_caller_stacklevel())
        info = {
            "value_at_start": float(values[mdp.initial_state]), "sweeps": int(sweeps),
            "residual": float(residual), "threshold": threshold, "converged": bool(converged),
            "method": "factored" if use_factored else "csr", "solve_time_s": elapsed,
            "export_time_s": export_time_s, "n_states": mdp.n_states,
            "n_actions": mdp.n_actions,
        }
        return ValueIterationPolicy(values, policy, mdp.encode, mdp.decode, info, q=q)

    def run_episodes(self, task: Task, seeds: Sequence[np.random.SeedSequence],
                     max_steps: int, record: bool) -> EpisodeTable | None:
        """Whole episodes of the greedy policy in compiled code (same draws as Python),
        as an episode table filled from the kernel's arrays."""
        if self.refusal(task) is not None:
            return None
        from .episodes import run_fixed_policy

        policy, mdp = self._solve(task)
        # The greedy policy draws nothing: only the environment and world streams.
        states = np.array(stream_states(seeds, ("environment", "world")),
                          dtype=np.uint64).reshape(-1, 2, 4)
        starts, start_cdf = mdp.initial_cdf()
        total, disc, steps, final, ptr, trace_s, trace_r = run_fixed_policy(
            mdp.row_ptr, mdp.next_state, self._cumulative_rows(mdp), mdp.reward,
            mdp.terminal, mdp.n_actions,
            policy.policy, starts, start_cdf, mdp.discount, int(max_steps), states,
            bool(record))
        # Episode indices: the run's own for EpisodeSeeds, else positions in ``seeds``.
        start = seeds.start if isinstance(seeds, EpisodeSeeds) else 0
        index = np.arange(start, start + len(total))
        codes, names = _outcome_codes(task, mdp, final, steps, int(max_steps))
        if not record:
            return EpisodeTable(index, total, disc, steps, codes, names)
        n = len(total)
        visited = trace_s[:int(ptr[-1]) + n]
        before = np.ones(visited.shape[0], dtype=bool)
        before[ptr[1:] + np.arange(n)] = False  # each episode's last visited state
        uniq, inverse = np.unique(visited, return_inverse=True)
        decoded = as_column([mdp.decode(int(x)) for x in uniq])
        return EpisodeTable(
            index, total, disc, steps, codes, names,
            per_step={"actions": policy.policy[visited[before]].astype(np.int64),
                      "rewards": trace_r[:int(ptr[-1])]},
            per_state={"states": decoded[inverse]})

    def _cumulative_rows(self, mdp: TabularMDP) -> np.ndarray:
        """The rows' running sums the compiled sampler reads (kept for the last MDP)."""
        if self._cdf is None or self._cdf[0] is not mdp:
            from famsec_core.tabular_numba import cumulative_rows

            self._cdf = (mdp, cumulative_rows(mdp.row_ptr, mdp.prob))
        return self._cdf[1]


def _outcome_codes(task: Task, mdp: TabularMDP, final: np.ndarray, steps: np.ndarray,
                   max_steps: int) -> tuple[np.ndarray, list[str]]:
    """Each episode's outcome as a code into a list of labels, asking the task once per
    distinct (final state, steps) pair (found with a presence table, not a sort)."""
    width = max_steps + 1
    key = final * width + steps
    if mdp.n_states * width > 4 * key.shape[0] + 1_000_000:  # a large MDP: sort instead
        pairs, codes = np.unique(key, return_inverse=True)
    else:
        present = np.zeros(mdp.n_states * width, dtype=bool)
        present[key] = True
        pairs = np.flatnonzero(present)
        lookup = np.empty(present.shape[0], dtype=np.int64)
        lookup[pairs] = np.arange(pairs.shape[0])
        codes = lookup[key]
    names = [task.outcome(mdp.decode(int(k) // width), int(k) % width)
             for k in pairs.tolist()]
    return codes.reshape(-1), names


def _caller_stacklevel() -> int:
    """The ``warnings.warn`` stacklevel of the first frame outside this package, so a
    warning names the user's call rather than a line of the solver."""
    frame, level = sys._getframe(1), 1
    while frame.f_back is not None and \
            os.path.dirname(os.path.abspath(frame.f_code.co_filename)) == _PACKAGE_DIR:
        frame, level = frame.f_back, level + 1
    return level


def _export(task: Task, quiet: bool = False) -> TabularMDP | None:
    return _export_timed(task, quiet)[0]


def _export_timed(task: Task, quiet: bool = False) -> tuple[TabularMDP | None, float]:
    """``task.tabular()`` and the seconds the task's first export took (recorded on the
    first call per task; a task that cannot be weakly referenced reports this call's)."""
    t0 = time.perf_counter()
    mdp = task.tabular()
    elapsed = time.perf_counter() - t0
    try:
        elapsed = _EXPORT_TIMES.setdefault(task, elapsed)
    except TypeError:
        pass
    if mdp is None and not quiet:
        raise ParameterError(f"solver 'value-iteration' needs a task with a tabular export; "
                             f"{task.label()} has none (Task.tabular() returned None)")
    return mdp, elapsed


def _solve_csr(mdp: TabularMDP, threshold: float, max_sweeps: int
               ) -> tuple[np.ndarray, int, float, np.ndarray]:
    from . import kernels

    r_sa = kernels.expected_rewards(mdp.row_ptr, mdp.prob, mdp.reward)
    args = (mdp.row_ptr, mdp.next_state, mdp.prob, r_sa, mdp.n_states, mdp.n_actions,
            mdp.discount)
    values, sweeps, residual = kernels.csr_solve(*args, threshold, max_sweeps)
    return values, sweeps, residual, kernels.csr_q(*args, values)


def _solve_factored(mdp: TabularMDP, threshold: float, max_sweeps: int
                    ) -> tuple[np.ndarray, int, float, np.ndarray]:
    from . import kernels

    f = mdp.factored
    canon = kernels.canonical_actions(f.controlled_ptr, f.controlled_next, f.controlled_prob,
                                      f.n_controlled, f.n_actions)
    args = (f.controlled_ptr, f.controlled_next, f.controlled_prob, f.uncontrolled_ptr,
            f.uncontrolled_next, f.uncontrolled_prob, f.n_actions, canon, f.terminal,
            f.arrival_reward, f.swap_to_diagonal, mdp.discount)
    v, sweeps, residual = kernels.factored_solve(*args, threshold, max_sweeps)
    return v.ravel().copy(), sweeps, residual, kernels.factored_q(*args, v)
