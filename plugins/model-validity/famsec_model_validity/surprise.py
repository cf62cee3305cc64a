"""Surprise indices: how unexpected one observation is under the agent's model.

Discrete outcomes (a next-state distribution ``P`` over outcomes ``y`` with
probabilities ``p(y)``), for an observed outcome ``x``::

    less(x)  = P(p(X) < p(x))     total probability of the outcomes less probable than x
    tie(x)   = P(p(X) = p(x))     total probability of x's tie class (x included)
    SI(x, U) = less(x) + U * tie(x),    U ~ Uniform(0, 1) drawn independently

``SI`` is the randomised probability integral transform of ``p(X)``: if ``x`` is drawn
from ``P`` it is exactly Uniform(0, 1), whatever the shape of ``P`` and however many
ties it has. Small values mean "an outcome the model thought unlikely". An outcome the
model gives probability 0 has ``less = tie = 0`` and ``SI = 0`` exactly (no draw can
lift it). Probabilities within a relative tolerance ``TIE_RTOL`` of ``p(x)`` count as
ties, so rounding in a model's arithmetic does not split a tie class.

Continuous predictions ``N(mu, sigma)`` and an observed ``x``::

    SI = 2 * (1 - Phi(|x - mu| / sigma))

the probability of a deviation at least as large as the observed one (Uniform(0, 1)
when ``x`` is drawn from the prediction).
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import attrs
import numpy as np
from scipy.special import ndtr

__all__ = ["TIE_RTOL", "SurpriseParts", "surprise_parts", "randomised_surprise",
           "gaussian_surprise"]

#: Two outcome probabilities ``a`` and ``b`` tie when ``|a - b| <= TIE_RTOL * max(a, b)``.
TIE_RTOL = 1e-9


@attrs.frozen
class SurpriseParts:
    """The ingredients of one observation's randomised surprise index.

    ``probability`` is the model's probability of the observed outcome, ``less`` the
    total probability of strictly less probable outcomes and ``tie`` the total
    probability of its tie class (``0 <= less``, ``less + tie <= 1``).
    """

    probability: float
    less: float
    tie: float

    def index(self, u: float) -> float:
        """The randomised surprise index for a uniform draw ``u`` in [0, 1)."""
        return min(1.0, self.less + u * self.tie)


def surprise_parts(outcomes: Sequence[Hashable], probs: np.ndarray,
                   observed: Hashable) -> SurpriseParts:
    """Surprise ingredients of ``observed`` under the distribution ``(outcomes, probs)``.

    Repeated outcomes are merged (their probabilities add up); an ``observed`` outcome
    absent from ``outcomes`` has probability 0.
    """
    merged: dict[Hashable, float] = {}
    for y, q in zip(outcomes, np.asarray(probs, dtype=float).tolist(), strict=True):
        merged[y] = merged.get(y, 0.0) + q
    p = np.fromiter(merged.values(), dtype=float, count=len(merged))
    px = merged.get(observed, 0.0)
    if px <= 0.0:
        return SurpriseParts(0.0, 0.0, 0.0)
    tied = np.abs(p - px) <= TIE_RTOL * np.maximum(p, px)
    less = float(p[(p < px) & ~tied].sum())
    tie = float(p[tied].sum())
    return SurpriseParts(px, less, tie)


def randomised_surprise(parts: Sequence[SurpriseParts], rng: np.random.Generator
                        ) -> np.ndarray:
    """One randomised surprise index per observation, one ``rng.random()`` draw each.

    A draw is taken for every observation (also those with probability 0), so the
    index of observation ``i`` depends only on the seed and ``i``.
    """
    u = rng.random(len(parts))
    less = np.fromiter((q.less for q in parts), dtype=float, count=len(parts))
    tie = np.fromiter((q.tie for q in parts), dtype=float, count=len(parts))
    return np.minimum(1.0, less + u * tie)


def gaussian_surprise(observed: np.ndarray, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """``2 (1 - Phi(|x - mu| / sigma))`` elementwise (computed as ``2 Phi(-|z|)``)."""
    z = np.abs(np.asarray(observed, float) - np.asarray(mean, float)) / np.asarray(std, float)
    return 2.0 * ndtr(-z)
