"""The k-armed Bernoulli bandit as a famsec Task, with a tabular export.

An episode is ``pulls`` pulls. Pulling arm ``a`` pays ``win`` with probability
``probs[a]`` and ``loss`` otherwise. The state is the number of pulls made so far, so the
tabular export has ``pulls + 1`` states; the last one is terminal (it absorbs with
reward 0, as :class:`~famsec_core.TabularMDP` requires).

Sampling convention: each row stores the win transition first, then the loss one, and
:meth:`BanditTask.step` draws one ``rng.random()`` and wins when it is below
``probs[a]`` -- exactly the inverse CDF over the row that compiled solvers use.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from famsec_core import Features, Param, ParameterError, ParamSpec, TabularMDP, Task

__all__ = ["BanditTask", "parse_probs"]

MAX_ARMS = 32


def parse_probs(value: Any) -> tuple[float, ...]:
    """Arm win probabilities from a sequence or a comma-separated string ("0.3,0.7")."""
    items: Sequence[Any]
    if isinstance(value, str):
        items = [v for v in value.replace(" ", "").split(",") if v]
    elif isinstance(value, (Sequence, np.ndarray)):
        items = list(value)
    else:
        raise ValueError(f"expected a list of probabilities or 'p1,p2,...'; got {value!r}")
    try:
        probs = tuple(float(v) for v in items)
    except (TypeError, ValueError):
        raise ValueError(f"arm probabilities must be numbers; got {value!r}") from None
    if not 2 <= len(probs) <= MAX_ARMS:
        raise ValueError(f"a bandit needs 2 to {MAX_ARMS} arms; got {len(probs)}")
    for i, p in enumerate(probs):
        if not 0.0 <= p <= 1.0:  # also rejects NaN
            raise ValueError(f"arm {i} has win probability {p!r}; expected a number in [0, 1]")
    return probs


class BanditTask(Task):
    """A k-armed Bernoulli bandit played for a fixed number of pulls."""

    name = "bandit"
    summary = "k-armed Bernoulli bandit: each pull pays `win` with the arm's probability"
    version = "1"
    params = ParamSpec((
        Param("probs", object, (0.3, 0.7), "win probability of each arm, e.g. 0.3,0.7",
              validator=parse_probs, encode=list),
        Param("pulls", int, 10, "pulls per episode", low=1, high=10_000),
        Param("win", float, 1.0, "reward of a winning pull"),
        Param("loss", float, -1.0, "reward of a losing pull"),
        Param("discount", float, 0.95, "discount factor solvers plan with", low=0.0,
              high=1.0, low_open=True, high_open=True),
    ))

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self.probs: tuple[float, ...] = self.options["probs"]
        self._tabular: TabularMDP | None = None

    # -- the Task interface ---------------------------------------------------------------
    @property
    def n_actions(self) -> int:
        return len(self.probs)

    @property
    def discount(self) -> float:
        return self.options["discount"]

    @property
    def max_steps(self) -> int:
        return self.options["pulls"]

    def initial_state(self) -> int:
        return 0

    def is_terminal(self, state: Any) -> bool:
        return bool(state >= self.options["pulls"])

    def step(self, state: Any, action: int, rng: np.random.Generator
             ) -> tuple[int, float, bool]:
        if not 0 <= action < len(self.probs):
            raise ParameterError(f"{self.label()}: action {action!r} is not an arm "
                                 f"(0..{len(self.probs) - 1})")
        won = rng.random() < self.probs[action]
        nxt = state + 1
        return nxt, self.options["win"] if won else self.options["loss"], self.is_terminal(nxt)

    def outcome(self, state: Any, steps: int) -> str:
        return "done" if self.is_terminal(state) else "timeout"

    def features(self) -> Features:
        p = np.sort(np.asarray(self.probs))[::-1]
        return Features(("n_arms", "pulls", "best_prob", "gap", "mean_prob"),
                        [len(p), self.options["pulls"], p[0], p[0] - p[1], p.mean()])

    def tabular(self) -> TabularMDP:
        if self._tabular is None:
            self._tabular = self._build_tabular()
        return self._tabular

    # -- helpers --------------------------------------------------------------------------
    def expected_reward(self, arm: int) -> float:
        """Mean reward of one pull of ``arm``."""
        p = self.probs[arm]
        return p * self.options["win"] + (1 - p) * self.options["loss"]

    def _build_tabular(self) -> TabularMDP:
        n, k = self.options["pulls"], len(self.probs)
        win, loss = self.options["win"], self.options["loss"]
        live = n * k  # rows of non-terminal states, two transitions each
        nxt = np.repeat(np.arange(1, n + 1), 2 * k)
        prob = np.tile(np.ravel([[p, 1.0 - p] for p in self.probs]), n)
        reward = np.tile([win, loss], live)
        # the terminal state n: one self loop with reward 0 per action
        nxt = np.concatenate([nxt, np.full(k, n)])
        prob = np.concatenate([prob, np.ones(k)])
        reward = np.concatenate([reward, np.zeros(k)])
        row_ptr = np.concatenate([np.arange(0, 2 * live + 1, 2), 2 * live + np.arange(1, k + 1)])
        terminal = np.arange(n + 1) == n
        return TabularMDP(n_states=n + 1, n_actions=k, row_ptr=row_ptr, next_state=nxt,
                          prob=prob, reward=reward, terminal=terminal, initial_state=0,
                          discount=self.discount, decode=int, encode=int)
