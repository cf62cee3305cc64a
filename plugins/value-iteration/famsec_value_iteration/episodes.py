"""Whole episodes of a fixed tabular policy in compiled code.

Episode ``i`` steps its own PCG64 streams (row ``i`` of
``famsec_core.seeding.stream_states(seeds)``, the streams of
``famsec_core.seeding.episode_streams(seeds[i])``): the initial state is one uniform
from the world stream and the inverse CDF over the export's initial distribution
(``TabularMDP.initial_cdf``); each step draws one uniform from the environment stream
and inverts the CDF over the tabular row in stored order (the core's
:func:`~famsec_core.tabular_numba.sample_transition` over the rows' running sums ``cdf``),
as ``Task.step`` does on the Python path, so the two paths give the same trajectories
draw for draw. The greedy policy draws nothing from its policy stream.
"""

from __future__ import annotations

import numba
import numpy as np

from famsec_core.pcg64_numba import next_double_in_place
from famsec_core.tabular_numba import sample_index, sample_transition

__all__ = ["run_fixed_policy"]


@numba.njit(cache=True)
def run_fixed_policy(row_ptr, next_state, cdf, reward, terminal, n_actions, policy,
                     initial_states, initial_cdf, discount, max_steps, rng_states, record):
    """Simulate one episode per row of ``rng_states`` (shape ``(n, 2, 4)``: the
    environment and world streams, stepped in place; the policy draws nothing); ``cdf``
    holds the rows' running sums (:func:`famsec_core.tabular_numba.cumulative_rows`),
    ``initial_states`` and
    ``initial_cdf`` the start distribution (``TabularMDP.initial_cdf``).

    Returns ``(total, discounted, steps, final, trace_ptr, trace_states, trace_rewards)``;
    with ``record`` the visited states of episode ``i`` (the initial one first) are
    ``trace_states[trace_ptr[i] + i : trace_ptr[i + 1] + i + 1]`` and its rewards
    ``trace_rewards[trace_ptr[i] : trace_ptr[i + 1]]``; without, the traces are empty.
    """
    n_ep = rng_states.shape[0]
    total = np.zeros(n_ep)
    discounted = np.zeros(n_ep)
    steps = np.zeros(n_ep, dtype=np.int64)
    final = np.empty(n_ep, dtype=np.int64)
    cap = n_ep * max_steps if record else 0
    trace_states = np.empty(cap + (n_ep if record else 0), dtype=np.int64)
    trace_rewards = np.empty(cap)
    trace_ptr = np.zeros(n_ep + 1, dtype=np.int64)
    pos = 0
    for e in range(n_ep):
        env = rng_states[e, 0]
        s = initial_states[sample_index(initial_cdf, next_double_in_place(rng_states[e, 1]))]
        g = 0.0
        weight = 1.0
        t = 0
        if record:
            trace_states[pos + e] = s
        while t < max_steps and not terminal[s]:
            k = sample_transition(row_ptr, cdf, s * n_actions + policy[s],
                                  next_double_in_place(env))
            r = reward[k]
            g += r
            discounted[e] += weight * r
            weight *= discount
            s = next_state[k]
            t += 1
            if record:
                trace_rewards[pos] = r
                pos += 1
                trace_states[pos + e] = s
        total[e] = g
        steps[e] = t
        final[e] = s
        trace_ptr[e + 1] = pos
    return total, discounted, steps, final, trace_ptr, trace_states, trace_rewards
