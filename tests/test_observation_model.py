"""The sensor field: likelihood, log-likelihood, sampling convention and validation."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from famsec_core.errors import EvidenceError, ParameterError
from famsec_core.observation_model import SensorObservationModel


@st.composite
def models(draw: st.DrawFn) -> SensorObservationModel:
    n = draw(st.integers(1, 9))
    sensors = draw(st.sets(st.integers(0, n - 1)))
    edge = st.sampled_from([0.0, 1.0])
    tp = draw(st.one_of(edge, st.floats(0.0, 1.0)))
    fp = draw(st.one_of(edge, st.floats(0.0, 1.0)))
    return SensorObservationModel(n, sensors, tp, fp, allow_inverted=True)


def _literal(model: SensorObservationModel, bits: tuple[int, ...], node: int) -> float:
    out = 1.0
    for s, o in zip(model.sensors, bits):
        q = model.tp if node == s else model.fp
        out *= q if o else 1.0 - q
    return out


@given(models(), st.data())
def test_likelihood_is_the_product_over_sensors(model: SensorObservationModel,
                                                data: st.DataObject) -> None:
    bits = tuple(data.draw(st.lists(st.integers(0, 1), min_size=model.n_sensors,
                                    max_size=model.n_sensors)))
    lik = model.likelihood(bits)
    expected = [_literal(model, bits, p) for p in range(model.n_nodes)]
    np.testing.assert_allclose(lik, expected, rtol=1e-12, atol=0.0)
    logs = []
    for p in range(model.n_nodes):
        q = [model.tp if p == s else model.fp for s in model.sensors]
        terms = [x if o else 1.0 - x for x, o in zip(q, bits)]
        logs.append(-np.inf if 0.0 in terms else float(np.sum(np.log(terms))))
    np.testing.assert_allclose(model.log_likelihood(bits), logs, rtol=1e-9)


@given(models())
def test_likelihoods_sum_to_one_over_all_bit_vectors(model: SensorObservationModel) -> None:
    if model.n_sensors > 6:
        return
    total = sum(model.likelihood(b) for b in itertools.product((0, 1),
                                                               repeat=model.n_sensors))
    np.testing.assert_allclose(total, np.ones(model.n_nodes), rtol=1e-12)


def test_sampling_draws_one_random_per_sensor_in_ascending_order() -> None:
    model = SensorObservationModel(13, [11, 0, 4], tp=0.85, fp=0.15)
    assert model.sensors == (0, 4, 11)
    for node in range(13):
        rng, twin = np.random.default_rng(node), np.random.default_rng(node)
        bits = model.sample(node, rng)
        draws = [twin.random() for _ in range(3)]
        expected = [d < (0.85 if s == node else 0.15) for d, s in zip(draws, model.sensors)]
        assert bits.tolist() == [int(e) for e in expected]
        assert rng.random() == twin.random()  # exactly three draws were used


def test_sampled_frequencies_match_the_model() -> None:
    model = SensorObservationModel(5, [1, 3], tp=0.7, fp=0.2)
    rng = np.random.default_rng(0)
    bits = np.array([model.sample(1, rng) for _ in range(20_000)])
    np.testing.assert_allclose(bits.mean(axis=0), [0.7, 0.2], atol=0.015)


@pytest.mark.parametrize(("kwargs", "fragment"), [
    (dict(n_nodes=5, sensors=[5]), "sensor node index 5 is outside"),
    (dict(n_nodes=5, sensors=[-1]), "sensor node index -1 is outside"),
    (dict(n_nodes=5, sensors=[1, 1]), "listed twice"),
    (dict(n_nodes=5, sensors=[1.5]), "is not an integer"),
    (dict(n_nodes=5, sensors=[1], tp=1.2), "sensor tp 1.2 is not a probability"),
    (dict(n_nodes=5, sensors=[1], fp=-0.1), "sensor fp -0.1 is not a probability"),
    (dict(n_nodes=5, sensors=[1], fp=float("nan")), "sensor fp nan"),
    (dict(n_nodes=5, sensors=[1], tp=0.1, fp=0.5), "below fp"),
    (dict(n_nodes=0, sensors=[]), "n_nodes 0"),
])
def test_bad_sensor_fields_are_refused_in_one_line(kwargs: dict, fragment: str) -> None:
    with pytest.raises(ParameterError, match=fragment) as info:
        SensorObservationModel(**kwargs)
    assert "\n" not in str(info.value)


def test_inverted_sensors_only_when_allowed() -> None:
    model = SensorObservationModel(3, [0], tp=0.1, fp=0.5, allow_inverted=True)
    assert model.detection_probabilities(0).tolist() == [0.1]


@pytest.mark.parametrize("bits", [[0], [0, 1, 1], [0, 2], [[0, 1]]])
def test_bad_bits_are_refused(bits: list) -> None:
    with pytest.raises(EvidenceError, match="zeros and ones"):
        SensorObservationModel(4, [0, 2]).likelihood(bits)


def test_log_likelihood_survives_large_fields() -> None:
    model = SensorObservationModel(2000, range(0, 2000, 2))
    bits = np.ones(1000, dtype=np.uint8)
    assert model.likelihood(bits).max() == 0.0  # the product underflows
    ll = model.log_likelihood(bits)
    assert np.isfinite(ll).all()
    assert ll[0] - ll[1] == pytest.approx(np.log(0.85 / 0.15))
