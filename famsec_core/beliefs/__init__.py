"""Beliefs over a hidden state: the exact discrete filter and a particle filter.

- :class:`ExactBeliefFilter` (:mod:`.exact`): the exact belief over the hidden part of a
  factored tabular task with a sensor field, compiled (numba) with a numpy reference;
- :class:`ParticleFilter` (:mod:`.particle`): a bootstrap particle filter with systematic
  resampling over any :class:`GenerativeModel`;
- :class:`BeliefUpdate` and :class:`BeliefStatus` (:mod:`.result`): what an update
  returns, and whether it fell back.

Importing this package does not import numba; the first compiled update does.
"""

from __future__ import annotations

from .exact import ExactBeliefFilter
from .particle import (
    FactoredGenerativeModel,
    GenerativeModel,
    ParticleBelief,
    ParticleFilter,
    ParticleUpdate,
    systematic_resample,
)
from .result import BeliefStatus, BeliefUpdate

__all__ = ["ExactBeliefFilter", "BeliefStatus", "BeliefUpdate", "GenerativeModel",
           "ParticleBelief", "ParticleUpdate", "ParticleFilter", "FactoredGenerativeModel",
           "systematic_resample"]
