"""The kit's observation checks: a correct partially observed task passes, and each kind
of broken one is reported with the problem named."""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np
import pytest

from famsec_core.components import Policy, Solver, Task
from famsec_core.episode_runner import run_python_episodes
from famsec_core.errors import ConformanceError
from famsec_core.observation_model import SensorObservationModel
from famsec_core.testing import ChainTask, ConstantSolver, SeekTask, check_solver, check_task
from famsec_core.testing.observation_checks import FREQUENCY_DRAWS, FREQUENCY_SE
from famsec_core.testing.properties import task_suite


def problems(task: Any) -> list[str]:
    with pytest.raises(ConformanceError) as caught:
        check_task(task)
    return list(caught.value.problems)


class OwnRandom(SeekTask):
    """Draws its sensor bits from a generator of its own, not the one it is given."""

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._own = np.random.default_rng(1)

    def observe(self, state: Any, action: int, next_state: Any, rng: np.random.Generator
                ) -> Any:
        return super().observe(state, action, next_state, self._own)


class WrongRate(SeekTask):
    """Senses with tp 0.5 while its export says 0.9."""

    def observe(self, state: Any, action: int, next_state: Any, rng: np.random.Generator
                ) -> Any:
        bits = SensorObservationModel(self.options["cells"], (1, self.options["cells"] - 1),
                                      0.5, self.options["fp"]).sample(next_state[1], rng)
        return next_state[0], tuple(int(b) for b in bits)


class Descending(SeekTask):
    """The right probabilities, drawn in descending sensor order."""

    def observe(self, state: Any, action: int, next_state: Any, rng: np.random.Generator
                ) -> Any:
        q = self.tabular().observation_model.detection_probabilities(  # type: ignore[union-attr]
            next_state[1])
        u = rng.random(q.size)[::-1]
        return next_state[0], tuple(int(b) for b in (u < q))


class Blurred(SeekTask):
    """Observes the seeker's cell only up to its parity."""

    def observe(self, state: Any, action: int, next_state: Any, rng: np.random.Generator
                ) -> Any:
        return next_state[0] % 2, super().observe(state, action, next_state, rng)[1]


class StateAtStart(SeekTask):
    """Shows the whole state at the start."""

    def initial_observation(self, state: Any) -> Any:
        return state[0], state[1], None


class ListBits(SeekTask):
    def observe(self, state: Any, action: int, next_state: Any, rng: np.random.Generator
                ) -> Any:
        return next_state[0], list(super().observe(state, action, next_state, rng)[1])


class ShortBits(SeekTask):
    def observe(self, state: Any, action: int, next_state: Any, rng: np.random.Generator
                ) -> Any:
        return next_state[0], super().observe(state, action, next_state, rng)[1][:1]


class FixedStart(SeekTask):
    """Starts in the export's initial state, not from its initial distribution."""

    def sample_initial_state(self, rng: np.random.Generator) -> Any:
        rng.random()
        return self.initial_state()


def test_correct_partially_observed_tasks_pass() -> None:
    for task in (SeekTask(), SeekTask(cells=6, tp=1.0, fp=0.0), SeekTask(tp=0.6, fp=0.4)):
        check_task(task)
    check_task(ChainTask())


@pytest.mark.parametrize("task, phrase", [
    (OwnRandom(), "must draw all its randomness from the rng it is given"),
    (WrongRate(), "standard errors"),
    (WrongRate(), "sensor sampling convention"),
    (Descending(), "sensor sampling convention"),
    (Blurred(), "must be observed exactly"),
    (StateAtStart(), "pairs (controlled part, sensor bits)"),
    (ListBits(), "unhashable observation"),
    (ShortBits(), "expected a tuple of 2 integers 0 or 1"),
    (FixedStart(), "initial distribution"),
], ids=["own-rng", "rate", "rate-convention", "order", "inexact", "start", "unhashable",
        "short", "fixed-start"])
def test_broken_observations_are_reported(task: Any, phrase: str) -> None:
    found = problems(task)
    assert any(phrase in msg for msg in found), found


def test_a_correct_order_passes_the_frequency_check() -> None:
    """Descending draws have the right rates: only the convention is reported."""
    found = problems(Descending())
    assert not any("standard errors" in msg for msg in found)


def test_the_frequency_tolerance_is_as_stated() -> None:
    q = 0.9
    slack = FREQUENCY_SE * np.sqrt(q * (1 - q) / FREQUENCY_DRAWS) + 1 / FREQUENCY_DRAWS
    assert 0.03 < slack < 0.04  # tp 0.5 against 0.9 is far outside, 0.9 +- 0.01 inside


def test_the_property_suite_checks_the_observation_convention() -> None:
    report = task_suite(SeekTask(), examples=20)
    status = {r.property: r.status for r in report.results}
    assert status["observation convention"] == "passed"
    failed = {r.property: r.status for r in task_suite(Descending(), examples=20).results}
    assert failed["observation convention"] == "failed"
    skipped = {r.property: r.status for r in task_suite(ChainTask(), examples=5).results}
    assert skipped["observation convention"] == "skipped"


# -- the solver checks on a partially observed task -----------------------------------------


class Walk(Policy):
    """A random walk on observations, straight to the target when shown the state; it
    exposes a uniform belief over the seek toy's 16 states."""

    def __init__(self, seen: list[Any] | None = None) -> None:
        self.seen = seen

    def act(self, x: Any, rng: np.random.Generator) -> int:
        if self.seen is not None:
            self.seen.append(x)
        if isinstance(x[1], int):  # shown the state (i, j): walk towards the target
            return int(x[0] < x[1])
        return int(rng.random() * 2)

    def belief(self) -> np.ndarray:
        return np.full(16, 1 / 16)


class Observing(Solver):
    name = "test-observing"
    summary = "a random walk on observations"
    acts_on = "observation"

    def solve(self, task: Task, seed: int) -> Policy:
        return Walk()


class Clairvoyant(Observing):
    """Its batch path shows the policy the true state, as the Python path must."""

    name = "test-clairvoyant"
    summary = "a random walk on true states, with a batch path"
    acts_on = "true-state"

    def run_episodes(self, task: Task, seeds: Any, max_steps: int, record: bool) -> Any:
        seen: list[Any] = []
        table = run_python_episodes(task, Walk(seen), seeds, 0, max_steps, record,
                                    acts_on="true-state")
        assert all(isinstance(x[1], int) for x in seen)  # states (i, j), not observations
        return table


class FullyObservedSeek(SeekTask):
    fully_observed = True


class Blind(Clairvoyant):
    """Its batch path draws no observations, so its recorded episodes hold none."""

    name = "test-blind"
    summary = "a batch path that forgets the observations"

    def run_episodes(self, task: Task, seeds: Any, max_steps: int, record: bool) -> Any:
        table = run_python_episodes(FullyObservedSeek(**task.options), Walk(), seeds, 0,
                                    max_steps, record)
        if not record:
            return table
        states = table.per_state["states"]
        wrong = [(int(s[0]), (1, 1)) for s in states]  # every sensor always on
        return attrs.evolve(table, per_state={"states": states,
                                              "observations": _objects(wrong)})


def _objects(values: list[Any]) -> np.ndarray:
    out = np.empty(len(values), dtype=object)
    for k, v in enumerate(values):
        out[k] = v
    return out


def test_the_solver_checks_on_a_partially_observed_task() -> None:
    task = SeekTask()
    check_solver(Observing(), task)
    check_solver(Clairvoyant(), task)
    check_solver(ConstantSolver(), task)  # refused by the core: skipped
    with pytest.raises(ConformanceError, match="observations differ"):
        check_solver(Blind(), task)
