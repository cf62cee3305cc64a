"""The kit's checks of a task whose whole state is hidden, against its export's dense
observation model O[a, s', o]: a correct task passes, a wrong rate or draw order fails."""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

import numpy as np
import pytest

from famsec_core.components import Task
from famsec_core.errors import ConformanceError, EvidenceError
from famsec_core.tabular import TabularMDP, sample_row
from famsec_core.tabular_observations import TabularObservationModel, tabular_observations_of
from famsec_core.testing import check_task

STATES = ("heads", "tails")
SIDES = ("saw-heads", "saw-tails")


class Coin(Task):
    """A hidden coin that flips with probability 0.3 per step; action 0 peeks (the right
    side with probability ``accuracy``), action 1 waits (either side, 0.5 each)."""

    name = "coin"
    summary = "a hidden coin, peeked at"
    fully_observed = False
    accuracy = 0.8

    @property
    def n_actions(self) -> int:
        return 2

    @property
    def discount(self) -> float:
        return 0.9

    @property
    def max_steps(self) -> int:
        return 5

    def initial_state(self) -> Hashable:
        return STATES[0]

    def step(self, state: Any, action: int, rng: np.random.Generator) -> tuple[Any, float, bool]:
        i = STATES.index(state)
        j = sample_row((0.7, 0.3) if i == 0 else (0.3, 0.7), rng.random())
        return STATES[j], -1.0 if action == 0 else 0.0, False

    def is_terminal(self, state: Any) -> bool:
        return False

    def initial_observation(self, state: Any) -> Hashable:
        return None

    def model(self, accuracy: float | None = None) -> TabularObservationModel:
        q = self.accuracy if accuracy is None else accuracy
        return TabularObservationModel([[[q, 1 - q], [1 - q, q]], [[0.5, 0.5], [0.5, 0.5]]],
                                       SIDES)

    def observe(self, state: Any, action: int, next_state: Any,
                rng: np.random.Generator) -> Hashable:
        return SIDES[self.model().sample(action, STATES.index(next_state), rng)]

    def tabular(self) -> TabularMDP:
        return TabularMDP(
            n_states=2, n_actions=2, row_ptr=[0, 2, 4, 6, 8],
            next_state=[0, 1, 0, 1, 0, 1, 0, 1], prob=[0.7, 0.3] * 2 + [0.3, 0.7] * 2,
            reward=[-1.0, -1.0, 0.0, 0.0] * 2, terminal=[False, False], initial_state=0,
            discount=0.9, decode=lambda i: STATES[i], encode=STATES.index,
            observation_model=self.model())


class WrongAccuracy(Coin):
    def observe(self, state: Any, action: int, next_state: Any,
                rng: np.random.Generator) -> Hashable:
        return SIDES[self.model(0.6).sample(action, STATES.index(next_state), rng)]


class Reversed(Coin):
    """The right probabilities, the inverse CDF read from the last observation."""

    def observe(self, state: Any, action: int, next_state: Any,
                rng: np.random.Generator) -> Hashable:
        p = self.model().probabilities[action, STATES.index(next_state)]
        return SIDES[1 - sample_row(p[::-1].tolist(), rng.random())]


def test_a_correct_dense_model_task_passes_and_solvers_find_its_model() -> None:
    check_task(Coin())
    assert tabular_observations_of(Coin()) is not None


@pytest.mark.parametrize("task, says", [(WrongAccuracy(), "draws; the export's observation"),
                                        (Reversed(), "sampling convention")])
def test_a_dense_model_defect_is_named(task: Coin, says: str) -> None:
    with pytest.raises(ConformanceError) as caught:
        check_task(task)
    assert any(says in problem for problem in caught.value.problems), caught.value.problems


def test_the_export_refuses_a_dense_model_of_other_sizes() -> None:
    bad = TabularObservationModel([[[1.0, 0.0]] * 3] * 2, SIDES)  # 3 states, not 2
    with pytest.raises(EvidenceError, match="covers 2 actions and 3 states"):
        TabularMDP(n_states=2, n_actions=2, row_ptr=[0, 1, 2, 3, 4], next_state=[0, 0, 1, 1],
                   prob=[1.0] * 4, reward=[0.0] * 4, terminal=[False, False],
                   initial_state=0, discount=0.9, decode=lambda i: i, encode=int,
                   observation_model=bad)
