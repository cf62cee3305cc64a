"""The escort with sensors: parameters, bad input, the world's draws, the export, features."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_vip_escort import VipEscortSensorsTask, VipEscortTask
from famsec_vip_escort.sensors_task import SENSOR_FEATURE_NAMES
from famsec_vip_escort.task import FEATURE_NAMES
from hypothesis import given, settings
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core.errors import ParameterError
from famsec_core.observation_model import SensorObservationModel
from famsec_core.tabular import sample_row


def make(**kw: object) -> VipEscortSensorsTask:
    task = fc.create("task", "vip-escort-sensors", **kw)
    assert isinstance(task, VipEscortSensorsTask)
    return task


def test_registered_with_declared_parameters() -> None:
    task = make()
    assert task.name == "vip-escort-sensors" and task.version == "1"
    assert task.fully_observed is False and VipEscortTask.version == "2"
    spec = {p.name: p for p in task.params}
    assert (spec["tp"].low, spec["tp"].high, spec["tp"].default) == (0.0, 1.0, 0.85)
    assert (spec["fp"].low, spec["fp"].high, spec["fp"].default) == (0.0, 1.0, 0.15)
    assert spec["world_start"].choices == ("known", "uniform")
    assert spec["prior"].choices == ("same", "known", "uniform")
    assert spec["allow_inverted"].default is False and spec["sensors"].default is None
    assert task.sensors == (1, 3, 5, 6, 7, 8, 9, 10, 12)
    assert task.outcomes == VipEscortTask.outcomes


@pytest.mark.parametrize(("kw", "line"), [
    ({"sensors": [14]}, "task 'vip-escort-sensors': sensor node 14 is not in the network; "
                        "expected node ids in [1, 13]"),
    ({"sensors": "0,3"}, "sensor node 0 is not in the network"),
    ({"sensors": "3,x"}, "parameter 'sensors': sensor node 'x' is not an integer node id"),
    ({"tp": 1.2}, "parameter 'tp': got 1.2; expected a finite number in [0, 1]"),
    ({"fp": -0.1}, "parameter 'fp': got -0.1; expected a finite number in [0, 1]"),
    ({"tp": 0.1}, "parameter 'tp': 0.1 is below fp 0.15 (a sensor that fires more often when "
                  "the pursuer is elsewhere); expected tp >= fp, or allow_inverted=true"),
    ({"world_start": "anywhere"}, "parameter 'world_start': got 'anywhere'; expected one of "
                                  "'known', 'uniform'"),
    ({"prior": "flat"}, "parameter 'prior': got 'flat'; expected one of 'same', 'known', "
                        "'uniform'"),
])
def test_bad_input_is_one_line_naming_the_value(kw: dict, line: str) -> None:
    with pytest.raises(ParameterError) as err:
        make(**kw)
    text = str(err.value)
    assert line in text and "\n" not in text


def test_inverted_sensors_when_allowed() -> None:
    task = make(tp=0.1, fp=0.3, allow_inverted=True)
    assert (task.observation_model.tp, task.observation_model.fp) == (0.1, 0.3)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), uniform=st.booleans())
def test_the_start_is_one_world_draw_and_the_inverse_cdf(seed: int, uniform: bool) -> None:
    task = make(world_start="uniform" if uniform else "known")
    rng, ref = np.random.default_rng(seed), np.random.default_rng(seed)
    state = task.sample_initial_state(rng)
    x = ref.random()
    assert rng.random() == ref.random()       # exactly one draw, for `known` too
    world = task.world_start_distribution()
    nodes = np.flatnonzero(world > 0)
    assert state == (task.start, int(nodes[sample_row(world[nodes].tolist(), x)]) + 1)
    mdp = task.tabular()
    assert mdp.decode(mdp.sample_initial(np.random.default_rng(seed))) == state


def test_the_start_distributions() -> None:
    known = make()
    assert known.sample_initial_state(np.random.default_rng(0)) == (1, 4)
    uni = make(world_start="uniform")
    world = uni.world_start_distribution()
    assert world[0] == world[12] == 0 and np.allclose(world[1:12], 1 / 11)
    np.testing.assert_array_equal(uni.prior_distribution(), world)      # prior `same`
    mixed = make(world_start="uniform", prior="known")
    np.testing.assert_array_equal(mixed.prior_distribution(), np.eye(13)[3])
    starts = {uni.sample_initial_state(np.random.default_rng(s))[1] for s in range(300)}
    assert starts == set(range(2, 13))
    mdp = uni.tabular()
    assert mdp.initial_distribution is not None
    np.testing.assert_array_equal(mdp.initial_distribution[:13], world)
    assert mdp.initial_distribution[13:].sum() == 0


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), p=st.integers(1, 13), u=st.integers(1, 13))
def test_observe_draws_one_world_random_per_sensor(seed: int, p: int, u: int) -> None:
    task = make(sensors="2,5,9,13")
    rng, ref = np.random.default_rng(seed), np.random.default_rng(seed)
    obs = task.observe((1, 4), 0, (u, p), rng)
    draws = [ref.random() for _ in range(4)]
    assert rng.random() == ref.random()
    want = tuple(int(x < (0.85 if s == p else 0.15)) for x, s in zip(draws, (2, 5, 9, 13),
                                                                      strict=True))
    assert obs == (u, want) and all(type(b) is int for b in obs[1])
    model = SensorObservationModel(13, [1, 4, 8, 12], 0.85, 0.15)
    assert tuple(model.sample(p - 1, np.random.default_rng(seed)).tolist()) == want


def test_initial_observation_and_detection_rates() -> None:
    task = make()
    assert task.initial_observation((1, 4)) == (1, None)
    rng = np.random.default_rng(7)
    bits = np.array([task.observe((1, 4), 0, (2, 5), rng)[1] for _ in range(4000)])
    on = task.sensors.index(5)
    assert abs(bits[:, on].mean() - 0.85) < 0.03
    assert abs(np.delete(bits, on, axis=1).mean() - 0.15) < 0.02


def test_steps_and_numbers_of_the_mdp_are_unchanged() -> None:
    mdp_task, task = fc.create("task", "vip-escort"), make(world_start="uniform")
    for seed in range(50):
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        state = (int(1 + seed % 12), int(1 + (seed * 7) % 13))
        assert task.step(state, seed % 4, a) == mdp_task.step(state, seed % 4, b)
    m1, m2 = mdp_task.tabular(), task.tabular()
    for name in ("row_ptr", "next_state", "prob", "reward", "terminal"):
        np.testing.assert_array_equal(getattr(m1, name), getattr(m2, name))
    assert m1.initial_distribution is None
    assert mdp_task.features().names == FEATURE_NAMES


def test_features_add_the_sensor_field_and_modes() -> None:
    f = make(sensors="1,2,3", tp=0.9, fp=0.05, world_start="uniform", prior="known").features()
    assert f.names == SENSOR_FEATURE_NAMES
    d = f.as_dict()
    assert d["sensor_coverage"] == 3 / 13 and (d["tp"], d["fp"]) == (0.9, 0.05)
    assert (d["world_start_uniform"], d["prior_uniform"]) == (1.0, 0.0)
    assert make(world_start="uniform").features().as_dict()["prior_uniform"] == 1.0
    base = fc.create("task", "vip-escort").features()
    np.testing.assert_array_equal(f.values[:len(base.names)], base.values)


def test_default_sensors_off_the_original_network() -> None:
    task = make(network="medium")
    assert len(task.sensors) == 31 and task.observation_model.n_nodes == 45


@pytest.mark.parametrize("kw", [{}, {"world_start": "uniform", "prior": "known",
                                     "swap_is_capture": True},
                                {"network": "medium", "sensors": "1,2,3", "tp": 1.0,
                                 "fp": 0.0}])
def test_the_kit_passes(kw: dict) -> None:
    from famsec_core.testing import check_task

    check_task(make(**kw))
