"""The escort's sensor field: the authors' nine, the degree default, explicit lists."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from famsec_vip_escort import generators, networks
from famsec_vip_escort.sensors import (
    AUTHORS_SENSORS,
    SENSOR_PARAMS,
    default_sensors,
    sensor_model,
    sensor_nodes,
)

import famsec_core as fc
from famsec_core import ParamSpec
from famsec_core.beliefs import ExactBeliefFilter
from famsec_core.errors import ParameterError


def test_the_original_network_gets_the_authors_nine() -> None:
    g = networks.load_named("original").graph
    assert default_sensors(g) == (1, 3, 5, 6, 7, 8, 9, 10, 12)
    # however the same graph is given (a relabelled copy built from its edges)
    assert default_sensors(nx.Graph(sorted(g.edges))) == AUTHORS_SENSORS
    model = sensor_model(g)
    assert model.sensors == (0, 2, 4, 5, 6, 7, 8, 9, 11)   # node id s -> index s - 1
    assert (model.tp, model.fp) == (0.85, 0.15)


def test_other_networks_get_the_highest_degree_nodes() -> None:
    g = networks.load_named("medium").graph
    chosen = default_sensors(g)
    assert len(chosen) == round(9 / 13 * 45) == 31
    assert list(chosen) == sorted(chosen)
    lowest_in = min(g.degree(v) for v in chosen)
    assert all(g.degree(v) <= lowest_in for v in set(g.nodes) - set(chosen))
    # ties at the cut go to the lower ids
    tied_out = [v for v in set(g.nodes) - set(chosen) if g.degree(v) == lowest_in]
    tied_in = [v for v in chosen if g.degree(v) == lowest_in]
    assert not tied_out or max(tied_in) < min(tied_out)


def test_the_default_is_deterministic_on_random_networks() -> None:
    for name in generators.GENERATORS:
        a = generators.generate(name, 20, 4).graph
        b = generators.generate(name, 20, 4).graph
        assert default_sensors(a) == default_sensors(b)
        assert len(default_sensors(a)) == 14


def test_an_explicit_list_overrides_the_default() -> None:
    g = networks.load_named("original").graph
    assert sensor_nodes(g, [12, 2]) == (2, 12)
    assert sensor_nodes(g, "4, 9,13") == (4, 9, 13)
    assert sensor_nodes(g, "") == ()
    assert sensor_nodes(g, "none") == AUTHORS_SENSORS


@pytest.mark.parametrize(("value", "fragment"), [
    ([14], "sensor node 14 is not in the network; expected node ids in [1, 13]"),
    ([0], "sensor node 0 is not in the network"),
    ([3, 3], "sensor node 3 is listed twice"),
    ("1,x", "sensor node 'x' is not an integer"),
    ([1.5], "sensor node 1.5 is not an integer"),
])
def test_bad_sensor_lists_are_refused_in_one_line(value: object, fragment: str) -> None:
    g = networks.load_named("original").graph
    with pytest.raises(ValueError, match=fragment.replace("[", r"\[").replace("]", r"\]")):
        sensor_nodes(g, value)


def test_inverted_sensors_need_permission() -> None:
    g = networks.load_named("original").graph
    with pytest.raises(ValueError, match="tp 0.2 is below fp 0.4"):
        sensor_model(g, tp=0.2, fp=0.4)
    assert sensor_model(g, tp=0.2, fp=0.4, allow_inverted=True).tp == 0.2


def test_the_parameters_parse_validate_and_encode() -> None:
    spec = ParamSpec(SENSOR_PARAMS)
    by_name = {p.name: p for p in spec}
    assert by_name["sensors"].parse("3,1,5") == (3, 1, 5)
    assert by_name["sensors"].to_json((3, 1, 5)) == [1, 3, 5]
    assert by_name["sensors"].parse("none") is None
    with pytest.raises(ParameterError, match="'sensors'.*not an integer"):
        by_name["sensors"].parse("a,b")
    with pytest.raises(ParameterError, match="'tp'"):
        by_name["tp"].validate(1.5)


def test_the_field_drives_the_exact_belief_of_the_escort() -> None:
    task = fc.create("task", "vip-escort", network="original")
    model = sensor_model(task.graph)
    filt = ExactBeliefFilter(task.tabular().factored, model)
    bits = np.zeros(9, dtype=np.uint8)
    bits[AUTHORS_SENSORS.index(5)] = 1   # a detection at node 5
    b = filt.start(np.eye(13)[task.pursuer_start - 1], task.start - 1)
    out = filt.update(b, 0, 1, bits)
    assert out.belief.argmax() == 4      # node 5 is now the likeliest
