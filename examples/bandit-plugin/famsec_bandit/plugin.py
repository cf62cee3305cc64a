"""The module the ``famsec`` entry point names: it registers this package's components.

famsec calls each ``famsec_register_<kind>s`` hook with a registrar for that kind; a
plugin implements only the hooks it needs, marked with ``famsec_core.hookimpl``.
"""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .solver import EpsilonGreedySolver
from .task import BanditTask

__all__ = ["FAMSEC_PLUGIN_API", "famsec_register_tasks", "famsec_register_solvers"]

#: The famsec plugin API this plugin is written against (see the plugin guide).
FAMSEC_PLUGIN_API = "1.2"


@hookimpl
def famsec_register_tasks(registry: Registrar) -> None:
    """Register the bandit task."""
    registry.add(BanditTask)


@hookimpl
def famsec_register_solvers(registry: Registrar) -> None:
    """Register the epsilon-greedy solver."""
    registry.add(EpsilonGreedySolver)
