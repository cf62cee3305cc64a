"""The exact belief: a distribution, 0 at the UGV's node, Bayes over the joint export,
compiled = reference, and the flagged fallbacks."""

from __future__ import annotations

import functools

import networkx as nx
import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core.beliefs import BeliefStatus, ExactBeliefFilter
from famsec_core.errors import EvidenceError, ParameterError
from famsec_core.observation_model import SensorObservationModel

#: The authors' sensor nodes on the original network as 0-based indices (ids 1,3,5,...).
AUTHORS = (0, 2, 4, 5, 6, 7, 8, 9, 11)

NETWORKS = ("original", "medium", "random-9", "random-14")


@functools.cache
def escort(network: str, swap: bool) -> fc.Task:
    if network.startswith("random-"):
        return fc.create("task", "vip-escort", network="random",
                         n_nodes=int(network.split("-")[1]), net_seed=3,
                         swap_is_capture=swap)
    return fc.create("task", "vip-escort", network=network, swap_is_capture=swap)


@st.composite
def steps(draw: st.DrawFn) -> tuple:
    """(task, sensor model, belief, u, a, u', bits): u' a possible move of the UGV."""
    task = escort(draw(st.sampled_from(NETWORKS)), draw(st.booleans()))
    mdp = task.tabular()
    lay = mdp.factored
    n = lay.n_uncontrolled
    if draw(st.booleans()) and n == 13:
        sensors = AUTHORS
    else:
        sensors = tuple(sorted(draw(st.sets(st.integers(0, n - 1), max_size=n))))
    # exact 0 and 1 reach the fallbacks; tiny values would underflow the reference's
    # product (the kernel's log-space likelihood does not), so they are left out
    prob = st.one_of(st.sampled_from([0.0, 1.0, 0.85, 0.15]), st.floats(1e-3, 1.0 - 1e-3))
    model = SensorObservationModel(n, sensors, draw(prob), draw(prob), allow_inverted=True)
    exit0 = task.exit - 1
    u = draw(st.integers(0, n - 1).filter(lambda v: v != exit0))
    a = draw(st.integers(0, lay.n_actions - 1))
    row = u * lay.n_actions + a
    lo, hi = lay.controlled_ptr[row], lay.controlled_ptr[row + 1]
    u_next = int(draw(st.sampled_from(lay.controlled_next[lo:hi].tolist())))
    assume(not lay.terminal[u_next].all())  # a move onto the exit ends the episode
    support = draw(st.sets(st.integers(0, n - 1).filter(lambda p: p != u), min_size=1,
                           max_size=4))
    weights = np.zeros(n)
    for p in support:
        weights[p] = draw(st.floats(0.01, 1.0))
    belief = weights / weights.sum()
    bits = tuple(draw(st.lists(st.integers(0, 1), min_size=model.n_sensors,
                               max_size=model.n_sensors)))
    return task, model, belief, u, a, u_next, bits


def _brute_force(task: fc.Task, model: SensorObservationModel, belief: np.ndarray, u: int,
                 a: int, u_next: int, bits: tuple) -> tuple[np.ndarray | None, float]:
    """Bayes over the joint (u, p) transitions of the tabular export: the posterior (None:
    impossible) and the normaliser P(u', o, episode goes on | b, a)."""
    mdp = task.tabular()
    n = task.n_nodes
    post = np.zeros(n)
    for p in range(n):
        if belief[p] == 0.0:
            continue
        ns, prob, _ = mdp.row(mdp.encode((u + 1, p + 1)), a)
        for s2, q in zip(np.asarray(ns).tolist(), np.asarray(prob).tolist()):
            u2, p2 = mdp.decode(s2)
            if u2 - 1 != u_next or mdp.terminal[s2]:
                continue
            lik = 1.0
            for s, o in zip(model.sensors, bits):
                d = model.tp if s == p2 - 1 else model.fp
                lik *= d if o else 1.0 - d
            post[p2 - 1] += belief[p] * q * lik
    total = post.sum()
    return (post / total if total > 0 else None), float(total)


@settings(max_examples=150, deadline=None)
@given(steps())
def test_the_update_is_bayes_over_the_joint_model(step: tuple) -> None:
    task, model, belief, u, a, u_next, bits = step
    filt = ExactBeliefFilter(task.tabular().factored, model)
    got = filt.update(belief, u, u_next, bits)
    ref = filt.update_reference(belief, u, u_next, bits)
    event(f"status {got.status.name}")
    # a distribution, 0 at the UGV's node
    assert got.belief.sum() == pytest.approx(1.0, abs=1e-12)
    assert (got.belief >= 0).all()
    assert got.belief[u_next] == 0.0
    # compiled = numpy reference
    assert got.status == ref.status
    np.testing.assert_allclose(got.belief, ref.belief, rtol=1e-9, atol=1e-14)
    if got.status is BeliefStatus.OK:
        assert got.log_evidence == pytest.approx(ref.log_evidence, rel=1e-9, abs=1e-12)
    else:
        assert got.log_evidence == ref.log_evidence == -np.inf
    # = Bayes over the joint export
    bayes, total = _brute_force(task, model, belief, u, a, u_next, bits)
    if bayes is None:
        assert got.flagged
    else:
        assert got.status is BeliefStatus.OK
        np.testing.assert_allclose(got.belief, bayes, rtol=1e-9, atol=1e-14)
        # the evidence is the joint normaliser without the UGV's own move probability
        lay = task.tabular().factored
        lo, hi = lay.controlled_ptr[u * lay.n_actions + a], \
            lay.controlled_ptr[u * lay.n_actions + a + 1]
        k = lay.controlled_prob[lo:hi][lay.controlled_next[lo:hi] == u_next].sum()
        assert got.log_evidence == pytest.approx(np.log(total / k), rel=1e-9, abs=1e-9)


def test_the_swap_pair_is_left_out_only_with_swap_is_capture() -> None:
    # UGV at 2 -> 3, pursuer surely at 3: the walk takes it to 2, 3 or 4 (path 1-2-3-4-5).
    g = nx.path_graph(range(1, 6))
    for swap, expected in ((False, [0, 0.5, 0, 0.5, 0]), (True, [0, 0, 0, 1.0, 0])):
        task = fc.create("task", "vip-escort", network=g, ugv_start=1, pursuer_start=3,
                         exit=5, swap_is_capture=swap)
        model = SensorObservationModel(5, [])
        filt = ExactBeliefFilter(task.tabular().factored, model)
        out = filt.update([0, 0, 1.0, 0, 0], 1, 2, [])
        np.testing.assert_allclose(out.belief, expected)
        assert out.status is BeliefStatus.OK


def test_an_impossible_observation_falls_back_to_the_prediction_and_flags() -> None:
    task = escort("original", False)
    model = SensorObservationModel(13, AUTHORS, tp=1.0, fp=0.0)
    filt = ExactBeliefFilter(task.tabular().factored, model)
    belief = np.zeros(13)
    belief[3] = 1.0                     # pursuer surely at node 4: next at 3, 4, 5 or 7
    bits = np.zeros(9, dtype=np.uint8)
    bits[AUTHORS.index(11)] = 1         # a detection at node 12: impossible with fp = 0
    for update in (filt.update, filt.update_reference):
        out = update(belief, 0, 1, bits)
        assert out.status is BeliefStatus.OBSERVATION_IMPOSSIBLE and out.flagged
        np.testing.assert_allclose(out.belief[[2, 3, 4, 6]], 0.25)
        assert out.log_evidence == -np.inf


def test_a_prediction_that_cannot_go_on_flags_and_spreads_uniformly() -> None:
    # Path 1-2-3, exit 3; UGV at 2 moves to 1 where the pursuer surely is: it stays
    # (caught) or moves to 2 (a swap, caught).
    task = fc.create("task", "vip-escort", network=nx.path_graph(range(1, 4)), ugv_start=2,
                     pursuer_start=1, exit=3, swap_is_capture=True)
    filt = ExactBeliefFilter(task.tabular().factored, SensorObservationModel(3, [0]))
    for update in (filt.update, filt.update_reference):
        out = update([1.0, 0, 0], 1, 0, [1])
        assert out.status is BeliefStatus.PREDICTION_IMPOSSIBLE
        np.testing.assert_allclose(out.belief, [0, 0.5, 0.5])


def test_a_perfect_sensor_everywhere_makes_the_belief_the_true_node() -> None:
    task = escort("original", False)
    model = SensorObservationModel(13, range(13), tp=1.0, fp=0.0)
    filt = ExactBeliefFilter(task.tabular().factored, model)
    rng = np.random.default_rng(1)
    belief = filt.start(np.eye(13)[3], 0)
    u, p = 0, 3
    for _ in range(20):
        state, _, done = task.step((u + 1, p + 1), int(rng.integers(task.n_actions)), rng)
        if done:
            break
        u2, p = state[0] - 1, state[1] - 1
        out = filt.update(belief, u, u2, model.sample(p, rng))
        assert out.status is BeliefStatus.OK
        np.testing.assert_array_equal(out.belief, np.eye(13)[p])
        belief, u = out.belief, u2


def test_bad_steps_are_refused() -> None:
    task = escort("original", False)
    filt = ExactBeliefFilter(task.tabular().factored, SensorObservationModel(13, AUTHORS))
    b = filt.start(np.full(13, 1 / 13), 0)
    assert b[0] == 0.0 and b.sum() == pytest.approx(1.0)
    bits = np.zeros(9)
    with pytest.raises(EvidenceError, match="summing to 1"):
        filt.update(b * 2, 0, 1, bits)
    with pytest.raises(EvidenceError, match="u_next 13"):
        filt.update(b, 0, 13, bits)
    with pytest.raises(EvidenceError, match="ends the episode"):
        filt.update(b, 7, 12, bits)      # node 13 is the exit
    with pytest.raises(EvidenceError, match="zeros and ones"):
        filt.update(b, 0, 1, bits[:3])
    with pytest.raises(ParameterError, match="covers 5 nodes"):
        ExactBeliefFilter(task.tabular().factored, SensorObservationModel(5, [0]))


@settings(max_examples=200)
@given(st.integers(1, 60), st.data())
def test_the_compiled_log_likelihood_agrees_with_the_model(n: int, data: st.DataObject) -> None:
    """The kernel's log-likelihood (summed left to right) and the model's numpy one (summed
    pairwise) are two implementations of one formula: the same impossible nodes and values
    within rounding, for any field, with exact 0 and 1 probabilities too."""
    from famsec_core.beliefs.exact_numba import sensor_log_likelihood_kernel

    sensors = sorted(data.draw(st.sets(st.integers(0, n - 1))))
    prob = st.one_of(st.sampled_from([0.0, 1.0, 0.85, 0.15]), st.floats(0.0, 1.0))
    model = SensorObservationModel(n, sensors, data.draw(prob), data.draw(prob),
                                   allow_inverted=True)
    bits = np.array(data.draw(st.lists(st.integers(0, 1), min_size=len(sensors),
                                       max_size=len(sensors))), dtype=np.uint8)
    compiled = sensor_log_likelihood_kernel(bits, model.sensor_index, float(model.tp),
                                            float(model.fp), n)
    reference = model.log_likelihood(bits)
    np.testing.assert_array_equal(np.isneginf(compiled), np.isneginf(reference))
    np.testing.assert_allclose(compiled, reference, rtol=1e-12, atol=1e-12)


@given(n_c=st.integers(1, 4), n_h=st.integers(1, 6), seed=st.integers(0, 2**32 - 1),
       empty=st.booleans())
def test_the_start_block_is_the_prior_restricted_or_uniform(n_c: int, n_h: int, seed: int,
                                                            empty: bool) -> None:
    """``start_block_kernel`` (QMDP's and POMCP's start): the prior's block at ``u`` off
    the terminal states, normalised; uniform over those states when it has no mass there."""
    from famsec_core.beliefs.exact_numba import start_block_kernel

    rng = np.random.default_rng(seed)
    terminal = rng.random(n_c * n_h) < 0.3
    prior = rng.random(n_c * n_h) * (rng.random(n_c * n_h) < 0.7)
    u = int(rng.integers(n_c))
    block = slice(u * n_h, (u + 1) * n_h)
    if empty:
        prior[block] = 0.0
    out = np.empty(n_h)
    ok = start_block_kernel(prior, u, n_h, terminal, out)
    kept = np.where(terminal[block], 0.0, prior[block])
    alive = ~terminal[block]
    if kept.sum() > 0:
        assert ok and np.allclose(out, kept / kept.sum(), rtol=1e-15, atol=0)
    else:
        assert not ok
        assert np.array_equal(out, np.where(alive, 1.0 / max(1, alive.sum()), 0.0))
