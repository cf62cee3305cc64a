"""A particle filter over a hidden state, for tasks without a tabular export.

The filter needs a generative model (:class:`GenerativeModel`): a sampler that moves
particles one step, a test of which moves let the episode go on, and the observation's
log-likelihood per particle. One update of weighted particles ``(x_i, w_i)``, ``n`` of
them, after a step described by ``context`` with observation ``o``:

1. *resample* ``n`` particles by systematic resampling (one ``rng.random()`` ``r``; the
   positions ``(r + i) / n``, ``i = 0 .. n - 1``, through the cumulative weights);
   equal weights resample to the particles themselves;
2. *propagate* each by the model's sampler (its draws from the same ``rng``);
3. *weight* each by ``[the episode goes on] * P(o | x')``.

If every weight is 0 the observation is impossible under the model: the weights fall back
to the continuation test alone (flagged ``OBSERVATION_IMPOSSIBLE``, as the exact filter);
if no particle lets the episode go on, all are kept with equal weights (flagged
``PREDICTION_IMPOSSIBLE``). Given the generator's state the filter is deterministic.

:class:`FactoredGenerativeModel` is the model of a factored tabular task with a sensor
field (the escort): it serves to test the filter against the exact belief.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import attrs
import numpy as np

from ..converters import float64_array
from ..errors import EvidenceError, ParameterError
from ..integers import check_integer
from ..observation_model import SensorObservationModel
from ..tabular import FactoredLayout
from .result import BeliefStatus

__all__ = ["GenerativeModel", "ParticleBelief", "ParticleUpdate", "ParticleFilter",
           "FactoredGenerativeModel", "systematic_resample"]


@runtime_checkable
class GenerativeModel(Protocol):
    """What a particle filter needs of a task's hidden dynamics and observations.

    ``particles`` is an array whose first axis indexes particles; ``context`` is whatever
    the model needs to know about the step (for the escort: ``(u, u_next)``).
    """

    def propagate(self, particles: np.ndarray, context: Any,
                  rng: np.random.Generator) -> np.ndarray:
        """One step of the hidden dynamics for every particle (draws from ``rng``)."""
        ...

    def continues(self, previous: np.ndarray, particles: np.ndarray,
                  context: Any) -> np.ndarray:
        """Boolean per particle: whether its move lets the episode go on."""
        ...

    def log_likelihood(self, particles: np.ndarray, context: Any,
                       observation: Any) -> np.ndarray:
        """``log P(observation | particle)`` per particle (``-inf`` where impossible)."""
        ...


@attrs.frozen(eq=False)
class ParticleBelief:
    """Weighted particles; ``weights`` sum to 1."""

    particles: np.ndarray = attrs.field(converter=np.asarray)
    weights: np.ndarray = attrs.field(converter=float64_array)

    @property
    def n_particles(self) -> int:
        return int(self.weights.shape[0])

    def effective_size(self) -> float:
        """Kish's effective sample size ``1 / sum_i w_i^2``."""
        return float(1.0 / np.square(self.weights).sum())

    def histogram(self, n_nodes: int) -> np.ndarray:
        """The estimate of a discrete belief over ``0 .. n_nodes - 1`` (integer particles)."""
        return np.bincount(np.asarray(self.particles, dtype=np.int64), weights=self.weights,
                           minlength=n_nodes)[:n_nodes]


@attrs.frozen(eq=False)
class ParticleUpdate:
    """A particle update's result: the new belief and how it was reached."""

    belief: ParticleBelief
    status: BeliefStatus = attrs.field(converter=BeliefStatus)

    @property
    def flagged(self) -> bool:
        return self.status is not BeliefStatus.OK


def systematic_resample(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Indices of ``n`` particles drawn by systematic resampling (one ``rng.random()``)."""
    w = np.asarray(weights, dtype=np.float64)
    return _draw(w, w.shape[0], rng)


class ParticleFilter:
    """A bootstrap particle filter of ``n_particles`` over ``model`` (see the module)."""

    def __init__(self, model: GenerativeModel, n_particles: int) -> None:
        if not isinstance(model, GenerativeModel):
            raise ParameterError(f"particle filter: {type(model).__name__} is not a "
                                 "GenerativeModel (propagate, continues, log_likelihood)")
        self.model = model
        self.n_particles = check_integer(n_particles, "n_particles", 1)

    def from_distribution(self, probabilities: Any, rng: np.random.Generator
                          ) -> ParticleBelief:
        """Equal-weight particles over ``0 .. N - 1`` drawn from ``probabilities``
        (systematic, as the resampling step)."""
        p = np.asarray(probabilities, dtype=np.float64)
        if p.ndim != 1 or not np.isfinite(p).all() or (p < 0).any() or p.sum() <= 0:
            raise EvidenceError("particle filter: the initial distribution must be "
                                "non-negative numbers with a positive sum")
        idx = _draw(p, self.n_particles, rng)
        return ParticleBelief(idx, np.full(self.n_particles, 1.0 / self.n_particles))

    def update(self, belief: ParticleBelief, context: Any, observation: Any,
               rng: np.random.Generator) -> ParticleUpdate:
        """Resample, propagate and weight ``belief``'s particles (see the module)."""
        if belief.n_particles != self.n_particles:
            raise EvidenceError(f"particle filter: the belief has {belief.n_particles} "
                                f"particles; the filter runs {self.n_particles}")
        previous = belief.particles[systematic_resample(belief.weights, rng)]
        moved = self.model.propagate(previous, context, rng)
        alive = np.asarray(self.model.continues(previous, moved, context), dtype=bool)
        n = self.n_particles
        if not alive.any():
            return ParticleUpdate(ParticleBelief(moved, np.full(n, 1.0 / n)),
                                  BeliefStatus.PREDICTION_IMPOSSIBLE)
        ll = np.where(alive, self.model.log_likelihood(moved, context, observation), -np.inf)
        top = ll.max()
        if top == -np.inf:
            w = alive / alive.sum()
            return ParticleUpdate(ParticleBelief(moved, w), BeliefStatus.OBSERVATION_IMPOSSIBLE)
        w = np.exp(ll - top)
        return ParticleUpdate(ParticleBelief(moved, w / w.sum()), BeliefStatus.OK)


def _draw(p: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` systematic draws from the discrete distribution ``p``."""
    cdf = np.cumsum(p / p.sum())
    positions = (rng.random() + np.arange(n)) / n
    return np.minimum(np.searchsorted(cdf, positions, side="right"), p.size - 1)


class FactoredGenerativeModel:
    """The :class:`GenerativeModel` of a factored task's hidden part with a sensor field.

    Particles are hidden node indices (int64); ``context`` is ``(u, u_next)``. The hidden
    part moves by one ``random()`` per particle and the inverse CDF over its kernel row
    (the tabular sampling convention); a move ends the episode when it lands on a
    terminal state (with ``swap_to_diagonal``, ``p = u_next``, ``p' = u`` lands on
    ``(u_next, u_next)``).
    """

    def __init__(self, layout: FactoredLayout, sensors: SensorObservationModel) -> None:
        if sensors.n_nodes != layout.n_uncontrolled:
            raise ParameterError(f"generative model: the sensor field covers "
                                 f"{sensors.n_nodes} nodes; the hidden part has "
                                 f"{layout.n_uncontrolled}")
        self.layout, self.sensors = layout, sensors
        ptr = layout.uncontrolled_ptr
        lengths = np.diff(ptr)
        width = int(lengths.max())
        n = layout.n_uncontrolled
        # cdf[p, k]: running sum of row p up to its k-th entry; the last entry and the
        # padding are +inf, so the count of entries <= u is the picked position.
        cdf = np.full((n, width), np.inf)
        nxt = np.zeros((n, width), dtype=np.int64)
        for p in range(n):
            row = np.asarray(layout.uncontrolled_prob[ptr[p]:ptr[p + 1]])
            acc = np.cumsum(row)
            cdf[p, :row.size - 1] = acc[:-1]
            nxt[p, :row.size] = layout.uncontrolled_next[ptr[p]:ptr[p + 1]]
        self._cdf, self._next = cdf, nxt

    def propagate(self, particles: np.ndarray, context: Any,
                  rng: np.random.Generator) -> np.ndarray:
        p = np.asarray(particles, dtype=np.int64)
        u = np.asarray(rng.random(p.shape[0]))
        k = (u[:, None] >= self._cdf[p]).sum(axis=1)
        return self._next[p, k]

    def continues(self, previous: np.ndarray, particles: np.ndarray,
                  context: Any) -> np.ndarray:
        u, u_next = context
        land = np.asarray(particles, dtype=np.int64)
        if self.layout.swap_to_diagonal:
            land = np.where((previous == u_next) & (land == u), u_next, land)
        return ~self.layout.terminal[u_next, land]

    def log_likelihood(self, particles: np.ndarray, context: Any,
                       observation: Any) -> np.ndarray:
        return self.sensors.log_likelihood(observation)[np.asarray(particles, dtype=np.int64)]
