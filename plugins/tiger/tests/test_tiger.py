"""Tiger: the export, the observation model, the draws and the exact finite-horizon values."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_tiger import LISTEN, OBSERVATIONS, OPEN_LEFT, OPEN_RIGHT, STATES, TigerTask
from hypothesis import given
from hypothesis import strategies as st

import famsec_core
from famsec_core.beliefs.tabular import TabularBeliefFilter
from famsec_core.errors import EvidenceError, ParameterError
from famsec_core.tabular_observations import TabularObservationModel, tabular_observations_of
from famsec_core.testing.belief_tree import finite_horizon_values


class FixedDraws:
    """A stand-in generator whose ``random()`` returns given numbers in turn."""

    def __init__(self, *values: float) -> None:
        self.values = list(values)

    def random(self) -> float:
        return self.values.pop(0)


def test_registered_and_partially_observed():
    task = famsec_core.create("task", "tiger")
    assert isinstance(task, TigerTask)
    assert TigerTask.fully_observed is False
    assert (task.n_actions, task.discount, task.max_steps) == (3, 0.95, 100)
    assert task.initial_observation("tiger-left") is None
    assert tabular_observations_of(task) is task.tabular_observations()


def test_tabular_export_is_the_spec_model():
    task = TigerTask()
    mdp = task.tabular()
    mdp.check()
    assert (mdp.n_states, mdp.n_actions) == (2, 3)
    assert not mdp.terminal.any()
    assert np.array_equal(mdp.initial_distribution, [0.5, 0.5])
    assert [mdp.decode(i) for i in range(2)] == list(STATES)
    for s in range(2):
        ns, p, r = mdp.row(s, LISTEN)
        assert ns.tolist() == [s] and p.tolist() == [1.0] and r.tolist() == [-1.0]
        for a, door in ((OPEN_LEFT, 0), (OPEN_RIGHT, 1)):
            ns, p, r = mdp.row(s, a)
            assert ns.tolist() == [0, 1] and p.tolist() == [0.5, 0.5]  # reset uniformly
            assert r.tolist() == [-100.0] * 2 if door == s else [10.0] * 2
    expected = mdp.expected_reward()
    assert expected.tolist() == [[-1.0, -100.0, 10.0], [-1.0, 10.0, -100.0]]


def test_observation_model():
    model = TigerTask().tabular_observations()
    assert model.labels == OBSERVATIONS
    probs = model.probabilities
    assert probs[LISTEN] == pytest.approx(np.array([[0.85, 0.15], [0.15, 0.85]]), abs=1e-15)
    assert (probs[OPEN_LEFT] == 0.5).all() and (probs[OPEN_RIGHT] == 0.5).all()
    other = TigerTask(accuracy=0.6).tabular_observations().probabilities
    assert other[LISTEN, 1] == pytest.approx([0.4, 0.6])


@pytest.mark.parametrize(("u", "heard"), [(0.0, 0), (0.8499, 0), (0.85, 1), (0.9999, 1)])
def test_observe_is_one_draw_and_the_inverse_cdf(u, heard):
    task = TigerTask()
    assert task.observe("tiger-left", LISTEN, "tiger-left", FixedDraws(u)) == \
        OBSERVATIONS[heard]
    assert task.observe("tiger-left", LISTEN, "tiger-right", FixedDraws(u)) == \
        OBSERVATIONS[1 - (u < 0.15)]
    assert task.observe("tiger-left", OPEN_LEFT, "tiger-right", FixedDraws(u)) == \
        OBSERVATIONS[int(u >= 0.5)]


@given(seed=st.integers(0, 2**32), action=st.integers(0, 2),
       state=st.sampled_from(STATES))
def test_step_and_start_draw_as_the_export(seed, action, state):
    task = TigerTask()
    mdp = task.tabular()
    a, b = np.random.default_rng(seed), np.random.default_rng(seed)
    nxt, r, terminal = task.step(state, action, a)
    j, rr = mdp.sample(mdp.encode(state), action, b)
    assert (nxt, r, terminal) == (STATES[j], rr, False)
    assert a.random() == b.random()  # one draw each
    a, b = np.random.default_rng(seed), np.random.default_rng(seed)
    assert task.sample_initial_state(a) == STATES[mdp.sample_initial(b)]
    assert a.random() == b.random()


def test_observation_frequencies_match_the_model():
    task = TigerTask()
    rng = np.random.default_rng(3)
    heard = [task.observe("tiger-right", LISTEN, "tiger-right", rng) for _ in range(20_000)]
    share = heard.count("hear-right") / len(heard)
    assert abs(share - 0.85) < 4 * np.sqrt(0.85 * 0.15 / len(heard))


def test_bad_input_is_refused_in_one_line():
    with pytest.raises(ParameterError, match="accuracy"):
        TigerTask(accuracy=0.3)
    with pytest.raises(ParameterError, match="tiger-middle"):
        TigerTask().step("tiger-middle", LISTEN, np.random.default_rng(0))
    with pytest.raises(EvidenceError, match="sums"):
        TabularObservationModel(np.full((1, 1, 2), 0.6), ("a", "b"))
    with pytest.raises(EvidenceError, match="labels"):
        TabularObservationModel(np.full((1, 1, 2), 0.5), ("a",))


@given(p=st.floats(0.0, 1.0), action=st.integers(0, 2), heard=st.integers(0, 1))
def test_belief_update_is_bayes(p, action, heard):
    task = TigerTask()
    f = TabularBeliefFilter(task.tabular(), task.tabular_observations())
    b = np.array([p, 1.0 - p])
    got = f.update(b, action, heard)
    ref = f.update_reference(b, action, heard)
    assert np.allclose(got.belief, ref.belief, atol=1e-12) and got.status == ref.status
    if action == LISTEN:  # by hand: P(left | heard) = p q / (p q + (1 - p)(1 - q))
        q = 0.85 if heard == 0 else 0.15
        assert got.belief[0] == pytest.approx(p * q / (p * q + (1 - p) * (1 - q)))
    else:  # opening resets the tiger and tells nothing
        assert got.belief.tolist() == [0.5, 0.5]
    assert f.start().tolist() == [0.5, 0.5]


def _exact(horizon):
    task = TigerTask()
    return finite_horizon_values(task.tabular(), task.tabular_observations(), [0.5, 0.5],
                                 horizon)


def test_exact_values_by_hand_for_horizons_1_and_2():
    """From the uniform belief, d = 0.95:

    H = 1: listen is worth -1; opening a door 0.5 (-100) + 0.5 (10) = -45. V_1 = -1.
    H = 2: listen, then either listen again (-1) or open the door away from the side
    heard: the tiger is there with probability 0.15, so 0.85 (10) + 0.15 (-100) = -6.5;
    listening wins, so listen-first is worth -1 + 0.95 (-1) = -1.95. Opening first is
    worth -45 + 0.95 V_1 = -45.95. V_2 = -1.95.
    """
    assert _exact(1) == pytest.approx([-1.0, -45.0, -45.0])
    assert _exact(2) == pytest.approx([-1.95, -45.95, -45.95])


def test_exact_values_for_horizons_3_to_5():
    """H = 3 by hand: listen twice; the two agree with probability 0.85^2 + 0.15^2 = 0.745,
    and then the tiger is on the heard side with probability 0.7225 / 0.745, so opening
    the other door is worth (0.7225 (10) - 0.0225 (100)) / 0.745; if they disagree
    (0.255) listen (-1). V_3 = -1 - 0.95 + 0.95^2 (4.975 - 0.255) = 2.3098."""
    v = [float(_exact(h).max()) for h in range(1, 6)]
    assert v[2] == pytest.approx(-1 - 0.95 + 0.95**2 * (7.225 - 2.25 - 0.255))
    assert v == pytest.approx([float(x) for x in _alpha_vector_values(5)], abs=1e-9)
    assert all(int(np.argmax(_exact(h))) == LISTEN for h in range(1, 6))


def _upper_envelope(vectors):
    """The alpha vectors (v_left, v_right) that are maximal somewhere on b in [0, 1]
    (value b v_left + (1 - b) v_right): the lines v_right + b (v_left - v_right)."""
    lines = {}
    for v0, v1 in vectors:
        slope = v0 - v1
        if slope not in lines or v1 > lines[slope][1]:
            lines[slope] = (v0, v1)
    ordered = [lines[k] for k in sorted(lines)]
    hull = []

    def cross(l1, l2):  # b where two lines of different slopes meet
        return (l1[1] - l2[1]) / ((l2[0] - l2[1]) - (l1[0] - l1[1]))

    for line in ordered:
        while len(hull) >= 2 and cross(hull[-2], line) <= cross(hull[-2], hull[-1]):
            hull.pop()
        hull.append(line)
    keep = []
    for i, line in enumerate(hull):
        lo = cross(hull[i - 1], line) if i > 0 else -np.inf
        hi = cross(line, hull[i + 1]) if i + 1 < len(hull) else np.inf
        if hi >= 0.0 and lo <= 1.0:
            keep.append(line)
    return keep


def _alpha_vector_values(horizon):
    """V_H(uniform), H = 1..horizon, by exact value iteration over alpha vectors (Sondik's
    backup, pruned to the upper envelope): an algorithm independent of the belief tree."""
    task = TigerTask()
    mdp, probs = task.tabular(), task.tabular_observations().probabilities
    reward = mdp.expected_reward()
    trans = np.zeros((3, 2, 2))
    for s in range(2):
        for a in range(3):
            ns, p, _r = mdp.row(s, a)
            for s2, q in zip(ns, p):
                trans[a, s, s2] += q
    gamma, gammas, values = 0.95, [np.zeros(2)], []
    for _ in range(horizon):
        new = []
        for a in range(3):
            # g[o][k](s) = sum_s' P(s' | s, a) O[a, s', o] alpha_k(s')
            g = [[trans[a] @ (probs[a, :, o] * alpha) for alpha in gammas] for o in range(2)]
            for k0 in range(len(gammas)):
                for k1 in range(len(gammas)):
                    new.append(tuple(reward[:, a] + gamma * (g[0][k0] + g[1][k1])))
        gammas = [np.array(v) for v in _upper_envelope(new)]
        values.append(max(0.5 * v[0] + 0.5 * v[1] for v in gammas))
    return values


def test_the_kit_passes_tiger():
    from famsec_core.testing import check_task

    check_task(TigerTask(max_steps=20))
