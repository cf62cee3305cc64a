"""The same tabular problem for pomdp_py, and the pieces the throughput benchmarks share.

:func:`planner_run` builds pomdp_py's model of a famsec ``TabularMDP`` (states, actions
and observations as hashable integers; transitions drawn from each row's cumulative
probabilities, as famsec's kernels draw them; the reward of the transition just drawn)
and returns a callable that plans once with POUCT (fully observed) or POMCP and returns
its simulations per CPU second. :func:`paired_rates` pairs each pomdp_py run with the
famsec run before it, so a ratio compares runs taken under the same machine load;
:func:`conditions` records the machine.
"""

from __future__ import annotations

import os
import platform
import random
import time
from bisect import bisect_right
from collections.abc import Callable, Sequence
from importlib.metadata import version
from typing import Any

import numpy as np

__all__ = ["planner_run", "paired_rates", "conditions", "version"]


def planner_run(mdp: Any, *, sims: int, depth: int, exploration: float, planner: str,
                support: Sequence[int], observe: Callable[[int, int], int] | None = None
                ) -> Callable[[], float]:
    """A callable planning once with pomdp_py's ``planner`` (``"POUCT"`` or ``"POMCP"``)
    from a root belief of particles on ``support``; ``observe(next_state, action)`` draws
    an observation code (None: the next state itself, a fully observed problem)."""
    import pomdp_py

    n_actions = mdp.n_actions
    rows = []
    for r in range(mdp.n_states * n_actions):
        lo, hi = int(mdp.row_ptr[r]), int(mdp.row_ptr[r + 1])
        rows.append((np.cumsum(mdp.prob[lo:hi]).tolist(), mdp.next_state[lo:hi].tolist(),
                     mdp.reward[lo:hi].tolist()))

    class S(pomdp_py.State):
        def __init__(self, i: int) -> None:
            self.i = i

        def __deepcopy__(self, memo: Any) -> S:  # immutable: POMCP copies particles
            return self

        def __hash__(self) -> int:
            return self.i

        def __eq__(self, other: object) -> bool:
            return isinstance(other, S) and other.i == self.i

    class A(pomdp_py.Action):
        def __init__(self, k: int) -> None:
            self.k = k

        def __hash__(self) -> int:
            return self.k

        def __eq__(self, other: object) -> bool:
            return isinstance(other, A) and other.k == self.k

    class Obs(pomdp_py.Observation):
        def __init__(self, code: int) -> None:
            self.code = code

        def __hash__(self) -> int:
            return hash(self.code)

        def __eq__(self, other: object) -> bool:
            return isinstance(other, Obs) and other.code == self.code

    states = [S(i) for i in range(mdp.n_states)]
    actions = [A(k) for k in range(n_actions)]
    last: dict[str, float] = {"r": 0.0}

    class Transition(pomdp_py.TransitionModel):
        def sample(self, state: S, action: A) -> S:
            cdf, nxt, rew = rows[state.i * n_actions + action.k]
            j = min(bisect_right(cdf, random.random()), len(cdf) - 1)
            last["r"] = rew[j]  # the reward of this very transition
            return states[nxt[j]]

    class Observe(pomdp_py.ObservationModel):
        def sample(self, next_state: S, action: A) -> Obs:
            return Obs(next_state.i if observe is None else observe(next_state.i, action.k))

    class Reward(pomdp_py.RewardModel):
        def sample(self, state: S, action: A, next_state: S) -> float:
            return last["r"]

    class Rollout(pomdp_py.RandomRollout):
        def get_all_actions(self, state: Any = None, history: Any = None) -> list[A]:
            return actions

        def rollout(self, state: Any, history: Any = None) -> A:
            return random.choice(actions)

    def agent() -> Any:
        belief = pomdp_py.Particles([states[i] for i in support])
        return pomdp_py.Agent(belief, Rollout(), Transition(), Observe(), Reward())

    def make_planner() -> Any:
        return getattr(pomdp_py, planner)(
            max_depth=depth - 1, planning_time=-1.0, num_sims=sims,
            discount_factor=mdp.discount, exploration_const=exploration, num_visits_init=1,
            value_init=0, rollout_policy=Rollout(), show_progress=False)

    random.seed(0)

    def run() -> float:
        p, ag = make_planner(), agent()
        c0 = time.thread_time()
        p.plan(ag)
        elapsed = time.thread_time() - c0
        assert p.last_num_sims == sims
        return sims / elapsed

    return run


def paired_rates(ours: Callable[[], float], theirs: Callable[[], float], repeats: int,
                 their_repeats: int) -> tuple[list[float], list[float]]:
    """Run ``ours`` ``max(repeats, their_repeats)`` times, each of the first
    ``their_repeats`` followed by one run of ``theirs``; returns (their rates, the ratios
    ours / theirs of each pair)."""
    rates, ratios = [], []
    for r in range(max(repeats, their_repeats)):
        rate = ours()
        if r < their_repeats:
            rates.append(theirs())
            ratios.append(rate / rates[-1])
    return rates, ratios


def conditions() -> dict[str, Any]:
    """The machine a figure was measured on: load, CPUs, the versions that matter."""
    model = ""
    try:
        with open("/proc/cpuinfo") as f:
            model = next((ln.split(":", 1)[1].strip() for ln in f if "model name" in ln), "")
    except OSError:
        pass
    return {"load_average": list(os.getloadavg()), "cpus": os.cpu_count(), "cpu": model,
            "python": platform.python_version(), "numba": version("numba"),
            "numpy": np.__version__,
            "note": "the machine is shared with other engineers; figures under load are "
                    "pessimistic medians"}
