"""Whole episodes on a task with a sensor field, in compiled code: QMDP and the clairvoyant.

The task is a factored tabular export (:class:`~famsec_core.tabular.FactoredLayout`: the
controlled part ``u`` observed, the uncontrolled part ``p`` hidden) with a
:class:`~famsec_core.observation_model.SensorObservationModel` over ``p``. Episode ``i``
steps its own PCG64 streams (row ``i`` of ``famsec_core.seeding.stream_states(seeds,
("environment", "world"))``), drawing exactly as the engine's Python path:

- the initial state: one world uniform, inverse CDF over ``TabularMDP.initial_cdf()``;
- per step: the action (no draw: the policy stream is unused), one environment uniform
  and the inverse CDF over the tabular row in stored order; then, if the step did not end
  the episode, one world uniform per sensor in ascending order (a detection iff the draw
  is below ``tp`` on the hidden node's sensor, ``fp`` elsewhere), the last step before
  ``max_steps`` included.

QMDP (``use_belief``) keeps the exact belief over ``p``: at the start the agent's prior
at the observed ``u0`` restricted to the hidden nodes that do not end the episode
(:func:`famsec_core.beliefs.exact_numba.start_block_kernel`), then the core's compiled
exact update (:func:`famsec_core.beliefs.exact_numba.exact_update_kernel`) after each
observation, and
acts by :func:`belief_action`. Otherwise the fixed ``policy`` acts on the true state (the
clairvoyant policy). The Python policies call the same compiled helpers, so both paths
give the same actions bit for bit.
"""

from __future__ import annotations

import numba
import numpy as np

from famsec_core.beliefs.exact_numba import exact_update_kernel, start_block_kernel
from famsec_core.pcg64_numba import next_double_in_place
from famsec_core.tabular_numba import sample_index, sample_transition

from .kernels import TIE_RTOL

__all__ = ["belief_action", "run_sensor_episodes"]


@numba.njit(cache=True)
def belief_action(q: np.ndarray, u: int, belief: np.ndarray) -> int:
    """QMDP's action: argmax over ``a`` of ``sum_p b(p) Q[u * n + p, a]`` (summed in node
    order over the ``p`` with ``b(p) > 0``); the lowest action within ``TIE_RTOL``
    (relative) of the best, as value iteration's greedy policy."""
    n = belief.shape[0]
    n_actions = q.shape[1]
    best = -np.inf
    values = np.empty(n_actions)
    for a in range(n_actions):
        acc = 0.0
        for p in range(n):
            w = belief[p]
            if w > 0.0:
                acc += w * q[u * n + p, a]
        values[a] = acc
        if acc > best:
            best = acc
    tol = TIE_RTOL * max(1.0, abs(best))
    for a in range(n_actions):
        if values[a] >= best - tol:
            return a
    return 0


@numba.njit(cache=True)
def run_sensor_episodes(row_ptr, next_state, cdf, reward, terminal, n_actions, policy, q,
                        use_belief, prior, unc_ptr, unc_next, unc_prob, terminal2, swap,
                        sensors, tp, fp, initial_states, initial_cdf, discount, max_steps,
                        rng_states, record):
    """One episode per row of ``rng_states`` (shape ``(n, 2, 4)``: the environment and
    world streams, stepped in place). ``terminal`` is the export's mask over states,
    ``terminal2`` the layout's ``[u, p]`` mask; ``policy`` the greedy action per state
    (used unless ``use_belief``), ``q`` the Q values per state (used with ``use_belief``).

    Returns ``(total, discounted, steps, final, trace_ptr, states, rewards, actions, bits,
    has_bits, beliefs, flagged)``; with ``record``, episode ``i``'s visited states (the
    initial one first) are ``states[trace_ptr[i] + i : trace_ptr[i + 1] + i + 1]``, its
    per-step ``rewards``, ``actions`` and ``beliefs`` (rows of the belief acted on;
    QMDP only) ``[trace_ptr[i] : trace_ptr[i + 1]]``, and per visited state the sensor
    bits (a row of ``bits``) where ``has_bits`` is 1, none after the initial state or a
    terminal step. ``flagged[i]`` counts episode ``i``'s belief updates that fell back
    (the observation impossible under the model) and a start that fell back.
    """
    n_ep = rng_states.shape[0]
    n_u = terminal2.shape[1]
    k_s = sensors.shape[0]
    total = np.zeros(n_ep)
    discounted = np.zeros(n_ep)
    steps = np.zeros(n_ep, dtype=np.int64)
    final = np.empty(n_ep, dtype=np.int64)
    flagged = np.zeros(n_ep, dtype=np.int64)
    cap = n_ep * max_steps if record else 0
    cap_states = cap + (n_ep if record else 0)
    trace_states = np.empty(cap_states, dtype=np.int64)
    trace_bits = np.zeros((cap_states, k_s), dtype=np.uint8)
    trace_has = np.zeros(cap_states, dtype=np.uint8)
    trace_rewards = np.empty(cap)
    trace_actions = np.empty(cap, dtype=np.int64)
    trace_beliefs = np.empty((cap if use_belief else 0, n_u))
    trace_ptr = np.zeros(n_ep + 1, dtype=np.int64)
    belief = np.empty(n_u)
    updated = np.empty(n_u)
    bits = np.zeros(k_s, dtype=np.uint8)
    pos = 0
    for e in range(n_ep):
        env = rng_states[e, 0]
        world = rng_states[e, 1]
        s = initial_states[sample_index(initial_cdf, next_double_in_place(world))]
        u = s // n_u
        if use_belief and not start_block_kernel(prior, u, n_u, terminal, belief):
            flagged[e] += 1
        g = 0.0
        weight = 1.0
        t = 0
        if record:
            trace_states[pos + e] = s
        while t < max_steps and not terminal[s]:
            if use_belief:
                a = belief_action(q, u, belief)
            else:
                a = policy[s]
            k = sample_transition(row_ptr, cdf, s * n_actions + a, next_double_in_place(env))
            r = reward[k]
            g += r
            discounted[e] += weight * r
            weight *= discount
            s2 = next_state[k]
            t += 1
            if record:
                trace_rewards[pos] = r
                trace_actions[pos] = a
                if use_belief:
                    trace_beliefs[pos] = belief
            if not terminal[s2]:
                p2 = s2 % n_u
                for i in range(k_s):
                    x = next_double_in_place(world)
                    bits[i] = 1 if x < (tp if sensors[i] == p2 else fp) else 0
                if record:
                    trace_has[pos + e + 1] = 1
                    trace_bits[pos + e + 1] = bits
                if use_belief and t < max_steps:
                    u2 = s2 // n_u
                    status, _ = exact_update_kernel(belief, u, u2, bits, unc_ptr, unc_next,
                                                    unc_prob, terminal2, swap, sensors, tp,
                                                    fp, updated)
                    if status != 0:
                        flagged[e] += 1
                    belief, updated = updated, belief
                    u = u2
            s = s2
            if record:
                pos += 1
                trace_states[pos + e] = s
        total[e] = g
        steps[e] = t
        final[e] = s
        trace_ptr[e + 1] = pos
    return (total, discounted, steps, final, trace_ptr, trace_states, trace_rewards,
            trace_actions, trace_bits, trace_has, trace_beliefs, flagged)
