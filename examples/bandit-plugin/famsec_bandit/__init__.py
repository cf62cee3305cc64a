"""An example third-party famsec plugin: a k-armed Bernoulli bandit and an epsilon-greedy solver.

It is the proof that outsiders can plug in: an ordinary package with an entry point in
the ``famsec`` group (see ``pyproject.toml``) whose module, :mod:`famsec_bandit.plugin`,
registers a task and a solver. Once installed, ``famsec plugins`` lists them and
``famsec_core.create("task", "bandit")`` builds one.
"""

from __future__ import annotations

from .solver import EpsilonGreedyPolicy, EpsilonGreedySolver
from .task import BanditTask

__all__ = ["BanditTask", "EpsilonGreedySolver", "EpsilonGreedyPolicy"]
