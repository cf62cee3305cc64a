"""The VIP escort's factored dynamics: the UGV's move kernel and the pursuer's kernel.

Both kernels are CSR arrays over 0-based node indices (node id - 1):

- UGV: row ``u * n_actions + a`` lists the nodes the UGV may reach from ``u`` under
  action ``a``, in ascending order, with their probabilities (zero-probability
  outcomes are left out);
- pursuer: row ``p`` lists ``p`` and its neighbours in ascending order, each with
  probability ``1 / (deg(p) + 1)``.

A joint transition from ``(u, p)`` is a UGV outcome ``i`` and a pursuer outcome ``j``,
enumerated pursuer outer (``j``), UGV inner (``i``), with probability
``ugv_prob[i] * pur_prob[j]``: this is the stored order of the tabular rows and the
order ``step`` samples in. Each pursuer outcome owns one block of the row whose total
probability ``pur_prob[j]`` does not depend on the UGV or its action, so one uniform
draw moves the pursuer the same way whatever the action, and the UGV's slip falls at
the same quantile within the block: two solvers run with the same seed face the same
pursuer (common random numbers).

Action modes:

- ``authors``: ``n_actions`` = the maximum degree; action ``a`` (0-based) heads for
  the ``(a+1)``-th neighbour of ``u`` in ascending order; ``a >= deg(u)`` stays;
- ``neighbours+stay``: ``n_actions`` = the maximum degree + 1; action 0 stays, action
  ``a`` in ``1..deg(u)`` heads for the ``a``-th neighbour; ``a > deg(u)`` also stays.

Heading for neighbour ``v`` of a node of degree >= 2 reaches ``v`` with probability
``p_trans`` and each other neighbour with ``(1 - p_trans) / (deg(u) - 1)``; from a
node of degree 1 the UGV reaches its only neighbour. Staying is certain.
"""

from __future__ import annotations

import attrs
import networkx as nx
import numpy as np

from famsec_core.tabular import readonly_array

__all__ = ["ACTION_MODES", "Kernels", "build_kernels", "intended_neighbour", "n_actions_for",
           "ro_array"]

#: The action sets (parameter ``actions``): the authors' or the neighbours plus stay.
ACTION_MODES = ("authors", "neighbours+stay")


#: An attrs converter to a contiguous, read-only array of ``dtype`` (the core's).
ro_array = readonly_array


@attrs.frozen(eq=False)
class Kernels:
    """The UGV and pursuer kernels in CSR form (see the module docstring)."""

    n_nodes: int
    n_actions: int
    ugv_ptr: np.ndarray = attrs.field(converter=ro_array(np.int64))
    ugv_next: np.ndarray = attrs.field(converter=ro_array(np.int64))
    ugv_prob: np.ndarray = attrs.field(converter=ro_array(np.float64))
    pur_ptr: np.ndarray = attrs.field(converter=ro_array(np.int64))
    pur_next: np.ndarray = attrs.field(converter=ro_array(np.int64))
    pur_prob: np.ndarray = attrs.field(converter=ro_array(np.float64))

    def ugv_row(self, u: int, a: int) -> tuple[np.ndarray, np.ndarray]:
        """(next nodes, probabilities) of the UGV at 0-based node ``u`` under ``a``."""
        lo, hi = self.ugv_ptr[u * self.n_actions + a], self.ugv_ptr[u * self.n_actions + a + 1]
        return self.ugv_next[lo:hi], self.ugv_prob[lo:hi]

    def pursuer_row(self, p: int) -> tuple[np.ndarray, np.ndarray]:
        """(next nodes, probabilities) of the pursuer at 0-based node ``p``."""
        lo, hi = self.pur_ptr[p], self.pur_ptr[p + 1]
        return self.pur_next[lo:hi], self.pur_prob[lo:hi]


def n_actions_for(max_degree: int, mode: str) -> int:
    """Size of the action set for a graph of maximum degree ``max_degree``."""
    return max_degree + (1 if mode == "neighbours+stay" else 0)


def intended_neighbour(neighbours: list[int], a: int, mode: str) -> int | None:
    """Index into ``neighbours`` that action ``a`` heads for, or None for a stay."""
    i = a if mode == "authors" else a - 1
    return i if 0 <= i < len(neighbours) else None


def build_kernels(graph: nx.Graph, p_trans: float, mode: str) -> Kernels:
    """The kernels of a graph on nodes 1..N (a loop over nodes and actions only)."""
    n = graph.number_of_nodes()
    nbrs = [sorted(int(v) - 1 for v in graph.neighbors(u)) for u in range(1, n + 1)]
    n_actions = n_actions_for(max(len(x) for x in nbrs), mode)
    u_ptr, u_next, u_prob = [0], [], []
    for u, near in enumerate(nbrs):
        k = len(near)
        for a in range(n_actions):
            i = intended_neighbour(near, a, mode)
            if i is None:
                outcomes = [(u, 1.0)]
            elif k == 1:
                outcomes = [(near[0], 1.0)]
            else:
                other = (1.0 - p_trans) / (k - 1)
                outcomes = [(v, p_trans if m == i else other) for m, v in enumerate(near)]
                outcomes = [(v, q) for v, q in outcomes if q > 0.0]
            u_next.extend(v for v, _ in outcomes)
            u_prob.extend(q for _, q in outcomes)
            u_ptr.append(len(u_next))
    p_ptr, p_next, p_prob = [0], [], []
    for p, near in enumerate(nbrs):
        choices = sorted([*near, p])
        p_next.extend(choices)
        p_prob.extend([1.0 / len(choices)] * len(choices))
        p_ptr.append(len(p_next))
    return Kernels(n, n_actions, u_ptr, u_next, u_prob, p_ptr, p_next, p_prob)
