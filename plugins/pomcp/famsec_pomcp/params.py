"""The POMCP solver's declared parameters."""

from __future__ import annotations

from famsec_core import Param, ParamSpec

__all__ = ["PARAMS"]

#: The POMCP solver's declared parameters.
PARAMS = ParamSpec((
    Param("depth", int, 10, "search depth: tree levels plus rollout steps per simulation",
          low=1, high=10_000),
    Param("iterations", int, 100, "simulations per decision (the tree grows by up to one "
          "history node each)", low=1, high=10_000_000),
    Param("exploration", float, 1.0, "UCB1 exploration constant c (0 = greedy in Q once "
          "every action is tried)", low=0.0),
    Param("particles", int, 1000, "particles of the belief on a partially observed task "
          "without a tabular observation model (refreshed by rejection)", low=1,
          high=10_000_000),
    Param("backend", str, "auto", "where the search runs: compiled for tasks with a tabular "
          "export and a known observation model, else Python ('auto'); results are "
          "identical, only speed differs", choices=("auto", "compiled", "python")),
))
