"""Shared, module-independent fixtures: small solvers, a filled history, a tiny surrogate."""

from __future__ import annotations

from pathlib import Path

import pytest

import famsec_core as fc
from famsec_core import HistoryStore
from famsec_core.datasets import build_dataset
from famsec_core.engine import simulate

#: Reads as the 'cautious' profile (rwd_exit 2000, rwd_caught -10000, rwd_sense -20).
COMMAND = "Get the VIP out, but no risks: being caught would be a disaster"
CAUTIOUS = {"rwd_exit": 2000.0, "rwd_caught": -10000.0, "rwd_sense": -20.0}


def small_mcts() -> fc.Solver:
    return fc.create("solver", "mcts", depth=3, iterations=60, exploration=1000.0)


@pytest.fixture
def command() -> str:
    return COMMAND


@pytest.fixture
def candidate() -> fc.Solver:
    """A small MCTS (the candidate), cheap enough for many runs."""
    return small_mcts()


@pytest.fixture
def trusted() -> fc.Solver:
    return fc.create("solver", "value-iteration")


@pytest.fixture(scope="session")
def profile() -> dict:
    spec = dict(fc.create("interpreter", "vip-escort-profiles").interpret(COMMAND).task_spec)
    assert spec == CAUTIOUS
    return spec


@pytest.fixture(scope="session")
def history_file(tmp_path_factory: pytest.TempPathFactory, profile: dict) -> Path:
    """Earlier runs of small_mcts() near p_trans = 0.8, recorded through the engine's sink."""
    path = tmp_path_factory.mktemp("history") / "past.db"
    store = HistoryStore(path)
    for i, p in enumerate((0.75, 0.8, 0.85)):
        task = fc.create("task", "vip-escort", p_trans=p, **profile)
        simulate(task, small_mcts(), episodes=20, seed=50 + i, workers=1, progress=False,
                 sink=store)
    store.close()
    return path


@pytest.fixture(scope="session")
def surrogate_file(tmp_path_factory: pytest.TempPathFactory, profile: dict) -> Path:
    """A GP of value iteration's (mean, std) over p_trans in [0.6, 0.95], cautious rewards."""
    ds = build_dataset("vip-escort", "value-iteration", ["p_trans=0.6:0.95"], points=6,
                       episodes=20, seed=3, task_params=profile, workers=1)
    path = tmp_path_factory.mktemp("surrogate") / "vi-gp.json"
    ds.fit(fc.create("surrogate", "gp", n_restarts=0)).save(str(path))
    return path
