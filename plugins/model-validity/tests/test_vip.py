"""x_M on the VIP escort: the tabular model's fast path, and x_M against the p_trans mismatch."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from famsec_model_validity import SurpriseIndexFactor, random_action_walks, score_transitions

import famsec_core as fc
from famsec_core import EvidenceError, TabularTransitionModel, Transition, TransitionEvidence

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


def test_an_observation_outside_the_task_is_named() -> None:
    m = TabularTransitionModel.from_task(vip(TRUE_P))
    with pytest.raises(EvidenceError, match="observation 0 .*not a state of task 'vip-escort'"):
        SurpriseIndexFactor().assess(TransitionEvidence([Transition((1, 4), 0, (1, 99))], m))


def test_vip_rows_match_the_task() -> None:
    m = TabularTransitionModel.from_task(vip(TRUE_P))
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


def _windows(world_p: float, reps: int, length: int, seed: int) -> list[list[Transition]]:
    """``reps`` independent random-action windows of ``length`` transitions."""
    mdp = vip(world_p).tabular()
    obs = random_action_walks(mdp, reps, length, np.random.default_rng(seed))
    states = [mdp.decode(i) for i in range(mdp.n_states)]
    return [[Transition(states[s], int(a), states[s2]) for s, a, s2 in w.tolist()]
            for w in obs]


def _median_x_m(windows: list[list[Transition]], model_p: float, **params) -> float:
    model = TabularTransitionModel.from_task(vip(model_p))
    f = SurpriseIndexFactor(resamples=0, seed=3, **params)
    return float(np.median([f.assess(TransitionEvidence(w, model)).value for w in windows]))


GRID = np.round(np.arange(-0.3, 0.3001, 0.05), 2)
#: The allowed rise of the median between neighbouring grid points: Monte-Carlo noise of
#: a median over 30 windows (and the exact-tie points p_trans = 0.5 and 1, see the docs).
NOISE = 0.03


def _assert_falls_both_ways(curve: dict[float, float]) -> None:
    for sign in (1, -1):
        path = [curve[round(sign * d, 2)] for d in GRID if d >= 0]
        assert all(b <= a + NOISE for a, b in itertools.pairwise(path)), (sign, path)
        # and it really falls: each 0.1 further away is clearly lower, down to near -1
        assert path[0] > 0.95 and path[2] < path[0] - 0.3
        assert path[4] < path[2] - 0.3 and path[6] < path[4] - 0.1 and path[6] < -0.9


def test_x_m_falls_both_ways_as_the_model_departs_from_the_world() -> None:
    """World p_trans = 0.7, models 0.7 + dp: median x_M over 30 windows of 500 falls
    monotonically in |dp| on both sides (below the truth the pooled measure used to level
    off near -0.1 from dp = -0.15: rows whose model ranks the intended move least likely
    and rows that rank it most likely cancel when pooled; the strata keep them apart)."""
    windows = _windows(TRUE_P, 30, 500, seed=41)
    curve = {float(d): _median_x_m(windows, TRUE_P + d) for d in GRID}
    _assert_falls_both_ways(curve)
    assert _median_x_m(windows, 0.4, strata="none") > -0.5  # the old plateau, for the record


def test_x_m_falls_both_ways_as_the_world_departs_from_the_model() -> None:
    """A fixed model (p_trans = 0.7) scored on worlds 0.7 + dp (the world drifting)."""
    curve = {float(d): _median_x_m(_windows(TRUE_P + d, 30, 500, seed=43 + i), TRUE_P)
             for i, d in enumerate(GRID)}
    _assert_falls_both_ways(curve)


def test_single_window_falls_and_flags_zero_probability(observed) -> None:
    truth = _x_m(observed, TRUE_P)
    assert truth.value > 0.9 and truth.inputs["p_value"] > 0.05
    values = [truth.value] + [_x_m(observed, p).value for p in (0.6, 0.5, 0.4)]
    assert values == sorted(values, reverse=True)
    one = _x_m(observed, 1.0)
    assert one.value < -0.9 and one.inputs["zero_probability"]


def test_correct_model_is_near_plus_one_at_every_window_size() -> None:
    model = TabularTransitionModel.from_task(vip(TRUE_P))
    f = SurpriseIndexFactor(resamples=0, seed=5)
    for n, reps in ((20, 60), (50, 60), (100, 40), (500, 20), (2000, 10)):
        values = [f.assess(TransitionEvidence(w, model)).value
                  for w in _windows(TRUE_P, reps, n, seed=n)]
        assert np.median(values) > 0.99, n
        assert np.mean(values) > 0.5, n


def test_correct_model_windows_are_uniform() -> None:
    """Statistical check at a fixed seed: SIs of the true model pass a uniformity test,
    pooled and within each stratum."""
    from scipy import stats

    obs = walk(vip(TRUE_P), 2000, seed=77)
    r = SurpriseIndexFactor(seed=3).assess(
        TransitionEvidence(obs, TabularTransitionModel.from_task(vip(TRUE_P))))
    si, stratum = np.array(r.inputs["surprise"]), np.array(r.inputs["stratum"])
    assert stats.kstest(si, "uniform").pvalue > 0.01
    assert len(r.inputs["strata"]) == 2  # moves (0.3, 0.7) and certain rows (1.0,)
    for g in range(2):
        assert stats.kstest(si[stratum == g], "uniform").pvalue > 0.01
    assert r.inputs["p_value"] > 0.01
