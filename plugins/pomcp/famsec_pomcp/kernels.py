"""Compiled (numba) POMCP over a tabular task: the search and whole episodes, array-only.

Model. The task's CSR export (:class:`famsec_core.TabularMDP`) with running sums of the
row probabilities (``cdf``), so a transition is one uniform draw and
:func:`famsec_core.tabular_numba.sample_transition`. How a step is observed is
``obs_kind`` (:mod:`famsec_pomcp.config`): ``OBS_STATE`` -- the code is the next state,
no draw; ``OBS_TABULAR`` -- one draw and the inverse CDF over the running sums of
``O[a, s', .]`` (``obs_cdf``, flat, row ``a * n_states + s'`` of ``n_obs`` entries), the
code is ``o``; ``OBS_SENSORS`` -- states are
``u * n_hidden + p``, one draw per sensor in ascending order (a detection iff the draw is
below ``tp`` when ``p' `` is the sensor's node, ``fp`` otherwise) and the code is
``u' * 2**K + bits`` (the first sensor's bit the most significant).

Tree. History nodes ``0 .. n_nodes - 1``, the root ``0`` (rebuilt at every decision):
``total[k]`` = N(h), ``visits[k * A + a]`` = N(h, a) (float64, exact integers below
2**53), ``q[k * A + a]`` = Q(h, a). The child ``h a o`` of a node is found in an
open-addressing hash table keyed by ``(k * A + a, code)`` (linear probing, capacity a power
of two at least twice the node capacity); a slot is occupied iff its stamp equals the
search's generation ``meta[2]``, so clearing the tree is one increment. ``meta[0]`` holds
``n_nodes``, ``meta[1]`` the transitions the last search sampled (tree and rollout
steps). Nothing is allocated per simulation.

Random numbers: ``rng`` is a PCG64 state ``uint64[4]``
(:func:`famsec_core.pcg64_numba.next_double_from_words`), each draw the next
``Generator.random()`` of the generator it came from. A search draws from the episode's
policy stream only, in this order: per simulation the root state (one draw, inverse CDF
over the root belief ``root_cdf`` in index order; the state is ``root_base`` plus the
index); per tree step the transition (one draw) and, if the step does not end the episode,
its observation (the kind's draws; the last step before the depth limit included); per
rollout step the action (``int(u * A)``) and then the transition.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from famsec_core.beliefs.exact_numba import exact_update_kernel, start_block_kernel
from famsec_core.beliefs.tabular_numba import tabular_start_kernel, tabular_update_kernel
from famsec_core.pcg64_numba import next_double_from_words
from famsec_core.tabular_numba import sample_index, sample_transition
from famsec_core.tree_search_numba import back_up, random_rollout

from .config import OBS_SENSORS, OBS_TABULAR

__all__ = ["search", "best_q_action", "run_episode", "run_sensor_episode", "belief_cdf"]

#: Index cast: every index in the search is >= 0, and unsigned indices spare numba its
#: negative-index wraparound.
_ix = np.uint64
_M1 = np.uint64(0x9E3779B97F4A7C15)
_M2 = np.uint64(0xC2B2AE3D27D4EB4F)
_S32 = np.uint64(32)


@nb.njit(cache=True)
def belief_cdf(belief, out):
    """Running sums of ``belief``, left to right from 0.0, into ``out``."""
    acc = 0.0
    for i in range(belief.shape[0]):
        acc += belief[i]
        out[i] = acc


@nb.njit(cache=True)
def best_q_action(q, node, n_actions):
    """The action taken: the node's argmax Q, ties to the lowest index."""
    base = node * n_actions
    best = 0
    best_q = q[base]
    for a in range(1, n_actions):
        if q[base + a] > best_q:
            best_q = q[base + a]
            best = a
    return best


# One body for the whole search loop (as in the MCTS kernels): numba keeps reference
# counting on arrays passed to helpers, and the increments cost more than a tree step.
@nb.njit(cache=True, error_model="numpy")
def search(rng, row_ptr, next_state, cdf, reward, terminal, n_actions, discount,
           obs_kind, obs_cdf, n_obs, n_hidden, sensors, tp, fp, root_base, root_cdf,
           depth, iterations, c, total, visits, q, meta, ht_stamp, ht_key, ht_code, ht_val,
           path_node, path_act, path_rew, score):
    """Run ``iterations`` simulations from the root belief; the root is node 0.

    ``root_cdf`` holds the running sums of the root belief over indices ``0 .. H - 1``
    (the state is ``root_base + index``); the buffers are those of
    :class:`famsec_pomcp.compiled.TreeBuffers`; ``rng`` (PCG64 words) advances in place.
    """
    A = n_actions
    K = sensors.shape[0]
    n_states = terminal.shape[0]
    mask = np.uint64(ht_stamp.shape[0] - 1)
    gen = meta[2] + 1
    meta[2] = gen
    total[0] = 0
    for b in range(A):
        visits[_ix(b)] = 0.0
        q[_ix(b)] = 0.0
    n_nodes = 1
    hi, lo, inc_hi, inc_lo = rng[0], rng[1], rng[2], rng[3]
    n_steps = 0
    for _ in range(iterations):
        hi, lo, u = next_double_from_words(hi, lo, inc_hi, inc_lo)
        s = root_base + sample_index(root_cdf, u)
        k = 0
        node = 0
        left = depth
        leaf = 0.0
        expanded = -1
        while left > 0 and not terminal[_ix(s)]:
            # UCB1: the lowest untried action first; else the highest
            # Q + c sqrt(ln N(h) / N(h, a)) (plain Q with c = 0), ties to the lowest.
            # Not MCTS's selection (famsec_mcts.kernels: MCTS.jl's plain Q while
            # N(s) <= 1 or c = 0, before any untried action), so the two stay apart.
            base = node * A
            a = -1
            for b in range(A):
                if visits[_ix(base + b)] == 0.0:
                    a = b
                    break
            if a < 0:
                a = 0
                if c == 0.0:
                    best_u = q[_ix(base)]
                    for b in range(1, A):
                        if q[_ix(base + b)] > best_u:
                            best_u = q[_ix(base + b)]
                            a = b
                else:
                    log_n = math.log(total[_ix(node)])
                    for b in range(A):
                        ia = _ix(base + b)
                        score[_ix(b)] = q[ia] + c * math.sqrt(log_n / visits[ia])
                    best_u = score[0]
                    for b in range(1, A):
                        if score[_ix(b)] > best_u:
                            best_u = score[_ix(b)]
                            a = b
            hi, lo, u = next_double_from_words(hi, lo, inc_hi, inc_lo)
            j = sample_transition(row_ptr, cdf, s * A + a, u)
            s2 = next_state[_ix(j)]
            n_steps += 1
            path_node[_ix(k)] = node
            path_act[_ix(k)] = a
            path_rew[_ix(k)] = reward[_ix(j)]
            k += 1
            if terminal[_ix(s2)]:
                break  # the episode ends: no observation, nothing follows
            # The observation code of the step.
            if obs_kind == OBS_TABULAR:
                hi, lo, u = next_double_from_words(hi, lo, inc_hi, inc_lo)
                row = (a * n_states + s2) * n_obs
                code = 0
                while code < n_obs - 1 and u >= obs_cdf[_ix(row + code)]:
                    code += 1
            elif obs_kind == OBS_SENSORS:
                p2 = s2 % n_hidden
                code = s2 // n_hidden
                for i in range(K):
                    hi, lo, u = next_double_from_words(hi, lo, inc_hi, inc_lo)
                    prob = tp if sensors[_ix(i)] == p2 else fp
                    code = code * 2 + (1 if u < prob else 0)
            else:
                code = s2
            left -= 1
            # The child h a o: found, or added (one new node per simulation).
            key = base + a
            x = np.uint64(key) * _M1 ^ np.uint64(code) * _M2
            slot = (x ^ (x >> _S32)) & mask
            child = -1
            while ht_stamp[slot] == gen:
                if ht_key[slot] == key and ht_code[slot] == code:
                    child = ht_val[slot]
                    break
                slot = (slot + np.uint64(1)) & mask
            if child >= 0:
                node = child
                s = s2
                continue
            ht_stamp[slot] = gen
            ht_key[slot] = key
            ht_code[slot] = code
            ht_val[slot] = n_nodes
            total[_ix(n_nodes)] = 0
            for b in range(A):
                visits[_ix(n_nodes * A + b)] = 0.0
                q[_ix(n_nodes * A + b)] = 0.0
            n_nodes += 1
            expanded = s2
            break
        if expanded >= 0:
            # A uniformly random rollout of the remaining depth from the new node (the
            # core's, as MCTS's; called here, after the descent, where inlining it costs
            # the loop nothing).
            hi, lo, leaf, rolled = random_rollout(
                hi, lo, inc_hi, inc_lo, row_ptr, next_state, cdf, reward, terminal, A,
                discount, expanded, left)
            n_steps += rolled
        # Back up q = r + d q' along the path, innermost first; running-mean Q (the core's).
        back_up(path_node, path_act, path_rew, k, leaf, discount, A, total, visits, q)
    rng[0] = hi
    rng[1] = lo
    meta[0] = n_nodes
    meta[1] = n_steps
    return 0


@nb.njit(cache=True)
def run_episode(streams, row_ptr, next_state, cdf, prob, reward, terminal, n_actions,
                discount, obs_kind, obs_cdf, n_obs, obs_prob, init_class, prior, starts, start_cdf,
                max_steps, depth, iterations, c, total, visits, q, meta, ht_stamp, ht_key,
                ht_code, ht_val, path_node, path_act, path_rew, score, record, rec_state,
                rec_action, rec_reward, rec_q, rec_visits, rec_nodes, rec_steps, rec_belief,
                rec_obs):
    """One episode (kinds ``OBS_STATE`` and ``OBS_TABULAR``): the start from the world
    stream, then per step a decision (a search on the policy stream), the environment's
    step (one draw from its stream) and, unless the step ended the episode, the
    observation (the world stream: one draw, inverse CDF over ``O[a, s', .]``) and the
    exact belief update (:func:`famsec_core.beliefs.tabular_numba.tabular_update_kernel`).

    ``streams`` is the episode's ``uint64[3, 4]`` (environment, world, policy), stepped in
    place. The start belief is ``prior`` restricted to the non-terminal states whose
    ``init_class`` (the class of their initial observation) is the start's. Returns
    ``(final_state, steps, total_reward, discounted_return)``; with ``record`` the
    per-step arrays receive the state acted in, the action, the reward, the root's Q and
    visits, the tree size, the transitions sampled, the belief acted on and the code
    observed after the step (-1 after a step that ended the episode).
    """
    env = streams[0]
    world = streams[1]
    rng = streams[2]
    n = terminal.shape[0]
    hi, lo, u = next_double_from_words(world[0], world[1], world[2], world[3])
    world[0] = hi
    world[1] = lo
    s = starts[sample_index(start_cdf, u)]
    belief = np.zeros(n)
    fresh = np.empty(n)
    tabular = obs_kind == OBS_TABULAR
    root_cdf = np.empty(n if tabular else 1)
    if tabular:
        allowed = init_class == init_class[s]
        tabular_start_kernel(prior, allowed, terminal, belief)
    else:
        root_cdf[0] = 1.0
    steps = 0
    total_reward = 0.0
    discounted = 0.0
    disc = 1.0
    no_sensors = np.zeros(0, dtype=np.int64)
    while steps < max_steps and not terminal[s]:
        base = 0
        if tabular:
            belief_cdf(belief, root_cdf)
        else:
            base = s
        search(rng, row_ptr, next_state, cdf, reward, terminal, n_actions, discount,
               obs_kind, obs_cdf, n_obs, 1, no_sensors, 0.0, 0.0, base, root_cdf, depth,
               iterations, c, total, visits, q, meta, ht_stamp, ht_key, ht_code, ht_val,
               path_node, path_act, path_rew, score)
        a = best_q_action(q, 0, n_actions)
        hi, lo, u = next_double_from_words(env[0], env[1], env[2], env[3])
        env[0] = hi
        env[1] = lo
        j = sample_transition(row_ptr, cdf, s * n_actions + a, u)
        r = reward[j]
        s2 = next_state[j]
        code = -1
        if not terminal[s2]:
            if tabular:
                hi, lo, u = next_double_from_words(world[0], world[1], world[2], world[3])
                world[0] = hi
                world[1] = lo
                row = (a * n + s2) * n_obs
                code = 0
                while code < n_obs - 1 and u >= obs_cdf[row + code]:
                    code += 1
            else:
                code = s2
        if record:
            rec_state[steps] = s
            rec_action[steps] = a
            rec_reward[steps] = r
            for b in range(n_actions):
                rec_q[steps, b] = q[b]
                rec_visits[steps, b] = visits[b]
            rec_nodes[steps] = meta[0]
            rec_steps[steps] = meta[1]
            if tabular:
                for i in range(n):
                    rec_belief[steps, i] = belief[i]
            rec_obs[steps] = code
        if tabular and code >= 0:
            tabular_update_kernel(belief, a, code, n_actions, row_ptr, next_state, prob,
                                  terminal, obs_prob, fresh)
            for i in range(n):
                belief[i] = fresh[i]
        total_reward += r
        discounted += disc * r
        disc *= discount
        s = s2
        steps += 1
    return s, steps, total_reward, discounted


@nb.njit(cache=True)
def run_sensor_episode(streams, row_ptr, next_state, cdf, reward, terminal, n_actions,
                       discount, n_hidden, sensors, tp, fp, hidden_ptr, hidden_next,
                       hidden_prob, terminal2d, swap, prior, starts, start_cdf, max_steps,
                       depth, iterations, c, total, visits, q, meta, ht_stamp, ht_key,
                       ht_code, ht_val, path_node, path_act, path_rew, score, record,
                       rec_state, rec_action, rec_reward, rec_q, rec_visits, rec_nodes,
                       rec_steps, rec_belief, rec_obs):
    """One episode of a factored task with a sensor field (kind ``OBS_SENSORS``, the
    escort with sensors): as :func:`run_episode`, the observation one world draw per
    sensor in ascending order and the belief over the hidden part
    (:func:`famsec_core.beliefs.exact_numba.exact_update_kernel`); the start belief is
    the prior's block at the observed start
    (:func:`famsec_core.beliefs.exact_numba.start_block_kernel`)."""
    env = streams[0]
    world = streams[1]
    rng = streams[2]
    K = sensors.shape[0]
    hi, lo, u = next_double_from_words(world[0], world[1], world[2], world[3])
    world[0] = hi
    world[1] = lo
    s = starts[sample_index(start_cdf, u)]
    belief = np.empty(n_hidden)
    fresh = np.empty(n_hidden)
    root_cdf = np.empty(n_hidden)
    bits = np.zeros(K, dtype=np.uint8)
    ctrl = s // n_hidden
    start_block_kernel(prior, ctrl, n_hidden, terminal, belief)
    steps = 0
    total_reward = 0.0
    discounted = 0.0
    disc = 1.0
    no_obs = np.ones(1)
    while steps < max_steps and not terminal[s]:
        belief_cdf(belief, root_cdf)
        search(rng, row_ptr, next_state, cdf, reward, terminal, n_actions, discount,
               OBS_SENSORS, no_obs, 1, n_hidden, sensors, tp, fp, ctrl * n_hidden,
               root_cdf, depth, iterations, c, total, visits, q, meta, ht_stamp, ht_key,
               ht_code, ht_val, path_node, path_act, path_rew, score)
        a = best_q_action(q, 0, n_actions)
        hi, lo, u = next_double_from_words(env[0], env[1], env[2], env[3])
        env[0] = hi
        env[1] = lo
        j = sample_transition(row_ptr, cdf, s * n_actions + a, u)
        r = reward[j]
        s2 = next_state[j]
        code = -1
        if not terminal[s2]:
            p2 = s2 % n_hidden
            code = s2 // n_hidden
            wh, wl = world[0], world[1]
            for i in range(K):
                wh, wl, u = next_double_from_words(wh, wl, world[2], world[3])
                prob = tp if sensors[i] == p2 else fp
                bits[i] = 1 if u < prob else 0
                code = code * 2 + bits[i]
            world[0] = wh
            world[1] = wl
        if record:
            rec_state[steps] = s
            rec_action[steps] = a
            rec_reward[steps] = r
            for b in range(n_actions):
                rec_q[steps, b] = q[b]
                rec_visits[steps, b] = visits[b]
            rec_nodes[steps] = meta[0]
            rec_steps[steps] = meta[1]
            for i in range(n_hidden):
                rec_belief[steps, i] = belief[i]
            rec_obs[steps] = code
        if code >= 0:
            ctrl2 = s2 // n_hidden
            exact_update_kernel(belief, ctrl, ctrl2, bits, hidden_ptr, hidden_next,
                                hidden_prob, terminal2d, swap, sensors, tp, fp, fresh)
            for i in range(n_hidden):
                belief[i] = fresh[i]
            ctrl = ctrl2
        total_reward += r
        discounted += disc * r
        disc *= discount
        s = s2
        steps += 1
    return s, steps, total_reward, discounted
