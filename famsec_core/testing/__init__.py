"""The plugin author's testing kit: conformance checkers, property suites, strategies, toys.

Conformance checkers (no extra needed), modelled on Gymnasium's ``check_env``: each
exercises one component through the interface famsec relies on and raises one
:class:`ConformanceError` listing every problem it found::

    from famsec_core.testing import check_factor, check_solver, check_task

    def test_my_plugin_conforms():
        check_task(MyTask())
        check_solver(MySolver(), MyTask())
        check_factor(MyFactor())

Property suites and strategies (``pip install 'famsec[test]'``, which brings
hypothesis; they are imported on first use, so the checkers work without it): one call
per component runs its kind's contract properties over generated examples and names
each property that fails::

    from famsec_core.testing import check_factor_properties, check_param_properties

    def test_my_factor_properties():
        check_factor_properties(MyFactor())
        check_param_properties(MyFactor)

Shared toy components (:class:`ChainTask`, :class:`CoinTask`, :class:`RandomMDPTask`,
:class:`SeekTask` (partially observed),
:class:`ConstantSolver`, :class:`EpsilonSolver`) and example evidence
(:func:`example_cases`) stand in for hand-made inputs. :func:`check_installed` runs
everything over the installed components (``famsec check``, ``pytest
--famsec-conformance``). The guide: docs/plugin-guide.md, "Testing your plugin".
"""

from __future__ import annotations

import importlib
from typing import Any

from ..errors import ConformanceError
from .component_checks import check_component
from .examples import EXAMPLE_OUTCOMES, EvidenceCase, example_cases, example_evidence
from .factor_checks import check_factor
from .interpreter_checks import check_interpreter
from .recorder_checks import check_recorder
from .solver_checks import check_solver, python_episode
from .surrogate_checks import check_surrogate
from .task_checks import check_task
from .toy_solvers import ConstantPolicy, ConstantSolver, EpsilonPolicy, EpsilonSolver
from .toy_tasks import ChainTask, CoinTask, RandomMDPTask, SeekTask

#: Names loaded on first use (the property suites and strategies need hypothesis).
_PROPERTIES = ("Property", "PropertyResult", "SuiteReport", "REFERENCE_SUITES",
               "check_factor_properties", "check_task_properties", "check_solver_properties",
               "check_param_properties", "factor_suite", "task_suite", "solver_suite",
               "param_suite")
_INSTALLED = ("CheckOutcome", "InstalledCheck", "check_installed", "installed_checks")
_LAZY = {**dict.fromkeys(_PROPERTIES, "properties"), **dict.fromkeys(_INSTALLED, "installed"),
         "strategies": "strategies", "profiles": "profiles"}

__all__ = [
    "ConformanceError",
    "check_component", "check_task", "check_solver", "check_surrogate", "check_factor",
    "check_interpreter", "check_recorder", "python_episode",
    "EXAMPLE_OUTCOMES", "EvidenceCase", "example_cases", "example_evidence",
    "ChainTask", "CoinTask", "RandomMDPTask", "SeekTask", "ConstantPolicy", "ConstantSolver",
    "EpsilonPolicy", "EpsilonSolver",
    "Property", "PropertyResult", "SuiteReport", "REFERENCE_SUITES",
    "check_factor_properties", "check_task_properties", "check_solver_properties",
    "check_param_properties", "factor_suite", "task_suite", "solver_suite", "param_suite",
    "CheckOutcome", "InstalledCheck", "check_installed", "installed_checks",
    "strategies", "profiles",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    loaded = importlib.import_module(f"{__name__}.{module}")
    return loaded if name == module else getattr(loaded, name)
