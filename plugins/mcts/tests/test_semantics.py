"""MCTS.jl vanilla semantics (August 2018, docs/mcts.md) on cases small enough to trace by hand.

Every case runs on both paths (compiled and Python); they must agree with the hand
trace, not merely with each other.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from famsec_mcts import MCTSSolver

BACKENDS = ("compiled", "python")


def decide(task, backend, seed=0, state=None, **params):
    policy = MCTSSolver(backend=backend, **params).solve(task, 0)
    rng = np.random.default_rng(seed)
    a = policy.act(task.initial_state() if state is None else state, rng)
    return a, policy.last_decision(), policy, rng


def two_armed(tasks, r0, r1, n_actions=2, r_rest=0.0):
    """State 0; action i -> terminal state i + 1 with reward r_i (deterministic)."""
    rewards = [r0, r1] + [r_rest] * (n_actions - 2)
    rows = {(0, a): [(a + 1, 1.0, rewards[a])] for a in range(n_actions)}
    return tasks.table(n_actions + 1, n_actions, rows, terminal=range(1, n_actions + 1))


@pytest.mark.parametrize("backend", BACKENDS)
def test_one_iteration_expands_exactly_one_node(tasks, backend):
    for seed in range(5):
        task = tasks.random(seed, n_states=9, n_actions=3)
        _, d, _, _ = decide(task, backend, seed=seed, depth=4, iterations=1)
        assert d["tree_size"] == 2  # the root, added before the first iteration, + one
        assert sum(d["visits"]) == 1


@pytest.mark.parametrize("backend", BACKENDS)
def test_bandit_trace_plain_q_while_root_has_at_most_one_visit(tasks, backend):
    # Rewards 1 and 5. Iteration 1: N(s) = 0, all Q = 0, tie -> action 0, Q = (1, 0).
    # Iteration 2: N(s) = 1 -> plain Q, so action 0 again (the untried one scores Q = 0).
    # Iteration 3: N(s) = 2 -> the untried action 1 scores +inf.
    task = two_armed(tasks, 1.0, 5.0)
    expected = {1: ((1, 0), (1.0, 0.0)), 2: ((2, 0), (1.0, 0.0)), 3: ((2, 1), (1.0, 5.0))}
    for its, (visits, q) in expected.items():
        a, d, _, _ = decide(task, backend, depth=3, iterations=its, exploration=1.0)
        assert d["visits"] == visits
        assert d["q"] == q
        assert d["tree_size"] == 1 + sum(v > 0 for v in visits)
        assert d["steps"] == its  # one transition into a terminal state per iteration
    # Root action: argmax Q (action 1) even though action 0 has more visits.
    a, d, _, _ = decide(task, backend, depth=3, iterations=3, exploration=1.0)
    assert a == 1 and d["visits"][0] > d["visits"][1]


@pytest.mark.parametrize("backend", BACKENDS)
def test_negative_first_reward_lets_the_untried_action_win_on_plain_q(tasks, backend):
    task = two_armed(tasks, -1.0, -3.0)
    a, d, _, _ = decide(task, backend, depth=2, iterations=2)
    assert d["visits"] == (1, 1)  # iteration 2: N(s) = 1, Q = (-1, 0) -> action 1
    assert a == 0 and d["q"] == (-1.0, -3.0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_zero_exploration_is_greedy_in_q_and_never_tries_the_other_arm(tasks, backend):
    task = two_armed(tasks, 1.0, 5.0)
    a, d, _, _ = decide(task, backend, depth=2, iterations=50, exploration=0.0)
    assert d["visits"] == (50, 0) and a == 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_untried_actions_in_index_order_then_ucb_ties_to_the_lowest(tasks, backend):
    # Three arms, all reward 0: iterations pick 0 (tie), 0 (N(s) = 1, plain Q tie),
    # 1 and 2 (untried, +inf, lowest first), then UCB(1) = UCB(2) > UCB(0) -> 1.
    task = two_armed(tasks, 0.0, 0.0, n_actions=3)
    trace = [(1, 0, 0), (2, 0, 0), (2, 1, 0), (2, 1, 1), (2, 2, 1)]
    for its, visits in enumerate(trace, start=1):
        _, d, _, _ = decide(task, backend, depth=2, iterations=its, exploration=1.0)
        assert d["visits"] == visits, its


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("c,choice", [(1.0, 0), (20.0, 1)])
def test_ucb_score_q_plus_c_sqrt_log_n_over_n(tasks, backend, c, choice):
    # After 3 iterations: visits (2, 1), Q = (5, 1), N(s) = 3. The 4th iteration picks
    # argmax of Q + c sqrt(ln 3 / N(s, a)).
    task = two_armed(tasks, 5.0, 1.0)
    scores = [5.0 + c * math.sqrt(math.log(3) / 2), 1.0 + c * math.sqrt(math.log(3) / 1)]
    assert int(np.argmax(scores)) == choice
    _, d, _, _ = decide(task, backend, depth=2, iterations=4, exploration=c)
    expected = [2, 1]
    expected[choice] += 1
    assert d["visits"] == tuple(expected)


@pytest.mark.parametrize("backend", BACKENDS)
def test_root_choice_ties_to_the_lowest_action(tasks, backend):
    task = two_armed(tasks, 2.0, 2.0, n_actions=4, r_rest=2.0)
    a, d, _, _ = decide(task, backend, depth=1, iterations=40, exploration=3.0)
    assert set(d["q"]) == {2.0} and a == 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_depth_one_is_a_one_step_lookahead_on_the_immediate_reward(tasks, backend):
    # Rows with one reward each: with depth 1, Q(s0, a) = R(s0, a) exactly once tried.
    rng = np.random.default_rng(3)
    rows = {}
    for a in range(3):
        p = rng.dirichlet(np.ones(3))
        rows[(0, a)] = [(t, float(pp), float(10 * a - 7)) for t, pp in zip((1, 2, 3), p)]
    rows.update({(s, a): [(0, 1.0, 100.0)] for s in (1, 2) for a in range(3)})
    task = tasks.table(4, 3, rows, terminal=[3])
    a, d, _, _ = decide(task, backend, depth=1, iterations=30, exploration=50.0)
    assert d["q"] == (-7.0, 3.0, 13.0) and a == 2
    # With rewards that vary within a row, Q is the running mean of the sampled rewards.
    task = tasks.random(11, n_states=6, n_actions=2)
    mdp = task.tabular()
    _, d, _, _ = decide(task, backend, depth=1, iterations=4000, exploration=1e4)
    r = mdp.expected_reward()[mdp.initial_state]
    n = np.array(d["visits"])
    assert n.min() > 1000
    sd = np.array([np.sqrt(np.sum(p * (rw - m) ** 2)) for (ns, p, rw), m in
                   ((mdp.row(0, a), r[a]) for a in range(2))])
    assert np.all(np.abs(np.array(d["q"]) - r) <= 5 * sd / np.sqrt(n) + 1e-9)


@pytest.mark.parametrize("backend", BACKENDS)
def test_rollout_of_the_remaining_depth_with_documented_draw_order(tasks, backend):
    # 0 -a-> 1 (new): q = r + d * rollout(1, depth - 1). The chain 1 -> 2 -> ... pays
    # the action index + 1 per step; transitions are deterministic but each still takes
    # one draw. Rebuild the draws by hand: tree transition, then per rollout step the
    # action int(u * A) and the transition.
    n, depth, d = 7, 4, 0.9
    rows = {(s, a): [(s + 1, 1.0, float(a + 1))] for s in range(n - 1) for a in range(3)}
    task = tasks.table(n, 3, rows, terminal=[n - 1], discount=d)
    _, dec, _, rng_after = decide(task, backend, seed=42, depth=depth, iterations=1)
    rng = np.random.default_rng(42)
    rng.random()  # the tree transition from the root (action 0)
    value, disc = 0.0, 1.0
    for _ in range(depth - 1):
        a = int(rng.random() * 3)
        rng.random()
        value += disc * (a + 1)
        disc *= d
    assert dec["q"][0] == 1.0 + d * value
    assert dec["steps"] == depth  # one tree transition and depth - 1 rollout steps
    assert rng_after.random() == rng.random()  # the search used exactly those draws


@pytest.mark.parametrize("backend", BACKENDS)
def test_depth_zero_and_terminal_states_are_worth_zero(tasks, backend):
    # depth 2 on a chain: the second tree level is a new node, then an existing one.
    rows = {(0, 0): [(1, 1.0, 1.0)], (1, 0): [(0, 1.0, 10.0)]}
    task = tasks.table(3, 1, rows, terminal=[2])
    _, d, _, _ = decide(task, backend, depth=2, iterations=3, leaf="zero")
    # it 1: 0 -> 1 new (q = 1); it 2, 3: 0 -> 1 -> 0 (in tree), depth 0 -> q = 1 + d*10.
    assert d["q"][0] == pytest.approx((1.0 + 2 * (1.0 + 0.9 * 10.0)) / 3)
    # A terminal root: no simulation changes anything and no draw is made.
    a, d, _, rng = decide(task, backend, state=("s", 2), depth=3, iterations=10)
    assert a == 0 and d["visits"] == (0,) and d["tree_size"] == 1
    assert rng.random() == np.random.default_rng(0).random()


@pytest.mark.parametrize("backend", BACKENDS)
def test_value_leaf_adds_the_discounted_value_of_the_new_state(tasks, backend):
    rows = {(0, 0): [(1, 1.0, 1.0)], (0, 1): [(2, 1.0, 1.0)], (1, 0): [(1, 1.0, 0.0)],
            (1, 1): [(1, 1.0, 0.0)]}
    task = tasks.table(3, 2, rows, terminal=[2], discount=0.5)
    values = np.array([0.0, 8.0, 100.0])  # the terminal state's entry is ignored
    _, d, _, _ = decide(task, backend, depth=1, iterations=1, leaf=values)
    assert d["q"] == (1.0 + 0.5 * 8.0, 0.0)
    # The value counts once, when the state is added; a later pass reaches it at depth
    # 0, which is worth 0 (MCTS.jl as of August 2018): q = 1. Iteration 3 tries action 1.
    _, d, _, _ = decide(task, backend, depth=1, iterations=3, leaf=values)
    assert d["visits"] == (2, 1) and d["q"] == ((5.0 + 1.0) / 2, 1.0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_tree_reuse_keeps_statistics_across_decisions(tasks, backend):
    # Acyclic, so without reuse the root's visits are exactly the iterations.
    rows = {(s, a): [(s + 1, 0.5, -1.0), (min(s + 2, 5), 0.5, -a)] for s in range(5)
            for a in range(2)}
    task = tasks.table(6, 2, rows, terminal=[5])
    for reuse in (False, True):
        policy = MCTSSolver(backend=backend, depth=3, iterations=40,
                            reuse_tree=reuse).solve(task, 0)
        rng = np.random.default_rng(1)
        policy.act(("s", 0), rng)
        size = policy.last_decision()["tree_size"]
        policy.act(("s", 1), rng)
        d = policy.last_decision()
        if reuse:
            assert sum(d["visits"]) > 40 and d["tree_size"] >= size
        else:
            assert sum(d["visits"]) == 40
        policy.reset()
        policy.act(("s", 1), rng)
        assert sum(policy.last_decision()["visits"]) == 40
