"""A dense observation model of a tabular task whose state is hidden: ``O[a, s', o]``.

For a task whose whole state is hidden (Tiger) the agent observes one of ``n_observations``
symbols after each step that does not end the episode, with a probability that depends
on the action taken and on the state it led to::

    P(o | a, s') = O[a, s', o],   sum over o of O[a, s', o] = 1

Sampling convention (the tabular one, :func:`famsec_core.tabular.sample_row`): one
``rng.random()`` ``u`` and the inverse CDF over ``o`` in ascending order -- the first ``o``
whose running sum ``O[a, s', 0] + ... + O[a, s', o]`` (summed left to right from 0.0)
exceeds ``u``, rounding slack on the last. :meth:`TabularObservationModel.cdf` holds those
running sums for compiled samplers, which pick the same ``o`` for every ``u``.

Observation values: ``labels[o]`` is the task's observation for index ``o`` (what
``Task.observe`` returns); :meth:`TabularObservationModel.index` maps a value back.

A task exports its model as its tabular export's ``observation_model``
(:class:`~famsec_core.tabular.TabularMDP`), or, without a tabular export, through a method
``tabular_observations()`` returning this class; :func:`tabular_observations_of` finds
either, so a solver needs no import of the task's plugin.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable
from typing import Any

import attrs
import numpy as np

from .errors import EvidenceError
from .tabular import sample_row

__all__ = ["TabularObservationModel", "tabular_observations_of"]

#: How far a row of ``O`` may sum from 1.
ROW_TOLERANCE = 1e-9


def _probabilities(values: Any) -> np.ndarray:
    arr = np.array(values, dtype=np.float64)
    arr.setflags(write=False)
    return arr


def _labels(values: Iterable[Hashable]) -> tuple[Hashable, ...]:
    return tuple(values)


@attrs.frozen(eq=False)
class TabularObservationModel:
    """``probabilities[a, s', o]`` = P(o | a, s'), dense; ``labels[o]`` the observations.

    Construction checks the shape (3-d, one label per ``o``, distinct labels) and that every
    row is a distribution (finite, >= 0, summing to 1 within 1e-9).
    """

    probabilities: np.ndarray = attrs.field(converter=_probabilities)
    labels: tuple[Hashable, ...] = attrs.field(converter=_labels)
    _cdf: np.ndarray = attrs.field(init=False, repr=False)
    _index: dict[Hashable, int] = attrs.field(init=False, repr=False)

    def __attrs_post_init__(self) -> None:
        o = self.probabilities
        if o.ndim != 3 or 0 in o.shape:
            raise EvidenceError(f"observation model: probabilities of shape {o.shape}; "
                                "expected a non-empty (n_actions, n_states, n_observations)")
        if len(self.labels) != o.shape[2]:
            raise EvidenceError(f"observation model: {len(self.labels)} labels for "
                                f"{o.shape[2]} observations; expected one label each")
        if len(set(self.labels)) != len(self.labels):
            raise EvidenceError(f"observation model: labels {self.labels!r} repeat; "
                                "expected distinct observations")
        if not np.isfinite(o).all() or (o < 0).any():
            raise EvidenceError("observation model: probabilities must be finite and >= 0")
        sums = o.sum(axis=2)
        bad = np.argwhere(np.abs(sums - 1.0) > ROW_TOLERANCE)
        if bad.size:
            a, s = (int(x) for x in bad[0])
            raise EvidenceError(f"observation model: the row (action {a}, state {s}) sums "
                                f"to {sums[a, s]:.12g}; every row must sum to 1")
        cdf = np.empty_like(o)
        for a in range(o.shape[0]):
            for s in range(o.shape[1]):
                acc = 0.0
                for k in range(o.shape[2]):
                    acc += float(o[a, s, k])
                    cdf[a, s, k] = acc
        cdf.setflags(write=False)
        object.__setattr__(self, "_cdf", cdf)
        object.__setattr__(self, "_index", {v: i for i, v in enumerate(self.labels)})

    @property
    def n_actions(self) -> int:
        return int(self.probabilities.shape[0])

    @property
    def n_states(self) -> int:
        return int(self.probabilities.shape[1])

    @property
    def n_observations(self) -> int:
        return int(self.probabilities.shape[2])

    @property
    def cdf(self) -> np.ndarray:
        """Running sums over ``o`` of every row, left to right from 0.0 (read-only)."""
        return self._cdf

    def index(self, observation: Hashable) -> int:
        """The index of an observation value; EvidenceError for a value not in ``labels``."""
        try:
            return self._index[observation]
        except (KeyError, TypeError):
            raise EvidenceError(f"observation {observation!r} is not one of the model's "
                                f"{list(self.labels)!r}") from None

    def label(self, index: int) -> Hashable:
        """The observation value of index ``index``."""
        return self.labels[index]

    def likelihood(self, action: int, observation: int) -> np.ndarray:
        """``P(o | a, s')`` for every state ``s'`` (``observation`` an index)."""
        return np.asarray(self.probabilities[action, :, observation])

    def sample(self, action: int, next_state: int, rng: np.random.Generator) -> int:
        """An observation index: one ``rng.random()``, inverse CDF over ``o`` ascending."""
        return sample_row(self.probabilities[action, next_state].tolist(), rng.random())

    def check_against(self, n_states: int, n_actions: int) -> None:
        """EvidenceError unless the model covers ``n_states`` states and ``n_actions``
        actions (those of the task's tabular export)."""
        if (self.n_actions, self.n_states) != (n_actions, n_states):
            raise EvidenceError(f"observation model covers {self.n_actions} actions and "
                                f"{self.n_states} states; the export has {n_actions} and "
                                f"{n_states}")


def tabular_observations_of(task: Any) -> TabularObservationModel | None:
    """The task's :class:`TabularObservationModel`: its tabular export's
    ``observation_model`` when that is one, else what its ``tabular_observations()``
    method returns; None when it has neither (or the method returns None)."""
    tabular = getattr(task, "tabular", None)
    if tabular is not None:
        from . import contracts

        with contracts.calling(task, "tabular()"):
            mdp = tabular()
        exported = getattr(mdp, "observation_model", None)
        if isinstance(exported, TabularObservationModel):
            return exported
    method = getattr(task, "tabular_observations", None)
    if method is None:
        return None
    from . import contracts

    with contracts.calling(task, "tabular_observations()"):
        model = method()
    if model is not None and not isinstance(model, TabularObservationModel):
        raise contracts.broken(task, f"tabular_observations() returned "
                               f"{type(model).__name__}; expected a TabularObservationModel")
    return model
