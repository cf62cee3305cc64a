"""The dense observation model of a hidden-state tabular task and its exact belief filter."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import TabularMDP
from famsec_core.beliefs.result import BeliefStatus
from famsec_core.beliefs.tabular import TabularBeliefFilter, belief_entropy
from famsec_core.errors import EvidenceError, PluginError
from famsec_core.tabular import sample_row
from famsec_core.tabular_observations import TabularObservationModel, tabular_observations_of
from famsec_core.testing.belief_tree import finite_horizon_values


def _pomdp(seed: int, n: int = 4, n_actions: int = 2, n_obs: int = 3, zeros: float = 0.3
           ) -> tuple[TabularMDP, TabularObservationModel]:
    rng = np.random.default_rng(seed)
    terminal = np.zeros(n, dtype=bool)
    terminal[n - 1] = True
    ptr, nxt, prob, rew = [0], [], [], []
    for s in range(n):
        for _a in range(n_actions):
            if terminal[s]:
                row = [(s, 1.0)]
            else:
                targets = rng.choice(n, size=int(rng.integers(1, n + 1)), replace=False)
                row = list(zip(targets.tolist(), rng.dirichlet(np.ones(targets.size)).tolist()))
            for s2, p in row:
                nxt.append(s2)
                prob.append(p)
                rew.append(0.0 if terminal[s] else float(rng.normal()))
            ptr.append(len(nxt))
    probs = rng.dirichlet(np.ones(n_obs), size=(n_actions, n))
    probs[rng.random(probs.shape) < zeros] = 0.0
    probs[..., -1] += (probs.sum(axis=2) == 0)
    probs /= probs.sum(axis=2, keepdims=True)
    init = np.full(n, 1.0 / (n - 1))
    init[n - 1] = 0.0
    mdp = TabularMDP(n_states=n, n_actions=n_actions, row_ptr=ptr, next_state=nxt, prob=prob,
                     reward=rew, terminal=terminal, initial_state=0, discount=0.9,
                     decode=int, encode=int, initial_distribution=init)
    return mdp, TabularObservationModel(probs, tuple(range(n_obs)))


@given(seed=st.integers(0, 10_000), action=st.integers(0, 1), obs=st.integers(0, 2),
       steps=st.integers(0, 3))
def test_the_compiled_update_is_bayes_and_sums_to_one(seed, action, obs, steps):
    mdp, model = _pomdp(seed)
    f = TabularBeliefFilter(mdp, model)
    b = f.start()
    rng = np.random.default_rng(seed)
    for _ in range(steps):  # a reachable belief
        b = f.update(b, int(rng.integers(2)), int(rng.integers(3))).belief
    got, ref = f.update(b, action, obs), f.update_reference(b, action, obs)
    assert got.status == ref.status
    assert np.allclose(got.belief, ref.belief, atol=1e-12)
    assert got.belief.sum() == pytest.approx(1.0) and got.belief[mdp.terminal].sum() == 0
    if got.status is BeliefStatus.OK:  # brute-force Bayes over the joint (s, s', o)
        joint = np.zeros(mdp.n_states)
        for s in range(mdp.n_states):
            ns, p, _r = mdp.row(s, action)
            for s2, q in zip(ns, p):
                if not mdp.terminal[s2]:
                    joint[s2] += b[s] * q * model.probabilities[action, s2, obs]
        assert np.allclose(got.belief, joint / joint.sum(), atol=1e-12)
        assert got.log_evidence == pytest.approx(np.log(joint.sum()))


def test_an_impossible_observation_falls_back_to_the_prediction():
    probs = np.zeros((1, 2, 2))
    probs[0, :, 0] = 1.0  # observation 1 never happens
    ptr, nxt, prob = [0, 2, 4], [0, 1, 0, 1], [0.3, 0.7, 0.6, 0.4]
    mdp = TabularMDP(n_states=2, n_actions=1, row_ptr=ptr, next_state=nxt, prob=prob,
                     reward=[0.0] * 4, terminal=[False, False], initial_state=0,
                     discount=0.9, decode=int, encode=int)
    f = TabularBeliefFilter(mdp, TabularObservationModel(probs, ("a", "b")))
    step = f.update([0.5, 0.5], 0, 1)
    assert step.status is BeliefStatus.OBSERVATION_IMPOSSIBLE and step.flagged
    assert step.belief == pytest.approx([0.45, 0.55])
    assert f.start().tolist() == [1.0, 0.0]  # the fixed initial state
    with pytest.raises(EvidenceError, match="no mass"):
        f.start(allowed=[False, True])


@given(seed=st.integers(0, 10_000), u=st.floats(0.0, 1.0, exclude_max=True))
def test_sampling_is_one_draw_and_the_inverse_cdf(seed, u):
    _mdp, model = _pomdp(seed)
    for a in range(model.n_actions):
        for s in range(model.n_states):
            row, cdf = model.probabilities[a, s], model.cdf[a, s]
            want = sample_row(row.tolist(), u)
            # the compiled rule over the running sums: the first k with u < cdf[k]
            assert want == next((k for k, c in enumerate(cdf) if u < c), row.size - 1)

            class One:
                def random(self) -> float:
                    return u

            assert model.sample(a, s, One()) == want  # type: ignore[arg-type]


def test_model_checks_and_lookups():
    model = TabularObservationModel(np.full((1, 2, 2), 0.5), ("l", "r"))
    assert (model.n_actions, model.n_states, model.n_observations) == (1, 2, 2)
    assert model.index("r") == 1 and model.label(0) == "l"
    with pytest.raises(EvidenceError, match="'x'"):
        model.index("x")
    with pytest.raises(EvidenceError, match="shape"):
        TabularObservationModel(np.full((2, 2), 0.5), ("l", "r"))
    with pytest.raises(EvidenceError, match="repeat"):
        TabularObservationModel(np.full((1, 1, 2), 0.5), ("l", "l"))
    with pytest.raises(EvidenceError, match=">= 0"):
        TabularObservationModel(np.array([[[1.5, -0.5]]]), ("l", "r"))
    with pytest.raises(EvidenceError, match="export has 1 and 3"):
        model.check_against(3, 1)
    assert belief_entropy([0.5, 0.5, 0.0]) == pytest.approx(np.log(2))
    assert belief_entropy([1.0, 0.0]) == 0.0


def test_a_task_that_returns_something_else_is_the_plugins_bug():
    class Broken:
        def tabular_observations(self):
            return np.zeros(3)

    class NoModel:
        pass

    assert tabular_observations_of(NoModel()) is None
    with pytest.raises(PluginError, match="TabularObservationModel"):
        tabular_observations_of(Broken())


def test_finite_horizon_values_of_a_one_state_problem():
    """One state, action 0 pays 1, action 1 pays 2, d = 0.9: V_H = 2 (1 - 0.9^H) / 0.1."""
    mdp = TabularMDP(n_states=1, n_actions=2, row_ptr=[0, 1, 2], next_state=[0, 0],
                     prob=[1.0, 1.0], reward=[1.0, 2.0], terminal=[False], initial_state=0,
                     discount=0.9, decode=int, encode=int)
    model = TabularObservationModel(np.ones((2, 1, 1)), ("nothing",))
    for h in range(4):
        q = finite_horizon_values(mdp, model, [1.0], h)
        v = 2 * (1 - 0.9**h) / 0.1
        assert q.max() == pytest.approx(v)
        if h:
            assert q[0] == pytest.approx(1 + 0.9 * 2 * (1 - 0.9**(h - 1)) / 0.1)
