"""Solvers for tasks with a hidden part sensed by a sensor field: QMDP and the clairvoyant.

Both need a tabular export with a :class:`~famsec_core.tabular.FactoredLayout` (the
controlled part observed, the uncontrolled part hidden) and, for QMDP, the export's
``observation_model`` (a :class:`~famsec_core.observation_model.SensorObservationModel`)
and ``agent_prior``: the escort with sensors (task ``vip-escort-sensors``).

- ``qmdp`` (acts on the observations): ``Q*`` by value iteration on the export (the
  fully observed MDP with the same rewards and discount); the policy keeps the exact
  belief ``b`` over the hidden part and takes ``argmax_a sum_p b(p) Q*((u, p), a)``,
  ties (within a relative 1e-12) to the lowest index. Observations are ``(u, bits)``:
  ``u`` the controlled part as the task's states ``(u, p)`` name it, ``bits`` the sensor
  readings (``None`` at the start). The start belief is the agent's prior at the observed
  ``u`` restricted to the hidden nodes that do not end the episode; each later
  observation updates it by the exact filter
  (:class:`~famsec_core.beliefs.ExactBeliefFilter`), which falls back to the prediction
  when the observation is impossible under the model.
- ``clairvoyant`` (acts on the true state): value iteration's greedy policy shown the
  hidden part: what full information is worth. A reference, not a bound, on truncated
  undiscounted episode rewards.

Both run whole episodes in compiled code (:mod:`.sensor_episodes`), drawing as the
engine's Python path: neither draws from the policy stream.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import Any, ClassVar

import numpy as np

from famsec_core import EpisodeTable, Policy, Solver, Task, require_support
from famsec_core.beliefs import ExactBeliefFilter
from famsec_core.observation_model import SensorObservationModel
from famsec_core.seeding import EpisodeSeeds, stream_states
from famsec_core.tabular import FactoredLayout, TabularMDP
from famsec_core.values import as_column

from .solver import ValueIterationPolicy, ValueIterationSolver, _export, _outcome_codes

__all__ = ["QmdpSolver", "QmdpPolicy", "ClairvoyantSolver"]


def _sensor_export(task: Task) -> tuple[TabularMDP | None, str | None]:
    """The task's export when it has a factored layout and a sensor field, else why not."""
    mdp = _export(task, quiet=True)
    if mdp is None:
        return None, f"{task.label()} has no tabular export"
    if not isinstance(mdp.factored, FactoredLayout):
        return None, f"{task.label()}'s tabular export has no factored layout"
    if not isinstance(mdp.observation_model, SensorObservationModel):
        return None, f"{task.label()}'s tabular export has no sensor observation model"
    return mdp, None


class QmdpPolicy(Policy):
    """QMDP's policy: the exact belief over the hidden part, the belief-weighted Q*.

    ``act`` takes an observation ``(u, bits)``; ``bits`` None starts the belief from the
    agent's prior (or from the belief given to :meth:`start`). No random draws.
    """

    def __init__(self, q: np.ndarray, mdp: TabularMDP) -> None:
        layout = mdp.factored
        assert isinstance(layout, FactoredLayout)
        self.q = q
        self.layout = layout
        assert mdp.observation_model is not None
        self.filter = ExactBeliefFilter(layout, mdp.observation_model)
        self.prior = mdp.prior()
        self._n = layout.n_uncontrolled
        self._encode = mdp.encode
        self._hidden0 = mdp.decode(0)[1]  # type: ignore[index]
        self._belief: np.ndarray | None = None
        self._given: np.ndarray | None = None
        self._u = -1
        #: Belief updates (and starts) of the current episode that fell back.
        self.flagged = 0

    def reset(self) -> None:
        self._belief = None
        self._given = None
        self._u = -1
        self.flagged = 0

    def start(self, belief: Any) -> None:
        """Begin the next episode from ``belief`` (over the hidden part) instead of the prior."""
        self._given = self.filter.check_belief(belief).copy()

    def _controlled(self, u: Hashable) -> int:
        return int(self._encode((u, self._hidden0))) // self._n

    def act(self, observation: Any, rng: np.random.Generator) -> int:
        from famsec_core.beliefs.exact_numba import start_block_kernel

        from .sensor_episodes import belief_action

        u_obs, bits = observation
        u = self._controlled(u_obs)
        if bits is None:
            if self._given is not None:
                belief = self._given
            else:
                belief = np.empty(self._n)
                if not start_block_kernel(self.prior, u, self._n,
                                          self.layout.terminal.reshape(-1), belief):
                    self.flagged += 1
        else:
            if self._belief is None:
                raise ValueError("QMDP got sensor bits before an initial observation")
            step = self.filter.update(self._belief, self._u, u, bits)
            self.flagged += int(step.flagged)
            belief = step.belief
        self._belief, self._u = belief, u
        return int(belief_action(self.q, u, belief))

    def belief(self) -> np.ndarray | None:
        """The belief the last action was chosen on (over the hidden part's indices)."""
        return None if self._belief is None else self._belief.copy()


class _SensorSolver(Solver):
    """Shared: value iteration on the export, compiled sensor episodes."""

    params = ValueIterationSolver.params
    version = "1"
    _use_belief: ClassVar[bool]

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._vi = ValueIterationSolver(**self.options)

    def supports(self, task: Task) -> bool:
        return self.refusal(task) is None

    def _solved(self, task: Task) -> tuple[ValueIterationPolicy, TabularMDP]:
        return self._vi._solve(task)

    def run_episodes(self, task: Task, seeds: Sequence[np.random.SeedSequence],
                     max_steps: int, record: bool) -> EpisodeTable | None:
        """Whole episodes in compiled code (same draws as the Python path), as a table."""
        mdp, _ = _sensor_export(task)
        if mdp is None or self.refusal(task) is not None:
            return None
        from .sensor_episodes import run_sensor_episodes

        vi, mdp = self._solved(task)
        lay = mdp.factored
        assert isinstance(lay, FactoredLayout) and vi.q is not None
        model = mdp.observation_model
        assert model is not None
        states = np.array(stream_states(seeds, ("environment", "world")),
                          dtype=np.uint64).reshape(-1, 2, 4)
        starts, start_cdf = mdp.initial_cdf()
        out = run_sensor_episodes(
            mdp.row_ptr, mdp.next_state, self._vi._cumulative_rows(mdp), mdp.reward,
            mdp.terminal, mdp.n_actions, vi.policy, vi.q, self._use_belief, mdp.prior(),
            lay.uncontrolled_ptr, lay.uncontrolled_next, lay.uncontrolled_prob, lay.terminal,
            lay.swap_to_diagonal, model.sensor_index, float(model.tp), float(model.fp),
            starts, start_cdf, mdp.discount, int(max_steps), states, bool(record))
        (total, disc, steps, final, ptr, trace_s, trace_r, trace_a, trace_bits, trace_has,
         trace_b, _flagged) = out
        start = seeds.start if isinstance(seeds, EpisodeSeeds) else 0
        index = np.arange(start, start + len(total))
        codes, names = _outcome_codes(task, mdp, final, steps, int(max_steps))
        if not record:
            return EpisodeTable(index, total, disc, steps, codes, names)
        n = len(total)
        n_steps = int(ptr[-1])
        visited = trace_s[:n_steps + n]
        uniq, inverse = np.unique(visited, return_inverse=True)
        decoded = [mdp.decode(int(x)) for x in uniq.tolist()]
        first = set((ptr[:-1] + np.arange(n)).tolist())
        observations: list[Any] = []
        has = trace_has[:n_steps + n].tolist()
        bits = trace_bits[:n_steps + n]
        for j, code in enumerate(inverse.tolist()):
            u = decoded[code][0]  # type: ignore[index]
            if j in first:
                observations.append((u, None))
            elif has[j]:
                observations.append((u, tuple(bits[j].tolist())))
            else:
                observations.append(None)
        per_step: dict[str, Any] = {"actions": trace_a[:n_steps], "rewards": trace_r[:n_steps]}
        if self._use_belief:
            per_step["beliefs"] = trace_b[:n_steps]
        return EpisodeTable(index, total, disc, steps, codes, names, per_step=per_step,
                            per_state={"states": as_column(decoded)[inverse],
                                       "observations": observations})


class QmdpSolver(_SensorSolver):
    """QMDP: value iteration's Q* weighted by the exact belief over the hidden part."""

    name = "qmdp"
    summary = ("QMDP on a task with a sensor field: value iteration's Q* weighted by the "
               "exact belief over the hidden part")
    acts_on: ClassVar[str] = "observation"
    _use_belief = True

    def refusal(self, task: Task) -> str | None:
        """None on a task whose export has a factored layout and a sensor field."""
        _, why = _sensor_export(task)
        if why is None:
            return None
        return (f"{self.label()} cannot solve {task.label()}: QMDP needs a tabular export "
                f"with a factored layout and a sensor observation model (e.g. task "
                f"'vip-escort-sensors'), and {why}")

    def solve(self, task: Task, seed: int = 0) -> QmdpPolicy:
        """Q* by value iteration (deterministic: ``seed`` is unused)."""
        require_support(self, task)
        vi, mdp = self._solved(task)
        assert vi.q is not None
        return QmdpPolicy(vi.q, mdp)


class ClairvoyantSolver(_SensorSolver):
    """Value iteration's greedy policy shown the hidden state of a partially observed task."""

    name = "clairvoyant"
    summary = ("the clairvoyant reference on a partially observed task: value iteration's "
               "greedy policy shown the hidden state")
    acts_on: ClassVar[str] = "true-state"
    _use_belief = False

    def refusal(self, task: Task) -> str | None:
        """None on a partially observed task with a tabular export."""
        if task.fully_observed:
            return (f"{self.label()} cannot solve {task.label()}: the clairvoyant reference "
                    f"is for partially observed tasks; on the fully observed "
                    f"{task.label()} it is value iteration (use solver 'value-iteration')")
        if _export(task, quiet=True) is None:
            return (f"{self.label()} cannot solve {task.label()}: it needs the task's model "
                    f"(a tabular export), and {task.label()} has none")
        return None

    def solve(self, task: Task, seed: int = 0) -> ValueIterationPolicy:
        """Value iteration on the export (deterministic: ``seed`` is unused)."""
        require_support(self, task)
        return self._solved(task)[0]
