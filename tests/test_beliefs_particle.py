"""The particle filter: systematic resampling, determinism, fallbacks, and convergence to
the exact belief as the particles grow."""

from __future__ import annotations

import functools

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core.beliefs import (
    BeliefStatus,
    ExactBeliefFilter,
    FactoredGenerativeModel,
    ParticleBelief,
    ParticleFilter,
    systematic_resample,
)
from famsec_core.errors import EvidenceError, ParameterError
from famsec_core.observation_model import SensorObservationModel
from famsec_core.tabular import sample_row

AUTHORS = (0, 2, 4, 5, 6, 7, 8, 9, 11)

#: Particle counts of the convergence test and the largest count's tolerance on the
#: total-variation distance to the exact belief, averaged over the first STEPS steps of
#: true episodes (measured: 0.035, 0.013 and 0.0038; the error falls as about 1/sqrt(n)).
COUNTS = (1_000, 10_000, 100_000)
TV_TOLERANCE = 0.01
STEPS = 45


@functools.cache
def original() -> fc.Task:
    return fc.create("task", "vip-escort", network="original")


@given(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=50), st.integers(0, 2**32))
def test_systematic_resampling_keeps_each_count_within_one(weights: list, seed: int) -> None:
    w = np.array(weights)
    if w.sum() <= 0:
        w = np.ones_like(w)
    idx = systematic_resample(w, np.random.default_rng(seed))
    counts = np.bincount(idx, minlength=w.size)
    expected = w / w.sum() * w.size
    assert (np.abs(counts - expected) < 1.0 + 1e-9).all()
    assert (counts[w == 0] == 0).all()


def test_equal_weights_resample_to_the_particles_themselves() -> None:
    idx = systematic_resample(np.full(7, 1 / 7), np.random.default_rng(0))
    assert idx.tolist() == list(range(7))


def test_propagation_follows_the_tabular_sampling_convention() -> None:
    lay = original().tabular().factored
    model = FactoredGenerativeModel(lay, SensorObservationModel(13, AUTHORS))
    particles = np.arange(13).repeat(20)
    moved = model.propagate(particles, (0, 1), np.random.default_rng(5))
    twin = np.random.default_rng(5)
    for p, q in zip(particles.tolist(), moved.tolist()):
        lo, hi = lay.uncontrolled_ptr[p], lay.uncontrolled_ptr[p + 1]
        k = sample_row(lay.uncontrolled_prob[lo:hi].tolist(), twin.random())
        assert q == lay.uncontrolled_next[lo + k]


def test_the_filter_is_deterministic_given_its_generator() -> None:
    lay = original().tabular().factored
    pf = ParticleFilter(FactoredGenerativeModel(lay, SensorObservationModel(13, AUTHORS)),
                        500)
    runs = []
    for _ in range(2):
        rng = np.random.default_rng(11)
        b = pf.from_distribution(np.eye(13)[3], rng)
        for u, u2 in ((0, 1), (1, 2), (2, 8)):
            b = pf.update(b, (u, u2), np.zeros(9, dtype=np.uint8), rng).belief
        runs.append((b.particles.copy(), b.weights.copy()))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def _episode(seed: int, steps: int) -> list[tuple[int, int, np.ndarray]]:
    """A true trajectory of the escort with the authors' sensors: (u, u', bits)."""
    task, model = original(), SensorObservationModel(13, AUTHORS)
    rng = np.random.default_rng(seed)
    state, out = task.initial_state(), []
    for _ in range(steps):
        nxt, _, done = task.step(state, int(rng.integers(task.n_actions)), rng)
        if done:
            break
        out.append((state[0] - 1, nxt[0] - 1, model.sample(nxt[1] - 1, rng)))
        state = nxt
    return out


def _mean_tv(n_particles: int) -> float:
    lay = original().tabular().factored
    model = SensorObservationModel(13, AUTHORS)
    exact = ExactBeliefFilter(lay, model)
    pf = ParticleFilter(FactoredGenerativeModel(lay, model), n_particles)
    tvs: list[float] = []
    seed = 0
    while len(tvs) < STEPS:
        seed += 1
        rng = np.random.default_rng(100 + seed)
        prior = exact.start(np.full(13, 1 / 13), 0)
        b, pb = prior, pf.from_distribution(prior, rng)
        for u, u2, bits in _episode(seed, 15):
            b = exact.update(b, u, u2, bits).belief
            pb = pf.update(pb, (u, u2), bits, rng).belief
            tvs.append(0.5 * np.abs(pb.histogram(13) - b).sum())
    return float(np.mean(tvs[:STEPS]))


def test_the_estimate_converges_to_the_exact_belief() -> None:
    tv = [_mean_tv(n) for n in COUNTS]
    assert tv[0] > tv[1] > tv[2], tv
    assert tv[2] < TV_TOLERANCE, tv


def test_fallbacks_are_flagged_as_the_exact_filter_does() -> None:
    lay = original().tabular().factored
    model = SensorObservationModel(13, AUTHORS, tp=1.0, fp=0.0)
    pf = ParticleFilter(FactoredGenerativeModel(lay, model), 200)
    rng = np.random.default_rng(0)
    b = pf.from_distribution(np.eye(13)[3], rng)
    bits = np.zeros(9, dtype=np.uint8)
    bits[AUTHORS.index(11)] = 1
    out = pf.update(b, (0, 1), bits, rng)
    assert out.status is BeliefStatus.OBSERVATION_IMPOSSIBLE and out.flagged
    assert set(out.belief.histogram(13).nonzero()[0].tolist()) <= {2, 3, 4, 6}
    assert out.belief.histogram(13).sum() == pytest.approx(1.0)
    task = fc.create("task", "vip-escort", network=nx.path_graph(range(1, 4)), ugv_start=2,
                     pursuer_start=1, exit=3, swap_is_capture=True)
    pf = ParticleFilter(FactoredGenerativeModel(task.tabular().factored,
                                                SensorObservationModel(3, [0])), 50)
    out = pf.update(pf.from_distribution([1.0, 0, 0], rng), (1, 0), [1], rng)
    assert out.status is BeliefStatus.PREDICTION_IMPOSSIBLE


def test_bad_input_is_refused() -> None:
    lay = original().tabular().factored
    with pytest.raises(ParameterError, match="not a GenerativeModel"):
        ParticleFilter(object(), 10)  # type: ignore[arg-type]
    pf = ParticleFilter(FactoredGenerativeModel(lay, SensorObservationModel(13, AUTHORS)), 10)
    with pytest.raises(ParameterError, match="n_particles 0"):
        ParticleFilter(pf.model, 0)
    with pytest.raises(EvidenceError, match="has 3 particles"):
        pf.update(ParticleBelief(np.zeros(3, dtype=np.int64), np.full(3, 1 / 3)), (0, 1),
                  np.zeros(9), np.random.default_rng(0))
    with pytest.raises(EvidenceError, match="initial distribution"):
        pf.from_distribution([0.0, 0.0], np.random.default_rng(0))
