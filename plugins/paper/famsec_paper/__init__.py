"""famsec reproduce: the paper's experiments end to end, with figures and a report.

Each experiment is a function returning its results::

    from famsec_paper import experiment_1, reproduce
    result = experiment_1("quick")          # a SweepResult
    reproduce("all", preset_name="quick", out="famsec-results")

Importing the package is cheap: the experiment code (and matplotlib) loads on first use.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["experiment_1", "experiment_2", "experiment_3", "experiment_4",
           "experiment_classes", "experiment_pomdp", "run_experiment", "reproduce", "PRESETS",
           "EXPERIMENTS"]


def __getattr__(name: str) -> Any:
    if name in ("PRESETS", "EXPERIMENTS"):
        return getattr(importlib.import_module(f"{__name__}.presets"), name)
    if name in __all__:
        return getattr(importlib.import_module(f"{__name__}.experiments"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
