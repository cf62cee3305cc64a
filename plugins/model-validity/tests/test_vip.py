"""x_M on the VIP escort: the tabular adapter, and x_M against the p_trans mismatch."""

from __future__ import annotations

import numpy as np
import pytest

import famsec_core as fc
from famsec_core import EvidenceError, Transition, TransitionEvidence
from famsec_model_validity import SurpriseIndexFactor, TabularTransitionModel, score_transitions

TRUE_P = 0.7


def vip(p_trans: float) -> fc.Task:
    return fc.create("task", "vip-escort", p_trans=p_trans)


def walk(task: fc.Task, n: int, seed: int) -> list[Transition]:
    """``n`` transitions of uniformly random actions, restarting after each episode."""
    rng = np.random.default_rng(seed)
    out, s = [], task.initial_state()
    while len(out) < n:
        a = int(rng.integers(task.n_actions))
        s2, _, term = task.step(s, a, rng)
        out.append(Transition(s, a, s2))
        s = task.initial_state() if term else s2
    return out


@pytest.fixture(scope="module")
def observed() -> list[Transition]:
    return walk(vip(TRUE_P), 3000, seed=2024)


def test_adapter_rejects_states_and_actions_outside_the_task() -> None:
    m = TabularTransitionModel.from_task(vip(TRUE_P))
    assert m.contains((1, 4)) and not m.contains((14, 1))
    for bad in [(0, 5), (14, 1), (1, 14), (1,), "start", (1.5, 2)]:
        with pytest.raises(EvidenceError, match="not a state of task 'vip-escort'"):
            m.next_state_distribution(bad, 0)
    for bad in [4, -1, 1.5, True, "0"]:
        with pytest.raises(EvidenceError, match=r"not an action .*0\.\.3"):
            m.next_state_distribution((1, 4), bad)
    with pytest.raises(EvidenceError, match="observation 0 .*not a state"):
        SurpriseIndexFactor().assess(TransitionEvidence([Transition((1, 4), 0, (1, 99))], m))


def test_adapter_distribution_matches_the_tabular_row() -> None:
    task = vip(TRUE_P)
    m = TabularTransitionModel.from_task(task)
    states, probs = m.next_state_distribution((1, 4), 0)
    assert probs.sum() == pytest.approx(1.0)
    # UGV heads for node 2 (first neighbour of 1) with p_trans; pursuer at 4 has 3 neighbours
    joint = dict(zip(states, probs))
    assert joint[(2, 4)] == pytest.approx(TRUE_P / 4)
    assert joint[(10, 5)] == pytest.approx((1 - TRUE_P) / 4)


def test_fast_path_equals_generic_path(observed: list[Transition]) -> None:
    m = TabularTransitionModel.from_task(vip(0.8))

    class Generic:  # only the TransitionModel protocol
        def next_state_distribution(self, state, action):
            return m.next_state_distribution(state, action)

    fast = score_transitions(m, observed[:400])
    slow = score_transitions(Generic(), observed[:400])
    for a, b in zip(fast, slow):
        assert (a.probability, a.less, a.tie) == pytest.approx((b.probability, b.less, b.tie))
    idx = np.array([[m.index(t.state), t.action, m.index(t.next_state)]
                    for t in observed[:400]])
    p, less, tie = m.surprise_parts_indices(idx[:, 0], idx[:, 1], idx[:, 2])
    assert p == pytest.approx([a.probability for a in fast])
    assert less == pytest.approx([a.less for a in fast])
    assert tie == pytest.approx([a.tie for a in fast])


def _x_m(world: list[Transition], model_p: float) -> fc.FactorResult:
    model = TabularTransitionModel.from_task(vip(model_p))
    return SurpriseIndexFactor(seed=1).assess(TransitionEvidence(world, model))


def _falls(results: list[fc.FactorResult]) -> None:
    omegas = [r.inputs["omega2"] for r in results]
    values = [r.value for r in results]
    assert all(a < b for a, b in zip(omegas, omegas[1:])), omegas
    assert all(a >= b for a, b in zip(values, values[1:])), values


def test_x_m_falls_as_the_model_departs_from_the_world(observed) -> None:
    """World p_trans = 0.7 scored against other models (the model is wrong by dp).

    Above the truth the fall is monotone to p_trans = 1 (where slips get probability
    0); below it only down to about dp = -0.15 (see docs/model-validity.md: a model
    with p_trans = 1/deg(u) is uniform on those rows and cannot be surprised there).
    """
    truth = _x_m(observed, TRUE_P)
    assert truth.value > 0.9 and truth.inputs["p_value"] > 0.05
    _falls([truth] + [_x_m(observed, p) for p in (0.8, 0.9, 1.0)])
    _falls([truth, _x_m(observed, 0.6)])
    one = _x_m(observed, 1.0)
    assert one.value < -0.9 and one.inputs["zero_probability"]


def test_x_m_falls_as_the_world_departs_from_the_model() -> None:
    """A fixed model (p_trans = 0.7) scored on worlds with other p_trans (SPEC 6)."""
    results = {p: _x_m(walk(vip(p), 3000, seed=31), TRUE_P)
               for p in (0.4, 0.5, 0.6, 0.7, 0.8, 0.9)}
    assert results[TRUE_P].value > 0.9
    _falls([results[p] for p in (0.7, 0.8, 0.9)])
    _falls([results[p] for p in (0.7, 0.6, 0.5, 0.4)])


def test_correct_model_windows_are_uniform() -> None:
    """Statistical check at a fixed seed: SIs of the true model pass a uniformity test."""
    from scipy import stats

    obs = walk(vip(TRUE_P), 2000, seed=77)
    r = SurpriseIndexFactor(seed=3).assess(
        TransitionEvidence(obs, TabularTransitionModel.from_task(vip(TRUE_P))))
    assert stats.kstest(r.inputs["surprise"], "uniform").pvalue > 0.01
    assert r.inputs["p_value"] > 0.01
