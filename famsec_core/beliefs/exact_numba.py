"""The compiled exact belief update (numba); :mod:`famsec_core.beliefs.exact` calls it.

Import this module only from compiled code paths (it imports numba). The kernel works in
log space for the sensor likelihood (:func:`sensor_log_likelihood_kernel`): with ``f_s =
P(o_s | hidden elsewhere)`` and ``g_s = P(o_s | hidden at s)``, ``log P(o | p') = sum_s
log f_s`` off the sensors and ``sum_s log f_s - log f_{p'} + log g_{p'}`` on one, so an
update costs ``O(nnz(T) + N + |S|)`` and no product underflows on large sensor fields; the
weights are scaled by the largest log-likelihood on the prediction's support before
exponentiating. A sensor with ``f_s = 0`` is counted, not logged (``-inf`` minus
``-inf`` would be NaN).

The same formula in numpy is
:meth:`famsec_core.observation_model.SensorObservationModel.log_likelihood` (the particle
filter's and the model-validity factor's). The two are kept apart on purpose: this one
sums ``log f_s`` left to right, numpy sums pairwise, so with nine or more sensors they can
differ in the last bit, and each side's numbers are fixed by the seeds that produced them.
``tests/test_beliefs_exact.py::test_the_compiled_log_likelihood_agrees_with_the_model``
checks that they agree (to 1e-12, with the same impossible nodes).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["exact_update_kernel", "sensor_log_likelihood_kernel", "start_block_kernel"]


@numba.njit(cache=True)
def sensor_log_likelihood_kernel(bits: np.ndarray, sensors: np.ndarray, tp: float,
                                 fp: float, n: int) -> np.ndarray:
    """``log P(bits | p')`` for every hidden node ``p'`` in ``0 .. n - 1`` (``-inf`` where
    impossible): ``sensors`` ascending node indices, one bit each. The compiled twin of
    ``SensorObservationModel.log_likelihood`` (module docstring: why there are two)."""
    base = 0.0
    n_zero = 0
    k = sensors.shape[0]
    off = np.empty(k)
    on = np.empty(k)
    for i in range(k):
        f = fp if bits[i] else 1.0 - fp
        g = tp if bits[i] else 1.0 - tp
        on[i] = math.log(g) if g > 0.0 else -math.inf
        if f > 0.0:
            off[i] = math.log(f)
            base += off[i]
        else:
            off[i] = -math.inf
            n_zero += 1
    ll = np.full(n, base if n_zero == 0 else -math.inf)
    for i in range(k):
        s = sensors[i]
        if off[i] == -math.inf:
            ll[s] = base + on[i] if n_zero == 1 else -math.inf
        else:
            ll[s] = base - off[i] + on[i] if n_zero == 0 else -math.inf
    return ll


@numba.njit(cache=True)
def exact_update_kernel(belief: np.ndarray, u: int, u_next: int, bits: np.ndarray,
                        ptr: np.ndarray, nxt: np.ndarray, prob: np.ndarray,
                        terminal: np.ndarray, swap: bool, sensors: np.ndarray, tp: float,
                        fp: float, out: np.ndarray) -> tuple[int, float]:
    """Write the updated belief into ``out``; return (status code, log evidence)."""
    n = belief.shape[0]
    pred = np.zeros(n)
    for p in range(n):
        b = belief[p]
        if b == 0.0 or terminal[u, p]:
            continue
        for j in range(ptr[p], ptr[p + 1]):
            q = nxt[j]
            if swap and p == u_next and q == u:
                q = u_next
            pred[q] += b * prob[j]
    ll = sensor_log_likelihood_kernel(bits, sensors, tp, fp, n)
    top = -math.inf
    restricted = 0.0
    for q in range(n):
        if pred[q] > 0.0 and not terminal[u_next, q]:
            restricted += pred[q]
            if ll[q] > top:
                top = ll[q]
    if top > -math.inf:
        total = 0.0
        for q in range(n):
            w = 0.0
            if pred[q] > 0.0 and not terminal[u_next, q] and ll[q] > -math.inf:
                w = pred[q] * math.exp(ll[q] - top)
            out[q] = w
            total += w
        for q in range(n):
            out[q] /= total
        return 0, math.log(total) + top
    if restricted > 0.0:
        for q in range(n):
            out[q] = pred[q] / restricted if not terminal[u_next, q] else 0.0
        return 1, -math.inf
    alive = 0
    for q in range(n):
        if not terminal[u_next, q]:
            alive += 1
    for q in range(n):
        out[q] = 0.0 if terminal[u_next, q] else 1.0 / alive
    return 2, -math.inf


@numba.njit(cache=True)
def start_block_kernel(prior: np.ndarray, u: int, n_hidden: int, terminal: np.ndarray,
                       out: np.ndarray) -> bool:
    """The start belief over the hidden part at controlled index ``u``, into ``out``: the
    prior's block ``prior[u * n_hidden + p]``, zero where state ``u * n_hidden + p`` is
    terminal (``terminal``: the mask over states), divided by its sum (summed in node
    order). If that sum is 0 (the prior puts no mass on a hidden node the episode can
    start from), ``out`` is uniform over the non-terminal ``p`` and the result is False.
    QMDP's and POMCP's compiled and Python paths all start from it."""
    total = 0.0
    for p in range(n_hidden):
        w = 0.0 if terminal[u * n_hidden + p] else prior[u * n_hidden + p]
        out[p] = w
        total += w
    if total > 0.0:
        for p in range(n_hidden):
            out[p] /= total
        return True
    alive = 0
    for p in range(n_hidden):
        if not terminal[u * n_hidden + p]:
            alive += 1
    for p in range(n_hidden):
        out[p] = 0.0 if terminal[u * n_hidden + p] or alive == 0 else 1.0 / alive
    return False
