"""The exact discrete belief over the hidden part of a factored tabular task.

For a :class:`~famsec_core.tabular.FactoredLayout` whose controlled part ``u`` is observed
and whose uncontrolled part ``p`` (``N`` nodes) is hidden and sensed by a
:class:`~famsec_core.observation_model.SensorObservationModel`, the belief is ``N``
numbers. After a step from ``u`` to the observed ``u'`` with sensor bits ``o``, the
episode going on::

    b'(p')  ∝  [(u', p') not terminal] * P(o | p') * sum_p T(p' | p) b(p)

with ``T`` the hidden part's kernel. With ``swap_to_diagonal`` (the escort's
``swap_is_capture``), the outcome ``p = u'``, ``p' = u`` lands on ``(u', u')`` (a capture,
terminal), so that pair drops out. The controlled part's own move probability
``K_a(u, u')`` is a common factor and cancels, so the update does not need the action.
If the normaliser is 0 (the observation is impossible under the model), the belief is the
prediction restricted to the non-terminal ``p'`` and the result is flagged
(:class:`~famsec_core.beliefs.result.BeliefStatus`).

:meth:`ExactBeliefFilter.update` runs the compiled kernel
(:mod:`famsec_core.beliefs.exact_numba`); :meth:`ExactBeliefFilter.update_reference` is the
formula above in numpy with a dense ``T`` and the sensors' product, the reference the
kernel is tested against.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import EvidenceError, ParameterError
from ..integers import check_integer
from ..observation_model import SensorObservationModel
from ..tabular import FactoredLayout
from .result import BeliefStatus, BeliefUpdate, bayes_correct

__all__ = ["ExactBeliefFilter"]

#: How far a belief's sum may be from 1.
SUM_TOLERANCE = 1e-9


class ExactBeliefFilter:
    """Exact belief updates over ``layout``'s hidden (uncontrolled) part.

    Indices are 0-based, as in the layout: ``u`` a controlled index, beliefs over
    ``0 .. n_uncontrolled - 1``.
    """

    def __init__(self, layout: FactoredLayout, sensors: SensorObservationModel) -> None:
        if not isinstance(layout, FactoredLayout):
            raise ParameterError(f"exact belief: got {type(layout).__name__}; expected a "
                                 "FactoredLayout (the task's tabular export's factored)")
        if sensors.n_nodes != layout.n_uncontrolled:
            raise ParameterError(f"exact belief: the sensor field covers {sensors.n_nodes} "
                                 f"nodes; the hidden part has {layout.n_uncontrolled}")
        self.layout = layout
        self.sensors = sensors
        self.n_nodes = layout.n_uncontrolled
        self._dense: np.ndarray | None = None
        self._tol = SUM_TOLERANCE * self.n_nodes
        # the u' on which every move ends the episode
        self._ends: np.ndarray = np.asarray(layout.terminal.all(axis=1))

    # -- checks -----------------------------------------------------------------------
    def check_belief(self, belief: Any) -> np.ndarray:
        """``belief`` as float64; EvidenceError unless N non-negative numbers summing to 1."""
        b = np.ascontiguousarray(belief, dtype=np.float64)
        # NaN fails the sum test (every comparison with NaN is false), +inf too
        if b.shape != (self.n_nodes,) or not abs(b.sum() - 1.0) <= self._tol or b.min() < 0:
            raise EvidenceError(f"belief of shape {b.shape} (sum {b.sum() if b.size else 0!r})"
                                f" is not {self.n_nodes} non-negative numbers summing to 1")
        return b

    def _check_step(self, belief: Any, u: int, u_next: int, bits: Any
                    ) -> tuple[np.ndarray, int, int, np.ndarray]:
        n_c = self.layout.n_controlled
        u = check_integer(u, "u", 0, n_c - 1, reason="the controlled part's indices",
                          error=EvidenceError)
        u_next = check_integer(u_next, "u_next", 0, n_c - 1,
                               reason="the controlled part's indices", error=EvidenceError)
        if self._ends[u_next]:
            raise EvidenceError(f"u_next {u_next} ends the episode whatever the hidden part "
                                "does; a step that ends the episode gives no observation")
        return self.check_belief(belief), u, u_next, self.sensors.check_bits(bits)

    def start(self, prior: Any, u: int) -> np.ndarray:
        """The belief at the start: ``prior`` restricted to the non-terminal ``(u, p)``."""
        b = self.check_belief(prior)
        u = check_integer(u, "u", 0, self.layout.n_controlled - 1,
                          reason="the controlled part's indices", error=EvidenceError)
        b = np.where(self.layout.terminal[u], 0.0, b)
        if b.sum() <= 0.0:
            raise EvidenceError(f"the prior puts no mass on a hidden node that is not "
                                f"terminal with u = {u}")
        return b / b.sum()

    # -- updates ----------------------------------------------------------------------
    def update(self, belief: Any, u: int, u_next: int, bits: Any) -> BeliefUpdate:
        """The compiled update of ``belief`` after the step ``u -> u_next`` with ``bits``."""
        from .exact_numba import exact_update_kernel

        b, u, u_next, o = self._check_step(belief, u, u_next, bits)
        lay, s = self.layout, self.sensors
        out = np.empty(self.n_nodes)
        status, log_ev = exact_update_kernel(
            b, u, u_next, o, lay.uncontrolled_ptr, lay.uncontrolled_next,
            lay.uncontrolled_prob, lay.terminal, lay.swap_to_diagonal, s.sensor_index,
            float(s.tp), float(s.fp), out)
        return BeliefUpdate(out, BeliefStatus(status), float(log_ev))

    def update_reference(self, belief: Any, u: int, u_next: int, bits: Any) -> BeliefUpdate:
        """The same update in numpy: dense kernel, the sensors' product likelihood."""
        b, u, u_next, o = self._check_step(belief, u, u_next, bits)
        b = np.where(self.layout.terminal[u], 0.0, b)
        joint = b[:, None] * self._kernel()            # (p, p')
        if self.layout.swap_to_diagonal:
            moved = joint[u_next, u]
            joint[u_next, u] = 0.0
            joint[u_next, u_next] += moved
        pred = joint.sum(axis=0)
        alive = ~self.layout.terminal[u_next]
        return bayes_correct(pred, self.sensors.likelihood(o), alive)

    def _kernel(self) -> np.ndarray:
        """The hidden part's kernel as a dense ``T[p, p']`` (built once)."""
        if self._dense is None:
            lay, n = self.layout, self.n_nodes
            rows = np.repeat(np.arange(n), np.diff(lay.uncontrolled_ptr))
            dense = np.zeros((n, n))
            np.add.at(dense, (rows, lay.uncontrolled_next), lay.uncontrolled_prob)
            self._dense = dense
        return self._dense
