"""The compiled searches' shared pieces: the random rollout draws as a numpy generator would
(action, then transition, per step; stopping at terminal states or after ``steps``) and
the backup is the running-mean update of the returns along the path; the Python
twins (famsec_core.tree_search) agree."""

from __future__ import annotations

import numba
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from famsec_core.pcg64_state import pcg64_words, store_pcg64_words
from famsec_core.tabular import sample_row
from famsec_core.tabular_numba import cumulative_rows
from famsec_core.tree_search import back_up as back_up_python
from famsec_core.tree_search_numba import back_up, random_rollout


@numba.njit(cache=False)
def _rollout(words, row_ptr, next_state, cdf, reward, terminal, n_actions, discount, state,
             steps):
    hi, lo, value, n = random_rollout(words[0], words[1], words[2], words[3], row_ptr,
                                      next_state, cdf, reward, terminal, n_actions, discount,
                                      state, steps)
    words[0] = hi
    words[1] = lo
    return value, n


@numba.njit(cache=False)
def _back_up(path_node, path_act, path_rew, length, leaf, discount, n_actions, total, visits,
             q):
    back_up(path_node, path_act, path_rew, length, leaf, discount, n_actions, total, visits, q)


@st.composite
def mdps(draw: st.DrawFn) -> tuple:
    """A random CSR MDP: (row_ptr, next_state, prob, reward, terminal, n_actions)."""
    n_states, n_actions = draw(st.integers(1, 6)), draw(st.integers(1, 4))
    ptr, nxt, prob, rew = [0], [], [], []
    for _ in range(n_states * n_actions):
        k = draw(st.integers(1, 3))
        w = np.array(draw(st.lists(st.floats(0.05, 1.0), min_size=k, max_size=k)))
        nxt += draw(st.lists(st.integers(0, n_states - 1), min_size=k, max_size=k))
        prob += (w / w.sum()).tolist()
        rew += draw(st.lists(st.floats(-10, 10), min_size=k, max_size=k))
        ptr.append(len(nxt))
    terminal = np.array(draw(st.lists(st.booleans(), min_size=n_states, max_size=n_states)))
    return (np.array(ptr, dtype=np.int64), np.array(nxt, dtype=np.int64), np.array(prob),
            np.array(rew), terminal, n_actions)


@settings(max_examples=150, deadline=None)
@given(mdps(), st.integers(0, 2**32), st.integers(-1, 12), st.floats(0.0, 1.0), st.data())
def test_the_rollout_draws_the_action_then_the_transition(mdp: tuple, seed: int, steps: int,
                                                          discount: float,
                                                          data: st.DataObject) -> None:
    row_ptr, nxt, prob, rew, terminal, n_actions = mdp
    state = data.draw(st.integers(0, terminal.shape[0] - 1))
    rng = np.random.default_rng(seed)
    words = pcg64_words(rng)
    value, n = _rollout(words, row_ptr, nxt, cumulative_rows(row_ptr, prob), rew, terminal,
                        n_actions, discount, state, steps)
    # The reference: numpy's own draws, the Python row sampler, the sum left to right.
    ref = np.random.default_rng(seed)
    expected, count, disc, x = 0.0, 0, 1.0, state
    while count < steps and not terminal[x]:
        a = min(int(ref.random() * n_actions), n_actions - 1)
        row = x * n_actions + a
        j = int(row_ptr[row]) + sample_row(prob[row_ptr[row]:row_ptr[row + 1]], ref.random())
        expected += disc * rew[j]
        count += 1
        disc *= discount
        x = int(nxt[j])
    assert (value, n) == (expected, count)
    store_pcg64_words(rng, words)
    assert rng.random() == ref.random()  # the stream moved by exactly the draws made


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 4), st.lists(st.tuples(st.integers(0, 3), st.integers(0, 3),
                                             st.floats(-100, 100)), max_size=8),
       st.floats(-100, 100), st.floats(0.0, 1.0), st.data())
def test_the_backup_is_the_running_mean_of_the_returns(n_actions: int, path: list,
                                                       leaf: float, discount: float,
                                                       data: st.DataObject) -> None:
    nodes = [min(node, 3) for node, _, _ in path]
    acts = [a % n_actions for _, a, _ in path]
    rews = [r for _, _, r in path]
    total = np.array(data.draw(st.lists(st.integers(0, 5), min_size=4, max_size=4)),
                     dtype=np.int64)
    visits = np.array(data.draw(st.lists(st.integers(0, 5), min_size=4 * n_actions,
                                         max_size=4 * n_actions)), dtype=float)
    q = np.array(data.draw(st.lists(st.floats(-50, 50), min_size=4 * n_actions,
                                    max_size=4 * n_actions)))
    rows = (total.tolist(), visits.reshape(4, n_actions).tolist(),
            q.reshape(4, n_actions).tolist())
    t2, v2, q2 = total.copy(), visits.copy(), q.copy()
    _back_up(np.array([*nodes, 0], dtype=np.int64), np.array([*acts, 0], dtype=np.int64),
             np.array([*rews, 0.0]), len(path), leaf, discount, n_actions, total, visits, q)
    # The formula written out ...
    g = leaf
    for node, a, r in reversed(list(zip(nodes, acts, rews, strict=True))):
        g = r + discount * g
        t2[node] += 1
        v2[node * n_actions + a] += 1.0
        q2[node * n_actions + a] += (g - q2[node * n_actions + a]) / v2[node * n_actions + a]
    assert total.tolist() == t2.tolist() and visits.tolist() == v2.tolist()
    assert q.tobytes() == q2.tobytes()
    # ... and the Python twin (the generic paths') on list rows.
    back_up_python(list(zip(nodes, acts, rews, strict=True)), leaf, discount, *rows)
    assert rows == (total.tolist(), visits.reshape(4, n_actions).tolist(),
                    q.reshape(4, n_actions).tolist())


def test_decision_stats_are_plain_numbers_with_the_entropy_only_from_a_belief() -> None:
    from famsec_core.tree_search import argmax_q, decision_stats

    q, visits = np.array([1.5, 2.5, 2.5]), np.array([3.0, 4.0, 4.0])
    stats = decision_stats(np.int64(argmax_q(q)), q, visits, np.int64(7), 40)
    assert dict(stats) == {"action": 1, "q": (1.5, 2.5, 2.5), "visits": (3, 4, 4),
                           "tree_size": 7, "steps": 40}
    assert all(type(v) is int for k, v in stats.items() if k in ("action", "tree_size"))
    assert decision_stats(0, [0.0], [1], 1, 1, np.float64(0.5))["entropy"] == 0.5
    assert type(decision_stats(0, [0.0], [1], 1, 1, 0.5)["entropy"]) is float
