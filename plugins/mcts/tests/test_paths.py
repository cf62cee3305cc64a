"""The compiled and Python paths draw the same numbers and make the same decisions."""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest
from famsec_mcts import MCTSSolver
from famsec_mcts.compiled import CompiledPolicy
from famsec_mcts.generic import GenericPolicy
from hypothesis import given
from hypothesis import strategies as st

from famsec_core.engine import run_episode
from famsec_core.pcg64_numba import next_double_from_words
from famsec_core.pcg64_state import pcg64_words, store_pcg64_words
from famsec_core.seeding import pcg64_states

settings_space = st.fixed_dictionaries({
    "depth": st.integers(1, 6),
    "iterations": st.integers(1, 25),
    "exploration": st.sampled_from([0.0, 0.5, 10.0, 1000.0]),
    "reuse_tree": st.booleans(),
    "leaf": st.sampled_from(["rollout", "zero", "values"]),
})


def _params(params, task):
    params = dict(params)
    if params["leaf"] == "values":
        n = task.tabular().n_states
        params["leaf"] = np.linspace(-50.0, 80.0, n)
    return params


@nb.njit(cache=True)
def _draws(words, n):
    hi, lo, inc_hi, inc_lo = words[0], words[1], words[2], words[3]
    out = np.empty(n)
    for i in range(n):
        hi, lo, out[i] = next_double_from_words(hi, lo, inc_hi, inc_lo)
    words[0] = hi
    words[1] = lo
    return out


@pytest.mark.parametrize("seed", [0, 1, 2**40 + 3])
def test_register_pcg64_equals_numpy_random(seed):
    seq = np.random.SeedSequence(seed)
    words = pcg64_states([seq])[0]
    rng = np.random.default_rng(seq)
    assert np.array_equal(_draws(words, 5000), rng.random(5000))
    assert np.array_equal(words, pcg64_words(rng))


def test_generator_state_round_trip():
    rng = np.random.default_rng(9)
    words = pcg64_words(rng)
    _draws(words, 17)
    store_pcg64_words(rng, words)
    ref = np.random.default_rng(9)
    ref.random(17)
    assert rng.random() == ref.random()
    assert pcg64_words(np.random.Generator(np.random.MT19937(1))) is None


@given(seed=st.integers(0, 10_000), params=settings_space, n_actions=st.integers(1, 4))
def test_compiled_and_python_decisions_identical(tasks, seed, params, n_actions):
    task = tasks.random(seed, n_states=7, n_actions=n_actions)
    params = _params(params, task)
    compiled = MCTSSolver(backend="compiled", **params).solve(task, 0)
    python = MCTSSolver(backend="python", **params).solve(task, 0)
    assert isinstance(compiled, CompiledPolicy) and isinstance(python, GenericPolicy)
    seq = np.random.SeedSequence(seed)
    a = tasks.episode(task, compiled, seq, 0, 6)
    b = tasks.episode(task, python, seq, 0, 6)
    assert a.actions == b.actions and a.states == b.states
    assert a.decisions == b.decisions  # root Q (bit for bit), visits and tree size
    assert a == b


@given(seed=st.integers(0, 10_000), params=settings_space)
def test_batch_episodes_equal_the_engine_python_path(tasks, seed, params):
    task = tasks.random(seed, n_states=8, n_actions=3)
    params = _params(params, task)
    solver = MCTSSolver(**params)
    seeds = np.random.SeedSequence(seed).spawn(2)
    for record in (False, True):
        batch = solver.run_episodes(task, seeds, 7, record)
        ref = [run_episode(task, solver.solve(task, 0), s, i, 7, record)
               for i, s in enumerate(seeds)]
        assert list(batch) == ref


def test_generative_task_runs_the_python_path_with_the_same_results(tasks):
    table = tasks.random(5, n_states=9, n_actions=3)
    generative = tasks.random(5, n_states=9, n_actions=3, generative=True)
    solver = MCTSSolver(depth=4, iterations=30, exploration=5.0)
    assert solver.run_episodes(generative, [np.random.SeedSequence(1)], 10, False) is None
    assert isinstance(solver.solve(generative, 0), GenericPolicy)
    seq = np.random.SeedSequence(1)
    a = run_episode(table, solver.solve(table, 0), seq, 0, 10, True)
    b = run_episode(generative, solver.solve(generative, 0), seq, 0, 10, True)
    assert a == b


def test_value_function_leaf_on_a_generative_task_equals_the_value_array(tasks):
    table = tasks.random(8, n_states=6, n_actions=2)
    generative = tasks.random(8, n_states=6, n_actions=2, generative=True)
    values = np.array([3.0, -4.0, 10.0, 0.5, -20.0, 7.0])
    seq = np.random.SeedSequence(4)
    a = run_episode(table, MCTSSolver(depth=3, iterations=20, leaf=values).solve(table, 0),
                    seq, 0, 8, True)
    fn = MCTSSolver(depth=3, iterations=20, leaf=lambda s: float(values[s[1]]))
    b = run_episode(generative, fn.solve(generative, 0), seq, 0, 8, True)
    c = run_episode(table, fn.solve(table, 0), seq, 0, 8, True)  # tabulated for numba
    assert a == b == c


def test_other_bit_generators_fall_back_to_the_python_search(tasks):
    task = tasks.random(2, n_states=8, n_actions=3)
    solver = MCTSSolver(depth=4, iterations=25, exploration=3.0)
    compiled = solver.solve(task, 0)
    python = MCTSSolver(depth=4, iterations=25, exploration=3.0, backend="python").solve(task, 0)
    r1 = np.random.Generator(np.random.MT19937(3))
    r2 = np.random.Generator(np.random.MT19937(3))
    s = task.initial_state()
    assert compiled.act(s, r1) == python.act(s, r2)
    assert compiled.last_decision() == python.last_decision()
    assert r1.random() == r2.random()


def test_same_seed_same_actions_and_different_seeds_differ(tasks):
    task = tasks.random(4, n_states=10, n_actions=3, horizon=30)
    solver = MCTSSolver(depth=5, iterations=40, exploration=20.0)
    seeds = np.random.SeedSequence(12).spawn(6)
    first = solver.run_episodes(task, seeds, 30, True)
    again = MCTSSolver(depth=5, iterations=40, exploration=20.0).run_episodes(task, seeds, 30,
                                                                              True)
    assert first == again
    # Batching does not matter: episode i depends on seeds[i] only.
    assert [r.actions for r in solver.run_episodes(task, seeds[3:], 30, True)] == \
        [r.actions for r in first[3:]]
    assert len({r.actions for r in first}) > 1
