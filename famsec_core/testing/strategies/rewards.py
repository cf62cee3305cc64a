"""Hypothesis strategies for reward samples and distributions.

Samples come in shapes that break naive formulas: normal, heavy-tailed (Student t with
one or two degrees of freedom), a few tied values, a constant, two separated modes, and
short raw lists that shrink well; each at a scale from ``1e-9`` to ``1e9`` around an
offset, so huge and tiny rewards are both covered. Every sample is finite.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from hypothesis import strategies as st

from ...values import EpisodeRecord, RewardDistribution

__all__ = ["SAMPLE_SHAPES", "SCALES", "reward_samples", "reward_distributions"]

#: The shapes :func:`reward_samples` draws.
SAMPLE_SHAPES = ("normal", "heavy-tailed", "ties", "constant", "bimodal", "raw")
#: The scales rewards are drawn at.
SCALES = (1e-9, 1e-3, 1.0, 1e3, 1e9)


def _shaped(shape: str, n: int, rng: np.random.Generator) -> np.ndarray:
    if shape == "normal":
        return rng.normal(0.0, 1.0, n)
    if shape == "heavy-tailed":
        return np.clip(rng.standard_t(int(rng.integers(1, 3)), n), -1e6, 1e6)
    if shape == "ties":
        return rng.choice(rng.integers(-3, 4, int(rng.integers(1, 4))).astype(float), n)
    if shape == "constant":
        return np.full(n, float(rng.integers(-3, 4)))
    return np.where(rng.random(n) < rng.uniform(0.1, 0.9), 1.0, -1.0) + rng.normal(0, 0.05, n)


@st.composite
def reward_samples(draw: st.DrawFn, *, min_size: int = 1, max_size: int = 200,
                   shapes: Sequence[str] = SAMPLE_SHAPES, scales: Sequence[float] = SCALES
                   ) -> np.ndarray:
    """A 1-d array of finite rewards (see the module docstring for the shapes)."""
    shape = draw(st.sampled_from(list(shapes)))
    scale = draw(st.sampled_from(list(scales)))
    if shape == "raw":
        values = draw(st.lists(st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False),
                               min_size=min_size, max_size=min(max_size, 12)))
        return np.asarray(values, dtype=float) * scale
    n = draw(st.integers(min_size, max_size))
    seed = draw(st.integers(0, 2**32 - 1))
    offset = draw(st.sampled_from([0.0, 1.0, -5.0, 100.0]))
    return (offset + _shaped(shape, n, np.random.default_rng(seed))) * scale


@st.composite
def reward_distributions(draw: st.DrawFn, *, min_size: int = 1, max_size: int = 200,
                         labels: Sequence[str] | None = None,
                         shapes: Sequence[str] = SAMPLE_SHAPES,
                         scales: Sequence[float] = SCALES) -> RewardDistribution:
    """A RewardDistribution of :func:`reward_samples`.

    With ``labels``, every sample also has an :class:`EpisodeRecord` whose outcome is one
    of ``labels`` (each episode's drawn from label weights of their own, so some
    distributions lack a label), as a simulated distribution has.
    """
    samples = draw(reward_samples(min_size=min_size, max_size=max_size, shapes=shapes,
                                  scales=scales))
    if not labels:
        return RewardDistribution.from_samples(samples)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    weights = rng.dirichlet(np.full(len(labels), draw(st.sampled_from([0.2, 1.0, 10.0]))))
    picks = [str(labels[i]) for i in rng.choice(len(labels), size=samples.size, p=weights)]
    episodes = [EpisodeRecord(i, float(r), float(r), 1, o)
                for i, (r, o) in enumerate(zip(samples, picks, strict=True))]
    return RewardDistribution.from_samples(samples, episodes=episodes)
