"""Example observation evidence (:class:`~famsec_core.ObservationEvidence`) on a small
sensor task that knows no plugin, for the kit's examples and strategies.

The task: a controlled part on three nodes ``0 - 1 - 2`` (action 0 stays; action 1 moves
one node right with probability 0.9, else stays; node 2 ends the episode) and a hidden
part on four nodes in a ring (it stays with probability 0.5 and steps to either
neighbour with 0.25 each); sensors sit on hidden nodes of the caller's choice.
:func:`observed` draws episodes of it with random actions and a world's sensors, and
:func:`observation_cases` gives the named cases.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..evidence import ObservationEvidence
from ..observation_model import SensorObservationModel
from ..observed_episodes import ObservedEpisode, ObservedEpisodes
from ..tabular import FactoredLayout

__all__ = ["chain_layout", "observed", "observation_evidence_of", "observation_cases"]

N_HIDDEN = 4


def chain_layout() -> FactoredLayout:
    """The small sensor task's layout (see the module docstring)."""
    c_ptr, c_next, c_prob = [0], [], []
    for u in range(3):
        for a in range(2):
            if a == 0 or u == 2:
                c_next += [u]
                c_prob += [1.0]
            else:
                c_next += [u + 1, u]
                c_prob += [0.9, 0.1]
            c_ptr.append(len(c_next))
    h_ptr, h_next, h_prob = [0], [], []
    for p in range(N_HIDDEN):
        h_next += [p, (p + 1) % N_HIDDEN, (p - 1) % N_HIDDEN]
        h_prob += [0.5, 0.25, 0.25]
        h_ptr.append(len(h_next))
    terminal = np.zeros((3, N_HIDDEN), dtype=bool)
    terminal[2, :] = True
    return FactoredLayout(2, c_ptr, c_next, c_prob, h_ptr, h_next, h_prob,
                          np.zeros((3, N_HIDDEN)), terminal)


def observed(layout: FactoredLayout, world: SensorObservationModel, steps: int,
             rng: np.random.Generator, max_length: int = 12) -> ObservedEpisodes:
    """Episodes with at least ``steps`` observed steps in all: random actions, the hidden
    part from a uniform start, the world's sensor bits after each step that goes on."""
    episodes, seen = [], 0
    while seen < steps:
        u, p = 0, int(rng.integers(N_HIDDEN))
        acts, us, rows, ended = [], [u], [], False
        for _ in range(max_length):
            a = int(rng.integers(layout.n_actions))
            r = u * layout.n_actions + a
            lo, hi = layout.controlled_ptr[r], layout.controlled_ptr[r + 1]
            u = int(rng.choice(layout.controlled_next[lo:hi],
                               p=layout.controlled_prob[lo:hi]))
            lo, hi = layout.uncontrolled_ptr[p], layout.uncontrolled_ptr[p + 1]
            p = int(rng.choice(layout.uncontrolled_next[lo:hi],
                               p=layout.uncontrolled_prob[lo:hi]))
            acts.append(a)
            us.append(u)
            if layout.terminal[u, p]:
                ended = True
                break
            rows.append(world.sample(p, rng))
        episodes.append(ObservedEpisode(acts, us, np.array(rows, np.uint8).reshape(
            len(rows), world.n_sensors), ended))
        seen += len(rows)
    return ObservedEpisodes(episodes, source="example episodes")


def observation_evidence_of(sensors: Sequence[int], tp: float, fp: float, world_tp: float,
                            world_fp: float, steps: int, seed: int) -> ObservationEvidence:
    """Evidence of ``steps`` observed steps with the world's sensors against the model's
    (a uniform prior over the hidden part)."""
    layout = chain_layout()
    rng = np.random.default_rng(seed)
    world = SensorObservationModel(N_HIDDEN, sensors, world_tp, world_fp, allow_inverted=True)
    model = SensorObservationModel(N_HIDDEN, sensors, tp, fp, allow_inverted=True)
    return ObservationEvidence(observed(layout, world, steps, rng), layout, model,
                               np.full(N_HIDDEN, 1.0 / N_HIDDEN))


def observation_cases(rng: np.random.Generator) -> list[tuple[str, ObservationEvidence]]:
    """Named cases: drawn from the model, from sensors of another tp and fp, an exact
    model refuted by a false alarm, and a window shorter than the default minimum."""
    seed = int(rng.integers(2**31))
    return [
        ("drawn from the model", observation_evidence_of((0, 2), 0.8, 0.2, 0.8, 0.2, 80,
                                                         seed)),
        ("sensors of another tp and fp",
         observation_evidence_of((0, 2), 0.8, 0.2, 0.4, 0.5, 80, seed)),
        ("an exact model and noisy sensors",
         observation_evidence_of((1,), 1.0, 0.0, 0.8, 0.2, 30, seed)),
        ("a few steps", observation_evidence_of((0, 1, 3), 0.8, 0.2, 0.8, 0.2, 3, seed)),
    ]
