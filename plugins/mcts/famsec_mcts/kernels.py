"""Compiled (numba) MCTS over a tabular MDP: the search and whole episodes, array-only.

Layout. The MDP is the core's CSR export (:class:`famsec_core.TabularMDP`) with the row
probabilities replaced by their running sums (``cdf``,
:func:`famsec_core.tabular_numba.cumulative_rows`), so a transition is one uniform draw
and :func:`famsec_core.tabular_numba.sample_transition` -- the core's one compiled row
sampler, which picks as :func:`famsec_core.tabular.sample_row` does.

The tree is a set of state nodes, at most one per state (a transposition table):

- ``node_of[s]`` -- the node of state ``s``, valid only if ``node_of[s] < n_nodes`` and
  ``node_state[node_of[s]] == s`` (a sparse set: clearing the tree is ``n_nodes = 0``);
- ``node_state[k]``, ``total[k]`` -- the state of node ``k`` and N(s), the sum of its
  action visit counts;
- ``visits[k * A + a]``, ``q[k * A + a]`` -- N(s, a) and Q(s, a); the counts are kept as
  float64 (exact integers below 2**53) so the UCB scores of a node vectorise.

``meta[0]`` holds ``n_nodes``, ``meta[1]`` the transitions the last search sampled (tree
and rollout steps: its work). Every buffer is preallocated by the caller (see
:mod:`famsec_mcts.compiled`); nothing is allocated per simulation.

Random numbers: ``rng`` is a PCG64 state ``uint64[4]``
(:func:`famsec_core.pcg64_numba.next_double_from_words`), held in registers while a search
runs and written back at its end; each draw equals the next
``Generator.random()`` of the generator it came from. The search draws only from the
episode's policy stream, in this order and nowhere else: one per tree transition; per
rollout step one for the action (``int(u * A)``) and then one for the transition. An
episode (:func:`run_episode`) draws its start from the world stream and each real
transition from the environment stream, so the planning draws never shift the
environment's.

``log_table[n] = log(n)`` (computed with the same ``math.log``) saves a libm call per tree
level for N(s) below the table's length.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

# Leaf estimator codes shared with the Python path (defined in config, which imports no
# numba; global ints are compile-time constants in the kernels).
from famsec_core.pcg64_numba import next_double_from_words
from famsec_core.tabular_numba import sample_index, sample_transition
from famsec_core.tree_search_numba import back_up, random_rollout

from .config import LEAF_ROLLOUT, LEAF_VALUES, LEAF_ZERO

__all__ = [
    "LEAF_ROLLOUT",
    "LEAF_ZERO",
    "LEAF_VALUES",
    "log_table",
    "search",
    "best_q_action",
    "run_episode",
]


@nb.njit(cache=True)
def log_table(n: int) -> np.ndarray:
    """``math.log(i)`` for ``i`` in ``0 .. n - 1`` (entry 0 unused)."""
    out = np.zeros(n)
    for i in range(1, n):
        out[i] = math.log(i)
    return out


@nb.njit(cache=True)
def _argmax_q(q, base, n_actions):
    """Highest Q(s, a), ties to the lowest action (strict ``>`` from the first)."""
    best = 0
    best_q = q[base]
    for a in range(1, n_actions):
        if q[base + a] > best_q:
            best_q = q[base + a]
            best = a
    return best


#: Index cast: numba wraps negative signed indices around (a shift, a mask and an add per
#: access); unsigned indices skip that. Every index in the search is >= 0.
_ix = np.uint64


# The search loop is written out in one body: numba keeps reference counting on arrays
# passed to helper functions, even inlined ones, and atomic increments per tree step cost
# more than the step itself. Helpers in the loop take scalars only
# (next_double_from_words), besides the core's row sampler, inlined (sample_transition).
@nb.njit(cache=True, error_model="numpy")
def search(rng, row_ptr, next_state, cdf, reward, terminal, n_actions, discount,
           root_state, depth, iterations, c, leaf_mode, leaf_values, logs,
           node_of, node_state, total, visits, q, meta, path_node, path_act, path_rew, score):
    """Run ``iterations`` simulations from ``root_state``; return the root's node.

    The tree in the buffers is extended in place (``meta[0]`` = node count, ``meta[1]`` =
    transitions sampled by this search); the root
    is added first if absent. ``path_*`` are scratch buffers of length ``depth`` and
    ``score`` one of length ``n_actions``; ``rng`` (PCG64 words) is advanced in place.
    """
    A = n_actions
    n_logs = logs.shape[0]
    n_nodes = meta[0]
    root = node_of[_ix(root_state)]
    if not (root < n_nodes and node_state[_ix(root)] == root_state):
        root = n_nodes
        node_state[_ix(root)] = root_state
        node_of[_ix(root_state)] = root
        total[_ix(root)] = 0
        for b in range(A):
            visits[_ix(root * A + b)] = 0.0
            q[_ix(root * A + b)] = 0.0
        n_nodes += 1
    meta[1] = 0
    if terminal[_ix(root_state)]:
        meta[0] = n_nodes
        return root
    hi, lo, inc_hi, inc_lo = rng[0], rng[1], rng[2], rng[3]
    n_steps = 0
    for _ in range(iterations):
        k = 0
        node = root
        s = root_state
        left = depth
        leaf = 0.0
        while left > 0 and not terminal[_ix(s)]:
            # UCB1 with MCTS.jl's conventions (docs/mcts.md): plain Q while N(s) <= 1 or
            # c = 0; else the lowest untried action (score +inf), else the best score.
            # Not POMCP's selection (famsec_pomcp.kernels), which tries untried actions
            # first whatever N(h) and c: after one visit this one may repeat the action
            # tried if its Q > 0, so the two stay apart.
            base = node * A
            sn = total[_ix(node)]
            a = 0
            if c == 0.0 or sn <= 1:
                best_q = q[_ix(base)]
                for b in range(1, A):
                    if q[_ix(base + b)] > best_q:
                        best_q = q[_ix(base + b)]
                        a = b
            else:
                # Scores in one pass (vectorisable), then the first maximum. An untried
                # action's score is q + c * sqrt(log N(s) / 0) = +inf in IEEE arithmetic.
                log_sn = logs[_ix(sn)] if sn < n_logs else math.log(sn)
                for b in range(A):
                    ia = _ix(base + b)
                    score[_ix(b)] = q[ia] + c * math.sqrt(log_sn / visits[ia])
                best_u = score[0]
                for b in range(1, A):
                    if score[_ix(b)] > best_u:
                        best_u = score[_ix(b)]
                        a = b
            # Sample (s', r): one draw, inverse CDF over the row in stored order.
            hi, lo, u = next_double_from_words(hi, lo, inc_hi, inc_lo)
            j = sample_transition(row_ptr, cdf, s * A + a, u)
            s2 = next_state[_ix(j)]
            n_steps += 1
            path_node[_ix(k)] = node
            path_act[_ix(k)] = a
            path_rew[_ix(k)] = reward[_ix(j)]
            k += 1
            child = node_of[_ix(s2)]
            if child < n_nodes and node_state[_ix(child)] == s2:
                node = child
                s = s2
                left -= 1
                continue
            # A new state: add it (Q = 0, N = 0) and value it by the leaf estimator.
            node_state[_ix(n_nodes)] = s2
            node_of[_ix(s2)] = n_nodes
            total[_ix(n_nodes)] = 0
            for b in range(A):
                visits[_ix(n_nodes * A + b)] = 0.0
                q[_ix(n_nodes * A + b)] = 0.0
            n_nodes += 1
            if leaf_mode == LEAF_ROLLOUT:
                # The rollout POMCP's search makes too (the core's, same draws).
                hi, lo, leaf, rolled = random_rollout(
                    hi, lo, inc_hi, inc_lo, row_ptr, next_state, cdf, reward, terminal, A,
                    discount, s2, left - 1)
                n_steps += rolled
            elif leaf_mode == LEAF_VALUES and not terminal[_ix(s2)]:
                leaf = leaf_values[_ix(s2)]
            break
        # Back up q = r + d * q' along the path, innermost first (the core's, as POMCP's).
        back_up(path_node, path_act, path_rew, k, leaf, discount, A, total, visits, q)
    rng[0] = hi
    rng[1] = lo
    meta[0] = n_nodes
    meta[1] = n_steps
    return root


@nb.njit(cache=True)
def best_q_action(q, node, n_actions):
    """The action taken: the root's argmax Q, ties to the lowest index."""
    return _argmax_q(q, node * n_actions, n_actions)


@nb.njit(cache=True)
def run_episode(streams, row_ptr, next_state, cdf, reward, terminal, n_actions, discount,
                starts, start_cdf, max_steps, depth, iterations, c, leaf_mode, leaf_values,
                reuse_tree, logs, node_of, node_state, total, visits, q, meta, path_node,
                path_act, path_rew, score, record, rec_state, rec_action, rec_reward, rec_q,
                rec_visits, rec_nodes, rec_steps):
    """One episode: the start from the world stream, then per step a decision (a full
    search on the policy stream) and the environment's step (one draw from its stream).

    ``streams`` is the episode's ``uint64[3, 4]`` (environment, world, policy), stepped
    in place; ``starts`` and ``start_cdf`` the initial distribution
    (``TabularMDP.initial_cdf``).

    Returns ``(final_state, steps, total_reward, discounted_return)``. With ``record``
    the per-step arrays (length ``max_steps``) receive the state acted in, the action,
    the reward, the root's Q and visit counts, the tree size after the search and the
    transitions it sampled.
    """
    env = streams[0]
    rng = streams[2]
    world = streams[1]
    hi, lo, u = next_double_from_words(world[0], world[1], world[2], world[3])
    world[0] = hi
    world[1] = lo
    s = starts[sample_index(start_cdf, u)]
    steps = 0
    total_reward = 0.0
    discounted = 0.0
    disc = 1.0
    meta[0] = 0
    while steps < max_steps and not terminal[s]:
        if not reuse_tree:
            meta[0] = 0
        root = search(rng, row_ptr, next_state, cdf, reward, terminal, n_actions, discount,
                      s, depth, iterations, c, leaf_mode, leaf_values, logs,
                      node_of, node_state, total, visits, q, meta, path_node, path_act,
                      path_rew, score)
        a = best_q_action(q, root, n_actions)
        hi, lo, u = next_double_from_words(env[0], env[1], env[2], env[3])
        env[0] = hi
        env[1] = lo
        j = sample_transition(row_ptr, cdf, s * n_actions + a, u)
        r = reward[j]
        if record:
            rec_state[steps] = s
            rec_action[steps] = a
            rec_reward[steps] = r
            base = root * n_actions
            for b in range(n_actions):
                rec_q[steps, b] = q[base + b]
                rec_visits[steps, b] = visits[base + b]
            rec_nodes[steps] = meta[0]
            rec_steps[steps] = meta[1]
        total_reward += r
        discounted += disc * r
        disc *= discount
        s = next_state[j]
        steps += 1
    return s, steps, total_reward, discounted
