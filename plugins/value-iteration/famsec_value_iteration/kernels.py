"""Compiled value-iteration sweeps: over CSR rows, and over a FactoredLayout's kernels.

Both run Jacobi sweeps ``V_{k+1} = max_a Q_k(., a)`` from ``V_0 = 0`` until the
sup-norm residual ``max |V_{k+1} - V_k|`` falls below ``threshold`` or ``max_sweeps``
sweeps are done, and return ``(V, sweeps, residual)``. The threshold is floored at
:data:`ULP_FLOOR` times the largest ``|V|``, so a tolerance finer than float64 can
resolve stops instead of running to the sweep limit.

Greedy policies take the lowest action whose Q lies within :data:`TIE_RTOL` (relative)
of the best: ties between actions that are equal in exact arithmetic go to the lowest
index whatever the summation order.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["ULP_FLOOR", "TIE_RTOL", "expected_rewards", "csr_solve", "csr_q",
           "canonical_actions", "factored_solve", "factored_q", "greedy"]

ULP_FLOOR = 8.0 * np.finfo(np.float64).eps
TIE_RTOL = 1e-12


@numba.njit(cache=True)
def expected_rewards(row_ptr: np.ndarray, prob: np.ndarray, reward: np.ndarray) -> np.ndarray:
    """R[row] = sum over the row of prob * reward."""
    n_rows = row_ptr.size - 1
    out = np.zeros(n_rows)
    for r in range(n_rows):
        acc = 0.0
        for k in range(row_ptr[r], row_ptr[r + 1]):
            acc += prob[k] * reward[k]
        out[r] = acc
    return out


@numba.njit(cache=True)
def _csr_sweep(row_ptr, next_state, prob, r_sa, n_actions, discount, v, v_new):
    n_states = v.size
    residual = 0.0
    for s in range(n_states):
        best = -np.inf
        for a in range(n_actions):
            r = s * n_actions + a
            acc = 0.0
            for k in range(row_ptr[r], row_ptr[r + 1]):
                acc += prob[k] * v[next_state[k]]
            q = r_sa[r] + discount * acc
            if q > best:
                best = q
        v_new[s] = best
        diff = abs(best - v[s])
        if diff > residual:
            residual = diff
    return residual


@numba.njit(cache=True)
def _floor(threshold: float, v: np.ndarray) -> float:
    vmax = 0.0
    for x in v:
        if abs(x) > vmax:
            vmax = abs(x)
    return max(threshold, ULP_FLOOR * vmax)


@numba.njit(cache=True)
def csr_solve(row_ptr, next_state, prob, r_sa, n_states, n_actions, discount, threshold,
              max_sweeps):
    """Value iteration over CSR rows with expected rewards ``r_sa`` (see the module doc)."""
    v = np.zeros(n_states)
    v_new = np.zeros(n_states)
    residual = np.inf
    sweeps = 0
    while sweeps < max_sweeps:
        residual = _csr_sweep(row_ptr, next_state, prob, r_sa, n_actions, discount, v, v_new)
        v, v_new = v_new, v
        sweeps += 1
        if residual < _floor(threshold, v):
            break
    return v, sweeps, residual


@numba.njit(cache=True)
def csr_q(row_ptr, next_state, prob, r_sa, n_states, n_actions, discount, v):
    """Q[s, a] for values ``v``."""
    q = np.empty((n_states, n_actions))
    for s in range(n_states):
        for a in range(n_actions):
            r = s * n_actions + a
            acc = 0.0
            for k in range(row_ptr[r], row_ptr[r + 1]):
                acc += prob[k] * v[next_state[k]]
            q[s, a] = r_sa[r] + discount * acc
    return q


# -- the factored model (famsec_core.tabular.FactoredLayout) ---------------------------
# V and Q are indexed [u, p]: u the controlled part, p the uncontrolled one (0-based).
# For a non-terminal (u, p):
#   G[u', p'] = R[u', p'] + d V[u', p']           (R: the layout's arrival reward)
#   H[u', p]  = sum_j M(p, p'_j) G[u', p'_j]       (the uncontrolled move, O(N^2 deg))
#   Q[u, p, a] = sum_i K_a(u, u'_i) H[u'_i, p]     (the controlled move, O(N^2 A deg))
# With swap (swap_to_diagonal), the outcome (u' = p, p' = u) lands on (u', u'); Q gets
# K_a(u, p) M(p, u) (G[p, p] - G[p, u]) added.
# ``canon[u * A + a]`` is the lowest action with the same controlled row as a at u (e.g.
# the VIP escort's stays beyond deg(u)); a duplicate's Q equals its canonical action's,
# so sweeps skip it.


def canonical_actions(ctl_ptr: np.ndarray, ctl_next: np.ndarray, ctl_prob: np.ndarray,
                      n_controlled: int, n_actions: int) -> np.ndarray:
    """``canon[u * A + a]``: the lowest action whose controlled row at ``u`` equals ``a``'s."""
    canon = np.empty(n_controlled * n_actions, dtype=np.int64)
    for u in range(n_controlled):
        seen: dict[tuple, int] = {}
        for a in range(n_actions):
            r = u * n_actions + a
            lo, hi = ctl_ptr[r], ctl_ptr[r + 1]
            key = (ctl_next[lo:hi].tobytes(), ctl_prob[lo:hi].tobytes())
            canon[r] = seen.setdefault(key, a)
    return canon


@numba.njit(cache=True)
def _factored_h(unc_ptr, unc_next, unc_prob, arrival, discount, v, g, h):
    n_c, n_u = v.shape
    for u2 in range(n_c):
        for p2 in range(n_u):
            g[u2, p2] = arrival[u2, p2] + discount * v[u2, p2]
    for u2 in range(n_c):
        for p in range(n_u):
            acc = 0.0
            for k in range(unc_ptr[p], unc_ptr[p + 1]):
                acc += unc_prob[k] * g[u2, unc_next[k]]
            h[u2, p] = acc


@numba.njit(cache=True)
def _factored_qsa(ctl_ptr, ctl_next, ctl_prob, unc_ptr, unc_next, unc_prob, n_actions, swap,
                  g, h, u, p, a):
    r = u * n_actions + a
    acc = 0.0
    for k in range(ctl_ptr[r], ctl_ptr[r + 1]):
        u2 = ctl_next[k]
        acc += ctl_prob[k] * h[u2, p]
        if swap and u2 == p:
            for m in range(unc_ptr[p], unc_ptr[p + 1]):
                if unc_next[m] == u:
                    acc += ctl_prob[k] * unc_prob[m] * (g[p, p] - g[p, u])
    return acc


@numba.njit(cache=True)
def factored_solve(ctl_ptr, ctl_next, ctl_prob, unc_ptr, unc_next, unc_prob, n_actions,
                   canon, terminal, arrival, swap, discount, threshold, max_sweeps):
    """Value iteration on the factored model; returns (V[u, p], sweeps, residual)."""
    n_c, n_u = terminal.shape
    v = np.zeros((n_c, n_u))
    v_new = np.zeros((n_c, n_u))
    g = np.empty((n_c, n_u))
    h = np.empty((n_c, n_u))
    residual = np.inf
    sweeps = 0
    while sweeps < max_sweeps:
        _factored_h(unc_ptr, unc_next, unc_prob, arrival, discount, v, g, h)
        residual = 0.0
        for u in range(n_c):
            for p in range(n_u):
                if terminal[u, p]:
                    v_new[u, p] = 0.0
                    continue
                best = -np.inf
                for a in range(n_actions):
                    if canon[u * n_actions + a] != a:
                        continue
                    q = _factored_qsa(ctl_ptr, ctl_next, ctl_prob, unc_ptr, unc_next, unc_prob,
                                      n_actions, swap, g, h, u, p, a)
                    if q > best:
                        best = q
                v_new[u, p] = best
                diff = abs(best - v[u, p])
                if diff > residual:
                    residual = diff
        v, v_new = v_new, v
        sweeps += 1
        if residual < _floor(threshold, v.ravel()):
            break
    return v, sweeps, residual


@numba.njit(cache=True)
def factored_q(ctl_ptr, ctl_next, ctl_prob, unc_ptr, unc_next, unc_prob, n_actions, canon,
               terminal, arrival, swap, discount, v):
    """Q[(u * n_u + p), a] for values ``v[u, p]`` (terminal states: 0)."""
    n_c, n_u = terminal.shape
    g = np.empty((n_c, n_u))
    h = np.empty((n_c, n_u))
    _factored_h(unc_ptr, unc_next, unc_prob, arrival, discount, v, g, h)
    q = np.zeros((n_c * n_u, n_actions))
    for u in range(n_c):
        for p in range(n_u):
            if terminal[u, p]:
                continue
            for a in range(n_actions):
                c = canon[u * n_actions + a]
                if c != a:
                    q[u * n_u + p, a] = q[u * n_u + p, c]
                    continue
                q[u * n_u + p, a] = _factored_qsa(ctl_ptr, ctl_next, ctl_prob, unc_ptr,
                                                  unc_next, unc_prob, n_actions, swap, g, h,
                                                  u, p, a)
    return q


@numba.njit(cache=True)
def greedy(q: np.ndarray) -> np.ndarray:
    """Per row, the lowest action within TIE_RTOL of the best Q."""
    n_states, n_actions = q.shape
    out = np.empty(n_states, dtype=np.int64)
    for s in range(n_states):
        best = -np.inf
        for a in range(n_actions):
            if q[s, a] > best:
                best = q[s, a]
        tol = TIE_RTOL * max(1.0, abs(best))
        for a in range(n_actions):
            if q[s, a] >= best - tol:
                out[s] = a
                break
    return out
