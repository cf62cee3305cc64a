"""The tabular transition model: state and action checks, merged rows, surprise ingredients."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from famsec_core import (
    EvidenceError,
    SurpriseModel,
    SurpriseParts,
    TabularMDP,
    TabularTransitionModel,
    TransitionModel,
)
from famsec_core.surprise import tie_structure

# States "a", "b" and the terminal "goal"; actions 0 and 1. Rows are s * 2 + a. Row (a, 0)
# lists "b" twice (0.25 + 0.25), so the model must merge it: a 0.5 / 0.5 tie with "a".
ROWS = [
    [(0, 0.5, -1.0), (1, 0.25, -1.0), (1, 0.25, -2.0)],   # (a, 0)
    [(1, 0.2, 0.0), (2, 0.7, 10.0), (0, 0.1, 0.0)],       # (a, 1)
    [(0, 1.0, -2.0)],                                     # (b, 0)
    [(2, 0.3, 10.0), (1, 0.7, -1.0)],                     # (b, 1)
    [(2, 1.0, 0.0)],                                      # (goal, 0)
    [(2, 1.0, 0.0)],                                      # (goal, 1)
]
NAMES = ("a", "b", "goal")


def mdp() -> TabularMDP:
    ptr = np.cumsum([0] + [len(r) for r in ROWS])
    flat = [t for r in ROWS for t in r]
    return TabularMDP(n_states=3, n_actions=2, row_ptr=ptr, next_state=[t[0] for t in flat],
                      prob=[t[1] for t in flat], reward=[t[2] for t in flat],
                      terminal=[False, False, True], initial_state=0, discount=0.9,
                      decode=NAMES.__getitem__, encode=NAMES.index)


@pytest.fixture
def model() -> TabularTransitionModel:
    return TabularTransitionModel(mdp(), label="task 'toy'")


def test_it_is_a_transition_model_with_the_fast_path(model: TabularTransitionModel) -> None:
    assert isinstance(model, TransitionModel) and isinstance(model, SurpriseModel)


def test_states_and_actions_outside_the_task_are_refused(model: TabularTransitionModel
                                                         ) -> None:
    assert model.contains("b") and not model.contains("c")
    assert model.index("goal") == 2
    for bad in ["c", 1, ("a",), None]:
        with pytest.raises(EvidenceError, match="not a state of task 'toy'"):
            model.next_state_distribution(bad, 0)
    for bad in [2, -1, 1.5, True, "0"]:
        with pytest.raises(EvidenceError, match=r"must be an integer from 0 to 1 \(the actions "
                                                r"of task 'toy'\)"):
            model.next_state_distribution("a", bad)
    with pytest.raises(EvidenceError, match="outside task 'toy'"):
        model.surprise_parts_indices(np.array([3]), np.array([0]), np.array([0]))


def test_distribution_merges_repeated_next_states(model: TabularTransitionModel) -> None:
    states, probs = model.next_state_distribution("a", 0)
    assert dict(zip(states, probs.tolist(), strict=True)) == {"a": 0.5, "b": 0.5}
    states, probs = model.next_state_distribution("a", 1)
    assert dict(zip(states, probs.tolist(), strict=True)) == pytest.approx(
        {"a": 0.1, "b": 0.2, "goal": 0.7})


def _direct(probs: dict[Any, float], observed: Any) -> tuple[float, float, float]:
    """(probability, less, tie) by definition, for distinct probabilities or exact ties."""
    px = probs.get(observed, 0.0)
    if px == 0.0:
        return 0.0, 0.0, 0.0
    return (px, sum(q for q in probs.values() if q < px),
            sum(q for q in probs.values() if q == px))


@pytest.mark.parametrize("state, action", [("a", 0), ("a", 1), ("b", 0), ("b", 1)])
def test_surprise_parts_follow_the_definition(model: TabularTransitionModel, state: str,
                                              action: int) -> None:
    states, probs = model.next_state_distribution(state, action)
    dist = dict(zip(states, probs.tolist(), strict=True))
    for observed in NAMES:
        parts = model.surprise_parts(state, action, observed)
        assert (parts.probability, parts.less, parts.tie) == pytest.approx(
            _direct(dist, observed))
        assert parts.structure == tie_structure(probs)
    assert model.surprise_parts("a", 0, "a") == SurpriseParts(0.5, 0.0, 1.0, (1.0,))


def test_bulk_scoring_agrees_with_one_by_one(model: TabularTransitionModel) -> None:
    s = np.array([0, 0, 0, 1, 1, 0])
    a = np.array([0, 1, 1, 1, 0, 0])
    ns = np.array([1, 2, 0, 1, 0, 2])
    p, less, tie = model.surprise_parts_indices(s, a, ns)
    for i in range(s.size):
        one = model.surprise_parts(NAMES[s[i]], int(a[i]), NAMES[ns[i]])
        assert (p[i], less[i], tie[i]) == pytest.approx((one.probability, one.less, one.tie))
    ids, structures = model.structure_indices(s, a)
    assert [structures[i] for i in ids] == [
        model.surprise_parts(NAMES[si], int(ai), "a").structure for si, ai in zip(s, a)]


def test_a_task_without_a_tabular_export_gives_no_model() -> None:
    class NoExport:
        def tabular(self) -> None:
            return None

        def label(self) -> str:
            return "task 'none'"

    with pytest.raises(EvidenceError, match="task 'none' has no tabular export"):
        TabularTransitionModel.from_task(NoExport())  # type: ignore[arg-type]
