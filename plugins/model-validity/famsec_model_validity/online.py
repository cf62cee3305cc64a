"""Online x_M: monitors that score observations as they arrive over a sliding window.

A monitor keeps the surprise indices of the last ``window`` observations and gives the
current x_M on demand. It draws the tie randomisation from the same stream as the
fixed-window factor, so after any sequence of observations ``monitor.result()`` equals
``factor.assess(evidence_of_all_observations)`` with the same ``window`` and ``seed``.
An observation that cannot be scored raises before the monitor changes.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Hashable, Iterable
from typing import Any

import numpy as np

from famsec_core import EvidenceError, FactorResult, SurpriseParts, Transition, TransitionModel

from .factor import (
    GaussianSurpriseFactor,
    SurpriseIndexFactor,
    score_transitions,
    transitions_result,
    window_result,
)
from .surprise import gaussian_surprise

__all__ = ["TransitionMonitor", "GaussianMonitor"]


class _Monitor:
    factor_class: type[SurpriseIndexFactor] | type[GaussianSurpriseFactor]

    def __init__(self, window: int, params: dict[str, Any]) -> None:
        self.factor = self.factor_class(window=window, **params)
        self.window = int(self.factor.options["window"])
        self._si: deque[float] = deque(maxlen=self.window)
        self.count = 0

    def __len__(self) -> int:
        """Observations currently in the window."""
        return len(self._si)

    @property
    def surprise(self) -> np.ndarray:
        """The surprise indices in the window, oldest first."""
        return np.array(self._si, dtype=float)


class TransitionMonitor(_Monitor):
    """Online ``surprise-index`` x_M over the last ``window`` transitions of ``model``.

    Other keyword parameters are those of :class:`SurpriseIndexFactor`.
    """

    factor_class = SurpriseIndexFactor

    def __init__(self, model: TransitionModel, *, window: int = 500, **params: Any) -> None:
        super().__init__(window, params)
        self.model = model
        self._rng = np.random.default_rng(self.factor.options["seed"])
        self._parts: deque[SurpriseParts] = deque(maxlen=self.window)
        self._u: deque[float] = deque(maxlen=self.window)

    def observe(self, state: Hashable, action: int, next_state: Hashable) -> float:
        """Score one transition, add it to the window and return its surprise index."""
        (parts,) = score_transitions(self.model, [Transition(state, action, next_state)],
                                     self.count)
        u = float(self._rng.random())
        si = min(1.0, parts.less + u * parts.tie)
        self._si.append(si)
        self._parts.append(parts)
        self._u.append(u)
        self.count += 1
        return si

    def extend(self, transitions: Iterable[Transition]) -> None:
        """Observe several transitions in order."""
        for t in transitions:
            self.observe(t.state, t.action, t.next_state)

    def result(self) -> FactorResult:
        """x_M of the current window (EvidenceError while it is empty)."""
        if not self._si:
            raise EvidenceError("the observation window is empty; at least one transition "
                                "is needed")
        return transitions_result(self.factor.name, self.factor.options, list(self._parts),
                                  np.array(self._u), self.count)


class GaussianMonitor(_Monitor):
    """Online ``gaussian-surprise-index`` x_M over the last ``window`` observations."""

    factor_class = GaussianSurpriseFactor

    def __init__(self, *, window: int = 500, **params: Any) -> None:
        super().__init__(window, params)

    def observe(self, observed: float, mean: float, std: float) -> float:
        """Score one observation against N(mean, std) and return its surprise index."""
        values = (float(observed), float(mean), float(std))
        if not all(math.isfinite(v) for v in values):
            raise EvidenceError(f"observation {self.count}: observed {observed!r}, mean "
                                f"{mean!r} and std {std!r} must be finite numbers")
        if values[2] <= 0:
            raise EvidenceError(f"observation {self.count}: predicted std {std!r} must be > 0")
        si = float(gaussian_surprise(np.array(values[0]), np.array(values[1]),
                                     np.array(values[2])))
        self._si.append(si)
        self.count += 1
        return si

    def result(self) -> FactorResult:
        """x_M of the current window (EvidenceError while it is empty)."""
        if not self._si:
            raise EvidenceError("the observation window is empty")
        return window_result(self.factor.name, self.factor.options, self.surprise,
                             total=self.count, extra={"evidence": "gaussian predictions"})
