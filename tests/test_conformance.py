"""Every installed component passes the conformance checkers of famsec_core.testing.

The parameters come from the registry at collection time, so components appear here as
their plugins are installed. A kind with nothing installed is skipped (and says so);
a component that fails its checker fails the test.
"""

from __future__ import annotations

from typing import Any

import pytest

from famsec_core import get_registry
from famsec_core.registry import Entry
from famsec_core.testing import (
    check_factor,
    check_interpreter,
    check_recorder,
    check_solver,
    check_surrogate,
    check_task,
)

REGISTRY = get_registry()


def _entries(kind: str) -> list[Any]:
    found = REGISTRY.entries(kind)
    if not found:
        return [pytest.param(None, marks=pytest.mark.skip(reason=f"no {kind} installed"))]
    return [pytest.param(e, id=f"{e.name}[{e.plugin}]") for e in found]


def _pairs() -> list[Any]:
    solvers, tasks = REGISTRY.entries("solver"), REGISTRY.entries("task")
    if not (solvers and tasks):
        return [pytest.param(None, None, marks=pytest.mark.skip(
            reason="needs at least one solver and one task installed"))]
    return [pytest.param(s, t, id=f"{s.name}-on-{t.name}") for s in solvers for t in tasks]


@pytest.mark.parametrize("entry", _entries("task"))
def test_task_conforms(entry: Entry) -> None:
    check_task(entry.component())


@pytest.mark.parametrize(("solver", "task"), _pairs())
def test_solver_conforms(solver: Entry, task: Entry) -> None:
    check_solver(solver.component(), task.component(), episodes=2, max_steps=15)


@pytest.mark.parametrize("entry", _entries("surrogate"))
def test_surrogate_conforms(entry: Entry) -> None:
    check_surrogate(entry.component)


@pytest.mark.parametrize("entry", _entries("factor"))
def test_factor_conforms(entry: Entry) -> None:
    check_factor(entry.component())


@pytest.mark.parametrize("entry", _entries("interpreter"))
def test_interpreter_conforms(entry: Entry) -> None:
    check_interpreter(entry.component(), commands=("reach the exit", "be very cautious"))


@pytest.mark.parametrize("entry", _entries("recorder"))
def test_recorder_conforms(entry: Entry) -> None:
    check_recorder(entry.component)


def test_every_installed_plugin_loads() -> None:
    """A built-in plugin that fails to import, validate or register is a bug."""
    assert [str(f) for f in REGISTRY.failures] == []
