"""The tiny FrozenLake interpreter behind the example's x_I."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_gym_env.interpreter import CUE_PROBABILITY, PROFILES
from hypothesis import given
from hypothesis import strategies as st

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


_FILLER = st.sampled_from(["cross", "the", "lake", "please", "carefully", "go", "reach",
                           "goal", "quickly", "and", "today"])
_CUES = st.sampled_from(["8x8", "big", "large", "4x4", "small", "slippery", "icy", "dry",
                         "not slippery", "solid"])


@given(st.lists(st.one_of(_FILLER, _CUES), max_size=12))
def test_readings_are_distributions_and_known_exactly_when_a_cue_is_present(
        words: list[str]) -> None:
    command = " ".join(words) or "go"
    out = _read(command)
    assert out.probabilities.sum() == pytest.approx(1.0)
    assert set(np.round(out.probabilities, 6)) <= {0.25, 0.45, 0.05, 0.81, 0.09, 0.01}
    cued = any(w in {"8x8", "big", "large", "4x4", "small", "slippery", "icy", "dry",
                     "not slippery", "solid"} for w in words)
    assert out.known == cued
    top_size = out.task_spec["id"]
    sizes = {("8x8" if w in ("8x8", "big", "large") else "4x4") for w in words
             if w in ("8x8", "big", "large", "4x4", "small")}
    if len(sizes) == 1:
        assert top_size == ("FrozenLake8x8-v1" if sizes == {"8x8"} else "FrozenLake-v1")
