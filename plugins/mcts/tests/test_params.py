"""Bad parameters fail before any work, with a message naming the value and what is allowed."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from famsec_mcts import PARAMS, MCTSSolver

import famsec_core as fc
from famsec_core import ParameterError


@pytest.mark.parametrize("name,value,words", [
    ("depth", 0, ["'depth'", "0", "[1, 10000]"]),
    ("depth", -3, ["'depth'", "-3", "[1, 10000]"]),
    ("depth", 2.5, ["'depth'", "2.5", "integer"]),
    ("depth", 10**11, ["'depth'", "100000000000", "[1, 10000]"]),
    ("iterations", 0, ["'iterations'", "0", "[1, 10000000]"]),
    ("iterations", 10**9, ["'iterations'", "1000000000", "[1, 10000000]"]),
    ("exploration", -1.0, ["'exploration'", "-1.0", ">= 0"]),
    ("exploration", math.inf, ["'exploration'", "inf", "finite"]),
    ("exploration", math.nan, ["'exploration'", "nan", "finite"]),
    ("leaf", "rolout", ["'leaf'", "'rolout'", "'rollout'", "'zero'", "'value-iteration'"]),
    ("leaf", 3, ["'leaf'", "3"]),
    ("leaf", [1.0, math.nan], ["'leaf'", "nan", "finite"]),
    ("leaf", np.zeros((2, 2)), ["'leaf'", "(2, 2)", "1-D"]),
    ("reuse_tree", "maybe", ["'reuse_tree'", "'maybe'", "true or false"]),
    ("backend", "gpu", ["'backend'", "'gpu'", "'compiled'"]),
])
def test_bad_values_are_refused_with_a_clear_message(name, value, words):
    with pytest.raises(ParameterError) as err:
        MCTSSolver(**{name: value})
    for w in words:
        assert w in str(err.value), (w, str(err.value))


def test_unknown_parameter_and_command_line_parsing():
    with pytest.raises(ParameterError, match="depht.*did you mean 'depth'"):
        MCTSSolver(depht=3)
    assert PARAMS.parse_assignments(["depth=7", "leaf=zero", "reuse_tree=yes"]) == \
        {"depth": 7, "leaf": "zero", "reuse_tree": True}
    with pytest.raises(ParameterError, match="'iterations'.*'0'|'iterations'.*0"):
        PARAMS.parse_assignments(["iterations=0"])


def test_task_dependent_problems_are_refused_before_searching(tasks):
    generative = tasks.random(1, n_states=6, n_actions=2, generative=True)
    table = tasks.random(1, n_states=6, n_actions=2)
    with pytest.raises(ParameterError, match="'compiled'.*no tabular export"):
        MCTSSolver(backend="compiled").solve(generative, 0)
    assert not MCTSSolver(backend="compiled").supports(generative)
    with pytest.raises(ParameterError, match="3 values.*6 tabular states"):
        MCTSSolver(leaf=[1.0, 2.0, 3.0]).solve(table, 0)
    with pytest.raises(ParameterError, match="value array needs a task with a tabular"):
        MCTSSolver(leaf=np.zeros(6)).solve(generative, 0)
    assert MCTSSolver().supports(generative) and MCTSSolver(leaf=np.zeros(6)).supports(table)


def test_registered_config_and_pickling():
    solver = fc.create("solver", "mcts", depth=4, iterations=10, leaf=np.arange(3.0))
    assert isinstance(solver, MCTSSolver)
    config = solver.config()
    assert config["params"]["depth"] == 4 and config["params"]["leaf"]["values"] == 3
    assert config != fc.create("solver", "mcts", depth=4, iterations=10,
                               leaf=np.arange(3.0) + 1).config()
    clone = pickle.loads(pickle.dumps(solver))
    assert clone.config() == config
    assert "| `leaf` |" in PARAMS.markdown()
