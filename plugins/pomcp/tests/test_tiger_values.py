"""POMCP's root value on Tiger from the uniform belief approaches the exact optimum.

Search depth H is the horizon: a simulation sums d^t r_t over t < H, so the root's
max_a Q(h0, a) estimates V_H(uniform), computed exactly by enumerating the belief tree.
Exploration c = 110, the range of Tiger's rewards (10 - (-100)): with c <= 60 the search
locks onto a listen-only subtree at H = 4 and 5 (errors of 17-20 that do not shrink).
Running-mean Q converges from below (the mean keeps the exploratory returns), so the
check is: at 10^4, 10^5 and 10^6 simulations the error shrinks for every H >= 2, and at
10^6 it is within 0.5 for every H (measured today with seed H: errors 0, 0.045, 0.071,
0.24, 0.30 at 10^6; 0, 1.17, 2.46, 3.50, 5.75 at 10^4). The search runs compiled (about
3 s for the five cases, numba's cached compilation included).
"""

from __future__ import annotations

import numpy as np
import pytest
from famsec_pomcp import POMCPSolver

import famsec_core
from famsec_core.testing.belief_tree import finite_horizon_values

EXPLORATION = 110.0
BUDGETS = (10_000, 100_000, 1_000_000)
TOLERANCE = 0.5

#: Tiger's actions (task "tiger"): listen, open the left door, open the right door.
LISTEN, OPEN_LEFT, OPEN_RIGHT = 0, 1, 2


def tiger(**params):
    return famsec_core.create("task", "tiger", **params)


def _root_value(task, horizon, iterations, seed):
    policy = POMCPSolver(depth=horizon, iterations=iterations,
                         exploration=EXPLORATION).solve(task, 0)
    action = policy.act(None, np.random.default_rng(seed))
    decision = policy.last_decision()
    assert decision["tree_size"] <= iterations + 1
    return max(decision["q"]), action


@pytest.mark.parametrize("horizon", [1, 2, 3, 4, 5])
def test_root_value_approaches_the_exact_optimum(horizon):
    task = tiger()
    exact = float(finite_horizon_values(task.tabular(), task.tabular_observations(),
                                        [0.5, 0.5], horizon).max())
    errors = []
    for iterations in BUDGETS:
        value, action = _root_value(task, horizon, iterations, seed=horizon)
        errors.append(abs(value - exact))
        if iterations == BUDGETS[-1]:
            assert action == LISTEN
    assert errors[-1] <= TOLERANCE, (horizon, errors)
    if horizon == 1:  # listen is worth exactly -1 once tried
        assert errors == [0.0, 0.0, 0.0]
    else:
        assert errors[0] > errors[1] > errors[2], errors
