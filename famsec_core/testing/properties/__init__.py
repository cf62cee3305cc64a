"""Property suites for famsec components (needs ``famsec[test]``): one call per component.

Contract properties hold for every implementation of a kind and run by default;
reference properties belong to one method and run when named (``reference=``).
"""

from __future__ import annotations

from .core import (
    CONTRACT,
    REFERENCE,
    Property,
    PropertyResult,
    PropertySkipped,
    SuiteReport,
    examples_for,
    run_suite,
)
from .factors import check_factor_properties, factor_properties, factor_suite
from .params import check_param_properties, param_properties, param_suite
from .references import REFERENCE_SUITES, exact_distribution, reference_properties
from .solvers import check_solver_properties, solver_properties, solver_suite
from .tasks import check_task_properties, task_properties, task_suite

__all__ = [
    "CONTRACT", "REFERENCE", "Property", "PropertyResult", "PropertySkipped", "SuiteReport",
    "examples_for", "run_suite",
    "factor_properties", "factor_suite", "check_factor_properties",
    "REFERENCE_SUITES", "exact_distribution", "reference_properties",
    "task_properties", "task_suite", "check_task_properties",
    "solver_properties", "solver_suite", "check_solver_properties",
    "param_properties", "param_suite", "check_param_properties",
]
