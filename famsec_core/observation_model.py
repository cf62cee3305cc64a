"""A field of binary sensors over a hidden node: the observation model of a tabular task.

Mixed observability (the VIP escort with unattended ground sensors): the controlled part
of a :class:`~famsec_core.tabular.FactoredLayout` (the UGV's node) is observed exactly;
the uncontrolled part (the pursuer's node, an index ``0 .. n_nodes - 1``) is hidden and
sensed by a set ``S`` of sensors, one per node index. After a step into hidden node
``p'``, the sensor at ``s`` reports a detection with probability ``tp`` if ``p' = s`` and
``fp`` otherwise, independently of the other sensors, so the bits ``o`` (in ascending
sensor order) have the likelihood::

    P(o | p') = prod_{s in S} q_s^{o_s} (1 - q_s)^{1 - o_s},   q_s = tp if p' = s else fp

:meth:`SensorObservationModel.sample` draws the bits with one ``rng.random()`` per sensor
in ascending order (detection iff the draw is below that sensor's probability). The
defaults 0.85 / 0.15 are those of the escort's POMDPX setup by Aitken (2016).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import attrs
import numpy as np

from .errors import EvidenceError, ParameterError

__all__ = ["SensorObservationModel", "DEFAULT_TRUE_POSITIVE", "DEFAULT_FALSE_POSITIVE"]

#: Probability that a sensor detects the hidden part on its own node (Aitken 2016).
DEFAULT_TRUE_POSITIVE = 0.85
#: Probability that a sensor reports a detection when the hidden part is elsewhere.
DEFAULT_FALSE_POSITIVE = 0.15


def _sensor_tuple(values: Iterable[Any]) -> tuple[int, ...]:
    out = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise ParameterError(f"sensor node index {v!r} ({type(v).__name__}) is not an "
                                 "integer; expected node indices 0 .. n_nodes - 1")
        out.append(int(v))
    return tuple(sorted(out))


def _probability(name: str) -> Any:
    def check(_: Any, __: Any, value: Any) -> None:
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value) or not 0.0 <= value <= 1.0:
            raise ParameterError(f"sensor {name} {value!r} is not a probability; expected a "
                                 "number in [0, 1]")
    return check


@attrs.frozen
class SensorObservationModel:
    """Binary sensors on ``sensors`` (node indices, kept ascending) over ``n_nodes``.

    ``tp`` and ``fp`` are the detection probabilities with the hidden part on and off a
    sensor's node. ``tp < fp`` (a sensor that fires more often when the hidden part is
    elsewhere) is refused unless ``allow_inverted``. Bits are ``uint8`` arrays of
    ``n_sensors`` zeros and ones in ascending sensor order.
    """

    n_nodes: int
    sensors: tuple[int, ...] = attrs.field(converter=_sensor_tuple)
    tp: float = attrs.field(default=DEFAULT_TRUE_POSITIVE, validator=_probability("tp"))
    fp: float = attrs.field(default=DEFAULT_FALSE_POSITIVE, validator=_probability("fp"))
    allow_inverted: bool = False
    _index: np.ndarray = attrs.field(init=False, eq=False, repr=False)

    def __attrs_post_init__(self) -> None:
        n = self.n_nodes
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ParameterError(f"sensor field: n_nodes {n!r} is not a positive integer")
        for s in self.sensors:
            if not 0 <= s < n:
                raise ParameterError(f"sensor node index {s} is outside the network; "
                                     f"expected node indices in [0, {n - 1}]")
        if len(set(self.sensors)) != len(self.sensors):
            dup = next(s for s in self.sensors if self.sensors.count(s) > 1)
            raise ParameterError(f"sensor node index {dup} is listed twice; expected each "
                                 "node at most once")
        if self.tp < self.fp and not self.allow_inverted:
            raise ParameterError(f"sensor tp {self.tp!r} is below fp {self.fp!r} (a sensor "
                                 "that fires more often when the target is elsewhere); "
                                 "expected tp >= fp, or allow_inverted")
        index = np.array(self.sensors, dtype=np.int64)
        index.setflags(write=False)
        object.__setattr__(self, "_index", index)

    @property
    def n_sensors(self) -> int:
        return len(self.sensors)

    @property
    def sensor_index(self) -> np.ndarray:
        """The sensors' node indices as a read-only int64 array (ascending)."""
        return self._index

    def detection_probabilities(self, node: int) -> np.ndarray:
        """Each sensor's probability of a detection with the hidden part at ``node``."""
        return np.where(self._index == int(node), self.tp, self.fp)

    def check_bits(self, bits: Any) -> np.ndarray:
        """``bits`` as a ``uint8`` array; EvidenceError unless ``n_sensors`` zeros/ones."""
        arr = np.asarray(bits)
        if arr.shape == (self.n_sensors,):
            out = arr.astype(np.uint8)
            if arr.dtype == np.uint8 and not (out > 1).any():
                return out
            if (out <= 1).all() and np.array_equal(out, arr):
                return out
        raise EvidenceError(f"sensor bits {arr.tolist()!r} are not {self.n_sensors} zeros "
                            "and ones (one per sensor, ascending node order)")

    def likelihood(self, bits: Any) -> np.ndarray:
        """``P(bits | p')`` for every node ``p'``: the product over the sensors."""
        o = self.check_bits(bits).astype(bool)
        q = np.full((self.n_nodes, self.n_sensors), self.fp)
        q[self._index, np.arange(self.n_sensors)] = self.tp
        return np.prod(np.where(o[None, :], q, 1.0 - q), axis=1)

    def log_likelihood(self, bits: Any) -> np.ndarray:
        """``log P(bits | p')`` for every node (``-inf`` where impossible), without the
        underflow of :meth:`likelihood`'s product on large sensor fields.

        The exact belief's compiled update has its own twin of this formula
        (:func:`famsec_core.beliefs.exact_numba.sensor_log_likelihood_kernel`): numpy sums
        the sensors' logs pairwise, the kernel left to right, so with nine or more sensors
        they can differ in the last bit, and each keeps the numbers its callers' seeds
        produced. ``tests/test_beliefs_exact.py::
        test_the_compiled_log_likelihood_agrees_with_the_model`` checks they agree.
        """
        o = self.check_bits(bits).astype(bool)
        with np.errstate(divide="ignore"):
            off = np.log(np.where(o, self.fp, 1.0 - self.fp))  # sensor s, hidden part elsewhere
            on = np.log(np.where(o, self.tp, 1.0 - self.tp))   # hidden part at sensor s
        impossible = np.isneginf(off)
        base = float(off[~impossible].sum())
        out = np.full(self.n_nodes, -np.inf if impossible.any() else base)
        others = impossible.sum() - impossible  # impossible sensors besides this one
        at = np.where(others > 0, -np.inf, base - np.where(impossible, 0.0, off) + on)
        out[self._index] = at
        return out

    def sample(self, node: int, rng: np.random.Generator) -> np.ndarray:
        """The bits with the hidden part at ``node``: one ``rng.random()`` per sensor in
        ascending order, a detection iff the draw is below its probability."""
        u = rng.random(self.n_sensors)
        return (u < self.detection_probabilities(node)).astype(np.uint8)
