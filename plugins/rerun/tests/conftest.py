"""Synthetic traces built from famsec_core values: a small road network and two episodes."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator

import attrs
import pytest

from famsec_core.values import EpisodeRecord, RewardDistribution

NODES = [1, 2, 3, 4, 5]
EDGES = [(1, 2), (2, 3), (3, 5), (2, 4), (4, 5), (2, 1)]  # (2, 1) repeats (1, 2)
POSITIONS = {1: (0.0, 0.0), 2: (1.0, 0.0), 3: (2.0, 0.5), 4: (1.0, -1.0), 5: (3.0, 0.0)}
EXIT = 5


def vip_agents(state: tuple[int, int]) -> dict[str, int]:
    """The VIP escort's state (u, p) as agent -> node."""
    return {"ugv": state[0], "pursuer": state[1]}


def _discounted(rewards: tuple[float, ...], d: float = 0.9) -> float:
    return sum(r * d**t for t, r in enumerate(rewards))


def make_episode(index: int, states: tuple[tuple[int, int], ...], outcome: str,
                 rewards: tuple[float, ...], q_rows: list[list[float]],
                 n_rows: list[list[int]], visits_key: str = "n") -> EpisodeRecord:
    return EpisodeRecord(
        index=index, reward=float(sum(rewards)), discounted_return=_discounted(rewards),
        steps=len(rewards), outcome=outcome, states=states,
        actions=tuple(int(max(range(len(q)), key=q.__getitem__)) for q in q_rows),
        rewards=rewards,
        decisions=tuple({"q": q, visits_key: n, "simulations": sum(n)}
                        for q, n in zip(q_rows, n_rows, strict=True)))


@attrs.frozen
class Network:
    nodes: list[int]
    edges: list[tuple[int, int]]
    positions: dict[int, tuple[float, float]]
    exit: int


@pytest.fixture
def network() -> Network:
    return Network(NODES, EDGES, POSITIONS, EXIT)


@pytest.fixture
def agents_of() -> object:
    return vip_agents


@pytest.fixture
def episode_exit() -> EpisodeRecord:
    """UGV 1 -> 2 -> 3 -> 5 (exit) while the pursuer wanders 4 -> 4 -> 2 -> 2."""
    return make_episode(
        0, ((1, 4), (2, 4), (3, 2), (5, 2)), "exit", (-200.0, -200.0, 2000.0),
        [[10.0, -5.0, 0.0], [3.0, 7.5, -1.0], [-math.inf, 12.0, 4.0]],
        [[60, 20, 20], [30, 50, 20], [0, 80, 20]])


@pytest.fixture
def episode_caught() -> EpisodeRecord:
    """UGV 1 -> 2, pursuer 4 -> 2: caught on the first move (visits under "visits")."""
    return make_episode(1, ((1, 4), (2, 2)), "caught", (-2000.0,),
                        [[-1.0, -3.0, 0.5]], [[40, 10, 50]], visits_key="visits")


@pytest.fixture
def distribution() -> RewardDistribution:
    return RewardDistribution.from_samples(
        [1600.0, 1800.0, 1800.0, -2000.0, 1400.0, -2200.0, 1800.0, 1200.0, -20000.0])


@pytest.fixture(autouse=True)
def _rerun_warnings_fail() -> Iterator[None]:
    """rerun drops data it rejects with only a warning: make that a test failure."""
    from rerun.error_utils import RerunWarning

    with warnings.catch_warnings():
        warnings.simplefilter("error", RerunWarning)
        yield
