"""The tiny FrozenLake interpreter behind the example's x_I."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_gym_env.interpreter import CUE_PROBABILITY, PROFILES

import famsec_core as fc
from famsec_core.testing import check_interpreter


def _read(command: str) -> fc.Interpretation:
    return fc.create("interpreter", "frozenlake-commands").interpret(command)


def test_conformance() -> None:
    check_interpreter(fc.create("interpreter", "frozenlake-commands"),
                      commands=("cross the big lake", "small and dry", "reach the exit"))


@pytest.mark.parametrize(("command", "profile", "spec"), [
    ("cross the big 8x8 lake, and mind the slippery ice", "8x8 slippery",
     {"id": "FrozenLake8x8-v1", "kwargs": {"is_slippery": True}}),
    ("a small 4 by 4 map; the ice is not slippery", "4x4 not slippery",
     {"id": "FrozenLake-v1", "kwargs": {"is_slippery": False}}),
    ("the large lake is dry today", "8x8 not slippery",
     {"id": "FrozenLake8x8-v1", "kwargs": {"is_slippery": False}}),
])
def test_both_cues_give_the_profile_with_probability_0_81(command: str, profile: str,
                                                          spec: dict) -> None:
    out = _read(command)
    names = [n for n, _m, _s in PROFILES]
    assert out.known and out.profiles == tuple(names)
    assert out.profiles[int(np.argmax(out.probabilities))] == profile
    assert out.probabilities.max() == pytest.approx(CUE_PROBABILITY ** 2)
    assert out.task_spec == spec


def test_one_cue_leaves_the_other_attribute_even_and_no_cue_is_not_understood() -> None:
    one = _read("cross the 8x8 lake")
    assert one.known and sorted(one.probabilities.round(3)) == [0.05, 0.05, 0.45, 0.45]
    both_ways = _read("a big lake, or maybe a small one; slippery")
    assert both_ways.probabilities.max() == pytest.approx(0.45)
    assert "cues both ways: big, small" in both_ways.message
    none = _read("go and get the goal")
    assert not none.known and np.allclose(none.probabilities, 0.25)


def test_x_i_of_the_example_command_is_understood() -> None:
    x_i = fc.create("factor", "x_I").assess(fc.InterpretationEvidence(
        _read("cross the big 8x8 lake, and mind the slippery ice")))
    # K = 4, p_max = 0.81: s = (4 * 0.81 - 1) / 3, x_I = 2 s - 1.
    assert x_i.value == pytest.approx(2 * (4 * 0.81 - 1) / 3 - 1)
    assert x_i.label == "understood"
