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

The *tie structure* of a distribution is the tuple of its tie-class masses in order of
increasing probability: the lengths of the intervals of [0, 1] that its outcomes' surprise
indices fill (``(0.3, 0.7)`` for a row whose most probable outcome has 0.7 and whose
others tie at 0.1 each). Two rows with the same tie structure give the same partition of
[0, 1]; x_M compares the surprise indices of such rows with each other (see
:mod:`.strata`). The ingredients (:class:`~famsec_core.surprise.SurpriseParts`), the tie
tolerance and the tie structure are the core's (:mod:`famsec_core.surprise`), since a
transition model such as :class:`~famsec_core.TabularTransitionModel` computes them too.

Continuous predictions ``N(mu, sigma)`` and an observed ``x``::

    SI = 2 * (1 - Phi(|x - mu| / sigma))

the probability of a deviation at least as large as the observed one (Uniform(0, 1)
when ``x`` is drawn from the prediction).
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np

from famsec_core.surprise import TIE_RTOL, SurpriseParts, tie_structure

__all__ = ["surprise_parts", "randomised_surprise", "gaussian_surprise"]


def surprise_parts(outcomes: Sequence[Hashable], probs: np.ndarray,
                   observed: Hashable) -> SurpriseParts:
    """Surprise ingredients of ``observed`` under the distribution ``(outcomes, probs)``.

    Repeated outcomes are merged (their probabilities add up); an ``observed`` outcome
    absent from ``outcomes`` has probability 0. The result carries the distribution's
    tie structure.
    """
    merged: dict[Hashable, float] = {}
    for y, q in zip(outcomes, np.asarray(probs, dtype=float).tolist(), strict=True):
        merged[y] = merged.get(y, 0.0) + q
    p = np.fromiter(merged.values(), dtype=float, count=len(merged))
    structure = tie_structure(p)
    px = merged.get(observed, 0.0)
    if px <= 0.0:
        return SurpriseParts(0.0, 0.0, 0.0, structure)
    tied = np.abs(p - px) <= TIE_RTOL * np.maximum(p, px)
    less = float(p[(p < px) & ~tied].sum())
    tie = float(p[tied].sum())
    return SurpriseParts(px, less, tie, structure)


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
    from scipy.special import ndtr

    z = np.abs(np.asarray(observed, float) - np.asarray(mean, float)) / np.asarray(std, float)
    return 2.0 * ndtr(-z)
