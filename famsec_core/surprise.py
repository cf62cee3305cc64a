"""Surprise ingredients: what a transition model tells x_M about one observed transition.

For a discrete next-state distribution ``P`` over outcomes ``y`` with probabilities
``p(y)`` and an observed outcome ``x``::

    less(x)  = P(p(X) < p(x))     total probability of the outcomes less probable than x
    tie(x)   = P(p(X) = p(x))     total probability of x's tie class (x included)

x_M's randomised surprise index is ``less(x) + U tie(x)``, U ~ Uniform(0, 1). An outcome
the model gives probability 0 has ``less = tie = 0``. Probabilities within a relative
tolerance ``TIE_RTOL`` of each other count as ties, so rounding in a model's arithmetic
does not split a tie class.

The *tie structure* of a distribution is the tuple of its tie-class masses in order of
increasing probability: the lengths of the intervals of [0, 1] that its outcomes' surprise
indices fill (``(0.3, 0.7)`` for a row whose most probable outcome has 0.7 and whose
others tie at 0.1 each).

These are core values because a transition model may compute them itself
(:class:`SurpriseModel`, e.g. :class:`~famsec_core.TabularTransitionModel`) and hand
them to any x_M factor.
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Protocol, runtime_checkable

import attrs
import numpy as np

__all__ = ["TIE_RTOL", "SurpriseParts", "SurpriseModel", "tie_classes", "tie_structure"]

#: Two outcome probabilities ``a`` and ``b`` tie when ``|a - b| <= TIE_RTOL * max(a, b)``.
TIE_RTOL = 1e-9


@attrs.frozen
class SurpriseParts:
    """The ingredients of one observation's randomised surprise index.

    ``probability`` is the model's probability of the observed outcome, ``less`` the
    total probability of strictly less probable outcomes and ``tie`` the total
    probability of its tie class (``0 <= less``, ``less + tie <= 1``). ``structure`` is
    the tie structure of the model's distribution for this (state, action) (see the
    module docstring), or None when the model did not give it.
    """

    probability: float
    less: float
    tie: float
    structure: tuple[float, ...] | None = None

    def index(self, u: float) -> float:
        """The randomised surprise index for a uniform draw ``u`` in [0, 1)."""
        return min(1.0, self.less + u * self.tie)


@runtime_checkable
class SurpriseModel(Protocol):
    """Optional fast path of a transition model: it computes surprise ingredients itself."""

    def surprise_parts(self, state: Hashable, action: int, next_state: Hashable
                       ) -> SurpriseParts:
        """The model's probability of ``next_state``, its ``less``/``tie`` masses and the
        tie structure of the (state, action) distribution (or None)."""
        ...


def tie_classes(p: np.ndarray) -> np.ndarray:
    """The tie class of each probability in ``p``: 0 for the least probable, 1 for the next.

    Sorted probabilities join the current class while within ``TIE_RTOL`` (relative) of
    the class's smallest member, so rounding in a model's arithmetic does not split a class.
    """
    p = np.asarray(p, dtype=float)
    order = np.argsort(p, kind="stable")
    cls = np.empty(p.size, dtype=np.int64)
    k, start = -1, -np.inf
    for i in order.tolist():
        if not abs(p[i] - start) <= TIE_RTOL * max(p[i], start):
            k, start = k + 1, p[i]
        cls[i] = k
    return cls


def tie_structure(probs: np.ndarray) -> tuple[float, ...]:
    """Tie-class masses of a distribution in order of increasing probability.

    Outcomes of probability 0 are left out (they form no interval of [0, 1]).
    """
    p = np.asarray(probs, dtype=float)
    p = p[p > 0.0]
    if p.size == 0:
        return ()
    cls = tie_classes(p)
    return tuple(np.bincount(cls, weights=p).tolist())
